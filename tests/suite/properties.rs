//! Partition of unity, linear precision, W > 0, and batches equal to one-point evaluation, at
//! random points, on random perturbations of every topology, in 2D to 5D (proptest).

use super::common::*;
use gbc::{BarycentricCoordinates, ControlShape, Point, Weighting, Workspace, YanSchaefer};
use proptest::prelude::*;

fn topology_2d(kind: usize, seed: u64) -> ControlShape<f64, 2> {
    let mut rng = Rng(seed);
    match kind {
        0 => ControlShape::polygon(perturb(&regular_polygon(7, 1.0), &mut rng, 0.1)).unwrap(),
        1 => ControlShape::polygon(perturb(&star_polygon(12), &mut rng, 0.05)).unwrap(),
        2 => {
            let (v, _, w) = skeleton();
            ControlShape::closed_walk(perturb(&v, &mut rng, 0.1), &w).unwrap()
        }
        3 => {
            let (v, e, _) = skeleton();
            ControlShape::new(perturb(&v, &mut rng, 0.1), e).unwrap()
        }
        4 => ControlShape::polyline(perturb(&regular_polygon(6, 1.0)[..5], &mut rng, 0.1)).unwrap(),
        _ => {
            let (v, e) = graph();
            ControlShape::new(perturb(&v, &mut rng, 0.1), e).unwrap()
        }
    }
}

fn topology_3d(kind: usize, seed: u64) -> ControlShape<f64, 3> {
    let mut rng = Rng(seed);
    let (v, f) = match kind {
        0 => dented_cube(),
        1 => octahedron(),
        2 => open_sheet(),
        _ => nonmanifold_sheet(),
    };
    ControlShape::new(perturb(&v, &mut rng, 0.03), f).unwrap()
}

fn topology_nd<const N: usize>(kind: usize, seed: u64) -> ControlShape<f64, N> {
    let mut rng = Rng(seed);
    let (v, f) = match kind {
        0 => simplex_boundary::<N>(),
        1 => cross_polytope::<N>(),
        _ => open_cross_polytope::<N>(),
    };
    ControlShape::new(perturb(&v, &mut rng, 0.1), f).unwrap()
}

fn weighting<const N: usize>(k: usize) -> Weighting<f64, N> {
    match k {
        0 => Weighting::Unit,
        1 => Weighting::ridge_distance(1.0),
        _ => Weighting::ridge_distance(-1.5),
    }
}

fn check<const N: usize>(shape: ControlShape<f64, N>, beta: f64, w: usize, x: Point<f64, N>) {
    let coords = YanSchaefer::new(shape.clone(), beta, weighting(w)).unwrap();
    let err = property_error(&coords, shape.vertices(), &x);
    assert!(err < 1e-12, "x = {x:?}: {err}");
    let mut ws = Workspace::new();
    let mut wts = vec![0.0; coords.vertex_count()];
    match coords.weights(&x, &mut ws, &mut wts) {
        Ok(total) => assert!(total > 0.0, "W = {total}"),
        Err(gbc::EvalError::OnBoundary { .. }) => {}
        Err(e) => panic!("{e}"),
    }
    // A batch around x (one block of four and a remainder) equals one-point evaluation, bit for
    // bit; so does the same shape with beta rounded to 1 or 2 (the 2D fast paths).
    let pts: Vec<Point<f64, N>> = (0..6)
        .map(|k| x + Point::from_fn(|i, _| 0.01 * ((k * (i + 1)) % 5) as f64))
        .collect();
    let round = if beta < 1.5 { 1.0 } else { 2.0 };
    for c in [
        coords,
        YanSchaefer::new(shape, round, weighting(w)).unwrap(),
    ] {
        let n = c.vertex_count();
        let rows = gbc::batch::coordinate_matrix(&c, &pts).unwrap();
        for (k, p) in pts.iter().enumerate() {
            let one = c.coordinates(p).unwrap();
            let row = &rows[k * n..(k + 1) * n];
            assert!(
                row.iter()
                    .zip(&one)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "batch != single at {p:?}: {row:?} {one:?}"
            );
        }
    }
}

fn point<const N: usize>(c: Vec<f64>) -> Point<f64, N> {
    Point::from_fn(|i, _| c[i])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn properties_2d(kind in 0usize..6, seed in any::<u64>(), beta in 1.0f64..4.0, w in 0usize..3,
                     x in prop::collection::vec(-3.0f64..3.0, 2)) {
        check(topology_2d(kind, seed), beta, w, point::<2>(x));
    }

    #[test]
    fn properties_3d(kind in 0usize..4, seed in any::<u64>(), beta in 1.0f64..4.0, w in 0usize..3,
                     x in prop::collection::vec(-2.0f64..2.0, 3)) {
        check(topology_3d(kind, seed), beta, w, point::<3>(x));
    }

    #[test]
    fn properties_4d(kind in 0usize..3, seed in any::<u64>(), beta in 1.0f64..3.0, w in 0usize..3,
                     x in prop::collection::vec(-2.0f64..2.0, 4)) {
        check(topology_nd::<4>(kind, seed), beta, w, point::<4>(x));
    }

    #[test]
    fn properties_5d(kind in 0usize..3, seed in any::<u64>(), beta in 1.0f64..3.0, w in 0usize..2,
                     x in prop::collection::vec(-2.0f64..2.0, 5)) {
        check(topology_nd::<5>(kind, seed), beta, w, point::<5>(x));
    }

    /// f32 on the same cases, with f32 tolerances.
    #[test]
    fn properties_f32(kind in 0usize..6, seed in any::<u64>(), beta in 1.0f32..4.0,
                      x in prop::collection::vec(-3.0f32..3.0, 2)) {
        let s64 = topology_2d(kind, seed);
        let v = to_f32(s64.vertices());
        let s = ControlShape::<f32, 2>::new(v.clone(), s64.facets().to_vec());
        // The walk's pairs are not a facet list; rebuild it from the pairs for that topology.
        let s = match (kind, s) {
            (2, _) => ControlShape::<f32, 2>::closed_walk(v.clone(), &skeleton().2).unwrap(),
            (_, s) => s.unwrap(),
        };
        let c = YanSchaefer::new(s, beta, Weighting::Unit).unwrap();
        let x = Point::<f32, 2>::from([x[0], x[1]]);
        prop_assert!(property_error(&c, &v, &x) < 2e-5);
    }

    /// f32 in 3D and 4D, with f32 tolerances.
    #[test]
    fn properties_f32_3d_4d(kind in 0usize..4, seed in any::<u64>(), beta in 1.0f32..3.0,
                            x in prop::collection::vec(-2.0f32..2.0, 4)) {
        let s64 = topology_3d(kind, seed);
        let v = to_f32(s64.vertices());
        let c = YanSchaefer::new(ControlShape::<f32, 3>::new(v.clone(), s64.facets().to_vec()).unwrap(), beta, Weighting::Unit).unwrap();
        prop_assert!(property_error(&c, &v, &Point::<f32, 3>::from([x[0], x[1], x[2]])) < 2e-5);
        let s64 = topology_nd::<4>(kind % 3, seed);
        let v = to_f32(s64.vertices());
        let c = YanSchaefer::new(ControlShape::<f32, 4>::new(v.clone(), s64.facets().to_vec()).unwrap(), beta, Weighting::ridge_distance(1.0)).unwrap();
        prop_assert!(property_error(&c, &v, &Point::<f32, 4>::from([x[0], x[1], x[2], x[3]])) < 2e-5);
    }
}
