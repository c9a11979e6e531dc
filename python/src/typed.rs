//! Values that exist in one of eight static types, `f32` or `f64` times dimension 2 to 5, and
//! the one macro that dispatches over them.
//!
//! Python decides the precision and the dimension at run time (from the dtype and the shape of
//! `V`); the crate needs both at compile time. A [`Typed<K>`] holds a `K::Of<T, N>` for one of
//! the eight combinations, and [`dispatch!`](crate::dispatch) runs one generic expression on it.
//! Coordinates, vertices and bindings are kinds; a new operation (e.g. gradients) is one generic
//! function called through `dispatch!`.

use crate::arrays::Scalar;

/// A family of types indexed by the scalar and the dimension.
pub(crate) trait Kind {
    /// The type for scalar `T` in dimension `N`.
    type Of<T: Scalar, const N: usize>: Send + Sync;
}

/// A `K::Of<T, N>` for `N` in 2..=5.
pub(crate) enum ByDim<K: Kind, T: Scalar> {
    D2(K::Of<T, 2>),
    D3(K::Of<T, 3>),
    D4(K::Of<T, 4>),
    D5(K::Of<T, 5>),
}

/// A `K::Of<T, N>` for `T` in {`f32`, `f64`} and `N` in 2..=5.
pub(crate) enum Typed<K: Kind> {
    F32(ByDim<K, f32>),
    F64(ByDim<K, f64>),
}

impl<K: Kind> Typed<K> {
    /// The dimension `N`.
    pub(crate) fn dim(&self) -> usize {
        match self {
            Typed::F32(v) => v.dim(),
            Typed::F64(v) => v.dim(),
        }
    }
    /// The NumPy dtype of the scalar.
    pub(crate) fn dtype<'py>(
        &self,
        py: pyo3::Python<'py>,
    ) -> pyo3::Bound<'py, numpy::PyArrayDescr> {
        match self {
            Typed::F32(_) => numpy::dtype::<f32>(py),
            Typed::F64(_) => numpy::dtype::<f64>(py),
        }
    }
    /// The dtype name (`"float32"` or `"float64"`).
    pub(crate) fn dtype_name(&self) -> &'static str {
        match self {
            Typed::F32(_) => "float32",
            Typed::F64(_) => "float64",
        }
    }
}

impl<K: Kind, T: Scalar> ByDim<K, T> {
    /// The dimension `N`.
    pub(crate) fn dim(&self) -> usize {
        match self {
            ByDim::D2(_) => 2,
            ByDim::D3(_) => 3,
            ByDim::D4(_) => 4,
            ByDim::D5(_) => 5,
        }
    }
}

/// Runs a generic expression on whichever of the eight types a [`Typed`] holds.
///
/// - `dispatch!(value, x => expr)`: binds the content to `x` and evaluates `expr` (of one type
///   for all eight arms).
/// - `dispatch!(value, x => map expr)`: `expr` is a `Result` of another kind's value for the
///   same scalar and dimension; the result is re-wrapped as a `Typed` of that kind.
#[macro_export]
macro_rules! dispatch {
    ($value:expr, $x:ident => map $body:expr) => {{
        use $crate::typed::{ByDim, Typed};
        match $value {
            Typed::F32(ByDim::D2($x)) => $body.map(|y| Typed::F32(ByDim::D2(y))),
            Typed::F32(ByDim::D3($x)) => $body.map(|y| Typed::F32(ByDim::D3(y))),
            Typed::F32(ByDim::D4($x)) => $body.map(|y| Typed::F32(ByDim::D4(y))),
            Typed::F32(ByDim::D5($x)) => $body.map(|y| Typed::F32(ByDim::D5(y))),
            Typed::F64(ByDim::D2($x)) => $body.map(|y| Typed::F64(ByDim::D2(y))),
            Typed::F64(ByDim::D3($x)) => $body.map(|y| Typed::F64(ByDim::D3(y))),
            Typed::F64(ByDim::D4($x)) => $body.map(|y| Typed::F64(ByDim::D4(y))),
            Typed::F64(ByDim::D5($x)) => $body.map(|y| Typed::F64(ByDim::D5(y))),
        }
    }};
    ($value:expr, $x:ident => $body:expr) => {{
        use $crate::typed::{ByDim, Typed};
        match $value {
            Typed::F32(ByDim::D2($x)) => $body,
            Typed::F32(ByDim::D3($x)) => $body,
            Typed::F32(ByDim::D4($x)) => $body,
            Typed::F32(ByDim::D5($x)) => $body,
            Typed::F64(ByDim::D2($x)) => $body,
            Typed::F64(ByDim::D3($x)) => $body,
            Typed::F64(ByDim::D4($x)) => $body,
            Typed::F64(ByDim::D5($x)) => $body,
        }
    }};
}
