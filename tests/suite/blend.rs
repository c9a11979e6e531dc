//! The blend identity of the book's blend chapter, itself: lambda(X) is the weighted mean of
//! the barycentric coordinates b_p(X) of X in the pairs' simplices S_p, with the weights
//! mu_p = m_p c_p Vol(S_p)^2 |Vol(r_p)| / (|Vol(f_1)| |Vol(f_2)| (d_1 d_2)^beta) >= 0.
//! Computed here in f64 from `gbc::simplex` (Cramer's rule for b_p, QR volumes, the literal d
//! away from the facets), independently of the crate's evaluation.

use super::common::*;
use gbc::simplex::{signed_volume, simplex_coordinates, unsigned_volume};
use gbc::{ControlShape, Point, Weighting, YanSchaefer};

fn d_literal<const N: usize>(v: &[Point<f64, N>], f: &[usize; N], x: &Point<f64, N>) -> f64 {
    let pts: Vec<Point<f64, N>> = f.iter().map(|&i| v[i]).collect();
    let mut s = -unsigned_volume(&pts).unwrap();
    for i in 0..N {
        let mut q = pts.clone();
        q[i] = *x;
        s += unsigned_volume(&q).unwrap();
    }
    s
}

fn blend_at<const N: usize>(
    shape: &ControlShape<f64, N>,
    beta: f64,
    alpha: Option<f64>,
    x: &Point<f64, N>,
) -> Vec<f64> {
    let v = shape.vertices();
    let mut num = vec![0.0; v.len()];
    let mut den = 0.0;
    let mut b = vec![0.0; N + 1];
    for p in shape.pairs() {
        let idx: Vec<usize> = p.simplex().collect();
        let s: Vec<Point<f64, N>> = idx.iter().map(|&i| v[i]).collect();
        let others: [Point<f64, N>; N] = std::array::from_fn(|k| s[k + 1]);
        let vol = signed_volume(&s[0], &others);
        let sine = vol * unsigned_volume(&s[1..N]).unwrap()
            / (unsigned_volume(&s[..N]).unwrap() * unsigned_volume(&s[1..]).unwrap());
        if sine.abs() <= 4.0 * N as f64 * f64::EPSILON {
            continue; // flat: the crate drops it, and its mu is (numerically) zero
        }
        let c = alpha.map_or(1.0, |a| {
            let centre: Point<f64, N> = s[1..N].iter().sum::<Point<f64, N>>() / (N - 1) as f64;
            (x - centre).norm().powf(a)
        });
        let d1 = d_literal(v, &shape.facets()[p.facets[0]], x);
        let d2 = d_literal(v, &shape.facets()[p.facets[1]], x);
        let mu = p.multiplicity as f64 * c * sine * vol / (d1 * d2).powf(beta);
        assert!(mu >= 0.0, "mu_p = {mu} < 0");
        simplex_coordinates(&s[0], &others, x, &mut b).unwrap();
        for (k, &i) in idx.iter().enumerate() {
            num[i] += mu * b[k];
        }
        den += mu;
    }
    num.iter().map(|n| n / den).collect()
}

fn check<const N: usize>(shape: ControlShape<f64, N>) {
    for beta in [1.0, 2.0] {
        for alpha in [None, Some(1.0)] {
            let w = alpha.map_or(Weighting::Unit, Weighting::ridge_distance);
            let coords = YanSchaefer::new(shape.clone(), beta, w).unwrap();
            let v = shape.vertices();
            let mut rng = Rng(123 + N as u64);
            let mut checked = 0;
            for _ in 0..100 {
                let x = rng.point::<N>(2.0);
                if shape.facets().iter().any(|f| d_literal(v, f, &x) < 1e-2) {
                    continue;
                }
                let l = eval(&coords, x);
                let b = blend_at(&shape, beta, alpha, &x);
                let scale = l.iter().fold(1.0f64, |m, c| m.max(c.abs()));
                assert!(max_diff(&l, &b) < 1e-12 * scale, "{x:?}: {l:?} vs {b:?}");
                checked += 1;
            }
            assert!(checked > 30);
        }
    }
}

#[test]
fn coordinates_are_the_mu_weighted_blend_of_simplex_coordinates() {
    check(ControlShape::polygon(star_polygon(9)).unwrap());
    let (v, e) = graph();
    check(ControlShape::new(v, e).unwrap());
    let (v, f) = dented_cube();
    check(ControlShape::new(v, f).unwrap());
    let (v, f) = nonmanifold_sheet();
    check(ControlShape::new(v, f).unwrap());
    let (v, f) = cross_polytope::<4>();
    check(ControlShape::new(perturb(&v, &mut Rng(9), 0.1), f).unwrap());
}
