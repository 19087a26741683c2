#!/usr/bin/env python3
"""Plots of one mcrsim run folder.

Usage: plot_run.py RUN_DIR [--centerline NAME_centerline.csv] [--mesh NAME.stl]

Reads tip.csv, shapes.csv, inputs_applied.csv, advancer.csv and contacts.csv from RUN_DIR and writes beside
them:
  tip_trajectory.png  the tip path and instrument snapshots in two views, over the anatomy when its
                      centerline and mesh (from `mcrsim anatomy NAME --out DIR`, metres) are given: the
                      lumen's silhouette for vessels, the walls cut at the instrument's height for flat
                      phantoms;
  time_series.png     desired field, inserted length, advancer force and contact forces over time, and the
                      coil currents (with the steps a current limit cut short shaded) when the run's eMNS
                      has coils (currents.csv).
"""
import json
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def read(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return np.atleast_1d(data)


def views(shapes):
    """Two orthogonal views: frontal and lateral when the instrument runs mostly along z (vessels),
    else top and side (planar phantoms)."""
    extent = {a: np.ptp(shapes[a]) for a in ("x", "y", "z")}
    if extent["z"] >= max(extent["x"], extent["y"]):
        return [("x", "z", "frontal view (x-z)"), ("y", "z", "lateral view (y-z)")]
    return [("x", "y", "top view (x-y)"), ("x", "z", "side view (x-z)")]


def draw_lumen(ax, centerline, a, b):
    """The lumen's silhouette in a view: the union of the centerline's spheres, projected."""
    circles = [Circle((p[a] * 1e3, p[b] * 1e3), p["radius"] * 1e3) for p in centerline[::2]]
    ax.add_collection(PatchCollection(circles, facecolor="#d9d4cc", edgecolor="none", zorder=0))
    for name in np.unique(centerline["branch"]):
        c = centerline[centerline["branch"] == name]
        ax.plot(c[a] * 1e3, c[b] * 1e3, color="#a59f95", lw=0.6, ls="--", zorder=1)


def read_stl(path):
    """Triangles (n, 3, 3) of a binary STL."""
    data = Path(path).read_bytes()
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data, dtype=record, count=count, offset=84)["v"].astype(float)


def draw_walls(ax, triangles, a, b, height):
    """The walls of a flat phantom in the top view: the triangles cut by the plane z = height."""
    axis = {"x": 0, "y": 1, "z": 2}
    z = triangles[:, :, 2] - height
    segments = []
    for tri, d in zip(triangles, z):
        points = []
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if (d[i] < 0) != (d[j] < 0):
                f = d[i] / (d[i] - d[j])
                points.append(tri[i] + f * (tri[j] - tri[i]))
        if len(points) == 2:
            segments.append(points)
    for p, q in segments:
        ax.plot([p[axis[a]] * 1e3, q[axis[a]] * 1e3], [p[axis[b]] * 1e3, q[axis[b]] * 1e3], color="#6b655c", lw=1.0,
                zorder=1)


def flat(triangles):
    return triangles is not None and np.ptp(triangles[:, :, 2]) < 0.1 * np.ptp(triangles[:, :, 0])


def trajectory(run, tip, shapes, centerline, triangles):
    steps = np.unique(shapes["step"])
    picks = steps[np.linspace(0, len(steps) - 1, min(8, len(steps))).astype(int)]
    fig, axes = plt.subplots(1, 2, figsize=(12, 7))
    for ax, (a, b, title) in zip(axes, views(shapes)):
        if flat(triangles):
            if b == "y":
                draw_walls(ax, triangles, a, b, np.median(tip["z"]))
            else:
                ax.axhspan(triangles[:, :, 2].min() * 1e3, triangles[:, :, 2].max() * 1e3, color="#d9d4cc", zorder=0)
        elif centerline is not None:
            draw_lumen(ax, centerline, a, b)
        for i, step in enumerate(picks):
            s = shapes[shapes["step"] == step]
            ax.plot(s[a] * 1e3, s[b] * 1e3, color=plt.cm.viridis(i / max(1, len(picks) - 1)), lw=1.6, zorder=3,
                    label=f"t = {s['t'][0]:.1f} s")
        ax.plot(tip[a] * 1e3, tip[b] * 1e3, "k:", lw=0.9, zorder=4, label="tip path")
        ax.plot(tip[a][-1] * 1e3, tip[b][-1] * 1e3, "ro", ms=4, zorder=5, label="final tip")
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
        ax.set_title(title)
        # Frame the anatomy (else the inside of the instrument): the part outside the body can be long.
        if triangles is not None:
            axis = {"x": 0, "y": 1, "z": 2}
            frame_a, frame_b = triangles[:, :, axis[a]].ravel(), triangles[:, :, axis[b]].ravel()
        elif centerline is not None:
            frame_a, frame_b = centerline[a], centerline[b]
        else:
            frame_a, frame_b = np.append(shapes[a], tip[a]), np.append(shapes[b], tip[b])
        margin = 0.05 * max(np.ptp(frame_a), np.ptp(frame_b), 1e-3) + 0.005
        ax.set_xlim((frame_a.min() - margin) * 1e3, (frame_a.max() + margin) * 1e3)
        ax.set_ylim((frame_b.min() - margin) * 1e3, (frame_b.max() + margin) * 1e3)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(run / "tip_trajectory.png", dpi=120)
    plt.close(fig)


def draw_currents(ax, currents, limit):
    """Each coil's current over time; the steps a limit cut short shaded, the limits dashed."""
    coils = [n for n in currents.dtype.names if n.startswith("i") and n[1:].isdigit()]
    for n in coils:
        ax.plot(currents["t"], currents[n], lw=1.0, label=f"coil {n[1:]}")
    saturated = currents["saturated"] > 0
    if saturated.any():
        ax.fill_between(currents["t"], 0, 1, where=saturated, transform=ax.get_xaxis_transform(), color="#e6a0a0",
                        alpha=0.5, step="mid", label="saturated")
    if limit:
        for sign in (1, -1):
            ax.axhline(sign * limit, color="#8a2c2c", lw=0.8, ls="--")
    ax.set_ylabel("coil current [A]")
    ax.legend(fontsize=8, ncol=min(4, len(coils) + 1))


def time_series(run, inputs, advancer, contacts, currents=None, limit=None):
    panels = 5 if currents is not None else 4
    fig, axes = plt.subplots(panels, 1, figsize=(9, 2.5 * panels), sharex=True)
    for c in ("bx", "by", "bz"):
        axes[0].plot(inputs["t"], inputs[c] * 1e3, label=c)
    axes[0].plot(inputs["t"], np.sqrt(inputs["bx"] ** 2 + inputs["by"] ** 2 + inputs["bz"] ** 2) * 1e3, "k--", lw=0.8,
                 label="|b|")
    axes[0].set_ylabel("desired field [mT]")
    axes[0].legend(fontsize=8, ncol=4)
    axes[1].plot(advancer["t"], advancer["inserted_length"] * 1e3)
    axes[1].set_ylabel("inserted length [mm]")
    axes[2].plot(advancer["t"], advancer["advancer_force"] * 1e3)
    axes[2].set_ylabel("advancer force [mN]")
    t = advancer["t"]
    total = np.zeros_like(t)
    largest = np.zeros_like(t)
    if contacts.size and "t" in (contacts.dtype.names or ()):
        index = np.searchsorted(t, contacts["t"] - 1e-9)
        index = np.clip(index, 0, len(t) - 1)
        np.add.at(total, index, contacts["normal_force"])
        np.maximum.at(largest, index, contacts["normal_force"])
    axes[3].plot(t, total * 1e3, label="sum of normal forces")
    axes[3].plot(t, largest * 1e3, label="largest contact")
    axes[3].set_ylabel("contact force [mN]")
    axes[3].legend(fontsize=8)
    if currents is not None:
        draw_currents(axes[4], currents, limit)
    axes[-1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(run / "time_series.png", dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir")
    parser.add_argument("--centerline", help="NAME_centerline.csv of the anatomy (branch,name,s,x,y,z,radius)")
    parser.add_argument("--mesh", help="NAME.stl of the anatomy (binary, metres)")
    args = parser.parse_args()
    run = Path(args.run_dir)
    centerline = None
    if args.centerline:
        centerline = np.genfromtxt(args.centerline, delimiter=",", names=True, dtype=None, encoding="utf-8")
    tip = read(run / "tip.csv")
    shapes = read(run / "shapes.csv")
    triangles = read_stl(args.mesh) if args.mesh else None
    trajectory(run, tip, shapes, centerline, triangles)
    contacts_file = run / "contacts.csv"
    contacts = read(contacts_file) if contacts_file.stat().st_size > 60 else np.zeros(0)
    currents, limit = None, None
    if (run / "currents.csv").exists():
        currents = read(run / "currents.csv")
        summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
        emns = summary.get("emns", "")
        if "limit " in emns:
            limit = float(emns.split("limit ")[1].split(" A")[0])
    time_series(run, read(run / "inputs_applied.csv"), read(run / "advancer.csv"), contacts, currents, limit)


if __name__ == "__main__":
    main()
