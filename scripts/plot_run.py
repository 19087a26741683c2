#!/usr/bin/env python3
"""Plots of one mcrsim run folder: tip trajectory with instrument snapshots, and the inputs over time.

Usage: plot_run.py RUN_DIR   (reads tip.csv, shapes.csv, inputs_applied.csv; writes PNG files beside them)
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def main(run_dir):
    run = Path(run_dir)
    tip = read(run / "tip.csv")
    shapes = read(run / "shapes.csv")
    inputs = read(run / "inputs_applied.csv")

    steps = np.unique(shapes["step"])
    picks = steps[np.linspace(0, len(steps) - 1, min(8, len(steps))).astype(int)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, (a, b) in zip(axes, [("x", "y"), ("x", "z")]):
        for i, step in enumerate(picks):
            s = shapes[shapes["step"] == step]
            ax.plot(s[a] * 1e3, s[b] * 1e3, color=plt.cm.viridis(i / max(1, len(picks) - 1)), lw=1.5,
                    label=f"t = {s['t'][0]:.1f} s")
        ax.plot(tip[a] * 1e3, tip[b] * 1e3, "k:", lw=0.8, label="tip path")
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    axes[0].set_title("top view (x-y)")
    axes[1].set_title("side view (x-z)")
    fig.tight_layout()
    fig.savefig(run / "tip_trajectory.png", dpi=120)

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for c in ("bx", "by", "bz"):
        axes[0].plot(inputs["t"], inputs[c] * 1e3, label=c)
    axes[0].set_ylabel("desired field [mT]")
    axes[0].legend()
    for c in ("x", "y", "z"):
        axes[1].plot(tip["t"], tip[c] * 1e3, label=f"tip {c}")
    axes[1].set_ylabel("tip position [mm]")
    axes[1].set_xlabel("t [s]")
    axes[1].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(run / "field_and_tip.png", dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
