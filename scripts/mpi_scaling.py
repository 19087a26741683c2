#!/usr/bin/env python3
"""Wall time and CPU time of a 12-design sweep run by one process and by mpirun with 1, 2 and 4 ranks.

Usage: scripts/mpi_scaling.py [--mcrsim build/apps/mcrsim/mcrsim] [--steps 500] [--designs 12] [--repeats 1]

The designs are the sweep test's cantilever (a stiff and a soft tube, a tip magnet, a turning uniform field)
with 12 distal lengths, `--jobs 1` per rank. Prints one line per configuration: wall time, speed-up and
efficiency against the one-process run (efficiency = speed-up / min(ranks, cores)), and the CPU seconds of
all processes. The overhead per design of the MPI path is the CPU time per added design under mpirun -n 2
less that of one process, from one-step designs (100 and 300 of them), whose simulation costs next to
nothing: the message round trip, and the design's files written to a temporary folder, read, sent and
written again by rank 0.
"""
import argparse
import os
import resource
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

SCENE = """name: scaling-cantilever
time_step: 0.02
gravity: [0, 0, 0]
emns: {type: uniform, field: [0.0, 0.02, 0.0]}
instrument:
  base: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
  damping: {rayleigh_stiffness: 0.01, rayleigh_mass: 20.0}
  segments:
    - {length: 0.02, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, elements: 4}
    - {length: 0.034, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, node_density: 400}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
"""


def timed(command, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, env=env, timeout=600)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--mcrsim", default="build/apps/mcrsim/mcrsim")
    parser.add_argument("--mpirun", default=shutil.which("mpirun") or "mpirun")
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--designs", type=int, default=12)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="mcrsim_scaling_"))
    env = dict(os.environ)
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    cores = os.cpu_count() or 1
    try:
        (work / "scene.yaml").write_text(SCENE)
        lengths = ",".join(f"{0.014 + 0.004 * k:.3f}" for k in range(args.designs))
        mpirun = [args.mpirun, "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])

        def sweep(out, steps):
            return [args.mcrsim, "sweep", str(work / "scene.yaml"), "--set", f"instrument.segments[1].length={lengths}",
                    "--duration", f"{0.02 * steps:.4f}", "--jobs", "1", "--no-plot", "--quiet", "--out", str(work / out)]

        configurations = [("one process", [], 1)] + [(f"mpirun -n {n}", mpirun + ["-n", str(n)], n) for n in (1, 2, 4)]
        print(f"{args.designs} designs x {args.steps} steps, {cores} cores (shared: other work runs beside)")
        base = None
        for name, launcher, ranks in configurations:
            best = None
            for r in range(args.repeats):
                result = timed(launcher + sweep(f"out-{ranks}-{len(launcher)}-{r}", args.steps), env)
                best = result if best is None or result[0] < best[0] else best
            wall, cpu = best
            base = base or wall
            speedup = base / wall
            print(f"{name:14s} wall {wall:7.2f} s  speed-up {speedup:4.2f}  efficiency {speedup / min(ranks, cores):4.2f}"
                  f"  cpu {cpu:7.2f} s")
        # Overhead per design: one-step designs, so that what is measured is the distribution itself; the
        # difference between 100 and 300 designs removes the fixed cost of starting (MPI's start-up included).
        def tiny(count, launcher, out):
            nonlocal lengths
            lengths = ",".join(f"{0.014 + 0.0001 * k:.4f}" for k in range(count))
            return timed(launcher + sweep(out, 1), env)

        slopes = {}
        for name, launcher in (("one process", []), ("mpirun -n 2", mpirun + ["-n", "2"])):
            small = tiny(100, launcher, f"tiny-{len(launcher)}-100")
            large = tiny(300, launcher, f"tiny-{len(launcher)}-300")
            slopes[name] = ((large[0] - small[0]) / 200, (large[1] - small[1]) / 200)
            print(f"one-step designs, {name:12s}: 100 in {small[0]:.2f} s ({small[1]:.2f} s cpu), 300 in {large[0]:.2f} s "
                  f"({large[1]:.2f} s cpu): {1e3 * slopes[name][0]:.2f} ms wall, {1e3 * slopes[name][1]:.2f} ms cpu per design")
        print(f"overhead of the MPI path per design: "
              f"{1e3 * (slopes['mpirun -n 2'][1] - slopes['one process'][1]):.2f} ms cpu")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
