//! The classic coordinates: Floater–Hormann–Kós family, 2D and 3D mean value coordinates.

use super::common::*;
use gbc::{
    BarycentricCoordinates, EvalError, FloaterHormannKos, MeanValue2d, MeanValue3d, Point,
    ShapeError, Workspace,
};
use proptest::prelude::*;
use std::f64::consts::PI;

fn triangle() -> Vec<Point<f64, 2>> {
    vec![
        Point::from([0.1, -0.2]),
        Point::from([1.3, 0.1]),
        Point::from([0.4, 1.1]),
    ]
}

fn bary2(t: &[Point<f64, 2>], x: Point<f64, 2>) -> Vec<f64> {
    let area = |a: Point<f64, 2>, b: Point<f64, 2>, c: Point<f64, 2>| {
        (b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0]
    };
    let total = area(t[0], t[1], t[2]);
    vec![
        area(x, t[1], t[2]) / total,
        area(t[0], x, t[2]) / total,
        area(t[0], t[1], x) / total,
    ]
}

#[test]
fn triangle_gives_barycentric_coordinates() {
    let t = triangle();
    let all: Vec<Box<dyn BarycentricCoordinates<f64, 2>>> = vec![
        Box::new(FloaterHormannKos::wachspress(t.clone()).unwrap()),
        Box::new(FloaterHormannKos::mean_value(t.clone()).unwrap()),
        Box::new(FloaterHormannKos::discrete_harmonic(t.clone()).unwrap()),
        Box::new(FloaterHormannKos::new(t.clone(), 0.7).unwrap()),
        Box::new(MeanValue2d::new(t.clone()).unwrap()),
    ];
    let mut rng = Rng(1);
    for c in &all {
        for _ in 0..100 {
            // Inside the triangle (all of these agree with the barycentric coordinates there).
            let mut w = [
                rng.uniform(0.0, 1.0),
                rng.uniform(0.0, 1.0),
                rng.uniform(0.0, 1.0),
            ];
            let s: f64 = w.iter().sum();
            w.iter_mut().for_each(|x| *x /= s);
            let x = t[0] * w[0] + t[1] * w[1] + t[2] * w[2];
            assert!(max_diff(&eval(c.as_ref(), x), &bary2(&t, x)) < 1e-13);
        }
    }
    // Mean value coordinates of a triangle are its barycentric coordinates on the whole plane.
    let m = MeanValue2d::new(t.clone()).unwrap();
    for _ in 0..200 {
        let x = rng.point::<2>(4.0);
        let b = bary2(&t, x);
        let s = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(max_diff(&eval(&m, x), &b) < 1e-13 * s, "{x:?}");
    }
}

#[test]
fn tetrahedron_gives_barycentric_coordinates() {
    let (v, _) = simplex_boundary::<3>();
    // Orient the facets outward consistently: the boundary of (0, e1, e2, e3).
    let f: Vec<[usize; 3]> = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let v = perturb(&v, &mut Rng(3), 0.1);
    let m = MeanValue3d::new(v.clone(), f).unwrap();
    let mut rng = Rng(4);
    for _ in 0..200 {
        let x = rng.point::<3>(3.0);
        let mat = nalgebra::Matrix3::from_columns(&[v[1] - v[0], v[2] - v[0], v[3] - v[0]]);
        let mu = mat.lu().solve(&(x - v[0])).unwrap();
        let b = [1.0 - mu.sum(), mu[0], mu[1], mu[2]];
        let s = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(max_diff(&eval(&m, x), &b) < 1e-12 * s, "{x:?}");
    }
    // Far away too: the cross products against exact edges keep their digits (the paper's
    // sqrt(1 - c^2) form loses about 1e-5 at 1e3 and everything at 1e4). The far field of mean
    // value coordinates still loses digits like the distance cubed.
    for r in [1e2, 1e3] {
        let x = rng.unit::<3>() * r;
        let mat = nalgebra::Matrix3::from_columns(&[v[1] - v[0], v[2] - v[0], v[3] - v[0]]);
        let mu = mat.lu().solve(&(x - v[0])).unwrap();
        let b = [1.0 - mu.sum(), mu[0], mu[1], mu[2]];
        let s = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(max_diff(&eval(&m, x), &b) < 1e-8 * s, "r = {r}");
    }
}

#[test]
fn fhk_alpha_0_1_2_are_the_named_coordinates() {
    let v = regular_polygon(7, 1.0);
    let v = perturb(&v, &mut Rng(5), 0.05);
    let pairs = [
        (
            FloaterHormannKos::new(v.clone(), 0.0).unwrap(),
            FloaterHormannKos::wachspress(v.clone()).unwrap(),
        ),
        (
            FloaterHormannKos::new(v.clone(), 1.0).unwrap(),
            FloaterHormannKos::mean_value(v.clone()).unwrap(),
        ),
        (
            FloaterHormannKos::new(v.clone(), 2.0).unwrap(),
            FloaterHormannKos::discrete_harmonic(v.clone()).unwrap(),
        ),
    ];
    let general = MeanValue2d::new(v.clone()).unwrap();
    let mut rng = Rng(6);
    for _ in 0..100 {
        let x = rng.point::<2>(0.5);
        for (a, b) in &pairs {
            assert_eq!(eval(a, x), eval(b, x));
        }
        // FHK with alpha = 1 is the mean value construction.
        assert!(max_diff(&eval(&pairs[1].0, x), &eval(&general, x)) < 1e-13);
    }
    // Wachspress against its classic closed form w_i = C_i / (A_{i-1} A_i).
    let wp = &pairs[0].1;
    let n = v.len();
    for _ in 0..50 {
        let x = rng.point::<2>(0.5);
        let cr = |a: Point<f64, 2>, b: Point<f64, 2>| a[0] * b[1] - a[1] * b[0];
        let w: Vec<f64> = (0..n)
            .map(|i| {
                let (p, q) = ((i + n - 1) % n, (i + 1) % n);
                cr(v[i] - v[p], v[q] - v[i]) / (cr(v[p] - x, v[i] - x) * cr(v[i] - x, v[q] - x))
            })
            .collect();
        let s: f64 = w.iter().sum();
        let l: Vec<f64> = w.iter().map(|x| x / s).collect();
        assert!(max_diff(&eval(wp, x), &l) < 1e-13);
    }
}

#[test]
fn convexity_is_required_for_fhk() {
    let e = FloaterHormannKos::wachspress(star_polygon(8)).unwrap_err();
    assert!(matches!(e, ShapeError::UnsuitableShape { .. }), "{e}");
    let square_with_collinear = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert!(FloaterHormannKos::discrete_harmonic(square_with_collinear).is_err());
    // A pentagram: every corner turns the same way, but it winds twice.
    let pent: Vec<Point<f64, 2>> = (0..5)
        .map(|k| {
            let t = 4.0 * PI * k as f64 / 5.0;
            Point::from([t.cos(), t.sin()])
        })
        .collect();
    assert!(FloaterHormannKos::wachspress(pent).is_err());
    // Clockwise convex polygons are fine.
    let mut cw = regular_polygon(6, 1.0);
    cw.reverse();
    assert!(FloaterHormannKos::wachspress(cw).is_ok());
    assert!(MeanValue2d::new([[0.0, 0.0], [1.0, 0.0]]).is_err());
}

#[test]
fn wachspress_outside_has_poles_reported_not_nan() {
    let v = regular_polygon(6, 1.0);
    let w = FloaterHormannKos::wachspress(v.clone()).unwrap();
    let mut ws = Workspace::new();
    let mut l = vec![0.0; 6];
    // On the line through edge 0, outside the polygon: A_0 = 0, a pole.
    let x = v[0] + (v[1] - v[0]) * 2.0;
    assert_eq!(w.evaluate(&x, &mut ws, &mut l), Err(EvalError::Undefined));
    // Away from poles outside, the rational extension keeps partition of unity and linear
    // precision, and all values are finite.
    let mut rng = Rng(7);
    let mut outside_ok = 0;
    for _ in 0..500 {
        let x = rng.point::<2>(3.0);
        match w.evaluate(&x, &mut ws, &mut l) {
            Ok(()) => {
                assert!(l.iter().all(|c| c.is_finite()));
                let s = l.iter().fold(1.0f64, |m, c| m.max(c.abs()));
                if s < 1e6 {
                    assert!(property_error(&w, &v, &x) < 1e-9);
                    outside_ok += 1;
                }
            }
            Err(e) => assert_eq!(e, EvalError::Undefined),
        }
    }
    assert!(outside_ok > 400);
}

#[test]
fn boundary_values_are_exact() {
    let v = perturb(&regular_polygon(7, 1.0), &mut Rng(8), 0.05);
    let all: Vec<Box<dyn BarycentricCoordinates<f64, 2>>> = vec![
        Box::new(FloaterHormannKos::wachspress(v.clone()).unwrap()),
        Box::new(FloaterHormannKos::mean_value(v.clone()).unwrap()),
        Box::new(FloaterHormannKos::discrete_harmonic(v.clone()).unwrap()),
        Box::new(MeanValue2d::new(v.clone()).unwrap()),
    ];
    let n = v.len();
    for c in &all {
        for i in 0..n {
            let l = eval(c.as_ref(), v[i]);
            assert!((0..n).all(|j| l[j] == if i == j { 1.0 } else { 0.0 }));
            let j = (i + 1) % n;
            let x = v[i] * 0.25 + v[j] * 0.75;
            let l = eval(c.as_ref(), x);
            assert!(
                (l[i] - 0.25).abs() < 1e-14 && (l[j] - 0.75).abs() < 1e-14,
                "{l:?}"
            );
            // Very close to the edge: still finite, and close to the edge's coordinates.
            let e = v[j] - v[i];
            let nrm = Point::<f64, 2>::from([-e[1], e[0]]).normalize();
            for h in [1e-300, 1e-100, 1e-12] {
                let l = eval(c.as_ref(), x + nrm * h);
                assert!(l.iter().all(|c| c.is_finite()));
                assert!((l[i] - 0.25).abs() < 1e-10 && (l[j] - 0.75).abs() < 1e-10);
            }
        }
    }
}

#[test]
fn regular_polygon_centre_gives_one_over_n() {
    for n in [3usize, 5, 8, 13] {
        let v = regular_polygon(n, 1.3);
        let all: Vec<Box<dyn BarycentricCoordinates<f64, 2>>> = vec![
            Box::new(FloaterHormannKos::wachspress(v.clone()).unwrap()),
            Box::new(FloaterHormannKos::discrete_harmonic(v.clone()).unwrap()),
            Box::new(MeanValue2d::new(v.clone()).unwrap()),
        ];
        for c in &all {
            let l = eval(c.as_ref(), Point::zeros());
            assert!(
                l.iter().all(|x| (x - 1.0 / n as f64).abs() < 1e-14),
                "{l:?}"
            );
        }
    }
}

#[test]
fn mean_value_nonconvex_outside_is_finite() {
    let v = star_polygon(16);
    let m = MeanValue2d::new(v.clone()).unwrap();
    let mut rng = Rng(9);
    for _ in 0..2000 {
        let x = rng.point::<2>(3.0);
        assert!(property_error(&m, &v, &x) < 1e-11, "{x:?}");
    }
    for r in [10.0, 1e3] {
        assert!(property_error(&m, &v, &Point::from([r, 0.3 * r])) < 1e-11);
    }
}

/// Mean value coordinates from their definition (Floater 2003): with rho(theta) the distance
/// from x to the boundary along direction theta and phi_i the piecewise-linear hat function,
/// w_i = integral of phi_i(theta) / rho(theta) over the circle. Here x sees the whole boundary
/// (star-shaped), so each ray meets it once.
fn mvc_by_integration(v: &[Point<f64, 2>], x: Point<f64, 2>, samples: usize) -> Vec<f64> {
    let n = v.len();
    let mut w = vec![0.0; n];
    for s in 0..samples {
        let t = 2.0 * PI * (s as f64 + 0.5) / samples as f64;
        let dir = Point::<f64, 2>::from([t.cos(), t.sin()]);
        for i in 0..n {
            let (a, b) = (v[i] - x, v[(i + 1) % n] - x);
            // Solve a + u (b - a) = r dir, u in [0, 1], r > 0.
            let e = b - a;
            let den = dir[0] * e[1] - dir[1] * e[0];
            if den.abs() < 1e-300 {
                continue;
            }
            let u = (dir[1] * a[0] - dir[0] * a[1]) / den;
            let r = (a[0] * e[1] - a[1] * e[0]) / den;
            if (0.0..1.0).contains(&u) && r > 0.0 {
                w[i] += (1.0 - u) / r;
                w[(i + 1) % n] += u / r;
            }
        }
    }
    let total: f64 = w.iter().sum();
    w.iter().map(|x| x / total).collect()
}

#[test]
fn mean_value_matches_its_defining_integral() {
    let convex = perturb(&regular_polygon(6, 1.0), &mut Rng(10), 0.1);
    let star = star_polygon(10);
    for (v, points) in [
        (convex, vec![[0.1, 0.2], [-0.4, 0.3], [0.6, -0.1]]),
        (star, vec![[0.05, 0.02], [-0.1, 0.15], [0.2, -0.1]]),
    ] {
        let m = MeanValue2d::new(v.clone()).unwrap();
        for p in points {
            let x = Point::from(p);
            let reference = mvc_by_integration(&v, x, 400_000);
            assert!(max_diff(&eval(&m, x), &reference) < 1e-7, "{x:?}");
        }
    }
}

#[test]
fn mean_value_3d_closed_meshes() {
    let octahedron_outward = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    for (v, f) in [(octahedron().0, octahedron_outward.clone()), dented_cube()] {
        let m = MeanValue3d::new(v.clone(), f.clone()).unwrap();
        let mut rng = Rng(11);
        for _ in 0..300 {
            let x = rng.point::<3>(2.0);
            assert!(property_error(&m, &v, &x) < 1e-10, "{x:?}");
        }
        // Exact on triangles and at vertices.
        for t in &f {
            let x = v[t[0]] * 0.2 + v[t[1]] * 0.3 + v[t[2]] * 0.5;
            let l = eval(&m, x);
            assert!((l[t[0]] - 0.2).abs() < 1e-14 && (l[t[2]] - 0.5).abs() < 1e-14);
            let l = eval(&m, v[t[1]]);
            assert_eq!(l[t[1]], 1.0);
        }
    }
    // Inside the convex octahedron, positive.
    let (v, _) = octahedron();
    let f = octahedron_outward;
    let m = MeanValue3d::new(v, f).unwrap();
    let l = eval(&m, Point::from([0.1, 0.2, -0.1]));
    assert!(l.iter().all(|c| *c > 0.0));
}

#[test]
fn mean_value_3d_rejects_open_meshes() {
    let (v, f) = open_sheet();
    let e = MeanValue3d::new(v, f).unwrap_err();
    assert!(matches!(e, ShapeError::UnsuitableShape { .. }), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn classic_properties(seed in any::<u64>(), n in 3usize..12, x in prop::collection::vec(-0.9f64..0.9, 2)) {
        let v = perturb(&regular_polygon(n, 1.0), &mut Rng(seed), 0.2 / n as f64);
        let x = Point::from([x[0], x[1]]);
        let inside = {
            let m = MeanValue2d::new(v.clone()).unwrap();
            let l = eval(&m, x);
            // x is inside the convex polygon iff its (positive inside) Wachspress coordinates exist
            // with no negative entry; mean value coordinates are positive inside convex polygons.
            l.iter().all(|c| *c >= 0.0)
        };
        for c in [
            Box::new(FloaterHormannKos::wachspress(v.clone()).unwrap()) as Box<dyn BarycentricCoordinates<f64, 2>>,
            Box::new(FloaterHormannKos::mean_value(v.clone()).unwrap()),
            Box::new(MeanValue2d::new(v.clone()).unwrap()),
        ] {
            if inside {
                let l = eval(c.as_ref(), x);
                prop_assert!(l.iter().all(|c| *c >= -1e-15), "{l:?}");
                prop_assert!(property_error(c.as_ref(), &v, &x) < 1e-12);
            }
        }
        let m = MeanValue2d::new(v.clone()).unwrap();
        prop_assert!(property_error(&m, &v, &(x * 3.0)) < 1e-12);
    }
}
