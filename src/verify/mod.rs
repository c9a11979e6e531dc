//! Checking the paper's identities yourself, on your own shapes and points.
//!
//! The test suite of the crate checks every identity the book states; this module gives the
//! same tools to users:
//!
//! - [`Literal`]: the paper's formulas written literally (Eqs. 4 to 7 in 2D, 10 to 13 in any
//!   dimension, the closed form of `W`, the blend of simplex coordinates, and the
//!   Floater–Hormann–Kós weights of Section 3 in [`fhk_weights`]), evaluated in `f64` or in
//!   double-double arithmetic ([`DoubleDouble`], about 32 digits) through one generic
//!   implementation ([`Arithmetic`]). It shares no code with the crate's evaluation paths: it
//!   reads only the shape's vertices, facets and pairs.
//! - checks that evaluate an identity at your points and report the worst residual and where
//!   it occurs ([`Report`]): [`partition_of_unity`], [`linear_precision`], [`closed_form_w`],
//!   [`literal_formulas`], [`blend`], [`law_of_sines`] (`kappa_N`), [`batch_equals_single`],
//!   and [`interpolation_limit`] (the coordinates approaching a facet, a ridge or a vertex,
//!   with the measured rate).
//!
//! ```
//! use gbc::verify::{self, DoubleDouble, Literal};
//! use gbc::{ControlShape, Point, YanSchaefer};
//!
//! let shape = ControlShape::polygon([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]])
//!     .unwrap();
//! let coords = YanSchaefer::standard(shape).unwrap();
//! let points: Vec<Point<f64, 2>> =
//!     (0..50).map(|i| Point::from([0.1 * i as f64 - 1.0, 0.37])).collect();
//!
//! let report = verify::literal_formulas(&coords, &points).unwrap();
//! assert!(report.passes(1e-13), "{report}");
//! let report = verify::closed_form_w(&coords, &points).unwrap();
//! assert!(report.passes(1e-12), "{report}");
//!
//! // The literal weights themselves, with 32 digits.
//! let w = Literal::of(&coords).weights::<DoubleDouble>(&points[3]).unwrap();
//! assert!(w.total.to_f64() > 0.0);
//! ```

mod checks;
mod dd;
mod literal;

pub use checks::{
    batch_equals_single, blend, closed_form_w, interpolation_limit, law_of_sines, linear_precision,
    literal_formulas, partition_of_unity, Failure, Identity, Limit, Report,
};
pub use dd::{Arithmetic, DoubleDouble};
pub use literal::{fhk_weights, kappa, DForm, Literal, LiteralWeights, PairTerms};
