//! Batch evaluation: many points at once, into a dense row-major matrix (points x vertices), a
//! caller's buffer, or a stream of rows; in parallel on all cores with the `rayon` feature.

use crate::coordinates::{BarycentricCoordinates, Workspace};
use crate::error::EvalError;
use crate::{Point, Real};

/// Checks the output length of a points x vertices matrix; `Ok(false)` when there is nothing
/// to compute (no vertices).
fn matrix_fits(vertices: usize, points: usize, len: usize) -> Result<bool, EvalError> {
    if len != points * vertices {
        return Err(EvalError::BufferLength {
            expected: points * vertices,
            found: len,
        });
    }
    Ok(vertices > 0)
}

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
    let n = coords.vertex_count();
    if !matrix_fits(n, points.len(), out.len())? {
        return Ok(());
    }
    let mut ws = Workspace::new();
    for (x, row) in points.iter().zip(out.chunks_exact_mut(n)) {
        coords.evaluate(x, &mut ws, row)?;
    }
    Ok(())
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
    let mut ws = Workspace::new();
    let mut row = vec![T::zero(); coords.vertex_count()];
    for (i, x) in points.into_iter().enumerate() {
        coords.evaluate(&x, &mut ws, &mut row)?;
        sink(i, &row);
    }
    Ok(())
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
    if !matrix_fits(n, points.len(), out.len())? {
        return Ok(());
    }
    // Blocks of rows share a workspace: about eight blocks per thread, so scheduling costs
    // nothing next to the work and the threads stay balanced.
    let block = (points.len() / (rayon::current_num_threads() * 8)).clamp(64, 4096);
    points
        .par_chunks(block)
        .zip(out.par_chunks_mut(block * n))
        .try_for_each(|(pts, rows)| {
            let mut ws = Workspace::new();
            for (x, row) in pts.iter().zip(rows.chunks_exact_mut(n)) {
                coords.evaluate(x, &mut ws, row)?;
            }
            Ok(())
        })
}
