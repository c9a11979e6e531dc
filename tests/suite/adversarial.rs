//! Issue 11: the adversarial sweep (`sweep`) sized for CI, one test per group of
//! constructions, and the failing cases the issue reports, one test each.
//!
//! The sweep's tests assert that not one query fails. `examples/adversarial.rs` runs the same
//! sweep for any number of queries.

use super::common::*;
use super::sweep::{robust_norm, run, Class, Kind, Plan};
use gbc::{
    BarycentricCoordinates, ControlShape, MeanValue2d, MeanValue3d, Point, Weighting, Workspace,
    YanSchaefer,
};

/// Runs the sweep over `kinds` (f64 and f32) and fails with the table and the first failures.
fn sweep(kinds: &[Kind], classes: &[Class], queries: u64) {
    let mut plan = Plan::new(kinds, queries);
    plan.classes = classes.to_vec();
    let report = run(&plan, &|_| {});
    eprintln!("{}", report.table());
    assert_eq!(
        report.failed(),
        0,
        "\n{}\n{}",
        report.table(),
        report.failure_lines()
    );
}

#[test]
fn sweep_family_2d() {
    sweep(
        &[
            Kind::ConvexPolygon,
            Kind::StarPolygon,
            Kind::Polyline,
            Kind::Tree,
            Kind::Walk,
            Kind::Graph,
        ],
        &Class::ALL,
        240_000,
    );
}

#[test]
fn sweep_family_meshes_3d() {
    sweep(&[Kind::ClosedMesh, Kind::OpenMesh], &Class::ALL, 120_000);
}

#[test]
fn sweep_family_4d_5d() {
    sweep(&[Kind::CrossPolytope4, Kind::Simplex5], &Class::ALL, 80_000);
}

/// Every class on the fin sheets (issue 11, items 1 and 2: `OutOfRange` at the centres of
/// spines, inexact values next to vertices).
#[test]
fn sweep_family_fins() {
    sweep(&[Kind::Fins], &Class::ALL, 100_000);
}

#[test]
fn sweep_mean_value_2d() {
    sweep(&[Kind::MeanValue2d], &Class::ALL, 100_000);
}

#[test]
fn sweep_mean_value_3d() {
    sweep(&[Kind::MeanValue3d], &Class::ALL, 40_000);
}

/// Floater–Hormann–Kós on the boundary and next to it (away from vertices).
#[test]
fn sweep_floater_hormann_kos_at_the_boundary() {
    sweep(
        &[Kind::Wachspress, Kind::FhkMeanValue, Kind::DiscreteHarmonic],
        &[
            Class::Vertex,
            Class::OnFacet,
            Class::NearFacet,
            Class::Extension,
            Class::Ridge,
            Class::NearRidge,
        ],
        60_000,
    );
}

/// Every class for Floater–Hormann–Kós: far away its weights cancel (linear precision is lost
/// from about 1e3 times the size on) and `A_{i-1} A_i` overflows (`Undefined` from about 1e77),
/// next to a vertex the same product underflows (`Undefined` inside the polygon), and in f32
/// the convexity test of the constructor rejects some convex polygons: see the report of the
/// reliability branch; src/classic/fhk.rs is not part of it.
#[test]
#[ignore = "issue 11: Floater-Hormann-Kos far field, underflow next to vertices, f32 convexity test (src/classic/fhk.rs)"]
fn sweep_floater_hormann_kos() {
    sweep(
        &[Kind::Wachspress, Kind::FhkMeanValue, Kind::DiscreteHarmonic],
        &Class::ALL,
        60_000,
    );
}

/// Item 1: the rounded midpoint of the spine of three fins (no other ridge has pairs), with
/// `c = |X - ridge centre|^alpha`: every pair's `c` is computed as 0 there, and the family
/// returned `OutOfRange`. The point is within rounding of the spine, so the coordinates are the
/// spine's, (1/2, 1/2).
#[test]
fn family_at_the_centre_of_a_spine() {
    for scale in [1.5e-45, 1.0, 1e92] {
        let v: Vec<Point<f64, 3>> = [
            [0.0, 0.0, -1.0],
            [0.1, 0.05, 1.0],
            [1.0, 0.0, 0.0],
            [-0.5, 0.86, 0.1],
            [-0.5, -0.86, -0.1],
        ]
        .iter()
        .map(|p| Point::from(*p) * scale)
        .collect();
        let shape = ControlShape::new(v.clone(), vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]]).unwrap();
        let x = (v[0] + v[1]) * 0.5;
        for alpha in [1.0, 2.0] {
            for beta in [1.0, 1.5, 2.0, 3.0, 8.0] {
                let c = YanSchaefer::new(shape.clone(), beta, Weighting::ridge_distance(alpha))
                    .unwrap();
                let l = c.coordinates(&x).unwrap_or_else(|e| {
                    panic!("scale {scale:e}, alpha {alpha}, beta {beta}: {e:?}")
                });
                let err = max_diff(&l, &[0.5, 0.5, 0.0, 0.0, 0.0]);
                assert!(
                    err <= 1e-13,
                    "scale {scale:e}, alpha {alpha}, beta {beta}: {l:?}"
                );
            }
        }
    }
}

/// Item 2: points 1e-60 times the size from a vertex of a fin sheet (representable since that
/// vertex has zero coordinates) are indistinguishable from the vertex: the coordinates must be
/// its unit coordinate to rounding. The family returned values off by up to 1.4 (at size 1)
/// or by 1e-16 on every vertex.
#[test]
fn family_next_to_a_vertex_of_a_fin_sheet() {
    let unit: [[f64; 3]; 5] = [
        [0.0, 0.0, -1.0],
        [0.1, 0.05, 1.0],
        [1.0, 0.0, 0.0],
        [-0.5, 0.86, 0.1],
        [-0.5, -0.86, -0.1],
    ];
    for scale in [1.5e-45, 1.0, 1e92] {
        let v: Vec<Point<f64, 3>> = unit.iter().map(|p| Point::from(*p) * scale).collect();
        let shape = ControlShape::new(v.clone(), vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]]).unwrap();
        for (beta, weighting) in [
            (1.0, Weighting::Unit),
            (2.0, Weighting::ridge_distance(1.0)),
            (3.0, Weighting::ridge_distance(2.0)),
        ] {
            let c = YanSchaefer::new(shape.clone(), beta, weighting).unwrap();
            for dir in [[0.3, -0.5, 0.7], [-0.6, 0.2, 0.1], [0.0, 0.1, -0.3]] {
                let x = v[2] + Point::from(dir) * (1e-60 * scale);
                let l = c.coordinates(&x).unwrap();
                let err = max_diff(&l, &[0.0, 0.0, 1.0, 0.0, 0.0]);
                assert!(
                    err <= 4.0 * f64::EPSILON,
                    "scale {scale:e}, beta {beta}: {l:?}"
                );
            }
        }
    }
}

/// Item 3 (not reproduced on this code: a regression test): partition of unity to 1e-13 of
/// the sum of |lambda| up to 1e16 times the size away from 2D graphs (two components, a cycle,
/// branches), for every beta and weighting of the sweep.
#[test]
fn family_partition_of_unity_far_from_2d_graphs() {
    let (v, e) = graph();
    let shape = ControlShape::new(v.clone(), e).unwrap();
    let mut rng = Rng(11);
    for beta in [1.0, 1.5, 2.0, 3.0, 8.0] {
        for weighting in [
            Weighting::Unit,
            Weighting::ridge_distance(1.0),
            Weighting::ridge_distance(2.0),
        ] {
            let c = YanSchaefer::new(shape.clone(), beta, weighting).unwrap();
            for _ in 0..200 {
                let x =
                    Point::from([2.0, 0.5]) + rng.unit::<2>() * 10f64.powf(rng.uniform(1.0, 16.0));
                let l = eval(&c, x);
                let abs: f64 = l.iter().map(|v| v.abs()).sum();
                let pu = (l.iter().sum::<f64>() - 1.0).abs() / abs;
                assert!(pu <= 1e-13, "beta {beta}, x = {x:?}: {pu:e}");
            }
        }
    }
}

/// The largest deviation from linear precision, relative to `max(size, distance)` and the sum
/// of |lambda|, and from partition of unity, relative to the sum of |lambda| (as the sweep).
fn residuals<const N: usize>(v: &[Point<f64, N>], x: &Point<f64, N>, l: &[f64]) -> (f64, f64) {
    let centre = v.iter().sum::<Point<f64, N>>() / v.len() as f64;
    let size = v.iter().fold(0.0f64, |m, p| m.max((p - centre).norm()));
    let abs: f64 = l.iter().map(|w| w.abs()).sum();
    let mut y = Point::<f64, N>::zeros();
    for (p, w) in v.iter().zip(l) {
        y += (p - centre) / size * *w;
    }
    let xs = (x - centre) / size;
    let lp = robust_norm(&(y - xs)) / (robust_norm(&xs).max(1.0) * abs);
    ((l.iter().sum::<f64>() - 1.0).abs() / abs, lp)
}

/// Item 4: mean value coordinates of a simple polygon at 10 to 1e150 times its size away (and
/// 1e300 at unit size), at sizes 1e-150 to 1e150: no error, partition of unity and linear
/// precision as near the polygon, batches equal to single points. The sum of the weights
/// cancelled there (`Undefined` from about 1e16 times the size on, overflowing residuals).
#[test]
fn mean_value_2d_far_field() {
    let unit = perturb(&star_polygon(9), &mut Rng(4), 0.05);
    let mut rng = Rng(40);
    for scale in [1e-150, 1e-45, 1.0, 3.0e92, 1e150] {
        let v: Vec<Point<f64, 2>> = unit
            .iter()
            .map(|p| (p + Point::from([0.4, -0.2])) * scale)
            .collect();
        let mv = MeanValue2d::new(v.clone()).unwrap();
        let top = if scale == 1.0 { 300.0 } else { 150.0 };
        let points: Vec<Point<f64, 2>> = (0..400)
            .map(|_| rng.unit::<2>() * (scale * 10f64.powf(rng.uniform(1.0, top))))
            .collect();
        let mut ws = Workspace::new();
        let mut single = vec![0.0; points.len() * v.len()];
        for (x, row) in points.iter().zip(single.chunks_exact_mut(v.len())) {
            mv.evaluate(x, &mut ws, row)
                .unwrap_or_else(|e| panic!("scale {scale:e}, x = {x:?}: {e:?}"));
            assert!(row.iter().all(|w| w.is_finite()));
            let (pu, lp) = residuals(&v, x, row);
            assert!(
                pu <= 1e-13 && lp <= 1e-12,
                "scale {scale:e}, x = {x:?}: {pu:e} {lp:e}"
            );
        }
        let mut rows = vec![0.0; single.len()];
        mv.evaluate_rows(&points, &mut ws, &mut rows).unwrap();
        assert!(rows
            .iter()
            .zip(&single)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}

/// Found by the sweep: one unit in the last place from a vertex, on the line of an edge
/// beyond it, the cross product of the edge before it (taken from its far end) rounded to
/// zero, so the vertex's weight vanished: coordinates `[.., 0, ..]` with a residual of 0.8 of
/// the size (f64), 1.5 (f32), instead of the vertex's unit coordinate to rounding.
#[test]
fn mean_value_2d_one_unit_in_the_last_place_from_a_vertex() {
    let v: Vec<Point<f64, 2>> = [
        [-0.8980780204896647, -0.4693580460962725],
        [-0.5878217371784491, 0.013839188025327354],
        [0.1721178007440911, -0.11563016624246736],
        [-0.07131014729246044, 0.37048151903072557],
        [-0.022867204948755382, 0.9083947101517109],
        [-0.49434090884330817, 0.9083947101517109],
        [-1.1583338872792435, 1.0460750719468543],
        [-1.0633983195396612, 0.5332176229001893],
        [-1.2827958259280527, -0.027193216338086912],
    ]
    .iter()
    .map(|p| Point::from(*p))
    .collect();
    let x = Point::from([-0.02286720494875538, 0.9083947101517109]);
    let l = eval(&MeanValue2d::new(v.clone()).unwrap(), x);
    let mut e = vec![0.0; 9];
    e[4] = 1.0;
    assert!(max_diff(&l, &e) <= 1e-15, "{l:?}");
    let v32: Vec<Point<f32, 2>> = [
        [-8.322442561492505e-12, 5.5118756780991873e-11],
        [-1.1255774090557225e-10, 5.5118756780991873e-11],
        [-7.565167936540718e-11, -3.280005086980786e-11],
    ]
    .iter()
    .map(|p| Point::from([p[0] as f32, p[1] as f32]))
    .collect();
    let x32 = Point::from([
        -8.322441694130767e-12f64 as f32,
        5.5118756780991873e-11f64 as f32,
    ]);
    let l = MeanValue2d::new(v32).unwrap().coordinates(&x32).unwrap();
    assert!(
        (l[0] - 1.0).abs() <= 1e-6 && l[1].abs() <= 1e-6 && l[2].abs() <= 1e-6,
        "{l:?}"
    );
}

/// A perturbed icosphere (star-shaped, so closed and consistently oriented).
fn mesh() -> (Vec<Point<f64, 3>>, Vec<[usize; 3]>) {
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    let mut rng = Rng(5);
    (v.iter().map(|p| p * rng.uniform(0.85, 1.15)).collect(), f)
}

/// Item 5: the same coordinates at every size from 1e-150 to 1e150 (against size 1, to
/// rounding), with linear precision to 1e-12, at points around the mesh and at the rounded
/// midpoints of its edges, where the coordinates are the edge's. The midpoints of edges were
/// taken to lie outside both triangles beside them (which were then dropped): residuals of
/// 0.3 to 0.5 of the size, at every size.
#[test]
fn mean_value_3d_is_scale_invariant() {
    let (unit, f) = mesh();
    let reference = MeanValue3d::new(unit.clone(), f.clone()).unwrap();
    let mut rng = Rng(50);
    let mut points: Vec<(Point<f64, 3>, Option<[usize; 2]>)> =
        (0..60).map(|_| (rng.point::<3>(1.6), None)).collect();
    for t in f.iter().take(40) {
        points.push(((unit[t[0]] + unit[t[1]]) * 0.5, Some([t[0], t[1]])));
    }
    for scale in [1e-150, 1e-79, 1e-74, 1.0, 1e74, 1e150] {
        let v: Vec<Point<f64, 3>> = unit.iter().map(|p| p * scale).collect();
        let mv = MeanValue3d::new(v.clone(), f.clone()).unwrap();
        for (x, edge) in &points {
            let l = eval(&mv, x * scale);
            let (pu, lp) = residuals(&v, &(x * scale), &l);
            assert!(
                pu <= 1e-13 && lp <= 1e-12,
                "scale {scale:e}, x = {x:?}: {pu:e} {lp:e}"
            );
            let at_one = eval(&reference, *x);
            let spread = at_one.iter().fold(1.0f64, |m, w| m.max(w.abs()));
            assert!(
                max_diff(&l, &at_one) <= 1e-12 * spread,
                "scale {scale:e}, x = {x:?}"
            );
            if let Some([a, b]) = edge {
                let mut e = vec![0.0; l.len()];
                e[*a] = 0.5;
                e[*b] = 0.5;
                assert!(
                    max_diff(&l, &e) <= 1e-13,
                    "scale {scale:e}, edge {a}-{b}: {l:?}"
                );
            }
        }
    }
}

/// Item 5: no `Undefined` and the accuracy of the near field far away (up to 1e150 times the
/// size, and 1e300 at unit size): the weights' sum cancelled (`Undefined` at 1e200, residuals
/// of 1e-3 at 1e30).
#[test]
fn mean_value_3d_far_field() {
    let (unit, f) = mesh();
    let mut rng = Rng(51);
    for scale in [1e-150, 1.0, 1e150] {
        let v: Vec<Point<f64, 3>> = unit.iter().map(|p| p * scale).collect();
        let mv = MeanValue3d::new(v.clone(), f.clone()).unwrap();
        let top = if scale == 1.0 { 300.0 } else { 150.0 };
        for _ in 0..100 {
            let x = rng.unit::<3>() * (scale * 10f64.powf(rng.uniform(1.0, top)));
            let l = mv
                .coordinates(&x)
                .unwrap_or_else(|e| panic!("scale {scale:e}, x = {x:?}: {e:?}"));
            let (pu, lp) = residuals(&v, &x, &l);
            assert!(
                pu <= 1e-13 && lp <= 1e-12,
                "scale {scale:e}, x = {x:?}: {pu:e} {lp:e}"
            );
        }
    }
}

/// `t_k = h ∫_T b_k / |P - X|^4 dA` for one triangle, by the 7-point degree-5 rule on each of
/// its `4^levels` subtriangles: an independent reference for the triangle's contribution to
/// the mean value weights, accurate where every subtriangle is far from `X` compared with its
/// size.
fn triangle_reference(p: [Point<f64, 3>; 3], x: Point<f64, 3>, levels: u32) -> [f64; 3] {
    let r = 15f64.sqrt();
    let (a1, b1, a2, b2) = (
        (6.0 - r) / 21.0,
        (9.0 + 2.0 * r) / 21.0,
        (6.0 + r) / 21.0,
        (9.0 - 2.0 * r) / 21.0,
    );
    let (w1, w2) = ((155.0 - r) / 1200.0, (155.0 + r) / 1200.0);
    let rule = [
        ([1.0 / 3.0; 3], 9.0 / 40.0),
        ([b1, a1, a1], w1),
        ([a1, b1, a1], w1),
        ([a1, a1, b1], w1),
        ([b2, a2, a2], w2),
        ([a2, b2, a2], w2),
        ([a2, a2, b2], w2),
    ];
    let mut pieces = vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]];
    for _ in 0..levels {
        pieces = pieces
            .iter()
            .flat_map(|t| {
                let mid = |i: usize, j: usize| -> [f64; 3] {
                    std::array::from_fn(|k| 0.5 * (t[i][k] + t[j][k]))
                };
                let (m01, m12, m20) = (mid(0, 1), mid(1, 2), mid(2, 0));
                [
                    [t[0], m01, m20],
                    [m01, t[1], m12],
                    [m20, m12, t[2]],
                    [m01, m12, m20],
                ]
            })
            .collect();
    }
    let normal = (p[1] - p[0]).cross(&(p[2] - p[0]));
    let h_area = 0.5 * normal.dot(&(p[0] - x)); // h times the area
    let mut out = [0.0; 3];
    for t in &pieces {
        for (b, w) in &rule {
            let bb: [f64; 3] =
                std::array::from_fn(|k| b[0] * t[0][k] + b[1] * t[1][k] + b[2] * t[2][k]);
            let q = p[0] * bb[0] + p[1] * bb[1] + p[2] * bb[2] - x;
            let f = w / (q.norm_squared().powi(2) * pieces.len() as f64);
            for k in 0..3 {
                out[k] += f * bb[k];
            }
        }
    }
    out.map(|o| o * h_area)
}

/// Item 5 ("as accurate everywhere"): next to the plane of a triangle, outside it, the usual
/// formula loses digits like the inverse square of the height (coordinates off by 6e-5 at a
/// height of 1e-12); against an independent quadrature of the defining integral the
/// coordinates are within 1e-13 there and around the mesh.
#[test]
fn mean_value_3d_next_to_the_plane_of_a_triangle() {
    let (v, f) = gbc::shapes::icosphere::<f64>(0);
    let mv = MeanValue3d::new(v.clone(), f.clone()).unwrap();
    let t = f[0];
    let normal = (v[t[1]] - v[t[0]]).cross(&(v[t[2]] - v[t[0]])).normalize();
    let outside = v[t[0]] * 1.3 + v[t[1]] * 0.5 - v[t[2]] * 0.8;
    let mut points: Vec<Point<f64, 3>> = [1e-1, 1e-4, 1e-8, 1e-12, -1e-6, -1e-12]
        .iter()
        .map(|h| outside + normal * *h)
        .collect();
    points.push(Point::from([0.1, 0.2, 0.3]));
    points.push(Point::from([1.5, 0.2, -0.3]));
    for x in points {
        let mut w = vec![0.0; v.len()];
        for tri in &f {
            let q = triangle_reference([v[tri[0]], v[tri[1]], v[tri[2]]], x, 8);
            for k in 0..3 {
                w[tri[k]] += q[k];
            }
        }
        let total: f64 = w.iter().sum();
        let exact: Vec<f64> = w.iter().map(|w| w / total).collect();
        let l = eval(&mv, x);
        assert!(max_diff(&l, &exact) <= 1e-13, "x = {x:?}: {l:?}\n{exact:?}");
    }
}

/// Checks what the family promises at `x`: finite coordinates with partition of unity and
/// linear precision, or `OutOfRange`.
fn finite_or_out_of_range<const N: usize>(c: &YanSchaefer<f64, N>, x: &Point<f64, N>) -> Vec<f64> {
    let v = c.shape().vertices();
    match c.coordinates(x) {
        Ok(l) => {
            assert!(l.iter().all(|w| w.is_finite()), "x = {x:?}: {l:?}");
            let (pu, lp) = residuals(v, x, &l);
            assert!(
                pu <= 1e-13 && lp <= 1e-12,
                "x = {x:?}: {pu:e} {lp:e}, {l:?}"
            );
            l
        }
        Err(e) => {
            assert_eq!(e, gbc::EvalError::OutOfRange, "x = {x:?}");
            Vec::new()
        }
    }
}

/// Found by fuzzing: beyond 1e150 times the size the 2D fast path (`Ring`, the `polygon`
/// constructor) returned wrong finite values (4e200 away: `[-2.8e210, 2.8e210, 0, ...]`
/// instead of about `[-6.0e210, 6.0e210, 5.5e200, 8.9e210, -8.9e210, ...]`) and then
/// infinities (1e299 away), where the generic path reports `OutOfRange`. A heptagon whose
/// vertices but one lie within 1e-10 of each other.
#[test]
fn family_2d_fast_path_far_beyond_its_range() {
    let v: Vec<Point<f64, 2>> = [
        [1e-10, 0.0],
        [3.740938811152402e-11, 4.6909888948081786e-11],
        [0.823100401558217, 9.749279121818236e-11],
        [-5.405813207414514e-11, 2.603302434705349e-11],
        [-9.009688679024192e-11, -4.33883739117558e-11],
        [-1.3351256037378876e-11, -5.849567473090942e-11],
        [6.234898018587334e-11, -7.8183148246803e-11],
    ]
    .iter()
    .map(|p| Point::from(*p))
    .collect();
    let c = YanSchaefer::standard(ControlShape::polygon(v).unwrap()).unwrap();
    // Far away the coordinates grow linearly along a ray: lambda(t x) / t = lambda(x) to
    // rounding once x is far (here 4e150 times the size; 4e100 gives the same digits).
    let x = Point::from([4e150, 9e150]);
    let base = finite_or_out_of_range(&c, &x);
    assert!(!base.is_empty());
    for t in [1e20, 1e50, 1e100, 1e149] {
        let l = finite_or_out_of_range(&c, &(x * t));
        if !l.is_empty() {
            let scaled: Vec<f64> = l.iter().map(|w| w / t).collect();
            let spread = base.iter().fold(0.0f64, |m, w| m.max(w.abs()));
            assert!(
                max_diff(&scaled, &base) <= 1e-12 * spread,
                "t = {t:e}: {scaled:?} against {base:?}"
            );
        }
    }
}

/// Found by fuzzing: exactly at a vertex of a polygon whose vertices span 1e161, the ring
/// path returned `[NaN, NaN, 0, 0, 0]` (the generic path gives the unit coordinate).
#[test]
fn family_at_a_vertex_of_a_polygon_spanning_1e161() {
    let v: Vec<Point<f64, 2>> = [
        [0.0, 0.0],
        [0.0, 1.2529223642866674],
        [4.0062039396290633e152, 0.0],
        [0.0, -6.447863595312777e161],
        [-7.852665666919737, 0.0],
    ]
    .iter()
    .map(|p| Point::from(*p))
    .collect();
    let c = YanSchaefer::standard(ControlShape::polygon(v.clone()).unwrap()).unwrap();
    assert_eq!(eval(&c, v[4]), vec![0.0, 0.0, 0.0, 0.0, 1.0]);
}

/// Found by fuzzing: the unit of the on-facet test is the spread of all vertices (here 1e49,
/// from a vertex no facet uses), so a point 5.5e16 away from a corner of size 2 was taken to
/// be on a facet, whose coordinates then came out as `[0, 0, inf, 0, -inf, 0]`.
#[test]
fn family_far_from_a_corner_with_a_far_unused_vertex() {
    let v: Vec<Point<f64, 2>> = [
        [0.0, 0.0],
        [0.0, 0.0],
        [1.6313304143905412, 0.0],
        [-5.537233174056536e16, 0.0],
        [1.7198738348902876, -0.3519800926768096],
        [0.0, -1.039859848905005e49],
    ]
    .iter()
    .map(|p| Point::from(*p))
    .collect();
    let shape = ControlShape::new(v.clone(), vec![[2, 4], [2, 0]]).unwrap();
    for (beta, w) in [
        (1.0, Weighting::Unit),
        (7.6, Weighting::Unit),
        (1.0, Weighting::ridge_distance(-0.77)),
    ] {
        let c = YanSchaefer::new(shape.clone(), beta, w).unwrap();
        let l = finite_or_out_of_range(&c, &v[3]);
        assert!(
            !l.is_empty(),
            "the coordinates at 3e16 sizes are representable"
        );
    }
}

/// Beyond `1e153` times the size the squares of the distances overflow; the family measures
/// such points in a unit of about their distance (the coordinates are linear in it). Before,
/// the generic path returned `OutOfRange` from about `1e154` sizes (and the 2D fast path
/// wrong values, see above). Polygons (ring path), a polyline (open 2D path), a closed 3D mesh
/// and a 4D cross-polytope, out to `1e300` sizes: finite values with partition of unity and
/// linear precision, gradients whose sum is 0, and the far rows of a batch equal to single
/// points.
#[test]
fn family_far_beyond_the_range_of_squares() {
    fn check<const N: usize>(c: &YanSchaefer<f64, N>, dirs: &[[f64; N]]) {
        let v = c.shape().vertices();
        let n = v.len();
        let mut ws = Workspace::new();
        let mut points = Vec::new();
        for t in [1e100, 1e160, 1e200, 1e250, 1e300] {
            for d in dirs {
                let x = Point::from(*d) * t;
                points.push(x);
                let l = finite_or_out_of_range(c, &x);
                assert!(
                    !l.is_empty(),
                    "t = {t:e}: the coordinates are representable"
                );
                let mut out = vec![0.0; n];
                let mut grads = vec![0.0; n * N];
                c.evaluate_with_gradients(&x, &mut ws, &mut out, &mut grads)
                    .unwrap();
                assert_eq!(out, l, "t = {t:e}: the gradient path's values");
                let scale = grads.iter().fold(0.0f64, |m, g| m.max(g.abs()));
                for k in 0..N {
                    let sum: f64 = (0..n).map(|i| grads[i * N + k]).sum();
                    assert!(
                        sum.abs() <= 1e-12 * scale.max(1.0),
                        "t = {t:e}: sum of gradients {sum:e} (largest {scale:e})"
                    );
                }
            }
        }
        let rows = gbc::batch::coordinate_matrix(c, &points).unwrap();
        for (i, x) in points.iter().enumerate() {
            assert_eq!(&rows[i * n..(i + 1) * n], &eval(c, *x)[..], "x = {x:?}");
        }
    }
    let dirs2 = [[0.6, -0.8], [-1.0, 0.3], [0.0, 1.0]];
    let polygon = ControlShape::polygon(gbc::shapes::regular_polygon(7, 1.0)).unwrap();
    for (beta, w) in [
        (1.0, Weighting::Unit),
        (2.0, Weighting::ridge_distance(1.0)),
        (3.0, Weighting::Unit),
    ] {
        check(&YanSchaefer::new(polygon.clone(), beta, w).unwrap(), &dirs2);
    }
    let line: Vec<Point<f64, 2>> = gbc::shapes::regular_polygon(6, 1.0);
    let edges = (0..5).map(|i| [i, i + 1]).collect();
    check(
        &YanSchaefer::standard(ControlShape::new(line, edges).unwrap()).unwrap(),
        &dirs2,
    );
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    let dirs3 = [[0.6, -0.8, 0.1], [-1.0, 0.3, 0.5]];
    check(
        &YanSchaefer::new(
            ControlShape::new(v, f).unwrap(),
            2.0,
            Weighting::ridge_distance(1.0),
        )
        .unwrap(),
        &dirs3,
    );
    let (v, f) = gbc::shapes::cross_polytope::<f64, 4>();
    check(
        &YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap(),
        &[[0.6, -0.8, 0.1, 0.3]],
    );
}
