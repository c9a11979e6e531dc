//! The two pairing rules (`PairingRule`): what pairs each takes, where they agree, where they
//! differ, and the angular order around a ridge with four or more facets in 3D.

use super::common::*;
use gbc::{ControlShape, PairingRule, Point, Weighting, YanSchaefer};

fn coords<const N: usize>(s: ControlShape<f64, N>, beta: f64) -> YanSchaefer<f64, N> {
    YanSchaefer::new(s, beta, Weighting::Unit).unwrap()
}

fn largest_difference<const N: usize>(
    a: &YanSchaefer<f64, N>,
    b: &YanSchaefer<f64, N>,
    seed: u64,
) -> f64 {
    let mut rng = Rng(seed);
    (0..300)
        .map(|_| {
            let x = rng.point::<N>(2.0);
            max_diff(&eval(a, x), &eval(b, x))
        })
        .fold(0.0, f64::max)
}

/// `ControlShape::new` is `with_rule` with the default rule, `ConsecutiveBothSides`.
#[test]
fn new_uses_the_default_rule_consecutive_both_sides() {
    assert_eq!(PairingRule::default(), PairingRule::ConsecutiveBothSides);
    let (v, f) = nonmanifold_sheet();
    let a = ControlShape::new(v.clone(), f.clone()).unwrap();
    let b = ControlShape::with_rule(v, f, PairingRule::ConsecutiveBothSides).unwrap();
    assert_eq!(a.pairs(), b.pairs());
    let (v, e) = graph();
    let a = ControlShape::new(v.clone(), e.clone()).unwrap();
    let b = ControlShape::with_rule(v, e, PairingRule::default()).unwrap();
    assert_eq!(a.pairs(), b.pairs());
}

/// `EveryPairOnce`: around a ridge with k facets, all k (k - 1) / 2 pairs, each of multiplicity
/// 1; a manifold ridge (k = 2) gives one pair of multiplicity 1.
#[test]
fn every_pair_once_takes_all_pairs_around_each_ridge_once() {
    // Five edges at the origin (k = 5) and a path through vertex 1 (k = 2 there).
    let mut v = vec![Point::<f64, 2>::zeros()];
    for i in 0..5 {
        let t = 2.0 * std::f64::consts::PI * i as f64 / 5.0 + 0.1;
        v.push(Point::from([t.cos(), t.sin()]));
    }
    v.push(Point::from([1.5, 0.9]));
    let edges = vec![[0, 1], [0, 2], [0, 3], [0, 4], [0, 5], [1, 6]];
    let s = ControlShape::with_rule(v.clone(), edges.clone(), PairingRule::EveryPairOnce).unwrap();
    let at0: Vec<_> = s.pairs().iter().filter(|p| p.ridge() == [0]).collect();
    assert_eq!(at0.len(), 10);
    assert!(at0.iter().all(|p| p.multiplicity == 1));
    let mut seen: Vec<[usize; 2]> = at0
        .iter()
        .map(|p| {
            let mut f = p.facets;
            f.sort();
            f
        })
        .collect();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), 10); // every unordered pair of the five edges, once
    let at1: Vec<_> = s.pairs().iter().filter(|p| p.ridge() == [1]).collect();
    assert_eq!(at1.len(), 1);
    assert_eq!(at1[0].multiplicity, 1);
    // The default rule: five angular neighbours at the origin, the path's pair counted twice.
    let d = ControlShape::new(v, edges).unwrap();
    assert_eq!(d.pairs().iter().filter(|p| p.ridge() == [0]).count(), 5);
    let at1: Vec<_> = d.pairs().iter().filter(|p| p.ridge() == [1]).collect();
    assert_eq!((at1.len(), at1[0].multiplicity), (1, 2));
}

/// `EveryPairOnce` equals `with_pairs` given every pair of facets sharing a ridge.
#[test]
fn every_pair_once_equals_the_explicit_list_of_all_adjacent_pairs() {
    let (v, f) = nonmanifold_sheet();
    let mut all = Vec::new();
    for i in 0..f.len() {
        for j in i + 1..f.len() {
            if f[i].iter().filter(|k| f[j].contains(k)).count() == 2 {
                all.push([i, j]);
            }
        }
    }
    let a = coords(
        ControlShape::with_rule(v.clone(), f.clone(), PairingRule::EveryPairOnce).unwrap(),
        2.0,
    );
    let b = coords(ControlShape::with_pairs(v, f, &all).unwrap(), 2.0);
    assert!(largest_difference(&a, &b, 11) < 1e-13);
}

/// On closed manifolds every ridge has two facets, so both rules take the same pairs, with
/// multiplicity 2 and 1: the same coordinates.
#[test]
fn rules_agree_on_closed_manifolds() {
    let (v, f) = dented_cube();
    let a = coords(ControlShape::new(v.clone(), f.clone()).unwrap(), 1.0);
    let b = coords(
        ControlShape::with_rule(v, f, PairingRule::EveryPairOnce).unwrap(),
        1.0,
    );
    assert!(largest_difference(&a, &b, 1) < 1e-13);
    let v = perturb(&star_polygon(9), &mut Rng(3), 0.05);
    let e: Vec<[usize; 2]> = (0..9).map(|i| [i, (i + 1) % 9]).collect();
    let a = coords(ControlShape::new(v.clone(), e.clone()).unwrap(), 2.0);
    let b = coords(
        ControlShape::with_rule(v, e, PairingRule::EveryPairOnce).unwrap(),
        2.0,
    );
    assert!(largest_difference(&a, &b, 2) < 1e-13);
    let (v, f) = cross_polytope::<4>();
    let v = perturb(&v, &mut Rng(4), 0.1);
    let a = coords(ControlShape::new(v.clone(), f.clone()).unwrap(), 1.0);
    let b = coords(
        ControlShape::with_rule(v, f, PairingRule::EveryPairOnce).unwrap(),
        1.0,
    );
    assert!(largest_difference(&a, &b, 3) < 1e-13);
}

/// On shapes that mix manifold and non-manifold ridges the rules give different coordinates:
/// the non-manifold sheet (three fins and a tail: manifold edges weigh twice as much under the
/// default rule) and a tree (degree-2 vertices against a branching vertex). Both are still
/// coordinates with partition of unity and linear precision.
#[test]
fn rules_differ_on_shapes_mixing_manifold_and_other_ridges() {
    let (v, f) = nonmanifold_sheet();
    let a = coords(ControlShape::new(v.clone(), f.clone()).unwrap(), 2.0);
    let b = coords(
        ControlShape::with_rule(v.clone(), f, PairingRule::EveryPairOnce).unwrap(),
        2.0,
    );
    let diff = largest_difference(&a, &b, 5);
    eprintln!("sheet: the two rules differ by up to {diff:.3}");
    assert!(diff > 1e-2, "{diff}");
    let mut rng = Rng(6);
    for _ in 0..100 {
        let x = rng.point::<3>(2.0);
        assert!(property_error(&b, &v, &x) < 1e-12);
    }
    // (The spine of the skeleton is straight, so its degree-2 corner is flat: bend it.)
    let (mut v, e, _) = skeleton();
    v[2][0] += 0.2;
    let a = coords(ControlShape::new(v.clone(), e.clone()).unwrap(), 1.0);
    let b = coords(
        ControlShape::with_rule(v, e, PairingRule::EveryPairOnce).unwrap(),
        1.0,
    );
    let diff = largest_difference(&a, &b, 7);
    eprintln!("tree: the two rules differ by up to {diff:.3}");
    assert!(diff > 1e-2, "{diff}");
}

/// Four fins (triangles) on one edge in 3D, listed in a scrambled order: the default rule
/// pairs angular neighbours around the edge, never the two pairs of opposite fins;
/// `EveryPairOnce` takes all six.
#[test]
fn angular_order_around_a_ridge_with_four_facets_in_3d() {
    // The spine is the z axis from vertex 0 to vertex 1; fin apexes at angles 0, 90, 180, 270
    // degrees (vertices 2, 3, 4, 5), given as facets in the order 0, 180, 90, 270 degrees.
    let apex = |deg: f64| {
        let t = deg.to_radians();
        Point::<f64, 3>::from([t.cos(), t.sin(), 0.3])
    };
    let v = vec![
        Point::from([0.0, 0.0, -1.0]),
        Point::from([0.0, 0.0, 1.0]),
        apex(0.0),
        apex(90.0),
        apex(180.0),
        apex(270.0),
    ];
    let f = vec![[0, 1, 2], [0, 1, 4], [0, 1, 3], [0, 1, 5]];
    let s = ControlShape::new(v.clone(), f.clone()).unwrap();
    let mut around: Vec<[usize; 2]> = s
        .pairs()
        .iter()
        .filter(|p| p.ridge().len() == 2 && p.ridge().contains(&0) && p.ridge().contains(&1))
        .map(|p| {
            let mut q = p.facets;
            q.sort();
            q
        })
        .collect();
    around.sort();
    // Neighbours: 0-90 (facets 0, 2), 90-180 (2, 1), 180-270 (1, 3), 270-0 (3, 0).
    assert_eq!(around, vec![[0, 2], [0, 3], [1, 2], [1, 3]]);
    let all = ControlShape::with_rule(v, f, PairingRule::EveryPairOnce).unwrap();
    let spine = all
        .pairs()
        .iter()
        .filter(|p| p.ridge().contains(&0) && p.ridge().contains(&1))
        .count();
    assert_eq!(spine, 6);
}

/// Around a ridge with three facets both rules take the same three pairs, once each.
#[test]
fn three_facets_give_the_same_pairs_under_both_rules() {
    let (v, f) = nonmanifold_sheet();
    let spine = |s: &ControlShape<f64, 3>| {
        let mut p: Vec<([usize; 2], u32)> = s
            .pairs()
            .iter()
            .filter(|p| p.ridge().contains(&0) && p.ridge().contains(&1))
            .map(|p| {
                let mut q = p.facets;
                q.sort();
                (q, p.multiplicity)
            })
            .collect();
        p.sort();
        p
    };
    let a = ControlShape::new(v.clone(), f.clone()).unwrap();
    let b = ControlShape::with_rule(v, f, PairingRule::EveryPairOnce).unwrap();
    assert_eq!(spine(&a), vec![([0, 1], 1), ([0, 2], 1), ([1, 2], 1)]);
    assert_eq!(spine(&a), spine(&b));
}
