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
