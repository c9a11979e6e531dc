//! Batch evaluation: many points at once, into a dense row-major matrix (points x vertices), a
//! caller's buffer, or a stream of rows; in parallel on all cores with the `rayon` feature.

use crate::coordinates::{BarycentricCoordinates, Workspace};
use crate::error::EvalError;
use crate::{Point, Real};

/// Evaluates `coords` at every point into `out`, row by row: `out[i * n .. (i + 1) * n]` holds
/// the coordinates of `points[i]`, with `n = coords.vertex_count()`.
///
/// Fails with [`EvalError::BufferLength`] if `out.len() != points.len() * n`, or with the first
/// point's error (the rows before it are filled).
pub fn evaluate_batch<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
    out: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
{
    coords.evaluate_rows(points, &mut Workspace::new(), out)
}

/// The coordinates at every point as a new row-major matrix (`points.len() * n` values).
pub fn coordinate_matrix<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
) -> Result<Vec<T>, EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
{
    let mut out = vec![T::zero(); points.len() * coords.vertex_count()];
    evaluate_batch(coords, points, &mut out)?;
    Ok(out)
}

/// Streams the coordinates of any number of points, one row at a time, without holding the
/// whole matrix: `sink(i, row)` is called for the `i`-th point with its coordinates.
pub fn for_each_row<T, const N: usize, C, I, F>(
    coords: &C,
    points: I,
    mut sink: F,
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
    I: IntoIterator<Item = Point<T, N>>,
    F: FnMut(usize, &[T]),
{
    // Points are evaluated in small blocks (so kernels for several points at a time apply);
    // the sink still sees every row in order, and the rows before a failing point.
    const BLOCK: usize = crate::tolerance::STREAM_BLOCK;
    let n = coords.vertex_count();
    let mut ws = Workspace::new();
    let mut block: Vec<Point<T, N>> = Vec::with_capacity(BLOCK);
    let mut rows = vec![T::zero(); BLOCK * n];
    let mut first = 0;
    let mut flush = |block: &mut Vec<Point<T, N>>, first: usize| -> Result<(), EvalError> {
        let rows = &mut rows[..block.len() * n];
        if n > 0 && coords.evaluate_rows(block, &mut ws, rows).is_ok() {
            for (k, row) in rows.chunks_exact(n).enumerate() {
                sink(first + k, row);
            }
        } else {
            let row = &mut rows[..n];
            for (k, x) in block.iter().enumerate() {
                coords.evaluate(x, &mut ws, row)?;
                sink(first + k, row);
            }
        }
        block.clear();
        Ok(())
    };
    for x in points {
        block.push(x);
        if block.len() == BLOCK {
            flush(&mut block, first)?;
            first += BLOCK;
        }
    }
    flush(&mut block, first)
}

/// [`evaluate_batch`] on all cores (rayon): the same rows, bit for bit, as the sequential
/// version (each row is computed by the same code, independently).
#[cfg(feature = "rayon")]
pub fn par_evaluate_batch<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
    out: &mut [T],
) -> Result<(), EvalError>
where
    T: Real + Send + Sync,
    C: BarycentricCoordinates<T, N> + Sync + ?Sized,
{
    use rayon::prelude::*;
    let n = coords.vertex_count();
    if !crate::coordinates::rows_fit(n, points.len(), out.len())? {
        return Ok(());
    }
    // Blocks of rows share a workspace: a few blocks per thread, so scheduling costs nothing
    // next to the work and the threads stay balanced.
    use crate::tolerance::{PARALLEL_BLOCKS_PER_THREAD, PARALLEL_MAX_BLOCK, PARALLEL_MIN_BLOCK};
    let block = (points.len() / (rayon::current_num_threads() * PARALLEL_BLOCKS_PER_THREAD))
        .clamp(PARALLEL_MIN_BLOCK, PARALLEL_MAX_BLOCK);
    points
        .par_chunks(block)
        .zip(out.par_chunks_mut(block * n))
        .try_for_each(|(pts, rows)| coords.evaluate_rows(pts, &mut Workspace::new(), rows))
}

/// The coordinates and their gradients at every point: values into `out` as
/// [`evaluate_batch`], gradients into `gradients` (`points.len() * n * N` values: for point `i`
/// and vertex `v`, `gradients[(i * n + v) * N + k] = d lambda_v / d x_k`), bit for bit as
/// [`BarycentricCoordinates::evaluate_with_gradients`] at each point.
///
/// Fails with [`EvalError::BufferLength`] for wrong lengths, or with the first failing point's
/// error (the rows before it are filled).
pub fn gradient_batch<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
    out: &mut [T],
    gradients: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
{
    coords.gradient_rows(points, &mut Workspace::new(), out, gradients)
}

/// Streams the coordinates and their gradients of any number of points, one point at a time:
/// `sink(i, values, gradients)` is called for the `i`-th point (`n` values, `n * N` gradient
/// entries as [`gradient_batch`] lays them out).
pub fn for_each_gradient_row<T, const N: usize, C, I, F>(
    coords: &C,
    points: I,
    mut sink: F,
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
    I: IntoIterator<Item = Point<T, N>>,
    F: FnMut(usize, &[T], &[T]),
{
    const BLOCK: usize = crate::tolerance::STREAM_BLOCK;
    let n = coords.vertex_count();
    let mut ws = Workspace::new();
    let mut block: Vec<Point<T, N>> = Vec::with_capacity(BLOCK);
    let mut rows = vec![T::zero(); BLOCK * n];
    let mut grads = vec![T::zero(); BLOCK * n * N];
    let mut first = 0;
    let mut flush = |block: &mut Vec<Point<T, N>>, first: usize| -> Result<(), EvalError> {
        let (rows, grads) = (
            &mut rows[..block.len() * n],
            &mut grads[..block.len() * n * N],
        );
        if n > 0 && coords.gradient_rows(block, &mut ws, rows, grads).is_ok() {
            for (k, (row, grad)) in rows
                .chunks_exact(n)
                .zip(grads.chunks_exact(n * N))
                .enumerate()
            {
                sink(first + k, row, grad);
            }
        } else {
            let (row, grad) = (&mut rows[..n], &mut grads[..n * N]);
            for (k, x) in block.iter().enumerate() {
                coords.evaluate_with_gradients(x, &mut ws, row, grad)?;
                sink(first + k, row, grad);
            }
        }
        block.clear();
        Ok(())
    };
    for x in points {
        block.push(x);
        if block.len() == BLOCK {
            flush(&mut block, first)?;
            first += BLOCK;
        }
    }
    flush(&mut block, first)
}

/// [`gradient_batch`] on all cores (rayon): the same values and gradients, bit for bit.
#[cfg(feature = "rayon")]
pub fn par_gradient_batch<T, const N: usize, C>(
    coords: &C,
    points: &[Point<T, N>],
    out: &mut [T],
    gradients: &mut [T],
) -> Result<(), EvalError>
where
    T: Real + Send + Sync,
    C: BarycentricCoordinates<T, N> + Sync + ?Sized,
{
    use rayon::prelude::*;
    let n = coords.vertex_count();
    if !crate::coordinates::gradient_rows_fit::<N>(n, points.len(), out.len(), gradients.len())? {
        return Ok(());
    }
    use crate::tolerance::{PARALLEL_BLOCKS_PER_THREAD, PARALLEL_MAX_BLOCK, PARALLEL_MIN_BLOCK};
    let block = (points.len() / (rayon::current_num_threads() * PARALLEL_BLOCKS_PER_THREAD))
        .clamp(PARALLEL_MIN_BLOCK, PARALLEL_MAX_BLOCK);
    points
        .par_chunks(block)
        .zip(out.par_chunks_mut(block * n))
        .zip(gradients.par_chunks_mut(block * n * N))
        .try_for_each(|((pts, rows), grads)| {
            coords.gradient_rows(pts, &mut Workspace::new(), rows, grads)
        })
}
