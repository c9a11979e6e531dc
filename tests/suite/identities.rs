//! The paper's identities, checked numerically.

use super::common::*;
use gbc::simplex::{kappa_free_sine, signed_volume, simplex_coordinates, unsigned_volume};
use gbc::{BarycentricCoordinates, ControlShape, Point, Weighting, Workspace, YanSchaefer};

/// `d_f` by its literal definition (fine away from the facet).
fn d_literal<const N: usize>(v: &[Point<f64, N>], f: &[usize; N], x: &Point<f64, N>) -> f64 {
    let pts: Vec<Point<f64, N>> = f.iter().map(|&i| v[i]).collect();
    let mut s = -unsigned_volume(&pts).unwrap();
    for i in 0..N {
        let mut q = pts.clone();
        q[i] = *x;
        s += unsigned_volume(&q).unwrap();
    }
    s
}

/// W = sum_p m c Vol(S)^2 |Vol(r)| / (|Vol(f1)| |Vol(f2)| (d1 d2)^beta) (Sections 4, 5), and the
/// homogeneous form sum_P w_P (P - X) = 0 (Eq. 2).
fn closed_form_w<const N: usize>(shape: ControlShape<f64, N>, beta: f64, alpha: Option<f64>) {
    let w = alpha.map_or(Weighting::Unit, Weighting::ridge_distance);
    let coords = YanSchaefer::new(shape.clone(), beta, w).unwrap();
    let v = shape.vertices();
    let mut rng = Rng(99);
    let mut ws = Workspace::new();
    let mut wts = vec![0.0; v.len()];
    for _ in 0..50 {
        let x = rng.point::<N>(2.0);
        // The literal d cancels near the facets: keep to points where it is accurate.
        if shape.facets().iter().any(|f| d_literal(v, f, &x) < 1e-2) {
            continue;
        }
        let total = coords.weights(&x, &mut ws, &mut wts).unwrap();
        let mut closed = 0.0;
        for p in shape.pairs() {
            let s: Vec<Point<f64, N>> = p.simplex().map(|i| v[i]).collect();
            let others: [Point<f64, N>; N] = std::array::from_fn(|k| s[k + 1]);
            let vol = signed_volume(&s[0], &others);
            let ridge = unsigned_volume(&s[1..N]).unwrap();
            let f1 = unsigned_volume(&s[..N]).unwrap();
            let f2 = unsigned_volume(&s[1..]).unwrap();
            if vol == 0.0 {
                continue;
            }
            let d1 = d_literal(v, &shape.facets()[p.facets[0]], &x);
            let d2 = d_literal(v, &shape.facets()[p.facets[1]], &x);
            let c = alpha.map_or(1.0, |a| {
                let centre: Point<f64, N> = s[1..N].iter().sum::<Point<f64, N>>() / (N - 1) as f64;
                (x - centre).norm().powf(a)
            });
            closed +=
                p.multiplicity as f64 * c * vol * vol * ridge / (f1 * f2 * (d1 * d2).powf(beta));
        }
        assert!(total > 0.0);
        assert!((total / closed - 1.0).abs() < 1e-11, "{total} vs {closed}");
        let sum: Point<f64, N> = v.iter().zip(&wts).map(|(p, w)| (p - x) * *w).sum();
        let scale: f64 = v
            .iter()
            .zip(&wts)
            .map(|(p, w)| (p - x).norm() * w.abs())
            .sum();
        assert!(sum.norm() <= 1e-12 * scale);
    }
}

#[test]
fn w_equals_closed_form() {
    closed_form_w(ControlShape::polygon(star_polygon(10)).unwrap(), 1.0, None);
    closed_form_w(
        ControlShape::polygon(star_polygon(7)).unwrap(),
        2.0,
        Some(1.0),
    );
    let (v, e) = graph();
    closed_form_w(ControlShape::new(v, e).unwrap(), 1.5, None);
    let (v, f) = dented_cube();
    closed_form_w(ControlShape::new(v, f).unwrap(), 1.0, None);
    let (v, f) = nonmanifold_sheet();
    closed_form_w(ControlShape::new(v, f).unwrap(), 2.0, Some(1.0));
    let (v, f) = cross_polytope::<4>();
    closed_form_w(
        ControlShape::new(perturb(&v, &mut Rng(4), 0.1), f).unwrap(),
        1.0,
        None,
    );
}

/// sin(phi) from the angle between the facets, measured in the plane orthogonal to the ridge.
fn dihedral_sine<const N: usize>(
    a: &Point<f64, N>,
    ridge: &[Point<f64, N>],
    b: &Point<f64, N>,
) -> f64 {
    // Gram-Schmidt basis of the ridge's directions.
    let mut basis: Vec<Point<f64, N>> = Vec::new();
    for r in &ridge[1..] {
        let mut e = r - ridge[0];
        for q in &basis {
            e -= q * q.dot(&e);
        }
        basis.push(e.normalize());
    }
    let project = |p: &Point<f64, N>| {
        let mut e = p - ridge[0];
        for q in &basis {
            e -= q * q.dot(&e);
        }
        e
    };
    let (u, w) = (project(a), project(b));
    let u = u.normalize();
    (w - u * u.dot(&w)).norm() / w.norm()
}

fn sine_identity<const N: usize>() {
    let mut rng = Rng(1000 + N as u64);
    for _ in 0..50 {
        let ridge: Vec<Point<f64, N>> = (0..N - 1).map(|_| rng.point::<N>(1.0)).collect();
        let a = rng.point::<N>(1.0);
        let b = rng.point::<N>(1.0);
        let kf = kappa_free_sine(&a, &ridge, &b).unwrap();
        let kappa = N as f64 / (N as f64 - 1.0);
        let s = dihedral_sine(&a, &ridge, &b);
        assert!(
            (kappa * kf.abs() - s).abs() < 1e-9 * s,
            "N={N}: {} vs {s}",
            kappa * kf
        );
    }
}

#[test]
fn kappa_free_sine_times_n_over_n_minus_1_is_the_dihedral_sine() {
    sine_identity::<2>();
    sine_identity::<3>();
    sine_identity::<4>();
    sine_identity::<5>();
}

/// Section 6.1: m+1 consecutive collinear vertices P_k..P_{k+m} make w_{k+2}..w_{k+m-2}
/// identically zero, while the coordinates stay well defined.
#[test]
fn collinear_runs_give_zero_weights() {
    // P_0..P_6 on the x axis (m = 6, k = 0), then back above: w_2, w_3, w_4 vanish.
    let mut v: Vec<[f64; 2]> = (0..7).map(|i| [i as f64, 0.0]).collect();
    v.extend([[5.0, 2.0], [3.0, 3.0], [1.0, 2.5]]);
    for (closed, shape) in [
        (true, ControlShape::polygon(v.clone()).unwrap()),
        (false, ControlShape::polyline(v.clone()).unwrap()),
    ] {
        let coords = YanSchaefer::standard(shape).unwrap();
        let mut rng = Rng(6);
        let mut ws = Workspace::new();
        let mut w = vec![0.0; v.len()];
        let mut l = vec![0.0; v.len()];
        for _ in 0..100 {
            let x = rng.point::<2>(4.0) + Point::<f64, 2>::from([3.0, 1.0]);
            coords.weights(&x, &mut ws, &mut w).unwrap();
            coords.evaluate(&x, &mut ws, &mut l).unwrap();
            for k in 2..=4 {
                assert_eq!(w[k], 0.0, "w_{k} at {x:?}");
                assert_eq!(l[k], 0.0);
            }
            // In the polygon the run's ends still get weight; in the polyline P_0 is an end.
            assert!(w[5] != 0.0 && (!closed || w[1] != 0.0));
            assert!((l.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        }
    }
}

/// The boundary of a single N-simplex gives its ordinary barycentric coordinates everywhere.
fn simplex_gives_barycentric<const N: usize>() {
    let (v, f) = simplex_boundary::<N>();
    let v = perturb(&v, &mut Rng(8 + N as u64), 0.1);
    let others: [Point<f64, N>; N] = std::array::from_fn(|k| v[k + 1]);
    for beta in [1.0, 2.0, 3.5] {
        for w in [Weighting::Unit, Weighting::ridge_distance(1.0)] {
            let coords =
                YanSchaefer::new(ControlShape::new(v.clone(), f.clone()).unwrap(), beta, w)
                    .unwrap();
            let mut rng = Rng(9);
            let mut b = vec![0.0; N + 1];
            for _ in 0..100 {
                let x = rng.point::<N>(3.0);
                let l = eval(&coords, x);
                simplex_coordinates(&v[0], &others, &x, &mut b).unwrap();
                // Independently: solve [P_1 - P_0 ... P_N - P_0] mu = x - P_0.
                let m = nalgebra::DMatrix::<f64>::from_fn(N, N, |r, c| v[c + 1][r] - v[0][r]);
                let rhs = nalgebra::DVector::<f64>::from_fn(N, |r, _| x[r] - v[0][r]);
                let mu = m.lu().solve(&rhs).unwrap();
                let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
                assert!((l[0] - (1.0 - mu.sum())).abs() < 1e-13 * scale);
                for k in 0..N {
                    assert!((l[k + 1] - mu[k]).abs() < 1e-13 * scale, "N={N} {x:?}");
                    assert!((b[k + 1] - mu[k]).abs() < 1e-13 * scale);
                }
            }
        }
    }
}

#[test]
fn simplex_boundary_gives_ordinary_barycentric_coordinates() {
    simplex_gives_barycentric::<2>();
    simplex_gives_barycentric::<3>();
    simplex_gives_barycentric::<4>();
    simplex_gives_barycentric::<5>();
}

/// Not claimed by the paper, observed: inside a regular hexagon (convex) the coordinates with
/// c = 1 stay (numerically) non-negative at beta = 1 but go clearly negative at beta = 3
/// (minimum about -0.059 on a fine grid). An independent script of the paper's
/// 2D formulas (Eq. 4-7) gives the same two minima.
#[test]
fn coordinates_can_be_negative_inside_convex_polygons() {
    let hexagon = regular_polygon(6, 1.0);
    let min_inside = |beta: f64| {
        let c = YanSchaefer::new(
            ControlShape::polygon(hexagon.clone()).unwrap(),
            beta,
            Weighting::Unit,
        )
        .unwrap();
        let mut ws = Workspace::new();
        let mut l = vec![0.0; 6];
        let mut min = f64::INFINITY;
        let mut probe = |x: Point<f64, 2>| {
            c.evaluate(&x, &mut ws, &mut l).unwrap();
            min = l.iter().fold(min, |m, v| m.min(*v));
        };
        // A grid over the inside, and points just inside each edge, where the minimum lies.
        for j in 0..200 {
            for i in 0..200 {
                let x = Point::<f64, 2>::from([-1.0 + i as f64 / 100.0, -1.0 + j as f64 / 100.0]);
                let inside = (0..6).all(|k| {
                    let t = std::f64::consts::PI / 3.0 * (k as f64 + 0.5);
                    x[0] * t.cos() + x[1] * t.sin() < 0.75f64.sqrt()
                });
                if inside {
                    probe(x);
                }
            }
        }
        for k in 0..6 {
            let (a, b) = (hexagon[k], hexagon[(k + 1) % 6]);
            let inward = -(a + b).normalize();
            for s in 0..=400 {
                for h in [1e-4, 1e-3, 1e-2, 3e-2, 0.1] {
                    probe(a + (b - a) * (s as f64 / 400.0) + inward * h);
                }
            }
        }
        min
    };
    let (m1, m3) = (min_inside(1.0), min_inside(3.0));
    eprintln!("hexagon minimum: beta = 1: {m1:e}, beta = 3: {m3:e}");
    assert!(m1 > -1e-9, "{m1}");
    assert!(m3 < -0.05 && m3 > -0.07, "{m3}");
}
