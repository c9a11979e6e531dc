#!/usr/bin/env python3
"""Prints the results of `cargo bench --bench gbc` (criterion's target/criterion/*/new) as the
README's table rows: ns per point (1 thread), ns per point per vertex (2D), pair (N-D) or
triangle (3D mean value coordinates),
ns per point (2 threads), speed-up. Run it after `cargo bench --bench gbc`.

Usage: python3 benches/report.py [target/criterion]
"""
import json
import pathlib
import sys

# Per-point work units of the N-D workloads (active facet pairs); 2D workloads are named after
# their vertex count.
UNITS = {
    "icosphere42": 120, "icosphere162": 480, "icosphere642": 1920,
    "three_fins176": 420, "cross4": 32, "cross5": 80, "random4d_256": 512,
}
# Triangles of the icospheres (the unit of `3d/mean_value`).
TRIANGLES = {"icosphere42": 80, "icosphere162": 320, "icosphere642": 1280}


def ns_per_point(path):
    """Mean time of one benchmark, per point (its criterion throughput)."""
    with open(path / "new" / "estimates.json") as f:
        mean = json.load(f)["mean"]["point_estimate"]
    with open(path / "new" / "benchmark.json") as f:
        points = json.load(f)["throughput"]["Elements"]
    return mean / points


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")
    for group in sorted(p for p in root.iterdir() if (p / "sequential").is_dir()):
        for bench in sorted((group / "sequential").iterdir(), key=lambda p: (len(p.name), p.name)):
            name = bench.name
            seq = ns_per_point(bench)
            par_dir = group / "parallel" / name
            par = ns_per_point(par_dir) if par_dir.is_dir() else float("nan")
            units = UNITS.get(name)
            if units is None:
                units = int("".join(c for c in name if c.isdigit()))
            if group.name.endswith("mean_value") and name in TRIANGLES:
                units = TRIANGLES[name]  # per point per triangle for MeanValue3d
            if group.name == "scaling_points":
                units = 128  # the star 128-gon at growing point counts
            one_dir = group / "one_by_one" / name
            one = ""
            if one_dir.is_dir():
                one = f" (one point at a time: {ns_per_point(one_dir) / units:.2f})"
            print(f"| {group.name}/{name} | {seq:.1f} | {seq / units:.2f}{one} | {par:.1f} | "
                  f"{seq / par:.2f}x |")


if __name__ == "__main__":
    main()
