//! Issue 11, Floater–Hormann–Kós: the far field (numerators that cancelled and products of
//! areas that overflowed), the neighbourhood of a vertex (products of areas that underflowed)
//! and the convexity test of the constructor in `f32`, one test each; the adversarial sweep
//! (`adversarial::sweep_floater_hormann_kos`) covers every class.

use super::common::*;
use gbc::{BarycentricCoordinates, FloaterHormannKos, Point, Workspace};

/// `|sum lambda - 1| / sum |lambda|` and `|sum lambda P - x| / (max(1, |x|) sum |lambda|)` for
/// a polygon of unit size around the origin.
fn residuals(v: &[Point<f64, 2>], x: &Point<f64, 2>, l: &[f64]) -> (f64, f64) {
    let abs: f64 = l.iter().map(|x| x.abs()).sum();
    let sum: f64 = l.iter().sum();
    let mut y = Point::<f64, 2>::zeros();
    for (li, p) in l.iter().zip(v) {
        y += p * *li;
    }
    let scale = x.norm().max(1.0);
    (
        (sum - 1.0).abs() / abs,
        (y / scale - x / scale).norm() / abs,
    )
}

fn members(v: &[Point<f64, 2>]) -> Vec<FloaterHormannKos<f64>> {
    [0.0, 1.0, 2.0, 0.5, 3.0]
        .iter()
        .map(|&a| FloaterHormannKos::new(v.to_vec(), a).unwrap())
        .collect()
}

/// Partition of unity to 1e-13 and linear precision to 1e-12 (relative to the sum of
/// `|lambda|`) from 10 to 1e150 times the size away, in every direction tried; batches equal
/// to single points there.
#[test]
fn fhk_far_field_keeps_partition_of_unity_and_linear_precision() {
    let v = perturb(&regular_polygon(7, 1.0), &mut Rng(3), 0.1);
    let mut ws = Workspace::new();
    for c in members(&v) {
        let mut points = Vec::new();
        for e in (1..=150).step_by(7) {
            for k in 0..5 {
                let t = 0.7 + 1.3 * k as f64;
                points.push(Point::<f64, 2>::from([t.cos(), t.sin()]) * 10f64.powi(e));
            }
        }
        let n = v.len();
        let mut rows = vec![0.0; points.len() * n];
        c.evaluate_rows(&points, &mut ws, &mut rows).unwrap();
        for (x, row) in points.iter().zip(rows.chunks_exact(n)) {
            let mut l = vec![0.0; n];
            c.evaluate(x, &mut ws, &mut l)
                .unwrap_or_else(|e| panic!("alpha {}: {e} at {x:?}", c.alpha()));
            let (pu, lp) = residuals(&v, x, &l);
            assert!(
                pu <= 1e-13,
                "alpha {}: partition {pu:e} at {x:?}",
                c.alpha()
            );
            assert!(
                lp <= 1e-12,
                "alpha {}: linear precision {lp:e} at {x:?}",
                c.alpha()
            );
            assert!(row.iter().zip(&l).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
}

/// Inside the polygon, 1e-300 to 1e-20 of its size from a vertex: defined, within that
/// distance of the unit coordinate.
#[test]
fn fhk_next_to_a_vertex_is_the_unit_coordinate() {
    let v = regular_polygon(6, 1.0);
    let mut ws = Workspace::new();
    for c in members(&v) {
        for k in 0..v.len() {
            let inward = -v[k];
            for e in [300, 250, 200, 160, 100, 50, 20] {
                let d = 10f64.powi(-e);
                let x = v[k] + inward * d;
                let mut l = vec![0.0; v.len()];
                c.evaluate(&x, &mut ws, &mut l)
                    .unwrap_or_else(|err| panic!("alpha {}: {err} at {d:e}", c.alpha()));
                for (i, li) in l.iter().enumerate() {
                    let expect = if i == k { 1.0 } else { 0.0 };
                    assert!(
                        (li - expect).abs() <= 4.0 * d + 2.0 * f64::EPSILON,
                        "alpha {}: lambda_{i} = {li:e} at {d:e} from vertex {k}",
                        c.alpha()
                    );
                }
            }
        }
    }
}

/// A strictly convex polygon in `f32` with many vertices (whose turning angles add up to 2 pi
/// only within the rounding of a thousand `atan2`) is accepted, at every scale.
#[test]
fn fhk_accepts_convex_polygons_with_many_vertices_in_f32() {
    for n in [3, 64, 1000, 4000] {
        for scale in [1e-30f64, 1.0, 1e30] {
            let v: Vec<Point<f64, 2>> = regular_polygon(n, 1.0).iter().map(|p| p * scale).collect();
            let c = FloaterHormannKos::<f32>::wachspress(to_f32(&v));
            assert!(c.is_ok(), "n = {n}, scale {scale:e}: {:?}", c.err());
        }
    }
}

/// The mean value member (`alpha = 1`) of a convex polygon is `MeanValue2d`: the two agree to
/// 1e-13 of `max |lambda|` from 10 to 1e300 times the size away (where W, the sum of weights
/// that fall like the distance, would be subnormal unless the weights are scaled by it).
#[test]
fn fhk_mean_value_member_equals_mean_value_2d_far_away() {
    let v = perturb(&regular_polygon(7, 1.0), &mut Rng(5), 0.1);
    let fhk = FloaterHormannKos::mean_value(v.clone()).unwrap();
    let mvc = gbc::MeanValue2d::new(v.clone()).unwrap();
    for e in (1..=300).step_by(13) {
        for k in 0..5 {
            let t = 0.4 + 1.3 * k as f64;
            let x = Point::<f64, 2>::from([t.cos(), t.sin()]) * 10f64.powi(e);
            let a = fhk.coordinates(&x).unwrap();
            let b = mvc.coordinates(&x).unwrap();
            let scale = b.iter().fold(0.0f64, |m, l| m.max(l.abs()));
            let error = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / scale));
            assert!(error <= 1e-13, "{error:e} at {x:?}");
        }
    }
}
