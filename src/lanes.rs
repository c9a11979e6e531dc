//! Several query points side by side: [`Lanes`] holds one value per point, and its
//! element-wise operations compile to SIMD instructions (AVX2 where the CPU has it: the kernels
//! that use it run under `pulp`'s run-time dispatch).
//!
//! Each lane performs exactly the IEEE operations a one-point evaluation performs, so kernels
//! written with it can give the same results bit for bit.

use crate::coordinates::{evaluate_each, rows_fit, BarycentricCoordinates, Workspace};
use crate::error::EvalError;
use crate::{Point, Real};
use std::ops::{Add, Div, Mul, Sub};

/// Points per block.
pub(crate) const LANES: usize = 4;

/// One value per lane; the element-wise operations below compile to SIMD instructions.
#[derive(Clone, Copy)]
pub(crate) struct Lanes<T>(pub(crate) [T; LANES]);

impl<T: Real> Lanes<T> {
    #[inline(always)]
    pub(crate) fn splat(x: T) -> Self {
        Self([x; LANES])
    }

    #[inline(always)]
    pub(crate) fn map(self, f: impl Fn(T) -> T) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    pub(crate) fn zip(self, other: Self, f: impl Fn(T, T) -> T) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i], other.0[i])))
    }

    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        self.map(|x| x.sqrt())
    }

    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        self.map(|x| x.abs())
    }

    /// Per lane: zero for a finite value, NaN for an infinite or NaN one (`x - x`), so a sum of
    /// these is zero exactly when every term was finite.
    #[allow(clippy::eq_op)]
    #[inline(always)]
    pub(crate) fn nan_unless_finite(self) -> Self {
        self.map(|x| x - x)
    }

    /// Per lane: the larger of the two (the second where they are unordered).
    #[inline(always)]
    pub(crate) fn max(self, other: Self) -> Self {
        self.zip(other, |a, b| if a > b { a } else { b })
    }

    /// Per lane: the smaller of the two (as `T::min`).
    #[inline(always)]
    pub(crate) fn min(self, other: Self) -> Self {
        self.zip(other, |a, b| a.min(b))
    }

    /// Per lane: `if test(c) { a } else { b }`.
    #[inline(always)]
    fn select(c: Self, a: Self, b: Self, test: impl Fn(T) -> bool) -> Self {
        Self(std::array::from_fn(|i| {
            if test(c.0[i]) {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }

    /// Per lane: `if c > 0 { a } else { b }`.
    #[inline(always)]
    pub(crate) fn select_positive(c: Self, a: Self, b: Self) -> Self {
        Self::select(c, a, b, |c| c > T::zero())
    }

    /// Per lane: `if c == 0 { a } else { b }`.
    #[inline(always)]
    pub(crate) fn select_zero(c: Self, a: Self, b: Self) -> Self {
        Self::select(c, a, b, |c| c == T::zero())
    }

    /// Per lane: `if c >= 0 { a } else { b }`.
    #[inline(always)]
    pub(crate) fn select_nonnegative(c: Self, a: Self, b: Self) -> Self {
        Self::select(c, a, b, |c| c >= T::zero())
    }
}

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<T: Real> $trait for Lanes<T> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                self.zip(other, |a, b| a $op b)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

/// Whether four `f64` lanes fit one SIMD register here (AVX2 on x86-64, detected at run time).
pub(crate) fn wide_simd() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A kernel that evaluates [`LANES`] points at once.
pub(crate) trait BlockKernel<T: Real, const N: usize> {
    /// The scratch [`BlockKernel::evaluate_block`] needs, in lanes.
    fn block_scratch_len(&self) -> usize;

    /// The coordinates at `x[i]` into `rows[i]` (one row per lane, `n` values each), using
    /// `scratch`. Returns a bit mask of the lanes the caller must evaluate one by one (their
    /// rows are left unspecified). Implementations are `#[inline(always)]`, so that they compile
    /// with the instruction set [`evaluate_rows`] dispatches to.
    fn evaluate_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [[T; LANES]],
    ) -> u32;
}

/// [`BarycentricCoordinates::evaluate_rows`] for `coords` with a block kernel: four points at a
/// time through `kernel`, with the widest SIMD instructions the CPU has (AVX2 where available,
/// detected at run time by `pulp`), and the lanes the kernel hands back and the last
/// `points.len() % LANES` points through `coords.evaluate`.
pub(crate) fn evaluate_rows<T, const N: usize, C, K>(
    coords: &C,
    kernel: &K,
    points: &[Point<T, N>],
    workspace: &mut Workspace<T, N>,
    out: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
    K: BlockKernel<T, N>,
{
    let n = coords.vertex_count();
    if !rows_fit(n, points.len(), out.len())? {
        return Ok(());
    }
    // The kernel's scratch leaves the workspace while the one-point evaluations (of the lanes
    // handed back) use the rest of it.
    let mut scratch = std::mem::take(&mut workspace.lanes);
    scratch.resize(kernel.block_scratch_len(), [T::zero(); LANES]);
    let result = pulp::Arch::new().dispatch(Rows {
        kernel,
        n,
        points,
        out: &mut *out,
        scratch: &mut scratch,
        single: |i: usize, row: &mut [T]| coords.evaluate(&points[i], workspace, row),
    });
    workspace.lanes = scratch;
    let done = result?;
    evaluate_each(coords, &points[done..], workspace, &mut out[done * n..])
}

/// The lanes a block kernel cannot take from the start: a point with a non-finite coordinate
/// (the one-point path reports it), or a row that is not `n` long.
#[inline(always)]
pub(crate) fn unusable_lanes<T: Real, const N: usize>(
    x: &[Point<T, N>; LANES],
    rows: &[&mut [T]; LANES],
    n: usize,
) -> u32 {
    let mut mask = 0;
    for (i, (p, row)) in x.iter().zip(rows).enumerate() {
        if p.iter().any(|c| !c.is_finite()) || row.len() != n {
            mask |= 1 << i;
        }
    }
    mask
}

/// The last step of a block kernel: row `i` becomes lane `i` of `acc` (one value per vertex)
/// scaled by `scale(value, 1 / W_i, W_i)`, for every lane that is `usable`; returns the bit mask
/// of the other lanes and of those where a coordinate is not finite.
#[inline(always)]
pub(crate) fn write_rows<T: Real>(
    rows: [&mut [T]; LANES],
    acc: &[[T; LANES]],
    total: Lanes<T>,
    usable: [bool; LANES],
    scale: impl Fn(T, T, T) -> T,
) -> u32 {
    let mut redo = 0;
    for (i, row) in rows.into_iter().enumerate() {
        if !usable[i] {
            redo |= 1 << i;
            continue;
        }
        let total = total.0[i];
        let inv = T::one() / total;
        let mut ok = true;
        for (o, a) in row.iter_mut().zip(acc) {
            *o = scale(a[i], inv, total);
            ok &= o.is_finite();
        }
        if !ok {
            redo |= 1 << i;
        }
    }
    redo
}

/// [`evaluate_rows`] as an operation for `pulp`'s dispatch.
struct Rows<'a, K, T: Real, const N: usize, F> {
    kernel: &'a K,
    n: usize,
    points: &'a [Point<T, N>],
    out: &'a mut [T],
    scratch: &'a mut [[T; LANES]],
    single: F,
}

impl<K, T, const N: usize, F> pulp::WithSimd for Rows<'_, K, T, N, F>
where
    K: BlockKernel<T, N>,
    T: Real,
    F: FnMut(usize, &mut [T]) -> Result<(), EvalError>,
{
    type Output = Result<usize, EvalError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
        let Rows {
            kernel,
            n,
            points,
            out,
            scratch,
            mut single,
        } = self;
        if n == 0 {
            return Ok(0);
        }
        let mut done = 0;
        for (pts, rows) in points
            .chunks_exact(LANES)
            .zip(out.chunks_exact_mut(LANES * n))
        {
            let mut split = rows.chunks_exact_mut(n);
            let block_rows = std::array::from_fn(|_| split.next().unwrap_or_default());
            let x: [Point<T, N>; LANES] = std::array::from_fn(|i| pts[i]);
            let redo = kernel.evaluate_block(&x, block_rows, scratch);
            if redo != 0 {
                for (i, row) in rows.chunks_exact_mut(n).enumerate() {
                    if redo & (1 << i) != 0 {
                        single(done + i, row)?;
                    }
                }
            }
            done += LANES;
        }
        Ok(done)
    }
}
