//! Many points at once: blocks of rows, on a rayon pool or one after another, with the first
//! failing row named.
//!
//! Every row is computed by the crate's own functions (`evaluate_rows` for a block, `evaluate`
//! or `weights` for one point), which agree bit for bit however the points are grouped, so the
//! results do not depend on the number of threads.

use crate::arrays::Scalar;
use crate::errors::RowError;
use gbc::{Point, Workspace};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyResult;
use rayon::prelude::*;
use rayon::ThreadPool;
use std::sync::{Arc, Mutex};

/// Rows per block when one thread does the whole batch (one workspace for all of them).
const SEQUENTIAL_BLOCK: usize = 4096;

/// The most threads a call may ask for (a guard against typos such as `threads=10**6`).
const MAX_THREADS: usize = 1024;

/// How a batch call runs: the `threads=` keyword.
pub(crate) enum Threads {
    /// `None`: rayon's global pool, one thread per core.
    All,
    /// `1`: on the calling thread, one block after another.
    One,
    /// `k > 1`: a pool of `k` threads (created once per `k`, then reused).
    Pool(Arc<ThreadPool>),
}

/// The pools made for `threads=k`, by `k`.
static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());

impl Threads {
    /// Reads the `threads=` keyword: `None`, or a count from 1 to 1024.
    pub(crate) fn from_arg(threads: Option<i64>) -> PyResult<Self> {
        let Some(t) = threads else {
            return Ok(Threads::All);
        };
        let count = usize::try_from(t)
            .ok()
            .filter(|&c| (1..=MAX_THREADS).contains(&c))
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "threads must be None (all cores) or a count from 1 to {MAX_THREADS}, got {t}"
                ))
            })?;
        if count == 1 {
            return Ok(Threads::One);
        }
        let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, pool)) = pools.iter().find(|(c, _)| *c == count) {
            return Ok(Threads::Pool(pool.clone()));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(count)
            .build()
            .map_err(|e| {
                PyRuntimeError::new_err(format!("could not start {count} threads: {e}"))
            })?;
        let pool = Arc::new(pool);
        pools.push((count, pool.clone()));
        Ok(Threads::Pool(pool))
    }

    /// Runs `f(parallel)` where it belongs: `parallel` is false for `threads=1`.
    pub(crate) fn run<R: Send>(&self, f: impl FnOnce(bool) -> R + Send) -> R {
        match self {
            Threads::All => f(true),
            Threads::One => f(false),
            Threads::Pool(pool) => pool.install(|| f(true)),
        }
    }
}

/// A block kernel: `(first row, points, workspace, rows, per-point values)`, writing the rows
/// of those points (and the points' values of a second output where the batch has one), or
/// the first failing row.
pub(crate) type Kernel<'a, T, const N: usize> = dyn Fn(
        usize,
        &[Point<T, N>],
        &mut Workspace<T, N>,
        &mut [T],
        Option<&mut [T]>,
    ) -> Result<(), RowError>
    + Sync
    + 'a;

/// Runs `kernel` over `points` in blocks: row `i` of `out` (`width` values) and, for `side =
/// Some((values, side_width))`, elements `i * side_width..(i + 1) * side_width` of `values`
/// belong to `points[i]`. In parallel, about eight blocks per thread (64 to
/// 4096 rows each), as the crate's `par_evaluate_batch`. Returns the failing row with the
/// smallest index.
pub(crate) fn drive<T: Scalar, const N: usize>(
    points: &[Point<T, N>],
    out: &mut [T],
    width: usize,
    side: Option<(&mut [T], usize)>,
    parallel: bool,
    kernel: &Kernel<'_, T, N>,
) -> Result<(), RowError> {
    let k = points.len();
    if k == 0 || width == 0 {
        return Ok(());
    }
    let side_bad = side
        .as_ref()
        .and_then(|(s, w)| (s.len() != k * w).then(|| (k * w, s.len())));
    let out_bad = (out.len() != k * width).then(|| (k * width, out.len()));
    if let Some((expected, found)) = out_bad.or(side_bad) {
        // Not reachable from Python (the outputs are allocated to fit); never a panic.
        let error = gbc::EvalError::BufferLength { expected, found };
        return Err(RowError::eval(0, error));
    }
    let block = if parallel {
        (k / (rayon::current_num_threads() * 8)).clamp(64, 4096)
    } else {
        SEQUENTIAL_BLOCK
    };
    let mut sides = side.map(|(s, w)| s.chunks_mut((block * w).max(1)));
    let tasks: Vec<_> = points
        .chunks(block)
        .zip(out.chunks_mut(block * width))
        .enumerate()
        .map(|(i, (pts, rows))| {
            (
                i * block,
                pts,
                rows,
                sides.as_mut().and_then(Iterator::next),
            )
        })
        .collect();
    if parallel {
        match tasks
            .into_par_iter()
            .map_init(Workspace::new, |ws, (first, pts, rows, side)| {
                kernel(first, pts, ws, rows, side)
            })
            .find_map_first(Result::err)
        {
            Some(e) => Err(e),
            None => Ok(()),
        }
    } else {
        let mut ws = Workspace::new();
        for (first, pts, rows, side) in tasks {
            kernel(first, pts, &mut ws, rows, side)?;
        }
        Ok(())
    }
}
