//! The package's exceptions, carrying the crate's messages.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    gbc,
    ShapeError,
    PyValueError,
    "A control shape or its parameters are invalid (the message names the vertex, facet, pair \
     or walk position at fault), or an array describing the shape has the wrong shape."
);

pyo3::create_exception!(
    gbc,
    EvaluationError,
    PyValueError,
    "Coordinates could not be evaluated at a query point (a NaN or infinite coordinate, a pole, \
     a point on the boundary for homogeneous weights, ...). The message names the row of X; the \
     attribute `row` holds it."
);

/// A crate construction error as a Python `ShapeError`.
pub(crate) fn shape_error(e: gbc::ShapeError) -> PyErr {
    ShapeError::new_err(e.to_string())
}

/// An evaluation failure at one row of the query points.
#[derive(Clone, Debug)]
pub(crate) struct RowError {
    /// The row of X (index of the point).
    pub(crate) row: usize,
    /// What the crate reported there.
    pub(crate) error: gbc::EvalError,
}

impl RowError {
    /// The Python `EvaluationError`, with the row in its message and as its `row` attribute.
    pub(crate) fn into_py(self, py: Python<'_>, what: &str) -> PyErr {
        let err = EvaluationError::new_err(format!("row {} of {what}: {}", self.row, self.error));
        if let Err(e) = err.value(py).setattr("row", self.row) {
            return e;
        }
        err
    }
}
