"""Runs pytest with the given arguments; exits 77 (CTest: skipped) with a message where pytest is missing."""
import sys

try:
    import pytest
except ImportError:
    print("pytest is not installed (Debian: python3-pytest): the Python suites are skipped")
    sys.exit(77)

sys.exit(pytest.main(sys.argv[1:]))
