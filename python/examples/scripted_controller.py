#!/usr/bin/env python3
"""A scripted controller reaches the brachiocephalic artery (BCA) of scenes/aortic_arch_medium.yaml through the
environment: the path-following autopilot of `mcrsim run --autopilot` chooses a field direction and an advancer
speed each step, and env.action_towards turns that into the environment's action.

    PYTHONPATH=build/python python3 python/examples/scripted_controller.py [--time-limit 40] [--image out.png]
"""
import argparse
import sys

import mcrsim
from mcrsim.envs import NavigationEnv


def reach_target(time_limit=40.0, target="BCA", verbose=True):
    """Runs one episode under the autopilot; returns (terminated, steps, return, last info)."""
    env = NavigationEnv(target=target, time_limit=time_limit, max_turn_rate=3.0, max_insertion_speed=0.03)
    obs, info = env.reset(seed=0)
    pilot = mcrsim.Autopilot(env.task.anatomy_name, target, field=env.parameters["field_magnitude"])
    total, steps = 0.0, 0
    while True:
        field, speed = pilot.command(env.simulation)
        obs, reward, terminated, truncated, info = env.step(env.action_towards(field, speed))
        total += reward
        steps += 1
        if verbose and steps % 100 == 0:
            print(f"t = {info['t']:5.2f} s  progress {info['path_progress'] * 1000:6.1f} / "
                  f"{info['path_length'] * 1000:.0f} mm  distance to target {info['distance_to_target'] * 1000:5.1f} mm")
        if terminated or truncated:
            return env, terminated, steps, total, info


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=40.0)
    parser.add_argument("--target", default="BCA")
    parser.add_argument("--image", help="save the final frame as a PNG (needs matplotlib)")
    args = parser.parse_args()
    env, reached, steps, total, info = reach_target(args.time_limit, args.target)
    status = "reached" if reached else f"not reached ({info['error'] or 'time limit'})"
    print(f"{args.target} {status} after {steps} steps ({info['t']:.2f} s simulated), return {total:.2f}")
    if args.image:
        import matplotlib.pyplot as plt
        plt.imsave(args.image, env.render())
        print(f"final frame -> {args.image}")
    return 0 if reached else 1


if __name__ == "__main__":
    sys.exit(main())
