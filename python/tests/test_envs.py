"""An environment checker (spaces, dtypes, reset/step semantics, seeding) and VectorEnv against serial envs."""
import numpy as np
import pytest

import mcrsim
from mcrsim.envs import DISCRETE_ACTIONS, Box, Dict, Discrete, NavigationEnv, VectorEnv

RANDOMIZATION = {"stiffness": 0.2, "remanence": 0.1, "field": 0.2, "friction": (0.01, 0.05)}


def check_observation(space, obs):
    assert isinstance(obs, dict) and obs.keys() == space.keys()
    for key, value in obs.items():
        assert isinstance(value, np.ndarray), key
        assert value.dtype == space[key].dtype and value.shape == space[key].shape, key
        assert space[key].contains(value), key
    assert space.contains(obs)


def check_env(env, seed=3, steps=20):
    """Spaces, dtypes and the reset/step contract of the Gymnasium API."""
    assert isinstance(env.observation_space, Dict)
    assert isinstance(env.action_space, (Box, Discrete))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(env.action_space.sample())
    obs, info = env.reset(seed=seed)
    check_observation(env.observation_space, obs)
    assert isinstance(info, dict)
    env.action_space.seed(seed)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        check_observation(env.observation_space, obs)
        assert isinstance(reward, float) and np.isfinite(reward)
        assert isinstance(terminated, bool) and isinstance(truncated, bool)
        assert info["error"] is None or isinstance(info["error"], str)
        if terminated or truncated:
            break
    return obs


def trajectory(env, seed, actions, options=None):
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, False, False, info["parameters"])]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info["parameters"]))
        if term or trunc:
            break
    return out


def assert_same_trajectory(a, b):
    assert len(a) == len(b)
    for (oa, ra, ta, ua, pa), (ob, rb, tb, ub, pb) in zip(a, b):
        for k in oa:
            np.testing.assert_array_equal(oa[k], ob[k])
        assert (ra, ta, ua, pa) == (rb, tb, ub, pb)


@pytest.fixture(scope="module")
def env():
    return NavigationEnv(time_limit=1.0, randomization=RANDOMIZATION)


def test_continuous_env_passes_the_checker(env):
    assert env.action_space.shape == (3,) and env.action_space.dtype == np.float64
    assert env.observation_space["shape"].shape == (16, 3)
    obs = check_env(env)
    np.testing.assert_allclose(np.linalg.norm(obs["tip_direction"]), 1.0, atol=1e-12)
    # The field frame is a rotation whose third row is the field's direction.
    frame = obs["field_frame"]
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(frame[2] * np.linalg.norm(obs["field"]), obs["field"], atol=1e-15)


def test_discrete_env_with_images_passes_the_checker():
    env = NavigationEnv(discrete=True, image_observation=True, image_size=(64, 80), time_limit=0.4)
    assert env.action_space.n == len(DISCRETE_ACTIONS) == 15
    assert env.observation_space["image"].shape == (64, 80, 3) and env.observation_space["image"].dtype == np.uint8
    check_env(env)
    image = env.render()
    assert image.dtype == np.uint8 and image.shape == (64, 80, 3)
    # The instrument is drawn (dark pixels) inside the vessel (grey) on the bright field.
    assert (image[..., 0] < 50).sum() > 10 and (image[..., 0] == 150).sum() > 100 and (image[..., 0] == 230).any()


def test_seeding_and_randomization(env):
    actions = np.random.default_rng(0).uniform(-1, 1, (30, 3))
    a = trajectory(env, 11, actions)
    b = trajectory(env, 11, actions)
    c = trajectory(env, 12, actions)
    assert_same_trajectory(a, b)
    pa, pc = a[0][4], c[0][4]
    assert pa != pc
    for p in (pa, pc):
        assert 0.8 <= p["stiffness_scale"] <= 1.2 and 0.9 <= p["remanence_scale"] <= 1.1
        assert 0.016 <= p["field_magnitude"] <= 0.024 and 0.01 <= p["friction"] <= 0.05
    # The field observed is the episode's magnitude.
    assert np.linalg.norm(a[0][0]["field"]) == pytest.approx(pa["field_magnitude"], rel=1e-12)
    # Parameters set through the options are taken as given.
    fixed = {"stiffness_scale": 1.0, "remanence_scale": 1.0, "field_magnitude": 0.02, "friction": 0.02,
             "anatomy_variant": 0}
    assert trajectory(env, 5, actions[:2], {"parameters": fixed})[0][4] == fixed
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"parameters": {"youngs": 1.0}})
    with pytest.raises(ValueError, match="friction"):
        env.reset(options={"randomization": {"friction": (0.5, 0.1)}})


def aorta_distance(aorta, point):
    return np.min(np.linalg.norm(aorta[:, :3] - point, axis=1))


def test_anatomy_randomization_draws_vessel_dimensions_within_the_cited_ranges(scenes):
    nominal = NavigationEnv(time_limit=0.2)
    _, info = nominal.reset(seed=0)
    assert info["anatomy"] == {"radius_scale": 1.0, "length_scale": 1.0}
    aorta0 = dict(nominal.task.centerlines)["aorta"]
    length0 = np.linalg.norm(np.diff(aorta0[:, :3], axis=0), axis=1).sum()

    env = NavigationEnv(time_limit=0.2, randomization={"anatomy": 3})
    seen = {}
    for seed in range(10):
        obs, info = env.reset(seed=seed)
        variant, d = info["parameters"]["anatomy_variant"], info["anatomy"]
        assert 1 <= variant <= 3
        # Every vessel stays in its adult range: radii 0.95 .. 1.04 of the model's, geometry +-10 %.
        assert 0.95 <= d["radius_scale"] <= 1.04 and 0.9 <= d["length_scale"] <= 1.1
        aorta = dict(env.task.centerlines)["aorta"]
        # The aorta's closed lower end is its first control point: 10 mm times the radius scale, exactly.
        assert aorta[0, 3] == pytest.approx(0.010 * d["radius_scale"], rel=1e-14)
        # Its length scales with the geometry (resampled every 0.5 mm: to a few hundredths of a millimetre).
        length = np.linalg.norm(np.diff(aorta[:, :3], axis=0), axis=1).sum()
        assert length == pytest.approx(length0 * d["length_scale"], abs=5e-5)
        # The episode runs in it: the instrument starts inside the scaled aorta.
        assert aorta_distance(aorta, obs["tip_position"]) < 0.5 * aorta[0, 3]
        seen[variant] = d
        for _ in range(5):
            *_, trunc, step_info = env.step(np.array([0.0, 0.0, 1.0]))
            assert step_info["error"] is None
    assert len(seen) >= 2 and len({tuple(d.values()) for d in seen.values()}) == len(seen)
    # A variant is the same anatomy whoever asks for it (drawn from its index alone).
    obs_a, info_a = env.reset(options={"parameters": {"anatomy_variant": 2}})
    assert info_a["anatomy"] == NavigationEnv(time_limit=0.2).reset(
        options={"parameters": {"anatomy_variant": 2}})[1]["anatomy"]
    with pytest.raises(ValueError, match="anatomy"):
        NavigationEnv(time_limit=0.2, randomization={"anatomy": -1})
    with pytest.raises(ValueError, match="machined phantom"):
        NavigationEnv(scenes / "planar_vasculature.yaml", randomization={"anatomy": 2})


def test_vector_env_images_are_those_of_serial_envs():
    vec = VectorEnv(2, threads=2, time_limit=0.2, image_observation=True, image_size=(48, 64))
    assert vec.observation_space["image"].shape == (2, 48, 64, 3)
    actions = np.random.default_rng(2).uniform(-1, 1, (6, 2, 3))
    obs, _ = vec.reset(seed=9)
    batched = [obs["image"].copy()]
    for a in actions:
        batched.append(vec.step(a)[0]["image"].copy())
    assert batched[0].dtype == np.uint8 and batched[0].shape == (2, 48, 64, 3)
    serial = NavigationEnv(time_limit=0.2, image_observation=True, image_size=(48, 64))
    for i in range(2):
        o, _ = serial.reset(seed=9 + i)
        np.testing.assert_array_equal(batched[0][i], o["image"])
        for k, a in enumerate(actions):
            o = serial.step(a[i])[0]
            np.testing.assert_array_equal(batched[k + 1][i], o["image"])
    # The instrument is drawn: dark pixels on the bright field.
    assert (batched[-1][..., 0] < 50).sum() > 10


def test_vector_env_reset_options_match_serial_envs():
    n = 3
    vec = VectorEnv(n, threads=2, time_limit=0.2)
    options = {"parameters": [{"anatomy_variant": 1, "friction": 0.04}, None, {"stiffness_scale": 1.1}]}
    obs, info = vec.reset(seed=40, options=options)
    serial = NavigationEnv(time_limit=0.2)
    for i in range(n):
        p = options["parameters"][i]
        o, inf = serial.reset(seed=40 + i, options=None if p is None else {"parameters": p})
        assert inf["parameters"] == info["parameters"][i] and inf["anatomy"] == info["anatomy"][i]
        for key in o:
            np.testing.assert_array_equal(obs[key][i], o[key])
    assert info["parameters"][0]["anatomy_variant"] == 1 and info["parameters"][1]["anatomy_variant"] == 0
    # A randomization for this reset only.
    _, info = vec.reset(seed=1, options={"randomization": {"anatomy": 2}})
    assert all(1 <= p["anatomy_variant"] <= 2 for p in info["parameters"])
    with pytest.raises(ValueError, match="entries"):
        vec.reset(options={"parameters": [None]})
    with pytest.raises(ValueError, match="unknown"):
        vec.reset(options={"seeds": 1})


def test_progress_reward_and_time_limit():
    env = NavigationEnv(time_limit=0.6, force_penalty=0.0)
    env.reset(seed=0)
    total, progress = 0.0, 0.0
    for k in range(100):
        obs, r, term, trunc, info = env.step(np.array([0.0, 0.0, 1.0]))  # push straight up the aorta
        total += r
        progress += info["progress"]
        if term or trunc:
            break
    assert trunc and not term and k == 29  # 0.6 s of 20 ms steps
    # Pushed at 2 cm/s for 0.6 s, the tip advances about 12 mm along the path; the reward is 100 per metre.
    assert 0.008 < progress < 0.0125
    assert total == pytest.approx(100 * progress, rel=1e-9)
    assert info["path_progress"] > 0.0


def test_solver_failure_truncates_with_an_error_instead_of_raising(scenes):
    scene = {"task": {"anatomy": "aortic_arch", "target": "BCA"}, "emns": {"type": "uniform", "field": [0, 0, 0.02]},
             "instrument": {"preset": "aa_medium", "insertion": 0.03},
             "solver": {"max_iterations": 1, "max_halvings": 0}}
    env = NavigationEnv(scene, max_turn_rate=20.0, time_limit=5.0)
    env.reset(seed=1)
    for _ in range(250):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0, 1.0]))
        if trunc:
            break
    assert trunc and not term and isinstance(info["error"], str) and len(info["error"]) > 10
    assert r <= -10.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))
    env.reset()


def test_vector_env_is_bit_identical_to_serial_envs():
    n, steps = 3, 40
    kwargs = dict(time_limit=0.3, randomization=RANDOMIZATION)
    vec = VectorEnv(n, threads=2, **kwargs)
    assert vec.threads == 2 and vec.action_space.shape == (n, 3)
    actions = np.random.default_rng(7).uniform(-1, 1, (steps, n, 3))
    obs, info = vec.reset(seed=100)
    batched = [(obs, None, None, None, None)]
    for k in range(steps):
        batched.append(vec.step(actions[k]))
    # Serial: env i seeded 100 + i, reset without a seed when its episode ends (as the auto-reset does).
    serial = NavigationEnv(**kwargs)
    resets = 0
    for i in range(n):
        obs, info_i = serial.reset(seed=100 + i)
        assert info_i["parameters"] == info["parameters"][i]
        for key in obs:
            np.testing.assert_array_equal(batched[0][0][key][i], obs[key])
        for k in range(steps):
            obs, r, term, trunc, info_s = serial.step(actions[k, i])
            vobs, vr, vterm, vtrunc, vinfo = batched[k + 1]
            assert (vr[i], vterm[i], vtrunc[i]) == (r, term, trunc)
            if term or trunc:
                resets += 1
                assert vinfo["_final_observation"][i]
                for key in obs:
                    np.testing.assert_array_equal(vinfo["final_observation"][i][key], obs[key])
                obs, _ = serial.reset()
            for key in obs:
                np.testing.assert_array_equal(vobs[key][i], obs[key])
    assert resets >= n * 2  # episodes of 15 steps: every env was auto-reset


def test_vector_env_results_do_not_depend_on_the_thread_count():
    actions = np.random.default_rng(3).uniform(-1, 1, (20, 4, 3))
    runs = []
    for threads in (1, 2, 4):
        vec = VectorEnv(4, threads=threads, time_limit=0.2)
        obs, _ = vec.reset(seed=5)
        out = [obs["tip_position"].copy()]
        for a in actions:
            obs, r, *_ = vec.step(a)
            out.append(np.concatenate([obs["tip_position"].ravel(), r]))
        runs.append(np.concatenate([o.ravel() for o in out]))
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(runs[0], runs[2])


def test_environment_simulation_read_outs_and_autopilot_action():
    env = NavigationEnv(time_limit=1.0)
    obs, _ = env.reset(seed=0)
    sim = env.simulation
    np.testing.assert_array_equal(obs["tip_position"], sim.tip_position)
    np.testing.assert_array_equal(obs["shape"][0], sim.tip_position)
    assert obs["inserted_length"][0] == sim.inserted_length
    # action_towards turns the field onto a direction within one step when the turn is small enough.
    direction = obs["field"] / np.linalg.norm(obs["field"])
    target = direction + np.array([0.02, -0.01, 0.0])
    action = env.action_towards(target, 0.01)
    assert np.all(np.abs(action) <= 1.0) and action[2] == pytest.approx(0.5)
    obs, *_ = env.step(action)
    np.testing.assert_allclose(obs["field"] / np.linalg.norm(obs["field"]), target / np.linalg.norm(target),
                               atol=1e-12)
    with pytest.raises(mcrsim.SceneError, match="target"):
        NavigationEnv(target="LCA")
