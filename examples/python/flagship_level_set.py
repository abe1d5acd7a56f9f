#!/usr/bin/env python3
"""The flagship (the LWR phantom experiment, paper §IV.B) from Python: run it with a dict config
and plot the level set f at the tool, with the engage and disengage levels, with matplotlib.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/flagship_level_set.py \\
        --duration 10 --out out/python
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dac  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--latency", type=float, default=0.0, help="tracker latency (s)")
    parser.add_argument("--out", default="out/python", help="output folder")
    args = parser.parse_args()

    config = {"run": {"duration": args.duration}, "sensor": {"latency": args.latency}}
    run = dac.run_experiment("lwr_phantom", config)
    columns = run["columns"]
    log = run["log"]
    t = log[:, columns.index("t")]
    level_set = log[:, columns.index("level_set")]
    engaged = log[:, columns.index("engaged")]
    summary = run["summary"]
    levels = dac.default_config("lwr_phantom")["controller"]

    os.makedirs(args.out, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, level_set, label="f at the tool")
    ax.axhline(levels["f_engage"], color="g", ls="--", label="engage")
    ax.axhline(levels["f_disengage"], color="r", ls="--", label="disengage")
    ax.fill_between(t, level_set.min(), level_set.max(), where=engaged > 0.5, color="k",
                    alpha=0.08, label="constrained")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("level set f")
    ax.set_title(f"LWR phantom from Python: min clearance {1e3 * summary['min_clearance_m']:.2f} mm")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path = os.path.join(args.out, "flagship_level_set.png")
    fig.savefig(path, dpi=120)
    print(f"min_clearance_m {summary['min_clearance_m']:.6g}  engages {len(summary['engage_times_s'])}"
          f"  samples {len(t)}  -> {path}")
    assert np.all(np.isfinite(level_set))


if __name__ == "__main__":
    main()
