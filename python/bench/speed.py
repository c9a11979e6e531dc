"""Times `gbc.YanSchaefer.coordinates` against the Rust crate's `batch::evaluate_batch` on the
crate's fixed 2D workload: the regular 128-gon of radius 1, 100 000 points uniform in
[-1.2, 1.2]^2 (SplitMix64, seed 2019), c = 1, beta = 1, one thread.

Both sides compute the same matrix from the same inputs (the Rust program writes the vertices
and points it times; the checksums of the two results are compared). The Rust program times
`evaluate_batch` into a buffer reused across rounds (as the criterion benchmark does) and into
a fresh buffer per round (as any function returning a new matrix must); Python always returns
a new array. Rounds alternate between the two sides; each side reports its best.

Run it alone on the machine (the project wraps timings in `flock -x /work/cpu.lock`):

    python python/bench/speed.py [--rounds 7] [--inner 5]
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import gbc

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=7, help="alternations of Rust and Python")
    parser.add_argument("--inner", type=int, default=5, help="timed calls per side per round")
    args = parser.parse_args()

    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "gbc-reference"], cwd=ROOT, check=True
    )
    binary = ROOT / "target" / "release" / "gbc-reference"
    with tempfile.TemporaryDirectory() as tmp:
        rust_reused, rust_fresh, python_best = [], [], float("inf")
        coords = X = None
        for _ in range(args.rounds):
            out = subprocess.run(
                [binary, "time", tmp, str(args.inner)], check=True, capture_output=True, text=True
            )
            r = json.loads(out.stdout)
            rust_reused.append(r["reused"])
            rust_fresh.append(r["fresh"])
            if coords is None:
                V = np.fromfile(pathlib.Path(tmp) / "bench_V.bin", dtype="<f8").reshape(-1, 2)
                X = np.fromfile(pathlib.Path(tmp) / "bench_X.bin", dtype="<f8").reshape(-1, 2)
                coords = gbc.YanSchaefer(V)
                lam = coords.coordinates(X, threads=1)
                checksum = int(lam.view(np.uint64).sum(dtype=np.uint64))
                if checksum != r["checksum"]:
                    print("the Python and Rust results differ", file=sys.stderr)
                    return 1
                del lam
            for _ in range(args.inner):
                t = time.perf_counter()
                lam = coords.coordinates(X, threads=1)
                python_best = min(python_best, time.perf_counter() - t)
                del lam
    reused, fresh = min(rust_reused), min(rust_fresh)
    k, n = X.shape[0], coords.vertex_count
    print(f"fixed workload: {k} points, regular {n}-gon, one thread, best of {args.rounds * args.inner}")
    print(f"Rust evaluate_batch, reused buffer : {reused * 1e3:8.2f} ms  ({reused / k * 1e9:6.1f} ns per point)")
    print(f"Rust evaluate_batch, fresh buffer  : {fresh * 1e3:8.2f} ms  ({fresh / k * 1e9:6.1f} ns per point)")
    print(f"Python coordinates(X, threads=1)   : {python_best * 1e3:8.2f} ms  ({python_best / k * 1e9:6.1f} ns per point)")
    print(f"ratio Python / Rust (reused buffer): {python_best / reused:.3f}")
    print(f"ratio Python / Rust (fresh buffer) : {python_best / fresh:.3f}")
    print("results identical (checksum of the bits)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
