#!/usr/bin/env python3
"""The paper's plots of one experiment run, from the example's CSV log and snapshot file.

  plot_experiment.py --csv DIR/name.csv --snapshots DIR/name.snapshots.json --out DIR/name
                     --kind planar|lwr [--title T] [--threshold T] [--f-engage F --f-disengage F]

Writes
  <out>_level_set.png   level set f of the end effector vs time (Figs. 3a, 5a, 6), the
                        clearance to the true surface below it, engaged spans shaded
  <out>_x.png           end-effector x vs its desired x (Figs. 3b, 5b); for the LWR the tool
                        and the operator's hand, x, y and z
  <out>_user_force.png  magnitude of the operator's force vs time (Fig. 7; LWR only)
  <out>_snapshots.png   the arm, the constraint points and the constraint surface (zero level
                        set of the field, from the grid the example evaluated) at each snapshot
                        instant (Figs. 2, 4): x-y for the planar runs, 3D for the LWR

Snapshot file: see diagrams/experiments/experiment_runner.h.
"""
import argparse
import base64
import csv
import json
import sys
import zlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(v) for v in row] for row in reader if row]
    data = np.array(rows) if rows else np.zeros((0, len(header)))
    return {name: data[:, i] for i, name in enumerate(header)}


def need(columns, name, path):
    if name not in columns:
        sys.exit(f"plot_experiment.py: {path} has no column '{name}' (it has {sorted(columns)})")
    return columns[name]


def shade_engaged(ax, t, engaged):
    if len(t) == 0:
        return
    on = engaged > 0.5
    start = None
    for i, e in enumerate(on):
        if e and start is None:
            start = t[i]
        if (not e or i == len(on) - 1) and start is not None:
            ax.axvspan(start, t[i], color="tab:green", alpha=0.08, lw=0)
            start = None


def plot_level_set(c, args, path):
    t = need(c, "t", args.csv)
    f = need(c, "level_set", args.csv)
    clearance = need(c, "clearance", args.csv)
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 5.5))
    ax = axes[0]
    shade_engaged(ax, t, need(c, "engaged", args.csv))
    ax.plot(t, f, lw=1.0, label="level set f (controller's field)")
    if "level_set_true" in c and args.kind == "lwr":
        ax.plot(t, c["level_set_true"], lw=0.8, alpha=0.7, label="f of the true surface")
    ax.axhline(0.0, color="k", lw=0.6)
    if args.f_engage is not None:
        ax.axhline(args.f_engage, color="tab:red", ls="--", lw=0.8, label="f_engage")
        ax.axhline(args.f_disengage, color="tab:purple", ls="--", lw=0.8, label="f_disengage")
    if args.threshold is not None and args.kind == "planar":
        ax.axhspan(-0.01 * args.threshold, 0.01 * args.threshold, color="tab:orange", alpha=0.2,
                   lw=0, label="|f| < 1 % T")
    ax.set_ylabel("level set f")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1]
    ax.plot(t, 1000.0 * clearance, lw=1.0, color="tab:brown")
    ax.set_ylabel("clearance to true surface (mm)")
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)
    if args.title:
        fig.suptitle(args.title + ": level set", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_x(c, args, path):
    t = need(c, "t", args.csv)
    if args.kind == "planar":
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 5.5))
        x, xd = need(c, "ee_x", args.csv), need(c, "ee_x_des", args.csv)
        axes[0].plot(t, xd, "--", lw=1.2, label="desired x")
        axes[0].plot(t, x, lw=1.0, label="end-effector x")
        axes[0].set_ylabel("x (m)")
        axes[0].legend(loc="upper right", fontsize=8)
        axes[1].plot(t, 1000.0 * (x - xd), lw=1.0, color="tab:red")
        axes[1].set_ylabel("x error (mm)")
        for ax in axes:
            ax.grid(True, alpha=0.3)
        axes[1].set_xlabel("time (s)")
    else:
        fig, ax = plt.subplots(1, 1, figsize=(8, 4))
        shade_engaged(ax, t, need(c, "engaged", args.csv))
        for axis, colour in (("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")):
            ax.plot(t, need(c, "ee_" + axis, args.csv), color=colour, lw=1.0, label="tool " + axis)
        ax.plot(t, need(c, "ee_x_des", args.csv), "--", color="tab:blue", lw=0.9,
                label="hand x (operator)")
        ax.set_ylabel("position (m)")
        ax.set_xlabel("time (s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    if args.title:
        fig.suptitle(args.title + ": x vs desired x", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_force(c, args, path):
    t = need(c, "t", args.csv)
    fig, ax = plt.subplots(1, 1, figsize=(8, 3.5))
    shade_engaged(ax, t, need(c, "engaged", args.csv))
    ax.plot(t, need(c, "user_force", args.csv), lw=1.0, color="tab:red")
    ax.set_ylabel("user force (N)")
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)
    if args.title:
        fig.suptitle(args.title + ": magnitude of the user's force", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def grid_axes(grid):
    lo, hi, n = grid["lower"], grid["upper"], grid["counts"]
    return [np.linspace(lo[i], hi[i], n[i]) if n[i] > 1 else np.array([lo[i]]) for i in range(3)]


def grid_values(grid):
    """f at every node of a snapshot's grid (x fastest): its compact "f_zlib" (the int32
    differences of round(f * scale), zlib, base64; NaN at "null_at") or plain "f" numbers."""
    if "f" in grid:
        return np.array(grid["f"], dtype=float)
    c = grid["f_zlib"]
    d = np.frombuffer(zlib.decompress(base64.b64decode(c["data"])), dtype="<i4")
    f = np.cumsum(d.astype(np.int64)) / c["scale"]
    f[np.array(c["null_at"], dtype=int)] = np.nan
    return f


def zero_height_field(grid):
    """For each (x, y) column of a 3D grid: the z of the topmost sign change of f (NaN if none)."""
    xs, ys, zs = grid_axes(grid)
    f = grid_values(grid).reshape(len(zs), len(ys), len(xs))  # [z][y][x]
    height = np.full((len(ys), len(xs)), np.nan)
    for k in range(len(zs) - 1, 0, -1):
        upper, lower = f[k], f[k - 1]
        crossing = np.isnan(height) & (upper > 0) & (lower <= 0)
        w = np.where(crossing, upper / np.where(upper - lower == 0, 1, upper - lower), 0.0)
        height = np.where(crossing, zs[k] - w * (zs[k] - zs[k - 1]), height)
    return xs, ys, height


def plot_snapshots(snap, args, path):
    shots = snap["snapshots"]
    if not shots:
        return
    if args.kind == "planar":
        fig, axes = plt.subplots(1, len(shots), figsize=(6 * len(shots), 4.8), squeeze=False)
        for ax, s in zip(axes[0], shots):
            xs, ys, _ = grid_axes(s["grid"])
            f = grid_values(s["grid"]).reshape(len(ys), len(xs))
            ax.contourf(xs, ys, f, levels=[f.min() - 1, 0.0], colors=["tab:red"], alpha=0.15)
            ax.contour(xs, ys, f, levels=[0.0], colors=["tab:red"], linewidths=1.5)
            pts = np.array(s["points"])
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], ".", ms=3, color="k", label="constraint points")
            links = np.array(s["links"])
            ax.plot(links[:, 0], links[:, 1], "-o", lw=3, ms=5, color="tab:blue", label="robot")
            ax.plot([], [], color="tab:red", label="constraint surface f = 0")
            ax.set_aspect("equal")
            ax.set_xlim(xs[0], xs[-1])
            ax.set_ylim(ys[0], ys[-1])
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            ax.set_title(f"t = {s['t']:.2f} s")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="lower left", fontsize=7)
    else:
        from mpl_toolkits.mplot3d import Axes3D  # noqa: F401

        fig = plt.figure(figsize=(6.5 * len(shots), 5.5))
        for i, s in enumerate(shots):
            ax = fig.add_subplot(1, len(shots), i + 1, projection="3d")
            xs, ys, h = zero_height_field(s["grid"])
            X, Y = np.meshgrid(xs, ys)
            ax.plot_surface(X, Y, np.ma.masked_invalid(h), color="tab:red", alpha=0.35,
                            linewidth=0, antialiased=True)
            pts = np.array(s["true_points"])
            if len(pts):
                ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1, color="k", alpha=0.4,
                           label="phantom surface points")
            links = np.array(s["links"])
            ax.plot(links[:, 0], links[:, 1], links[:, 2], "-o", lw=3, ms=4, color="tab:blue",
                    label="robot")
            tool = s["tool"]
            ax.scatter([tool[0]], [tool[1]], [tool[2]], s=30, color="tab:orange", label="tool")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            ax.set_zlabel("z (m)")
            ax.set_title(f"t = {s['t']:.2f} s")
            ax.legend(loc="upper left", fontsize=7)
    if args.title:
        fig.suptitle(args.title + ": robot, constraint points and surface", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", required=True)
    parser.add_argument("--snapshots", required=True)
    parser.add_argument("--out", required=True, help="output path prefix")
    parser.add_argument("--kind", choices=["planar", "lwr"], required=True)
    parser.add_argument("--title", default="")
    parser.add_argument("--threshold", type=float, default=None)
    parser.add_argument("--f-engage", type=float, default=None)
    parser.add_argument("--f-disengage", type=float, default=None)
    args = parser.parse_args()

    columns = read_csv(args.csv)
    with open(args.snapshots) as f:
        snap = json.load(f)
    plot_level_set(columns, args, args.out + "_level_set.png")
    plot_x(columns, args, args.out + "_x.png")
    if args.kind == "lwr":
        plot_force(columns, args, args.out + "_user_force.png")
    plot_snapshots(snap, args, args.out + "_snapshots.png")


if __name__ == "__main__":
    main()
