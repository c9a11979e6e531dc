//! Cage deformation: points bound to a construction by their coordinates.

use crate::arrays::{self, Scalar};
use crate::batch::{drive, Threads};
use crate::coords::{coordinate_rows, Coordinates, DynCoords};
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
/// thread). On failure, the points are evaluated block by block to name the first bad row.
fn bind<T: Scalar, const N: usize>(
    py: Python<'_>,
    c: &DynCoords<T, N>,
    x: &pyo3::Bound<'_, PyAny>,
    threads: &Threads,
) -> PyResult<Bound<T, N>> {
    let points = arrays::points::<T, N>(py, x, "X")?;
    let vertex_count = c.vertex_count();
    let bound = py.detach(|| {
        threads.run(|parallel| {
            if parallel {
                gbc::Binding::par_new(c, &points)
            } else {
                gbc::Binding::new(c, &points)
            }
        })
    });
    match bound {
        Ok(binding) => Ok(Bound {
            binding,
            vertex_count,
        }),
        Err(error) => {
            let located = py.detach(|| {
                let mut scratch = vec![T::zero(); points.len() * vertex_count];
                let kernel = |first: usize,
                              pts: &[Point<T, N>],
                              ws: &mut Workspace<T, N>,
                              rows: &mut [T],
                              _: Option<&mut [T]>| {
                    coordinate_rows(c, first, pts, ws, rows)
                };
                threads.run(|parallel| {
                    drive(&points, &mut scratch, vertex_count, None, parallel, &kernel)
                })
            });
            Err(match located {
                Err(e) => e.into_py(py, "X"),
                Ok(()) => RowError::eval(0, error).into_py(py, "X"),
            })
        }
    }
}

/// The bound points for the cage vertices `V_new`, as a new `(k, N)` array.
fn deform<'py, T: Scalar, const N: usize>(
    py: Python<'py>,
    b: &Bound<T, N>,
    v_new: &pyo3::Bound<'py, PyAny>,
    threads: &Threads,
) -> PyResult<pyo3::Bound<'py, PyAny>> {
    let cage = arrays::points::<T, N>(py, v_new, "V_new")?;
    if cage.len() != b.vertex_count {
        return Err(PyValueError::new_err(format!(
            "V_new must have shape ({}, {N}): one new position per cage vertex, got {} rows",
            b.vertex_count,
            cage.len()
        )));
    }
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

/// Points bound to a construction by their coordinates, for cage deformation.
///
/// `Binding(coords, X, *, threads=None)` computes the coordinates of the rows of `X` (shape
/// `(k, N)`) once; `deform(V_new)` then moves the points with the cage: point `i` goes to
/// `sum_v lambda_v(X[i]) V_new[v]`, a matrix product with no geometry recomputed. The rest pose
/// (`V_new = V`) maps every point to itself, and an affine motion of the cage moves every point
/// by that motion.
///
/// Raises `EvaluationError` naming the first row of `X` that cannot be evaluated.
#[pyclass(frozen, module = "gbc", name = "Binding")]
pub(crate) struct Binding {
    inner: Typed<BindingKind>,
    len: usize,
    vertex_count: usize,
}

#[pymethods]
impl Binding {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (coords, X, *, threads = None))]
    fn new(
        py: Python<'_>,
        coords: &pyo3::Bound<'_, Coordinates>,
        X: &pyo3::Bound<'_, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<Self> {
        let threads = Threads::from_arg(threads)?;
        let inner = dispatch!(&coords.get().inner, c => map bind(py, &**c, X, &threads))?;
        let (len, vertex_count) = dispatch!(&inner, b => sizes(b));
        Ok(Binding {
            inner,
            len,
            vertex_count,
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
            "gbc.Binding(points={}, vertex_count={}, dim={}, dtype={})",
            self.len,
            self.vertex_count,
            self.inner.dim(),
            self.inner.dtype_name()
        )
    }
}
