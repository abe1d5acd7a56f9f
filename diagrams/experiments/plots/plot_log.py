#!/usr/bin/env python3
"""Plots columns of a dac CSV log against time, one panel per --panel.

  plot_log.py --csv run.csv --out run.png --title "..." --panel "x_des,x:m" --panel "u:N"

A panel is "col1,col2,...[:unit]". The time column is "time" (VectorLogger) or "t".
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        columns = {name: [] for name in header}
        for row in reader:
            for name, value in zip(header, row):
                columns[name].append(float(value) if value not in ("", "nan") else float("nan"))
    return header, columns


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--csv", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--title", default="")
    parser.add_argument("--panel", action="append", required=True)
    args = parser.parse_args()

    header, columns = read_csv(args.csv)
    time_name = "time" if "time" in columns else "t"
    if time_name not in columns:
        sys.exit(f"plot_log.py: {args.csv} has no 'time' or 't' column (it has {header})")
    t = columns[time_name]
    fig, axes = plt.subplots(len(args.panel), 1, sharex=True, figsize=(8, 2.6 * len(args.panel)),
                             squeeze=False)
    for ax, panel in zip(axes[:, 0], args.panel):
        names, _, unit = panel.partition(":")
        for name in names.split(","):
            if name not in columns:
                sys.exit(f"plot_log.py: {args.csv} has no column '{name}' (it has {header})")
            ax.plot(t, columns[name], label=name, linewidth=1.2)
        ax.set_ylabel(unit or names)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)


if __name__ == "__main__":
    main()
