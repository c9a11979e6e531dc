//! The cyclic pairing rule and its consequences.

use super::common::*;
use gbc::{ControlShape, Weighting, YanSchaefer};

fn agree<const N: usize>(a: &ControlShape<f64, N>, b: &ControlShape<f64, N>, beta: f64) {
    for w in [Weighting::Unit, Weighting::ridge_distance(1.0)] {
        let ca = YanSchaefer::new(a.clone(), beta, w.clone()).unwrap();
        let cb = YanSchaefer::new(b.clone(), beta, w).unwrap();
        let mut rng = Rng(77);
        for _ in 0..200 {
            let x = rng.point::<N>(2.5);
            let (la, lb) = (eval(&ca, x), eval(&cb, x));
            assert!(max_diff(&la, &lb) < 1e-13, "{x:?}: {la:?} vs {lb:?}");
        }
    }
}

#[test]
fn tree_edge_list_equals_closed_walk() {
    let (v, edges, walk) = skeleton();
    let from_edges = ControlShape::new(v.clone(), edges).unwrap();
    let from_walk = ControlShape::closed_walk(v, &walk).unwrap();
    agree(&from_edges, &from_walk, 1.0);
    agree(&from_edges, &from_walk, 2.0);
}

#[test]
fn polygon_edge_list_equals_polygon() {
    let v = perturb(&star_polygon(9), &mut Rng(3), 0.05);
    let n = v.len();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    agree(
        &ControlShape::new(v.clone(), edges).unwrap(),
        &ControlShape::polygon(v.clone()).unwrap(),
        1.0,
    );
    // The same polygon given by explicit pairs (corners), each once.
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let pairs: Vec<[usize; 2]> = (0..n).map(|i| [(i + n - 1) % n, i]).collect();
    agree(
        &ControlShape::with_pairs(v.clone(), edges, &pairs).unwrap(),
        &ControlShape::polygon(v).unwrap(),
        1.5,
    );
}

#[test]
fn closed_mesh_pairs_every_edge_twice() {
    let (v, f) = octahedron();
    let s = ControlShape::new(v, f).unwrap();
    assert_eq!(s.pairs().len(), 12); // one pair per edge
    assert!(s.pairs().iter().all(|p| p.multiplicity == 2));
}

#[test]
fn branching_ridges_pair_consecutive_facets() {
    // Figure 6: vertex 2 has three edges (to 1, 3, 4), so three pairs of multiplicity 1.
    let (v, e) = graph();
    let s = ControlShape::new(v, e).unwrap();
    let at2: Vec<_> = s.pairs().iter().filter(|p| p.ridge() == [2]).collect();
    assert_eq!(at2.len(), 3);
    assert!(at2.iter().all(|p| p.multiplicity == 1));
    // Each of the three edges appears in exactly two of the pairs (consecutive in angle).
    for facet in [1usize, 2, 4] {
        assert_eq!(at2.iter().filter(|p| p.facets.contains(&facet)).count(), 2);
    }
    // Leaves (vertex 4, 5, 6, 8) have no pair of their own.
    for leaf in [4usize, 5, 6, 8] {
        assert!(s.pairs().iter().all(|p| p.ridge() != [leaf]));
    }
    // Three fins on one edge of a non-manifold sheet: three pairs around it.
    let (v, f) = nonmanifold_sheet();
    let s = ControlShape::new(v, f).unwrap();
    let on_edge = s.pairs().iter().filter(|p| p.ridge() == [0, 1]).count();
    assert_eq!(on_edge, 3);
}

#[test]
fn cyclic_order_is_by_angle() {
    // Four edges around the origin given in a scrambled order: the pairs must join angular
    // neighbours (E-N, N-W, W-S, S-E), never opposite edges.
    let v = [[0.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
    let s = ControlShape::new(v, vec![[0, 1], [0, 2], [0, 3], [0, 4]]).unwrap();
    let at0: Vec<[usize; 2]> = s
        .pairs()
        .iter()
        .filter(|p| p.ridge() == [0])
        .map(|p| {
            let mut f = p.facets;
            f.sort();
            f
        })
        .collect();
    assert_eq!(at0.len(), 4);
    assert!(!at0.contains(&[0, 1]) && !at0.contains(&[2, 3]), "{at0:?}");
}
