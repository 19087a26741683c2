#!/usr/bin/env python3
"""Side-by-side picture of a design sweep (Fig. 6 style): one panel per design with its recorded shapes in the
x-y plane, later shapes darker, and the tip path.

Usage: plot_sweep.py SWEEP_DIR   (reads sweep.csv and DESIGN/shapes.csv, DESIGN/tip.csv; writes sweep.png)
Exit status 2 when matplotlib is missing (the CSV files are untouched).
"""
import csv
import math
import sys
from pathlib import Path

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as error:  # the caller reports this and keeps the CSV files
    print(f"plot_sweep.py needs matplotlib and numpy ({error}); install Debian's python3-matplotlib", file=sys.stderr)
    sys.exit(2)

SWEEP_COLUMNS = {"status", "tip_x", "tip_y", "tip_z", "dir_x", "dir_y", "dir_z", "tip_angle_from_base",
                 "tip_path_length", "steps", "simulated_time", "wall_time", "steps_per_second", "folder", "error"}


def short(key):
    """instrument.segments[1].length -> segments[1].length: the first key rarely tells designs apart."""
    return key.split(".", 1)[1] if "." in key else key


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def main(sweep_dir):
    root = Path(sweep_dir)
    with open(root / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("sweep.csv has no designs", file=sys.stderr)
        return 1
    keys = [k for k in rows[0].keys() if k not in SWEEP_COLUMNS]

    designs = []
    for row in rows:
        design = root / row["folder"]
        designs.append((row, read(design / "shapes.csv"), read(design / "tip.csv")))
    # One square window for every panel, so that shapes compare at the same scale.
    xs = np.concatenate([np.atleast_1d(s["x"]) for _, s, _ in designs] + [np.atleast_1d(t["x"]) for _, _, t in designs])
    ys = np.concatenate([np.atleast_1d(s["y"]) for _, s, _ in designs] + [np.atleast_1d(t["y"]) for _, _, t in designs])
    half = 0.55 * max(xs.max() - xs.min(), ys.max() - ys.min(), 1e-3) * 1e3
    centre = (0.5 * (xs.max() + xs.min()) * 1e3, 0.5 * (ys.max() + ys.min()) * 1e3)

    count = len(rows)
    columns = min(count, 4)
    lines = math.ceil(count / columns)
    fig, axes = plt.subplots(lines, columns, figsize=(3.6 * columns, 3.9 * lines), squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    for ax, (row, shapes, tip) in zip(axes.flat, designs):
        steps = np.unique(np.atleast_1d(shapes["step"]))
        picks = steps[np.linspace(0, len(steps) - 1, min(6, len(steps))).astype(int)]
        for i, step in enumerate(picks):
            s = shapes[shapes["step"] == step]
            shade = 0.25 + 0.75 * i / max(1, len(picks) - 1)
            ax.plot(s["x"] * 1e3, s["y"] * 1e3, color=plt.cm.Blues(shade), lw=1.6)
        ax.plot(np.atleast_1d(tip["x"]) * 1e3, np.atleast_1d(tip["y"]) * 1e3, "k:", lw=0.8)
        label = "\n".join(f"{short(k)} = {row[k]}" for k in keys)
        angle = math.degrees(float(row["tip_angle_from_base"]))
        status = "" if row["status"] == "finished" else f"  [{row['status']}]"
        ax.set_title(f"{label}\ntip angle {angle:.1f} deg{status}", fontsize=8)
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("x [mm]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y [mm]")
    fig.suptitle("design sweep: recorded shapes (darker = later) and tip path", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(root / "sweep.png", dpi=120, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(1)
    sys.exit(main(sys.argv[1]))
