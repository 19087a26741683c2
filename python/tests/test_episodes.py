"""1,000 random-action episodes end without an exception, most of their steps against the vessel walls."""
import numpy as np

from mcrsim.envs import NavigationEnv, VectorEnv


def random_actions(rng, n):
    a = rng.uniform(-1, 1, (n, 3))
    a[:, 2] = rng.uniform(-0.3, 1.0, n)  # mostly pushing, so that the tip meets the walls
    return a


def test_a_thousand_random_episodes():
    # Fast random turns (6 rad/s) and pushes (up to 15 cm/s), episodes of 1.5 s, the field magnitude randomised.
    vec = VectorEnv(4, threads=2, time_limit=1.5, max_turn_rate=6.0, max_insertion_speed=0.15,
                    randomization={"field": 0.5})
    rng = np.random.default_rng(2026)
    obs, _ = vec.reset(seed=1)
    episodes = failures = steps = in_contact = 0
    while episodes < 1000:
        obs, rewards, terminated, truncated, infos = vec.step(random_actions(rng, 4))
        assert all(np.all(np.isfinite(v)) for v in obs.values())
        assert np.all(np.isfinite(rewards))
        ended = terminated | truncated
        episodes += int(ended.sum())
        steps += 4
        in_contact += int((infos["contact_force"] > 0).sum())
        for i in np.flatnonzero(ended):
            assert vec.single_observation_space.contains(infos["final_observation"][i])
            if infos["error"][i] is not None:
                failures += 1
                assert truncated[i] and len(infos["error"][i]) > 10
    assert failures <= 10  # none in the measured runs; a failure is a truncation with its message, not an exception
    assert in_contact > 0.25 * steps  # about half the steps were in contact when measured


def test_random_episodes_with_a_randomised_instrument():
    env = NavigationEnv(time_limit=1.0, max_turn_rate=6.0, max_insertion_speed=0.15,
                        randomization={"stiffness": 0.3, "remanence": 0.2, "field": 0.5, "friction": (0.0, 0.3)})
    rng = np.random.default_rng(7)
    for episode in range(20):
        obs, info = env.reset(seed=episode)
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(random_actions(rng, 1)[0])
            assert env.observation_space.contains(obs) and np.isfinite(reward)
            done = terminated or truncated
        assert info["error"] is None or truncated
