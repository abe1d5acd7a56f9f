#!/usr/bin/env python3
"""The plots of a dac_campaign study, from its table and summary.

  plot_campaign.py --csv DIR/name.csv --summary DIR/name.summary.json --out DIR/name

Writes
  <out>_scatter.png      each metric (rows) against each parameter (columns), one point per
                         finished run; failed runs (an error or the failure rule) in red
  <out>_failure_map.png  over the spec's `map` parameters (the summary's "map"), else the two
                         most influential parameters (largest |Spearman| with the failure
                         metric in the summary), a grid of cells (a parameter with few
                         distinct values gets one cell per value; else 8 bins): left, the
                         fraction of each cell's runs that failed, with the run count; right,
                         the worst value of the failure metric in each cell. With one
                         parameter: the failure fraction and the metric along it
"""
import argparse
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def number(cell):
    try:
        return float(cell)
    except ValueError:
        return math.nan


def read_table(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [row for row in reader if row]
    return header, rows


def numeric_column(rows, index):
    """Numbers as they are; other values (e.g. strings) by their sorted position."""
    raw = [row[index] for row in rows]
    values = [number(v) for v in raw]
    if all(math.isnan(v) for v in values) and raw:
        levels = sorted(set(raw))
        return np.array([levels.index(v) for v in raw], dtype=float), levels
    return np.array(values), None


def edges(values, bins=8):
    distinct = np.unique(values[np.isfinite(values)])
    if len(distinct) <= bins:
        if len(distinct) == 1:
            return np.array([distinct[0] - 0.5, distinct[0] + 0.5]), distinct
        mids = (distinct[1:] + distinct[:-1]) / 2
        first = distinct[0] - (mids[0] - distinct[0])
        last = distinct[-1] + (distinct[-1] - mids[-1])
        return np.concatenate([[first], mids, [last]]), distinct
    return np.linspace(distinct[0], distinct[-1], bins + 1), None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--csv", required=True)
    p.add_argument("--summary", required=True)
    p.add_argument("--out", required=True)
    args = p.parse_args()

    header, rows = read_table(args.csv)
    with open(args.summary) as f:
        summary = json.load(f)
    # The table's order: run, point, replicate, seed, parameters, metrics, ok, error, wall_time_s.
    params = [h for h in header[4:] if h in summary["influence"]]
    metrics = header[4 + len(params):header.index("ok")]
    rule = summary["failure"]
    fmetric = rule["metric"]
    col = {name: i for i, name in enumerate(header)}
    ok = np.array([row[col["ok"]] == "1" for row in rows])
    fvalues = np.array([number(row[col[fmetric]]) for row in rows])
    if "below" in rule:
        failed = ~ok | (fvalues < rule["below"])
    else:
        failed = ~ok | (fvalues > rule["above"])
    title = f"{summary['name']} ({summary['scenario']}): {len(rows)} runs, {int(failed.sum())} failed"

    # Scatter grid.
    fig, axes = plt.subplots(len(metrics), len(params), squeeze=False,
                             figsize=(3.2 * len(params) + 1, 2.4 * len(metrics) + 1))
    for j, name in enumerate(params):
        x, levels = numeric_column(rows, col[name])
        for i, m in enumerate(metrics):
            ax = axes[i][j]
            y = np.array([number(row[col[m]]) for row in rows])
            ax.scatter(x[~failed], y[~failed], s=8, color="tab:blue", label="ok")
            ax.scatter(x[failed], y[failed], s=10, color="tab:red", label="failed")
            if levels is not None:
                ax.set_xticks(range(len(levels)))
                ax.set_xticklabels(levels, fontsize=7)
            if i == len(metrics) - 1:
                ax.set_xlabel(name)
            if j == 0:
                ax.set_ylabel(m, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(args.out + "_scatter.png", dpi=110)
    plt.close(fig)

    # Failure map over the two most influential parameters: the failure fraction per cell, and
    # the worst value of the failure metric per cell.
    ranked = sorted(params, key=lambda k: -(summary["influence"][k] or 0.0))
    if summary.get("map"):
        ranked = list(summary["map"]) + [k for k in ranked if k not in summary["map"]]
    limit = f"{fmetric} < {rule['below']}" if "below" in rule else f"{fmetric} > {rule['above']}"
    worst_of = np.nanmin if "below" in rule else np.nanmax
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), squeeze=False)
    ax, ax2 = axes[0]
    if len(ranked) >= 2:
        a, b = ranked[0], ranked[1]
        xa, la = numeric_column(rows, col[a])
        xb, lb = numeric_column(rows, col[b])
        ea, _ = edges(xa)
        eb, _ = edges(xb)
        total, _, _ = np.histogram2d(xa, xb, bins=[ea, eb])
        bad, _, _ = np.histogram2d(xa[failed], xb[failed], bins=[ea, eb])
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(total > 0, bad / total, np.nan)
        ia = np.clip(np.searchsorted(ea, xa, side="right") - 1, 0, len(ea) - 2)
        ib = np.clip(np.searchsorted(eb, xb, side="right") - 1, 0, len(eb) - 2)
        worst = np.full((len(ea) - 1, len(eb) - 1), np.nan)
        for i in range(len(ea) - 1):
            for k in range(len(eb) - 1):
                cell = fvalues[(ia == i) & (ib == k) & ok]
                if np.isfinite(cell).any():
                    worst[i, k] = worst_of(cell)
        panels = ((ax, frac, "failure fraction", "RdYlGn_r", 0.0, 1.0),
                  (ax2, worst, f"worst {fmetric}", "viridis", None, None))
        for axis, grid, label, cmap, lo, hi in panels:
            mesh = axis.pcolormesh(ea, eb, grid.T, cmap=cmap, vmin=lo, vmax=hi, shading="flat")
            fig.colorbar(mesh, ax=axis, label=label)
            for i in range(len(ea) - 1):
                for k in range(len(eb) - 1):
                    if total[i, k] > 0:
                        axis.text((ea[i] + ea[i + 1]) / 2, (eb[k] + eb[k + 1]) / 2,
                                  f"{int(total[i, k])}", ha="center", va="center", fontsize=7)
            if la is not None:
                axis.set_xticks(range(len(la)), la)
            if lb is not None:
                axis.set_yticks(range(len(lb)), lb)
            axis.set_xlabel(f"{a} (|rho| = {summary['influence'][a] or 0:.2f})")
            axis.set_ylabel(f"{b} (|rho| = {summary['influence'][b] or 0:.2f})")
        ax.set_title(f"failures ({limit} or error); runs per cell", fontsize=10)
        ax2.set_title(f"worst {fmetric} per cell", fontsize=10)
    else:
        a = ranked[0]
        xa, la = numeric_column(rows, col[a])
        ea, _ = edges(xa)
        total, _ = np.histogram(xa, bins=ea)
        bad, _ = np.histogram(xa[failed], bins=ea)
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(total > 0, bad / total, np.nan)
        ax.stairs(frac, ea, fill=True, alpha=0.6, color="tab:red")
        ax.set_ylim(0, 1)
        ax.set_xlabel(a)
        ax.set_ylabel("failure fraction")
        ax.set_title(f"failures ({limit} or error)", fontsize=10)
        ax2.scatter(xa[ok], fvalues[ok], s=8)
        ax2.set_xlabel(a)
        ax2.set_ylabel(fmetric)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(args.out + "_failure_map.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
