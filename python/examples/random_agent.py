#!/usr/bin/env python3
"""A random agent in the aortic-arch navigation environment: random field turns and advancer speeds.

    PYTHONPATH=build/python python3 python/examples/random_agent.py [--episodes 5] [--seed 0] [--image out.png]
"""
import argparse


from mcrsim.envs import NavigationEnv


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--time-limit", type=float, default=4.0, help="simulated seconds per episode")
    parser.add_argument("--image", help="save the last frame as a PNG (needs matplotlib)")
    args = parser.parse_args()

    env = NavigationEnv(time_limit=args.time_limit,
                        randomization={"stiffness": 0.1, "remanence": 0.05, "friction": (0.01, 0.04)})
    env.action_space.seed(args.seed)
    for episode in range(args.episodes):
        obs, info = env.reset(seed=args.seed + episode)
        total, steps, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            total += reward
            steps += 1
            done = terminated or truncated
        outcome = "target reached" if terminated else (f"solver failed: {info['error']}" if info["error"] else "time limit")
        print(f"episode {episode}: {steps} steps, return {total:+.3f}, progress {info['path_progress'] * 1000:.1f} mm "
              f"of {info['path_length'] * 1000:.0f} mm, {outcome}; parameters {info['parameters']}")
    if args.image:
        import matplotlib.pyplot as plt
        plt.imsave(args.image, env.render())
        print(f"last frame -> {args.image}")


if __name__ == "__main__":
    main()
