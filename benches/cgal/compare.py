#!/usr/bin/env python3
"""Issue 13's side-by-side table: CGAL's FAST policy (bench_cgal2d.cpp, seed 2019) against the
crate (examples/speed_table.rs) on the same polygons and query points, one thread, the two
programs run in alternation for ROUNDS rounds, the best time of each case kept.

usage (from the project's root, with g++ and libcgal-dev installed):
    cargo build --release --example speed_table
    g++ -std=c++17 -O3 -march=native -DNDEBUG -o target/bench_cgal2d \\
        benches/cgal/bench_cgal2d.cpp -lgmp -lmpfr
    python3 benches/cgal/compare.py [ROUNDS] [extra arguments for both programs]
"""
import subprocess
import sys

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
extra = sys.argv[2:]
cgal = ["target/bench_cgal2d", "--fast-only", *extra]
ours = ["target/release/examples/speed_table", *extra]


def run(cmd):
    rows = {}
    for line in subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.splitlines():
        if line.startswith("#") or not line.strip():
            continue
        method, polygon, n, count, seconds = line.split()[:5]
        rows[(method.split("/")[0], polygon, int(n))] = (int(count), float(seconds))
    return rows


best = {}
for r in range(rounds):
    for side, cmd in (("cgal", cgal), ("gbc", ours)) if r % 2 == 0 else (("gbc", ours), ("cgal", cgal)):
        for (method, polygon, n), (count, s) in run(cmd).items():
            key = (side, method, polygon, n)
            old = best.get(key, (count, float("inf")))
            if old[0] != count:
                sys.exit(f"{key}: {count} points, before {old[0]}")
            best[key] = (count, min(old[1], s))
    print(f"round {r + 1} of {rounds} done", file=sys.stderr)


def ns(side, method, polygon, n):
    count, s = best[(side, method, polygon, n)]
    return s * 1e9 / count


def count(side, method, polygon, n):
    return best[(side, method, polygon, n)][0]


ns_all = sorted({k[3] for k in best})
print("| n | polygon | CGAL MVC ns/pt | our MVC / CGAL MVC | our c=1 b=1 / CGAL MVC "
      "| CGAL Wachspress ns/pt (inside) | our Wachspress / CGAL | CGAL DH ns/pt (inside) "
      "| our DH / CGAL |")
print("|---|---|---|---|---|---|---|---|---|")
for n in ns_all:
    for polygon in ("convex", "star"):
        c = ns("cgal", "mvc", polygon, n)
        cells = [str(n), polygon, f"{c:.0f}", f"{ns('gbc', 'mvc', polygon, n) / c:.2f}",
                 f"{ns('gbc', 'ys_c1_b1', polygon, n) / c:.2f}"]
        if polygon == "convex":
            inside = "convex_inside"
            for m in ("wp", "dh"):
                if count("cgal", m, inside, n) != count("gbc", m, inside, n):
                    sys.exit(f"{m} n={n}: different inside sets "
                             f"({count('cgal', m, inside, n)} and {count('gbc', m, inside, n)})")
                cm = ns("cgal", m, inside, n)
                cells += [f"{cm:.0f}", f"{ns('gbc', m, inside, n) / cm:.2f}"]
        else:
            cells += ["", "", "", ""]
        print("| " + " | ".join(cells) + " |")
