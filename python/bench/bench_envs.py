#!/usr/bin/env python3
"""Speed of the navigation environments (a timing script, not a test).

    PYTHONPATH=build/python python3 python/bench/bench_envs.py [--steps 400] [--repeats 3]

Measures, on the shipped aortic-arch scene with one fixed sequence of random actions:
  1. environment steps per second of VectorEnv for n = 1, 2, 8 (threads = min(n, cores));
  2. the cost of a Python NavigationEnv.step over the same loop in C++ alone (step, observation, auto-reset);
  3. the speed-up of 2 threads over 1 for the same batch (n = 2 and n = 8).
Each figure is the best of --repeats runs (the least disturbed by other processes on the machine).
"""
import argparse
import json
import os
import time

import numpy as np

from mcrsim.envs import NavigationEnv, VectorEnv

OPTIONS = dict(time_limit=4.0)  # 200-step episodes: resets are part of the measured loop


def actions(steps, n, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1, 1, (steps, n, 3))
    a[..., 2] = np.abs(a[..., 2])  # mostly pushing in, so that the episodes meet the walls
    return a


def best(f, repeats):
    return min(f() for _ in range(repeats))


def vector_rate(n, threads, steps, repeats):
    vec = VectorEnv(n, threads=threads, **OPTIONS)
    a = actions(steps, n)

    def once():
        vec.reset(seed=0)
        start = time.perf_counter()
        for k in range(steps):
            vec.step(a[k])
        return time.perf_counter() - start

    return n * steps / best(once, repeats)


def python_overhead(steps, repeats):
    env = NavigationEnv(**OPTIONS)
    a = actions(steps, 1)[:, 0]

    def python_loop():
        env.reset(seed=0)
        start = time.perf_counter()
        for k in range(steps):
            _, _, terminated, truncated, _ = env.step(a[k])
            if terminated or truncated:
                env.reset()
        return time.perf_counter() - start

    def cpp_loop():
        env.reset(seed=0)
        return env.task.run_steps(a)

    py_time, cpp_time = best(python_loop, repeats), best(cpp_loop, repeats)
    return py_time / steps, cpp_time / steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    result = {"cores": cores, "steps": args.steps, "repeats": args.repeats}
    py_step, cpp_step = python_overhead(args.steps, args.repeats)
    result["cpp_step_us"] = cpp_step * 1e6
    result["python_step_us"] = py_step * 1e6
    result["python_overhead_percent"] = 100 * (py_step / cpp_step - 1)
    for n in (1, 2, 8):
        result[f"vector_n{n}_steps_per_s"] = vector_rate(n, min(n, cores), args.steps, args.repeats)
    for n in (2, 8):
        one = vector_rate(n, 1, args.steps, args.repeats)
        two = vector_rate(n, 2, args.steps, args.repeats)
        result[f"n{n}_one_thread_steps_per_s"] = one
        result[f"n{n}_two_threads_steps_per_s"] = two
        result[f"n{n}_speedup_2_threads"] = two / one
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"aortic_arch_medium, {cores} cores, best of {args.repeats} x {args.steps} steps")
    print(f"  one step in C++ alone      {result['cpp_step_us']:8.1f} us")
    print(f"  one NavigationEnv.step     {result['python_step_us']:8.1f} us  "
          f"(+{result['python_overhead_percent']:.1f} %)")
    for n in (1, 2, 8):
        print(f"  VectorEnv n = {n}            {result[f'vector_n{n}_steps_per_s']:8.0f} env steps/s")
    for n in (2, 8):
        print(f"  n = {n}: 1 thread {result[f'n{n}_one_thread_steps_per_s']:6.0f}, 2 threads "
              f"{result[f'n{n}_two_threads_steps_per_s']:6.0f} env steps/s: x{result[f'n{n}_speedup_2_threads']:.2f}")


if __name__ == "__main__":
    main()
