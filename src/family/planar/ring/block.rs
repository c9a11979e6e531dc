//! The closed-polygon kernel for `L` points at once (four, or eight with AVX-512): one fused
//! pass over the vertices.
//!
//! [`Ring::evaluate`](super::Ring) runs one point through several vectorized passes over
//! per-vertex arrays; this kernel loads each vertex's data once and applies it to `L`
//! points held side by side (the lanes of one SIMD register after vectorization), and every
//! intermediate value — vertex distances, `1 / d` and `A2` of the segment, the corner weight and
//! its three contributions — lives in registers, carried from one vertex to the next. Nothing is
//! written but the unnormalized coordinates and the terms of `W` (added afterwards in the
//! one-point path's order), which a last pass scales by `1 / W` into the rows.

use super::super::formulas::{corner, CornerTerms, CornerWeight, Offset, WithCornerWeight};
use super::{sum_in_fours, Ring, View};
use crate::kernel::{self, BlockKernel};
use crate::lanes::{all_lanes, LaneMask, Lanes, WIDE};
use crate::num::{Mask, Num};
use crate::{tolerance, Point, Real};

/// The closed-polygon kernel for `L` points at once; lanes on a segment, whose weights
/// leave the safe range, or not finite, are handed back.
impl<T: Real, const N: usize, const L: usize> BlockKernel<T, N, L> for Ring<T> {
    /// (Eight lanes with AVX-512, see [`kernel::arch`]; four with AVX2.)
    const AVX512: bool = L == WIDE;

    fn block_scratch_len(&self) -> usize {
        2 * self.n
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        p: &[Point<T, N>; L],
        rows: [&mut [T]; L],
        scratch: &mut [Lanes<T, L>],
    ) -> u32 {
        block::<T, N, L, false>(self, p, rows, scratch)
    }
}

/// The closed-polygon kernel for long rows (from [`tolerance::PREFETCH_FROM`] vertices, eight
/// lanes): its sweep asks for the rows' cache lines ([`kernel::prefetch_rows`]). A kernel of
/// its own, compiled apart from [`Ring`]'s: with the prefetches behind a run-time test in one
/// kernel, the short rows ran 1.2x to 1.35x slower (n = 8, 32). With them and the rows
/// written from transposed tiles ([`kernel::scale_rows`]), best of four interleaved rounds at
/// 100 000 points on the README's AMD machine: 206-213 -> 155 ns per point on the 128-gons,
/// 920-1020 -> 670 on the 512-gons.
pub(crate) struct LongRing<'a, T>(pub &'a Ring<T>);

impl<T: Real, const N: usize, const L: usize> BlockKernel<T, N, L> for LongRing<'_, T> {
    /// (As [`Ring`]'s.)
    const AVX512: bool = L == WIDE;

    fn block_scratch_len(&self) -> usize {
        2 * self.0.n
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        p: &[Point<T, N>; L],
        rows: [&mut [T]; L],
        scratch: &mut [Lanes<T, L>],
    ) -> u32 {
        block::<T, N, L, true>(self.0, p, rows, scratch)
    }
}

impl<T: Real> Ring<T> {
    /// Whether batches take [`LongRing`]'s kernel (eight lanes).
    pub(crate) fn long_rows(&self) -> bool {
        self.n >= tolerance::PREFETCH_FROM
    }
}

/// Both kernels: with `LONG`, [`LongRing`]'s.
#[inline(always)]
fn block<T: Real, const N: usize, const L: usize, const LONG: bool>(
    ring: &Ring<T>,
    p: &[Point<T, N>; L],
    rows: [&mut [T]; L],
    scratch: &mut [Lanes<T, L>],
) -> u32 {
    if N != 2 {
        return all_lanes::<L>();
    }
    ring.params.weight.dispatch(Block::<T, L, LONG> {
        ring,
        x: std::array::from_fn(|i| p[i][0]),
        y: std::array::from_fn(|i| p[i][1]),
        rows,
        scratch,
    })
}

/// The block kernel with its corner weight known at compile time.
struct Block<'a, T, const L: usize, const LONG: bool> {
    ring: &'a Ring<T>,
    x: [T; L],
    y: [T; L],
    rows: [&'a mut [T]; L],
    scratch: &'a mut [Lanes<T, L>],
}

/// The fused pass of the block kernel: the ring's arrays, the lanes' points, the weight, and
/// the lanes found on a segment so far.
struct Pass<'a, T: Real, const L: usize> {
    v: View<'a, T>,
    xs: Lanes<T, L>,
    ys: Lanes<T, L>,
    weight: CornerWeight<T>,
    tau: T,
    on: LaneMask<L>,
}

impl<T: Real, const L: usize> Pass<'_, T, L> {
    /// `X - P_k`.
    #[inline(always)]
    fn offset(&self, k: usize) -> Offset<Lanes<T, L>> {
        self.v.offset(self.xs, self.ys, k)
    }

    /// Segment `k` from `s = X - P_k` to `t = X - P_{k+1}`: `(1 / d, A2)`; marks the lanes on
    /// it.
    #[inline(always)]
    fn segment(
        &mut self,
        k: usize,
        s: Offset<Lanes<T, L>>,
        t: Offset<Lanes<T, L>>,
    ) -> (Lanes<T, L>, Lanes<T, L>) {
        let terms = self.v.segment(k, s, t);
        self.on = self.on | terms.on(self.tau);
        (terms.inv_d(), terms.a2)
    }

    /// Corner `k` with segments `k - 1` and `k`, `a = X - P_{k-1}` and `r = |X - P_k|`.
    #[inline(always)]
    fn corner(
        &self,
        k: usize,
        (d_prev, a_prev): (Lanes<T, L>, Lanes<T, L>),
        (d_next, a_next): (Lanes<T, L>, Lanes<T, L>),
        a: Offset<Lanes<T, L>>,
        r: Lanes<T, L>,
    ) -> CornerTerms<Lanes<T, L>> {
        let w = self.weight.apply(d_prev, d_next, r);
        corner(&self.v.corner(k), w, a_prev, a_next, a)
    }

    /// The fused pass over every corner: the unnormalized coordinate of every vertex into
    /// `acc` and every corner's term of `W` into `to_w`.
    #[inline(always)]
    fn sweep<const R: usize>(
        &mut self,
        acc: &mut [Lanes<T, L>],
        to_w: &mut [Lanes<T, L>],
        rows: &[&mut [T]; R],
    ) {
        let n = self.v.len();
        // Corner 0 (segments n - 1 and 0) and corner 1.
        let first = self.offset(0);
        let last = self.offset(n - 1);
        let second = self.offset(1);
        let seg_last = self.segment(n - 1, last, first);
        let seg_0 = self.segment(0, first, second);
        let c0 = self.corner(0, seg_last, seg_0, last, first.r);
        to_w[0] = c0.to_w;
        let third = if n > 3 { self.offset(2) } else { last };
        let seg_1 = self.segment(1, second, third);
        let c1 = self.corner(1, seg_0, seg_1, first, second.r);
        to_w[1] = c1.to_w;

        // Corners 2 ..= n - 1: corner k completes the coordinate of vertex k - 1, which also
        // takes contributions from corners k - 2 and k - 1.
        let mut carry = Carry {
            behind: second,
            here: third,
            seg_prev: seg_1,
            to_next_2back: c0.to_b,
            to_next_1back: c1.to_b,
            to_self_1back: c1.to_r,
        };
        // (The last two corners reuse vertex n - 1 and segment n - 1 from above.)
        for k in 2..n.saturating_sub(2) {
            kernel::prefetch_rows(rows, k, 1);
            let ahead = self.offset(k + 1);
            let seg = self.segment(k, carry.here, ahead);
            carry = self.step(carry, k, ahead, seg, acc, to_w);
        }
        if n >= 4 {
            let seg = self.segment(n - 2, carry.here, last);
            carry = self.step(carry, n - 2, last, seg, acc, to_w);
        }
        carry = self.step(carry, n - 1, first, seg_last, acc, to_w);
        // Vertex n - 1 (corners n - 2, n - 1, 0) and vertex 0 (corners n - 1, 0, 1).
        let s = carry;
        acc[n - 1] = c0.to_a + s.to_next_2back + s.to_self_1back;
        acc[0] = c1.to_a + s.to_next_1back + c0.to_r;
    }

    /// Corner `k` (`2 <= k < n`), with `X - P_{k+1}` in `ahead` and segment `k` in `seg`: its
    /// term of `W` into `to_w[k]`, the completed coordinate of vertex `k - 1` into
    /// `acc[k - 1]`, and the carry moved on by one vertex.
    #[inline(always)]
    fn step(
        &self,
        s: Carry<T, L>,
        k: usize,
        ahead: Offset<Lanes<T, L>>,
        seg: (Lanes<T, L>, Lanes<T, L>),
        acc: &mut [Lanes<T, L>],
        to_w: &mut [Lanes<T, L>],
    ) -> Carry<T, L> {
        let c = self.corner(k, s.seg_prev, seg, s.behind, s.here.r);
        to_w[k] = c.to_w;
        acc[k - 1] = c.to_a + s.to_next_2back + s.to_self_1back;
        Carry {
            behind: s.here,
            here: ahead,
            seg_prev: seg,
            to_next_2back: s.to_next_1back,
            to_next_1back: c.to_b,
            to_self_1back: c.to_r,
        }
    }
}

/// What the fused pass carries from one corner to the next.
#[derive(Clone, Copy)]
struct Carry<T, const L: usize> {
    /// `X - P_{k-1}` and `X - P_k`.
    behind: Offset<Lanes<T, L>>,
    here: Offset<Lanes<T, L>>,
    /// Segment `k - 1`: `(1 / d, A2)`.
    seg_prev: (Lanes<T, L>, Lanes<T, L>),
    /// Corner `k - 2`'s contribution to `P_{k-1}`, corner `k - 1`'s to `P_k` and to
    /// `P_{k-1}`.
    to_next_2back: Lanes<T, L>,
    to_next_1back: Lanes<T, L>,
    to_self_1back: Lanes<T, L>,
}

impl<T: Real, const L: usize, const LONG: bool> WithCornerWeight<T> for Block<'_, T, L, LONG> {
    type Output = u32;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> u32 {
        let Block {
            ring,
            x,
            y,
            mut rows,
            scratch,
        } = self;
        let v = ring.view();
        let n = v.len();
        let points = std::array::from_fn(|i| Point::<T, 2>::new(x[i], y[i]));
        let (xs, ys, mut redo) = ring.params.scaled_lanes(&points);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != n {
                redo |= 1 << i;
            }
        }
        if redo == all_lanes::<L>() || n < 3 || scratch.len() != 2 * n {
            return all_lanes::<L>();
        }
        let (acc, to_w) = scratch.split_at_mut(n);
        let mut pass = Pass {
            v,
            xs,
            ys,
            weight,
            tau: ring.params.on_facet,
            on: LaneMask::splat(false),
        };

        // (`n >= PREFETCH_FROM` always holds in `LongRing`'s kernel, whose sweep without
        // prefetches is never run. Without that test, so with one copy of the sweep, the
        // compiler's code for it ran 1.2x to 1.26x slower: 149 -> 187 ns per point on the
        // 128-gons, 635 -> 776 on the 512-gons, four interleaved rounds, same results.)
        if LONG && n >= tolerance::PREFETCH_FROM {
            pass.sweep(acc, to_w, &rows);
        } else {
            pass.sweep(acc, to_w, &[]);
        }
        let on = pass.on;

        let total = sum_in_fours(to_w);
        redo |= on.bits();
        let mut inv = Lanes::zero();
        for i in 0..L {
            let total = total.0[i];
            if !total.is_finite() || total <= ring.params.tiny {
                redo |= 1 << i;
            } else {
                inv.0[i] = T::one() / total;
            }
        }
        redo | kernel::scale_rows::<T, L, { kernel::TRANSPOSED }>(&mut rows, acc, inv, redo)
    }
}
