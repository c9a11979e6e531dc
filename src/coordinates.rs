//! The interface shared by every coordinate construction of the crate.

use crate::dual::Dual;
use crate::error::EvalError;
use crate::lanes::{Lanes, WIDE};
use crate::{Point, Real};

/// Reusable scratch memory for evaluations.
///
/// Create one per thread and pass it to every call: it grows on first use to what the
/// construction needs and is reused afterwards, so evaluation allocates nothing in steady state.
#[derive(Clone, Debug, Default)]
pub struct Workspace<T: Real, const N: usize> {
    points: Vec<Point<T, N>>,
    scalars: Vec<T>,
    /// Scratch of the kernels that evaluate several points at a time.
    pub(crate) lanes: Vec<Lanes<T>>,
    /// The same for the kernels of eight lanes.
    pub(crate) wide_lanes: Vec<Lanes<T, WIDE>>,
    /// Scratch of the gradient evaluations, for one point and for several at a time.
    pub(crate) duals: Vec<Dual<T, N>>,
    pub(crate) dual_lanes: Vec<Dual<Lanes<T>, N>>,
}

impl<T: Real, const N: usize> Workspace<T, N> {
    /// An empty workspace.
    pub fn new() -> Self {
        Self {
            points: Vec::new(),
            scalars: Vec::new(),
            lanes: Vec::new(),
            wide_lanes: Vec::new(),
            duals: Vec::new(),
            dual_lanes: Vec::new(),
        }
    }

    /// Dual-number scratch of at least `len` values for a one-point gradient evaluation.
    pub(crate) fn duals(&mut self, len: usize) -> &mut [Dual<T, N>] {
        if self.duals.len() < len {
            self.duals.resize(len, Dual::new(T::zero(), [T::zero(); N]));
        }
        &mut self.duals[..len]
    }

    /// Buffers of at least the given lengths (growing them only if needed).
    pub(crate) fn buffers(
        &mut self,
        points: usize,
        scalars: usize,
    ) -> (&mut [Point<T, N>], &mut [T]) {
        if self.points.len() < points {
            self.points.resize(points, Point::zeros());
        }
        if self.scalars.len() < scalars {
            self.scalars.resize(scalars, T::zero());
        }
        (&mut self.points[..points], &mut self.scalars[..scalars])
    }
}

/// Checks that `x` is finite and `out` has length `n`: the preconditions every construction
/// shares.
pub(crate) fn check_query<T: Real, const N: usize>(
    x: &Point<T, N>,
    out: &[T],
    n: usize,
) -> Result<(), EvalError> {
    if let Some(axis) = x.iter().position(|c| !c.is_finite()) {
        return Err(EvalError::NonFinitePoint { axis });
    }
    if out.len() != n {
        return Err(EvalError::BufferLength {
            expected: n,
            found: out.len(),
        });
    }
    Ok(())
}

/// Checks the length of a points x vertices matrix; `Ok(false)` when there is nothing to
/// compute (no vertices).
pub(crate) fn rows_fit(vertices: usize, points: usize, len: usize) -> Result<bool, EvalError> {
    if Some(len) != points.checked_mul(vertices) {
        return Err(EvalError::BufferLength {
            expected: points.saturating_mul(vertices),
            found: len,
        });
    }
    Ok(vertices > 0)
}

/// Checks the lengths of a points x vertices matrix of values and of its gradients (`N` per
/// value); `Ok(false)` when there is nothing to compute (no vertices).
pub(crate) fn gradient_rows_fit<const N: usize>(
    vertices: usize,
    points: usize,
    values: usize,
    gradients: usize,
) -> Result<bool, EvalError> {
    let fit = rows_fit(vertices, points, values)?;
    let expected = points.saturating_mul(vertices).saturating_mul(N);
    if gradients != expected {
        return Err(EvalError::BufferLength {
            expected,
            found: gradients,
        });
    }
    Ok(fit)
}

/// [`BarycentricCoordinates::gradient_rows`] one point at a time.
pub(crate) fn gradients_each<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
    workspace: &mut Workspace<T, N>,
    out: &mut [T],
    gradients: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
{
    let n = coords.vertex_count();
    if !gradient_rows_fit::<N>(n, points.len(), out.len(), gradients.len())? {
        return Ok(());
    }
    for ((x, row), grad) in points
        .iter()
        .zip(out.chunks_exact_mut(n))
        .zip(gradients.chunks_exact_mut(n * N))
    {
        coords.evaluate_with_gradients(x, workspace, row, grad)?;
    }
    Ok(())
}

/// [`check_query`], and that `gradients` has length `n * N`.
pub(crate) fn check_gradient_query<T: Real, const N: usize>(
    x: &Point<T, N>,
    out: &[T],
    gradients: &[T],
    n: usize,
) -> Result<(), EvalError> {
    check_query(x, out, n)?;
    if gradients.len() != n * N {
        return Err(EvalError::BufferLength {
            expected: n * N,
            found: gradients.len(),
        });
    }
    Ok(())
}

/// [`BarycentricCoordinates::evaluate_rows`] one point at a time.
pub(crate) fn evaluate_each<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
    workspace: &mut Workspace<T, N>,
    out: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
{
    let n = coords.vertex_count();
    if !rows_fit(n, points.len(), out.len())? {
        return Ok(());
    }
    for (x, row) in points.iter().zip(out.chunks_exact_mut(n)) {
        coords.evaluate(x, workspace, row)?;
    }
    Ok(())
}

/// Generalized barycentric coordinates over a control shape: one function `lambda_v(x)` per
/// vertex `v`, with partition of unity (`sum lambda_v = 1`) and linear precision
/// (`sum lambda_v P_v = x`).
///
/// Implemented by the Yan–Schaefer family ([`crate::YanSchaefer`]) and the classic
/// constructions, so batch evaluation, deformation and plotting work with any of them.
pub trait BarycentricCoordinates<T: Real, const N: usize> {
    /// The number of vertices, which is the number of coordinates.
    fn vertex_count(&self) -> usize;

    /// The normalized coordinates at `x`, one per vertex in vertex order, written into `out`
    /// (length [`vertex_count`](Self::vertex_count)). Allocates nothing once `workspace` has
    /// grown.
    ///
    /// Fails for a non-finite `x` ([`EvalError::NonFinitePoint`]: the crate never returns NaN),
    /// a buffer of the wrong length, or where the construction itself is undefined (documented
    /// on each construction).
    fn evaluate(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError>;

    /// The coordinates at each of `points` into consecutive rows of `out`: `out[i * n..(i + 1) *
    /// n]` for `points[i]`, with `n` the [`vertex_count`](Self::vertex_count). The values are
    /// those of [`evaluate`](Self::evaluate) at each point, bit for bit. Every function of
    /// [`crate::batch`] goes through it; constructions with a kernel for several points at a
    /// time override it ([`crate::YanSchaefer`], [`crate::MeanValue2d`],
    /// [`crate::FloaterHormannKos`]).
    ///
    /// Fails with [`EvalError::BufferLength`] if `out.len() != points.len() * n`, or with the
    /// first failing point's error (the rows before it are filled).
    fn evaluate_rows(
        &self,
        points: &[Point<T, N>],
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        evaluate_each(self, points, workspace, out)
    }

    /// The coordinates at `x` into `out` (as [`evaluate`](Self::evaluate), bit for bit) and
    /// their gradients with respect to `x` into `gradients`, row-major with one row per vertex:
    /// `gradients[v * N + k] = d lambda_v / d x_k` (length `vertex_count() * N`). Allocates
    /// nothing once `workspace` has grown.
    ///
    /// Fails as [`evaluate`](Self::evaluate) does, and with [`EvalError::OnBoundary`] on a facet
    /// or at a vertex, where the values snap to the boundary's and the gradients are not
    /// evaluated (they do not exist at a 2D vertex or, in 3D, on the lines through the cage's
    /// edges; across a facet's interior the family's are continuous, so a point moved off the
    /// facet by a small distance gives them to that distance). Constructions that do not provide gradients (the default of this
    /// method, for implementations outside the crate) fail with [`EvalError::NoGradients`].
    fn evaluate_with_gradients(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        let _ = (x, workspace, out, gradients);
        Err(EvalError::NoGradients)
    }

    /// The coordinates and their gradients at each of `points`: values into consecutive rows of
    /// `out` as [`evaluate_rows`](Self::evaluate_rows), gradients into consecutive blocks of
    /// `n * N` values of `gradients` as [`evaluate_with_gradients`](Self::evaluate_with_gradients)
    /// writes them, bit for bit. Fails with [`EvalError::BufferLength`] for wrong lengths, or
    /// with the first failing point's error (the rows before it are filled).
    fn gradient_rows(
        &self,
        points: &[Point<T, N>],
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        gradients_each(self, points, workspace, out, gradients)
    }

    /// The homogeneous weights `w_v(x)` (with `lambda_v = w_v / W`) written into `out`; returns
    /// their sum `W`.
    ///
    /// These are the unscaled weights of the construction's formula, for checking identities:
    /// they are infinite on the boundary (reported as [`EvalError::OnBoundary`]) and may
    /// overflow very close to it. Use [`evaluate`](Self::evaluate) for coordinates.
    fn weights(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<T, EvalError>;

    /// The normalized coordinates at `x` in a new vector (allocates; for one-off use).
    fn coordinates(&self, x: &Point<T, N>) -> Result<Vec<T>, EvalError> {
        let mut out = vec![T::zero(); self.vertex_count()];
        self.evaluate(x, &mut Workspace::new(), &mut out)?;
        Ok(out)
    }
}
