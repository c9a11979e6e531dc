//! The verification module for users (`gbc::verify`): its checks pass on the crate's
//! coordinates, find and locate a deliberate error, and reject bad input with a typed error.

use super::common::*;
use gbc::verify::{self, DoubleDouble, Identity, Literal};
use gbc::{
    BarycentricCoordinates, ControlShape, EvalError, Point, ShapeError, Weighting, Workspace,
    YanSchaefer,
};

fn points<const N: usize>(seed: u64, n: usize) -> Vec<Point<f64, N>> {
    let mut rng = Rng(seed);
    (0..n).map(|_| rng.point::<N>(2.0)).collect()
}

fn all_pass<const N: usize>(shape: ControlShape<f64, N>, beta: f64) {
    for w in [Weighting::Unit, Weighting::ridge_distance(1.0)] {
        let c = YanSchaefer::new(shape.clone(), beta, w).unwrap();
        let p = points::<N>(N as u64, 60);
        let v = shape.vertices();
        for (report, tol) in [
            (verify::partition_of_unity(&c, &p).unwrap(), 1e-14),
            (verify::linear_precision(&c, v, &p).unwrap(), 1e-14),
            (verify::closed_form_w(&c, &p).unwrap(), 1e-11),
            (verify::literal_formulas(&c, &p).unwrap(), 1e-13),
            (verify::blend(&c, &p).unwrap(), 1e-13),
            (verify::batch_equals_single(&c, &p).unwrap(), 0.0),
            (verify::law_of_sines(&shape), 1e-12),
        ] {
            eprintln!("N = {N}: {report}");
            assert!(report.passes(tol), "{report}");
            assert!(report.checked > 0);
        }
    }
}

#[test]
fn checks_pass_on_the_crates_coordinates() {
    all_pass(ControlShape::polygon(star_polygon(9)).unwrap(), 1.0);
    let (v, e) = graph();
    all_pass(ControlShape::new(v, e).unwrap(), 2.0);
    let (v, f) = nonmanifold_sheet();
    all_pass(ControlShape::new(v, f).unwrap(), 2.0);
    let (v, f) = cross_polytope::<4>();
    all_pass(
        ControlShape::new(perturb(&v, &mut Rng(3), 0.1), f).unwrap(),
        1.0,
    );
}

/// A construction with a deliberate error at one point (index 5, vertex 2), one-point and
/// batch alike, and batches that differ from single points at point 7.
struct Faulty(YanSchaefer<f64, 2>, Vec<Point<f64, 2>>);

impl BarycentricCoordinates<f64, 2> for Faulty {
    fn vertex_count(&self) -> usize {
        self.0.vertex_count()
    }
    fn evaluate(
        &self,
        x: &Point<f64, 2>,
        ws: &mut Workspace<f64, 2>,
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        self.0.evaluate(x, ws, out)?;
        if *x == self.1[5] {
            out[2] += 1e-6;
        }
        Ok(())
    }
    fn evaluate_rows(
        &self,
        points: &[Point<f64, 2>],
        ws: &mut Workspace<f64, 2>,
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.vertex_count();
        for (x, row) in points.iter().zip(out.chunks_exact_mut(n)) {
            self.evaluate(x, ws, row)?;
            if *x == self.1[7] {
                row[1] += 1e-9;
            }
        }
        Ok(())
    }
    fn weights(
        &self,
        x: &Point<f64, 2>,
        ws: &mut Workspace<f64, 2>,
        out: &mut [f64],
    ) -> Result<f64, EvalError> {
        self.0.weights(x, ws, out)
    }
}

#[test]
fn checks_find_and_locate_an_error() {
    let shape = ControlShape::polygon(star_polygon(6)).unwrap();
    let p = points::<2>(1, 20);
    let faulty = Faulty(YanSchaefer::standard(shape.clone()).unwrap(), p.clone());
    let r = verify::partition_of_unity(&faulty, &p).unwrap();
    assert_eq!((r.identity, r.point), (Identity::PartitionOfUnity, Some(5)));
    assert!(r.worst > 1e-7 && !r.passes(1e-12), "{r}");
    let r = verify::linear_precision(&faulty, shape.vertices(), &p).unwrap();
    assert_eq!(r.point, Some(5));
    assert!(!r.passes(1e-12));
    let r = verify::batch_equals_single(&faulty, &p).unwrap();
    assert_eq!((r.point, r.vertex), (Some(7), Some(1)));
    assert!((r.worst - 1e-9).abs() < 1e-12, "{r}");
    assert!(r.to_string().contains("at point 7 (vertex 1)"), "{r}");
}

#[test]
fn interpolation_limit_measures_the_rate() {
    let square = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
    let c = YanSchaefer::standard(square.clone()).unwrap();
    let h = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
    // The middle of the bottom edge (facet 0), approached from above.
    let lim =
        verify::interpolation_limit(&c, &square, 0, &[0.5, 0.5], &Point::from([0.0, 1.0]), &h)
            .unwrap();
    assert!((lim.rate - 1.0).abs() < 1e-3, "{lim:?}");
    assert!((lim.worst_ratio() - 0.5).abs() < 1e-3, "{lim:?}");
    // A vertex (the facet's first vertex, vertex 0), approached from outside.
    let lim =
        verify::interpolation_limit(&c, &square, 0, &[1.0, 0.0], &Point::from([-1.0, -2.0]), &h)
            .unwrap();
    assert!((lim.rate - 1.0).abs() < 1e-2, "{lim:?}");
    // Bad targets.
    let bad = |facet, w: [f64; 2]| {
        verify::interpolation_limit(&c, &square, facet, &w, &Point::from([0.0, 1.0]), &h)
            .unwrap_err()
    };
    assert_eq!(
        bad(9, [0.5, 0.5]).error,
        EvalError::InvalidWeight { pair: 9 }
    );
    assert_eq!(
        bad(0, [0.5, 0.6]).error,
        EvalError::InvalidWeight { pair: 0 }
    );
    assert_eq!(
        bad(0, [1.5, -0.5]).error,
        EvalError::InvalidWeight { pair: 0 }
    );
}

#[test]
fn literal_rejects_bad_input() {
    let shape = ControlShape::polygon(star_polygon(5)).unwrap();
    assert_eq!(
        Literal::new(shape.clone(), 0.0, Weighting::Unit).unwrap_err(),
        ShapeError::InvalidBeta
    );
    assert_eq!(
        Literal::new(shape.clone(), f64::NAN, Weighting::Unit).unwrap_err(),
        ShapeError::InvalidBeta
    );
    assert!(matches!(
        Literal::new(shape.clone(), 1.0, Weighting::ridge_distance(f64::INFINITY)),
        Err(ShapeError::InvalidParameter { .. })
    ));
    let lit = Literal::new(shape.clone(), 0.5, Weighting::Unit).unwrap();
    let v = shape.vertices();
    // On a facet and at a vertex the literal weights are infinite: a typed error.
    assert!(matches!(
        lit.weights::<DoubleDouble>(&((v[0] + v[1]) * 0.5)),
        Err(EvalError::OnBoundary { .. })
    ));
    assert!(matches!(
        lit.weights::<f64>(&v[3]),
        Err(EvalError::OnBoundary { .. })
    ));
    assert_eq!(
        lit.weights::<f64>(&Point::from([f64::NAN, 0.0]))
            .unwrap_err(),
        EvalError::NonFinitePoint { axis: 0 }
    );
    let bad_c = Literal::new(shape, 1.0, Weighting::custom(|_, _| -1.0)).unwrap();
    assert_eq!(
        bad_c.weights::<f64>(&Point::from([3.0, 3.0])).unwrap_err(),
        EvalError::InvalidWeight { pair: 0 }
    );
}

/// The literal weights in f64 and in double-double agree away from the shape, and their W is
/// the closed form.
#[test]
fn literal_weights_in_both_arithmetics() {
    let (v, f) = dented_cube();
    let lit = Literal::new(
        ControlShape::new(v, f).unwrap(),
        2.0,
        Weighting::ridge_distance(-1.0),
    )
    .unwrap();
    for x in points::<3>(4, 30) {
        let (a, b) = (lit.weights::<f64>(&x), lit.weights::<DoubleDouble>(&x));
        let (Ok(a), Ok(b)) = (a, b) else { continue };
        assert!((a.total / b.total.to_f64() - 1.0).abs() < 1e-10);
        let closed = lit.closed_form_w::<DoubleDouble>(&x).unwrap();
        assert!(((b.total - closed) / closed).to_f64().abs() < 1e-28);
    }
}

/// The reference's limit: the literal d in double-double cancels near a facet, keeping about
/// 32 - 2 log10(L / h) digits, so `closed_form_w` is exact to rounding at 1e-8 from an edge of
/// the unit square but reports about 1e-9 at 1e-12 and 1e-6 at 1e-14: the reference's error,
/// not the crate's (the crate's W matches the stable form there).
#[test]
fn closed_form_w_near_a_facet_is_limited_by_the_literal_d() {
    let square = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
    let c = YanSchaefer::standard(square).unwrap();
    let at = |h: f64| {
        verify::closed_form_w(&c, &[Point::from([0.3, h])])
            .unwrap()
            .worst
    };
    let (r8, r12, r14) = (at(1e-8), at(1e-12), at(1e-14));
    eprintln!("closed form of W at 1e-8, 1e-12, 1e-14: {r8:.2e}, {r12:.2e}, {r14:.2e}");
    assert!(r8 < 1e-14);
    assert!(r12 > 1e-11 && r12 < 1e-7);
    assert!(r14 > 1e-8 && r14 < 1e-4);
    // With the cancellation-free d the reference agrees with the crate at 1e-14 too.
    let stable = Literal::of(&c).with_d_form(gbc::verify::DForm::Stable);
    let x = Point::from([0.3, 1e-14]);
    let closed = stable.closed_form_w::<DoubleDouble>(&x).unwrap();
    let mut w = vec![0.0; 4];
    let total = c.weights(&x, &mut Workspace::new(), &mut w).unwrap();
    assert!(
        (DoubleDouble::new(total) / closed - DoubleDouble::ONE)
            .to_f64()
            .abs()
            < 1e-13
    );
}
