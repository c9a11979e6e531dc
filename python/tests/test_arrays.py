"""Arrays in and out: dtypes (float32 in, float32 out; integers and other floats converted),
shapes (empty, one point, 10^6 points), memory layouts (strided, Fortran, transposed, big-endian),
threads (bit-identical for any count, the GIL released) and ownership of the results."""

import threading
import time

import numpy as np
import pytest

import gbc
import shapes

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def bits(a: np.ndarray) -> np.ndarray:
    return a.view({4: np.uint32, 8: np.uint64}[a.dtype.itemsize])


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(bits(a), bits(b))


# -- dtypes -------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "V_dtype, expected",
    [(np.float64, np.float64), (np.float32, np.float32), (np.int64, np.float64),
     (np.int32, np.float64), (np.uint8, np.float64), (np.float16, np.float64),
     (np.longdouble, np.float64)],
)
def test_the_precision_follows_the_dtype_of_V(V_dtype, expected):
    coords = gbc.YanSchaefer(np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=V_dtype))
    assert coords.dtype == expected
    for X in (np.array([[1.0, 2.0]]), np.array([[1, 2]]), np.array([[1, 2]], dtype=np.float32)):
        lam = coords.coordinates(X)
        w, W = coords.weights(X)
        assert lam.dtype == w.dtype == W.dtype == expected
        assert gbc.Binding(coords, X).deform(np.zeros((4, 2))).dtype == expected


def test_float32_is_computed_in_float32():
    """The float32 object computes in float32: its results are not float64 results from the
    same (float32) inputs rounded to float32 (the f32 reference cases check that they are the
    crate's f32 results bit for bit)."""
    V = shapes.star(16).astype(np.float32)
    X = np.random.default_rng(1).uniform(-1.2, 1.2, (2000, 2)).astype(np.float32)
    lam32 = gbc.YanSchaefer(V).coordinates(X)
    lam64 = gbc.YanSchaefer(V.astype(np.float64)).coordinates(X.astype(np.float64))
    assert lam32.dtype == np.float32
    assert (lam32 != lam64.astype(np.float32)).mean() > 0.1
    assert np.abs(lam32 - lam64).max() < 1e-4


def test_integer_and_list_inputs_equal_their_float_conversion():
    coords = gbc.YanSchaefer(SQUARE * 4)
    Xi = np.array([[1, 2], [3, 1], [5, -1]], dtype=np.int32)
    expected = coords.coordinates(Xi.astype(np.float64))
    assert same_bits(coords.coordinates(Xi), expected)
    assert same_bits(coords.coordinates(Xi.tolist()), expected)
    assert same_bits(gbc.YanSchaefer((SQUARE * 4).astype(int).tolist()).coordinates(Xi), expected)
    F = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    for dtype in (np.int8, np.uint16, np.int64, np.uint64):
        assert same_bits(gbc.YanSchaefer(SQUARE * 4, F.astype(dtype)).coordinates(Xi),
                         gbc.YanSchaefer(SQUARE * 4, F).coordinates(Xi))


# -- layouts ------------------------------------------------------------------------------

def layouts(X: np.ndarray):
    """The same points in other memory layouts and byte orders."""
    wide = np.zeros((len(X), 5))
    wide[:, 1:3] = X
    doubled = np.repeat(X, 2, axis=0)
    yield "fortran", np.asfortranarray(X)
    yield "column slice", wide[:, 1:3]
    yield "row stride", doubled[::2]
    yield "reversed", X[::-1][::-1]
    yield "transposed", np.ascontiguousarray(X.T).T
    yield "big-endian", X.astype(">f8")
    yield "read-only", np.frombuffer(X.tobytes(), dtype=np.float64).reshape(X.shape)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_non_contiguous_inputs_give_the_same_bits(dtype):
    coords = gbc.YanSchaefer(shapes.star(12).astype(dtype), beta=2, alpha=1)
    rng = np.random.default_rng(2)
    X = rng.uniform(-1.2, 1.2, (500, 2))
    expected = coords.coordinates(X)
    w_expected, W_expected = coords.weights(X)
    for name, Y in layouts(X):
        assert same_bits(coords.coordinates(Y), expected), name
        w, W = coords.weights(Y)
        assert same_bits(w, w_expected) and same_bits(W, W_expected), name
    binding = gbc.Binding(coords, X)
    V_new = shapes.star(12) * 2
    moved = binding.deform(V_new)
    for name, Y in layouts(V_new):
        assert same_bits(binding.deform(Y), moved), name
        assert same_bits(gbc.Binding(coords, layouts_of(X, name)).deform(V_new), moved), name


def layouts_of(X, name):
    return dict(layouts(X))[name]


def test_vertices_and_facets_in_any_layout():
    V, F = shapes.cross_polytope(3)
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (200, 3))
    expected = gbc.YanSchaefer(V, F).coordinates(X)
    assert same_bits(gbc.YanSchaefer(np.asfortranarray(V), np.asfortranarray(F)).coordinates(X), expected)
    assert same_bits(gbc.YanSchaefer(np.repeat(V, 2, axis=0)[::2], F.astype(">i4")).coordinates(X), expected)


def test_results_are_fresh_c_contiguous_writable_arrays():
    coords = gbc.YanSchaefer(SQUARE)
    X = np.array([[0.25, 0.5], [0.75, 0.5]])
    lam = coords.coordinates(X)
    w, W = coords.weights(X)
    moved = gbc.Binding(coords, X).deform(SQUARE)
    for a in (lam, w, W, moved):
        assert a.flags.c_contiguous and a.flags.writeable and a.flags.owndata
        assert not np.shares_memory(a, X)
    before = lam.copy()
    X[:] = 0.5  # changing the input afterwards changes nothing
    assert np.array_equal(lam, before)
    assert not np.shares_memory(coords.coordinates(X), coords.coordinates(X))


# -- shapes -------------------------------------------------------------------------------

@pytest.mark.parametrize("N", [2, 3, 4, 5])
def test_no_points_give_empty_results(N):
    V, F = shapes.cross_polytope(N)
    coords = gbc.YanSchaefer(V, F)
    X = np.zeros((0, N))
    assert coords.coordinates(X).shape == (0, 2 * N)
    w, W = coords.weights(X)
    assert w.shape == (0, 2 * N) and W.shape == (0,)
    binding = gbc.Binding(coords, X)
    assert len(binding) == 0 and binding.deform(V).shape == (0, N)


def test_one_point_gives_one_row():
    coords = gbc.YanSchaefer(SQUARE)
    assert coords.coordinates([[0.5, 0.5]]).shape == (1, 4)


def test_a_million_points():
    """10^6 points in one call: every row, on all cores and on one, the same bits."""
    coords = gbc.YanSchaefer(shapes.CONCAVE)
    rng = np.random.default_rng(4)
    X = rng.uniform(-0.5, 2.5, (1_000_000, 2))
    lam = coords.coordinates(X)
    assert lam.shape == (1_000_000, 5)
    assert np.isfinite(lam).all()
    assert np.abs(lam.sum(axis=1) - 1).max() <= 64 * np.finfo(float).eps * np.abs(lam).max()
    assert np.abs(lam @ shapes.CONCAVE - X).max() <= 1e-12
    assert same_bits(coords.coordinates(X, threads=1), lam)
    moved = gbc.Binding(coords, X).deform(shapes.CONCAVE + [1.0, -2.0])
    assert np.abs(moved - (X + [1.0, -2.0])).max() <= 1e-12


# -- threads ------------------------------------------------------------------------------

@pytest.mark.parametrize("threads", [2, 3, 7])
def test_any_thread_count_gives_the_same_bits(threads):
    V, F = shapes.cross_polytope(3)
    coords = gbc.YanSchaefer(V, F, beta=2, alpha=1)
    rng = np.random.default_rng(5)
    X = rng.uniform(-1.2, 1.2, (20_000, 3))
    one = coords.coordinates(X, threads=1)
    assert same_bits(coords.coordinates(X, threads=threads), one)
    assert same_bits(coords.coordinates(X, threads=None), one)
    w1, W1 = coords.weights(X, threads=1)
    w, W = coords.weights(X, threads=threads)
    assert same_bits(w, w1) and same_bits(W, W1)
    b1 = gbc.Binding(coords, X, threads=1).deform(V * 2, threads=1)
    assert same_bits(gbc.Binding(coords, X, threads=threads).deform(V * 2, threads=threads), b1)


def test_the_gil_is_released_during_a_batch():
    """A Python thread keeps running while another one evaluates a large batch: the longest
    pause between its steps is far shorter than the batch."""
    coords = gbc.YanSchaefer(shapes.star(256))
    X = np.random.default_rng(6).uniform(-1.2, 1.2, (100_000, 2))
    worker = threading.Thread(target=lambda: coords.coordinates(X, threads=1))
    start = time.perf_counter()
    worker.start()
    longest, last = 0.0, time.perf_counter()
    while worker.is_alive():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    duration = time.perf_counter() - start
    assert duration > 0.05
    assert longest < 0.5 * duration


def test_concurrent_calls_from_python_threads():
    coords = gbc.MeanValue2d(shapes.CONCAVE)
    rng = np.random.default_rng(8)
    inputs = [rng.uniform(-0.5, 2.5, (30_000, 2)) for _ in range(6)]
    expected = [coords.coordinates(X, threads=1) for X in inputs]
    results = [None] * len(inputs)

    def run(i):
        results[i] = coords.coordinates(inputs[i], threads=2 if i % 2 else None)

    workers = [threading.Thread(target=run, args=(i,)) for i in range(len(inputs))]
    for t in workers:
        t.start()
    for t in workers:
        t.join()
    assert all(same_bits(r, e) for r, e in zip(results, expected))
