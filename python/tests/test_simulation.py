"""The Python API's contract: construction, stepping, read-outs, errors."""
import math

import numpy as np
import pytest

import mcrsim

# A small scene: the validation instrument's distal section clamped at the origin, an ideal field, no contact.
CANTILEVER = {
    "name": "cantilever",
    "time_step": 0.02,
    "emns": {"type": "uniform", "field": [0.0, 0.0, 0.0]},
    "instrument": {
        "segments": [{"length": 0.05, "outer_diameter": 1.0e-3, "inner_diameter": 0.8e-3, "young_modulus": 40e6,
                      "elements": 10}],
        "magnets": [{"at": 0.0, "length": 4e-3, "outer_diameter": 1.33e-3, "inner_diameter": 0.86e-3,
                     "remanence": 1.45}],
    },
}


def test_version_and_exceptions():
    assert mcrsim.__version__.count(".") == 2
    assert issubclass(mcrsim.SceneError, ValueError)
    assert issubclass(mcrsim.SimulationError, RuntimeError)


def test_read_outs_of_the_initial_state(scenes):
    sim = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml")
    assert sim.t == 0.0 and sim.time_step == 0.02
    n = sim.node_positions.shape[0]
    assert sim.node_positions.shape == (n, 3) and sim.node_positions.dtype == np.float64
    assert sim.node_quaternions.shape == (n, 4)
    np.testing.assert_array_equal(sim.tip_position, sim.node_positions[-1])
    # Straight along the insertion line: unit quaternions, nodes spaced by the reference arc lengths.
    np.testing.assert_allclose(np.linalg.norm(sim.node_quaternions, axis=1), 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(np.diff(sim.node_positions, axis=0), axis=1),
                               np.diff(sim.node_arc_lengths), rtol=1e-12)
    assert sim.inserted_length == 0.03
    assert sim.has_advancer and sim.has_target and not sim.tip_in_target and sim.first_reached is None
    assert sim.contacts.dtype.names == ("t", "segment", "parameter", "x", "y", "z", "nx", "ny", "nz", "fx", "fy",
                                        "fz", "normal_force", "gap")


def test_tip_direction_is_the_local_x_axis_of_the_tip_frame():
    sim = mcrsim.Simulation.from_dict(CANTILEVER)
    for _ in range(5):
        sim.step(field=(0.0, 0.01, 0.0))
    qx, qy, qz, qw = sim.node_quaternions[-1]
    # First column of the rotation matrix of q.
    x_axis = np.array([1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qz * qw), 2 * (qx * qz - qy * qw)])
    np.testing.assert_allclose(sim.tip_direction, x_axis, rtol=0, atol=1e-15)


def test_uniform_field_at_the_tip_is_the_command_and_bends_the_tip_towards_it():
    sim = mcrsim.Simulation.from_dict(CANTILEVER)
    for _ in range(50):
        sim.step(field=(0.0, 0.02, 0.0))
    np.testing.assert_array_equal(sim.field_at_tip, [0.0, 0.02, 0.0])
    assert sim.t == pytest.approx(1.0, abs=1e-12) and sim.steps == 50
    # The tip magnet aligns with +y: the tip turns towards +y and stays in the x-y plane (symmetry).
    assert sim.tip_direction[1] > 0.3
    assert abs(sim.tip_position[2]) < 1e-12


def test_advancer_moves_the_inserted_length_by_speed_times_step(scenes):
    sim = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml")
    for _ in range(10):
        sim.step(field=(0, 0, 0.02), insertion_speed=0.01)
    assert sim.inserted_length == pytest.approx(0.03 + 10 * 0.01 * 0.02, abs=1e-15)
    sim.step(field=(0, 0, 0.02), insertion=0.02)
    assert sim.inserted_length == 0.02


def test_step_without_arguments_follows_the_scene_inputs(scenes):
    a = mcrsim.Simulation(scenes / "free_rotating_field.yaml")
    b = mcrsim.Simulation(scenes / "free_rotating_field.yaml")
    result = b.run(duration=0.2)
    for _ in range(10):
        a.step()
    np.testing.assert_array_equal(a.tip_position, result["tip_position"][-1])


def test_from_dict_equals_the_same_scene_from_a_file(tmp_path):
    import json
    path = tmp_path / "cantilever.yaml"
    path.write_text(json.dumps(CANTILEVER))  # JSON is YAML
    a, b = mcrsim.Simulation(path), mcrsim.Simulation.from_dict(CANTILEVER)
    for k in range(20):
        field = (0.0, 0.02 * math.sin(0.3 * k), 0.01)
        a.step(field=field)
        b.step(field=field)
    np.testing.assert_array_equal(a.node_positions, b.node_positions)
    np.testing.assert_array_equal(a.node_quaternions, b.node_quaternions)


def bad_scene():
    d = {**CANTILEVER, "instrument": {**CANTILEVER["instrument"]}}
    d["instrument"]["segments"] = [{**CANTILEVER["instrument"]["segments"][0], "outer_diameter": 1.0}]  # mm for m
    return d


def test_bad_scene_raises_scene_error_with_the_cli_message(cli, tmp_path):
    import json
    path = tmp_path / "bad.yaml"
    path.write_text(json.dumps(bad_scene()))
    with pytest.raises(mcrsim.SceneError) as e:
        mcrsim.Simulation(path)
    run = cli("run", path, "--out", tmp_path / "out", "--quiet", check=False)
    assert run.returncode == 2
    assert run.stderr.strip() == f"error: {e.value}"
    assert "instrument.segments[0].outer_diameter" in str(e.value) and "metres" in str(e.value)
    # The same check from a dict, naming the dict instead of the file.
    with pytest.raises(ValueError) as d:
        mcrsim.Simulation.from_dict(bad_scene())
    assert str(d.value) == str(e.value).replace(str(path), "scene dict")


def test_missing_file_unknown_key_and_bad_values(tmp_path):
    with pytest.raises(mcrsim.SceneError, match="cannot open the file"):
        mcrsim.Simulation(tmp_path / "none.yaml")
    with pytest.raises(mcrsim.SceneError, match="did you mean"):
        mcrsim.Simulation.from_dict({**CANTILEVER, "time_stpe": 0.01})
    with pytest.raises(mcrsim.SceneError, match="time_step"):
        mcrsim.Simulation.from_dict({**CANTILEVER, "time_step": float("nan")})
    sim = mcrsim.Simulation.from_dict(CANTILEVER)
    with pytest.raises(ValueError, match="field"):
        sim.step(field=(0.0, float("nan"), 0.0))
    with pytest.raises(ValueError, match="field"):
        sim.step(field=(0.0, 1.0))
    with pytest.raises(mcrsim.SceneError, match="inputs array"):
        sim.run(np.array([[0.0, 0, 0, 0, 0], [0.0, 0, 0, 0, 0]]), duration=0.1)  # times must increase


def test_unsolvable_step_raises_simulation_error():
    # One Newton iteration and no step halving cannot follow a 20 mT field turning the tip through 90 degrees.
    d = {**CANTILEVER, "solver": {"max_iterations": 1, "max_halvings": 0}}
    sim = mcrsim.Simulation.from_dict(d)
    with pytest.raises(mcrsim.SimulationError):
        for _ in range(50):
            sim.step(field=(0.0, 0.02, 0.0))


def test_run_with_an_array_equals_run_with_the_csv(scenes, tmp_path):
    rows = np.array([[0.0, 0.0, 0.0, 0.02, 0.01], [0.5, 0.01, 0.0, 0.02, 0.0], [1.0, 0.0, 0.01, 0.02, 0.02]])
    path = tmp_path / "inputs.csv"
    path.write_text("t,bx,by,bz,insertion_speed\n" + "\n".join(",".join(repr(v) for v in r) for r in rows) + "\n")
    a = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml").run(rows, duration=1.0)
    b = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml").run(path, duration=1.0)
    assert a["tip_position"].shape == (51, 3) and a["tip_quaternion"].shape == (51, 4)
    np.testing.assert_array_equal(a["t"], b["t"])
    np.testing.assert_array_equal(a["tip_position"], b["tip_position"])
    np.testing.assert_array_equal(a["tip_quaternion"], b["tip_quaternion"])


def test_gradient_and_force_commands_drive_a_coil_driven_emns():
    scene = dict(CANTILEVER, emns={"type": "coils", "system": "eight_coil", "control": "magnet"})
    sim = mcrsim.Simulation.from_dict(scene)
    g = (0.0, 0.01, 0.0, 0.0, 0.0)  # dBx/dy = 10 mT/m, no field at the magnet: a pure sideways pull
    for _ in range(100):
        sim.step(field=(0.0, 0.0, 0.0), gradient=g)
    assert sim.tip_position[1] > 1e-4  # pulled towards +y by F = (grad b)^T m
    assert np.linalg.norm(sim.field_at_tip) < 1e-6
    assert len(sim.currents) == 8
    totals = sim.totals
    assert totals["max_current"] == pytest.approx(np.abs(sim.currents).max(), rel=0.5)
    assert totals["saturated_steps"] == 0 and totals["steps_outside_workspace"] == 0
    forced = mcrsim.Simulation.from_dict(scene)
    for _ in range(100):
        forced.step(field=(0.0, 0.0, 0.0), force=(0.0, 1e-5, 0.0))
    assert forced.tip_position[1] > 1e-5
    with pytest.raises(mcrsim.SceneError, match="gradient"):
        sim.step(gradient=g, force=(0.0, 1e-5, 0.0))
    ideal = mcrsim.Simulation.from_dict(CANTILEVER)
    with pytest.raises(mcrsim.SceneError, match="needs a coil-driven eMNS"):
        ideal.step(field=(0.0, 0.0, 0.0), gradient=g)
    assert ideal.t == 0.0  # refused before anything changed
