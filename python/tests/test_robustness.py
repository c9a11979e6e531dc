"""Nothing crashes: random and hostile inputs (duplicate, collinear, huge and tiny vertices,
random facets, extreme parameters and query points) give either finite results or one of the
package's exceptions; never a Rust panic (which PyO3 would raise as PanicException, a
BaseException), never a NaN or an infinity in an output."""

import numpy as np
import pytest

import gbc

EXPECTED = (gbc.ShapeError, gbc.EvaluationError)


def hostile_vertices(rng, n, N):
    kind = rng.integers(6)
    V = rng.standard_normal((n, N))
    if kind == 1:
        V[rng.integers(n)] = V[rng.integers(n)]  # a duplicate vertex
    elif kind == 2:
        V[:, -1] = 0.0  # all in a hyperplane
    elif kind == 3:
        V *= 10.0 ** rng.integers(-300, 300)
    elif kind == 4:
        V = np.round(V)  # many coincidences
    elif kind == 5:
        V[rng.integers(n)] *= 1e200
    return V


def hostile_points(rng, k, N, scale):
    X = rng.standard_normal((k, N)) * scale
    X[rng.integers(k)] *= 1e300
    X[rng.integers(k)] = 0.0
    X[rng.integers(k)] *= 1e-300
    return X


def check(make, X, dtype):
    try:
        coords = make()
    except EXPECTED:
        return
    assert coords.dtype == dtype
    for method in (coords.coordinates, lambda X: coords.weights(X)[0]):
        try:
            out = method(X)
        except EXPECTED:
            continue
        assert np.isfinite(out).all()


@pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")
@pytest.mark.parametrize("seed", range(40))
def test_random_shapes_never_panic(seed):
    rng = np.random.default_rng(seed)
    N = int(rng.integers(2, 6))
    n = int(rng.integers(N, 3 * N + 3))
    for dtype in (np.float64, np.float32):
        with np.errstate(all="ignore"):
            V = hostile_vertices(rng, n, N).astype(dtype)
            X = hostile_points(rng, 40, N, float(np.abs(V).max()) or 1.0)
        F = rng.integers(0, n + 1, size=(int(rng.integers(1, 4 * n)), N))
        beta = float(rng.choice([1.0, 1.5, 2.0, 7.0, 64.0, 1e6]))
        alpha = [None, 0.0, 1.0, -3.0, 50.0][int(rng.integers(5))]
        check(lambda: gbc.YanSchaefer(V, F, beta=beta, alpha=alpha), X, dtype)
        pairs = rng.integers(0, len(F) + 1, size=(int(rng.integers(1, 6)), 2))
        check(lambda: gbc.YanSchaefer.with_pairs(V, F, pairs, beta=beta, alpha=alpha), X, dtype)
        if N == 2:
            walk = rng.integers(0, n + 1, size=int(rng.integers(1, 2 * n)))
            check(lambda: gbc.YanSchaefer(V, beta=beta, alpha=alpha), X, dtype)
            check(lambda: gbc.YanSchaefer.polyline(V, beta=beta), X, dtype)
            check(lambda: gbc.YanSchaefer.closed_walk(V, walk, alpha=alpha), X, dtype)
            for cls in (gbc.MeanValue2d, gbc.Wachspress, gbc.DiscreteHarmonic):
                check(lambda: cls(V), X, dtype)
        if N == 3:
            check(lambda: gbc.MeanValue3d(V, F), X, dtype)
