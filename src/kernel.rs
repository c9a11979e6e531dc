//! The block driver: kernels that evaluate [`LANES`] points at once, or [`WIDE`]
//! ([`BlockKernel`]), run over a whole batch under `pulp`'s run-time SIMD dispatch, with the
//! lanes a kernel cannot take handed back to the one-point path.
//!
//! A kernel computes its formulas with [`Lanes`] (the same generic functions the one-point path
//! calls with the scalar), so every row it writes equals the one-point evaluation bit for bit;
//! a lane that needs anything else — a point at a vertex or on the boundary, weights out of the
//! kernel's range, a non-finite point — is reported in the returned bit mask, and the driver
//! evaluates that point alone.

use crate::coordinates::{
    evaluate_each, gradient_rows_fit, gradients_each, rows_fit, BarycentricCoordinates, Workspace,
};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::lanes::{all_lanes, LaneMask, Lanes, ALL_LANES, LANES, WIDE};
use crate::num::{Mask, Num};
use crate::{Point, Real};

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

/// A kernel that evaluates `L` points at once ([`LANES`] unless it says otherwise).
pub(crate) trait BlockKernel<T: Real, const N: usize, const L: usize = LANES> {
    /// Whether the kernel runs with AVX-512 where the CPU has it ([`arch`]).
    const AVX512: bool = false;

    /// The scratch [`BlockKernel::evaluate_block`] needs, in lanes.
    fn block_scratch_len(&self) -> usize;

    /// The coordinates at `x[i]` into `rows[i]` (one row per lane, `n` values each), using
    /// `scratch`. Returns a bit mask of the lanes the caller must evaluate one by one (their
    /// rows are left unspecified). Implementations are `#[inline(always)]`, so that they compile
    /// with the instruction set [`run_blocks`] dispatches to.
    fn evaluate_block(
        &self,
        x: &[Point<T, N>; L],
        rows: [&mut [T]; L],
        scratch: &mut [Lanes<T, L>],
    ) -> u32;
}

/// Where a [`Workspace`] keeps the scratch of kernels of `L` lanes.
pub(crate) trait LaneScratch<T, const L: usize> {
    /// The scratch, taken out of the workspace (put it back with [`LaneScratch::put`]).
    fn take(&mut self) -> Vec<Lanes<T, L>>;
    /// Puts the scratch back.
    fn put(&mut self, scratch: Vec<Lanes<T, L>>);
}

impl<T: Real, const N: usize> LaneScratch<T, LANES> for Workspace<T, N> {
    fn take(&mut self) -> Vec<Lanes<T, LANES>> {
        std::mem::take(&mut self.lanes)
    }
    fn put(&mut self, scratch: Vec<Lanes<T, LANES>>) {
        self.lanes = scratch;
    }
}

impl<T: Real, const N: usize> LaneScratch<T, WIDE> for Workspace<T, N> {
    fn take(&mut self) -> Vec<Lanes<T, WIDE>> {
        std::mem::take(&mut self.wide_lanes)
    }
    fn put(&mut self, scratch: Vec<Lanes<T, WIDE>>) {
        self.wide_lanes = scratch;
    }
}

/// The instruction set a kernel is compiled for, detected at run time: AVX2 (`pulp`'s V3) where
/// the CPU has it, and with `avx512` AVX-512 (V4: 32 vector registers instead of 16, and
/// 512-bit vectors for the kernels of [`WIDE`] lanes) where it has that. On an AVX-512 machine
/// (the README's), the generic value kernel of the family (3D and up) runs 12 to 16% faster
/// with it (four lanes), the closed polygons' gradient kernel 8 to 13% and `MeanValue2d`'s 4 to
/// 12%, and the value kernels of closed polygons and of Floater–Hormann–Kós coordinates take
/// eight lanes with it ([`wide_lanes_pay`]); the other 2D value kernels ran 3 to 30% slower,
/// the generic gradient kernel 20 to 30% slower (the compiler merged its duals' four-lane
/// arrays into 512-bit vectors, with permutations between them), and the gradient kernels of
/// Floater–Hormann–Kós and of open 2D shapes 5 to 25% slower, so they stay with AVX2. The
/// results are the same bit for bit: every operation is an IEEE operation, rounded the same at
/// any width.
pub(crate) fn arch(avx512: bool) -> pulp::Arch {
    let arch = pulp::Arch::new();
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    if !avx512 && matches!(arch, pulp::Arch::V4(_)) {
        if let Some(v3) = pulp::x86::V3::try_new() {
            return pulp::Arch::V3(v3);
        }
    }
    arch
}

/// Whether blocks of [`WIDE`] lanes of `T` pay here: for `f64` where the CPU has AVX-512 (one
/// 512-bit register holds eight, and its square roots and divisions take as long as AVX2's of
/// four; on the README's AMD machine 0.29 against 0.56 ns per square root, 0.15 against 0.29
/// per division). With AVX2 alone eight lanes would take two registers each; eight `f32` fill
/// 256 bits only, as four `f64` do, and that width with AVX-512 was slower (not measured for
/// `f32` itself), so `f32` keeps four.
pub(crate) fn wide_lanes_pay<T>() -> bool {
    if std::mem::size_of::<T>() != 8 {
        return false;
    }
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        matches!(pulp::Arch::new(), pulp::Arch::V4(_))
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    {
        false
    }
}

/// [`BarycentricCoordinates::evaluate_rows`] for `coords` with a block kernel: `L` points at a
/// time through `kernel`, with the SIMD instructions [`arch`] picks for it (AVX2 where
/// available, AVX-512 for a kernel whose `AVX512` is set, detected at run time by `pulp`), and
/// the lanes the kernel hands back and the last `points.len() % L` points through
/// `coords.evaluate`.
pub(crate) fn run_blocks<T, const N: usize, C, K, const L: usize>(
    coords: &C,
    kernel: &K,
    points: &[Point<T, N>],
    workspace: &mut Workspace<T, N>,
    out: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
    K: BlockKernel<T, N, L>,
    Workspace<T, N>: LaneScratch<T, L>,
{
    let n = coords.vertex_count();
    if !rows_fit(n, points.len(), out.len())? {
        return Ok(());
    }
    // The first points one at a time where that puts the blocks' rows mid-page.
    let peel = page_peel(&[(out, 1)], n, L).min(points.len());
    evaluate_each(coords, &points[..peel], workspace, &mut out[..peel * n])?;
    let (points, out) = (&points[peel..], &mut out[peel * n..]);
    // The kernel's scratch leaves the workspace while the one-point evaluations (of the lanes
    // handed back) use the rest of it.
    let mut scratch = LaneScratch::<T, L>::take(workspace);
    scratch.resize(kernel.block_scratch_len(), Lanes::zero());
    let result = arch(K::AVX512).dispatch(Rows {
        kernel,
        n,
        points,
        out: &mut *out,
        scratch: &mut scratch,
        single: |i: usize, row: &mut [T]| coords.evaluate(&points[i], workspace, row),
    });
    workspace.put(scratch);
    let done = result?;
    evaluate_each(coords, &points[done..], workspace, &mut out[done * n..])
}

/// How many points (fewer than `lanes`, a block's) to evaluate one at a time before the
/// blocks, so that each block's rows start as far from a page boundary as they can: only where
/// a block's rows in every buffer (`(buffer, values per vertex)`) are whole pages, so that every
/// block starts at the same place in a page (a closed 128-gon in f64: four rows of 1 KiB).
/// Rows that start 16 bytes past a page boundary, where `vec!` puts a buffer this large,
/// streamed out up to 20% slower than rows that start mid-page (measured in the README). The
/// rows are the same either way: a point one at a time equals its lane in a block bit for bit.
pub(crate) fn page_peel<T>(buffers: &[(&[T], usize)], n: usize, lanes: usize) -> usize {
    const PAGE: usize = 4096;
    let row = |per: usize| {
        n.saturating_mul(per)
            .saturating_mul(std::mem::size_of::<T>())
    };
    if buffers
        .iter()
        .any(|&(_, per)| row(per) == 0 || !(lanes * row(per)).is_multiple_of(PAGE))
    {
        return 0;
    }
    let distance = |k: usize| -> usize {
        buffers
            .iter()
            .map(|&(b, per)| {
                let start = (b.as_ptr() as usize).wrapping_add(k * row(per)) % PAGE;
                start.abs_diff(PAGE / 2) * per
            })
            .sum()
    };
    (0..lanes).min_by_key(|&k| distance(k)).unwrap_or(0)
}

/// A kernel that evaluates the coordinates and their gradients at [`LANES`] points at once.
pub(crate) trait GradientKernel<T: Real, const N: usize> {
    /// Whether the kernel runs with AVX-512 where the CPU has it ([`arch`]).
    const AVX512: bool = false;

    /// The scratch [`GradientKernel::gradient_block`] needs, in duals.
    fn gradient_scratch_len(&self) -> usize;

    /// The scratch in lanes it needs besides (for a value kernel that gives the values: 0 if
    /// the gradient pass gives them itself).
    fn value_scratch_len(&self) -> usize {
        0
    }

    /// The coordinates at `x[i]` into `rows[i]` and their gradients into `grads[i]` (`n` and
    /// `n * N` values, as one-point evaluation writes them), using `scratch` and `values`.
    /// Returns a bit mask of the lanes the caller must evaluate one by one.
    /// `#[inline(always)]`, as [`BlockKernel::evaluate_block`].
    fn gradient_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        grads: [&mut [T]; LANES],
        scratch: &mut [Dual<Lanes<T>, N>],
        values: &mut [Lanes<T>],
    ) -> u32;
}

/// [`BarycentricCoordinates::gradient_rows`] with a gradient kernel, as [`run_blocks`] does for
/// values: four points at a time, the lanes handed back and the last points through
/// `coords.evaluate_with_gradients`.
pub(crate) fn run_gradient_blocks<T, const N: usize, C, K>(
    coords: &C,
    kernel: &K,
    points: &[Point<T, N>],
    workspace: &mut Workspace<T, N>,
    out: &mut [T],
    gradients: &mut [T],
) -> Result<(), EvalError>
where
    T: Real,
    C: BarycentricCoordinates<T, N> + ?Sized,
    K: GradientKernel<T, N>,
{
    let n = coords.vertex_count();
    if !gradient_rows_fit::<N>(n, points.len(), out.len(), gradients.len())? {
        return Ok(());
    }
    // The first points one at a time where that puts the blocks' rows mid-page (the
    // gradients' weigh N times the values').
    let peel = page_peel(&[(out, 1), (gradients, N)], n, LANES).min(points.len());
    gradients_each(
        coords,
        &points[..peel],
        workspace,
        &mut out[..peel * n],
        &mut gradients[..peel * n * N],
    )?;
    let (points, out, gradients) = (
        &points[peel..],
        &mut out[peel * n..],
        &mut gradients[peel * n * N..],
    );
    let mut scratch = std::mem::take(&mut workspace.dual_lanes);
    let zero = Dual::new(Lanes::zero(), [Lanes::zero(); N]);
    scratch.resize(kernel.gradient_scratch_len(), zero);
    let mut values = std::mem::take(&mut workspace.lanes);
    values.resize(kernel.value_scratch_len(), Lanes::zero());
    let result = arch(K::AVX512).dispatch(GradientRows {
        kernel,
        n,
        points,
        out: &mut *out,
        gradients: &mut *gradients,
        scratch: &mut scratch,
        values: &mut values,
        single: |i: usize, row: &mut [T], grad: &mut [T]| {
            coords.evaluate_with_gradients(&points[i], workspace, row, grad)
        },
    });
    workspace.dual_lanes = scratch;
    workspace.lanes = values;
    let done = result?;
    gradients_each(
        coords,
        &points[done..],
        workspace,
        &mut out[done * n..],
        &mut gradients[done * n * N..],
    )
}

/// The last step of a gradient kernel: from the accumulated `(w_v, grad w_v)` of every vertex
/// (`acc`) and `(W, grad W)` (`total`), row `i` gets `lambda_v = w_v / W` and its gradient
/// `(grad w_v - lambda_v grad W) / W` of lane `i` ([`crate::dual::quotient_rule_with`], the
/// four lanes at once), for every lane that is `usable`, as the one-point path computes them;
/// returns the bit mask of the other lanes and of those where a value or a gradient is not
/// finite. Kept out of line, under its own run-time dispatch: inlined into a kernel, it
/// changed how the kernel's loops before it were vectorized, for the worse (8% slower on the
/// icosphere).
#[inline(never)]
pub(crate) fn write_gradient_rows<T: Real, const N: usize>(
    rows: [&mut [T]; LANES],
    grads: [&mut [T]; LANES],
    acc: &[Dual<Lanes<T>, N>],
    total: Dual<Lanes<T>, N>,
    usable: LaneMask,
) -> u32 {
    arch(false).dispatch(GradientRowsOut {
        rows: Some(rows),
        grads,
        acc,
        total,
        usable,
    })
}

/// [`write_gradient_rows`] for the gradients only (the rows hold the values already, from a
/// value kernel).
#[inline(never)]
pub(crate) fn write_gradients_only<T: Real, const N: usize>(
    grads: [&mut [T]; LANES],
    acc: &[Dual<Lanes<T>, N>],
    total: Dual<Lanes<T>, N>,
    usable: LaneMask,
) -> u32 {
    arch(false).dispatch(GradientRowsOut {
        rows: None,
        grads,
        acc,
        total,
        usable,
    })
}

/// [`write_gradient_rows`] as an operation for `pulp`'s dispatch.
struct GradientRowsOut<'a, 'r, T, const N: usize> {
    rows: Option<[&'r mut [T]; LANES]>,
    grads: [&'r mut [T]; LANES],
    acc: &'a [Dual<Lanes<T>, N>],
    total: Dual<Lanes<T>, N>,
    usable: LaneMask,
}

impl<T: Real, const N: usize> pulp::WithSimd for GradientRowsOut<'_, '_, T, N> {
    type Output = u32;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> u32 {
        let GradientRowsOut {
            rows,
            grads,
            acc,
            total,
            usable,
        } = self;
        gradient_rows_out(rows, grads, acc, total, usable)
    }
}

/// The body of [`write_gradient_rows`] (and, without `rows`, of [`write_gradients_only`]).
#[inline(always)]
fn gradient_rows_out<T: Real, const N: usize>(
    mut rows: Option<[&mut [T]; LANES]>,
    mut grads: [&mut [T]; LANES],
    acc: &[Dual<Lanes<T>, N>],
    total: Dual<Lanes<T>, N>,
    usable: LaneMask,
) -> u32 {
    let write = usable.bits();
    let mut finite = LaneMask::splat(true);
    let value = |v: usize, l: Lanes<T>| {
        finite = finite & l.is_finite();
        for (i, row) in rows.iter_mut().flatten().enumerate() {
            if write & (1 << i) != 0 {
                if let Some(o) = row.get_mut(v) {
                    *o = l.0[i];
                }
            }
        }
    };
    let row = |v: usize, g: [Lanes<T>; N]| {
        for (i, grad) in grads.iter_mut().enumerate() {
            if write & (1 << i) != 0 {
                if let Some(r) = grad.get_mut(v * N..v * N + N) {
                    for (o, gk) in r.iter_mut().zip(&g) {
                        *o = gk.0[i];
                    }
                }
            }
        }
    };
    let (dominant, g, ok) =
        crate::dual::quotient_rule_with(acc.len(), |v| acc[v], total, value, row);
    for (i, grad) in grads.iter_mut().enumerate() {
        if write & (1 << i) == 0 {
            continue;
        }
        let d = nalgebra::try_convert::<T, f64>(dominant.0[i]).map_or(0, |d| d as usize);
        if let Some(r) = grad.get_mut(d * N..d * N + N) {
            for (o, gk) in r.iter_mut().zip(&g) {
                *o = gk.0[i];
            }
        }
    }
    !(usable & finite & ok).bits() & ALL_LANES
}

/// [`run_gradient_blocks`] as an operation for `pulp`'s dispatch.
struct GradientRows<'a, K, T: Real, const N: usize, F> {
    kernel: &'a K,
    n: usize,
    points: &'a [Point<T, N>],
    out: &'a mut [T],
    gradients: &'a mut [T],
    scratch: &'a mut [Dual<Lanes<T>, N>],
    values: &'a mut [Lanes<T>],
    single: F,
}

impl<K, T, const N: usize, F> pulp::WithSimd for GradientRows<'_, K, T, N, F>
where
    K: GradientKernel<T, N>,
    T: Real,
    F: FnMut(usize, &mut [T], &mut [T]) -> Result<(), EvalError>,
{
    type Output = Result<usize, EvalError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
        let GradientRows {
            kernel,
            n,
            points,
            out,
            gradients,
            scratch,
            values,
            mut single,
        } = self;
        if n == 0 {
            return Ok(0);
        }
        let mut done = 0;
        for ((pts, rows), grads) in points
            .chunks_exact(LANES)
            .zip(out.chunks_exact_mut(LANES * n))
            .zip(gradients.chunks_exact_mut(LANES * n * N))
        {
            let mut split = rows.chunks_exact_mut(n);
            let block_rows = std::array::from_fn(|_| split.next().unwrap_or_default());
            let mut split = grads.chunks_exact_mut(n * N);
            let block_grads = std::array::from_fn(|_| split.next().unwrap_or_default());
            let x: [Point<T, N>; LANES] = std::array::from_fn(|i| pts[i]);
            let redo =
                kernel.gradient_block(&x, block_rows, block_grads, scratch, values) & ALL_LANES;
            if redo != 0 {
                let pairs = rows.chunks_exact_mut(n).zip(grads.chunks_exact_mut(n * N));
                for (i, (row, grad)) in pairs.enumerate() {
                    if redo & (1 << i) != 0 {
                        single(done + i, row, grad)?;
                    }
                }
            }
            done += LANES;
        }
        Ok(done)
    }
}

/// A hint to the processor to bring the cache line holding `slice[at]` into its caches, for a
/// kernel that writes there soon (nothing if `at` is out of bounds, or off x86-64). Results do
/// not depend on it.
#[inline(always)]
pub(crate) fn prefetch<T>(slice: &[T], at: usize) {
    #[cfg(target_arch = "x86_64")]
    if let (Some(x), Some(sse)) = (slice.get(at), pulp::core_arch::x86::Sse::try_new()) {
        sse._mm_prefetch::<{ core::arch::x86_64::_MM_HINT_T0 }>((x as *const T).cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (slice, at);
}

/// At vertex `k` of a kernel's sweep, where `k` is a multiple of the values a cache line holds
/// (`m`: 8 in `f64`, 16 in `f32`), the hint [`prefetch`] for the lines of `rows` that hold
/// vertices `k` to `k + m - 1` (`per` values each: 1 for rows of coordinates, `N` for rows of
/// gradients, so `per` lines a row; for rows that do not start on a line, the lines holding
/// their values at `k * per`, `(k + m) * per`, ..., which may leave a row's last line to the
/// processor's own prefetching). The rows are written after the sweeps; lines asked for during
/// them arrive while they compute: at 100 000 points the 128-gon's gradients went from 814-832
/// to 628-654 ns per point. (Asking at every vertex for the lines of one row, `k % L`, was
/// slower for the gradients: 641-678 -> 700-911 ns per point.)
#[inline(always)]
pub(crate) fn prefetch_rows<T, const L: usize>(rows: &[&mut [T]; L], k: usize, per: usize) {
    let line = (64 / std::mem::size_of::<T>()).max(1);
    if k.is_multiple_of(line) {
        for row in rows {
            for j in (0..line * per).step_by(line) {
                prefetch(row, k * per + j);
            }
        }
    }
}

/// The lanes a block kernel cannot take from the start: a point with a non-finite coordinate
/// (the one-point path reports it), or a row that is not `n` long.
#[inline(always)]
pub(crate) fn unusable_lanes<T: Real, const N: usize, const L: usize>(
    x: &[Point<T, N>; L],
    rows: &[&mut [T]; L],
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

/// The lanes (a bit mask) whose gradient row is not `len` long (`n * N`), for a gradient
/// kernel's start, beside [`unusable_lanes`].
#[inline(always)]
pub(crate) fn short_gradient_rows<T>(grads: &[&mut [T]; LANES], len: usize) -> u32 {
    let mut mask = 0;
    for (i, g) in grads.iter().enumerate() {
        if g.len() != len {
            mask |= 1 << i;
        }
    }
    mask
}

/// The last step of a block kernel: row `i` becomes lane `i` of `acc` (one value per vertex)
/// scaled by `scale(value, 1 / W_i, W_i)`, for every lane that is `usable`; returns the bit mask
/// of the other lanes and of those where a coordinate is not finite. `scale` must be
/// `value * (1 / W_i)` wherever `1 / W_i` is finite (those rows are written by [`scale_rows`]).
#[inline(always)]
pub(crate) fn write_rows<T: Real, const L: usize, const TRANSPOSE: u8>(
    mut rows: [&mut [T]; L],
    acc: &[Lanes<T, L>],
    total: Lanes<T, L>,
    usable: LaneMask<L>,
    scale: impl Fn(T, T, T) -> T,
) -> u32 {
    let inv = Lanes(std::array::from_fn(|i| T::one() / total.0[i]));
    let fast = usable & inv.is_finite();
    let mut redo =
        (!usable).bits() | scale_rows::<T, L, TRANSPOSE>(&mut rows, acc, inv, (!fast).bits());
    for (i, row) in rows.into_iter().enumerate() {
        if !usable.lane(i) || fast.lane(i) {
            continue;
        }
        let (total, inv) = (total.0[i], inv.0[i]);
        let mut ok = true;
        for (o, a) in row.iter_mut().zip(acc) {
            *o = scale(a.0[i], inv, total);
            ok &= o.is_finite();
        }
        if !ok {
            redo |= 1 << i;
        }
    }
    redo
}

/// How [`scale_rows`] writes the rows: lane by lane (the loop below), from transposed tiles
/// inlined into the kernel, or from transposed tiles out of line.
pub(crate) const LANE_BY_LANE: u8 = 0;
/// (See [`LANE_BY_LANE`].)
pub(crate) const TRANSPOSED: u8 = 1;
/// (See [`LANE_BY_LANE`].)
pub(crate) const OUT_OF_LINE: u8 = 2;

/// Row `i` = lane `i` of `acc` times `inv[i]`, for every lane not in `skip`; the lanes where a
/// coordinate is not finite. The rows are written one after the other (a single stream of
/// stores: interleaving the rows' stores stalls on some sizes), `L` vertices at a time;
/// `finite` sums zero exactly when every coordinate is finite. From
/// [`tolerance::TRANSPOSE_FROM`] vertices, with `TRANSPOSE` other than [`LANE_BY_LANE`],
/// eight lanes of `f64` with AVX-512 are written from tiles transposed in registers instead
/// ([`transposed`]): inlined ([`TRANSPOSED`]) in the closed polygons' kernels, out of line
/// ([`OUT_OF_LINE`]) in the Floater–Hormann–Kós kernel for long rows, whose sweep the compiler
/// vectorized worse with the same code inlined (in 128- and 256-bit pieces, with spills: 1.3x
/// to 1.6x slower). Each kernel keeps the form that measured fastest.
#[inline(always)]
pub(crate) fn scale_rows<T: Real, const L: usize, const TRANSPOSE: u8>(
    rows: &mut [&mut [T]; L],
    acc: &[Lanes<T, L>],
    inv: Lanes<T, L>,
    skip: u32,
) -> u32 {
    let n = acc.len();
    #[cfg(target_arch = "x86_64")]
    if TRANSPOSE != LANE_BY_LANE
        && n >= crate::tolerance::TRANSPOSE_FROM
        && skip == 0
        && rows.iter().all(|row| row.len() == n)
    {
        if let Some((done, mut bad)) = transposed::scale_tiles::<T, L, TRANSPOSE>(rows, acc, inv) {
            for (i, row) in rows.iter_mut().enumerate() {
                let mut finite = true;
                for (out, from) in row[done..].iter_mut().zip(&acc[done..]) {
                    *out = from.0[i] * inv.0[i];
                    finite &= out.is_finite();
                }
                if !finite {
                    bad |= 1 << i;
                }
            }
            return bad;
        }
    }
    let whole = n - n % L;
    let mut bad = 0;
    for (i, row) in rows.iter_mut().enumerate() {
        if skip & (1 << i) != 0 || row.len() != n {
            continue;
        }
        let inv_i = Lanes::<T, L>::splat(inv.0[i]);
        let mut finite = Lanes::<T, L>::zero();
        let (body, rest) = row.split_at_mut(whole);
        for (out, from) in body.chunks_exact_mut(L).zip(acc.chunks_exact(L)) {
            let s = Lanes(std::array::from_fn(|j| from[j].0[i])) * inv_i;
            finite = finite + s.nan_unless_finite();
            out.copy_from_slice(&s.0);
        }
        for (j, (out, from)) in rest.iter_mut().zip(&acc[whole..]).enumerate() {
            *out = from.0[i] * inv_i.0[j];
            finite.0[j] += Lanes::<T, L>::splat(*out).nan_unless_finite().0[j];
        }
        if finite.0.iter().any(|f| *f != T::zero()) {
            bad |= 1 << i;
        }
    }
    bad
}

/// [`scale_rows`] for `f64` in whole tiles of eight vertices by the eight rows, transposed in
/// AVX-512 registers. The generic loop takes a row's lane of eight vertices with eight scalar
/// loads and writes it with eight scalar stores (the compiler does not turn the strided loads
/// into shuffles): a quarter of the closed polygons' kernel on a 128-gon in a profile. Here a
/// tile is eight vector loads, 24 shuffles, and one vector multiplication and store per row.
/// The same products, so the same rows bit for bit; the type is found with `Any` (no
/// `unsafe`), the instructions are `pulp`'s safe wrappers.
#[cfg(target_arch = "x86_64")]
mod transposed {
    use super::{Lanes, Real};
    use core::arch::x86_64::{__m512d, __m512i};
    use pulp::cast;
    use pulp::core_arch::x86::Avx512f;
    use std::any::{Any, TypeId};

    /// The tiles of [`super::scale_rows`] (no lane to skip, every row `acc.len()` long): the
    /// vertices done and the rows with a coordinate that is not finite among them, or `None`
    /// where this form does not apply (`T` is not `f64`, `L` not eight, or the CPU lacks
    /// AVX-512), before anything is written.
    #[inline(always)]
    pub(super) fn scale_tiles<T: Real, const L: usize, const MODE: u8>(
        rows: &mut [&mut [T]; L],
        acc: &[Lanes<T, L>],
        inv: Lanes<T, L>,
    ) -> Option<(usize, u32)> {
        if TypeId::of::<T>() != TypeId::of::<f64>() || L != 8 {
            return None;
        }
        if MODE == super::OUT_OF_LINE {
            out_of_line(rows, acc, inv)
        } else {
            tiles(rows, acc, inv)
        }
    }

    /// [`tiles`] out of line, in `pulp`'s AVX-512 dispatch of its own (a call per block).
    #[inline(never)]
    fn out_of_line<T: Real, const L: usize>(
        rows: &mut [&mut [T]; L],
        acc: &[Lanes<T, L>],
        inv: Lanes<T, L>,
    ) -> Option<(usize, u32)> {
        pulp::Simd::vectorize(pulp::x86::V4::try_new()?, Tiles { rows, acc, inv })
    }

    /// [`tiles`] as an operation for `pulp`'s dispatch.
    struct Tiles<'a, 'r, T, const L: usize> {
        rows: &'a mut [&'r mut [T]; L],
        acc: &'a [Lanes<T, L>],
        inv: Lanes<T, L>,
    }

    impl<T: Real, const L: usize> pulp::WithSimd for Tiles<'_, '_, T, L> {
        type Output = Option<(usize, u32)>;

        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
            tiles(self.rows, self.acc, self.inv)
        }
    }

    /// The tiles' loop of [`scale_tiles`].
    #[inline(always)]
    fn tiles<T: Real, const L: usize>(
        rows: &mut [&mut [T]; L],
        acc: &[Lanes<T, L>],
        inv: Lanes<T, L>,
    ) -> Option<(usize, u32)> {
        let inv = (&inv as &dyn Any).downcast_ref::<Lanes<f64, 8>>()?;
        let avx = Avx512f::try_new()?;
        let (tiles, _) = acc.as_chunks::<8>();
        let zero = cast::<[f64; 8], __m512d>([0.0; 8]);
        let mut finite = [zero; 8];
        let scale: [__m512d; 8] = std::array::from_fn(|i| cast([inv.0[i]; 8]));
        for (t, tile) in tiles.iter().enumerate() {
            // (Always `Some` for `f64`, as `inv` was.)
            let tile = (tile as &dyn Any).downcast_ref::<[Lanes<f64, 8>; 8]>()?;
            let columns = transpose8(avx, std::array::from_fn(|j| cast(tile[j].0)));
            for (i, row) in rows.iter_mut().enumerate() {
                let s = avx._mm512_mul_pd(columns[i], scale[i]);
                finite[i] = avx._mm512_add_pd(finite[i], avx._mm512_sub_pd(s, s));
                let out = row.as_chunks_mut::<8>().0.get_mut(t)?;
                *(out as &mut dyn Any).downcast_mut::<[f64; 8]>()? = cast(s);
            }
        }
        let mut bad = 0;
        for (i, f) in finite.iter().enumerate() {
            if cast::<__m512d, [f64; 8]>(*f).iter().any(|f| *f != 0.0) {
                bad |= 1 << i;
            }
        }
        Some((8 * tiles.len(), bad))
    }

    /// The 8 x 8 transposition: lane `i` of `r[j]` becomes lane `j` of the `i`-th result (in
    /// three rounds: pairs, with `unpack`; fours, with two-source permutations; halves).
    #[inline(always)]
    pub(super) fn transpose8(avx: Avx512f, r: [__m512d; 8]) -> [__m512d; 8] {
        let t = [
            avx._mm512_unpacklo_pd(r[0], r[1]),
            avx._mm512_unpackhi_pd(r[0], r[1]),
            avx._mm512_unpacklo_pd(r[2], r[3]),
            avx._mm512_unpackhi_pd(r[2], r[3]),
            avx._mm512_unpacklo_pd(r[4], r[5]),
            avx._mm512_unpackhi_pd(r[4], r[5]),
            avx._mm512_unpacklo_pd(r[6], r[7]),
            avx._mm512_unpackhi_pd(r[6], r[7]),
        ];
        let even: __m512i = cast([0i64, 1, 8, 9, 4, 5, 12, 13]);
        let odd: __m512i = cast([2i64, 3, 10, 11, 6, 7, 14, 15]);
        let u = [
            avx._mm512_permutex2var_pd(t[0], even, t[2]),
            avx._mm512_permutex2var_pd(t[1], even, t[3]),
            avx._mm512_permutex2var_pd(t[0], odd, t[2]),
            avx._mm512_permutex2var_pd(t[1], odd, t[3]),
            avx._mm512_permutex2var_pd(t[4], even, t[6]),
            avx._mm512_permutex2var_pd(t[5], even, t[7]),
            avx._mm512_permutex2var_pd(t[4], odd, t[6]),
            avx._mm512_permutex2var_pd(t[5], odd, t[7]),
        ];
        [
            avx._mm512_shuffle_f64x2::<0x44>(u[0], u[4]),
            avx._mm512_shuffle_f64x2::<0x44>(u[1], u[5]),
            avx._mm512_shuffle_f64x2::<0x44>(u[2], u[6]),
            avx._mm512_shuffle_f64x2::<0x44>(u[3], u[7]),
            avx._mm512_shuffle_f64x2::<0xEE>(u[0], u[4]),
            avx._mm512_shuffle_f64x2::<0xEE>(u[1], u[5]),
            avx._mm512_shuffle_f64x2::<0xEE>(u[2], u[6]),
            avx._mm512_shuffle_f64x2::<0xEE>(u[3], u[7]),
        ]
    }
}

/// [`run_blocks`] as an operation for `pulp`'s dispatch.
struct Rows<'a, K, T: Real, const N: usize, F, const L: usize> {
    kernel: &'a K,
    n: usize,
    points: &'a [Point<T, N>],
    out: &'a mut [T],
    scratch: &'a mut [Lanes<T, L>],
    single: F,
}

impl<K, T, const N: usize, F, const L: usize> pulp::WithSimd for Rows<'_, K, T, N, F, L>
where
    K: BlockKernel<T, N, L>,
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
        for (pts, rows) in points.chunks_exact(L).zip(out.chunks_exact_mut(L * n)) {
            let mut split = rows.chunks_exact_mut(n);
            let block_rows = std::array::from_fn(|_| split.next().unwrap_or_default());
            let x: [Point<T, N>; L] = std::array::from_fn(|i| pts[i]);
            let redo = kernel.evaluate_block(&x, block_rows, scratch) & all_lanes::<L>();
            if redo != 0 {
                for (i, row) in rows.chunks_exact_mut(n).enumerate() {
                    if redo & (1 << i) != 0 {
                        single(done + i, row)?;
                    }
                }
            }
            done += L;
        }
        Ok(done)
    }
}

#[cfg(test)]
mod tests {
    use super::{BlockKernel, LANES};
    use crate::lanes::Lanes;
    use crate::num::Num;
    use crate::{shapes, ControlShape, Point, Weighting, YanSchaefer};

    /// Runs `kernel` on four ordinary points (off the boundary and the poles) and returns the
    /// lanes it hands back: none, or the block kernels would silently do nothing (and batches
    /// lose their speed, not their results).
    fn handed_back<const N: usize, const L: usize>(
        kernel: &impl BlockKernel<f64, N, L>,
        n: usize,
        x: [Point<f64, N>; L],
    ) -> u32 {
        let mut rows = vec![0.0; L * n];
        let mut scratch = vec![Lanes::zero(); kernel.block_scratch_len()];
        let mut split = rows.chunks_exact_mut(n);
        let rows = std::array::from_fn(|_| split.next().unwrap());
        kernel.evaluate_block(&x, rows, &mut scratch)
    }

    #[test]
    fn block_kernels_take_ordinary_points() {
        use crate::family::FastPath;
        let x2 = [[0.1, 0.2], [-0.3, 0.05], [2.0, 1.0], [0.0, -0.6]].map(Point::from);
        let polygon = ControlShape::polygon(shapes::regular_polygon(12, 1.0)).unwrap();
        let ring = YanSchaefer::standard(polygon.clone()).unwrap();
        let FastPath::Ring(kernel) = ring.fast_path() else {
            panic!("a regular polygon takes the ring path");
        };
        assert_eq!(handed_back(kernel, 12, x2), 0);
        let open = ControlShape::polyline(shapes::regular_polygon(12, 1.0)).unwrap();
        let planar = YanSchaefer::standard(open).unwrap();
        let FastPath::Planar(kernel) = planar.fast_path() else {
            panic!("an open polyline takes the planar path");
        };
        assert_eq!(handed_back(kernel, 12, x2), 0);
        let generic = YanSchaefer::new(polygon, 3.0, Weighting::Unit).unwrap();
        assert!(matches!(generic.fast_path(), FastPath::Generic));
        assert_eq!(handed_back(&generic, 12, x2), 0);
        let (v, f) = shapes::icosphere::<f64>(1);
        let sphere = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
        let x3 = [
            [0.1, 0.2, 0.3],
            [-0.3, 0.05, 0.0],
            [2.0, 1.0, -1.0],
            [0.0, -0.6, 0.1],
        ];
        assert_eq!(handed_back(&sphere, 42, x3.map(Point::from)), 0);
        let mean_value = crate::MeanValue2d::new(shapes::regular_polygon(12, 1.0)).unwrap();
        assert_eq!(handed_back(&mean_value, 12, x2), 0);
        for alpha in [0.0, 1.0, 2.0] {
            let fhk = crate::FloaterHormannKos::new(shapes::regular_polygon(12, 1.0), alpha);
            let x_inside = [[0.1, 0.2], [-0.3, 0.05], [0.5, -0.5], [0.0, -0.6]].map(Point::from);
            assert_eq!(handed_back(&fhk.unwrap(), 12, x_inside), 0);
        }
    }

    /// The points taken one at a time put each block's rows mid-page where a block's rows are
    /// whole pages, and nowhere else.
    #[test]
    fn page_peel_puts_whole_page_blocks_mid_page() {
        use super::{page_peel, WIDE};
        let big = vec![0.0f64; 1 << 16];
        // A slice that starts 16 bytes into a page (as `vec!` puts large buffers).
        let at = |offset: usize| {
            let k = (0..512)
                .find(|&k| (big[k..].as_ptr() as usize) % 4096 == offset)
                .unwrap();
            &big[k..k + 8192]
        };
        let start = at(16);
        // 128 vertices: rows of 1 KiB, four to a page; two rows ahead start 2064 bytes in.
        assert_eq!(page_peel(&[(start, 1)], 128, LANES), 2);
        // Rows of 2 KiB (the gradients of a 128-gon, or 256 vertices): one row ahead.
        assert_eq!(page_peel(&[(start, 2)], 128, LANES), 1);
        assert_eq!(page_peel(&[(start, 1)], 256, LANES), 1);
        // Values and gradients together: the gradients' rows mid-page (their weight is N).
        assert_eq!(page_peel(&[(start, 1), (start, 2)], 128, LANES), 1);
        // Already mid-page; and blocks that are not whole pages (their start moves anyway).
        assert_eq!(page_peel(&[(at(2064), 1)], 128, LANES), 0);
        assert_eq!(page_peel(&[(start, 1)], 120, LANES), 0);
        assert_eq!(page_peel(&[(start, 1)], 0, LANES), 0);
        // Blocks of eight: a 64-gon's rows of 512 bytes are whole pages too, four rows ahead.
        assert_eq!(page_peel(&[(start, 1)], 64, WIDE), 4);
        assert_eq!(page_peel(&[(start, 1)], 64, LANES), 0);
        assert_eq!(page_peel(&[(start, 1)], 128, WIDE), 2);
    }

    /// The kernels of eight lanes (both kernels of the closed polygons' family and both of
    /// Floater–Hormann–Kós) give every point's row bit for bit as one point at a time,
    /// whatever the CPU (`evaluate_rows` takes them only where AVX-512 is there): inside,
    /// outside, on and next to edges, at and next to vertices, far away, with a partial block
    /// left; for polygons of 13 vertices (rows written lane by lane), 21 (two tiles transposed
    /// in the closed polygons' kernels, five vertices left) and 70 (where the long rows'
    /// kernels prefetch and Floater–Hormann–Kós transposes). The first block is all inside,
    /// so that no lane is handed back and the rows of Floater–Hormann–Kós are transposed.
    #[test]
    fn eight_lane_kernels_equal_one_point_at_a_time() {
        for n in [13, 21, 70] {
            eight_lane_kernels_at(n);
        }
    }

    /// The 8 x 8 transposition of `scale_rows`' tiles (where the CPU has AVX-512): lane `i`
    /// of vector `j` becomes lane `j` of vector `i`.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn tiles_are_transposed() {
        use core::arch::x86_64::__m512d;
        let Some(avx) = pulp::core_arch::x86::Avx512f::try_new() else {
            return;
        };
        let r: [__m512d; 8] = std::array::from_fn(|j| {
            pulp::cast(std::array::from_fn::<f64, 8, _>(|i| (8 * j + i) as f64))
        });
        let t = super::transposed::transpose8(avx, r);
        for (i, v) in t.iter().enumerate() {
            let v: [f64; 8] = pulp::cast(*v);
            for (j, x) in v.iter().enumerate() {
                assert_eq!(*x, (8 * j + i) as f64, "lane {j} of vector {i}");
            }
        }
    }

    fn eight_lane_kernels_at(n: usize) {
        use super::{run_blocks, WIDE};
        use crate::coordinates::Workspace;
        use crate::family::planar::LongRing;
        use crate::family::FastPath;
        use crate::BarycentricCoordinates;
        // Eight points inside, 205 random, 4 n on the boundary and 1 far: 214 + 4 n points, a
        // partial block left.
        let inside: [Point<f64, 2>; WIDE] =
            std::array::from_fn(|i| Point::from([0.1 * i as f64 - 0.3, 0.2 - 0.05 * i as f64]));
        let mut points = inside.to_vec();
        points.extend(shapes::SplitMix64(7).points::<2>(205, -1.3, 1.3));
        let polygon = shapes::regular_polygon::<f64>(n, 1.0);
        for k in 0..n {
            let (p, q) = (polygon[k], polygon[(k + 1) % n]);
            points.push(p);
            points.push(p * (1.0 + 1e-12));
            points.push((p + q) * 0.5);
            points.push((p + q) * (0.5 - 1e-15));
        }
        points.push(Point::from([1e200, -3e199]));
        let check = |coords: &dyn BarycentricCoordinates<f64, 2>, rows: &[f64]| {
            let mut ws = Workspace::new();
            let mut row = vec![0.0; n];
            for (p, got) in points.iter().zip(rows.chunks_exact(n)) {
                coords.evaluate(p, &mut ws, &mut row).unwrap();
                let same = row.iter().zip(got).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "n = {n}, at {p:?}: {row:?} against {got:?}");
            }
        };
        let mut rows = vec![f64::NAN; points.len() * n];
        let ring = YanSchaefer::standard(ControlShape::polygon(polygon.clone()).unwrap()).unwrap();
        let FastPath::Ring(kernel) = ring.fast_path() else {
            panic!("a regular polygon takes the ring path");
        };
        // Ordinary points inside are taken (or the kernels would silently do nothing).
        let long = LongRing(kernel);
        assert_eq!(handed_back(kernel, n, inside), 0);
        assert_eq!(handed_back(&long, n, inside), 0);
        let mut ws = Workspace::new();
        run_blocks::<f64, 2, _, _, WIDE>(&ring, kernel, &points, &mut ws, &mut rows).unwrap();
        check(&ring, &rows);
        rows.fill(f64::NAN);
        run_blocks::<f64, 2, _, _, WIDE>(&ring, &long, &points, &mut ws, &mut rows).unwrap();
        check(&ring, &rows);
        // Wachspress, mean value, discrete harmonic and another alpha: each sweep of
        // Floater–Hormann–Kós coordinates.
        for alpha in [0.0, 1.0, 2.0, 0.5] {
            let fhk = crate::FloaterHormannKos::new(polygon.clone(), alpha).unwrap();
            assert_eq!(handed_back(&fhk, n, inside), 0, "alpha {alpha}");
            rows.fill(f64::NAN);
            run_blocks::<f64, 2, _, _, WIDE>(&fhk, &fhk, &points, &mut ws, &mut rows).unwrap();
            check(&fhk, &rows);
            let long = crate::classic::LongRows(&fhk);
            assert_eq!(handed_back(&long, n, inside), 0, "alpha {alpha}");
            rows.fill(f64::NAN);
            run_blocks::<f64, 2, _, _, WIDE>(&fhk, &long, &points, &mut ws, &mut rows).unwrap();
            check(&fhk, &rows);
        }
    }
}
