//! Claims of the book that are not identities of the paper: the constant in W, the sign of
//! the sine, spanning against non-flat pairs, the step that makes d >= 0, where the literal
//! formulas fail in floating point, the far field, and invariances.

use super::common::*;
use gbc::simplex::unsigned_volume;
use gbc::verify::{DForm, DoubleDouble, Literal};
use gbc::{
    BarycentricCoordinates, ControlShape, Point, ShapeError, Weighting, Workspace, YanSchaefer,
};

/// The paper's 2D weights (Eq. 5 to 7 with the true sine of the angle, evaluated literally in
/// double-double) are kappa_2 = 2 times the crate's (`weights`, which use the kappa-free sine):
/// the crate's W is half of the paper's.
#[test]
fn paper_2d_weights_are_kappa_2_times_the_crates() {
    let (v, e) = graph();
    let (sv, _, walk) = skeleton();
    for shape in [
        ControlShape::polygon(perturb(&star_polygon(9), &mut Rng(1), 0.05)).unwrap(),
        ControlShape::new(v, e).unwrap(),
        ControlShape::closed_walk(sv, &walk).unwrap(),
    ] {
        for (beta, w) in [
            (1.0, Weighting::Unit),
            (2.0, Weighting::ridge_distance(1.0)),
        ] {
            let coords = YanSchaefer::new(shape.clone(), beta, w.clone()).unwrap();
            let literal = Literal::new(shape.clone(), beta, w).unwrap();
            let mut rng = Rng(2);
            let mut ws = Workspace::new();
            let mut wts = vec![0.0; coords.vertex_count()];
            for _ in 0..50 {
                let x = rng.point::<2>(2.0);
                let total = coords.weights(&x, &mut ws, &mut wts).unwrap();
                let paper = literal.eq7_weights::<DoubleDouble>(&x).unwrap();
                assert!((paper.total.to_f64() / total - 2.0).abs() < 1e-12);
                for (p, c) in paper.w.iter().zip(&wts) {
                    assert!((p.to_f64() - 2.0 * c).abs() <= 1e-12 * total.abs());
                }
            }
        }
    }
}

/// With the signed sine every term omega_i C_i of W is non-negative (at a reflex corner both
/// factors are negative); with the unsigned sine the reflex corners' terms are negative and W
/// itself becomes negative near a reflex vertex: the W > 0 proof needs the sign.
#[test]
fn the_signed_sine_makes_w_positive_and_the_unsigned_one_does_not() {
    // A notched square, counter-clockwise; vertex 4 is reflex.
    let v = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.6, 1.0],
        [0.5, 0.45],
        [0.4, 1.0],
        [0.0, 1.0],
    ];
    let shape = ControlShape::polygon(v).unwrap();
    let literal = Literal::new(shape, 1.0, Weighting::Unit).unwrap();
    let mut unsigned_negative = 0;
    let mut rng = Rng(3);
    for k in 0..400 {
        let x = if k < 200 {
            rng.point::<2>(1.5) + Point::from([0.5, 0.5])
        } else {
            Point::from([0.5, 0.45]) + rng.point::<2>(0.05)
        };
        let Ok(terms) = literal.pair_terms::<f64>(&x) else {
            continue;
        };
        let mut unsigned_w = 0.0;
        for t in &terms {
            // omega Vol(S) with the signed sine: non-negative.
            assert!(t.mu >= 0.0);
            unsigned_w += t.c * t.sine.abs() * t.volume / (t.d[0] * t.d[1]);
        }
        if unsigned_w < 0.0 {
            unsigned_negative += 1;
        }
    }
    eprintln!("with |sin|, W < 0 at {unsigned_negative} of 400 points");
    assert!(unsigned_negative > 10);
}

/// "The vertices span R^N" is weaker than "some pair is not flat": two straight two-segment
/// polylines on different lines span the plane, yet every pair (corner) is flat.
#[test]
fn spanning_vertices_can_still_have_only_flat_pairs() {
    let v = [
        [0.0, 0.0],
        [1.0, 0.0],
        [2.0, 0.0],
        [0.0, 1.0],
        [1.0, 2.0],
        [2.0, 3.0],
    ];
    let shape = ControlShape::new(v, vec![[0, 1], [1, 2], [3, 4], [4, 5]]).unwrap();
    let m = nalgebra::Matrix2::new(1.0, 0.0, 0.0, 1.0); // P_1 - P_0 and P_3 - P_0
    assert!(m.determinant() != 0.0);
    assert_eq!(
        YanSchaefer::standard(shape).unwrap_err(),
        ShapeError::NotSpanning
    );
}

/// The step that makes d_f >= 0: with X' the projection of X onto the facet's hyperplane,
/// each sub-volume |Vol(Q_1..X..Q_N)| is at least |Vol(Q_1..X'..Q_N)| = |b_j(X')| |Vol(f)|,
/// and the b_j(X') (barycentric coordinates of X' in f) sum to 1, so
/// d_f >= (sum_j |b_j| - 1) |Vol(f)| >= 0, with equality iff X = X' and every b_j >= 0.
fn sub_volumes_dominate_their_projections<const N: usize>() {
    let mut rng = Rng(40 + N as u64);
    for _ in 0..200 {
        let q: Vec<Point<f64, N>> = (0..N).map(|_| rng.point::<N>(1.0)).collect();
        let x = rng.point::<N>(2.0);
        // Project x: least squares in the facet's directions.
        let e = nalgebra::DMatrix::<f64>::from_fn(N, N - 1, |r, c| q[c + 1][r] - q[0][r]);
        let rhs = nalgebra::DVector::<f64>::from_fn(N, |r, _| x[r] - q[0][r]);
        let t = (e.transpose() * &e)
            .lu()
            .solve(&(e.transpose() * rhs))
            .unwrap();
        let mut xp = q[0];
        for k in 0..N - 1 {
            xp += (q[k + 1] - q[0]) * t[k];
        }
        let b: Vec<f64> = std::iter::once(1.0 - t.sum())
            .chain(t.iter().copied())
            .collect();
        let vol_f = unsigned_volume(&q).unwrap();
        let mut d = -vol_f;
        for j in 0..N {
            let mut s = q.clone();
            s[j] = x;
            let sub = unsigned_volume(&s).unwrap();
            s[j] = xp;
            let projected = unsigned_volume(&s).unwrap();
            assert!(
                sub >= projected * (1.0 - 1e-12),
                "N={N}: {sub} < {projected}"
            );
            assert!((projected - b[j].abs() * vol_f).abs() < 1e-9 * vol_f.max(projected));
            d += sub;
        }
        assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let bound = (b.iter().map(|v| v.abs()).sum::<f64>() - 1.0) * vol_f;
        assert!(d >= bound - 1e-12 * vol_f && bound >= -1e-12 * vol_f);
    }
}

#[test]
fn each_sub_volume_is_at_least_the_volume_of_its_projection() {
    sub_volumes_dominate_their_projections::<2>();
    sub_volumes_dominate_their_projections::<3>();
    sub_volumes_dominate_their_projections::<4>();
}

/// Over the middle of a segment of length 2 at h = 1e-9 the literal d = |a| + |b| - |e| (true
/// value 1e-18) comes out exactly 0 in f64; the literal formulas then see the point as on the
/// facet.
#[test]
fn literal_d_vanishes_within_1e_8_of_a_facet() {
    let (a, b) = (Point::<f64, 2>::from([0.0, 0.0]), Point::from([2.0, 0.0]));
    for h in [1e-9, 1e-10, 1e-12] {
        let x = Point::from([1.0, h]);
        let literal = (x - a).norm() + (x - b).norm() - 2.0;
        assert!(literal <= 0.0, "{h}: {literal}");
        assert!((gbc::simplex::facet_d(&[a, b], &x) - h * h).abs() < 1e-15 * h * h);
    }
}

/// Points near facets, ridges and vertices, and far away, as in the accuracy tests.
fn probes<const N: usize>(shape: &ControlShape<f64, N>, rng: &mut Rng) -> Vec<Point<f64, N>> {
    let v = shape.vertices();
    let mut out = Vec::new();
    for t in [1e-14, 1e-11, 1e-8, 1e-5, 1e-3, 0.1, 1.0, 10.0, 1e3] {
        for _ in 0..3 {
            let f = shape.facets()[(rng.next_u64() as usize) % shape.facets().len()];
            let on: Point<f64, N> = f.iter().map(|&i| v[i]).sum::<Point<f64, N>>() / N as f64;
            out.push(on + rng.unit::<N>() * t);
            out.push(v[f[0]] + rng.unit::<N>() * t);
            out.push((v[f[0]] + v[f[1]]) * 0.5 + rng.unit::<N>() * t);
        }
    }
    out
}

/// The literal formulas in f64 fail the accuracy tests' bound (1e-13, scaled): within about
/// 1e-8 of a facet the literal d is zero or negative (the formula is undefined there), and
/// elsewhere the Gram determinants and the determinants for V_p^j lose digits near ridges and
/// far away, so even with the cancellation-free d alone they fail. The crate passes at the
/// same points.
fn literal_fails<const N: usize>(name: &str, shape: ControlShape<f64, N>, beta: f64) {
    let literal = Literal::new(shape.clone(), beta, Weighting::Unit).unwrap();
    let stable_d = literal.clone().with_d_form(DForm::Stable);
    let coords = YanSchaefer::new(shape.clone(), beta, Weighting::Unit).unwrap();
    let (mut undefined, mut worst, mut worst_stable, mut worst_crate) = (0, 0.0f64, 0.0f64, 0.0f64);
    for x in probes(&shape, &mut Rng(77)) {
        let exact = literal.coordinates::<DoubleDouble>(&x).unwrap();
        let scale = exact.iter().fold(1.0f64, |m, e| m.max(e.abs()));
        let err = |l: &[f64]| max_diff(l, &exact) / scale;
        match literal.coordinates::<f64>(&x) {
            Ok(l) => worst = worst.max(err(&l)),
            Err(_) => undefined += 1,
        }
        if let Ok(l) = stable_d.coordinates::<f64>(&x) {
            worst_stable = worst_stable.max(err(&l));
        }
        worst_crate = worst_crate.max(err(&eval(&coords, x)));
    }
    eprintln!(
        "{name}: literal f64 undefined at {undefined} points, worst {worst:.1e}; with the stable d worst {worst_stable:.1e}; the crate {worst_crate:.1e}"
    );
    assert!(undefined > 0);
    assert!(worst > 1e-13 && worst_stable > 1e-13);
    assert!(worst_crate <= 1e-13);
}

#[test]
fn literal_formulas_in_f64_fail_the_accuracy_bound() {
    literal_fails("star", ControlShape::polygon(star_polygon(8)).unwrap(), 1.0);
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    literal_fails("icosphere", ControlShape::new(v, f).unwrap(), 2.0);
    let (v, f) = cross_polytope::<4>();
    literal_fails("cross-polytope", ControlShape::new(v, f).unwrap(), 1.0);
}

/// The far field: along a ray X = t u, d_f ~ K_f(u) t, with
/// K_f(u) = sum_i |Vol(face_i)| / (N - 1) * dist(u, the directions of face_i) (in 2D a face is
/// a point and K_f = 2), and c_p ~ t^alpha for every pair, so the blend weights tend to
/// nu_p(u) ~ m_p sin_p Vol(S_p) / (K_f1(u) K_f2(u))^beta and
/// lambda(t u) = sum_p nu_p(u) b_p(t u) + O(1): linear growth along every ray, with a bounded
/// remainder.
fn far_field<const N: usize>(name: &str, shape: ControlShape<f64, N>) {
    let v = shape.vertices();
    // K_f(u): each face's k_i times the distance from u to the span of the face's edges.
    let k_of = |f: &[usize; N], u: &Point<f64, N>| -> f64 {
        (0..N)
            .map(|i| {
                let face: Vec<Point<f64, N>> =
                    (0..N).filter(|&j| j != i).map(|j| v[f[j]]).collect();
                let mut basis: Vec<Point<f64, N>> = Vec::new();
                for q in &face[1..] {
                    let mut e = q - face[0];
                    for b in &basis {
                        e -= b * b.dot(&e);
                    }
                    basis.push(e.normalize());
                }
                let mut r = *u;
                for b in &basis {
                    r -= b * b.dot(&r);
                }
                unsigned_volume(&face).unwrap() / (N - 1) as f64 * r.norm()
            })
            .sum()
    };
    for beta in [1.0, 2.0] {
        for w in [Weighting::Unit, Weighting::ridge_distance(1.0)] {
            let coords = YanSchaefer::new(shape.clone(), beta, w).unwrap();
            let literal = Literal::new(shape.clone(), beta, Weighting::Unit).unwrap();
            let u = Rng(5).unit::<N>();
            let mut remainders = Vec::new();
            for r in [1e3, 1e4, 1e5, 1e6] {
                let x = u * r;
                let l = eval(&coords, x);
                let mut blend = vec![0.0; v.len()];
                let mut total = 0.0;
                // Every quantity of the pairs in double-double: b_p(x) = V_p^j / Vol(S_p).
                for t in literal.pair_terms::<DoubleDouble>(&x).unwrap() {
                    if !t.active {
                        continue;
                    }
                    let p = &shape.pairs()[t.pair];
                    let k = k_of(&shape.facets()[p.facets[0]], &u)
                        * k_of(&shape.facets()[p.facets[1]], &u);
                    let nu = t.multiplicity as f64 * (t.sine * t.volume).to_f64() / k.powf(beta);
                    for (j, &i) in t.simplex.iter().enumerate() {
                        blend[i] += nu * (t.v[j] / t.volume).to_f64();
                    }
                    total += nu;
                }
                let largest = l.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                let rem = l
                    .iter()
                    .zip(&blend)
                    .map(|(a, b)| (a - b / total).abs())
                    .fold(0.0, f64::max);
                assert!(largest > r * 1e-3, "{largest}");
                remainders.push(rem);
            }
            eprintln!("{name}, beta {beta}: remainders {remainders:.3?}");
            // Bounded: the remainder settles (to a direction-dependent constant).
            let last = remainders[3];
            assert!((remainders[2] - last).abs() < 1e-2 * last.max(1e-3) + 1e-6);
            assert!(last < 10.0);
        }
    }
}

#[test]
fn far_field_is_an_affine_blend_plus_a_bounded_remainder() {
    far_field("star", ControlShape::polygon(star_polygon(7)).unwrap());
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    far_field(
        "icosphere",
        ControlShape::new(perturb(&v, &mut Rng(8), 0.1), f).unwrap(),
    );
    let (v, f) = nonmanifold_sheet();
    far_field("sheet", ControlShape::new(v, f).unwrap());
}

/// Similarity invariance includes reflections (the invariance tests use proper rotations):
/// a reflection flips the sign of every Vol(S_p), hence of every sine and every V_p^j, and the
/// products are unchanged.
fn reflected<const N: usize>(v: Vec<Point<f64, N>>, f: Vec<[usize; N]>) {
    let mirror = |p: &Point<f64, N>| {
        let mut q = *p;
        q[0] = -q[0];
        q
    };
    for w in [Weighting::Unit, Weighting::ridge_distance(1.0)] {
        let a = YanSchaefer::new(
            ControlShape::new(v.clone(), f.clone()).unwrap(),
            1.5,
            w.clone(),
        )
        .unwrap();
        let mv: Vec<Point<f64, N>> = v.iter().map(mirror).collect();
        let b = YanSchaefer::new(ControlShape::new(mv, f.clone()).unwrap(), 1.5, w).unwrap();
        let mut rng = Rng(9);
        for _ in 0..100 {
            let x = rng.point::<N>(2.0);
            let l = eval(&a, x);
            let scale = l.iter().fold(1.0f64, |m, c| m.max(c.abs()));
            assert!(max_diff(&l, &eval(&b, mirror(&x))) < 1e-13 * scale);
        }
    }
}

#[test]
fn reflection_invariance() {
    let (v, e) = graph();
    reflected(v, e);
    let (v, f) = nonmanifold_sheet();
    reflected(v, f);
    let (v, f) = cross_polytope::<4>();
    reflected(perturb(&v, &mut Rng(10), 0.1), f);
}

/// Multiplying c by a positive constant multiplies every weight by it: the coordinates do not
/// change (so c = 1 and c = 7 are the same member).
#[test]
fn scaling_c_by_a_constant_changes_nothing() {
    let (v, f) = dented_cube();
    let shape = ControlShape::new(v, f).unwrap();
    let a = YanSchaefer::new(shape.clone(), 1.0, Weighting::Unit).unwrap();
    let b = YanSchaefer::new(shape, 1.0, Weighting::custom(|_, _| 7.0)).unwrap();
    let mut rng = Rng(11);
    for _ in 0..100 {
        let x = rng.point::<3>(2.0);
        assert!(max_diff(&eval(&a, x), &eval(&b, x)) < 1e-14);
    }
}
