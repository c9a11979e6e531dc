//! Interpolation on facets and at vertices, and no NaN or infinity anywhere: very near, on the
//! extension of a facet, very far, large beta, f32.

use super::common::*;
use gbc::{BarycentricCoordinates, ControlShape, Point, Weighting, Workspace, YanSchaefer};

fn shapes_2d() -> Vec<ControlShape<f64, 2>> {
    let (v, e, w) = skeleton();
    let (gv, ge) = graph();
    vec![
        ControlShape::polygon(star_polygon(12)).unwrap(),
        ControlShape::closed_walk(v.clone(), &w).unwrap(),
        ControlShape::new(v, e).unwrap(),
        ControlShape::new(gv, ge).unwrap(),
        ControlShape::polyline([[0.0, 0.0], [1.0, 0.2], [1.5, 1.0], [0.7, 1.6]]).unwrap(),
    ]
}

fn shapes_3d() -> Vec<ControlShape<f64, 3>> {
    let mut out = Vec::new();
    for (v, f) in [
        dented_cube(),
        nonmanifold_sheet(),
        open_sheet(),
        octahedron(),
    ] {
        out.push(ControlShape::new(v, f).unwrap());
    }
    out
}

/// On every facet (at its barycentric points) the coordinates are that facet's barycentric
/// coordinates; at every vertex, the unit coordinate.
fn interpolates<const N: usize>(shape: &ControlShape<f64, N>, beta: f64) {
    let coords = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap();
    let v = shape.vertices();
    let mut ws = Workspace::new();
    let mut l = vec![0.0; v.len()];
    for (i, p) in v.iter().enumerate() {
        if !shape.facets().iter().any(|f| f.contains(&i)) {
            continue;
        }
        coords.evaluate(p, &mut ws, &mut l).unwrap();
        for (j, &lj) in l.iter().enumerate() {
            assert_eq!(lj, if i == j { 1.0 } else { 0.0 }, "vertex {i}");
        }
    }
    let mut rng = Rng(5);
    for f in shape.facets() {
        for _ in 0..5 {
            let mut w: Vec<f64> = (0..N).map(|_| rng.uniform(0.0, 1.0)).collect();
            let s: f64 = w.iter().sum();
            w.iter_mut().for_each(|x| *x /= s);
            let x: Point<f64, N> = f.iter().zip(&w).map(|(&i, &wi)| v[i] * wi).sum();
            coords.evaluate(&x, &mut ws, &mut l).unwrap();
            for (j, &lj) in l.iter().enumerate() {
                let expect = f.iter().position(|&k| k == j).map_or(0.0, |k| w[k]);
                assert!((lj - expect).abs() < 1e-14, "facet {f:?}: {lj} vs {expect}");
            }
        }
    }
}

#[test]
fn interpolation_2d_3d_4d() {
    for s in shapes_2d() {
        interpolates(&s, 1.0);
        interpolates(&s, 2.5);
    }
    for s in shapes_3d() {
        interpolates(&s, 1.0);
        interpolates(&s, 2.0);
    }
    let (v, f) = cross_polytope::<4>();
    interpolates(&ControlShape::new(v, f).unwrap(), 1.0);
    let (v, f) = simplex_boundary::<5>();
    interpolates(&ControlShape::new(v, f).unwrap(), 1.0);
}

/// Approaching a facet along its normal, the error of interpolation shrinks (like h).
#[test]
fn error_shrinks_towards_facet() {
    let shape = ControlShape::polygon(star_polygon(8)).unwrap();
    let coords = YanSchaefer::standard(shape.clone()).unwrap();
    let v = shape.vertices();
    let (a, b) = (v[2], v[3]);
    let mid = a * 0.3 + b * 0.7;
    let e = b - a;
    let n = Point::<f64, 2>::from([-e[1], e[0]]).normalize();
    let mut last = f64::INFINITY;
    for k in 1..12 {
        let h = 10f64.powi(-k);
        let l = eval(&coords, mid + n * h);
        let mut expect = vec![0.0; v.len()];
        expect[2] = 0.3;
        expect[3] = 0.7;
        let err = max_diff(&l, &expect);
        assert!(err < last, "h = {h}: {err} >= {last}");
        assert!(err < 50.0 * h, "h = {h}: error {err}");
        last = err;
    }
}

/// Finite, partition of unity and linear precision at extreme points, for f64 and several beta.
#[test]
fn no_nan_at_extremes() {
    let extremes = |p: Point<f64, 2>, q: Point<f64, 2>| -> Vec<Point<f64, 2>> {
        let e = q - p;
        let n = Point::<f64, 2>::from([-e[1], e[0]]).normalize();
        let mut out = vec![];
        for t in [1e-300, 1e-200, 1e-150, 1e-100, 1e-30, 1e-16] {
            out.push(p + n * t); // near a vertex
            out.push(p * 0.5 + q * 0.5 + n * t); // near a facet
            out.push(p - e * t); // on the extension of a facet, just past the vertex
        }
        out.push(p + e * 3.0); // on the extension, farther
        for r in [1e3, 1e10, 1e50, 1e100, 1e150] {
            out.push(n * r);
            out.push(e * -r);
        }
        out
    };
    for shape in shapes_2d() {
        let (a, b) = {
            let f = shape.facets()[0];
            (shape.vertices()[f[0]], shape.vertices()[f[1]])
        };
        for beta in [1.0, 1.5, 2.0, 3.0, 8.0] {
            for w in [
                Weighting::Unit,
                Weighting::ridge_distance(1.0),
                Weighting::ridge_distance(-2.0),
            ] {
                let c = YanSchaefer::new(shape.clone(), beta, w).unwrap();
                for x in extremes(a, b) {
                    let err = property_error(&c, shape.vertices(), &x);
                    assert!(err < 1e-12, "beta {beta}, x {x:?}: {err}");
                }
            }
        }
    }
}

#[test]
fn no_nan_at_extremes_3d_and_5d() {
    for shape in shapes_3d() {
        let f = shape.facets()[0];
        let v = shape.vertices();
        let n = (v[f[1]] - v[f[0]]).cross(&(v[f[2]] - v[f[0]])).normalize();
        let c = (v[f[0]] + v[f[1]] + v[f[2]]) / 3.0;
        let e = v[f[1]] - v[f[0]];
        for beta in [1.0, 2.0, 8.0] {
            let y = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap();
            for t in [1e-300, 1e-100, 1e-20, 1e-8] {
                for x in [
                    c + n * t,
                    v[f[0]] + n * t,
                    v[f[0]] - e * t,
                    (v[f[0]] + v[f[1]]) * 0.5 + n * t,
                ] {
                    assert!(property_error(&y, v, &x) < 1e-12, "{x:?}");
                }
            }
            for r in [1e5, 1e50, 1e150] {
                assert!(property_error(&y, v, &(n * r)) < 1e-12);
            }
        }
    }
    let (v, f) = cross_polytope::<5>();
    let shape = ControlShape::new(v.clone(), f).unwrap();
    let y = YanSchaefer::new(shape, 8.0, Weighting::Unit).unwrap();
    for t in [1e-300, 1e-50, 1e-10] {
        let x = (v[0] + v[2] + v[4] + v[6] + v[8]) / 5.0 + Point::<f64, 5>::from_element(t);
        assert!(property_error(&y, &v, &x) < 1e-12);
        assert!(property_error(&y, &v, &(v[0] * (1.0 + t))) < 1e-12);
    }
    assert!(property_error(&y, &v, &Point::<f64, 5>::from_element(1e150)) < 1e-12);
}

/// The same cases in f32: finite, and exact at vertices and on facets.
#[test]
fn f32_extremes_and_interpolation() {
    let v = to_f32(&star_polygon(10));
    let shape = ControlShape::<f32, 2>::polygon(v.clone()).unwrap();
    for beta in [1.0f32, 2.0, 8.0] {
        let c = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap();
        let mut ws = Workspace::new();
        let mut l = vec![0.0f32; v.len()];
        c.evaluate(&v[3], &mut ws, &mut l).unwrap();
        assert_eq!(l[3], 1.0);
        let mid = v[3] * 0.25 + v[4] * 0.75;
        c.evaluate(&mid, &mut ws, &mut l).unwrap();
        assert!((l[3] - 0.25).abs() < 1e-6 && (l[4] - 0.75).abs() < 1e-6);
        let e = v[4] - v[3];
        let n = Point::<f32, 2>::from([-e[1], e[0]]).normalize();
        for t in [1e-38f32, 1e-30, 1e-20, 1e-10, 1e-4] {
            for x in [v[3] + n * t, mid + n * t, v[3] - e * t] {
                assert!(property_error(&c, &v, &x) < 1e-5, "{x:?}");
            }
        }
        for r in [1e3f32, 1e8, 1e15] {
            assert!(property_error(&c, &v, &(n * r)) < 1e-5, "{r}");
        }
    }
}

/// The 2D fast path and the generic N-dimensional evaluation agree.
#[test]
fn planar_fast_path_matches_generic() {
    let (v, e) = graph();
    let (sv, _, walk) = skeleton();
    let shapes = [
        ControlShape::polygon(star_polygon(16)).unwrap(),
        ControlShape::new(v, e).unwrap(),
        ControlShape::closed_walk(sv, &walk).unwrap(),
    ];
    let mut rng = Rng(314);
    for shape in shapes {
        for (beta, w) in [
            (1.0, Weighting::Unit),
            (2.0, Weighting::Unit),
            (1.0, Weighting::ridge_distance(1.0)),
            (2.0, Weighting::ridge_distance(2.0)),
        ] {
            let c = YanSchaefer::new(shape.clone(), beta, w).unwrap();
            let mut ws = Workspace::new();
            let mut a = vec![0.0; c.vertex_count()];
            let mut b = vec![0.0; c.vertex_count()];
            for _ in 0..500 {
                let x = rng.point::<2>(2.0);
                c.evaluate(&x, &mut ws, &mut a).unwrap();
                c.evaluate_generic(&x, &mut ws, &mut b).unwrap();
                let s = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                assert!(max_diff(&a, &b) < 1e-14 * s, "{x:?}");
            }
            // On the shape and at its vertices as well.
            for f in shape.facets() {
                let x = shape.vertices()[f[0]] * 0.6 + shape.vertices()[f[1]] * 0.4;
                c.evaluate(&x, &mut ws, &mut a).unwrap();
                c.evaluate_generic(&x, &mut ws, &mut b).unwrap();
                assert!(max_diff(&a, &b) < 1e-15);
            }
        }
    }
}
