"""The examples run: the scripted controller reaches the BCA of aortic_arch_medium through the environment."""
import importlib.util
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_scripted_controller_reaches_the_bca():
    env, reached, steps, total, info = load("scripted_controller").reach_target(time_limit=40.0, verbose=False)
    assert reached and info["error"] is None
    assert env.simulation.tip_in_target
    # The path from the entry to the BCA is 405 mm; at up to 3 cm/s that takes at least 13.5 s (measured: 16.1 s).
    assert 13.5 <= info["t"] <= 32.0
    # The return is the progress along the path (100 per metre, less than its length) and the target bonus.
    assert 10.0 + 100 * 0.3 < total < 10.0 + 100 * info["path_length"]


def test_random_agent_runs():
    run = subprocess.run([sys.executable, str(EXAMPLES / "random_agent.py"), "--episodes", "2", "--time-limit", "0.5"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.count("episode ") == 2
