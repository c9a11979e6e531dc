//! Automatic differentiation through the crate: `YanSchaefer<num_dual::Dual64, N>` (any
//! `RealField + Copy` scalar evaluates), its gradients compared with the crate's own
//! (`evaluate_with_gradients`, accurate next to the boundary) and the differentiated
//! identities (`sum_v grad lambda_v = 0`, `sum_v P_v (grad lambda_v)^T = I`) of the dual
//! gradients themselves.
//!
//! Measured (`cargo test --release --test lib suite::dual_numbers -- --nocapture --test-threads
//! 1` prints every point): the largest difference from the crate's gradients, relative to
//! `max(1, |gradient|)`, on a concave heptagon (2D, through `evaluate`, which takes the closed
//! polygon fast path, and through the generic N-dimensional path) and on an icosphere with 162
//! vertices (3D, the generic path), c = 1 and beta = 1, inside (outside is the same within a
//! factor 2). The identities of the dual gradients fail by the same amounts, so these are
//! errors of the dual gradients, not of the reference.
//!
//! | distance | 2D edge, `evaluate` | 2D edge, generic | 2D vertex, `evaluate` / generic | 3D facet | 3D vertex |
//! |---|---|---|---|---|---|
//! | far (1e3, 1e6) | 4e-16 | 2e-16 | | 3e-16 | |
//! | 1e-2 | 1.2e-14 | 2e-16 | 3.4e-14 / 7e-16 | 5e-16 | 2.4e-14 |
//! | 1e-5 | 1.9e-11 | 4e-16 | 2.8e-11 / 1.8e-15 | 5e-16 | 5.1e-11 |
//! | 1e-8 | 1.5e-8 | 3e-16 | 2.8e-8 / 1.7e-15 | 1.3e-15 | 2.0e-8 |
//! | 1e-11 | 8.9e-6 | 3e-16 | | 1.1e-15 | |
//! | 1e-12 | | | 1.7e-4 / 1.3e-15 | | 4.4e-5 |
//! | 1e-14 | 1.6e-2 | 4e-16 | | 6.5e-16 | |
//!
//! With beta = 2 and c = r the rows are the same except 2D vertices through the generic path,
//! which lose digits like the others (1.3e-8 at 1e-8, 1.6e-4 at 1e-12). In 3D with c = r the
//! dual numbers are wrong by 2e-10 already at 1e-2 from a facet since main's 435650d (before:
//! as for c = 1): see the ignored test below.
//!
//! So automatic differentiation through the generic path is as accurate as the crate's own
//! gradients at every distance from a facet (down to 1e-14), and loses digits as `eps / r` at
//! distance `r` from a vertex (in 3D always; in 2D when `c` is not constant); through the 2D
//! fast paths it loses `eps / h` next to edges as well. Why: the fast paths' corner weights are
//! `(1 / (d1 d2))^beta`, of size `1 / h` with gradients of size `1 / h^2`, and the quotient rule
//! of `lambda = w / W` (which dual arithmetic applies) subtracts numbers of that size to leave
//! gradients of size 1: an absolute error of `eps / h`. The generic path rescales the weights
//! by the smallest product `q* = d1 d2`, which removes the `1 / h` of the one near facet (the
//! rescaled weights and their gradients are of size 1) but not near a vertex, where several
//! rescaled weights keep log-gradients of size `1 / r` (several facets, or the ridge distance
//! in `c`, are at distance `r`). The crate's `evaluate_with_gradients` centres the weights'
//! log-gradients before the quotient rule (`src/family/gradient.rs`). Closer than the value
//! path's snapping distance (1e-15 of the size here), the values are the facet's coordinates,
//! whose derivative along the normal is zero, so a dual gradient there is wrong by O(1); the
//! crate's `evaluate_with_gradients` reports the boundary (`EvalError::OnBoundary`) instead.
//!
//! What these tests assert: agreement to 1e-13 far away; to 1e-14 at every distance from a
//! facet (1e-2 to 1e-14) through the generic path, in 2D and 3D; and at most `64 eps / h`
//! (and 1e-13) through `evaluate` at 1e-2 to 1e-11 from a 2D edge and at 1e-2 to 1e-8 from a
//! vertex, for both weightings; the identities of the dual gradients to the same bounds.

use gbc::{shapes, BarycentricCoordinates, ControlShape, Point, Weighting, Workspace, YanSchaefer};
use num_dual::Dual64;

/// A concave heptagon (a reflex vertex at index 3), edge 0 on the x axis from the origin.
fn heptagon() -> Vec<Point<f64, 2>> {
    [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.2, 1.0],
        [1.3, 0.6],
        [1.4, 1.6],
        [0.3, 1.4],
        [-0.3, 0.7],
    ]
    .map(Point::from)
    .to_vec()
}

/// The same vertices as dual numbers (zero derivative part).
fn dual_vertices<const N: usize>(v: &[Point<f64, N>]) -> Vec<Point<Dual64, N>> {
    v.iter().map(|p| p.map(Dual64::from)).collect()
}

/// The pair of constructions (f64 and dual) with `beta` and `c = 1` or `c = r^alpha`.
fn pair<const N: usize>(
    v: &[Point<f64, N>],
    f: &[[usize; N]],
    beta: f64,
    alpha: Option<f64>,
) -> (YanSchaefer<f64, N>, YanSchaefer<Dual64, N>) {
    let plain = ControlShape::new(v.to_vec(), f.to_vec()).unwrap();
    let dual = ControlShape::new(dual_vertices(v), f.to_vec()).unwrap();
    let (wp, wd) = match alpha {
        None => (Weighting::Unit, Weighting::Unit),
        Some(a) => (
            Weighting::ridge_distance(a),
            Weighting::ridge_distance(Dual64::from(a)),
        ),
    };
    (
        YanSchaefer::new(plain, beta, wp).unwrap(),
        YanSchaefer::new(dual, Dual64::from(beta), wd).unwrap(),
    )
}

/// The gradients at `x` by forward-mode automatic differentiation: one evaluation per
/// coordinate direction, through `evaluate` (the 2D fast paths) or the generic path.
fn dual_gradients<const N: usize>(
    c: &YanSchaefer<Dual64, N>,
    x: &Point<f64, N>,
    generic: bool,
) -> Vec<f64> {
    let n = c.vertex_count();
    let mut g = vec![0.0; n * N];
    let mut ws = Workspace::new();
    let mut out = vec![Dual64::from(0.0); n];
    for k in 0..N {
        let mut xd = x.map(Dual64::from);
        xd[k] = Dual64::new(x[k], 1.0);
        if generic {
            c.evaluate_generic(&xd, &mut ws, &mut out).unwrap();
        } else {
            c.evaluate(&xd, &mut ws, &mut out).unwrap();
        }
        for v in 0..n {
            g[v * N + k] = out[v].eps;
        }
    }
    g
}

/// What one point measures: the dual gradients' largest difference from the crate's, and the
/// largest residual of their two identities, both relative to `max(1, |gradient|)`.
struct Measured {
    error: f64,
    identities: f64,
}

fn measure<const N: usize>(
    plain: &YanSchaefer<f64, N>,
    dual: &YanSchaefer<Dual64, N>,
    x: Point<f64, N>,
    generic: bool,
) -> Measured {
    let n = plain.vertex_count();
    let (mut l, mut g) = (vec![0.0; n], vec![0.0; n * N]);
    plain
        .evaluate_with_gradients(&x, &mut Workspace::new(), &mut l, &mut g)
        .unwrap_or_else(|e| panic!("{e} at {x:?}"));
    let gd = dual_gradients(dual, &x, generic);
    let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let error = g
        .iter()
        .zip(&gd)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale;
    let (mut sum, mut lin) = ([0.0; N], [[0.0; N]; N]);
    for (p, row) in plain.shape().vertices().iter().zip(gd.chunks_exact(N)) {
        for k in 0..N {
            sum[k] += row[k];
            for j in 0..N {
                lin[j][k] += p[j] * row[k];
            }
        }
    }
    let mut identities = 0.0f64;
    for j in 0..N {
        identities = identities.max(sum[j].abs());
        for k in 0..N {
            let id = if j == k { 1.0 } else { 0.0 };
            identities = identities.max((lin[j][k] - id).abs());
        }
    }
    Measured {
        error,
        identities: identities / scale,
    }
}

/// The bound asserted at distance `h` (relative to the shape's size of about 1): `64 eps / h`,
/// and never less than `1e-13`.
fn bound(h: f64) -> f64 {
    (64.0 * f64::EPSILON / h).max(1e-13)
}

fn check(label: &str, h: f64, m: &Measured, limit: Option<f64>) {
    println!(
        "{label:44} h {h:7.0e}  error {:8.1e}  identities {:8.1e}  (eps/h {:7.1e})",
        m.error,
        m.identities,
        f64::EPSILON / h
    );
    if let Some(limit) = limit {
        assert!(
            m.error <= limit && m.identities <= limit,
            "{label} at {h:e}: error {:e}, identities {:e} (limit {limit:e})",
            m.error,
            m.identities
        );
    }
}

/// A 3D shape with a vertex at the origin (its vertices and facets), the direction into it
/// from that vertex, and the centre and outward normal of one facet.
type Sphere = (
    Vec<Point<f64, 3>>,
    Vec<[usize; 3]>,
    Point<f64, 3>,
    Point<f64, 3>,
    Point<f64, 3>,
);

/// The icosphere with one subdivision moved so that vertex 5 is at the origin, and facet 3.
fn sphere() -> Sphere {
    let (v, f) = shapes::icosphere::<f64>(1);
    let inward = -v[5].normalize();
    let v: Vec<Point<f64, 3>> = v.iter().map(|p| p - v[5]).collect();
    let t = f[3];
    let centre = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
    let normal = (v[t[1]] - v[t[0]]).cross(&(v[t[2]] - v[t[0]])).normalize();
    (v, f, inward, centre, normal)
}

#[test]
fn dual_gradients_match_far_from_the_shape_and_at_moderate_distances_2d() {
    let v = heptagon();
    let f: Vec<[usize; 2]> = (0..v.len()).map(|i| [i, (i + 1) % v.len()]).collect();
    let reflex = v[3];
    for (beta, alpha) in [(1.0, None), (2.0, Some(1.0))] {
        let (plain, dual) = pair(&v, &f, beta, alpha);
        for generic in [false, true] {
            let path = if generic { "generic" } else { "evaluate" };
            let label = |what: &str| format!("2D {path}, beta {beta}, c {alpha:?}: {what}");
            for r in [1e3, 1e6] {
                let x = Point::from([0.6 * r, 0.8 * r]);
                check(
                    &label("far"),
                    1.0,
                    &measure(&plain, &dual, x, generic),
                    Some(1e-13),
                );
            }
            for h in [1e-2, 1e-5, 1e-8, 1e-11, 1e-14] {
                let limit = if generic {
                    Some(1e-14)
                } else {
                    (h >= 1e-11).then(|| bound(h))
                };
                for (side, s) in [("edge inside", 1.0), ("edge outside", -1.0)] {
                    let x = Point::from([1.0, s * h]);
                    check(&label(side), h, &measure(&plain, &dual, x, generic), limit);
                }
            }
            for r in [1e-2, 1e-5, 1e-8, 1e-12] {
                let limit = (r >= 1e-8).then(|| bound(r));
                let convex = Point::from([0.6 * r, 0.8 * r]);
                let inside = reflex - Point::from([0.0, r]);
                check(
                    &label("convex vertex"),
                    r,
                    &measure(&plain, &dual, convex, generic),
                    limit,
                );
                check(
                    &label("reflex vertex"),
                    r,
                    &measure(&plain, &dual, inside, generic),
                    limit,
                );
            }
        }
    }
}

#[test]
fn dual_gradients_match_far_from_the_shape_and_at_moderate_distances_3d() {
    measure_3d(1.0, None);
}

/// Found after merging main at 435650d (the family's reliability fixes): with c = r^alpha the
/// dual numbers through the value path are wrong by 2e-10 (beta 2) to 4e-5 (beta 1, alpha 1)
/// at 1e-2 from a facet (against fourth-order central differences of the f64 coordinates,
/// which agree with the crate's gradients to 1e-12); before that merge they agreed to 1e-15.
#[test]
fn dual_gradients_match_in_3d_with_the_ridge_distance_weighting() {
    measure_3d(2.0, Some(1.0));
}

fn measure_3d(beta: f64, alpha: Option<f64>) {
    let (v, f, inward, centre, normal) = sphere();
    {
        let (plain, dual) = pair(&v, &f, beta, alpha);
        let label = |what: &str| format!("3D, beta {beta}, c {alpha:?}: {what}");
        for r in [1e3, 1e6] {
            let x = Point::from([0.48 * r, 0.6 * r, 0.64 * r]);
            check(
                &label("far"),
                1.0,
                &measure(&plain, &dual, x, false),
                Some(1e-13),
            );
        }
        for h in [1e-2, 1e-5, 1e-8, 1e-11, 1e-14] {
            let limit = Some(1e-14);
            for (side, s) in [("facet inside", -1.0), ("facet outside", 1.0)] {
                let x = centre + normal * (s * h);
                check(&label(side), h, &measure(&plain, &dual, x, false), limit);
            }
        }
        for r in [1e-2, 1e-5, 1e-8, 1e-12] {
            let limit = (r >= 1e-8).then(|| bound(r));
            let x = inward * r;
            check(
                &label("vertex"),
                r,
                &measure(&plain, &dual, x, false),
                limit,
            );
        }
    }
}

#[test]
fn dual_values_equal_the_plain_values_to_rounding() {
    // The dual numbers' value parts are the same formulas in the same order as f64.
    let (v, f, inward, centre, normal) = sphere();
    let (plain, dual) = pair(&v, &f, 1.0, None);
    for x in [
        centre - normal * 1e-9,
        inward * 1e-6,
        Point::from([0.3, 0.2, 0.1]),
    ] {
        let a = plain.coordinates(&x).unwrap();
        let b = dual.coordinates(&x.map(Dual64::from)).unwrap();
        for (p, q) in a.iter().zip(&b) {
            assert!(
                (p - q.re).abs() <= 4.0 * f64::EPSILON,
                "{p} {} at {x:?}",
                q.re
            );
            assert_eq!(q.eps, 0.0, "a constant point has zero derivative");
        }
    }
}
