//! An independent reference: double-double arithmetic (about 32 digits) and the paper's
//! formulas written literally (Gram determinants, `d = sum |Vol| - |Vol(f)|`), evaluated at the
//! exact floating-point inputs. Both live in the library now (`gbc::verify`), so users have the
//! same reference as the tests; this module keeps the suite's names for them.
#![allow(dead_code)]

pub use gbc::verify::DoubleDouble as DD;
use gbc::verify::Literal;
use gbc::{ControlShape, Point, Weighting};

/// The coordinates at `x` from the paper's formulas in double-double. `alpha`: `None` for
/// c = 1, `Some(a)` for c = |X - ridge centroid|^a.
pub fn reference<const N: usize>(
    shape: &ControlShape<f64, N>,
    beta: i32,
    alpha: Option<i32>,
    x: &Point<f64, N>,
) -> Vec<f64> {
    let weighting = alpha.map_or(Weighting::Unit, |a| Weighting::ridge_distance(a as f64));
    Literal::new(shape.clone(), beta as f64, weighting)
        .expect("valid parameters")
        .coordinates::<DD>(x)
        .expect("a point off the shape")
}

#[test]
fn double_double_arithmetic() {
    let third = DD::ONE / DD::new(3.0);
    let back = third * DD::new(3.0) - DD::ONE;
    assert!(back.to_f64().abs() < 1e-31);
    let r2 = DD::new(2.0).sqrt();
    assert!((r2 * r2 - DD::new(2.0)).to_f64().abs() < 1e-31);
}
