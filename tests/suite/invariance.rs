//! Invariance under similarity transformations and facet reorientation; equivariance under
//! relabelled vertices.

use super::common::*;
use gbc::{ControlShape, Point, Weighting, YanSchaefer};
use nalgebra::SMatrix;

/// A random rotation of R^N (QR of a random matrix, determinant made +1).
fn rotation<const N: usize>(rng: &mut Rng) -> SMatrix<f64, N, N> {
    let cols: Vec<Point<f64, N>> = (0..N).map(|_| rng.point::<N>(1.0)).collect();
    let mut q: Vec<Point<f64, N>> = Vec::new();
    for c in cols {
        let mut e = c;
        for b in &q {
            e -= b * b.dot(&e);
        }
        q.push(e.normalize());
    }
    let mut m = SMatrix::<f64, N, N>::from_columns(&q);
    if nalgebra::DMatrix::from_column_slice(N, N, m.as_slice()).determinant() < 0.0 {
        let c = -m.column(0).into_owned();
        m.set_column(0, &c);
    }
    m
}

fn invariant<const N: usize>(v: Vec<Point<f64, N>>, f: Vec<[usize; N]>, beta: f64) {
    let mut rng = Rng(500 + N as u64);
    let rot = rotation::<N>(&mut rng);
    let shift = rng.point::<N>(5.0);
    let scale = 3.7;
    let map = |p: &Point<f64, N>| rot * p * scale + shift;
    for w in [Weighting::Unit, Weighting::ridge_distance(1.0)] {
        let base = YanSchaefer::new(
            ControlShape::new(v.clone(), f.clone()).unwrap(),
            beta,
            w.clone(),
        )
        .unwrap();
        let moved_v: Vec<Point<f64, N>> = v.iter().map(map).collect();
        let moved = YanSchaefer::new(
            ControlShape::new(moved_v, f.clone()).unwrap(),
            beta,
            w.clone(),
        )
        .unwrap();
        // Reversed orientation of every facet.
        let rev: Vec<[usize; N]> = f
            .iter()
            .map(|x| {
                let mut y = *x;
                y.reverse();
                y
            })
            .collect();
        let reversed =
            YanSchaefer::new(ControlShape::new(v.clone(), rev).unwrap(), beta, w.clone()).unwrap();
        // Relabelled vertices: a cyclic shift of the indices.
        let n = v.len();
        let perm: Vec<usize> = (0..n).map(|i| (i * 5 + 3) % n).collect();
        if perm.iter().collect::<std::collections::HashSet<_>>().len() != n {
            continue;
        }
        let mut pv = vec![Point::<f64, N>::zeros(); n];
        for i in 0..n {
            pv[perm[i]] = v[i];
        }
        let pf: Vec<[usize; N]> = f.iter().map(|x| x.map(|i| perm[i])).collect();
        let relabelled = YanSchaefer::new(ControlShape::new(pv, pf).unwrap(), beta, w).unwrap();
        for _ in 0..100 {
            let x = rng.point::<N>(2.0);
            let l = eval(&base, x);
            let scale = l.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert!(
                max_diff(&l, &eval(&moved, map(&x))) < 1e-12 * scale,
                "similarity"
            );
            assert!(
                max_diff(&l, &eval(&reversed, x)) < 1e-13 * scale,
                "orientation"
            );
            let lr = eval(&relabelled, x);
            let back: Vec<f64> = (0..n).map(|i| lr[perm[i]]).collect();
            assert!(max_diff(&l, &back) < 1e-13 * scale, "relabelling");
        }
    }
}

#[test]
fn invariance_2d() {
    let v = perturb(&star_polygon(11), &mut Rng(1), 0.05);
    let e: Vec<[usize; 2]> = (0..11).map(|i| [i, (i + 1) % 11]).collect();
    invariant(v, e, 1.0);
    let (v, e) = graph();
    invariant(v, e, 2.0);
}

#[test]
fn invariance_3d() {
    let (v, f) = dented_cube();
    invariant(v, f, 1.0);
    let (v, f) = nonmanifold_sheet();
    invariant(v, f, 2.0);
}

#[test]
fn invariance_4d() {
    let (v, f) = cross_polytope::<4>();
    invariant(perturb(&v, &mut Rng(2), 0.1), f, 1.0);
}
