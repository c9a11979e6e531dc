//! Cage deformation: points bound to a construction by their coordinates.

use crate::arrays::{self, Scalar};
use crate::batch::{drive, Threads};
use crate::coords::{coordinate_rows, gradient_rows, Coordinates, DynCoords};
use crate::dispatch;
use crate::errors::RowError;
use crate::typed::{Kind, Typed};
use gbc::{Point, Workspace};
use numpy::PyArrayMethods;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The crate's binding, with the dimension of its points in the type.
pub(crate) struct Bound<T: Scalar, const N: usize> {
    binding: gbc::Binding<T>,
    vertex_count: usize,
}

/// The number of bound points and of cage vertices.
fn sizes<T: Scalar, const N: usize>(b: &Bound<T, N>) -> (usize, usize) {
    (b.binding.len(), b.vertex_count)
}

/// The kind of bindings.
pub(crate) struct BindingKind;
impl Kind for BindingKind {
    type Of<T: Scalar, const N: usize> = Bound<T, N>;
}

/// Binds the rows of `X` to `c` (the crate's `Binding::par_new`, or `Binding::new` for one
/// thread; with `gradients`, `Binding::par_with_gradients` or `Binding::with_gradients`). On
/// failure, the points are evaluated block by block to name the first bad row (`construction`,
/// the class name of `c`, names a construction without gradients).
fn bind<T: Scalar, const N: usize>(
    py: Python<'_>,
    c: &DynCoords<T, N>,
    x: &pyo3::Bound<'_, PyAny>,
    gradients: bool,
    threads: &Threads,
    construction: &str,
) -> PyResult<Bound<T, N>> {
    let points = arrays::points::<T, N>(py, x, "X")?;
    let vertex_count = c.vertex_count();
    let bound = py.detach(|| {
        threads.run(|parallel| match (gradients, parallel) {
            (false, true) => gbc::Binding::par_new(c, &points),
            (false, false) => gbc::Binding::new(c, &points),
            (true, true) => gbc::Binding::par_with_gradients(c, &points),
            (true, false) => gbc::Binding::with_gradients(c, &points),
        })
    });
    let error = match bound {
        Ok(binding) => {
            return Ok(Bound {
                binding,
                vertex_count,
            })
        }
        Err(error) => error,
    };
    let located = py.detach(|| {
        let mut scratch = vec![T::zero(); points.len() * vertex_count];
        let mut grads = vec![T::zero(); if gradients { scratch.len() * N } else { 0 }];
        let kernel = |first: usize,
                      pts: &[Point<T, N>],
                      ws: &mut Workspace<T, N>,
                      rows: &mut [T],
                      side: Option<&mut [T]>| match side {
            Some(grads) => gradient_rows(c, first, pts, ws, rows, grads),
            None => coordinate_rows(c, first, pts, ws, rows),
        };
        let side = gradients.then_some((&mut grads[..], vertex_count * N));
        threads.run(|parallel| drive(&points, &mut scratch, vertex_count, side, parallel, &kernel))
    });
    Err(match located {
        Err(e) => e.into_py_for(py, "X", construction),
        Ok(()) => RowError::eval(0, error).into_py_for(py, "X", construction),
    })
}

/// The new cage positions `V_new`, checked to have one row per cage vertex.
fn cage<T: Scalar, const N: usize>(
    py: Python<'_>,
    b: &Bound<T, N>,
    v_new: &pyo3::Bound<'_, PyAny>,
) -> PyResult<Vec<Point<T, N>>> {
    let cage = arrays::points::<T, N>(py, v_new, "V_new")?;
    if cage.len() != b.vertex_count {
        return Err(PyValueError::new_err(format!(
            "V_new must have shape ({}, {N}): one new position per cage vertex, got {} rows",
            b.vertex_count,
            cage.len()
        )));
    }
    Ok(cage)
}

/// The bound points for the cage vertices `V_new`, as a new `(k, N)` array.
fn deform<'py, T: Scalar, const N: usize>(
    py: Python<'py>,
    b: &Bound<T, N>,
    v_new: &pyo3::Bound<'py, PyAny>,
    threads: &Threads,
) -> PyResult<pyo3::Bound<'py, PyAny>> {
    let cage = cage(py, b, v_new)?;
    let out = arrays::zeros::<T>(py, &[b.binding.len(), N])?;
    {
        let mut out_rw = out.try_readwrite()?;
        let flat = out_rw.as_slice_mut()?;
        let moved: &mut [Point<T, N>] = bytemuck::try_cast_slice_mut(flat).map_err(|e| {
            PyRuntimeError::new_err(format!("the output array cannot hold points: {e}"))
        })?;
        py.detach(|| {
            threads.run(|parallel| {
                if parallel {
                    b.binding.par_deform_into(&cage, moved)
                } else {
                    b.binding.deform_into(&cage, moved)
                }
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    Ok(out.into_any())
}

/// The Jacobians of the deformation at the bound points for the cage vertices `V_new`, as a
/// new `(k, N, N)` array: `J[i, j, l] = d y_j / d x_l` at bound point `i`.
fn jacobians<'py, T: Scalar, const N: usize>(
    py: Python<'py>,
    b: &Bound<T, N>,
    v_new: &pyo3::Bound<'py, PyAny>,
    threads: &Threads,
) -> PyResult<pyo3::Bound<'py, PyAny>> {
    if !b.binding.has_gradients() {
        return Err(PyValueError::new_err(
            "this Binding was made without gradients: bind with Binding(coords, X, gradients=True) for Jacobians",
        ));
    }
    let cage = cage(py, b, v_new)?;
    let out = arrays::zeros::<T>(py, &[b.binding.len(), N, N])?;
    {
        let mut out_rw = out.try_readwrite()?;
        let flat = out_rw.as_slice_mut()?;
        let matrices: &mut [nalgebra::SMatrix<T, N, N>] = bytemuck::try_cast_slice_mut(flat)
            .map_err(|e| {
                PyRuntimeError::new_err(format!("the output array cannot hold matrices: {e}"))
            })?;
        py.detach(|| {
            threads.run(|parallel| {
                // The crate's matrices are column-major; transposed in place, their storage is
                // the row-major (k, N, N) layout of NumPy.
                if parallel {
                    use rayon::prelude::*;
                    b.binding.par_jacobians_into(&cage, matrices)?;
                    matrices.par_iter_mut().for_each(|m| m.transpose_mut());
                } else {
                    b.binding.jacobians_into(&cage, matrices)?;
                    matrices.iter_mut().for_each(|m| m.transpose_mut());
                }
                Ok::<(), gbc::EvalError>(())
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    Ok(out.into_any())
}

/// Points bound to a construction by their coordinates, for cage deformation.
///
/// `Binding(coords, X, *, gradients=False, threads=None)` computes the coordinates of the rows
/// of `X` (shape `(k, N)`) once; `deform(V_new)` then moves the points with the cage: point `i`
/// goes to `sum_v lambda_v(X[i]) V_new[v]`, a matrix product with no geometry recomputed. The
/// rest pose (`V_new = V`) maps every point to itself, and an affine motion of the cage moves
/// every point by that motion.
///
/// With `gradients=True` the binding also holds the coordinates' gradients, and
/// `jacobians(V_new)` gives the Jacobian of the deformation map at every bound point
/// (`sum_v V_new[v] grad lambda_v(X[i])^T`), e.g. to carry normals with its inverse transpose.
///
/// Raises `EvaluationError` naming the first row of `X` that cannot be evaluated (with
/// `gradients=True`, also a point on the cage's boundary, where the gradients are not
/// evaluated, naming the facet).
#[pyclass(frozen, module = "gbc", name = "Binding")]
pub(crate) struct Binding {
    inner: Typed<BindingKind>,
    len: usize,
    vertex_count: usize,
    has_gradients: bool,
}

#[pymethods]
impl Binding {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (coords, X, *, gradients = false, threads = None))]
    fn new(
        py: Python<'_>,
        coords: &pyo3::Bound<'_, Coordinates>,
        X: &pyo3::Bound<'_, PyAny>,
        gradients: bool,
        threads: Option<i64>,
    ) -> PyResult<Self> {
        let threads = Threads::from_arg(threads)?;
        let class = coords.get_type().qualname()?.to_string();
        let inner = dispatch!(&coords.get().inner, c => map bind(py, &**c, X, gradients, &threads, &class))?;
        let (len, vertex_count) = dispatch!(&inner, b => sizes(b));
        Ok(Binding {
            inner,
            len,
            vertex_count,
            has_gradients: gradients,
        })
    }

    /// The bound points for new cage vertex positions `V_new` (shape `(n, N)`, one row per
    /// vertex of the construction, in its order): a new `(k, N)` array. Runs without the GIL,
    /// with the same `threads` keyword as `coordinates` (bit-identical for any value).
    #[allow(non_snake_case)]
    #[pyo3(signature = (V_new, *, threads = None))]
    fn deform<'py>(
        &self,
        py: Python<'py>,
        V_new: &pyo3::Bound<'py, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<pyo3::Bound<'py, PyAny>> {
        let threads = Threads::from_arg(threads)?;
        dispatch!(&self.inner, b => deform(py, b, V_new, &threads))
    }

    /// The Jacobians of the deformation map at the bound points for new cage vertex positions
    /// `V_new` (shape `(n, N)`): a new `(k, N, N)` array with `J[i] = sum_v V_new[v] (grad
    /// lambda_v(X[i]))^T`, so `J[i, j, l] = d y_j / d x_l` for the deformed point `y`. The rest
    /// pose (`V_new = V`) gives the identity and an affine motion `x -> A x + t` of the cage
    /// gives `A` everywhere. Normals move with `inv(J[i]).T`.
    ///
    /// Needs a binding made with `gradients=True` (else `ValueError`). Runs without the GIL with
    /// the same `threads` keyword as `deform` (bit-identical for any value).
    #[allow(non_snake_case)]
    #[pyo3(signature = (V_new, *, threads = None))]
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        V_new: &pyo3::Bound<'py, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<pyo3::Bound<'py, PyAny>> {
        let threads = Threads::from_arg(threads)?;
        dispatch!(&self.inner, b => jacobians(py, b, V_new, &threads))
    }

    /// Whether the binding holds the coordinates' gradients (made with `gradients=True`), so
    /// that `jacobians` is available.
    #[getter]
    fn has_gradients(&self) -> bool {
        self.has_gradients
    }

    /// The number of bound points k.
    fn __len__(&self) -> usize {
        self.len
    }

    /// The number of cage vertices n.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// The dimension N.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// The NumPy dtype of the deformed points (that of the coordinates).
    #[getter]
    fn dtype<'py>(&self, py: Python<'py>) -> pyo3::Bound<'py, numpy::PyArrayDescr> {
        self.inner.dtype(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "gbc.Binding(points={}, vertex_count={}, dim={}, dtype={}, gradients={})",
            self.len,
            self.vertex_count,
            self.inner.dim(),
            self.inner.dtype_name(),
            if self.has_gradients { "True" } else { "False" }
        )
    }
}
