//! Accuracy against the double-double reference: at points from 1e-14 to 1e3 away from shapes
//! of unit size, every coordinate within 1e-13 (scaled by max(1, largest |coordinate|)).

use super::common::*;
use super::dd::reference;
use gbc::{BarycentricCoordinates, ControlShape, Point, Weighting, Workspace, YanSchaefer};

const DISTANCES: [f64; 9] = [1e-14, 1e-11, 1e-8, 1e-5, 1e-3, 0.1, 1.0, 10.0, 1e3];

/// Query points near facets, vertices and ridges of the shape, and far away.
fn probes<const N: usize>(shape: &ControlShape<f64, N>, rng: &mut Rng) -> Vec<Point<f64, N>> {
    let v = shape.vertices();
    let mut out = Vec::new();
    for &t in &DISTANCES {
        for _ in 0..3 {
            // Near the interior of a facet, along a random direction.
            let f = shape.facets()[(rng.next_u64() as usize) % shape.facets().len()];
            let mut w: Vec<f64> = (0..N).map(|_| rng.uniform(0.1, 1.0)).collect();
            let s: f64 = w.iter().sum();
            w.iter_mut().for_each(|x| *x /= s);
            let on: Point<f64, N> = f.iter().zip(&w).map(|(&i, &wi)| v[i] * wi).sum();
            out.push(on + rng.unit::<N>() * t);
            // Near a vertex.
            let p = v[f[(rng.next_u64() as usize) % N]];
            out.push(p + rng.unit::<N>() * t);
            // Near the middle of a ridge (two vertices' midpoint when N = 3; a vertex in 2D).
            let q = (v[f[0]] + v[f[1 % N]]) * 0.5;
            out.push(q + rng.unit::<N>() * t);
        }
    }
    out
}

fn check<const N: usize>(name: &str, shape: ControlShape<f64, N>, beta: i32, alpha: Option<i32>) {
    let weighting = match alpha {
        None => Weighting::Unit,
        Some(a) => Weighting::ridge_distance(a as f64),
    };
    let coords = YanSchaefer::new(shape.clone(), beta as f64, weighting).unwrap();
    let mut rng = Rng(0xACC0 + N as u64 * 7 + beta as u64);
    let mut ws = Workspace::new();
    let mut l = vec![0.0; coords.vertex_count()];
    let mut worst = (0.0f64, Point::<f64, N>::zeros());
    for x in probes(&shape, &mut rng) {
        coords.evaluate(&x, &mut ws, &mut l).unwrap();
        let exact = reference(&shape, beta, alpha, &x);
        let scale = exact.iter().fold(1.0f64, |m, e| m.max(e.abs()));
        let err = max_diff(&l, &exact) / scale;
        if err > worst.0 {
            worst = (err, x);
        }
    }
    eprintln!("{name}: worst scaled error {:e}", worst.0);
    assert!(
        worst.0 <= 1e-13,
        "{name}: scaled error {:e} at {:?}",
        worst.0,
        worst.1
    );
}

#[test]
fn accuracy_2d() {
    let mut rng = Rng(21);
    check(
        "star",
        ControlShape::polygon(star_polygon(8)).unwrap(),
        1,
        None,
    );
    let nonconvex = perturb(&star_polygon(10), &mut rng, 0.05);
    check(
        "star beta=2",
        ControlShape::polygon(nonconvex.clone()).unwrap(),
        2,
        None,
    );
    check(
        "star c=r",
        ControlShape::polygon(nonconvex).unwrap(),
        1,
        Some(1),
    );
    let (v, e, _) = skeleton();
    check(
        "skeleton",
        ControlShape::new(perturb(&v, &mut rng, 0.05), e).unwrap(),
        1,
        None,
    );
    let (v, e) = graph();
    check("graph", ControlShape::new(v, e).unwrap(), 2, Some(1));
}

#[test]
fn accuracy_2d_random_polygons() {
    let mut rng = Rng(2024);
    for n in [5usize, 13, 31] {
        // Random radii and angles: non-convex, uneven edge lengths.
        let mut angles: Vec<f64> = (0..n)
            .map(|_| rng.uniform(0.0, std::f64::consts::TAU))
            .collect();
        angles.sort_by(f64::total_cmp);
        let v: Vec<Point<f64, 2>> = angles
            .iter()
            .map(|t| {
                let r = rng.uniform(0.3, 1.0);
                Point::from([r * t.cos(), r * t.sin()])
            })
            .collect();
        check(
            "random polygon",
            ControlShape::polygon(v.clone()).unwrap(),
            1,
            None,
        );
        check(
            "random polygon c=r beta=2",
            ControlShape::polygon(v).unwrap(),
            2,
            Some(1),
        );
    }
}

#[test]
fn accuracy_3d() {
    let mut rng = Rng(31);
    let (v, f) = dented_cube();
    check(
        "dented cube",
        ControlShape::new(perturb(&v, &mut rng, 0.03), f).unwrap(),
        1,
        None,
    );
    let (v, f) = nonmanifold_sheet();
    check(
        "sheet beta=2",
        ControlShape::new(v.clone(), f.clone()).unwrap(),
        2,
        None,
    );
    check("sheet c=r", ControlShape::new(v, f).unwrap(), 1, Some(1));
    let (v, f) = open_sheet();
    check("open sheet", ControlShape::new(v, f).unwrap(), 1, None);
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    check(
        "icosphere 42",
        ControlShape::new(perturb(&v, &mut rng, 0.05), f).unwrap(),
        2,
        Some(1),
    );
}

#[test]
fn accuracy_4d() {
    let mut rng = Rng(41);
    let (v, f) = cross_polytope::<4>();
    check(
        "cross-polytope",
        ControlShape::new(perturb(&v, &mut rng, 0.05), f).unwrap(),
        1,
        None,
    );
    let (v, f) = simplex_boundary::<4>();
    check(
        "4-simplex c=r^2",
        ControlShape::new(perturb(&v, &mut rng, 0.05), f).unwrap(),
        2,
        Some(2),
    );
    let (v, f) = open_cross_polytope::<4>();
    check(
        "open cross-polytope",
        ControlShape::new(v, f).unwrap(),
        1,
        None,
    );
}
