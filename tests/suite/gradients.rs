//! Gradients of the coordinates: the differentiated identities (`sum_v grad lambda_v = 0`,
//! `sum_v P_v (grad lambda_v)^T = I`), agreement with central differences away from the
//! boundary, the values equal to `evaluate`'s bit for bit, and the boundary reported.

use super::common::*;
use gbc::{
    shapes, BarycentricCoordinates, ControlShape, EvalError, Point, Weighting, Workspace,
    YanSchaefer,
};

/// `c = 1` or `c = r^alpha`.
fn weighting<const N: usize>(alpha: Option<f64>) -> Weighting<f64, N> {
    alpha.map_or(Weighting::Unit, Weighting::ridge_distance)
}

/// Values and gradients at `x`.
fn with_gradients<const N: usize>(
    c: &dyn BarycentricCoordinates<f64, N>,
    x: &Point<f64, N>,
) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
    let n = c.vertex_count();
    let (mut l, mut g) = (vec![0.0; n], vec![0.0; n * N]);
    c.evaluate_with_gradients(x, &mut Workspace::new(), &mut l, &mut g)?;
    Ok((l, g))
}

/// The largest residuals of the two differentiated identities, relative to the largest
/// gradient entry (at least 1).
fn identity_residuals<const N: usize>(vertices: &[Point<f64, N>], g: &[f64]) -> (f64, f64) {
    let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let (mut sum, mut lin) = ([0.0; N], [[0.0; N]; N]);
    for (p, row) in vertices.iter().zip(g.chunks_exact(N)) {
        for k in 0..N {
            sum[k] += row[k];
            for j in 0..N {
                lin[j][k] += p[j] * row[k];
            }
        }
    }
    let mut r = (0.0f64, 0.0f64);
    for j in 0..N {
        r.0 = r.0.max(sum[j].abs() / scale);
        for k in 0..N {
            let id = if j == k { 1.0 } else { 0.0 };
            r.1 = r.1.max((lin[j][k] - id).abs() / scale);
        }
    }
    r
}

/// Checks the identities, the values and central differences at `x` (step `h`, tolerance
/// `fd` relative to the gradients' size).
fn check_point<const N: usize>(c: &YanSchaefer<f64, N>, x: Point<f64, N>, fd: Option<f64>) {
    let (l, g) = with_gradients(c, &x).unwrap_or_else(|e| panic!("{e} at {x:?}"));
    assert_eq!(l, c.coordinates(&x).unwrap(), "values at {x:?}");
    let (sum, lin) = identity_residuals(c.shape().vertices(), &g);
    assert!(
        sum < 1e-13 && lin < 1e-13,
        "identities at {x:?}: {sum:e} {lin:e}"
    );
    if let Some(tol) = fd {
        let n = c.vertex_count();
        let h = 1e-6;
        let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for k in 0..N {
            let (mut xp, mut xm) = (x, x);
            xp[k] += h;
            xm[k] -= h;
            let (a, b) = (c.coordinates(&xp).unwrap(), c.coordinates(&xm).unwrap());
            for i in 0..n {
                let diff = (a[i] - b[i]) / (2.0 * h) - g[i * N + k];
                assert!(
                    diff.abs() < tol * scale,
                    "d lambda_{i}/dx_{k} at {x:?}: {diff:e}"
                );
            }
        }
    }
}

#[test]
fn central_differences_and_identities_away_from_the_boundary() {
    let mut rng = Rng(12);
    let (v, f) = shapes::icosphere::<f64>(1);
    let sphere = ControlShape::new(v, f).unwrap();
    let square =
        ControlShape::polygon([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]])
            .unwrap();
    for (beta, w) in [(1.0, None), (2.0, Some(1.0)), (1.5, Some(2.0))] {
        let c3 = YanSchaefer::new(sphere.clone(), beta, weighting(w)).unwrap();
        let c2 = YanSchaefer::new(square.clone(), beta, weighting(w)).unwrap();
        for _ in 0..20 {
            check_point(&c3, rng.point::<3>(1.6), Some(1e-7));
            check_point(
                &c2,
                rng.point::<2>(1.0) + Point::from([1.0, 0.5]),
                Some(1e-7),
            );
        }
    }
}

#[test]
fn identities_hold_next_to_facets_and_vertices() {
    // A concave polygon with a vertex at the origin; a sphere with one vertex at the origin.
    let polygon =
        ControlShape::polygon([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]])
            .unwrap();
    let (v, f) = shapes::icosphere::<f64>(1);
    let inward = -v[5];
    let v: Vec<Point<f64, 3>> = v.iter().map(|p| p - v[5]).collect();
    let t = f[3];
    let centre = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
    let normal = (v[t[1]] - v[t[0]]).cross(&(v[t[2]] - v[t[0]])).normalize();
    let sphere = ControlShape::new(v.clone(), f).unwrap();
    for (beta, w) in [(1.0, None), (2.0, Some(1.0))] {
        let c2 = YanSchaefer::new(polygon.clone(), beta, weighting(w)).unwrap();
        let c3 = YanSchaefer::new(sphere.clone(), beta, weighting(w)).unwrap();
        for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
            check_point(&c2, Point::from([0.7, h]), None);
            check_point(&c3, centre - normal * h, None);
        }
        for r in [1e-3, 1e-8, 1e-12, 1e-50, 1e-150, 1e-300] {
            check_point(&c2, Point::from([0.6 * r, 0.8 * r]), None);
            check_point(&c3, inward * r, None);
        }
    }
}

#[test]
fn boundary_and_missing_weight_gradient_are_errors() {
    let polygon = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
    let c = YanSchaefer::standard(polygon.clone()).unwrap();
    for (x, facet) in [
        ([0.5, 0.0], 0),
        ([1.0, 0.5], 1),
        ([0.0, 0.0], 0),
        ([0.0, 0.25], 3),
    ] {
        let e = with_gradients(&c, &Point::from(x)).unwrap_err();
        match e {
            EvalError::OnBoundary { facet: f } => {
                assert!(f == facet || x == [0.0, 0.0] && f == 3, "{x:?}: {f}")
            }
            other => panic!("{x:?}: {other:?}"),
        }
    }
    let custom = YanSchaefer::new(polygon.clone(), 1.0, Weighting::custom(|_, _| 1.0)).unwrap();
    assert_eq!(
        with_gradients(&custom, &Point::from([0.3, 0.4])).unwrap_err(),
        EvalError::MissingWeightGradient
    );
    // With its gradient, a custom c gives the built-in c's gradients (here c = 1).
    let with = YanSchaefer::new(
        polygon,
        1.0,
        Weighting::custom_with_gradient(|_, _| (1.0, Point::zeros())),
    )
    .unwrap();
    let x = Point::from([0.3, 0.4]);
    let (a, b) = (
        with_gradients(&with, &x).unwrap(),
        with_gradients(&c, &x).unwrap(),
    );
    for (p, q) in a.1.iter().zip(&b.1) {
        assert!((p - q).abs() < 1e-14);
    }
}

/// Every batch function against one point at a time, bit for bit (values and gradients).
fn batches_equal_single_points<const N: usize>(c: &YanSchaefer<f64, N>, points: &[Point<f64, N>]) {
    use gbc::batch::{for_each_gradient_row, gradient_batch, par_gradient_batch};
    let n = c.vertex_count();
    let (mut values, mut grads) = (vec![0.0; points.len() * n], vec![0.0; points.len() * n * N]);
    let mut ws = Workspace::new();
    for (i, x) in points.iter().enumerate() {
        let (l, g) = (
            &mut values[i * n..(i + 1) * n],
            &mut grads[i * n * N..(i + 1) * n * N],
        );
        c.evaluate_with_gradients(x, &mut ws, l, g).unwrap();
    }
    let (mut bv, mut bg) = (vec![0.0; values.len()], vec![0.0; grads.len()]);
    gradient_batch(c, points, &mut bv, &mut bg).unwrap();
    assert_eq!(bv, values);
    assert_eq!(bg, grads);
    let (mut pv, mut pg) = (vec![0.0; values.len()], vec![0.0; grads.len()]);
    par_gradient_batch(c, points, &mut pv, &mut pg).unwrap();
    assert_eq!(pv, values);
    assert_eq!(pg, grads);
    for_each_gradient_row(c, points.iter().copied(), |i, l, g| {
        assert_eq!(l, &values[i * n..(i + 1) * n]);
        assert_eq!(g, &grads[i * n * N..(i + 1) * n * N]);
    })
    .unwrap();
}

#[test]
fn gradient_batches_equal_single_points_bit_for_bit() {
    let mut rng = Rng(77);
    let (v, f) = shapes::icosphere::<f64>(1);
    let sphere = ControlShape::new(v.clone(), f).unwrap();
    let mut points3: Vec<Point<f64, 3>> = (0..150).map(|_| rng.point::<3>(1.5)).collect();
    // Some next to the mesh (the one-point path's form for the boundary).
    points3.extend((0..21).map(|i| v[i] * (1.0 + 1e-6 * (i as f64 - 10.5))));
    for (beta, w) in [(1.0, None), (2.0, Some(1.0)), (1.5, Some(2.0))] {
        batches_equal_single_points(
            &YanSchaefer::new(sphere.clone(), beta, weighting(w)).unwrap(),
            &points3,
        );
    }
    let (v4, f4) = shapes::cross_polytope::<f64, 4>();
    let cross = YanSchaefer::standard(ControlShape::new(v4, f4).unwrap()).unwrap();
    let points4: Vec<Point<f64, 4>> = (0..101).map(|_| rng.point::<4>(1.3)).collect();
    batches_equal_single_points(&cross, &points4);
    let polygon = ControlShape::polygon(star_polygon(9)).unwrap();
    let points2: Vec<Point<f64, 2>> = (0..99).map(|_| rng.point::<2>(1.3)).collect();
    for beta in [1.0, 3.0] {
        batches_equal_single_points(
            &YanSchaefer::new(polygon.clone(), beta, Weighting::Unit).unwrap(),
            &points2,
        );
    }
    let custom =
        Weighting::custom_with_gradient(|_, x: &Point<f64, 3>| (1.0 + x.norm_squared(), 2.0 * x));
    batches_equal_single_points(&YanSchaefer::new(sphere, 2.0, custom).unwrap(), &points3);
}

/// The closed-polygon block kernel (two fused sweeps) against one point at a time, for every
/// corner weight it compiles (beta 1 and 2, c = r^alpha with alpha 0, 1, 2), on polygons of 3
/// to 130 vertices, with points next to segments and vertices among them (lanes handed back).
#[test]
fn ring_gradient_batches_equal_single_points_bit_for_bit() {
    let mut rng = Rng(2026);
    for n in [3, 4, 5, 8, 37, 130] {
        let polygon = if n % 2 == 0 {
            gbc::shapes::star_polygon(n, 1.0, 0.6)
        } else {
            gbc::shapes::regular_polygon(n, 1.0)
        };
        let shape = ControlShape::polygon(polygon.clone()).unwrap();
        let mut points: Vec<Point<f64, 2>> = (0..41).map(|_| rng.point::<2>(1.3)).collect();
        let (p, q) = (polygon[0], polygon[1]);
        for h in [1e-3, 1e-8, 1e-14] {
            let normal = Point::from([q[1] - p[1], p[0] - q[0]]).normalize();
            points.push((p + q) * 0.5 + normal * h);
            points.push(q + Point::from([h, -h]));
        }
        for beta in [1.0, 2.0] {
            for alpha in [None, Some(1.0), Some(2.0)] {
                batches_equal_single_points(
                    &YanSchaefer::new(shape.clone(), beta, weighting(alpha)).unwrap(),
                    &points,
                );
            }
        }
    }
}

#[test]
fn binding_jacobians_of_affine_motions_are_their_matrices() {
    use gbc::Binding;
    use nalgebra::SMatrix;
    let (v, f) = shapes::icosphere::<f64>(1);
    let c = YanSchaefer::new(
        ControlShape::new(v.clone(), f).unwrap(),
        2.0,
        Weighting::Unit,
    )
    .unwrap();
    let mut rng = Rng(5);
    let points: Vec<Point<f64, 3>> = (0..40).map(|_| rng.point::<3>(0.8)).collect();
    let binding = Binding::with_gradients(&c, &points).unwrap();
    assert!(binding.has_gradients());
    let a = SMatrix::<f64, 3, 3>::new(1.2, 0.3, -0.1, 0.0, 0.9, 0.4, 0.2, -0.3, 1.1);
    let t = Point::from([0.5, -1.0, 2.0]);
    let moved: Vec<Point<f64, 3>> = v.iter().map(|p| a * p + t).collect();
    let jacobians = binding.jacobians(&moved).unwrap();
    let parallel = {
        let mut out = vec![SMatrix::zeros(); points.len()];
        binding.par_jacobians_into(&moved, &mut out).unwrap();
        out
    };
    assert_eq!(jacobians, parallel);
    for j in &jacobians {
        assert!((j - a).norm() < 1e-13, "{j} vs {a}");
    }
    // Without gradients: a typed error.
    let plain = Binding::new(&c, &points).unwrap();
    assert_eq!(plain.jacobians(&moved).unwrap_err(), EvalError::NoGradients);
}

#[test]
fn two_dimensional_shapes_of_every_topology() {
    // Polylines, skeletons (branching vertices), graphs: the planar path's gradients (and
    // its batches) against central differences and the identities.
    let mut rng = Rng(31);
    let (sv, se, _) = skeleton();
    let (gv, ge) = graph();
    let shapes = [
        ControlShape::polyline(star_polygon(12)).unwrap(),
        ControlShape::new(sv, se).unwrap(),
        ControlShape::new(gv, ge).unwrap(),
    ];
    for shape in shapes {
        for (beta, w) in [(1.0, None), (2.0, Some(1.0)), (2.0, Some(2.0))] {
            let c = YanSchaefer::new(shape.clone(), beta, weighting(w)).unwrap();
            let points: Vec<Point<f64, 2>> = (0..60).map(|_| rng.point::<2>(2.0)).collect();
            batches_equal_single_points(&c, &points);
            for x in &points {
                check_point(&c, *x, None);
                let (_, g) = with_gradients(&c, x).unwrap();
                let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                // Central differences as an independent check of the fast path's gradients.
                let h = 1e-6;
                for k in 0..2 {
                    let (mut xp, mut xm) = (*x, *x);
                    xp[k] += h;
                    xm[k] -= h;
                    let (a, b) = (c.coordinates(&xp).unwrap(), c.coordinates(&xm).unwrap());
                    for i in 0..c.vertex_count() {
                        let fd = (a[i] - b[i]) / (2.0 * h);
                        assert!((fd - g[i * 2 + k]).abs() < 1e-6 * scale, "{x:?} {i} {k}");
                    }
                }
            }
        }
    }
}
