#!/usr/bin/env python3
"""Prints the results of `cargo bench --bench gbc` (criterion's target/criterion/*/new) as the
README's table rows: ns per point (1 thread), ns per point per vertex (2D) or pair (N-D),
ns per point (2 threads), speed-up.

Usage: python3 benches/report.py [target/criterion]
"""
import json
import pathlib
import sys

# Per-point work units of each workload: vertices (2D) or active facet pairs (N-D).
UNITS = {
    "icosphere42": 120, "icosphere162": 480, "icosphere642": 1920,
    "three_fins176": 420, "cross4": 32, "cross5": 80, "random4d_256": 512,
}
POINTS = {"2d": 100_000, "3d": 20_000, "nd": 10_000, "scaling_facets": 25_000}


def mean_ns(path):
    with open(path / "new" / "estimates.json") as f:
        return json.load(f)["mean"]["point_estimate"]


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")
    for group in sorted(p for p in root.iterdir() if (p / "sequential").is_dir()):
        family = group.name.split("_")[0]
        for bench in sorted((group / "sequential").iterdir(), key=lambda p: (len(p.name), p.name)):
            name = bench.name
            if group.name == "scaling_points":
                points = int(name.removeprefix("points"))
            else:
                points = POINTS.get(group.name, POINTS.get(family.split("_")[0]))
            seq = mean_ns(bench) / points
            par_dir = group / "parallel" / name
            par = mean_ns(par_dir) / points if par_dir.is_dir() else float("nan")
            units = UNITS.get(name)
            if units is None:
                units = int("".join(c for c in name if c.isdigit()))
            one_dir = group / "one_by_one" / name
            one = ""
            if one_dir.is_dir():
                one = f" (one point at a time: {mean_ns(one_dir) / points / units:.2f})"
            print(f"| {group.name}/{name} | {seq:.1f} | {seq / units:.2f}{one} | {par:.1f} | "
                  f"{seq / par:.2f}x |")


if __name__ == "__main__":
    main()
