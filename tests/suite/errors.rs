//! Every bad input gives a typed error naming what is at fault, never a panic.

use super::common::*;
use gbc::{
    BarycentricCoordinates, ControlShape, EvalError, Point, ShapeError, Weighting, Workspace,
    YanSchaefer,
};

fn square() -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
}

#[test]
fn non_finite_vertex() {
    let mut v = square();
    v[2][1] = f64::NAN;
    assert_eq!(
        ControlShape::polygon(v.clone()).unwrap_err(),
        ShapeError::NonFiniteVertex { vertex: 2 }
    );
    v[2][1] = f64::INFINITY;
    assert_eq!(
        ControlShape::new(v, vec![[0, 1], [1, 2]]).unwrap_err(),
        ShapeError::NonFiniteVertex { vertex: 2 }
    );
}

#[test]
fn index_out_of_range() {
    let e = ControlShape::new(square(), vec![[0, 1], [1, 7]]).unwrap_err();
    assert_eq!(
        e,
        ShapeError::VertexOutOfRange {
            facet: 1,
            index: 7,
            vertex_count: 4
        }
    );
    assert!(e.to_string().contains("facet 1"));
    let e = ControlShape::closed_walk(square(), &[0, 1, 9]).unwrap_err();
    assert!(matches!(e, ShapeError::VertexOutOfRange { index: 9, .. }));
}

#[test]
fn repeated_vertex_and_zero_volume() {
    let e = ControlShape::new(square(), vec![[0, 1], [2, 2]]).unwrap_err();
    assert_eq!(
        e,
        ShapeError::RepeatedVertex {
            facet: 1,
            vertex: 2
        }
    );
    // Two vertices at the same place: a zero-length segment.
    let mut v = square();
    v.push([1.0, 0.0]);
    let e = ControlShape::new(v, vec![[0, 1], [1, 4]]).unwrap_err();
    assert_eq!(e, ShapeError::DegenerateFacet { facet: 1 });
    // A triangle whose vertices are collinear.
    let v = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let e = ControlShape::new(v, vec![[0, 1, 3], [0, 1, 2]]).unwrap_err();
    assert_eq!(e, ShapeError::DegenerateFacet { facet: 1 });
    // A walk that repeats a vertex consecutively.
    let e = ControlShape::closed_walk(square(), &[0, 1, 1, 2]).unwrap_err();
    assert_eq!(e, ShapeError::InvalidWalk { position: 1 });
}

#[test]
fn coincident_facets() {
    // Two triangles on the same edge with apexes in the same direction from it.
    let v = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 1.0, 0.0],
        [0.5, 2.0, 0.0],
        [0.5, 0.0, 1.0],
    ];
    let e = ControlShape::new(v, vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]]).unwrap_err();
    assert_eq!(
        e,
        ShapeError::CoincidentFacets {
            first: 0,
            second: 1
        }
    );
    // The same segment listed twice.
    let e = ControlShape::new(square(), vec![[0, 1], [1, 2], [2, 1]]).unwrap_err();
    assert!(matches!(e, ShapeError::CoincidentFacets { .. }), "{e:?}");
}

#[test]
fn segment_soup() {
    let v = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [1.0, 1.0],
        [3.0, 3.0],
        [4.0, 3.0],
    ];
    let e = ControlShape::new(v, vec![[0, 1], [0, 2], [4, 5]]).unwrap_err();
    assert_eq!(e, ShapeError::IsolatedFacet { facet: 2 });
}

#[test]
fn explicit_pairs() {
    let edges = vec![[0, 1], [1, 2], [2, 3], [3, 0]];
    let e = ControlShape::with_pairs(square(), edges.clone(), &[[0, 2]]).unwrap_err();
    assert_eq!(
        e,
        ShapeError::NotAdjacent {
            pair: 0,
            first: 0,
            second: 2
        }
    );
    let e = ControlShape::with_pairs(square(), edges.clone(), &[[0, 1], [1, 5]]).unwrap_err();
    assert_eq!(e, ShapeError::FacetOutOfRange { pair: 1, facet: 5 });
    let e = ControlShape::with_pairs(square(), edges, &[[1, 1]]).unwrap_err();
    assert!(matches!(e, ShapeError::NotAdjacent { pair: 0, .. }));
}

#[test]
fn not_spanning() {
    // Every vertex on one line: every pair is flat.
    let v: Vec<[f64; 2]> = (0..5).map(|i| [i as f64, 2.0 * i as f64]).collect();
    let shape = ControlShape::polyline(v).unwrap();
    assert_eq!(
        YanSchaefer::standard(shape).unwrap_err(),
        ShapeError::NotSpanning
    );
    // A planar triangle mesh in 3D.
    let v = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let shape = ControlShape::new(v, vec![[0, 1, 2], [1, 3, 2]]).unwrap();
    assert_eq!(
        YanSchaefer::standard(shape).unwrap_err(),
        ShapeError::NotSpanning
    );
}

#[test]
fn bad_parameters() {
    let shape = ControlShape::polygon(square()).unwrap();
    for beta in [0.5, 0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap_err();
        assert_eq!(e, ShapeError::InvalidBeta);
    }
    let e = YanSchaefer::new(shape.clone(), 1.0, Weighting::ridge_distance(f64::NAN)).unwrap_err();
    assert_eq!(e, ShapeError::InvalidParameter { name: "alpha" });
    assert_eq!(
        ControlShape::<f64, 2>::new(Vec::<[f64; 2]>::new(), vec![]).unwrap_err(),
        ShapeError::NoFacets
    );
    let e = ControlShape::<f64, 1>::new([[0.0], [1.0]], vec![[0], [1]]).unwrap_err();
    assert_eq!(e, ShapeError::UnsupportedDimension { dimension: 1 });
}

#[test]
fn bad_queries() {
    let c = YanSchaefer::standard(ControlShape::polygon(square()).unwrap()).unwrap();
    let mut ws = Workspace::new();
    let mut l = vec![0.0; 4];
    let e = c
        .evaluate(&Point::from([0.5, f64::NAN]), &mut ws, &mut l)
        .unwrap_err();
    assert_eq!(e, EvalError::NonFinitePoint { axis: 1 });
    let e = c
        .evaluate(&Point::from([f64::NEG_INFINITY, 0.5]), &mut ws, &mut l)
        .unwrap_err();
    assert_eq!(e, EvalError::NonFinitePoint { axis: 0 });
    let mut short = vec![0.0; 3];
    let e = c
        .evaluate(&Point::from([0.5, 0.5]), &mut ws, &mut short)
        .unwrap_err();
    assert_eq!(
        e,
        EvalError::BufferLength {
            expected: 4,
            found: 3
        }
    );
    // Homogeneous weights are infinite on the boundary.
    let e = c
        .weights(&Point::from([0.5, 0.0]), &mut ws, &mut l)
        .unwrap_err();
    assert!(matches!(e, EvalError::OnBoundary { .. }));
    // A user weight function that misbehaves.
    let bad = YanSchaefer::new(
        ControlShape::polygon(square()).unwrap(),
        1.0,
        Weighting::custom(|pair, _x| if pair == 2 { -1.0 } else { 1.0 }),
    )
    .unwrap();
    let e = bad
        .evaluate(&Point::from([0.3, 0.6]), &mut ws, &mut l)
        .unwrap_err();
    assert_eq!(e, EvalError::InvalidWeight { pair: 2 });
}

#[test]
fn custom_weight_matches_built_in() {
    // c given as a closure equals the built-in ridge-distance weight.
    let v = perturb(&star_polygon(8), &mut Rng(12), 0.05);
    let shape = ControlShape::polygon(v.clone()).unwrap();
    let pairs = shape.pairs().to_vec();
    let verts = v.clone();
    let custom = YanSchaefer::new(
        shape.clone(),
        1.0,
        Weighting::custom(move |p, x| (x - verts[pairs[p].ridge()[0]]).norm()),
    )
    .unwrap();
    let built = YanSchaefer::new(shape, 1.0, Weighting::ridge_distance(1.0)).unwrap();
    let mut rng = Rng(13);
    for _ in 0..100 {
        let x = rng.point::<2>(2.0);
        assert!(max_diff(&eval(&custom, x), &eval(&built, x)) < 1e-13);
    }
}
