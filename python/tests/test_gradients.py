"""Gradients of the coordinates and Jacobians of the deformation: the differentiated identities
(the gradients sum to zero, `sum_v V[v] grad lambda_v^T = I`), agreement with central
differences and with the Rust crate bit for bit, batches equal to single points for any thread
count, dtypes, layouts and shapes, and every error path (the boundary names the row and the
facet).

Every construction provides gradients; should one not, the package raises its typed error
naming the construction, which the property tests check and skip on (saying so) and the
reference tests compare instead."""

import threading
import time

import numpy as np
import pytest

import gbc
import shapes
from conftest import load, reference_cases
from test_reference import assert_bits_equal, build

EPS = {np.float64: np.finfo(np.float64).eps, np.float32: np.finfo(np.float32).eps}
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def bits(a: np.ndarray) -> np.ndarray:
    return a.view({4: np.uint32, 8: np.uint64}[a.dtype.itemsize])


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(bits(a), bits(b))


def gradients_or_skip(coords, X, **kw):
    """`coords.gradients(X)`, or a skip if the construction does not provide gradients (the
    package's typed error for that, checked here)."""
    try:
        return coords.gradients(X, **kw)
    except gbc.EvaluationError as e:
        if e.row is None:
            assert str(e) == f"{type(coords).__name__}: this construction does not provide gradients"
            pytest.skip(str(e))
        raise


def hyperplane_distance(V: np.ndarray, F: np.ndarray, X: np.ndarray) -> np.ndarray:
    """The distance from each point to the nearest hyperplane spanned by a facet (a lower bound
    of the distance to the boundary)."""
    N = V.shape[1]
    d = np.full(len(X), np.inf)
    for facet in F:
        P = V[facet]
        normal = np.linalg.svd(P[1:] - P[0])[2][-1] if N > 1 else np.ones(1)
        d = np.minimum(d, np.abs((X - P[0]) @ normal))
    return d


def off_boundary(rng, V, F, k, lo, hi, delta=0.05):
    """`k` points uniform in `[lo, hi]^N` at least `delta` from every facet's hyperplane."""
    N = V.shape[1]
    out = np.zeros((0, N))
    while len(out) < k:
        X = rng.uniform(lo, hi, (8 * k, N))
        out = np.vstack([out, X[hyperplane_distance(V, F, X) >= delta]])
    return out[:k]


def constructions():
    """(label, coordinates, V, F, points off the boundary) for each construction and dtype."""
    rng = np.random.default_rng(12)
    out = []
    concave = shapes.CONCAVE
    segs = np.array([[i, (i + 1) % 5] for i in range(5)])
    star = shapes.star(10)
    open_segs = np.array([[i, i + 1] for i in range(9)])
    skeleton = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.5], [2.0, -0.5], [1.0, 1.0]])
    walk = np.array([0, 1, 3, 1, 2, 1, 4, 1])
    edges = np.array([[0, 1], [1, 2], [1, 3], [1, 4]])
    sq_segs = np.array([[i, (i + 1) % 4] for i in range(4)])
    convex = shapes.regular(7)
    conv_segs = np.array([[i, (i + 1) % 7] for i in range(7)])
    X2 = off_boundary(rng, concave, segs, 150, -0.5, 2.5)
    Xs = off_boundary(rng, star, open_segs, 150, -1.5, 1.5)
    Xk = off_boundary(rng, skeleton, edges, 150, -0.5, 2.5)
    Xq = off_boundary(rng, SQUARE, sq_segs, 150, -0.5, 1.5)
    r = np.sqrt(rng.uniform(0, 0.7, 150))
    t = rng.uniform(0, 2 * np.pi, 150)
    inside = np.column_stack([r * np.cos(t), r * np.sin(t)])
    solids = []
    for N in (3, 4, 5):
        V, F = shapes.cross_polytope(N)
        solids.append((N, V, F, off_boundary(rng, V, F, 100, -1.5, 1.5)))
    tV, tF = shapes.tetrahedron()
    Xt = off_boundary(rng, tV, tF, 100, -0.5, 1.5)
    for dtype in (np.float64, np.float32):
        c = lambda V: np.asarray(V, dtype=dtype)
        out += [
            ("ys polygon", gbc.YanSchaefer(c(concave)), concave, segs, X2),
            ("ys beta2 alpha1", gbc.YanSchaefer(c(concave), beta=2, alpha=1), concave, segs, X2),
            ("ys beta3.5 alpha-0.5", gbc.YanSchaefer(c(concave), beta=3.5, alpha=-0.5), concave, segs, X2),
            ("ys edge list", gbc.YanSchaefer(c(concave), segs), concave, segs, X2),
            ("ys polyline", gbc.YanSchaefer.polyline(c(star)), star, open_segs, Xs),
            ("ys closed walk", gbc.YanSchaefer.closed_walk(c(skeleton), walk, beta=2, alpha=1),
             skeleton, edges, Xk),
            ("ys with pairs", gbc.YanSchaefer.with_pairs(c(SQUARE), sq_segs, [[0, 1], [1, 2], [2, 3], [3, 0]]),
             SQUARE, sq_segs, Xq),
            ("mean value 2d", gbc.MeanValue2d(c(concave)), concave, segs, X2),
            ("wachspress", gbc.Wachspress(c(convex)), convex, conv_segs, inside),
            ("discrete harmonic", gbc.DiscreteHarmonic(c(convex)), convex, conv_segs, inside),
        ]
        for N, V, F, X in solids:
            out.append((f"ys cross-polytope {N}d", gbc.YanSchaefer(c(V), F), V, F, X))
            out.append((f"ys cross-polytope {N}d beta2 alpha1",
                        gbc.YanSchaefer(c(V), F, beta=2, alpha=1), V, F, X))
        V, F, X = solids[0][1:]
        out.append(("mean value 3d", gbc.MeanValue3d(c(V), F), V, F, X))
        out.append(("ys tetrahedron", gbc.YanSchaefer(c(tV), tF), tV, tF, Xt))
    return out


CASES = constructions()
IDS = [f"{label} {coords.dtype}" for label, coords, *_ in CASES]
F64 = [i for i, (_, coords, *_) in enumerate(CASES) if coords.dtype == np.float64]


@pytest.fixture(params=range(len(CASES)), ids=IDS)
def case(request):
    return CASES[request.param]


@pytest.fixture(params=F64, ids=[IDS[i] for i in F64])
def case64(request):
    return CASES[request.param]


def scale_of(G: np.ndarray) -> float:
    return max(1.0, float(np.abs(G.astype(np.float64)).max()))


def slack(label: str) -> float:
    """How many times the family's rounding bound a construction's gradients may miss by:
    MeanValue3d's come from quadrature rules and closed forms whose rounding adds up over the
    triangles (the crate's tests measured the identities to 1.4e-13 in float64, about 600 eps,
    before 2026-12-25, and to 1e-14 since; the README's Gradients section)."""
    return 1024.0 if label == "mean value 3d" else 1.0


# -- the differentiated identities ---------------------------------------------------------

def test_gradients_sum_to_zero(case):
    """sum_v grad lambda_v = 0: the derivative of the partition of unity."""
    _, coords, V, F, X = case
    G = gradients_or_skip(coords, X)
    assert G.dtype == coords.dtype and G.shape == (len(X), len(V), V.shape[1])
    residual = np.abs(G.astype(np.float64).sum(axis=1)).max()
    assert residual <= 4 * len(V) * EPS[coords.dtype.type] * scale_of(G)


def test_gradients_reproduce_the_identity(case):
    """sum_v V[v] (grad lambda_v)^T = I: the derivative of linear precision."""
    label, coords, V, F, X = case
    G = gradients_or_skip(coords, X).astype(np.float64)
    Vc = np.asarray(V, dtype=coords.dtype).astype(np.float64)
    J = np.einsum("vj,kvl->kjl", Vc, G)
    N = V.shape[1]
    bound = 4 * len(V) * EPS[coords.dtype.type] * scale_of(G) * slack(label)
    assert np.abs(J - np.eye(N)).max() <= bound


def test_gradients_agree_with_central_differences(case64):
    """(lambda(x + h e_j) - lambda(x - h e_j)) / 2h at points at least 0.05 from the boundary
    (truncation error h^2 / d^3, rounding error eps / h: about 1e-10 here)."""
    _, coords, V, F, X = case64
    G = gradients_or_skip(coords, X)
    h = 1e-6
    for j in range(V.shape[1]):
        step = np.zeros(V.shape[1])
        step[j] = h
        fd = (coords.coordinates(X + step) - coords.coordinates(X - step)) / (2 * h)
        assert np.abs(fd - G[:, :, j]).max() <= 1e-8 * scale_of(G), j


def test_float32_gradients_agree_with_float64(case):
    """The float32 object's gradients are those of float64 to float32's precision (at the
    same, float32-rounded, points)."""
    label, coords, V, F, X = case
    if coords.dtype != np.float32:
        pytest.skip("float32 objects only")
    X32 = np.asarray(X, dtype=np.float32)
    G32 = gradients_or_skip(coords, X32)
    twin = next(c for l, c, *_ in CASES if l == label and c.dtype == np.float64)
    G64 = twin.gradients(X32.astype(np.float64))
    assert G32.dtype == np.float32
    assert np.abs(G32 - G64).max() <= 64 * EPS[np.float32] * scale_of(G64) * slack(label)


# -- the same values however they are asked for -------------------------------------------

def test_values_and_gradients_equal_the_separate_calls_bit_for_bit(case):
    _, coords, V, F, X = case
    G = gradients_or_skip(coords, X)
    lam, G2 = coords.coordinates_and_gradients(X)
    assert same_bits(lam, coords.coordinates(X))
    assert same_bits(G2, G)
    assert lam.flags.c_contiguous and G.flags.c_contiguous and G.flags.owndata


@pytest.mark.parametrize("threads", [1, 2, 3, None])
def test_batches_equal_single_points(case, threads):
    _, coords, V, F, X = case
    G = gradients_or_skip(coords, X, threads=threads)
    lam, G2 = coords.coordinates_and_gradients(X, threads=threads)
    one = [coords.coordinates_and_gradients(X[i:i + 1], threads=1) for i in range(len(X))]
    assert same_bits(G, np.concatenate([g for _, g in one]))
    assert same_bits(G2, G)
    assert same_bits(lam, np.concatenate([v for v, _ in one]))


def test_any_thread_count_gives_the_same_bits_on_a_large_batch():
    V, F = shapes.cross_polytope(3)
    coords = gbc.YanSchaefer(V, F, beta=2, alpha=1)
    X = np.random.default_rng(5).uniform(-1.2, 1.2, (20_000, 3))
    lam1, G1 = coords.coordinates_and_gradients(X, threads=1)
    for threads in (2, 7, None):
        lam, G = coords.coordinates_and_gradients(X, threads=threads)
        assert same_bits(lam, lam1) and same_bits(G, G1), threads
    b1 = gbc.Binding(coords, X, gradients=True, threads=1).jacobians(V * 2, threads=1)
    for threads in (2, None):
        b = gbc.Binding(coords, X, gradients=True, threads=threads)
        assert same_bits(b.jacobians(V * 2, threads=threads), b1), threads


# -- agreement with the Rust crate ---------------------------------------------------------

JACOBIAN_CASES = sorted(n for n, c in reference_cases().items() if "jacobians" in c["arrays"])


def test_reference_has_gradients_for_the_family_in_every_dimension_and_dtype():
    cases = reference_cases().values()
    assert all(("gradients" in c["arrays"]) != ("gradient_error" in c) for c in cases)
    ys = [c for c in cases if c["class"] == "YanSchaefer"]
    assert all("gradients" in c["arrays"] for c in ys)
    assert {(c["dim"], c["dtype"]) for c in ys if "jacobians" in c["arrays"]} == {
        (d, t) for d in (2, 3, 4, 5) for t in ("<f8", "<f4")
    }


@pytest.mark.parametrize("threads", [1, None])
def test_gradients_equal_the_crate_bit_for_bit(case_name, threads):
    """The crate's `batch::gradient_batch` at the case's weight points (off the boundary), or,
    where the crate has no gradients, its error as the package's EvaluationError."""
    case = reference_cases()[case_name]
    coords = build(case)
    X = load(case, "X_weights")
    if "gradient_error" in case:
        with pytest.raises(gbc.EvaluationError) as info:
            coords.coordinates_and_gradients(X, threads=threads)
        assert info.value.row is None
        assert str(info.value) == f"{case['class']}: {case['gradient_error']}"
        with pytest.raises(gbc.EvaluationError, match=case["gradient_error"]):
            gbc.Binding(coords, X, gradients=True, threads=threads)
        return
    lam, G = coords.coordinates_and_gradients(X, threads=threads)
    assert_bits_equal(lam, load(case, "gradient_values"))
    assert_bits_equal(G, load(case, "gradients"))
    assert_bits_equal(coords.gradients(X, threads=threads), load(case, "gradients"))


@pytest.mark.parametrize("jacobian_case", JACOBIAN_CASES)
def test_jacobians_equal_the_crate_bit_for_bit(jacobian_case):
    case = reference_cases()[jacobian_case]
    coords = build(case)
    for threads in (1, None):
        binding = gbc.Binding(coords, load(case, "X_weights"), gradients=True, threads=threads)
        assert binding.has_gradients
        J = binding.jacobians(load(case, "V_new"), threads=threads)
        assert_bits_equal(J, load(case, "jacobians"))


# -- Jacobians of the deformation ----------------------------------------------------------

def test_jacobians_of_the_rest_pose_and_of_affine_motions(case):
    label, coords, V, F, X = case
    gradients_or_skip(coords, X[:1])
    binding = gbc.Binding(coords, X, gradients=True)
    N = V.shape[1]
    tol = 4 * len(V) * EPS[coords.dtype.type] * scale_of(coords.gradients(X)) * slack(label)
    rest = binding.jacobians(np.asarray(V, dtype=coords.dtype))
    assert rest.dtype == coords.dtype and rest.shape == (len(X), N, N)
    assert np.abs(rest - np.eye(N)).max() <= tol
    rng = np.random.default_rng(N)
    A = np.eye(N) + 0.3 * rng.standard_normal((N, N))
    J = binding.jacobians(V @ A.T + rng.standard_normal(N))
    assert np.abs(J - A).max() <= 4 * tol * np.abs(A).max()


def test_jacobians_are_the_cage_times_the_gradients_and_the_derivative_of_deform(case64):
    _, coords, V, F, X = case64
    G = gradients_or_skip(coords, X)
    rng = np.random.default_rng(1)
    V_new = V * 1.5 + 0.2 * rng.standard_normal(V.shape)  # not affine
    J = gbc.Binding(coords, X, gradients=True).jacobians(V_new)
    expected = np.einsum("vj,kvl->kjl", V_new, G)
    assert np.abs(J - expected).max() <= 1e-13 * scale_of(expected)
    h = 1e-6
    for l in range(V.shape[1]):
        step = np.zeros(V.shape[1])
        step[l] = h
        fd = (gbc.Binding(coords, X + step).deform(V_new)
              - gbc.Binding(coords, X - step).deform(V_new)) / (2 * h)
        assert np.abs(fd - J[:, :, l]).max() <= 1e-8 * scale_of(J), l


def test_normals_carried_by_the_inverse_transpose():
    """A small segment through each point, deformed: its image's direction is J t, and the
    normal n (n . t = 0) carried by inv(J).T stays orthogonal to it."""
    coords = gbc.YanSchaefer(shapes.CONCAVE)
    rng = np.random.default_rng(2)
    X = off_boundary(rng, shapes.CONCAVE, np.array([[i, (i + 1) % 5] for i in range(5)]), 200, 0, 2)
    V_new = shapes.CONCAVE + 0.3 * rng.standard_normal(shapes.CONCAVE.shape)
    J = gbc.Binding(coords, X, gradients=True).jacobians(V_new)
    angle = rng.uniform(0, np.pi, len(X))
    t = np.column_stack([np.cos(angle), np.sin(angle)])
    n = np.column_stack([-t[:, 1], t[:, 0]])
    h = 1e-7
    moved = (gbc.Binding(coords, X + h * t).deform(V_new)
             - gbc.Binding(coords, X - h * t).deform(V_new)) / (2 * h)
    carried = np.einsum("kji,kj->ki", np.linalg.inv(J), n)  # inv(J).T @ n
    size = np.linalg.norm(carried, axis=1) * np.linalg.norm(moved, axis=1)
    assert (np.abs(np.einsum("ki,ki->k", carried, moved)) <= 1e-6 * size).all()


# -- near the boundary ---------------------------------------------------------------------

def test_gradients_are_finite_and_exact_next_to_facets_and_vertices():
    """1e-12 from an edge and from a vertex, 1e-300 from a vertex, inside and outside: finite
    gradients that satisfy both identities (the crate checks their accuracy against
    double-double)."""
    V = shapes.CONCAVE
    coords = gbc.YanSchaefer(V)
    X = np.array([
        [1.0, 1e-12], [1.0, -1e-12], [2 - 1e-12, 0.5], [2 + 1e-12, 0.5],
        [1e-300, 1e-300], [-1e-300, -1e-300], [1e-300, -2e-300], [-3e-300, 1e-300],
        [2 - 1e-12, 1e-12], [1 + 1e-12, 0.4 - 1e-12], [1.5, 0.7 - 1e-12], [1e-12, 0.5],
    ])
    lam, G = coords.coordinates_and_gradients(X)
    assert np.isfinite(G).all()
    scale = scale_of(G)
    assert np.abs(G.sum(axis=1)).max() <= 1e-13 * scale
    assert np.abs(np.einsum("vj,kvl->kjl", V, G) - np.eye(2)).max() <= 1e-13 * scale


def test_gradients_next_to_a_3d_facet_and_vertex():
    V, F = shapes.cross_polytope(3)
    coords = gbc.YanSchaefer(V, F)
    c = (1 - 1e-12) / 3
    X = np.array([[c, c, c], [1 - 1e-12, 0, 0], [1 + 1e-12, 0, 0], [-(c + 2e-12), c, c]])
    G = coords.gradients(X)
    assert np.isfinite(G).all()
    scale = scale_of(G)
    assert np.abs(G.sum(axis=1)).max() <= 1e-13 * scale
    assert np.abs(np.einsum("vj,kvl->kjl", V, G) - np.eye(3)).max() <= 1e-13 * scale


# -- errors --------------------------------------------------------------------------------

@pytest.mark.parametrize("threads", [1, None])
def test_on_the_boundary_the_error_names_the_row_and_the_facet(threads):
    coords = gbc.YanSchaefer(SQUARE)
    X = np.array([[0.5, 0.5], [0.25, 0.25], [1.0, 0.5], [0.0, 0.5]])
    message = ("row 2 of X: the point lies on facet 1, where the homogeneous weights are infinite "
               "and the gradients are not evaluated")
    for method in (coords.gradients, coords.coordinates_and_gradients,
                   lambda X, threads: gbc.Binding(coords, X, gradients=True, threads=threads)):
        with pytest.raises(gbc.EvaluationError) as info:
            method(X, threads=threads)
        assert info.value.row == 2
        assert str(info.value) == message
    # The coordinates are defined there, and a binding without gradients binds it.
    assert np.array_equal(coords.coordinates(X[2:3]), [[0.0, 0.5, 0.5, 0.0]])
    assert len(gbc.Binding(coords, X)) == 4


def test_at_a_vertex_the_error_names_a_facet_of_the_vertex():
    coords = gbc.YanSchaefer(SQUARE)
    with pytest.raises(gbc.EvaluationError) as info:
        coords.gradients(np.array([[0.5, 0.5], [1.0, 1.0]]))
    assert info.value.row == 1
    facet = int(str(info.value).split("facet ")[1].split(",")[0])
    assert facet in (1, 2)  # the edges (1, 2) and (2, 3) hold vertex 2


def test_a_batch_names_the_first_bad_row_among_many():
    coords = gbc.YanSchaefer(*shapes.cross_polytope(4))
    X = np.random.default_rng(0).uniform(0.01, 0.2, size=(10_000, 4))
    X[7_001, 3] = np.nan
    X[8_000] = [0.25, 0.25, 0.25, 0.25]  # on a facet
    X[9_000, 0] = np.inf
    for threads in (1, 2, None):
        for method in (coords.gradients, coords.coordinates_and_gradients,
                       lambda X, threads: gbc.Binding(coords, X, gradients=True, threads=threads)):
            with pytest.raises(gbc.EvaluationError) as info:
                method(X, threads=threads)
            assert info.value.row == 7_001
            assert str(info.value) == "row 7001 of X: the query point has a NaN or infinite coordinate on axis 3"
        X2 = X.copy()
        X2[7_001] = 0.1
        with pytest.raises(gbc.EvaluationError, match="row 8000 of X: the point lies on facet"):
            coords.gradients(X2, threads=threads)


@pytest.mark.parametrize("make", [
    lambda: gbc.MeanValue2d(shapes.CONCAVE),
    lambda: gbc.Wachspress(SQUARE),
    lambda: gbc.DiscreteHarmonic(SQUARE),
    lambda: gbc.MeanValue3d(*shapes.cross_polytope(3)),
])
def test_every_classic_construction_provides_gradients(make):
    coords = make()
    X = np.full((3, coords.dim), 0.1)
    G = coords.gradients(X)
    assert G.shape == (3, coords.vertex_count, coords.dim) and np.isfinite(G).all()
    lam, G2 = coords.coordinates_and_gradients(X, threads=1)
    assert same_bits(G, G2) and same_bits(lam, coords.coordinates(X))
    assert np.abs(G.sum(axis=1)).max() <= 1e-13 * scale_of(G)


@pytest.mark.parametrize(
    "X, message",
    [
        (np.zeros(2), r"X must be a 2-D array \(one row per point\), got shape \(2,\)"),
        (np.zeros((5, 3)), r"X must have shape \(k, 2\): 2 coordinates per row"),
        ([[0.0, 0.0], [1.0]], None),
    ],
)
def test_badly_shaped_points_are_value_errors(X, message):
    coords = gbc.YanSchaefer(SQUARE)
    for method in (coords.gradients, coords.coordinates_and_gradients,
                   lambda X: gbc.Binding(coords, X, gradients=True)):
        with pytest.raises(ValueError, match=message) as info:
            method(X)
        assert not isinstance(info.value, gbc.EvaluationError)


def test_non_real_points_and_bad_threads():
    coords = gbc.YanSchaefer(SQUARE)
    with pytest.raises(TypeError, match="X must hold real numbers"):
        coords.gradients(np.zeros((3, 2), dtype=complex))
    with pytest.raises(TypeError, match="X must hold real numbers"):
        coords.coordinates_and_gradients([[None, None]])
    for threads in (0, -1, 1025):
        with pytest.raises(ValueError, match="threads"):
            coords.gradients(np.full((4, 2), 0.25), threads=threads)
        with pytest.raises(ValueError, match="threads"):
            gbc.Binding(coords, np.full((4, 2), 0.25), gradients=True).jacobians(SQUARE, threads=threads)
    with pytest.raises(TypeError):
        coords.gradients(np.full((4, 2), 0.25), threads=1.5)


def test_jacobians_need_a_binding_with_gradients_and_the_right_cage():
    coords = gbc.YanSchaefer(SQUARE)
    X = np.array([[0.5, 0.5], [0.2, 0.7]])
    plain = gbc.Binding(coords, X)
    assert not plain.has_gradients
    with pytest.raises(ValueError, match=r"made without gradients: bind with Binding\(coords, X, gradients=True\)"):
        plain.jacobians(SQUARE)
    binding = gbc.Binding(coords, X, gradients=True)
    assert binding.has_gradients and "gradients=True" in repr(binding)
    with pytest.raises(ValueError, match=r"V_new must have shape \(4, 2\): one new position per cage vertex, got 3 rows"):
        binding.jacobians(SQUARE[:3])
    with pytest.raises(ValueError, match=r"V_new must have shape \(k, 2\)"):
        binding.jacobians(np.zeros((4, 3)))
    with pytest.raises(TypeError):
        binding.jacobians(SQUARE.astype(complex))
    # Deforming works as without gradients.
    assert same_bits(binding.deform(SQUARE * 2), plain.deform(SQUARE * 2))


# -- arrays --------------------------------------------------------------------------------

@pytest.mark.parametrize("N", [2, 3, 4, 5])
def test_no_points_give_empty_results(N):
    V, F = shapes.cross_polytope(N)
    coords = gbc.YanSchaefer(V, F)
    X = np.zeros((0, N))
    assert coords.gradients(X).shape == (0, 2 * N, N)
    lam, G = coords.coordinates_and_gradients(X)
    assert lam.shape == (0, 2 * N) and G.shape == (0, 2 * N, N)
    binding = gbc.Binding(coords, X, gradients=True)
    assert len(binding) == 0 and binding.jacobians(V).shape == (0, N, N)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_the_dtype_follows_V_and_any_layout_gives_the_same_bits(dtype):
    coords = gbc.YanSchaefer(shapes.star(12).astype(dtype), beta=2, alpha=1)
    X = np.random.default_rng(2).uniform(-1.2, 1.2, (500, 2))
    lam, G = coords.coordinates_and_gradients(X)
    assert lam.dtype == G.dtype == dtype
    wide = np.zeros((len(X), 5))
    wide[:, 1:3] = X
    for Y in (np.asfortranarray(X), wide[:, 1:3], np.repeat(X, 2, axis=0)[::2], X.astype(">f8"),
              X.astype(np.float32), X.tolist()):
        expected = coords.gradients(np.ascontiguousarray(Y, dtype=np.float64))
        assert same_bits(coords.gradients(Y), expected)
    binding = gbc.Binding(coords, X, gradients=True)
    V_new = shapes.star(12) * 2
    J = binding.jacobians(V_new)
    assert J.dtype == dtype and J.flags.c_contiguous and J.flags.owndata
    assert same_bits(binding.jacobians(np.asfortranarray(V_new)), J)
    assert same_bits(gbc.Binding(coords, wide[:, 1:3], gradients=True).jacobians(V_new), J)


def test_a_million_points():
    coords = gbc.YanSchaefer(shapes.CONCAVE)
    X = np.random.default_rng(4).uniform(-0.5, 2.5, (1_000_000, 2))
    lam, G = coords.coordinates_and_gradients(X)
    assert G.shape == (1_000_000, 5, 2) and np.isfinite(G).all()
    scale = scale_of(G)
    assert np.abs(G.sum(axis=1)).max() <= 1e-12 * scale
    assert np.abs(np.einsum("vj,kvl->kjl", shapes.CONCAVE, G) - np.eye(2)).max() <= 1e-12 * scale
    assert same_bits(coords.gradients(X, threads=1), G)


def test_the_gil_is_released_during_a_gradient_batch():
    coords = gbc.YanSchaefer(shapes.star(256))
    X = np.random.default_rng(6).uniform(-1.2, 1.2, (50_000, 2))
    worker = threading.Thread(target=lambda: coords.gradients(X, threads=1))
    start = time.perf_counter()
    worker.start()
    longest, last = 0.0, time.perf_counter()
    while worker.is_alive():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    duration = time.perf_counter() - start
    assert duration > 0.05
    assert longest < 0.5 * duration


# -- nothing crashes -----------------------------------------------------------------------

@pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")
@pytest.mark.parametrize("seed", range(20))
def test_random_shapes_never_panic(seed):
    """Hostile shapes and points: finite gradients and Jacobians or the package's exceptions."""
    from test_robustness import hostile_points, hostile_vertices

    rng = np.random.default_rng(1000 + seed)
    N = int(rng.integers(2, 6))
    n = int(rng.integers(N, 3 * N + 3))
    for dtype in (np.float64, np.float32):
        with np.errstate(all="ignore"):
            V = hostile_vertices(rng, n, N).astype(dtype)
            X = hostile_points(rng, 40, N, float(np.abs(V).max()) or 1.0)
        F = rng.integers(0, n + 1, size=(int(rng.integers(1, 4 * n)), N))
        beta = float(rng.choice([1.0, 1.5, 2.0, 7.0, 64.0]))
        alpha = [None, 0.0, 1.0, -3.0, 50.0][int(rng.integers(5))]
        makers = [lambda: gbc.YanSchaefer(V, F, beta=beta, alpha=alpha)]
        if N == 2:
            makers += [lambda: gbc.YanSchaefer(V, beta=beta, alpha=alpha),
                       lambda: gbc.YanSchaefer.polyline(V, beta=beta), lambda: gbc.MeanValue2d(V)]
        for make in makers:
            try:
                coords = make()
            except gbc.ShapeError:
                continue
            for i in range(len(X)):
                try:
                    lam, G = coords.coordinates_and_gradients(X[i:i + 1])
                except gbc.EvaluationError:
                    continue
                assert np.isfinite(lam).all() and np.isfinite(G).all()
                J = gbc.Binding(coords, X[i:i + 1], gradients=True).jacobians(V)
                assert J.shape == (1, N, N) and J.dtype == dtype
