"""Python and the CLI agree bit for bit: the same tip trajectory from `mcrsim run` and Simulation.run."""
import numpy as np
import pytest

import mcrsim


@pytest.mark.parametrize("scene,duration", [("aortic_arch_medium.yaml", 14.0), ("planar_vasculature.yaml", 2.0)])
def test_run_writes_the_cli_tip_csv_byte_for_byte(cli, scenes, tmp_path, scene, duration):
    cli("run", scenes / scene, "--duration", duration, "--out", tmp_path / "cli", "--quiet")
    sim = mcrsim.Simulation(scenes / scene)
    result = sim.run(duration=duration, out=tmp_path / "py")
    cli_tip = (tmp_path / "cli" / "tip.csv").read_text()
    assert (tmp_path / "py" / "tip.csv").read_text() == cli_tip
    for name in ("contacts.csv", "advancer.csv", "inputs_applied.csv", "shapes.csv"):
        assert (tmp_path / "py" / name).read_text() == (tmp_path / "cli" / name).read_text(), name
    # The returned arrays are the numbers behind that file (printed as the CLI prints them).
    rows = [f"{t:.6f}," + ",".join(f"{v:.12g}" for v in (*p, *q))
            for t, p, q in zip(result["t"], result["tip_position"], result["tip_quaternion"])]
    assert "t,x,y,z,qx,qy,qz,qw\n" + "\n".join(rows) + "\n" == cli_tip
    assert len(rows) == round(duration / sim.time_step) + 1
    # The task scene's run meets the walls from 12.9 s on.
    if scene.startswith("aortic"):
        assert (tmp_path / "cli" / "contacts.csv").read_text().count("\n") > 10


def test_run_with_an_inputs_file_matches_the_cli(cli, scenes, tmp_path):
    inputs = tmp_path / "inputs.csv"
    inputs.write_text("t,bx,by,bz,insertion_speed\n0,0,0,0.02,0.02\n1,0.015,0,0.015,0.01\n2,0,0.01,0.02,0\n")
    cli("run", scenes / "aortic_arch_medium.yaml", "--inputs", inputs, "--duration", 2.0, "--out", tmp_path / "cli",
        "--quiet")
    result = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml").run(inputs, duration=2.0)
    table = np.loadtxt(tmp_path / "cli" / "tip.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 0], np.round(result["t"], 6))
    # The CLI prints 12 significant digits: the Python numbers round to exactly those.
    for column, values in ((slice(1, 4), result["tip_position"]), (slice(4, 8), result["tip_quaternion"])):
        printed = np.array([[float(f"{v:.12g}") for v in row] for row in values])
        np.testing.assert_array_equal(table[:, column], printed)
