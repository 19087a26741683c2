#!/usr/bin/env python3
"""Sweeps and identifications under a real `mpirun` on this machine (ranks oversubscribed on the cores),
compared with one-process runs of the same command.

Usage: test_mpi.py CASE --mcrsim PATH --mpirun PATH --with-mpi ON|OFF
Exit status 0: passed, 1: failed, 77: skipped (no mpirun, or a build without MPI), with the reason printed.
Every process a case starts runs in its own process group, which is killed when the case ends.
"""
import argparse
import csv
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SKIP = 77

# A stiff proximal tube and a soft distal tube clamped along +x, one tip magnet, a uniform field along +y,
# strong mass damping: each design settles within the run. solver.max_iterations = 1 (no step halving)
# cannot follow the field's turn and stops with a simulation error (a failing design).
SCENE = """name: mpi-cantilever
time_step: 0.02
duration: 0.6
gravity: [0, 0, 0]
emns: {type: uniform, field: [0.0, 0.02, 0.0]}
solver: {max_iterations: 25, max_halvings: 0}
instrument:
  base: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
  damping: {rayleigh_stiffness: 0.01, rayleigh_mass: 20.0}
  segments:
    - {length: 0.02, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, elements: 4}
    - {length: 0.034, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, node_density: 150}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
"""
INPUTS = "t,bx,by,bz,insertion_speed\n0,0.02,0,0,0\n0.3,0,0.02,0,0\n0.6,-0.0141,0.0141,0,0\n"

# Columns and keys that hold the wall-clock time of a run: the only numbers that may differ between runs.
WALL_COLUMNS = {"wall_time", "steps_per_second"}
WALL_KEYS = {"wall_time", "steps_per_second", "real_time_factor", "wall_time_s", "jobs"}

running = []  # process groups started by this case


def start(command, **kwargs):
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True, **kwargs)
    running.append(process)
    return process


def stop_all():
    for process in running:
        if process.poll() is None:
            try:
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        # Children of mpirun that outlived it would still be in its process group.
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def run(command, timeout=90, env=None):
    process = start(command, env=env)
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        output, _ = process.communicate()
        raise AssertionError(f"timed out after {timeout} s: {' '.join(map(str, command))}\n{output}")
    return process.returncode, output


def mpi_environment():
    env = dict(os.environ)
    # Containers often forbid the cross-memory attach that the shared-memory transport tries first.
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    # In a sanitized build, leak checking is off under mpirun: Open MPI's components (loaded with dlopen and
    # unloaded before LeakSanitizer reports) keep start-up allocations that it can only show as "unknown module",
    # so no suppression can name them. Address and undefined-behaviour checks stay on; the same sweeps and fits
    # run leak-checked without MPI in test_sweep and test_identify.
    asan = env.get("ASAN_OPTIONS", "")
    env["ASAN_OPTIONS"] = f"{asan}:detect_leaks=0" if asan else "detect_leaks=0"
    return env


def mpirun(args, ranks):
    command = [args.mpirun, "-n", str(ranks), "--oversubscribe"]
    if os.geteuid() == 0:
        command.append("--allow-run-as-root")  # CI runs as root
    return command


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def table_without_wall_times(path):
    rows = list(csv.reader(io.StringIO(Path(path).read_text())))
    keep = [i for i, name in enumerate(rows[0]) if name not in WALL_COLUMNS]
    return [[row[i] for i in keep] for row in rows]


def json_without_wall_times(path):
    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in WALL_KEYS}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return strip(json.loads(Path(path).read_text()))


def same_design_folders(a, b, folders):
    """Every file of every design folder equal byte for byte (summary.json: apart from the wall times)."""
    for folder in folders:
        names_a = sorted(p.name for p in (a / folder).iterdir())
        names_b = sorted(p.name for p in (b / folder).iterdir())
        check(names_a == names_b, f"{folder}: files {names_a} vs {names_b}")
        for name in names_a:
            if name == "summary.json":
                check(json_without_wall_times(a / folder / name) == json_without_wall_times(b / folder / name),
                      f"{folder}/summary.json differs")
            else:
                check((a / folder / name).read_bytes() == (b / folder / name).read_bytes(),
                      f"{folder}/{name} differs")


def write_inputs(work):
    (work / "scene.yaml").write_text(SCENE)
    (work / "inputs.csv").write_text(INPUTS)


SWEEP_SET = ["--set", "instrument.segments[1].length=0.014,0.024,0.034,0.044",
             "--set", "solver.max_iterations=25,1"]


def sweep_command(args, work, out, *extra):
    return [args.mcrsim, "sweep", str(work / "scene.yaml"), *SWEEP_SET, "--inputs", str(work / "inputs.csv"),
            "--no-plot", "--quiet", "--out", str(out), *extra]


def design_folders(table):
    rows = list(csv.DictReader(io.StringIO(Path(table).read_text())))
    return rows


def case_sweep_equals_serial(args, work):
    write_inputs(work)
    status, output = run(sweep_command(args, work, work / "serial"))
    check(status == 3, f"the serial sweep has failed designs and exits with 3, got {status}\n{output}")
    status, output = run(mpirun(args, 2) + sweep_command(args, work, work / "mpi"), env=mpi_environment())
    check(status == 3, f"mpirun -n 2 sweep: exit status 3 (failed designs), got {status}\n{output}")
    rows = design_folders(work / "mpi" / "sweep.csv")
    check(len(rows) == 8, f"8 designs in sweep.csv, got {len(rows)}")
    # The designs with one Newton iteration and no step cuts fail with their reason; the others finish.
    for row in rows:
        failing = row["solver.max_iterations"] == "1"
        check(row["status"] == ("failed" if failing else "finished"), f"{row['folder']}: {row['status']}")
        check((row["error"] != "") == failing, f"{row['folder']}: error '{row['error']}'")
        if not failing:
            check(int(row["steps"]) == 30, f"{row['folder']}: {row['steps']} steps")
    check(table_without_wall_times(work / "serial" / "sweep.csv") == table_without_wall_times(work / "mpi" / "sweep.csv"),
          "sweep.csv differs between one process and mpirun -n 2")
    same_design_folders(work / "serial", work / "mpi", [r["folder"] for r in rows])
    # The designs differ, so equal files compare different runs.
    tips = {r["tip_x"] for r in rows if r["status"] == "finished"}
    check(len(tips) == 4, f"four different finished designs, got tips {tips}")


def case_shards_merge_to_one_run(args, work):
    write_inputs(work)
    status, output = run(sweep_command(args, work, work / "one"))
    check(status == 3, f"serial sweep: {status}\n{output}")
    # Shard 1 of 3 under mpirun, the others as plain processes (as job-array tasks), all into one folder.
    status, output = run(mpirun(args, 2) + sweep_command(args, work, work / "sharded", "--shard", "1/3"),
                         env=mpi_environment())
    check(status == 3, f"shard 1/3 under mpirun: {status}\n{output}")
    for k in (2, 3):
        status, output = run(sweep_command(args, work, work / "sharded", "--shard", f"{k}/3"))
        check(status in (0, 3), f"shard {k}/3: {status}\n{output}")
    check(not (work / "sharded" / "sweep.csv").exists(), "a shard writes its own table, not sweep.csv")
    status, output = run([args.mcrsim, "sweep-merge", str(work / "sharded"), "--no-plot", "--quiet"])
    check(status == 0, f"sweep-merge: {status}\n{output}")
    check(table_without_wall_times(work / "one" / "sweep.csv") == table_without_wall_times(work / "sharded" / "sweep.csv"),
          "the merged shards' sweep.csv differs from one run's")
    same_design_folders(work / "one", work / "sharded", [r["folder"] for r in design_folders(work / "one" / "sweep.csv")])
    # An incomplete set is refused with the missing shard named, and nothing is written.
    (work / "two").mkdir()
    shutil.copy(work / "sharded" / "sweep-shard-1-of-3.csv", work / "two")
    shutil.copy(work / "sharded" / "sweep-shard-3-of-3.csv", work / "two")
    status, output = run([args.mcrsim, "sweep-merge", str(work / "two"), "--no-plot"])
    check(status == 2 and "missing: 2" in output, f"incomplete shards: status {status}\n{output}")
    check(not (work / "two" / "sweep.csv").exists(), "no sweep.csv from an incomplete set")


def case_identify_equals_serial(args, work):
    write_inputs(work)
    # The experiment: the scene itself (distal modulus 40 MPa); the fit starts 30 % off.
    status, output = run([args.mcrsim, "run", str(work / "scene.yaml"), "--inputs", str(work / "inputs.csv"),
                          "--out", str(work / "truth"), "--quiet"])
    check(status == 0, f"mcrsim run: {status}\n{output}")
    identify = [args.mcrsim, "identify", str(work / "scene.yaml"), "--inputs", str(work / "inputs.csv"),
                "--experiment", str(work / "truth" / "tip.csv"), "--fit", "instrument.segments[1].young_modulus",
                "--start", "52e6", "--max-iterations", "3", "--resample", "0.06", "--jobs", "1", "--quiet"]
    status, output = run(identify + ["--out", str(work / "serial.json")])
    check(status == 0, f"serial identify: {status}\n{output}")
    status, output = run(mpirun(args, 2) + identify + ["--out", str(work / "mpi.json")], env=mpi_environment())
    check(status == 0, f"mpirun -n 2 identify: {status}\n{output}")
    serial = json_without_wall_times(work / "serial.json")
    distributed = json_without_wall_times(work / "mpi.json")
    check(serial == distributed, f"the fits differ:\n{serial}\n{distributed}")
    fitted = serial["parameters"][0]["value"]
    check(abs(fitted / 40e6 - 1) < abs(52e6 / 40e6 - 1), f"the fit moved towards 40 MPa: {fitted}")
    check(serial["simulations"] >= 3, f"several candidates simulated: {serial['simulations']}")


def children_of(pid):
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            parent = int(stat[stat.rindex(")") + 2:].split()[1])
        except (OSError, ValueError):
            continue
        if parent == pid:
            found.append(int(entry.name))
    return found


def rank_of(pid):
    try:
        environ = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    except OSError:
        return None
    for item in environ:
        if item.startswith(b"OMPI_COMM_WORLD_RANK="):
            return int(item.split(b"=", 1)[1])
    return None


def case_dead_rank_fails_the_job(args, work):
    write_inputs(work)
    # Long designs (each tens of seconds on an idle machine), so that rank 1 is killed in the middle of one.
    command = mpirun(args, 2) + [args.mcrsim, "sweep", str(work / "scene.yaml"),
                                 "--set", "instrument.segments[1].length=0.014,0.024,0.034,0.044",
                                 "--inputs", str(work / "inputs.csv"), "--duration", "3000", "--no-plot", "--quiet",
                                 "--out", str(work / "out")]
    process = start(command, env=mpi_environment())
    victim = None
    deadline = time.monotonic() + 30
    while victim is None and time.monotonic() < deadline and process.poll() is None:
        pending = children_of(process.pid)
        for pid in pending:
            pending.extend(children_of(pid))
            if rank_of(pid) == 1:
                victim = pid
                break
        time.sleep(0.2)
    check(victim is not None, "found rank 1's process under mpirun")
    time.sleep(1.0)  # rank 1 is now running a design
    os.kill(victim, signal.SIGKILL)
    try:
        output, _ = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        raise AssertionError("mpirun did not end within 60 s of rank 1's death")
    check(process.returncode != 0, f"mpirun fails when a rank dies, got status {process.returncode}\n{output}")
    check("rank 1" in output and ("signal 9" in output or "Killed" in output),
          f"mpirun names the dead rank and its signal:\n{output}")
    check(not (work / "out" / "sweep.csv").exists(), "no sweep.csv from a job that lost a rank")
    print(output.strip())


CASES = {
    "sweep_equals_serial": case_sweep_equals_serial,
    "shards_merge_to_one_run": case_shards_merge_to_one_run,
    "identify_equals_serial": case_identify_equals_serial,
    "dead_rank_fails_the_job": case_dead_rank_fails_the_job,
}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument("--mcrsim", required=True)
    parser.add_argument("--mpirun", default="")
    parser.add_argument("--with-mpi", default="OFF")
    args = parser.parse_args()
    if not args.mpirun or not shutil.which(args.mpirun):
        print("SKIPPED: no mpirun found (install Debian's openmpi-bin and libopenmpi-dev, then reconfigure)")
        return SKIP
    if args.with_mpi.upper() not in ("ON", "1", "TRUE", "YES"):
        print("SKIPPED: this build has no MPI (MCRSIM_WITH_MPI is OFF; install libopenmpi-dev and reconfigure)")
        return SKIP
    work = Path(tempfile.mkdtemp(prefix=f"mcrsim_mpi_{args.case}_"))
    started = time.monotonic()
    try:
        CASES[args.case](args, work)
    except AssertionError as error:
        print(f"FAILED {args.case}: {error}")
        return 1
    finally:
        stop_all()
        shutil.rmtree(work, ignore_errors=True)
    print(f"passed {args.case} in {time.monotonic() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
