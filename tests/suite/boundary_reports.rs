//! `weights` on the boundary reports where the point is: the facet it is on, or for a vertex a
//! facet that has that vertex, for every construction (the homogeneous weights are infinite
//! there).

use gbc::{
    shapes, BarycentricCoordinates, ControlShape, EvalError, FloaterHormannKos, MeanValue2d,
    MeanValue3d, Point, Workspace, YanSchaefer,
};

/// The facet `weights` reports at `x`, which must be on the boundary.
fn reported<const N: usize>(c: &dyn BarycentricCoordinates<f64, N>, x: [f64; N]) -> usize {
    let mut w = vec![0.0; c.vertex_count()];
    match c.weights(&Point::from(x), &mut Workspace::new(), &mut w) {
        Err(EvalError::OnBoundary { facet }) => facet,
        other => panic!("expected OnBoundary at {x:?}, got {other:?}"),
    }
}

#[test]
fn mean_value_3d_at_a_vertex_names_a_triangle_that_has_it() {
    let (v, f) = shapes::icosphere::<f64>(0);
    let mesh = MeanValue3d::new(v.clone(), f.clone()).unwrap();
    for (i, p) in v.iter().enumerate() {
        let facet = reported(&mesh, [p[0], p[1], p[2]]);
        assert!(
            f[facet].contains(&i),
            "vertex {i} reported on triangle {facet}"
        );
    }
    // On a triangle: that triangle.
    let t = f[7];
    let centre = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
    assert_eq!(reported(&mesh, [centre[0], centre[1], centre[2]]), 7);
}

#[test]
fn polygons_on_the_closing_edge_name_it() {
    // Edge i runs from vertex i to i + 1: the closing edge (3, 0) is edge 3.
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let fhk: Vec<Box<dyn BarycentricCoordinates<f64, 2>>> = vec![
        Box::new(FloaterHormannKos::wachspress(square).unwrap()),
        Box::new(FloaterHormannKos::mean_value(square).unwrap()),
        Box::new(FloaterHormannKos::discrete_harmonic(square).unwrap()),
        Box::new(MeanValue2d::new(square).unwrap()),
        Box::new(YanSchaefer::standard(ControlShape::polygon(square).unwrap()).unwrap()),
    ];
    for c in &fhk {
        assert_eq!(reported(c.as_ref(), [0.0, 0.5]), 3);
        assert_eq!(reported(c.as_ref(), [0.5, 0.0]), 0);
        assert_eq!(reported(c.as_ref(), [1.0, 0.25]), 1);
        // At vertex k: an edge that has it.
        for (k, p) in square.iter().enumerate() {
            let e = reported(c.as_ref(), *p);
            assert!(
                e == k || (e + 1) % 4 == k,
                "vertex {k} reported on edge {e}"
            );
        }
    }
}
