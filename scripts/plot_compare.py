#!/usr/bin/env python3
"""Plots of a tip comparison written by `mcrsim compare --plot DIR`.

Reads DIR/bins.csv and DIR/waypoints.csv and writes DIR/trajectory.png (experiment and simulation tip
paths, way-points marked) and DIR/errors.png (position and angle error over the simulation time, with
their means). Exit status 3 means matplotlib cannot be imported.
"""
import csv
import sys
from pathlib import Path


def read_rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def main(argv):
    if len(argv) != 2:
        print("usage: plot_compare.py DIR", file=sys.stderr)
        return 2
    folder = Path(argv[1])
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"matplotlib is not available ({e}); install python3-matplotlib", file=sys.stderr)
        return 3

    bins = read_rows(folder / "bins.csv")
    waypoints = read_rows(folder / "waypoints.csv")
    if not bins:
        print(f"{folder / 'bins.csv'} has no rows", file=sys.stderr)
        return 1
    col = lambda rows, key: [r[key] for r in rows]
    mm = lambda values: [1e3 * v for v in values]
    wp_bins = [bins[int(w["bin"])] for w in waypoints]

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(mm(col(bins, "experiment_x")), mm(col(bins, "experiment_y")), "-", lw=2, label="experiment")
    ax.plot(mm(col(bins, "simulation_x")), mm(col(bins, "simulation_y")), "-", lw=2, label="simulation")
    if wp_bins:
        ax.plot(mm(col(wp_bins, "experiment_x")), mm(col(wp_bins, "experiment_y")), "o", color="tab:green",
                label="way-points (experiment)")
        ax.plot(mm(col(wp_bins, "simulation_x")), mm(col(wp_bins, "simulation_y")), "o", color="tab:red",
                label="way-points (simulation)")
        for i, b in enumerate(wp_bins, start=1):
            ax.annotate(str(i), (1e3 * b["simulation_x"], 1e3 * b["simulation_y"]), textcoords="offset points",
                        xytext=(5, 5))
    ax.set_aspect("equal", "datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("tip trajectory")
    ax.legend(loc="best", frameon=False)
    fig.tight_layout()
    fig.savefig(folder / "trajectory.png", dpi=120)
    plt.close(fig)

    t = col(bins, "simulation_time")
    fig, (ax_p, ax_a) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for ax, key, unit in ((ax_p, "position_error_mm", "mm"), (ax_a, "angle_error_deg", "deg")):
        values = col(bins, key)
        mean = sum(values) / len(values)
        ax.plot(t, values, "-", lw=2)
        ax.axhline(mean, ls="--", color="k", label=f"mean {mean:.1f} {unit}")
        if waypoints:
            ax.plot(col(waypoints, "simulation_time"), col(waypoints, key), "o", color="tab:red",
                    label="way-points")
        ax.set_ylabel(f"error ({unit})")
        ax.legend(loc="best", frameon=False)
    ax_a.set_xlabel("simulation time (s)")
    fig.tight_layout()
    fig.savefig(folder / "errors.png", dpi=120)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
