//! The Python package `gbc`: the crate's coordinates on NumPy arrays.
//!
//! Conventions as libigl's: vertices `V` of shape `(n, N)`, facets `F` of shape `(m, N)`, query
//! points `X` of shape `(k, N)`, results with one row per point. The precision follows the
//! dtype of `V` (float32 or float64) and the dimension is `V.shape[1]` (2 to 5).
//!
//! - [`arrays`]: checked conversions of NumPy inputs and fresh NumPy outputs;
//! - [`typed`]: the eight (precision, dimension) combinations and the one `dispatch!` macro;
//! - [`batch`]: blocks of rows on rayon threads without the GIL, the first failing row named;
//! - [`coords`]: the coordinate classes (coordinates, weights, gradients); [`binding`]: cage
//!   deformation and its Jacobians;
//! - [`errors`]: `ShapeError` and `EvaluationError`.
#![forbid(unsafe_code)]

mod arrays;
mod batch;
mod binding;
mod coords;
mod errors;
mod typed;

use pyo3::prelude::*;

/// Generalized barycentric coordinates in any dimension: the family of Yan & Schaefer (SGP
/// 2019) over polygons, polylines, skeletons, triangle meshes and simplicial complexes in 2 to
/// 5 dimensions, and the classic mean value, Wachspress and discrete harmonic coordinates.
///
/// Arrays follow libigl's conventions: vertices `V` (n, N), facets `F` (m, N), query points
/// `X` (k, N); `coordinates(X)` returns (k, n) and `gradients(X)` (k, n, N). Batches run
/// without the GIL on all cores, bit for bit as the Rust crate `gbc`.
#[pymodule(name = "gbc")]
fn gbc_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<coords::Coordinates>()?;
    m.add_class::<coords::YanSchaefer>()?;
    m.add_class::<coords::MeanValue2d>()?;
    m.add_class::<coords::Wachspress>()?;
    m.add_class::<coords::DiscreteHarmonic>()?;
    m.add_class::<coords::MeanValue3d>()?;
    m.add_class::<binding::Binding>()?;
    m.add("ShapeError", py.get_type::<errors::ShapeError>())?;
    m.add("EvaluationError", py.get_type::<errors::EvaluationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
