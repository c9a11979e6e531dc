//! The named members of the Floater–Hormann–Kós family against formulas of their own (the
//! constructors `wachspress`, `mean_value`, `discrete_harmonic` are the family at alpha = 0,
//! 1, 2, so comparing them with the family proves nothing).

use super::common::*;
use gbc::{FloaterHormannKos, Point};

/// Discrete harmonic coordinates from their cotangent form: with the triangles
/// T_{i-1} = (X, P_{i-1}, P_i) and T_i = (X, P_i, P_{i+1}),
/// w_i = cot(angle of T_{i-1} at P_{i-1}) + cot(angle of T_i at P_{i+1}) (the cotangent
/// weights of the edge X P_i), normalized; inside the polygon.
fn cotangent_coordinates(v: &[Point<f64, 2>], x: Point<f64, 2>) -> Vec<f64> {
    let n = v.len();
    let cot = |at: Point<f64, 2>, p: Point<f64, 2>, q: Point<f64, 2>| {
        let (a, b) = (p - at, q - at);
        a.dot(&b) / (a[0] * b[1] - a[1] * b[0]).abs()
    };
    let w: Vec<f64> = (0..n)
        .map(|i| {
            let (prev, next) = (v[(i + n - 1) % n], v[(i + 1) % n]);
            cot(prev, x, v[i]) + cot(next, x, v[i])
        })
        .collect();
    let total: f64 = w.iter().sum();
    w.iter().map(|c| c / total).collect()
}

#[test]
fn discrete_harmonic_equals_the_cotangent_formula() {
    for (n, seed) in [(5usize, 1u64), (7, 2), (12, 3)] {
        let v = perturb(&regular_polygon(n, 1.0), &mut Rng(seed), 0.1 / n as f64);
        let dh = FloaterHormannKos::discrete_harmonic(v.clone()).unwrap();
        let mut rng = Rng(seed + 10);
        let mut checked = 0;
        while checked < 100 {
            // Inside the polygon (its inscribed circle has radius above 0.75).
            let x = rng.point::<2>(0.6);
            if x.norm() > 0.7 {
                continue;
            }
            checked += 1;
            let (a, b) = (eval(&dh, x), cotangent_coordinates(&v, x));
            assert!(max_diff(&a, &b) < 1e-12, "n = {n}, {x:?}: {a:?} vs {b:?}");
        }
    }
}

/// Discrete harmonic coordinates can be negative inside a convex polygon (only the Wachspress
/// and mean value members are positive on every convex polygon; on polygons inscribed in a
/// circle discrete harmonic coordinates equal Wachspress'): inside a regular hexagon stretched
/// threefold, near the middle of a long side, some coordinates are negative, while Wachspress
/// and mean value coordinates stay positive everywhere inside.
#[test]
fn discrete_harmonic_can_be_negative_inside_a_convex_polygon() {
    let v: Vec<Point<f64, 2>> = regular_polygon(6, 1.0)
        .iter()
        .map(|p| Point::from([3.0 * p[0], p[1]]))
        .collect();
    let dh = FloaterHormannKos::discrete_harmonic(v.clone()).unwrap();
    let wp = FloaterHormannKos::wachspress(v.clone()).unwrap();
    let mv = gbc::MeanValue2d::new(v.clone()).unwrap();
    let mut min = f64::INFINITY;
    for j in 0..40 {
        for i in 0..40 {
            let x = Point::from([-2.9 + 5.8 * i as f64 / 39.0, -0.85 + 1.7 * j as f64 / 39.0]);
            // Inside: positive Wachspress coordinates (they are positive exactly inside).
            let w = eval(&wp, x);
            if w.iter().any(|c| *c <= 0.0) {
                continue;
            }
            assert!(eval(&mv, x).iter().all(|c| *c > 0.0));
            min = eval(&dh, x).iter().fold(min, |m, c| m.min(*c));
        }
    }
    eprintln!("discrete harmonic minimum inside the stretched hexagon: {min:.4}");
    assert!(min < -1e-2, "{min}");
    // On the regular (inscribed) octagon, discrete harmonic = Wachspress.
    let v = regular_polygon(8, 1.0);
    let (dh, wp) = (
        FloaterHormannKos::discrete_harmonic(v.clone()).unwrap(),
        FloaterHormannKos::wachspress(v).unwrap(),
    );
    let mut rng = Rng(23);
    for _ in 0..100 {
        let x = rng.point::<2>(0.6);
        assert!(max_diff(&eval(&dh, x), &eval(&wp, x)) < 1e-13);
    }
}

/// Wachspress coordinates are affinely invariant: under X -> A X + t every area is multiplied
/// by det A, so every w_i = C_i / (A_{i-1} A_i) by 1 / det A. Mean value and discrete harmonic
/// coordinates, and the family of Yan and Schaefer, measure lengths, and a shear changes them.
#[test]
fn wachspress_is_affinely_invariant_and_the_others_are_not() {
    let v = perturb(&regular_polygon(6, 1.0), &mut Rng(21), 0.05);
    let map = |p: &Point<f64, 2>| Point::from([2.0 * p[0] + 0.7 * p[1] + 0.3, 0.5 * p[1] - 1.0]);
    let mapped: Vec<Point<f64, 2>> = v.iter().map(map).collect();
    let (w, w2) = (
        FloaterHormannKos::wachspress(v.clone()).unwrap(),
        FloaterHormannKos::wachspress(mapped.clone()).unwrap(),
    );
    let (m, m2) = (
        gbc::MeanValue2d::new(v.clone()).unwrap(),
        gbc::MeanValue2d::new(mapped.clone()).unwrap(),
    );
    let (d, d2) = (
        FloaterHormannKos::discrete_harmonic(v.clone()).unwrap(),
        FloaterHormannKos::discrete_harmonic(mapped.clone()).unwrap(),
    );
    let ours = gbc::YanSchaefer::standard(gbc::ControlShape::polygon(v.clone()).unwrap()).unwrap();
    let ours2 = gbc::YanSchaefer::standard(gbc::ControlShape::polygon(mapped).unwrap()).unwrap();
    let mut rng = Rng(22);
    let (mut dm, mut dd, mut dy) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..100 {
        let x = rng.point::<2>(0.5);
        assert!(max_diff(&eval(&w, x), &eval(&w2, map(&x))) < 1e-13);
        dm = dm.max(max_diff(&eval(&m, x), &eval(&m2, map(&x))));
        dd = dd.max(max_diff(&eval(&d, x), &eval(&d2, map(&x))));
        dy = dy.max(max_diff(&eval(&ours, x), &eval(&ours2, map(&x))));
    }
    eprintln!("after a shear: mean value changes by {dm:.3}, discrete harmonic by {dd:.3}, ours by {dy:.3}");
    assert!(dm > 1e-3 && dd > 1e-3 && dy > 1e-3);
}
