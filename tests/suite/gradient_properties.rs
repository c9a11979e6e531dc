//! Properties of the family's gradients beyond their accuracy at chosen probes
//! (`gradient_accuracy`), by proptest in 2D to 5D over every topology (closed polygons, which
//! take the ring path; polylines, closed walks, trees, graphs and polygons with holes, which take
//! the open 2D path; closed and open meshes and a non-manifold sheet in 3D; simplex boundaries,
//! cross-polytopes and open cross-polytopes in 4D and 5D), `beta` in {1, 1.5, 2, 3} and every
//! `Weighting` (`Unit`, `ridge_distance` with alpha 1, 2 and 0.5, `custom_with_gradient`; a
//! `custom` `c` without gradient is a typed error):
//! - the differentiated identities `sum_v grad lambda_v = 0` and
//!   `sum_v P_v (grad lambda_v)^T = I` to `1e-13` (relative to `max(1, max |grad|)`, and to
//!   `max(1, max |P|)` for the second) in a box around the shape, from `1e-14` to `0.1` of a
//!   facet, from `1e-12` to `0.1` of a vertex and up to `1e6` times the size;
//! - the values equal to `evaluate`'s and `gradient_rows` equal to one point at a time, bit for
//!   bit;
//! - agreement to `1e-12` with eighth-order central differences of the double-double reference
//!   values (`gradient_reference`) at points at least `0.05` from every facet's hyperplane;
//!
//! and `f32` against `f64` to `f32`'s precision; finite gradients 1e-12 from facets and 1e-300
//! from a vertex; `OnBoundary` exactly on facets and at vertices.

use super::common::{
    cross_polytope, dented_cube, graph, nonmanifold_sheet, octahedron, open_cross_polytope,
    open_sheet, perturb, regular_polygon, simplex_boundary, skeleton, star_polygon, to_f32,
    RandomPoints, Rng,
};
use super::gradient_accuracy::{
    concave_heptagon, custom_reference, custom_weighting, shape_4d, shapes_2d, shapes_3d,
    square_with_hole,
};
use super::gradient_reference::*;
use gbc::{
    BarycentricCoordinates, ControlShape, EvalError, Point, Weighting, Workspace, YanSchaefer,
};
use proptest::prelude::{any, prop_assert, proptest, ProptestConfig, TestCaseError};

/// The identities' tolerance (relative to `max(1, max |grad|)`, and `max(1, max |P|)`).
const IDENTITY_TOL: f64 = 1e-13;
/// The tolerance of the agreement with central differences (relative to `max(1, max |grad|)`).
const DIFFERENCES_TOL: f64 = 1e-12;
/// Points at least this far from every facet's hyperplane are compared with central
/// differences.
const AWAY: f64 = 0.05;
/// `f32::EPSILON / f64::EPSILON`: how much larger `f32`'s tolerances are.
const F32_SCALE: f64 = (f32::EPSILON as f64) / f64::EPSILON;

/// The 2D shapes: 0 a closed polygon (the ring path), 1 a polyline, 2 the closed walk around
/// the skeleton, 3 the skeleton tree, 4 the two-component graph, 5 a polygon with a hole (the
/// open 2D path).
fn topology_2d(kind: usize, seed: u64) -> ControlShape<f64, 2> {
    let mut rng = Rng(seed);
    match kind {
        0 => ControlShape::polygon(perturb(&star_polygon(6), &mut rng, 0.05)).unwrap(),
        1 => ControlShape::polyline(perturb(&regular_polygon(6, 1.0)[..5], &mut rng, 0.1)).unwrap(),
        2 => {
            let (v, _, walk) = skeleton();
            ControlShape::closed_walk(perturb(&v, &mut rng, 0.1), &walk).unwrap()
        }
        3 => {
            let (v, e, _) = skeleton();
            ControlShape::new(perturb(&v, &mut rng, 0.1), e).unwrap()
        }
        4 => {
            let (v, e) = graph();
            ControlShape::new(perturb(&v, &mut rng, 0.1), e).unwrap()
        }
        _ => {
            let hole = square_with_hole();
            ControlShape::new(
                perturb(hole.vertices(), &mut rng, 0.05),
                hole.facets().to_vec(),
            )
            .unwrap()
        }
    }
}

/// The 3D shapes: 0 the dented cube, 1 the octahedron (closed), 2 an open sheet, 3 the
/// three-fin sheet (a ridge of three facets).
fn topology_3d(kind: usize, seed: u64) -> ControlShape<f64, 3> {
    let (v, f) = match kind {
        0 => dented_cube(),
        1 => octahedron(),
        2 => open_sheet(),
        _ => nonmanifold_sheet(),
    };
    ControlShape::new(perturb(&v, &mut Rng(seed), 0.03), f).unwrap()
}

/// The shapes of 4D and up: 0 the simplex boundary, 1 the cross-polytope boundary, 2 the
/// cross-polytope boundary with the facets of two orthants removed (open).
fn topology_nd<const N: usize>(kind: usize, seed: u64) -> ControlShape<f64, N> {
    let (v, f) = match kind {
        0 => simplex_boundary::<N>(),
        1 => cross_polytope::<N>(),
        _ => open_cross_polytope::<N>(),
    };
    ControlShape::new(perturb(&v, &mut Rng(seed), 0.1), f).unwrap()
}

/// The weightings: 0 `c = 1`, 1 `c = r`, 2 `c = r^2`, 3 `c = r^0.5`, 4 a custom `c` with its
/// gradient; the crate's and the reference's.
fn weighting<const N: usize>(kind: usize) -> (Weighting<f64, N>, RefWeight<N>) {
    match kind {
        0 => (Weighting::Unit, RefWeight::Unit),
        1 => (Weighting::ridge_distance(1.0), RefWeight::Distance(1.0)),
        2 => (Weighting::ridge_distance(2.0), RefWeight::Distance(2.0)),
        3 => (Weighting::ridge_distance(0.5), RefWeight::Distance(0.5)),
        _ => (custom_weighting(), custom_reference()),
    }
}

/// How many weightings [`weighting`] has.
const WEIGHTINGS: usize = 5;

const BETAS: [f64; 4] = [1.0, 1.5, 2.0, 3.0];

/// Values and gradients at `x`.
fn with_gradients<T: gbc::Real, const N: usize>(
    c: &YanSchaefer<T, N>,
    x: &Point<T, N>,
) -> Result<(Vec<T>, Vec<T>), EvalError> {
    let n = c.vertex_count();
    let (mut l, mut g) = (vec![T::zero(); n], vec![T::zero(); n * N]);
    c.evaluate_with_gradients(x, &mut Workspace::new(), &mut l, &mut g)?;
    Ok((l, g))
}

/// The unit normals of the facets.
fn normals<const N: usize>(shape: &ControlShape<f64, N>) -> Vec<Point<f64, N>> {
    let v = shape.vertices();
    shape
        .facets()
        .iter()
        .map(|f| normal_of(&f.iter().map(|&i| v[i]).collect::<Vec<_>>()))
        .collect()
}

/// A lower bound on the distance from `x` to the shape: the smallest distance to a facet's
/// hyperplane.
fn distance_bound<const N: usize>(shape: &ControlShape<f64, N>, x: &Point<f64, N>) -> f64 {
    let v = shape.vertices();
    shape
        .facets()
        .iter()
        .zip(normals(shape))
        .map(|(f, n)| n.dot(&(x - v[f[0]])).abs())
        .fold(f64::INFINITY, f64::min)
}

/// A random point around `shape` of class `kind`: 0 in a box around it, 1 next to a facet (at
/// `10^-e`, `e` in 1..=14), 2 next to a vertex (at `10^-e`, `e` in 1..=12), 3 far (`3 10^e`,
/// `e` in 0..=6); see [`point_at`].
fn point<const N: usize>(
    shape: &ControlShape<f64, N>,
    kind: usize,
    rng: &mut Rng,
) -> (&'static str, Point<f64, N>) {
    let (class, e) = match kind {
        0 => ("box", 0),
        1 => ("facet", 1 + (rng.next_u64() % 14) as i32),
        2 => ("vertex", 1 + (rng.next_u64() % 12) as i32),
        _ => ("far", (rng.next_u64() % 7) as i32),
    };
    (class, point_at(shape, kind, e, rng))
}

/// A random point of class `kind` at exponent `e`: 0 in `[-2, 2]^N`, 1 at `10^-e` from a
/// random facet on either side (its foot inside the facet, every barycentric coordinate at
/// least `0.05 / N`), 2 at `10^-e` from a random vertex of a random facet (in a direction at
/// least 0.1 in cosine off the vertex's facets), 3 at `3 10^e` from the origin.
fn point_at<const N: usize>(
    shape: &ControlShape<f64, N>,
    kind: usize,
    e: i32,
    rng: &mut Rng,
) -> Point<f64, N> {
    let v = shape.vertices();
    let facets = shape.facets();
    let pick = |rng: &mut Rng, n: usize| (rng.next_u64() % n as u64) as usize;
    let fi = pick(rng, facets.len());
    let f: Vec<Point<f64, N>> = facets[fi].iter().map(|&i| v[i]).collect();
    match kind {
        0 => rng.point::<N>(2.0),
        1 => {
            let side = if rng.next_u64().is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            interior(&f, rng, 0.05) + normal_of(&f) * (side * 10f64.powi(-e))
        }
        2 => {
            let p = facets[fi][pick(rng, N)];
            let around: Vec<Point<f64, N>> = facets
                .iter()
                .zip(normals(shape))
                .filter(|(g, _)| g.contains(&p))
                .map(|(_, n)| n)
                .collect();
            v[p] + transverse(&[v[p]], &around, rng, 0.1) * 10f64.powi(-e)
        }
        _ => rng.unit::<N>() * (3.0 * 10f64.powi(e)),
    }
}

/// At `points`: finite gradients, the identities to [`IDENTITY_TOL`], values equal to
/// `evaluate`'s bit for bit, and `gradient_rows` equal to one point at a time bit for bit.
fn check_points<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    points: &[(&'static str, Point<f64, N>)],
) -> Result<(), TestCaseError> {
    let n = coords.vertex_count();
    let mut ws = Workspace::new();
    let (mut l, mut plain) = (vec![0.0; n], vec![0.0; n]);
    let mut g = vec![0.0; n * N];
    let (mut rows, mut grads) = (Vec::new(), Vec::new());
    for (class, x) in points {
        let r = coords.evaluate_with_gradients(x, &mut ws, &mut l, &mut g);
        prop_assert!(r.is_ok(), "{class} {x:?}: {r:?}");
        coords.evaluate(x, &mut ws, &mut plain).unwrap();
        prop_assert!(l == plain, "{class} {x:?}: values differ from evaluate's");
        prop_assert!(g.iter().all(|g| g.is_finite()), "{class} {x:?}: {g:?}");
        let (sum, linear) = identity_residuals(coords.shape().vertices(), &g);
        prop_assert!(
            sum <= IDENTITY_TOL && linear <= IDENTITY_TOL,
            "{class} {x:?}: identities {sum:e} {linear:e}"
        );
        rows.extend_from_slice(&l);
        grads.extend_from_slice(&g);
    }
    let xs: Vec<Point<f64, N>> = points.iter().map(|p| p.1).collect();
    let (mut batch, mut batch_g) = (vec![0.0; rows.len()], vec![0.0; grads.len()]);
    coords
        .gradient_rows(&xs, &mut ws, &mut batch, &mut batch_g)
        .unwrap();
    prop_assert!(batch == rows, "gradient_rows' values");
    prop_assert!(batch_g == grads, "gradient_rows' gradients");
    Ok(())
}

/// At `points` (at least [`AWAY`] from every facet's hyperplane): the gradients against
/// eighth-order central differences of the reference's double-double values, step about
/// `2^-8` of that distance (accurate to about `(step / distance)^8`, far below `1e-12`).
fn check_differences<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    reference: &Reference<N>,
    points: &[Point<f64, N>],
) -> Result<(), TestCaseError> {
    for x in points {
        let away = distance_bound(coords.shape(), x);
        let step = 2f64.powi(away.log2().floor() as i32 - 8);
        let (_, g) = with_gradients(coords, x).unwrap();
        let fd: Vec<f64> = reference
            .central_differences(x, step)
            .unwrap()
            .iter()
            .map(|d| d.to_f64())
            .collect();
        let err = gradient_error(&g, &fd);
        prop_assert!(
            err <= DIFFERENCES_TOL,
            "{x:?} ({away:.2e} from the facets' hyperplanes): {err:e}"
        );
    }
    Ok(())
}

/// The properties for one shape, `beta` (index into [`BETAS`]), weighting and seed: the points
/// of every class (two of each), and two points away from the boundary for the differences.
fn check<const N: usize>(
    shape: ControlShape<f64, N>,
    beta: usize,
    w: usize,
    seed: u64,
) -> Result<(), TestCaseError> {
    check_classes(shape, beta, w, seed, &[0, 1, 2, 3])
}

/// [`check`] with the points of the classes `kinds` only (see [`point`]).
fn check_classes<const N: usize>(
    shape: ControlShape<f64, N>,
    beta: usize,
    w: usize,
    seed: u64,
    kinds: &[usize],
) -> Result<(), TestCaseError> {
    let (weighting, reference) = weighting::<N>(w);
    let coords = YanSchaefer::new(shape.clone(), BETAS[beta], weighting).unwrap();
    let mut rng = Rng(seed);
    let points: Vec<(&'static str, Point<f64, N>)> = (0..8)
        .map(|i| point(&shape, kinds[i % kinds.len()], &mut rng))
        .collect();
    check_points(&coords, &points)?;
    let mut away = Vec::new();
    while away.len() < 2 {
        let (_, x) = point(&shape, if away.is_empty() { 0 } else { 3 }, &mut rng);
        if distance_bound(&shape, &x) >= AWAY {
            away.push(x);
        }
    }
    let reference = Reference::new(&shape, BETAS[beta], reference);
    check_differences(&coords, &reference, &away)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// In 2D without the points next to vertices (which main's 2D fast paths fail: see
    /// `identities_values_and_differences_2d_next_to_vertices`).
    #[test]
    fn identities_values_and_differences_2d(
        kind in 0usize..6, beta in 0usize..4, w in 0usize..WEIGHTINGS, seed in any::<u64>()
    ) {
        check_classes(topology_2d(kind, seed), beta, w, seed, &[0, 1, 3])?;
    }

    /// In 2D with every class of points, those next to vertices included.
    #[test]
    fn identities_values_and_differences_2d_next_to_vertices(
        kind in 0usize..6, beta in 0usize..4, w in 0usize..WEIGHTINGS, seed in any::<u64>()
    ) {
        check(topology_2d(kind, seed), beta, w, seed)?;
    }

    #[test]
    fn identities_values_and_differences_3d(
        kind in 0usize..4, beta in 0usize..4, w in 0usize..WEIGHTINGS, seed in any::<u64>()
    ) {
        check(topology_3d(kind, seed), beta, w, seed)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn identities_values_and_differences_4d(
        kind in 0usize..3, beta in 0usize..4, w in 0usize..WEIGHTINGS, seed in any::<u64>()
    ) {
        check(topology_nd::<4>(kind, seed), beta, w, seed)?;
    }

    /// In 5D without the points next to vertices (which main fails: see
    /// `identities_values_and_differences_5d_next_to_vertices`).
    #[test]
    fn identities_values_and_differences_5d(
        kind in 0usize..3, beta in 0usize..4, w in 0usize..WEIGHTINGS, seed in any::<u64>()
    ) {
        check_classes(topology_nd::<5>(kind, seed), beta, w, seed, &[0, 1, 3])?;
    }

    /// In 5D with every class of points, those next to vertices included.
    #[test]
    fn identities_values_and_differences_5d_next_to_vertices(
        kind in 0usize..3, beta in 0usize..4, w in 0usize..WEIGHTINGS, seed in any::<u64>()
    ) {
        check(topology_nd::<5>(kind, seed), beta, w, seed)?;
    }

    /// A custom `c` without its gradient: gradients are a typed error (values still work).
    #[test]
    fn custom_weight_without_gradient_is_a_typed_error(kind in 0usize..6, seed in any::<u64>()) {
        let shape = topology_2d(kind, seed);
        let coords = YanSchaefer::new(shape, 1.0, Weighting::custom(|_, _| 1.0)).unwrap();
        let x = Rng(seed).point::<2>(2.0);
        prop_assert!(coords.coordinates(&x).is_ok());
        prop_assert!(with_gradients(&coords, &x) == Err(EvalError::MissingWeightGradient));
    }
}

/// `f32` gradients against the `f64` gradients at the same (`f32`) points of the same (`f32`)
/// shapes, to `(1e-12 + 64 cond) f32::EPSILON / f64::EPSILON` (the accuracy bound of the `f64`
/// tests scaled to `f32`; `cond` as there, measured in `f64`), and the identities to
/// `1e-13 f32::EPSILON / f64::EPSILON`; at facet distances from 1e-5 (closer, `f32` rounds the
/// point onto the facet), vertex distances from 1e-5 (with `vertices`), and up to 1e6 times the
/// size.
fn f32_against_f64(vertices: bool) {
    fn check<const N: usize>(
        name: &str,
        shape: &ControlShape<f64, N>,
        seed: u64,
        vertices: bool,
    ) -> f64 {
        let shape = ControlShape::new(
            shape.vertices().iter().map(|p| p.map(|c| c as f32 as f64)),
            shape.facets().to_vec(),
        )
        .unwrap();
        let shape32 = ControlShape::new(to_f32(shape.vertices()), shape.facets().to_vec()).unwrap();
        let mut rng = Rng(seed);
        let mut points = Vec::new();
        for _ in 0..3 {
            for e in [5, 3, 1] {
                points.push(point_at(&shape, 1, e, &mut rng));
            }
            for e in [5, 2] {
                let x = point_at(&shape, 2, e, &mut rng);
                if vertices {
                    points.push(x);
                }
            }
            for e in [1, 3, 6] {
                points.push(point_at(&shape, 3, e, &mut rng));
            }
            points.push(point_at(&shape, 0, 0, &mut rng));
        }
        let mut worst = 0.0f64;
        for beta in [1.0, 2.0] {
            for (w, rw) in [
                (0, RefWeight::Unit),
                (1, RefWeight::Distance(1.0)),
                (2, RefWeight::Distance(2.0)),
            ] {
                let c64 = YanSchaefer::new(shape.clone(), beta, weighting(w).0).unwrap();
                let c32 = YanSchaefer::new(
                    shape32.clone(),
                    beta as f32,
                    match w {
                        0 => Weighting::Unit,
                        1 => Weighting::ridge_distance(1.0f32),
                        _ => Weighting::ridge_distance(2.0f32),
                    },
                )
                .unwrap();
                let reference = Reference::new(&shape, beta, rw);
                for x in &points {
                    let x32: Point<f32, N> = x.map(|c| c as f32);
                    let x = x32.map(|c| c as f64);
                    let (_, g64) = with_gradients(&c64, &x).unwrap();
                    let (_, g32) = with_gradients(&c32, &x32)
                        .unwrap_or_else(|e| panic!("{name}: {e:?} at {x32:?}"));
                    let g32: Vec<f64> = g32.iter().map(|&g| g as f64).collect();
                    let err = gradient_error(&g32, &g64);
                    let cond = reference.conditioning(&shape, &x);
                    let tol = (1e-12 + 64.0 * cond) * F32_SCALE;
                    assert!(
                        err <= tol,
                        "{name}, beta {beta}, c {w}: {err:e} > {tol:e} at {x32:?}"
                    );
                    let (sum, linear) = identity_residuals(shape.vertices(), &g32);
                    assert!(
                        sum.max(linear) <= IDENTITY_TOL * F32_SCALE,
                        "{name}, beta {beta}, c {w}: identities {sum:e} {linear:e} at {x32:?}"
                    );
                    worst = worst.max(err / F32_SCALE);
                }
            }
        }
        eprintln!("{name}: f32 against f64, worst error / (f32 eps / f64 eps) {worst:.1e}");
        worst
    }
    for (i, (name, shape)) in shapes_2d().into_iter().enumerate() {
        check(name, &shape, 800 + i as u64, vertices);
    }
    for (i, (name, shape)) in shapes_3d().into_iter().enumerate() {
        check(name, &shape, 810 + i as u64, vertices);
    }
    check("cross-polytope 4D", &shape_4d(), 820, vertices);
}

/// [`f32_against_f64`] at facet, far and box points.
#[test]
fn f32_gradients_match_f64_to_f32_precision() {
    f32_against_f64(false);
}

/// [`f32_against_f64`] with points next to vertices as well.
#[test]
fn f32_gradients_match_f64_to_f32_precision_next_to_vertices() {
    f32_against_f64(true);
}

/// The shape translated so that the first vertex of its first facet is at the origin, so that points `1e-300` from it are
/// representable.
fn at_origin<const N: usize>(shape: &ControlShape<f64, N>) -> ControlShape<f64, N> {
    let o = shape.vertices()[shape.facets()[0][0]];
    if o == Point::<f64, N>::zeros() {
        return shape.clone();
    }
    // (Translated, the facets around every ridge keep their angular order: the same pairs.)
    ControlShape::new(
        shape.vertices().iter().map(|p| p - o),
        shape.facets().to_vec(),
    )
    .unwrap()
}

/// How far from the vertex the reference is evaluated for points closer than that: the
/// reference's gradients near a vertex come from cancelling terms of size `1 / r`, so they
/// are accurate to about `1e-32 / r` (meaningless at `1e-100`), while the gradient in a
/// fixed direction changes by about `r` (measured: `4e-12` between `1e-12` and `1e-50` on the
/// concave 7-gon): at `1e-16` both are below `1e-15`.
const REFERENCE_AT: f64 = 1e-16;

/// Finite gradients (and the identities, and values equal to `evaluate`'s) at 1e-12 from every
/// facet, on both sides, and at `distances` from a vertex at the origin, where they match
/// the reference's at [`REFERENCE_AT`] in the same direction to 1e-12; for the parameters
/// `(beta, weighting)`.
fn near_boundary<const N: usize>(
    name: &str,
    shape: &ControlShape<f64, N>,
    seed: u64,
    parameters: &[(f64, usize)],
    distances: &[f64],
) {
    let shape = at_origin(shape);
    let v = shape.vertices();
    let o = shape.facets()[0][0];
    let mut rng = Rng(seed);
    let mut near_facets = Vec::new();
    for f in shape.facets() {
        let p: Vec<Point<f64, N>> = f.iter().map(|&i| v[i]).collect();
        let n = normal_of(&p);
        let foot = interior(&p, &mut rng, 0.05);
        near_facets.push(("facet", foot + n * 1e-12));
        near_facets.push(("facet", foot - n * 1e-12));
    }
    let around: Vec<Point<f64, N>> = shape
        .facets()
        .iter()
        .filter(|f| f.contains(&o))
        .map(|f| normal_of(&f.iter().map(|&i| v[i]).collect::<Vec<_>>()))
        .collect();
    let directions: Vec<Point<f64, N>> = (0..4)
        .map(|_| transverse(&[v[o]], &around, &mut rng, 0.1))
        .collect();
    let mut worst = 0.0f64;
    for &(beta, w) in parameters {
        let (weighting, reference_c) = weighting(w);
        let coords = YanSchaefer::new(shape.clone(), beta, weighting).unwrap();
        check_points(&coords, &near_facets).unwrap();
        let reference = Reference::new(&shape, beta, reference_c);
        for u in &directions {
            let tiny: Vec<(&str, Point<f64, N>)> =
                distances.iter().map(|r| ("vertex", u * *r)).collect();
            check_points(&coords, &tiny).unwrap();
            let exact = reference.at(&(u * REFERENCE_AT)).unwrap().gradients();
            for (_, x) in &tiny {
                let (_, g) = with_gradients(&coords, x).unwrap();
                let err = gradient_error(&g, &exact);
                assert!(err <= 1e-12, "{name}, beta {beta}, c {w}: {err:e} at {x:?}");
                worst = worst.max(err);
            }
        }
    }
    eprintln!("{name}: {distances:?} from a vertex, worst error {worst:.1e}");
}

/// The distances from the vertex of [`near_boundary`] that main passes.
const TINY: [f64; 4] = [1e-300, 1e-200, 1e-100, 1e-50];
/// Every distance from the vertex, down to [`REFERENCE_AT`].
const TINY_ALL: [f64; 6] = [1e-300, 1e-200, 1e-100, 1e-50, 1e-20, 1e-16];

/// [`near_boundary`] at [`TINY`] for `c = 1`, `beta = 1` in 2D (the ring path) and for
/// `c = 1`, `r`, `r^2` in 3D and 4D.
#[test]
fn finite_gradients_next_to_facets_and_vertices() {
    near_boundary(
        "concave 7-gon",
        &concave_heptagon(),
        900,
        &[(1.0, 0)],
        &TINY,
    );
    let all = [(1.0, 0), (2.0, 1), (3.0, 2)];
    for (i, (name, shape)) in shapes_3d().into_iter().enumerate() {
        near_boundary(name, &shape, 910 + i as u64, &all, &TINY);
    }
    near_boundary("cross-polytope 4D", &shape_4d(), 920, &all, &TINY);
}

/// [`near_boundary`] at [`TINY_ALL`] for every parameter in 2D, 3D and 4D.
#[test]
fn finite_gradients_next_to_vertices_at_every_distance() {
    let all = [(1.0, 0), (2.0, 1), (3.0, 2)];
    near_boundary("concave 7-gon", &concave_heptagon(), 900, &all, &TINY_ALL);
    for (i, (name, shape)) in shapes_3d().into_iter().enumerate() {
        near_boundary(name, &shape, 910 + i as u64, &all, &TINY_ALL);
    }
    near_boundary("cross-polytope 4D", &shape_4d(), 920, &all, &TINY_ALL);
}

/// The concave 7-gon, `c = 1`, `beta = 1`, `1e-20` from its vertex `P0` (the origin) in the
/// direction `(0.7826, 0.6225)` (inside): failed on main at 2f1d1e5 (identities `1.4e-8`);
/// passes since 435650d.
#[test]
fn identities_1e_20_from_a_polygon_vertex() {
    let coords = YanSchaefer::standard(concave_heptagon()).unwrap();
    let x = Point::from([7.825950385690104e-21, 6.22531128223456e-21]);
    check_points(&coords, &[("vertex", x)]).unwrap();
}

/// `OnBoundary` exactly at every vertex of every test shape and at points of facets that lie in
/// a coordinate hyperplane (exactly on them: the axis-aligned polygon's edges, the unperturbed
/// simplex boundaries' facets `x_k = 0` in 3D and 4D), naming a facet that holds the point; off
/// the shape on the line of an edge beyond its end (finite gradients there).
#[test]
fn on_boundary_exactly_on_facets_and_at_vertices() {
    fn holding<const N: usize>(
        coords: &YanSchaefer<f64, N>,
        x: &Point<f64, N>,
        candidates: &[usize],
    ) {
        let facets = coords.shape().facets();
        match with_gradients(coords, x) {
            Err(EvalError::OnBoundary { facet }) => assert!(
                candidates.contains(&facet),
                "{x:?}: facet {facet} ({:?}), expected one of {candidates:?}",
                facets[facet]
            ),
            other => panic!("{x:?}: {other:?}"),
        }
        // The values are defined there.
        assert!(coords.coordinates(x).is_ok());
    }
    /// At every vertex (and at `points`, on the facets given with them), for three parameters.
    fn check<const N: usize>(shape: &ControlShape<f64, N>, points: &[(Point<f64, N>, usize)]) {
        let v = shape.vertices();
        let facets = shape.facets();
        for (beta, w) in [(1.0, 0), (2.0, 2), (1.5, 3), (3.0, 4)] {
            let coords = YanSchaefer::new(shape.clone(), beta, weighting(w).0).unwrap();
            for (i, p) in v.iter().enumerate() {
                let with: Vec<usize> = (0..facets.len())
                    .filter(|&f| facets[f].contains(&i))
                    .collect();
                if !with.is_empty() {
                    holding(&coords, p, &with);
                }
            }
            for (x, f) in points {
                holding(&coords, x, &[*f]);
            }
        }
    }
    let axis = ControlShape::polygon([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]])
        .unwrap();
    let on_edges = [
        ([0.5, 0.0], 0),
        ([1.75, 0.0], 0),
        ([2.0, 0.25], 1),
        ([0.0, 0.625], 4),
    ]
    .map(|(x, f)| (Point::from(x), f));
    check(&axis, &on_edges);
    // The same edges as an open polyline (the open 2D path).
    let open = ControlShape::polyline([[0.0, 1.0], [0.0, 0.0], [2.0, 0.0], [2.0, 1.0]]).unwrap();
    let on_open =
        [([0.5, 0.0], 1), ([2.0, 0.25], 2), ([0.0, 0.625], 0)].map(|(x, f)| (Point::from(x), f));
    check(&open, &on_open);
    let c = YanSchaefer::standard(axis.clone()).unwrap();
    for x in [[2.5, 0.0], [-0.5, 0.0], [2.0, -0.5], [0.0, 1.5]] {
        let (_, g) = with_gradients(&c, &Point::from(x)).unwrap();
        assert!(g.iter().all(|g| g.is_finite()));
    }
    for (_, shape) in shapes_2d() {
        check(&shape, &[]);
    }
    for (_, shape) in shapes_3d() {
        check(&shape, &[]);
    }
    check(&shape_4d(), &[]);
    fn simplex_facets<const N: usize>() {
        let (v, f) = simplex_boundary::<N>();
        let shape = ControlShape::new(v, f.clone()).unwrap();
        // The facet without vertex `k + 1` (= e_k) lies in `x_k = 0`.
        let points: Vec<(Point<f64, N>, usize)> = (0..N)
            .map(|k| {
                let fi = f.iter().position(|g| !g.contains(&(k + 1))).unwrap();
                let x = Point::from_fn(|j, _| if j == k { 0.0 } else { 0.125 });
                (x, fi)
            })
            .collect();
        check(&shape, &points);
    }
    simplex_facets::<3>();
    simplex_facets::<4>();
}

/// The worst identity residual over `seeds` shapes from `make` and five random vertices each,
/// at distance `r` from the vertex (in a direction at least 0.1 in cosine off its facets).
fn worst_identities_near_vertices<const N: usize>(
    make: impl Fn(u64) -> ControlShape<f64, N>,
    beta: f64,
    r: f64,
    seeds: u64,
) -> f64 {
    let mut worst = 0.0f64;
    for seed in 0..seeds {
        let shape = make(seed);
        let coords = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap();
        let v = shape.vertices();
        let mut rng = Rng(seed * 7 + 1);
        for _ in 0..5 {
            let p = (rng.next_u64() % v.len() as u64) as usize;
            let around: Vec<Point<f64, N>> = shape
                .facets()
                .iter()
                .zip(normals(&shape))
                .filter(|(g, _)| g.contains(&p))
                .map(|(_, n)| n)
                .collect();
            if around.is_empty() {
                continue;
            }
            let x = v[p] + transverse(&[v[p]], &around, &mut rng, 0.1) * r;
            let (_, g) = with_gradients(&coords, &x).unwrap();
            let (sum, linear) = identity_residuals(v, &g);
            worst = worst.max(sum).max(linear);
        }
    }
    worst
}

/// The identities to [`IDENTITY_TOL`] from `1e-3` to `0.3` of a vertex in 3D to 5D, `beta` 1
/// to 3: where the gradients turn with the direction and several facets are near, `d`
/// measured from fixed vertices lost `beta eps / r` (`1.5e-13` at `3e-3` from an octahedron's
/// vertex, `beta = 3`; `1.04e-13` at `1e-2`, `beta = 2`, found by the proptests above).
#[test]
fn identities_hold_from_1e_3_to_0_3_of_a_vertex() {
    let mut failures = Vec::new();
    for beta in [1.0, 2.0, 3.0] {
        for r in [0.3, 0.1, 0.03, 0.01, 0.003, 0.001] {
            let worst = [
                (
                    "octahedron",
                    worst_identities_near_vertices(|s| topology_3d(1, s), beta, r, 12),
                ),
                (
                    "dented cube",
                    worst_identities_near_vertices(|s| topology_3d(0, s), beta, r, 12),
                ),
                (
                    "three fins",
                    worst_identities_near_vertices(|s| topology_3d(3, s), beta, r, 12),
                ),
                (
                    "4D cross",
                    worst_identities_near_vertices(|s| topology_nd::<4>(1, s), beta, r, 6),
                ),
                (
                    "4D simplex",
                    worst_identities_near_vertices(|s| topology_nd::<4>(0, s), beta, r, 6),
                ),
                (
                    "5D open cross",
                    worst_identities_near_vertices(|s| topology_nd::<5>(2, s), beta, r, 3),
                ),
            ];
            for (name, w) in worst {
                if w > IDENTITY_TOL {
                    failures.push(format!("{name}, beta {beta}, {r} from a vertex: {w:e}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The identities `1e-12` off an edge and `3e-3` to `1e-2` along it from one end, in 3D (the
/// boundary's form must keep the edge as its face there: the vertex, with `x - x0` of the
/// distance along the edge against `d` of about `1e-24`, would lose every digit).
#[test]
fn identities_hold_next_to_an_edge_near_its_end() {
    let mut failures = Vec::new();
    for (name, kind) in [("octahedron", 1), ("dented cube", 0), ("three fins", 3)] {
        for seed in 0..6u64 {
            let shape = topology_3d(kind, seed);
            let v = shape.vertices();
            let facets = shape.facets();
            let normals = normals(&shape);
            for beta in [1.0, 3.0] {
                let coords = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap();
                for (f, facet) in facets.iter().enumerate().take(4) {
                    let (a, b) = (facet[0], facet[1]);
                    // The facets on the edge (a, b): off the edge along their normals' sum.
                    let mut off = Point::<f64, 3>::zeros();
                    for (g, n) in facets.iter().zip(&normals) {
                        if g.contains(&a) && g.contains(&b) {
                            off += n;
                        }
                    }
                    let off = if off.norm() > 1e-3 {
                        off.normalize()
                    } else {
                        normals[f]
                    };
                    let along = (v[b] - v[a]).normalize();
                    for r in [3e-3, 1e-2] {
                        for side in [1.0, -1.0] {
                            let x = v[a] + along * r + off * (side * 1e-12);
                            let (_, g) = with_gradients(&coords, &x).unwrap();
                            let (sum, linear) = identity_residuals(v, &g);
                            if sum.max(linear) > IDENTITY_TOL {
                                failures.push(format!(
                                    "{name} seed {seed} beta {beta} edge ({a}, {b}) at {r}: {:e}",
                                    sum.max(linear)
                                ));
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Next to an edge of an open 5D cross-polytope, `1e-11` from one end (found by the proptests
/// above): the boundary's form took the edge's far end as the face, and the identities were
/// off by `1.5e-5`.
#[test]
fn identities_hold_next_to_an_edge_end_of_an_open_5d_cross_polytope() {
    let shape = topology_nd::<5>(2, 17869188729668858851);
    let coords = YanSchaefer::new(shape.clone(), 1.0, Weighting::Unit).unwrap();
    let x = Point::from([
        1.0634129384736815,
        -0.0565704008562148,
        0.007446140287163521,
        -0.08758360202671797,
        -0.0721963650315221,
    ]);
    let (_, g) = with_gradients(&coords, &x).unwrap();
    let (sum, linear) = identity_residuals(shape.vertices(), &g);
    assert!(
        sum <= IDENTITY_TOL && linear <= IDENTITY_TOL,
        "{sum:e} {linear:e}"
    );
}
