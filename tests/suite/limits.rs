//! Interpolation as a limit: the coordinates approaching a point of a facet, a ridge or a
//! vertex converge to the facet's barycentric coordinates there, linearly in the distance, in
//! 2D, 3D and 4D, on closed shapes and on sheets; what changes below beta = 1; where
//! interpolation is lost (no non-flat pair contains the facet); and how far from the facet the
//! crate's exact snap reaches.

use super::common::*;
use gbc::verify::{fhk_weights, DForm, DoubleDouble, Literal};
use gbc::{BarycentricCoordinates, ControlShape, Point, Weighting, Workspace, YanSchaefer};

/// Least-squares slope of log(error) against log(h).
fn slope(h: &[f64], e: &[f64]) -> f64 {
    let pts: Vec<(f64, f64)> = h.iter().zip(e).map(|(a, b)| (a.ln(), b.ln())).collect();
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    sxy / sxx
}

const H: [f64; 6] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];

/// The errors `max_v |lambda_v(Y + h u) - b_v(Y)|` along `H`, with `Y` the point of facet
/// `facet` with barycentric coordinates `w` and `b` the facet's coordinates at `Y`.
fn errors<const N: usize>(
    coords: &dyn Fn(&Point<f64, N>) -> Vec<f64>,
    shape: &ControlShape<f64, N>,
    facet: usize,
    w: [f64; N],
    u: Point<f64, N>,
) -> Vec<f64> {
    let f = shape.facets()[facet];
    let v = shape.vertices();
    let y: Point<f64, N> = f.iter().zip(&w).map(|(&i, wi)| v[i] * *wi).sum();
    let mut expect = vec![0.0; v.len()];
    for (&i, wi) in f.iter().zip(&w) {
        expect[i] = *wi;
    }
    H.iter()
        .map(|h| max_diff(&coords(&(y + u.normalize() * *h)), &expect))
        .collect()
}

/// Linear convergence: every error below `bound * h`, decreasing, with a log-log slope of 1.
fn assert_linear(name: &str, e: &[f64], bound: f64) {
    let rate = slope(&H, e);
    let ratio = e.iter().zip(&H).map(|(e, h)| e / h).fold(0.0, f64::max);
    eprintln!("{name}: rate {rate:.4}, largest error / h {ratio:.3}");
    assert!((rate - 1.0).abs() < 0.02, "{name}: rate {rate}");
    assert!(ratio < bound, "{name}: error / h up to {ratio}");
    assert!(e.windows(2).all(|p| p[1] < p[0]), "{name}: {e:?}");
}

fn check<const N: usize>(
    name: &str,
    shape: &ControlShape<f64, N>,
    beta: f64,
    facet: usize,
    w: [f64; N],
    u: Point<f64, N>,
) {
    for (wn, weighting) in [
        ("c = 1", Weighting::Unit),
        ("c = r", Weighting::ridge_distance(1.0)),
    ] {
        let c = YanSchaefer::new(shape.clone(), beta, weighting).unwrap();
        let e = errors(&|x| eval(&c, *x), shape, facet, w, u);
        assert_linear(&format!("{name}, {wn}, beta {beta}"), &e, 20.0);
    }
}

#[test]
fn interpolation_limit_at_facets_ridges_and_vertices_2d() {
    let star = ControlShape::polygon(perturb(&star_polygon(8), &mut Rng(1), 0.05)).unwrap();
    let u = Point::from([0.3, -0.8]);
    for beta in [1.0, 2.0] {
        check("2D star, edge interior", &star, beta, 2, [0.3, 0.7], u);
        check("2D star, vertex", &star, beta, 2, [1.0, 0.0], u);
    }
    // A skeleton (edge list): an edge, the branching vertex (k = 3) and a free end (k = 1).
    let (v, e, _) = skeleton();
    let tree = ControlShape::new(v, e).unwrap();
    for beta in [1.0, 2.0] {
        check("2D tree, edge interior", &tree, beta, 2, [0.6, 0.4], u);
        check("2D tree, branching vertex", &tree, beta, 0, [0.0, 1.0], u);
        check("2D tree, free end", &tree, beta, 0, [1.0, 0.0], u);
    }
}

#[test]
fn interpolation_limit_at_facets_ridges_and_vertices_3d() {
    let (v, f) = dented_cube();
    let cube = ControlShape::new(v, f).unwrap();
    let u = Point::from([0.2, 0.5, 0.7]);
    for beta in [1.0, 2.0] {
        check("3D cube, facet", &cube, beta, 10, [0.2, 0.3, 0.5], u);
        check("3D cube, edge (ridge)", &cube, beta, 10, [0.4, 0.6, 0.0], u);
        check("3D cube, vertex", &cube, beta, 10, [1.0, 0.0, 0.0], u);
    }
    // The non-manifold sheet: the spine (three facets), a fin, a free border edge.
    let (v, f) = nonmanifold_sheet();
    let sheet = ControlShape::new(v, f).unwrap();
    let u = Point::from([0.3, -0.6, 0.2]);
    for beta in [1.0, 2.0] {
        check(
            "3D sheet, spine (k = 3)",
            &sheet,
            beta,
            0,
            [0.5, 0.5, 0.0],
            u,
        );
        check("3D sheet, fin", &sheet, beta, 1, [0.2, 0.3, 0.5], u);
        check("3D sheet, free edge", &sheet, beta, 1, [0.5, 0.0, 0.5], u);
    }
}

#[test]
fn interpolation_limit_at_facets_ridges_and_vertices_4d() {
    let (v, f) = cross_polytope::<4>();
    let shape = ControlShape::new(perturb(&v, &mut Rng(2), 0.05), f).unwrap();
    let u = Point::from([0.3, -0.2, 0.5, 0.4]);
    check("4D, facet", &shape, 1.0, 5, [0.1, 0.2, 0.3, 0.4], u);
    check("4D, ridge", &shape, 1.0, 5, [0.3, 0.3, 0.4, 0.0], u);
    check("4D, vertex", &shape, 1.0, 5, [0.0, 0.0, 1.0, 0.0], u);
    let (v, f) = open_cross_polytope::<4>();
    let open = ControlShape::new(v, f).unwrap();
    // Facet 0 of the open complex has a boundary ridge (its neighbour across it was removed).
    check("4D open, facet", &open, 1.0, 0, [0.25, 0.25, 0.25, 0.25], u);
}

/// What `beta >= 1` buys, measured with the literal formulas in double-double (the crate
/// rejects `beta < 1`): at a free end (a ridge with one facet, here the end of a polyline) the
/// error falls like `rho^min(beta, 1)`, so below 1 the coordinates reach their limit with
/// infinite slope; over an edge, where `d ~ h^2`, like `h^min(2 beta, 1)`.
#[test]
fn below_beta_one_the_rate_at_a_free_end_is_beta() {
    let v = [[0.0, 0.0], [1.0, 0.0], [1.6, 0.8], [1.2, 1.6]];
    let line = ControlShape::polyline(v).unwrap();
    let square = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
    let hs: Vec<f64> = (2..12).map(|k| 10f64.powi(-k)).collect();
    for beta in [0.25, 0.5, 0.75, 1.0, 1.5, 2.0] {
        let end = Literal::new(line.clone(), beta, Weighting::Unit).unwrap();
        let edge = Literal::new(square.clone(), beta, Weighting::Unit).unwrap();
        let mut e_end = Vec::new();
        let mut e_edge = Vec::new();
        for &h in &hs {
            let x = Point::from([-h / 2f64.sqrt(), h / 2f64.sqrt()]);
            let l = end.coordinates::<DoubleDouble>(&x).unwrap();
            e_end.push(max_diff(&l, &[1.0, 0.0, 0.0, 0.0]));
            let l = edge
                .coordinates::<DoubleDouble>(&Point::from([0.3, -h]))
                .unwrap();
            e_edge.push(max_diff(&l, &[0.7, 0.3, 0.0, 0.0]));
        }
        let (r_end, r_edge) = (slope(&hs, &e_end), slope(&hs, &e_edge));
        let slope_at_end = e_end.last().unwrap() / hs.last().unwrap();
        eprintln!(
            "beta {beta}: rate at the free end {r_end:.3} (error / rho at 1e-11: {slope_at_end:.2e}), over the edge {r_edge:.3}"
        );
        assert!((r_end - beta.min(1.0)).abs() < 0.03, "{r_end}");
        assert!((r_edge - (2.0 * beta).min(1.0)).abs() < 0.03, "{r_edge}");
        if beta < 1.0 {
            assert!(slope_at_end > 50.0, "{slope_at_end}");
        } else {
            assert!(slope_at_end < 3.0, "{slope_at_end}");
        }
    }
}

/// Section 6.1: with P_0 .. P_6 collinear (k = 0, m = 6), no non-flat pair contains the inner
/// edges P_1 P_2 .. P_4 P_5, and the coordinates do not tend to the edge's coordinates there;
/// the end edges P_0 P_1 and P_5 P_6 keep one non-flat corner and still interpolate. Wachspress
/// coordinates (the formula of Section 3, literally) lose more weights: w_1 .. w_5 vanish
/// identically, against w_2 .. w_4 for ours.
#[test]
fn collinear_runs_lose_interpolation_on_inner_edges_and_wachspress_loses_more_weights() {
    let mut v: Vec<[f64; 2]> = (0..7).map(|i| [i as f64, 0.0]).collect();
    v.extend([[5.0, 2.0], [3.0, 3.0], [1.0, 2.5]]);
    let shape = ControlShape::polygon(v.clone()).unwrap();
    let coords = YanSchaefer::standard(shape.clone()).unwrap();
    let up = Point::from([0.0, 1.0]);
    // Edge i joins P_i and P_{i+1}.
    for i in 1..=4 {
        let e = errors(&|x| eval(&coords, *x), &shape, i, [0.5, 0.5], up);
        eprintln!("inner edge {i}: error at h = 1e-8: {:.3}", e[5]);
        assert!(e[5] > 0.05, "edge {i}: {e:?}");
    }
    for i in [0, 5] {
        let e = errors(&|x| eval(&coords, *x), &shape, i, [0.5, 0.5], up);
        assert_linear(&format!("end edge {i}"), &e, 50.0);
    }
    let polygon: Vec<Point<f64, 2>> = v.iter().map(|p| Point::from(*p)).collect();
    let mut ws = Workspace::new();
    let mut w = vec![0.0; v.len()];
    for x in [[2.5, 1.25], [0.75, 0.5], [4.0, 2.0]] {
        let x = Point::from(x);
        let wp = fhk_weights::<DoubleDouble>(&polygon, 0.0, &x).unwrap();
        for j in 1..=5 {
            assert_eq!(wp.w[j], DoubleDouble::ZERO, "Wachspress w_{j}");
        }
        assert!(wp.w[0] != DoubleDouble::ZERO && wp.w[6] != DoubleDouble::ZERO);
        coords.weights(&x, &mut ws, &mut w).unwrap();
        assert_eq!((w[2], w[3], w[4]), (0.0, 0.0, 0.0));
        assert!(w[1] != 0.0 && w[5] != 0.0);
    }
}

/// The crate returns the facet's coordinates exactly where `d <= eps^2` (unit size). Over the
/// middle of an edge `d ~ 2 h^2 / |e|`, so that is `h <= eps sqrt(|e| / 2)`, and there the true
/// coordinates differ from the facet's by `|d lambda / dh| h`: about `0.5 h`, some `0.4 eps`
/// for the unit square: of the order of rounding, not far below it.
#[test]
fn the_exact_snap_reaches_h_eps_sqrt_half_edge_where_the_error_is_of_order_eps() {
    let square = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
    let coords = YanSchaefer::standard(square.clone()).unwrap();
    let eps = f64::EPSILON;
    let h_snap = eps * 0.5f64.sqrt();
    let facet = [0.5, 0.5, 0.0, 0.0];
    assert_eq!(eval(&coords, Point::from([0.5, 0.9 * h_snap])), facet);
    assert_eq!(eval(&coords, Point::from([0.5, -0.9 * h_snap])), facet);
    // The true values at h_snap, from the literal formulas with the cancellation-free d.
    let literal = Literal::new(square, 1.0, Weighting::Unit)
        .unwrap()
        .with_d_form(DForm::Stable);
    let exact = literal
        .coordinates::<DoubleDouble>(&Point::from([0.5, h_snap]))
        .unwrap();
    let err = max_diff(&exact, &facet);
    eprintln!(
        "at h = {h_snap:.3e}: the true coordinates differ from the snapped ones by {err:.3e} = {:.3} eps",
        err / eps
    );
    assert!((err / h_snap - 0.5).abs() < 0.05, "{}", err / h_snap);
    assert!(err > 0.3 * eps && err < eps);
}

/// The mean value member of the Floater–Hormann–Kós family has no poles: its weights, written
/// as in Section 3 with the areas A_i in the denominator, stay positive in sum across the
/// lines through the edges, inside a non-convex polygon too, and equal `MeanValue2d`. The
/// Wachspress and discrete harmonic members have W = 0 or poles inside the same polygon.
#[test]
fn fhk_alpha_1_has_removable_singularities_alpha_0_and_2_have_poles_inside_nonconvex_polygons() {
    // A notched square; the segment from (0.2, 0.3) to (0.8, 0.3) crosses the lines through
    // the notch's edges inside the polygon.
    let polygon: Vec<Point<f64, 2>> = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.6, 1.0],
        [0.5, 0.45],
        [0.4, 1.0],
        [0.0, 1.0],
    ]
    .iter()
    .map(|p| Point::from(*p))
    .collect();
    let mv = gbc::MeanValue2d::new(polygon.clone()).unwrap();
    let ours = YanSchaefer::standard(ControlShape::polygon(polygon.clone()).unwrap()).unwrap();
    let mut ws = Workspace::new();
    let mut w = vec![0.0; polygon.len()];
    for alpha in [0.0, 1.0, 2.0] {
        let mut signs = (false, false);
        for s in 0..=400 {
            let x = Point::from([0.2 + 0.6 * s as f64 / 400.0 + 1e-7, 0.3]);
            let Ok(wp) = fhk_weights::<DoubleDouble>(&polygon, alpha, &x) else {
                continue;
            };
            let total = wp.total.to_f64();
            signs.0 |= total > 0.0;
            signs.1 |= total < 0.0;
            if alpha == 1.0 {
                assert!(total > 0.0, "mean value W at {x:?}: {total}");
                assert!(max_diff(&wp.coordinates(), &eval(&mv, x)) < 1e-12);
            }
            assert!(ours.weights(&x, &mut ws, &mut w).unwrap() > 0.0);
        }
        if alpha != 1.0 {
            // W changes sign along the segment: it passes through zero or through a pole.
            assert!(signs.0 && signs.1, "alpha {alpha}: {signs:?}");
        }
    }
}
