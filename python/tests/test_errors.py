"""Every error path: bad shapes are `ShapeError` with the crate's message naming the vertex,
facet, pair or walk position; bad query points are `EvaluationError` naming the row of X; bad
arrays are `ValueError` or `TypeError`; nothing returns NaN and nothing crashes."""

import numpy as np
import pytest

import gbc
import shapes

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
SEGMENTS = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])


def test_exceptions_are_value_errors():
    assert issubclass(gbc.ShapeError, ValueError)
    assert issubclass(gbc.EvaluationError, ValueError)
    assert not issubclass(gbc.ShapeError, gbc.EvaluationError)


def tetrahedron_with_one_face_flipped():
    V, F = shapes.tetrahedron()
    F = F.copy()
    F[0] = F[0][::-1]
    return V, F


# -- construction -------------------------------------------------------------------------

@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: gbc.YanSchaefer(np.array([[0.0, 0], [1, 0], [np.nan, 1]])),
         "vertex 2 has a NaN or infinite coordinate"),
        (lambda: gbc.YanSchaefer(np.array([[0.0, 0], [1, 0], [np.inf, 1]])),
         "vertex 2 has a NaN or infinite coordinate"),
        (lambda: gbc.YanSchaefer(SQUARE, [[0, 1], [1, 9]]),
         "facet 1 refers to vertex 9, but there are only 4 vertices"),
        (lambda: gbc.YanSchaefer(SQUARE, [[0, 1], [1, -1]]),
         "facet 1 refers to index -1, which is negative"),
        (lambda: gbc.YanSchaefer(SQUARE, [[0, 1], [2, 2]]),
         "facet 1 lists vertex 2 more than once"),
        (lambda: gbc.YanSchaefer(np.array([[0.0, 0], [1, 0], [1, 0], [0, 1]]), SEGMENTS),
         "facet 1 has zero volume"),
        (lambda: gbc.YanSchaefer(np.vstack([SQUARE, [[3.0, 3.0]]]), [[0, 1], [1, 2], [3, 4]]),
         "facet 2 shares no ridge with any other facet"),
        (lambda: gbc.YanSchaefer(np.array([[0.0, 0], [1, 0], [2, 0]]), [[0, 1], [1, 0]]),
         "coincide around their common ridge"),
        (lambda: gbc.YanSchaefer(SQUARE, np.zeros((0, 2), dtype=int)),
         "the control shape has no facets"),
        (lambda: gbc.YanSchaefer(np.array([[0.0, 0], [1, 0], [2, 0]])),
         "every pair of facets is flat"),
        (lambda: gbc.YanSchaefer(SQUARE, beta=0.5), "beta must be finite and at least 1"),
        (lambda: gbc.YanSchaefer(SQUARE, beta=np.nan), "beta must be finite and at least 1"),
        (lambda: gbc.YanSchaefer(SQUARE.astype(np.float32), beta=1e300),
         "beta must be finite and at least 1"),
        (lambda: gbc.YanSchaefer(SQUARE, alpha=np.inf), "parameter alpha must be finite"),
        (lambda: gbc.YanSchaefer.closed_walk(SQUARE, [0]), "closed walk is invalid at position 0"),
        (lambda: gbc.YanSchaefer.closed_walk(SQUARE, [0, 1, 1, 2]),
         "closed walk is invalid at position 1"),
        (lambda: gbc.YanSchaefer.closed_walk(SQUARE, [0, 1, 7]),
         "refers to vertex 7, but there are only 4 vertices"),
        (lambda: gbc.YanSchaefer.with_pairs(SQUARE, SEGMENTS, [[0, 2]]),
         "pair 0: facets 0 and 2 do not share a ridge"),
        (lambda: gbc.YanSchaefer.with_pairs(SQUARE, SEGMENTS, [[0, 1], [3, 4]]),
         "pair 1 refers to facet 4, which does not exist"),
        (lambda: gbc.YanSchaefer.with_pairs(SQUARE, SEGMENTS, [[0, 1], [1, -2]]),
         "pair 1 refers to index -2, which is negative"),
        (lambda: gbc.MeanValue2d(SQUARE[:2]), "a polygon needs at least 3 vertices, got 2"),
        (lambda: gbc.MeanValue2d(np.array([[0.0, 0], [1, 0], [1, 0]])), "facet 1 has zero volume"),
        (lambda: gbc.MeanValue2d(np.array([[0.0, 0], [1, 0], [np.nan, 1]])), "vertex 2 has a NaN"),
        (lambda: gbc.Wachspress(shapes.CONCAVE),
         "the polygon must be strictly convex; corner 3 is not"),
        (lambda: gbc.DiscreteHarmonic(shapes.CONCAVE), "corner 3 is not"),
        (lambda: gbc.MeanValue3d(*shapes.tetrahedron()[:1], shapes.tetrahedron()[1][:3]),
         "the mesh must be closed"),
        (lambda: gbc.MeanValue3d(*tetrahedron_with_one_face_flipped()),
         "consistently oriented; edge"),
        (lambda: gbc.MeanValue3d(shapes.tetrahedron()[0], np.vstack([shapes.tetrahedron()[1], [[0, 1, 2]]])),
         "coincide around their common ridge"),
    ],
)
def test_shape_errors_carry_the_crate_message(make, message):
    with pytest.raises(gbc.ShapeError, match=message.replace("(", r"\(")):
        make()


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: gbc.YanSchaefer(np.zeros(4)), r"V must be a 2-D array of shape \(n, N\)"),
        (lambda: gbc.YanSchaefer(np.zeros((2, 2, 2))), "V must be a 2-D array"),
        (lambda: gbc.YanSchaefer(np.zeros((4, 1))), "ambient dimension N >= 2, got N = 1"),
        (lambda: gbc.YanSchaefer(np.zeros((4, 0))), "got N = 0"),
        (lambda: gbc.YanSchaefer(np.eye(6), np.arange(36).reshape(6, 6) % 6),
         "dimensions N = 2 to 5, but V has N = 6 columns"),
        (lambda: gbc.YanSchaefer(SQUARE, [[0, 1, 2]]), r"F must have shape \(m, 2\)"),
        (lambda: gbc.YanSchaefer(SQUARE, [0, 1, 2]), r"F must have shape \(m, N\)"),
        (lambda: gbc.YanSchaefer(shapes.tetrahedron()[0]), "give the facets F"),
        (lambda: gbc.YanSchaefer.polyline(shapes.tetrahedron()[0]), "2-D shapes"),
        (lambda: gbc.YanSchaefer.closed_walk(SQUARE, [[0, 1], [1, 2]]), r"walk must have shape \(m,\)"),
        (lambda: gbc.YanSchaefer.with_pairs(SQUARE, SEGMENTS, [0, 1]), r"pairs must have shape \(m, 2\)"),
        (lambda: gbc.YanSchaefer.with_pairs(SQUARE, SEGMENTS, [[0, 1, 2]]), r"pairs must have shape \(m, 2\)"),
        (lambda: gbc.MeanValue2d(shapes.tetrahedron()[0]), "MeanValue2d is defined in 2 dimensions"),
        (lambda: gbc.Wachspress(np.eye(3)), "Wachspress is defined in 2 dimensions"),
        (lambda: gbc.DiscreteHarmonic(np.eye(3)), "DiscreteHarmonic is defined in 2 dimensions"),
        (lambda: gbc.MeanValue3d(SQUARE, SEGMENTS), "MeanValue3d is defined in 3 dimensions"),
    ],
)
def test_bad_shape_arrays_are_shape_errors(make, message):
    with pytest.raises(gbc.ShapeError, match=message):
        make()


@pytest.mark.parametrize(
    "make",
    [
        lambda: gbc.YanSchaefer(SQUARE.astype(complex)),
        lambda: gbc.YanSchaefer(SQUARE > 0.5),
        lambda: gbc.YanSchaefer(np.array([["0", "0"], ["1", "0"], ["0", "1"]])),
        lambda: gbc.YanSchaefer(np.array([[0.0, 0], [1, 0], [0, 1]], dtype=object)),
        lambda: gbc.YanSchaefer(SQUARE, SEGMENTS.astype(float)),
        lambda: gbc.YanSchaefer.closed_walk(SQUARE, [0.0, 1.0, 2.0]),
        lambda: gbc.YanSchaefer(SQUARE, beta="2"),
        lambda: gbc.BarycentricCoordinates(),
        lambda: gbc.Binding(SQUARE, SQUARE),
    ],
)
def test_wrong_types_are_type_errors(make):
    with pytest.raises(TypeError):
        make()


# -- evaluation ---------------------------------------------------------------------------

ALL = [
    gbc.YanSchaefer(SQUARE),
    gbc.YanSchaefer(SQUARE.astype(np.float32), beta=2, alpha=1),
    gbc.MeanValue2d(shapes.CONCAVE),
    gbc.Wachspress(SQUARE),
    gbc.YanSchaefer(*shapes.cross_polytope(4)),
    gbc.MeanValue3d(*shapes.cross_polytope(3)),
]


@pytest.mark.parametrize("coords", ALL, ids=repr)
@pytest.mark.parametrize("threads", [1, None])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_points_name_the_first_bad_row(coords, threads, bad):
    rng = np.random.default_rng(0)
    X = rng.uniform(0.2, 0.4, size=(10_000, coords.dim))
    X[7_001, coords.dim - 1] = bad
    X[9_000, 0] = bad
    for method in (coords.coordinates, coords.weights, lambda X, threads: gbc.Binding(coords, X, threads=threads)):
        with pytest.raises(gbc.EvaluationError) as info:
            method(X, threads=threads)
        assert info.value.row == 7_001
        assert str(info.value) == (
            f"row 7001 of X: the query point has a NaN or infinite coordinate on axis {coords.dim - 1}"
        )


def test_a_pole_is_an_error_never_nan():
    coords = gbc.Wachspress(SQUARE)
    # Wachspress coordinates of the square have poles on the lines through its edges.
    X = np.array([[0.5, 0.5], [3.0, 0.5], [0.5, 2.0], [-1.0, 1.0]])
    with pytest.raises(gbc.EvaluationError, match="row 3 of X: the coordinates are not defined at this point"):
        coords.coordinates(X)
    assert np.isfinite(coords.coordinates(X[:3])).all()


def test_weights_on_the_boundary_name_the_row_and_the_facet():
    coords = gbc.YanSchaefer(SQUARE)
    X = np.array([[0.5, 0.5], [0.25, 0.25], [1.0, 0.5]])
    with pytest.raises(gbc.EvaluationError) as info:
        coords.weights(X)
    assert info.value.row == 2
    assert "row 2 of X: the point lies on facet 1, where the homogeneous weights are infinite" in str(info.value)
    # The coordinates are defined there.
    assert np.array_equal(coords.coordinates(X[2:]), [[0.0, 0.5, 0.5, 0.0]])


def test_weights_that_overflow_far_away_are_an_error_never_nan():
    coords = gbc.YanSchaefer(np.array([[-1.0, 0.0], [0.0, 2.0], [-1.0, 1.0]]), beta=1.5, alpha=1)
    X = np.array([[0.1, 0.2], [1.7034894478650724e299, 7.482448382052764e299]])
    with pytest.raises(gbc.EvaluationError) as info:
        coords.weights(X)
    assert info.value.row == 1
    assert "row 1 of X: the homogeneous weights are not finite here" in str(info.value)
    # The coordinates are defined there (the crate measures such a point in a unit of its
    # distance): finite, with partition of unity.
    lam = coords.coordinates(X)
    assert np.isfinite(lam).all()
    assert abs(lam[1].sum() - 1) <= 1e-13 * np.abs(lam[1]).sum()


def test_points_beyond_float32_are_an_error_not_infinity():
    coords = gbc.YanSchaefer(SQUARE.astype(np.float32))
    with pytest.warns(RuntimeWarning), pytest.raises(gbc.EvaluationError, match="row 1 of X: .* NaN or infinite"):
        coords.coordinates(np.array([[0.5, 0.5], [1e300, 0.0]]))


def test_no_nan_far_away_and_near_the_shape():
    coords = gbc.YanSchaefer(shapes.CONCAVE)
    X = np.array([[1e150, -1e150], [1e-300, 0.0], [1.0, 1e-300], [2.0, 0.5 + 1e-15], [1e-12, 1e-12]])
    lam = coords.coordinates(X)
    assert np.isfinite(lam).all()
    # Partition of unity relative to the coordinates' size (1e149 at 1e150 away).
    size = np.maximum(1, np.abs(lam).max(axis=1))
    assert (np.abs(lam.sum(axis=1) - 1) <= 64 * np.finfo(float).eps * size).all()


@pytest.mark.parametrize(
    "X, message",
    [
        (np.zeros(2), r"X must be a 2-D array \(one row per point\), got shape \(2,\)"),
        (np.zeros((2, 2, 2)), "X must be a 2-D array"),
        (np.zeros((5, 3)), r"X must have shape \(k, 2\): 2 coordinates per row"),
        (np.zeros((5, 1)), r"X must have shape \(k, 2\)"),
        ([[0.0, 0.0], [1.0]], None),
    ],
)
def test_badly_shaped_points_are_value_errors(X, message):
    coords = gbc.YanSchaefer(SQUARE)
    for method in (coords.coordinates, coords.weights, lambda X: gbc.Binding(coords, X)):
        with pytest.raises(ValueError, match=message) as info:
            method(X)
        assert not isinstance(info.value, gbc.EvaluationError)


@pytest.mark.parametrize("X", [np.zeros((3, 2), dtype=complex), np.zeros((3, 2), dtype=bool),
                               np.array([["a", "b"]]), [[None, None]]])
def test_non_real_points_are_type_errors(X):
    coords = gbc.YanSchaefer(SQUARE)
    with pytest.raises(TypeError, match="X must hold real numbers"):
        coords.coordinates(X)


@pytest.mark.parametrize("threads", [0, -1, 1025, 10**30])
def test_bad_thread_counts_are_value_errors(threads):
    coords = gbc.YanSchaefer(SQUARE)
    with pytest.raises((ValueError, OverflowError), match="threads|int"):
        coords.coordinates(SQUARE, threads=threads)
    with pytest.raises((ValueError, OverflowError)):
        gbc.Binding(coords, SQUARE, threads=threads)


@pytest.mark.parametrize("threads", [1.5, "2"])
def test_thread_counts_must_be_integers(threads):
    with pytest.raises(TypeError):
        gbc.YanSchaefer(SQUARE).coordinates(SQUARE, threads=threads)


def test_deforming_with_the_wrong_cage_is_a_value_error():
    binding = gbc.Binding(gbc.YanSchaefer(SQUARE), np.array([[0.5, 0.5]]))
    with pytest.raises(ValueError, match=r"V_new must have shape \(4, 2\): one new position per cage vertex, got 3 rows"):
        binding.deform(SQUARE[:3])
    with pytest.raises(ValueError, match=r"V_new must have shape \(k, 2\)"):
        binding.deform(np.zeros((4, 3)))
    with pytest.raises(TypeError):
        binding.deform(SQUARE.astype(complex))
    with pytest.raises((ValueError, OverflowError)):
        binding.deform(SQUARE, threads=0)
