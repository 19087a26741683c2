import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("MCRSIM_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCENES = SOURCE / "scenes"


def cli_path():
    return Path(os.environ.get("MCRSIM_CLI", SOURCE / "build" / "apps" / "mcrsim" / "mcrsim"))


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if not path.exists():
        pytest.skip(f"the mcrsim command is not built ({path})")

    def run(*args, check=True):
        return subprocess.run([str(path), *map(str, args)], capture_output=True, text=True, check=check)

    return run


@pytest.fixture(scope="session")
def scenes():
    return SCENES
