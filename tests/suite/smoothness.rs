//! Smoothness, measured by symmetric second differences along a line through a point:
//! |lambda(X0 + t n) + lambda(X0 - t n) - 2 lambda(X0)| is O(t^2) where lambda is smooth and
//! of order t at a kink. In 2D (integer beta, c = 1) the coordinates are smooth across edges
//! and on the lines through the edges; in 3D they have a kink on the lines through the mesh's
//! edges, where the distance to an edge's line (part of d) is not differentiable.

use super::common::*;
use gbc::{ControlShape, Point, Weighting, YanSchaefer};

/// The second differences divided by t, for t = 1e-2 .. 1e-5.
fn second<const N: usize>(
    c: &YanSchaefer<f64, N>,
    x0: Point<f64, N>,
    n: Point<f64, N>,
) -> Vec<f64> {
    let n = n.normalize();
    [1e-2, 1e-3, 1e-4, 1e-5]
        .iter()
        .map(|t| {
            let (a, b, m) = (eval(c, x0 + n * *t), eval(c, x0 - n * *t), eval(c, x0));
            a.iter()
                .zip(&b)
                .zip(&m)
                .map(|((p, q), r)| (p + q - 2.0 * r).abs())
                .fold(0.0, f64::max)
                / t
        })
        .collect()
}

fn smooth(name: &str, s: &[f64]) {
    eprintln!("{name}: {s:?}");
    // O(t^2): divided by t it falls tenfold per step.
    assert!(s[3] < 2e-4 && s[3] < 0.2 * s[1], "{name}: {s:?}");
}

#[test]
fn smooth_across_edges_and_on_edge_lines_in_2d() {
    let square = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
    let star = ControlShape::polygon(star_polygon(7)).unwrap();
    for beta in [1.0, 2.0] {
        let c = YanSchaefer::new(square.clone(), beta, Weighting::Unit).unwrap();
        let up = Point::from([0.0, 1.0]);
        smooth("across an edge", &second(&c, Point::from([0.3, 0.0]), up));
        smooth(
            "on an edge's line",
            &second(&c, Point::from([1.5, 0.0]), up),
        );
        smooth(
            "generic point",
            &second(&c, Point::from([0.3, 0.6]), Point::from([0.6, 0.8])),
        );
        let s = YanSchaefer::new(star.clone(), beta, Weighting::Unit).unwrap();
        let v = star.vertices()[2];
        smooth(
            "star, through a vertex",
            &second(&s, v, Point::from([0.3, 0.7])),
        );
    }
}

#[test]
fn kink_on_the_lines_through_mesh_edges_in_3d() {
    let (v, f) = octahedron();
    let c = YanSchaefer::standard(ControlShape::new(v.clone(), f).unwrap()).unwrap();
    // On the line through the edge from +x (vertex 0) to +y (vertex 2), beyond +y.
    let x0 = v[2] + (v[2] - v[0]) * 0.5;
    let along = (v[2] - v[0]).normalize();
    let z = Point::from([0.0, 0.0, 1.0]);
    let across = z - along * along.dot(&z);
    let s = second(&c, x0, across);
    eprintln!("on an edge's line: {s:?}");
    // Of order t: divided by t it tends to a nonzero constant.
    assert!(s[3] > 0.1 && (s[3] / s[2] - 1.0).abs() < 0.01, "{s:?}");
    smooth(
        "3D generic point",
        &second(
            &c,
            Point::from([0.2, 0.1, 1.3]),
            Point::from([0.0, 0.6, 0.8]),
        ),
    );
}
