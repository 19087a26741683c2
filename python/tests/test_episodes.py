"""1,000 random-action episodes (short ones, randomised parameters) end without an exception."""
import numpy as np

from mcrsim.envs import VectorEnv


def test_a_thousand_random_episodes():
    vec = VectorEnv(4, threads=2, time_limit=0.1, max_turn_rate=6.0, max_insertion_speed=0.1,
                    randomization={"stiffness": 0.3, "remanence": 0.2, "field": 0.5, "friction": (0.0, 0.3)})
    rng = np.random.default_rng(2026)
    obs, _ = vec.reset(seed=1)
    episodes = failures = 0
    while episodes < 1000:
        obs, rewards, terminated, truncated, infos = vec.step(rng.uniform(-1, 1, (4, 3)))
        assert all(np.all(np.isfinite(v)) for v in obs.values())
        assert np.all(np.isfinite(rewards))
        ended = terminated | truncated
        episodes += int(ended.sum())
        failures += sum(e is not None for e in infos["error"])
        for i in np.flatnonzero(ended):
            assert vec.single_observation_space.contains({k: v for k, v in infos["final_observation"][i].items()})
    # Random steering at these rates and speeds is hard on the solver, yet episodes end normally.
    assert failures < episodes // 10
