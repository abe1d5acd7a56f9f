#!/usr/bin/env python3
"""A small robustness campaign from Python, analysed with numpy: the planar arm under a tracker
latency and noise drawn by a Latin hypercube; which parameter moves the minimum clearance?

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/campaign_numpy.py \\
        --points 8 --out out/python/campaign
"""

import argparse

import numpy as np

import dac


def ranks(a):
    return np.argsort(np.argsort(a)).astype(float)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=8)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="out/python/campaign")
    args = parser.parse_args()

    spec = {
        "name": "latency_noise",
        "scenario": "planar_unknown",
        "base": {"run": {"duration": args.duration}},
        "parameters": {"sensor.latency": {"range": [0.0, 0.1]},
                       "sensor.noise_sigma": {"range": [0.0, 0.001]}},
        "design": {"type": "latin_hypercube", "points": args.points},
        "seeds": 1,
        "seed": 11,
        "metrics": ["min_clearance_m", "penetration"],
        "failure": {"metric": "min_clearance_m", "below": 0.0},
    }
    report = dac.run_campaign(spec, args.out, workers=args.workers)
    table = report["table"]
    clearance = table["min_clearance_m"]
    print(f"{report['ok']} of {report['total']} runs ok; min clearance "
          f"{1e3 * clearance.min():.2f} .. {1e3 * clearance.max():.2f} mm")
    for key in spec["parameters"]:
        rho = np.corrcoef(ranks(table[key]), ranks(clearance))[0, 1]
        print(f"  Spearman(min_clearance_m, {key}) = {rho:+.2f}")
    assert report["complete"] and len(clearance) == args.points


if __name__ == "__main__":
    main()
