#!/usr/bin/env python3
"""Side-by-side picture of a design sweep (Fig. 6 style): one panel per design with its recorded shapes, later
shapes darker, and the tip path, over the anatomy's lumen when the sweep wrote anatomy_centerline.csv (a task
scene). The view is the plane of the two axes the shapes span most (x-y for the planar phantoms, x-z or y-z
for vessels).

Usage: plot_sweep.py SWEEP_DIR   (reads sweep.csv, DESIGN/shapes.csv, DESIGN/tip.csv and, if present,
                                  anatomy_centerline.csv; writes sweep.png)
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
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
except ImportError as error:  # the caller reports this and keeps the CSV files
    print(f"plot_sweep.py needs matplotlib and numpy ({error}); install Debian's python3-matplotlib", file=sys.stderr)
    sys.exit(2)

SWEEP_COLUMNS = {"status", "tip_x", "tip_y", "tip_z", "dir_x", "dir_y", "dir_z", "tip_angle_from_base",
                 "tip_path_length", "steps", "simulated_time", "wall_time", "steps_per_second", "target_reached",
                 "first_reached_time", "max_contact_force", "max_advancer_force", "folder", "error"}


def short(key):
    """instrument.segments[1].length -> segments[1].length: the first key rarely tells designs apart."""
    return key.split(".", 1)[1] if "." in key else key


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def draw_lumen(ax, centerline, a, b):
    """The lumen's silhouette in the view: the union of the centerline's spheres, projected."""
    circles = [Circle((p[a] * 1e3, p[b] * 1e3), p["radius"] * 1e3) for p in centerline[::2]]
    ax.add_collection(PatchCollection(circles, facecolor="#d9d4cc", edgecolor="none", zorder=0))
    for name in np.unique(centerline["branch"]):
        c = centerline[centerline["branch"] == name]
        ax.plot(c[a] * 1e3, c[b] * 1e3, color="#a59f95", lw=0.6, ls="--", zorder=1)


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
        if not (design / "shapes.csv").exists() or not (design / "tip.csv").exists():
            designs.append((row, None, None))  # a design that failed before its first step
            continue
        designs.append((row, read(design / "shapes.csv"), read(design / "tip.csv")))
    drawn = [(s, t) for _, s, t in designs if s is not None]
    if not drawn:
        print("no design has recorded shapes", file=sys.stderr)
        return 1
    centerline = None
    if (root / "anatomy_centerline.csv").exists():
        centerline = np.genfromtxt(root / "anatomy_centerline.csv", delimiter=",", names=True, dtype=None,
                                   encoding="utf-8")
    # The view: the two axes the shapes span most.
    extent = {k: np.ptp(np.concatenate([np.atleast_1d(s[k]) for s, _ in drawn])) for k in ("x", "y", "z")}
    a, b = sorted(sorted(extent, key=extent.get, reverse=True)[:2])
    # One square window for every panel, so that shapes compare at the same scale; with the anatomy, the
    # window holds the lumen and the tip paths (the part of the instrument still outside the body, on the
    # insertion line, is left to run out of the picture).
    xs = [np.atleast_1d(t[a]) for _, t in drawn]
    ys = [np.atleast_1d(t[b]) for _, t in drawn]
    if centerline is not None:
        xs.append(np.atleast_1d(centerline[a]))
        ys.append(np.atleast_1d(centerline[b]))
    else:
        xs += [np.atleast_1d(s[a]) for s, _ in drawn]
        ys += [np.atleast_1d(s[b]) for s, _ in drawn]
    xs, ys = np.concatenate(xs), np.concatenate(ys)
    half = 0.55 * max(xs.max() - xs.min(), ys.max() - ys.min(), 1e-3) * 1e3
    centre = (0.5 * (xs.max() + xs.min()) * 1e3, 0.5 * (ys.max() + ys.min()) * 1e3)

    count = len(rows)
    columns = min(count, 4)
    lines = math.ceil(count / columns)
    fig, axes = plt.subplots(lines, columns, figsize=(3.6 * columns, 3.9 * lines), squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    for ax, (row, shapes, tip) in zip(axes.flat, designs):
        if centerline is not None:
            draw_lumen(ax, centerline, a, b)
        if shapes is not None:
            steps = np.unique(np.atleast_1d(shapes["step"]))
            picks = steps[np.linspace(0, len(steps) - 1, min(6, len(steps))).astype(int)]
            for i, step in enumerate(picks):
                s = shapes[shapes["step"] == step]
                shade = 0.25 + 0.75 * i / max(1, len(picks) - 1)
                ax.plot(s[a] * 1e3, s[b] * 1e3, color=plt.cm.Blues(shade), lw=1.6, zorder=2)
            ax.plot(np.atleast_1d(tip[a]) * 1e3, np.atleast_1d(tip[b]) * 1e3, "k:", lw=0.8, zorder=3)
        label = "\n".join(f"{short(k)} = {row[k]}" for k in keys)
        angle = math.degrees(float(row["tip_angle_from_base"]))
        status = "" if row["status"] == "finished" else f"  [{row['status']}]"
        task = ""
        if row.get("target_reached"):
            reached = row["first_reached_time"]
            task = f"\ntarget {'reached' if row['target_reached'] == 'true' else 'not reached'}"
            task += f" (first at {float(reached):.2f} s)" if reached else ""
        ax.set_title(f"{label}\ntip angle {angle:.1f} deg{status}{task}", fontsize=8)
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(f"{a} [mm]")
    for ax in axes[:, 0]:
        ax.set_ylabel(f"{b} [mm]")
    over = " over the anatomy" if centerline is not None else ""
    fig.suptitle(f"design sweep: recorded shapes (darker = later) and tip path{over}", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(root / "sweep.png", dpi=120, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(1)
    sys.exit(main(sys.argv[1]))
