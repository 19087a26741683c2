#!/usr/bin/env python3
"""Reads a run folder's contacts.csv and advancer.csv and reports how its contact records obey Coulomb's law
and complementarity, the peak and median contact forces, and the axial force balance of the instrument.

    scripts/contact_report.py RUN_DIR --friction MU [--axis X Y Z] [--from T0] [--to T1]

Per record (force f, unit normal n, normal force f_n, friction coefficient mu):
  normal:     f_n = f . n                  (relative error above 1e-9 of |f| is a violation)
  Coulomb:    |f - (f.n) n| <= mu f.n      (more than 1e-9 of f_n above the cone is a violation)
  no pulling: f_n >= 0
  gap:        the record's end-of-step gap (absent in older files), reported as its range.
Force balance (with --axis, the entry's insertion direction): the sum of the contact forces along the axis against
the advancer force, both over the steps with contacts (quasi-static: the advancer force plus the axial contact
forces is the instrument's inertia and damping, small).
Standard library only.
"""
import argparse
import csv
import math
import statistics
import sys
from pathlib import Path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path)
    parser.add_argument("--friction", type=float, required=True)
    parser.add_argument("--axis", type=float, nargs=3)
    parser.add_argument("--from", dest="t0", type=float, default=-math.inf)
    parser.add_argument("--to", dest="t1", type=float, default=math.inf)
    args = parser.parse_args()
    mu = args.friction
    records = 0
    normal_bad = coulomb_bad = coulomb_clear = pulling = 0
    worst_ratio = 0.0
    gaps = []
    magnitudes = []
    per_step = {}
    with open(args.run / "contacts.csv", newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["t"])
            if t < args.t0 or t > args.t1:
                continue
            records += 1
            n = [float(row[k]) for k in ("nx", "ny", "nz")]
            force = [float(row[k]) for k in ("fx", "fy", "fz")]
            fn = float(row["normal_force"])
            norm_n = math.sqrt(sum(c * c for c in n))
            n = [c / norm_n for c in n]
            dot = sum(a * b for a, b in zip(force, n))
            size = math.sqrt(sum(c * c for c in force))
            tangential = math.sqrt(sum((a - dot * b) ** 2 for a, b in zip(force, n)))
            if abs(dot - fn) > 1e-9 * max(size, 1e-300):
                normal_bad += 1
            if fn < 0.0:
                pulling += 1
            if tangential > mu * fn + 1e-9 * max(fn, 1e-300):
                coulomb_bad += 1
            if tangential > (mu + 1e-3) * fn:
                coulomb_clear += 1
            if fn > 0.0:
                worst_ratio = max(worst_ratio, tangential / fn)
            if "gap" in row and row["gap"] != "":
                gaps.append(float(row["gap"]))
            magnitudes.append(size)
            step = per_step.setdefault(row["t"], [0.0, 0.0, 0.0, 0.0])
            for i in range(3):
                step[i] += force[i]
            step[3] += size
    print(f"records {records}: normal force != f.n: {normal_bad}; |f_t| > mu f_n: {coulomb_bad} "
          f"(largest |f_t|/f_n {worst_ratio:.4g}, mu {mu}; above mu + 1e-3: {coulomb_clear}); pulling: {pulling}")
    if gaps:
        print(f"end-of-step gaps of the records: {min(gaps):.3e} .. {max(gaps):.3e} m")
    if magnitudes:
        print(f"contact force per record: peak {max(magnitudes):.4g} N, median {statistics.median(magnitudes):.4g} N; "
              f"steps with contact {len(per_step)}, per-step total: peak {max(s[3] for s in per_step.values()):.4g} N, "
              f"median {statistics.median(s[3] for s in per_step.values()):.4g} N")
    advancer_file = args.run / "advancer.csv"
    if args.axis and advancer_file.exists() and per_step:
        axis = args.axis
        size = math.sqrt(sum(c * c for c in axis))
        axis = [c / size for c in axis]
        pushes, axial, residual = [], [], []
        with open(advancer_file, newline="") as f:
            for row in csv.DictReader(f):
                t = float(row["t"])
                if t < args.t0 or t > args.t1 or row["t"] not in per_step:
                    continue
                s = per_step[row["t"]]
                along = sum(a * b for a, b in zip(s[:3], axis))
                push = float(row["advancer_force"])
                pushes.append(push)
                axial.append(along)
                residual.append(push + along)
        if pushes:
            print(f"axial balance over {len(pushes)} steps: advancer force median {statistics.median(pushes):.4g} N "
                  f"(peak {max(pushes):.4g}); contact forces along the axis median {statistics.median(axial):.4g} N; "
                  f"advancer + axial contact: median {statistics.median(residual):.4g} N, "
                  f"largest |.| {max(abs(r) for r in residual):.4g} N")
    return 0


if __name__ == "__main__":
    sys.exit(main())
