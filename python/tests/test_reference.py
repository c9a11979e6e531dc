"""Agreement with the Rust crate bit for bit: every case written by `python/reference` (each
construction, 2D to 5D, float64 and float32, every shape constructor) rebuilt from the same
inputs and evaluated through the Python package, with one thread, two, and all cores."""

import numpy as np
import pytest

import gbc
from conftest import load, reference_cases


def build(case: dict) -> gbc.BarycentricCoordinates:
    V = load(case, "V")
    params = {"beta": case["beta"], "alpha": case["alpha"]}
    cls, ctor = case["class"], case["ctor"]
    if cls == "YanSchaefer":
        if ctor == "polygon":
            return gbc.YanSchaefer(V, **params)
        if ctor == "facets":
            return gbc.YanSchaefer(V, load(case, "F"), **params)
        if ctor == "polyline":
            return gbc.YanSchaefer.polyline(V, **params)
        if ctor == "closed_walk":
            return gbc.YanSchaefer.closed_walk(V, load(case, "walk"), **params)
        if ctor == "with_pairs":
            return gbc.YanSchaefer.with_pairs(V, load(case, "F"), load(case, "pairs"), **params)
    if cls == "MeanValue3d":
        return gbc.MeanValue3d(V, load(case, "F"))
    if cls in ("MeanValue2d", "Wachspress", "DiscreteHarmonic"):
        return getattr(gbc, cls)(V)
    raise AssertionError(f"unknown case {cls}.{ctor}")


def assert_bits_equal(actual: np.ndarray, expected: np.ndarray) -> None:
    """Same dtype, same shape and the same bits (so +0.0 and -0.0 differ)."""
    assert actual.dtype == expected.dtype
    assert actual.shape == expected.shape
    width = {4: np.uint32, 8: np.uint64}[actual.dtype.itemsize]
    same = actual.view(width) == expected.view(width)
    if not same.all():
        bad = np.argwhere(~same)[0]
        raise AssertionError(
            f"{same.size - same.sum()} values differ, first at {tuple(bad)}: "
            f"{actual[tuple(bad)]!r} != {expected[tuple(bad)]!r}"
        )


def test_reference_has_every_construction_dimension_and_dtype():
    cases = list(reference_cases().values())
    assert sum("w" in c["arrays"] for c in cases) == len(cases)
    assert sum("deformed" in c["arrays"] for c in cases) >= 20
    assert {c["class"] for c in cases} == {
        "YanSchaefer", "MeanValue2d", "Wachspress", "DiscreteHarmonic", "MeanValue3d"
    }
    ys = [c for c in cases if c["class"] == "YanSchaefer"]
    assert {c["ctor"] for c in ys} == {"polygon", "facets", "polyline", "closed_walk", "with_pairs"}
    assert {(c["dim"], c["dtype"]) for c in ys} == {
        (d, t) for d in (2, 3, 4, 5) for t in ("<f8", "<f4")
    }


@pytest.mark.parametrize("threads", [1, 2, None])
def test_coordinates_equal_the_crate_bit_for_bit(case_name, threads):
    case = reference_cases()[case_name]
    coords = build(case)
    expected = load(case, "coordinates")
    assert coords.dim == case["dim"]
    assert coords.vertex_count == expected.shape[1]
    assert_bits_equal(coords.coordinates(load(case, "X"), threads=threads), expected)


def test_weights_equal_the_crate_bit_for_bit(weights_case):
    case = reference_cases()[weights_case]
    coords = build(case)
    for threads in (1, None):
        w, W = coords.weights(load(case, "X_weights"), threads=threads)
        assert_bits_equal(w, load(case, "w"))
        assert_bits_equal(W, load(case, "W"))


def test_deformation_equals_the_crate_bit_for_bit(deform_case):
    case = reference_cases()[deform_case]
    coords = build(case)
    for threads in (1, None):
        binding = gbc.Binding(coords, load(case, "X"), threads=threads)
        assert len(binding) == case["arrays"]["X"]["shape"][0]
        moved = binding.deform(load(case, "V_new"), threads=threads)
        assert_bits_equal(moved, load(case, "deformed"))
