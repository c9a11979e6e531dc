//! NumPy arrays in and out: checked conversions (any real dtype, any memory layout) and fresh
//! output arrays.
//!
//! Inputs are copied into Rust vectors while the GIL is held, so no other Python thread can
//! change them while the computation runs without the GIL. Outputs are allocated by NumPy and
//! filled in place.

use crate::errors::ShapeError;
use gbc::Point;
use numpy::{Element, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyTuple;

/// The scalar types the package computes in: `f64` and `f32`.
pub(crate) trait Scalar: gbc::Real + Element + bytemuck::Pod + Send + Sync {
    /// Converts a Python float (a parameter such as `beta`) to this type.
    fn param(x: f64) -> Self;
}
impl Scalar for f64 {
    fn param(x: f64) -> Self {
        x
    }
}
impl Scalar for f32 {
    fn param(x: f64) -> Self {
        x as f32
    }
}

/// The precision a construction computes in, chosen by the dtype of its vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Precision {
    F32,
    F64,
}

/// The `numpy` module, imported once.
fn numpy(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))
        .map(|m| m.bind(py))
}

/// `numpy.asarray(obj)`, checked to hold real numbers (floats or integers of any width).
/// Booleans, complex numbers, strings and objects are refused: converting them would be wrong
/// or surprising.
fn real_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let a = numpy(py)?.call_method1("asarray", (obj,))?;
    let dtype = a.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold real numbers (a float or integer array), got dtype {}",
            dtype.str()?
        )));
    }
    Ok(a)
}

/// The shape of an array as Python prints it, for messages.
fn shape_text(a: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(a.getattr("shape")?.str()?.to_string())
}

/// The number of dimensions of an array.
fn ndim(a: &Bound<'_, PyAny>) -> PyResult<usize> {
    a.getattr("ndim")?.extract()
}

/// The precision of computations over the vertices `obj`: float32 arrays compute in `f32`,
/// everything else (float64, integers, other floats) in `f64`.
pub(crate) fn precision_of<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<Precision> {
    if obj.cast::<PyArray2<f32>>().is_ok() {
        return Ok(Precision::F32);
    }
    if obj.cast::<PyArray2<f64>>().is_ok() {
        return Ok(Precision::F64);
    }
    let a = real_array(py, obj, "V")?;
    let dtype = a.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let size: usize = dtype.getattr("itemsize")?.extract()?;
    Ok(if kind == "f" && size == 4 {
        Precision::F32
    } else {
        Precision::F64
    })
}

/// `obj` as a C-contiguous 2-D array of `T`: the array itself if it already is one, else a
/// converted copy. A wrong number of dimensions is reported through `bad_shape`.
fn real_matrix<'py, T: Scalar>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
    bad_shape: fn(String) -> PyErr,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    if let Ok(a) = obj.cast::<PyArray2<T>>() {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
    let a = real_array(py, obj, name)?;
    if ndim(&a)? != 2 {
        return Err(bad_shape(format!(
            "{name} must be a 2-D array (one row per point), got shape {}",
            shape_text(&a)?
        )));
    }
    let a = numpy(py)?.call_method1("ascontiguousarray", (a, numpy::dtype::<T>(py)))?;
    Ok(a.cast_into::<PyArray2<T>>()?)
}

/// The rows of the `(k, N)` array `obj` as points, converted to `T`.
fn rows_as_points<T: Scalar, const N: usize>(
    a: &Bound<'_, PyArray2<T>>,
    name: &str,
    what: &str,
    bad_shape: fn(String) -> PyErr,
) -> PyResult<Vec<Point<T, N>>> {
    let shape = a.shape();
    if shape[1] != N {
        return Err(bad_shape(format!(
            "{name} must have shape ({what}, {N}): {N} coordinates per row, as the shape's dimension; got shape ({}, {})",
            shape[0], shape[1]
        )));
    }
    let a = a.try_readonly()?;
    Ok(a.as_slice()?
        .chunks_exact(N)
        .map(Point::from_column_slice)
        .collect())
}

/// Query points: `obj` of shape `(k, N)`, any real dtype and layout, converted to `T`.
/// A wrong shape is a `ValueError`.
pub(crate) fn points<T: Scalar, const N: usize>(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Vec<Point<T, N>>> {
    let a = real_matrix::<T>(py, obj, name, PyValueError::new_err)?;
    rows_as_points(&a, name, "k", PyValueError::new_err)
}

/// Vertices of a control shape: `obj` of shape `(n, N)`. A wrong shape is a `ShapeError`.
pub(crate) fn vertices<T: Scalar, const N: usize>(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
) -> PyResult<Vec<Point<T, N>>> {
    let a = real_matrix::<T>(py, obj, "V", ShapeError::new_err)?;
    rows_as_points(&a, "V", "n", ShapeError::new_err)
}

/// The number of columns of the vertex array `obj` (its dimension N), checked to be 2-D.
pub(crate) fn vertex_dimension<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<usize> {
    if let Ok(a) = obj.cast::<PyArray2<f64>>() {
        return Ok(a.shape()[1]);
    }
    if let Ok(a) = obj.cast::<PyArray2<f32>>() {
        return Ok(a.shape()[1]);
    }
    let a = real_array(py, obj, "V")?;
    if ndim(&a)? != 2 {
        return Err(ShapeError::new_err(format!(
            "V must be a 2-D array of shape (n, N) (one row per vertex), got shape {}",
            shape_text(&a)?
        )));
    }
    a.getattr("shape")?.get_item(1)?.extract()
}

/// An integer index array (facets, pairs or a walk): `ndim` dimensions and, if given, `cols`
/// columns. Returns the indices row by row and the number of columns. A negative index is a
/// `ShapeError` naming the row (`"facet 3"`); non-integer arrays are a `TypeError` (an empty
/// array of any dtype is accepted).
pub(crate) fn indices<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
    row_name: &str,
    ndim_wanted: usize,
    cols: Option<usize>,
) -> PyResult<(Vec<usize>, usize)> {
    let np = numpy(py)?;
    let a = np.call_method1("asarray", (obj,))?;
    let dtype = a.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let size: usize = a.getattr("size")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u") && size > 0 {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer array of vertex or facet indices, got dtype {}",
            dtype.str()?
        )));
    }
    let shape_msg = || -> PyResult<String> {
        let want = match (ndim_wanted, cols) {
            (1, _) => "(m,)".to_string(),
            (_, Some(c)) => format!("(m, {c})"),
            _ => "(m, N)".to_string(),
        };
        Ok(format!(
            "{name} must have shape {want}, got shape {}",
            shape_text(&a)?
        ))
    };
    if ndim(&a)? != ndim_wanted {
        return Err(ShapeError::new_err(shape_msg()?));
    }
    let width = if ndim_wanted == 1 {
        1
    } else {
        a.getattr("shape")?.get_item(1)?.extract()?
    };
    if cols.is_some_and(|c| c != width) {
        return Err(ShapeError::new_err(shape_msg()?));
    }
    let values = if kind == "u" {
        index_values::<u64>(py, &a, row_name, width)?
    } else {
        index_values::<i64>(py, &a, row_name, width)?
    };
    Ok((values, width))
}

/// The entries of the integer array `a`, read as `I` (`u64` or `i64`) and checked to be
/// indices; an entry that is not names its row (`width` entries per row).
fn index_values<I>(
    py: Python<'_>,
    a: &Bound<'_, PyAny>,
    row_name: &str,
    width: usize,
) -> PyResult<Vec<usize>>
where
    I: Element + Copy + Default + PartialOrd + std::fmt::Display + TryInto<usize>,
{
    let a = numpy(py)?.call_method1("ascontiguousarray", (a, numpy::dtype::<I>(py)))?;
    let a = a.cast_into::<PyArrayDyn<I>>()?;
    let a = a.try_readonly()?;
    a.as_slice()?
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            v.try_into().map_err(|_| {
                let why = if v < I::default() {
                    "negative"
                } else {
                    "too large"
                };
                ShapeError::new_err(format!(
                    "{row_name} {} refers to index {v}, which is {why}",
                    i / width.max(1)
                ))
            })
        })
        .collect()
}

/// A new zero-filled array of `T` with this shape, allocated by NumPy (a `MemoryError` if it
/// does not fit, never a crash).
pub(crate) fn zeros<'py, T: Scalar>(
    py: Python<'py>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let shape = PyTuple::new(py, shape)?;
    let a = numpy(py)?.call_method1("zeros", (shape, numpy::dtype::<T>(py)))?;
    Ok(a.cast_into::<PyArrayDyn<T>>()?)
}
