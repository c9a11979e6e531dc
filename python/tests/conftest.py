"""Shared fixtures: the reference values written by the Rust crate itself.

`python/reference` (a Rust program over the `gbc` crate) writes every case's inputs and the
crate's results as raw arrays. CI runs it first and sets GBC_REFERENCE to its folder; without
that variable the tests run it here (through cargo, from the repository root) into
target/py_reference.
"""

import functools
import json
import os
import pathlib
import subprocess

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


@functools.lru_cache(maxsize=None)
def reference_dir() -> pathlib.Path:
    given = os.environ.get("GBC_REFERENCE")
    if given:
        return pathlib.Path(given)
    out = ROOT / "target" / "py_reference"
    subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "gbc-reference", "--", "write", str(out)],
        cwd=ROOT,
        check=True,
    )
    return out


@functools.lru_cache(maxsize=None)
def reference_cases() -> dict:
    manifest = json.loads((reference_dir() / "manifest.json").read_text())
    return {case["name"]: case for case in manifest["cases"]}


def load(case: dict, key: str) -> np.ndarray:
    """One array of a reference case, exactly as the Rust program wrote it."""
    spec = case["arrays"][key]
    data = np.fromfile(reference_dir() / spec["file"], dtype=spec["dtype"])
    return data.reshape(spec["shape"])


def pytest_generate_tests(metafunc):
    """`case_name`: every reference case; `weights_case` and `deform_case`: the cases with
    homogeneous weights and with a deformation."""
    cases = reference_cases()
    for fixture, key in [("case_name", None), ("weights_case", "w"), ("deform_case", "deformed")]:
        if fixture in metafunc.fixturenames:
            names = sorted(n for n, c in cases.items() if key is None or key in c["arrays"])
            metafunc.parametrize(fixture, names)
