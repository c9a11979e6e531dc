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
     a point on the boundary for homogeneous weights or gradients, ...). The message names the \
     row of X; the attribute `row` holds it. When the construction itself cannot do what was \
     asked (it does not provide gradients), the message names the construction and `row` is \
     None."
);

/// A crate construction error as a Python `ShapeError`.
pub(crate) fn shape_error(e: gbc::ShapeError) -> PyErr {
    ShapeError::new_err(e.to_string())
}

/// Why a point could not be evaluated.
#[derive(Clone, Debug)]
pub(crate) enum Failure {
    /// What the crate reported.
    Eval(gbc::EvalError),
    /// The crate returned homogeneous weights that are not finite (they overflow next to the
    /// boundary or far from the shape); the package reports it instead of returning them.
    NonFiniteWeights,
    /// The crate returned gradients that are not finite (an overflow of the precision; the crate
    /// promises finite gradients off the boundary, so this is a guard); the package reports it
    /// instead of returning them.
    NonFiniteGradients,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Eval(e) => e.fmt(f),
            Failure::NonFiniteWeights => write!(
                f,
                "the homogeneous weights are not finite here (they overflow this close to the boundary or this far from the shape; the coordinates are defined)"
            ),
            Failure::NonFiniteGradients => write!(
                f,
                "the gradients are not finite here (they overflow this precision; the coordinates are defined)"
            ),
        }
    }
}

/// An evaluation failure at one row of the query points.
#[derive(Clone, Debug)]
pub(crate) struct RowError {
    /// The row of X (index of the point).
    pub(crate) row: usize,
    /// What went wrong there.
    pub(crate) error: Failure,
}

impl RowError {
    /// The crate's error `error` at `row`.
    pub(crate) fn eval(row: usize, error: gbc::EvalError) -> Self {
        RowError {
            row,
            error: Failure::Eval(error),
        }
    }

    /// The Python `EvaluationError`, with the row in its message and as its `row` attribute.
    pub(crate) fn into_py(self, py: Python<'_>, what: &str) -> PyErr {
        let err = EvaluationError::new_err(format!("row {} of {what}: {}", self.row, self.error));
        if let Err(e) = err.value(py).setattr("row", self.row) {
            return e;
        }
        err
    }

    /// Whether the failure is the construction's rather than the point's: it does not provide
    /// gradients (every point would fail the same way).
    fn is_the_constructions(&self) -> bool {
        matches!(
            self.error,
            Failure::Eval(gbc::EvalError::NoGradients | gbc::EvalError::MissingWeightGradient)
        )
    }

    /// [`RowError::into_py`] for a failure that may be the construction's: then the message
    /// names the construction (`construction`, its class name) instead of a row, and `row` is
    /// None.
    pub(crate) fn into_py_for(self, py: Python<'_>, what: &str, construction: &str) -> PyErr {
        if !self.is_the_constructions() {
            return self.into_py(py, what);
        }
        let err = EvaluationError::new_err(format!("{construction}: {}", self.error));
        if let Err(e) = err.value(py).setattr("row", py.None()) {
            return e;
        }
        err
    }
}
