"""save_state / load_state: continuing from a loaded state is bit-identical to never having stopped."""
import pickle

import numpy as np
import pytest

import mcrsim


def inputs(k):
    # A steering sequence that pushes the catheter up the aorta against the walls.
    return dict(field=(0.02 * np.sin(0.05 * k), 0.0, 0.02 * np.cos(0.05 * k)), insertion_speed=0.03)


def snapshot(sim):
    return (sim.t, sim.node_positions, sim.node_quaternions, sim.contacts, sim.inserted_length, sim.advancer_force,
            sim.totals)


def assert_same(a, b):
    assert a[0] == b[0]
    for x, y in zip(a[1:4], b[1:4]):
        np.testing.assert_array_equal(x, y)
    assert a[4:] == b[4:]


@pytest.fixture(scope="module")
def reference(scenes):
    """A run of 150 steps, with its state after 60."""
    sim = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml")
    state = None
    for k in range(150):
        if k == 60:
            state = sim.save_state()
        sim.step(**inputs(k))
    assert sim.totals["contacts"] > 50  # the continuation crosses steps with contact
    return state, snapshot(sim)


def test_continuing_from_a_loaded_state_is_bit_identical(scenes, reference):
    state, expected = reference
    sim = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml")
    for k in range(10):  # somewhere else first: the load replaces everything
        sim.step(field=(0.0, 0.02, 0.0), insertion_speed=0.05)
    sim.load_state(state)
    assert sim.t == pytest.approx(60 * 0.02, abs=1e-12)
    for k in range(60, 150):
        sim.step(**inputs(k))
    assert_same(snapshot(sim), expected)


def test_state_and_simulation_survive_a_pickle_round_trip(scenes, reference):
    state, expected = reference
    sim = mcrsim.Simulation(scenes / "aortic_arch_medium.yaml")
    sim.load_state(pickle.loads(pickle.dumps(state)))
    copy = pickle.loads(pickle.dumps(sim))
    assert isinstance(copy, mcrsim.Simulation) and copy.t == sim.t
    for k in range(60, 150):
        copy.step(**inputs(k))
    assert_same(snapshot(copy), expected)


def test_bad_states_are_rejected(scenes, reference):
    state, _ = reference
    sim = mcrsim.Simulation.from_dict({"instrument": {"segments": [
        {"length": 0.05, "outer_diameter": 1e-3, "young_modulus": 40e6, "elements": 5}]}})
    with pytest.raises(ValueError, match="nodes"):
        sim.load_state(state)
    with pytest.raises(ValueError, match="header"):
        sim.load_state(b"not a state")
    with pytest.raises(ValueError, match="truncated"):
        sim.load_state(state[:-9])
