"""What the mathematics guarantees, checked through the Python package: partition of unity,
linear precision, interpolation on facets and at vertices, and cage deformation that
reproduces affine motions; every construction, 2D to 5D, float64 and float32."""

import numpy as np
import pytest

import gbc
import shapes

# The tolerance per dtype: 64 ulps of 1 (the crate's accuracy is a few ulps of the result's
# magnitude; identities that sum n terms get a factor for that).
TOL = {np.float64: 64 * np.finfo(np.float64).eps, np.float32: 64 * np.finfo(np.float32).eps}


def constructions():
    """(label, coordinates, V, F or None, points to evaluate at) for each construction."""
    rng = np.random.default_rng(7)
    concave = shapes.CONCAVE
    star = shapes.star(10)
    out = []
    for dtype in (np.float64, np.float32):
        c = lambda V: np.asarray(V, dtype=dtype)
        segs = np.array([[i, (i + 1) % 5] for i in range(5)])
        X2 = shapes.box_points(rng, 400, 2, -0.5, 2.5)
        out += [
            ("ys polygon", gbc.YanSchaefer(c(concave)), concave, segs, X2),
            ("ys beta2 alpha1", gbc.YanSchaefer(c(concave), beta=2, alpha=1), concave, segs, X2),
            ("ys beta3.5 alpha-0.5", gbc.YanSchaefer(c(concave), beta=3.5, alpha=-0.5), concave, segs, X2),
            ("ys edge list", gbc.YanSchaefer(c(concave), segs), concave, segs, X2),
            ("mean value 2d", gbc.MeanValue2d(c(concave)), concave, segs, X2),
        ]
        open_segs = np.array([[i, i + 1] for i in range(9)])
        Xs = shapes.box_points(rng, 400, 2)
        out.append(("ys polyline", gbc.YanSchaefer.polyline(c(star)), star, open_segs, Xs))
        skeleton = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.5], [2.0, -0.5], [1.0, 1.0]])
        walk = np.array([0, 1, 3, 1, 2, 1, 4, 1])
        edges = np.array([[0, 1], [1, 2], [1, 3], [1, 4]])
        Xk = shapes.box_points(rng, 400, 2, -0.5, 2.5)
        out.append(("ys closed walk", gbc.YanSchaefer.closed_walk(c(skeleton), walk), skeleton, edges, Xk))
        square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        sq_segs = np.array([[i, (i + 1) % 4] for i in range(4)])
        pairs = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
        out.append(("ys with pairs", gbc.YanSchaefer.with_pairs(c(square), sq_segs, pairs),
                    square, sq_segs, shapes.box_points(rng, 400, 2, -0.5, 1.5)))
        convex = shapes.regular(7)
        r = np.sqrt(rng.uniform(0, 0.8, 400))
        t = rng.uniform(0, 2 * np.pi, 400)
        inside = np.column_stack([r * np.cos(t), r * np.sin(t)])
        conv_segs = np.array([[i, (i + 1) % 7] for i in range(7)])
        out.append(("wachspress", gbc.Wachspress(c(convex)), convex, conv_segs, inside))
        out.append(("discrete harmonic", gbc.DiscreteHarmonic(c(convex)), convex, conv_segs, inside))
        for N in (3, 4, 5):
            V, F = shapes.cross_polytope(N)
            X = shapes.box_points(rng, 300, N)
            out.append((f"ys cross-polytope {N}d", gbc.YanSchaefer(c(V), F), V, F, X))
            out.append((f"ys cross-polytope {N}d beta2 alpha1",
                        gbc.YanSchaefer(c(V), F, beta=2, alpha=1), V, F, X))
        V, F = shapes.cross_polytope(3)
        out.append(("mean value 3d", gbc.MeanValue3d(c(V), F), V, F, shapes.box_points(rng, 300, 3)))
        V, F = shapes.tetrahedron()
        out.append(("ys tetrahedron", gbc.YanSchaefer(c(V), F), V, F, shapes.box_points(rng, 300, 3, -0.5, 1.5)))
    return out


CASES = constructions()
IDS = [f"{label} {coords.dtype}" for label, coords, *_ in CASES]


@pytest.fixture(params=range(len(CASES)), ids=IDS)
def case(request):
    return CASES[request.param]


def tol(coords):
    return TOL[coords.dtype.type]


def test_partition_of_unity(case):
    label, coords, V, F, X = case
    lam = coords.coordinates(X)
    assert lam.dtype == coords.dtype and lam.shape == (len(X), len(V))
    # (The sum in float64: the coordinates' error, not that of a float32 sum of them.)
    total = lam.astype(np.float64).sum(axis=1)
    assert np.abs(total - 1).max() <= tol(coords) * max(1, np.abs(lam).max())


def test_linear_precision(case):
    _, coords, V, F, X = case
    lam = coords.coordinates(X).astype(np.float64)
    Xc = np.asarray(X, dtype=coords.dtype).astype(np.float64)
    scale = max(1, np.abs(lam).max())
    assert np.abs(lam @ V - Xc).max() <= 10 * tol(coords) * scale


def test_vertices_get_unit_coordinates(case):
    _, coords, V, F, X = case
    lam = coords.coordinates(V)
    assert np.array_equal(lam, np.eye(len(V), dtype=coords.dtype))


def test_interpolation_on_facets(case):
    """A point of a facet gets that facet's barycentric coordinates (zero elsewhere)."""
    _, coords, V, F, X = case
    rng = np.random.default_rng(3)
    b = rng.uniform(0.05, 1, size=(len(F), F.shape[1]))
    b /= b.sum(axis=1, keepdims=True)
    P = np.einsum("fk,fkn->fn", b, V[F])
    P = P.astype(coords.dtype)
    lam = coords.coordinates(P).astype(np.float64)
    expected = np.zeros((len(F), len(V)))
    np.put_along_axis(expected, F, b, axis=1)
    # The point is rounded to the dtype, so the facet coordinates are those of the rounded point.
    assert np.abs(lam - expected).max() <= tol(coords)


def test_homogeneous_weights_normalize_to_the_coordinates(case):
    _, coords, V, F, X = case
    w, W = coords.weights(X)
    assert w.shape == (len(X), len(V)) and W.shape == (len(X),)
    assert w.dtype == coords.dtype and W.dtype == coords.dtype
    lam = coords.coordinates(X).astype(np.float64)
    w64, W64 = w.astype(np.float64), W.astype(np.float64)
    assert np.allclose(w64.sum(axis=1), W64, rtol=10 * tol(coords), atol=0)
    assert np.abs(w64 / W64[:, None] - lam).max() <= 10 * tol(coords) * max(1, np.abs(lam).max())


def test_binding_rest_pose_and_affine_motion(case):
    _, coords, V, F, X = case
    binding = gbc.Binding(coords, X)
    assert len(binding) == len(X)
    assert (binding.vertex_count, binding.dim, binding.dtype) == (coords.vertex_count, coords.dim, coords.dtype)
    Xc = np.asarray(X, dtype=coords.dtype).astype(np.float64)
    scale = max(1, np.abs(coords.coordinates(X)).max())
    rest = binding.deform(np.asarray(V, dtype=coords.dtype))
    assert rest.dtype == coords.dtype and rest.shape == X.shape
    assert np.abs(rest - Xc).max() <= 10 * tol(coords) * scale
    N = V.shape[1]
    rng = np.random.default_rng(N)
    A = np.eye(N) + 0.3 * rng.standard_normal((N, N))
    t = rng.standard_normal(N)
    moved = binding.deform(V @ A.T + t)
    assert np.abs(moved - (Xc @ A.T + t)).max() <= 100 * tol(coords) * scale
