//! The coordinate classes: a base class holding any construction of the crate (in any
//! supported dimension and precision) with the evaluation methods, and one subclass per
//! construction with its constructors.

use crate::arrays::{self, Precision, Scalar};
use crate::batch::{drive, Threads};
use crate::dispatch;
use crate::errors::{shape_error, Failure, RowError, ShapeError};
use crate::typed::{ByDim, Kind, Typed};
use gbc::{BarycentricCoordinates, ControlShape, Point, Weighting, Workspace};
use numpy::PyArrayMethods;
use pyo3::prelude::*;

/// Any construction of the crate, behind its common interface.
pub(crate) type DynCoords<T, const N: usize> = dyn BarycentricCoordinates<T, N> + Send + Sync;

/// A construction behind the common interface.
fn boxed<T: Scalar, const N: usize, C>(c: C) -> Box<DynCoords<T, N>>
where
    C: BarycentricCoordinates<T, N> + Send + Sync + 'static,
{
    Box::new(c)
}

/// The kind of coordinate objects.
pub(crate) struct CoordsKind;
impl Kind for CoordsKind {
    type Of<T: Scalar, const N: usize> = Box<DynCoords<T, N>>;
}

/// The kind of vertex lists.
pub(crate) struct VerticesKind;
impl Kind for VerticesKind {
    type Of<T: Scalar, const N: usize> = Vec<Point<T, N>>;
}

/// The vertices `V` in the precision of their dtype and the dimension of their shape.
fn read_vertices(py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<Typed<VerticesKind>> {
    let dim = arrays::vertex_dimension(py, v)?;
    let precision = arrays::precision_of(py, v)?;
    fn by_dim<T: Scalar>(
        py: Python<'_>,
        v: &Bound<'_, PyAny>,
        dim: usize,
    ) -> PyResult<ByDim<VerticesKind, T>> {
        Ok(match dim {
            2 => ByDim::D2(arrays::vertices(py, v)?),
            3 => ByDim::D3(arrays::vertices(py, v)?),
            4 => ByDim::D4(arrays::vertices(py, v)?),
            5 => ByDim::D5(arrays::vertices(py, v)?),
            d if d < 2 => {
                return Err(shape_error(gbc::ShapeError::UnsupportedDimension {
                    dimension: d,
                }))
            }
            d => {
                return Err(ShapeError::new_err(format!(
                    "the Python package supports dimensions N = 2 to 5, but V has N = {d} columns"
                )))
            }
        })
    }
    Ok(match precision {
        Precision::F32 => Typed::F32(by_dim(py, v, dim)?),
        Precision::F64 => Typed::F64(by_dim(py, v, dim)?),
    })
}

/// Builds a construction from vertices of any supported precision and dimension.
trait Make {
    /// The construction over `v`, or a `ShapeError`.
    fn make<T: Scalar>(&self, v: ByDim<VerticesKind, T>) -> PyResult<ByDim<CoordsKind, T>>;
}

/// Facets given as rows of `N` vertex indices (flat, `cols` per row).
fn facet_rows<const N: usize>(flat: &[usize], cols: usize) -> PyResult<Vec<[usize; N]>> {
    if cols != N {
        return Err(ShapeError::new_err(format!(
            "F must have shape (m, {N}): {N} vertex indices per facet in {N} dimensions, got {cols} per row"
        )));
    }
    Ok(flat
        .chunks_exact(N)
        .map(|f| std::array::from_fn(|i| f[i]))
        .collect())
}

/// The facets `F`, read without knowing the dimension yet.
struct Facets {
    flat: Vec<usize>,
    cols: usize,
}

impl Facets {
    fn read(py: Python<'_>, f: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (flat, cols) = arrays::indices(py, f, "F", "facet", 2, None)?;
        Ok(Facets { flat, cols })
    }
    fn rows<const N: usize>(&self) -> PyResult<Vec<[usize; N]>> {
        facet_rows(&self.flat, self.cols)
    }
}

/// The topology of a Yan–Schaefer control shape.
enum Topology {
    /// The closed polygon through the vertices in order (2D).
    Polygon,
    /// The open polyline through the vertices in order (2D).
    Polyline,
    /// A closed walk through vertex indices (2D).
    Walk(Vec<usize>),
    /// Facets paired by the cyclic rule.
    Facets(Facets),
    /// Facets with explicit pairs.
    Pairs(Facets, Vec<[usize; 2]>),
}

/// A Yan–Schaefer construction: topology and parameters.
struct YsMake {
    topology: Topology,
    beta: f64,
    alpha: Option<f64>,
}

impl YsMake {
    /// The shape in 2D, where polygons, polylines and walks exist.
    fn shape2<T: Scalar>(&self, v: Vec<Point<T, 2>>) -> PyResult<ControlShape<T, 2>> {
        match &self.topology {
            Topology::Polygon => ControlShape::polygon(v).map_err(shape_error),
            Topology::Polyline => ControlShape::polyline(v).map_err(shape_error),
            Topology::Walk(walk) => ControlShape::closed_walk(v, walk).map_err(shape_error),
            _ => self.shape(v),
        }
    }

    /// The shape from facets, in any dimension.
    fn shape<T: Scalar, const N: usize>(
        &self,
        v: Vec<Point<T, N>>,
    ) -> PyResult<ControlShape<T, N>> {
        match &self.topology {
            Topology::Facets(f) => ControlShape::new(v, f.rows()?).map_err(shape_error),
            Topology::Pairs(f, pairs) => {
                ControlShape::with_pairs(v, f.rows()?, pairs).map_err(shape_error)
            }
            Topology::Polygon | Topology::Polyline | Topology::Walk(_) => {
                Err(ShapeError::new_err(format!(
                    "polygons, polylines and closed walks are 2-D shapes, but V has N = {N} columns; give the facets F"
                )))
            }
        }
    }

    /// The coordinates over `shape` with this `beta` and `alpha`.
    fn finish<T: Scalar, const N: usize>(
        &self,
        shape: ControlShape<T, N>,
    ) -> PyResult<Box<DynCoords<T, N>>> {
        let weighting = match self.alpha {
            None => Weighting::Unit,
            Some(a) => Weighting::ridge_distance(T::param(a)),
        };
        let c =
            gbc::YanSchaefer::new(shape, T::param(self.beta), weighting).map_err(shape_error)?;
        Ok(boxed(c))
    }
}

impl Make for YsMake {
    fn make<T: Scalar>(&self, v: ByDim<VerticesKind, T>) -> PyResult<ByDim<CoordsKind, T>> {
        Ok(match v {
            ByDim::D2(v) => ByDim::D2(self.finish(self.shape2(v)?)?),
            ByDim::D3(v) => ByDim::D3(self.finish(self.shape(v)?)?),
            ByDim::D4(v) => ByDim::D4(self.finish(self.shape(v)?)?),
            ByDim::D5(v) => ByDim::D5(self.finish(self.shape(v)?)?),
        })
    }
}

/// The classic constructions (each in one dimension).
enum ClassicMake {
    MeanValue2d,
    Wachspress,
    DiscreteHarmonic,
    MeanValue3d(Facets),
}

impl Make for ClassicMake {
    fn make<T: Scalar>(&self, v: ByDim<VerticesKind, T>) -> PyResult<ByDim<CoordsKind, T>> {
        let (name, wanted) = match self {
            ClassicMake::MeanValue2d => ("MeanValue2d", 2),
            ClassicMake::Wachspress => ("Wachspress", 2),
            ClassicMake::DiscreteHarmonic => ("DiscreteHarmonic", 2),
            ClassicMake::MeanValue3d(_) => ("MeanValue3d", 3),
        };
        let found = v.dim();
        Ok(match (self, v) {
            (ClassicMake::MeanValue2d, ByDim::D2(v)) => {
                ByDim::D2(boxed(gbc::MeanValue2d::new(v).map_err(shape_error)?))
            }
            (ClassicMake::Wachspress, ByDim::D2(v)) => ByDim::D2(boxed(
                gbc::FloaterHormannKos::wachspress(v).map_err(shape_error)?,
            )),
            (ClassicMake::DiscreteHarmonic, ByDim::D2(v)) => ByDim::D2(boxed(
                gbc::FloaterHormannKos::discrete_harmonic(v).map_err(shape_error)?,
            )),
            (ClassicMake::MeanValue3d(f), ByDim::D3(v)) => ByDim::D3(boxed(
                gbc::MeanValue3d::new(v, f.rows()?).map_err(shape_error)?,
            )),
            _ => {
                return Err(ShapeError::new_err(format!(
                    "{name} is defined in {wanted} dimensions: V must have shape (n, {wanted}), but it has {found} columns"
                )))
            }
        })
    }
}

/// The base object of every construction, in the precision and dimension of its vertices.
fn construct<M: Make>(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    make: &M,
    params: String,
) -> PyResult<Coordinates> {
    let inner = match read_vertices(py, v)? {
        Typed::F32(v) => Typed::F32(make.make(v)?),
        Typed::F64(v) => Typed::F64(make.make(v)?),
    };
    let vertex_count = dispatch!(&inner, c => c.vertex_count());
    Ok(Coordinates {
        inner,
        vertex_count,
        params,
    })
}

/// The coordinates at every point (rows of `X`) into a new `(k, n)` array.
fn coordinates_impl<'py, T: Scalar, const N: usize>(
    py: Python<'py>,
    c: &DynCoords<T, N>,
    x: &Bound<'py, PyAny>,
    threads: &Threads,
) -> PyResult<Bound<'py, PyAny>> {
    let points = arrays::points::<T, N>(py, x, "X")?;
    let n = c.vertex_count();
    let out = arrays::zeros::<T>(py, &[points.len(), n])?;
    {
        let mut out_rw = out.try_readwrite()?;
        let rows = out_rw.as_slice_mut()?;
        let kernel =
            |first: usize,
             pts: &[Point<T, N>],
             ws: &mut Workspace<T, N>,
             rows: &mut [T],
             _: Option<&mut [T]>| { coordinate_rows(c, first, pts, ws, rows) };
        py.detach(|| threads.run(|parallel| drive(&points, rows, n, None, parallel, &kernel)))
            .map_err(|e| e.into_py(py, "X"))?;
    }
    Ok(out.into_any())
}

/// One block of coordinate rows (`evaluate_rows`); if it fails, the points one at a time to
/// find the first failing row.
pub(crate) fn coordinate_rows<T: Scalar, const N: usize>(
    c: &DynCoords<T, N>,
    first: usize,
    pts: &[Point<T, N>],
    ws: &mut Workspace<T, N>,
    rows: &mut [T],
) -> Result<(), RowError> {
    if c.evaluate_rows(pts, ws, rows).is_ok() {
        return Ok(());
    }
    let n = c.vertex_count();
    for (i, (x, row)) in pts.iter().zip(rows.chunks_exact_mut(n)).enumerate() {
        c.evaluate(x, ws, row)
            .map_err(|error| RowError::eval(first + i, error))?;
    }
    // Every point evaluates on its own: the rows now hold exactly what `evaluate_rows` promises.
    Ok(())
}

/// The coordinates and their gradients at every point (rows of `X`): the gradients as a new
/// `(k, n, N)` array (`[i, v, j] = d lambda_v / d x_j` at `X[i]`, the crate's layout) and, if
/// `with_values`, the coordinates as a new `(k, n)` array (else they go to a scratch buffer).
/// `construction` (the class name) names a construction without gradients in the error.
fn gradients_impl<'py, T: Scalar, const N: usize>(
    py: Python<'py>,
    c: &DynCoords<T, N>,
    x: &Bound<'py, PyAny>,
    threads: &Threads,
    with_values: bool,
    construction: &str,
) -> PyResult<(Option<Bound<'py, PyAny>>, Bound<'py, PyAny>)> {
    let points = arrays::points::<T, N>(py, x, "X")?;
    let n = c.vertex_count();
    let k = points.len();
    let grads = arrays::zeros::<T>(py, &[k, n, N])?;
    let values = if with_values {
        Some(arrays::zeros::<T>(py, &[k, n])?)
    } else {
        None
    };
    {
        let mut grads_rw = grads.try_readwrite()?;
        let side = grads_rw.as_slice_mut()?;
        let mut values_rw = values.as_ref().map(|v| v.try_readwrite()).transpose()?;
        let mut scratch = Vec::new();
        let rows = match values_rw.as_mut() {
            Some(v) => v.as_slice_mut()?,
            None => {
                scratch.resize(k * n, T::zero());
                &mut scratch[..]
            }
        };
        let kernel = |first: usize,
                      pts: &[Point<T, N>],
                      ws: &mut Workspace<T, N>,
                      rows: &mut [T],
                      grads: Option<&mut [T]>| {
            let Some(grads) = grads else {
                // Not reachable (`drive` gives every block its part); never a panic.
                let error = gbc::EvalError::BufferLength {
                    expected: pts.len() * n * N,
                    found: 0,
                };
                return Err(RowError::eval(first, error));
            };
            gradient_rows(c, first, pts, ws, rows, grads)
        };
        py.detach(|| {
            threads.run(|parallel| drive(&points, rows, n, Some((side, n * N)), parallel, &kernel))
        })
        .map_err(|e| e.into_py_for(py, "X", construction))?;
    }
    Ok((values.map(Bound::into_any), grads.into_any()))
}

/// One block of coordinate rows and their gradients (`gradient_rows`); if it fails, the points
/// one at a time to find the first failing row. Gradients that are not finite are an error
/// (never an infinity or a NaN in the output).
pub(crate) fn gradient_rows<T: Scalar, const N: usize>(
    c: &DynCoords<T, N>,
    first: usize,
    pts: &[Point<T, N>],
    ws: &mut Workspace<T, N>,
    rows: &mut [T],
    grads: &mut [T],
) -> Result<(), RowError> {
    let n = c.vertex_count();
    if c.gradient_rows(pts, ws, rows, grads).is_err() {
        for (i, (x, (row, grad))) in pts
            .iter()
            .zip(rows.chunks_exact_mut(n).zip(grads.chunks_exact_mut(n * N)))
            .enumerate()
        {
            c.evaluate_with_gradients(x, ws, row, grad)
                .map_err(|error| RowError::eval(first + i, error))?;
        }
    }
    if let Some(i) = grads
        .chunks_exact(n * N)
        .position(|g| g.iter().any(|d| !d.is_finite()))
    {
        return Err(RowError {
            row: first + i,
            error: Failure::NonFiniteGradients,
        });
    }
    Ok(())
}

/// The homogeneous weights `(k, n)` and their sums `(k,)` at every point.
fn weights_impl<'py, T: Scalar, const N: usize>(
    py: Python<'py>,
    c: &DynCoords<T, N>,
    x: &Bound<'py, PyAny>,
    threads: &Threads,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let points = arrays::points::<T, N>(py, x, "X")?;
    let n = c.vertex_count();
    let w = arrays::zeros::<T>(py, &[points.len(), n])?;
    let sums = arrays::zeros::<T>(py, &[points.len()])?;
    {
        let mut w_rw = w.try_readwrite()?;
        let mut sums_rw = sums.try_readwrite()?;
        let rows = w_rw.as_slice_mut()?;
        let side = sums_rw.as_slice_mut()?;
        let kernel = |first: usize,
                      pts: &[Point<T, N>],
                      ws: &mut Workspace<T, N>,
                      rows: &mut [T],
                      mut sums: Option<&mut [T]>| {
            for (i, (x, row)) in pts.iter().zip(rows.chunks_exact_mut(n)).enumerate() {
                let sum = c
                    .weights(x, ws, row)
                    .map_err(|error| RowError::eval(first + i, error))?;
                if !sum.is_finite() || row.iter().any(|w| !w.is_finite()) {
                    return Err(RowError {
                        row: first + i,
                        error: Failure::NonFiniteWeights,
                    });
                }
                if let Some(slot) = sums.as_deref_mut().and_then(|s| s.get_mut(i)) {
                    *slot = sum;
                }
            }
            Ok(())
        };
        py.detach(|| {
            threads.run(|parallel| drive(&points, rows, n, Some((side, 1)), parallel, &kernel))
        })
        .map_err(|e| e.into_py(py, "X"))?;
    }
    Ok((w.into_any(), sums.into_any()))
}

/// Generalized barycentric coordinates over a control shape: the common base class of
/// `YanSchaefer`, `MeanValue2d`, `Wachspress`, `DiscreteHarmonic` and `MeanValue3d`.
///
/// The precision follows the dtype of the vertices `V` (float32 computes in float32, any other
/// real dtype in float64) and the dimension N is `V.shape[1]` (2 to 5). Query points `X` of
/// shape `(k, N)` are converted to that precision; results have one row per point.
#[pyclass(subclass, frozen, module = "gbc", name = "BarycentricCoordinates")]
pub(crate) struct Coordinates {
    pub(crate) inner: Typed<CoordsKind>,
    vertex_count: usize,
    /// The construction's parameters for `repr`.
    params: String,
}

#[pymethods]
impl Coordinates {
    /// The coordinates at each row of `X` (shape `(k, N)`), as a new `(k, n)` array of this
    /// object's dtype: row `i` holds `lambda_v(X[i])` for the `n` vertices, summing to 1, with
    /// `lambda @ V == X` (linear precision); on a facet, the facet's barycentric coordinates;
    /// at a vertex, the unit coordinate.
    ///
    /// `X` may have any real dtype and memory layout (it is converted). Runs without the GIL on
    /// all cores (`threads=None`), on `threads` threads, or sequentially (`threads=1`); the
    /// results are the same bit for bit.
    ///
    /// Raises `EvaluationError` naming the first row of `X` that cannot be evaluated (a NaN or
    /// infinite coordinate, a pole of the construction), `ValueError` if `X` does not have
    /// shape `(k, N)`, `TypeError` if it does not hold real numbers.
    #[allow(non_snake_case)]
    #[pyo3(signature = (X, *, threads = None))]
    fn coordinates<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let threads = Threads::from_arg(threads)?;
        dispatch!(&self.inner, c => coordinates_impl(py, &**c, X, &threads))
    }

    /// The homogeneous weights at each row of `X`: a pair `(w, W)` with `w` of shape `(k, n)`
    /// and `W = w.sum(axis=1)` of shape `(k,)`, so that the coordinates are `w / W[:, None]`.
    ///
    /// These are the construction's unscaled weights, for checking the paper's identities; they
    /// are infinite on the boundary (an `EvaluationError` naming the row and the facet) and can
    /// overflow very close to it or very far from the shape (an `EvaluationError` too: never a
    /// NaN or an infinity in the output). Use `coordinates` for coordinates. Same conversions,
    /// threads and errors as `coordinates`.
    #[allow(non_snake_case)]
    #[pyo3(signature = (X, *, threads = None))]
    fn weights<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let threads = Threads::from_arg(threads)?;
        dispatch!(&self.inner, c => weights_impl(py, &**c, X, &threads))
    }

    /// The gradients of the coordinates at each row of `X` (shape `(k, N)`), as a new
    /// `(k, n, N)` array of this object's dtype: `G[i, v, j]` is `d lambda_v / d x_j` at
    /// `X[i]`. At every point the gradients sum to zero over the vertices
    /// (`G.sum(axis=1) == 0`) and `V.T @ G[i] == I` (the derivative of linear precision).
    ///
    /// On a facet or at a vertex (where the values snap to the boundary's) it raises
    /// `EvaluationError` naming the row and the facet; across a facet's interior the gradient
    /// is continuous, so a point moved off the facet by a small distance gives its value there
    /// (at a vertex, and in 3D across the lines through mesh edges, the coordinates are not
    /// differentiable). Same conversions, threads and
    /// other errors as `coordinates`; a construction that does not provide gradients raises
    /// `EvaluationError` naming the construction (its `row` is None).
    #[allow(non_snake_case)]
    #[pyo3(signature = (X, *, threads = None))]
    fn gradients<'py>(
        slf: &Bound<'py, Self>,
        X: &Bound<'py, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let threads = Threads::from_arg(threads)?;
        let class = slf.get_type().qualname()?.to_string();
        let (_, grads) =
            dispatch!(&slf.get().inner, c => gradients_impl(py, &**c, X, &threads, false, &class))?;
        Ok(grads)
    }

    /// The coordinates and their gradients at each row of `X` in one pass: a pair
    /// `(lam, G)` with `lam` of shape `(k, n)` (equal to `coordinates(X)` bit for bit) and `G`
    /// of shape `(k, n, N)` (equal to `gradients(X)` bit for bit). Same conversions, threads
    /// and errors as `gradients`.
    #[allow(non_snake_case)]
    #[pyo3(signature = (X, *, threads = None))]
    fn coordinates_and_gradients<'py>(
        slf: &Bound<'py, Self>,
        X: &Bound<'py, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let threads = Threads::from_arg(threads)?;
        let class = slf.get_type().qualname()?.to_string();
        let (values, grads) =
            dispatch!(&slf.get().inner, c => gradients_impl(py, &**c, X, &threads, true, &class))?;
        let values = values.ok_or_else(|| {
            pyo3::exceptions::PyRuntimeError::new_err("the coordinates were not computed")
        })?;
        Ok((values, grads))
    }

    /// The number of vertices n (the number of coordinates per point).
    #[getter]
    fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// The dimension N (the number of columns of `V` and `X`).
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// The NumPy dtype of the results (float64 or float32, from the dtype of `V`).
    #[getter]
    fn dtype<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArrayDescr> {
        self.inner.dtype(py)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let me = slf.get();
        let class = slf.get_type().qualname()?;
        let params = if me.params.is_empty() {
            String::new()
        } else {
            format!(", {}", me.params)
        };
        Ok(format!(
            "gbc.{class}(vertex_count={}, dim={}, dtype={}{params})",
            me.vertex_count,
            me.inner.dim(),
            me.inner.dtype_name()
        ))
    }
}

/// The family of Yan & Schaefer (SGP 2019) over a control shape with simplicial facets, in 2
/// to 5 dimensions.
///
/// `YanSchaefer(V, F=None, *, beta=1.0, alpha=None)`: vertices `V` of shape `(n, N)`, facets
/// `F` of shape `(m, N)` (vertex indices, paired around each ridge by the cyclic rule of the
/// Rust crate's `ControlShape::new`). `F=None` in 2D is the closed polygon through `V` in
/// order (convex or not). `beta >= 1` is the fall-off exponent; `alpha=None` weights every
/// pair by c = 1, `alpha=a` by c = |X - ridge centre|^a (in 2D the paper's |P_i - X|^a).
///
/// Other shapes: `YanSchaefer.polyline`, `.closed_walk` (skeletons) and `.with_pairs`.
/// Raises `ShapeError` with the crate's message (naming the vertex, facet or pair at fault).
#[pyclass(extends = Coordinates, frozen, module = "gbc")]
pub(crate) struct YanSchaefer {
    beta: f64,
    alpha: Option<f64>,
}

impl YanSchaefer {
    fn create(
        py: Python<'_>,
        v: &Bound<'_, PyAny>,
        topology: Topology,
        beta: f64,
        alpha: Option<f64>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let alpha_text = alpha.map_or("None".to_string(), |a| format!("{a:?}"));
        let params = format!("beta={beta:?}, alpha={alpha_text}");
        let make = YsMake {
            topology,
            beta,
            alpha,
        };
        let base = construct(py, v, &make, params)?;
        Ok(PyClassInitializer::from(base).add_subclass(YanSchaefer { beta, alpha }))
    }
}

#[pymethods]
impl YanSchaefer {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V, F = None, *, beta = 1.0, alpha = None))]
    fn new(
        py: Python<'_>,
        V: &Bound<'_, PyAny>,
        F: Option<&Bound<'_, PyAny>>,
        beta: f64,
        alpha: Option<f64>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let topology = match F {
            None => Topology::Polygon,
            Some(f) => Topology::Facets(Facets::read(py, f)?),
        };
        Self::create(py, V, topology, beta, alpha)
    }

    /// Coordinates over the open polyline through the 2-D vertices `V` in order (segments
    /// `(0, 1), (1, 2), ...`; each inner corner counts on both sides).
    #[staticmethod]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V, *, beta = 1.0, alpha = None))]
    fn polyline<'py>(
        py: Python<'py>,
        V: &Bound<'py, PyAny>,
        beta: f64,
        alpha: Option<f64>,
    ) -> PyResult<Bound<'py, Self>> {
        Bound::new(py, Self::create(py, V, Topology::Polyline, beta, alpha)?)
    }

    /// Coordinates over the closed walk `walk[0], walk[1], ..., walk[-1], walk[0]` through the
    /// 2-D vertices `V` (Section 6.1 of the paper): vertices may repeat, so a skeleton tree is
    /// the walk around it (Figure 4: `[0, 1, 6, 1, 2, 3, 5, 3, 4, 3, 2, 1]`). `walk` is a 1-D
    /// integer array; a position whose two neighbours coincide is flat and adds nothing.
    #[staticmethod]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V, walk, *, beta = 1.0, alpha = None))]
    fn closed_walk<'py>(
        py: Python<'py>,
        V: &Bound<'py, PyAny>,
        walk: &Bound<'py, PyAny>,
        beta: f64,
        alpha: Option<f64>,
    ) -> PyResult<Bound<'py, Self>> {
        let (walk, _) = arrays::indices(py, walk, "walk", "position", 1, None)?;
        Bound::new(py, Self::create(py, V, Topology::Walk(walk), beta, alpha)?)
    }

    /// Coordinates with an explicit list of facet pairs: `pairs` of shape `(p, 2)` holds rows
    /// of `F`, each pair two facets sharing N - 1 vertices, each counted once (full control over
    /// which N-simplices are blended).
    #[staticmethod]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V, F, pairs, *, beta = 1.0, alpha = None))]
    fn with_pairs<'py>(
        py: Python<'py>,
        V: &Bound<'py, PyAny>,
        F: &Bound<'py, PyAny>,
        pairs: &Bound<'py, PyAny>,
        beta: f64,
        alpha: Option<f64>,
    ) -> PyResult<Bound<'py, Self>> {
        let facets = Facets::read(py, F)?;
        let (flat, _) = arrays::indices(py, pairs, "pairs", "pair", 2, Some(2))?;
        let pairs = flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
        Bound::new(
            py,
            Self::create(py, V, Topology::Pairs(facets, pairs), beta, alpha)?,
        )
    }

    /// The fall-off exponent beta.
    #[getter]
    fn beta(&self) -> f64 {
        self.beta
    }

    /// The exponent of the weight function c = |X - ridge centre|^alpha, or None for c = 1.
    #[getter]
    fn alpha(&self) -> Option<f64> {
        self.alpha
    }
}

/// A classic construction's base object and subclass initializer.
fn classic<S: pyo3::PyClass<BaseType = Coordinates>>(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    make: ClassicMake,
    sub: S,
) -> PyResult<PyClassInitializer<S>> {
    let base = construct(py, v, &make, String::new())?;
    Ok(PyClassInitializer::from(base).add_subclass(sub))
}

/// Mean value coordinates (Floater 2003; Hormann & Floater 2006) of the closed polygon through
/// the 2-D vertices `V` (shape `(n, 2)`), convex or not, on the whole plane.
///
/// `MeanValue2d(V)`. Raises `ShapeError` for fewer than 3 vertices, non-finite ones or a
/// zero-length edge; `EvaluationError` where the weights' sum vanishes (only possible for a
/// self-intersecting polygon).
#[pyclass(extends = Coordinates, frozen, module = "gbc")]
pub(crate) struct MeanValue2d;

#[pymethods]
impl MeanValue2d {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V))]
    fn new(py: Python<'_>, V: &Bound<'_, PyAny>) -> PyResult<PyClassInitializer<Self>> {
        classic(py, V, ClassicMake::MeanValue2d, MeanValue2d)
    }
}

/// Wachspress coordinates of the strictly convex polygon through the 2-D vertices `V` (the
/// Floater–Hormann–Kós family with alpha = 0).
///
/// `Wachspress(V)`. Smooth inside the polygon; outside they have poles, where `coordinates`
/// raises `EvaluationError`. Raises `ShapeError` unless the polygon is strictly convex.
#[pyclass(extends = Coordinates, frozen, module = "gbc")]
pub(crate) struct Wachspress;

#[pymethods]
impl Wachspress {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V))]
    fn new(py: Python<'_>, V: &Bound<'_, PyAny>) -> PyResult<PyClassInitializer<Self>> {
        classic(py, V, ClassicMake::Wachspress, Wachspress)
    }
}

/// Discrete harmonic coordinates of the strictly convex polygon through the 2-D vertices `V`
/// (the Floater–Hormann–Kós family with alpha = 2).
///
/// `DiscreteHarmonic(V)`. Defined inside the polygon (they are not positive everywhere);
/// outside they have poles, where `coordinates` raises `EvaluationError`. Raises `ShapeError`
/// unless the polygon is strictly convex.
#[pyclass(extends = Coordinates, frozen, module = "gbc")]
pub(crate) struct DiscreteHarmonic;

#[pymethods]
impl DiscreteHarmonic {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V))]
    fn new(py: Python<'_>, V: &Bound<'_, PyAny>) -> PyResult<PyClassInitializer<Self>> {
        classic(py, V, ClassicMake::DiscreteHarmonic, DiscreteHarmonic)
    }
}

/// Mean value coordinates (Ju, Schaefer & Warren 2005) of a closed, consistently oriented
/// triangle mesh: vertices `V` of shape `(n, 3)`, triangles `F` of shape `(m, 3)`.
///
/// `MeanValue3d(V, F)`. Raises `ShapeError` for bad input or a mesh that is not closed and
/// consistently oriented (naming the edge and triangle).
#[pyclass(extends = Coordinates, frozen, module = "gbc")]
pub(crate) struct MeanValue3d;

#[pymethods]
impl MeanValue3d {
    #[new]
    #[allow(non_snake_case)]
    #[pyo3(signature = (V, F))]
    fn new(
        py: Python<'_>,
        V: &Bound<'_, PyAny>,
        F: &Bound<'_, PyAny>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let facets = Facets::read(py, F)?;
        classic(py, V, ClassicMake::MeanValue3d(facets), MeanValue3d)
    }
}
