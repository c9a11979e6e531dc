//! The closed-polygon kernel for [`LANES`] points at once: one fused pass over the vertices.
//!
//! [`Ring::evaluate`](super::Ring) runs one point through several vectorized passes over
//! per-vertex arrays; this kernel loads each vertex's data once and applies it to `LANES`
//! points held side by side (the lanes of one SIMD register after vectorization), and every
//! intermediate value — vertex distances, `1 / d` and `A2` of the segment, the corner weight and
//! its three contributions — lives in registers, carried from one vertex to the next. Nothing is
//! written but the unnormalized coordinates and the terms of `W` (added afterwards in the
//! one-point path's order), which a last pass scales by `1 / W` into the rows.

use super::super::formulas::{corner, CornerTerms, CornerWeight, Offset, WithCornerWeight};
use super::{sum_in_fours, Ring, View};
use crate::kernel::BlockKernel;
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::{Mask, Num};
use crate::{Point, Real};

/// The closed-polygon kernel for [`LANES`] points at once; lanes on a segment, whose weights
/// leave the safe range, or not finite, are handed back.
impl<T: Real, const N: usize> BlockKernel<T, N> for Ring<T> {
    fn block_scratch_len(&self) -> usize {
        2 * self.n
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        p: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [Lanes<T>],
    ) -> u32 {
        if N != 2 {
            return ALL_LANES;
        }
        self.params.weight.dispatch(Block {
            ring: self,
            x: std::array::from_fn(|i| p[i][0]),
            y: std::array::from_fn(|i| p[i][1]),
            rows,
            scratch,
        })
    }
}

/// The block kernel with its corner weight known at compile time.
struct Block<'a, T> {
    ring: &'a Ring<T>,
    x: [T; LANES],
    y: [T; LANES],
    rows: [&'a mut [T]; LANES],
    scratch: &'a mut [Lanes<T>],
}

/// The fused pass of the block kernel: the ring's arrays, the lanes' points, the weight, and
/// the lanes found on a segment so far.
struct Pass<'a, T: Real> {
    v: View<'a, T>,
    xs: Lanes<T>,
    ys: Lanes<T>,
    weight: CornerWeight<T>,
    tau: T,
    on: LaneMask,
}

impl<T: Real> Pass<'_, T> {
    /// `X - P_k`.
    #[inline(always)]
    fn offset(&self, k: usize) -> Offset<Lanes<T>> {
        self.v.offset(self.xs, self.ys, k)
    }

    /// Segment `k` from `s = X - P_k` to `t = X - P_{k+1}`: `(1 / d, A2)`; marks the lanes on
    /// it.
    #[inline(always)]
    fn segment(
        &mut self,
        k: usize,
        s: Offset<Lanes<T>>,
        t: Offset<Lanes<T>>,
    ) -> (Lanes<T>, Lanes<T>) {
        let terms = self.v.segment(k, s, t);
        self.on = self.on | terms.on(self.tau);
        (terms.inv_d(), terms.a2)
    }

    /// Corner `k` with segments `k - 1` and `k`, `a = X - P_{k-1}` and `r = |X - P_k|`.
    #[inline(always)]
    fn corner(
        &self,
        k: usize,
        (d_prev, a_prev): (Lanes<T>, Lanes<T>),
        (d_next, a_next): (Lanes<T>, Lanes<T>),
        a: Offset<Lanes<T>>,
        r: Lanes<T>,
    ) -> CornerTerms<Lanes<T>> {
        let w = self.weight.apply(d_prev, d_next, r);
        corner(&self.v.corner(k), w, a_prev, a_next, a)
    }

    /// The fused pass over every corner: the unnormalized coordinate of every vertex into
    /// `acc` and every corner's term of `W` into `to_w`.
    #[inline(always)]
    fn sweep(&mut self, acc: &mut [Lanes<T>], to_w: &mut [Lanes<T>]) {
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
        s: Carry<T>,
        k: usize,
        ahead: Offset<Lanes<T>>,
        seg: (Lanes<T>, Lanes<T>),
        acc: &mut [Lanes<T>],
        to_w: &mut [Lanes<T>],
    ) -> Carry<T> {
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
struct Carry<T> {
    /// `X - P_{k-1}` and `X - P_k`.
    behind: Offset<Lanes<T>>,
    here: Offset<Lanes<T>>,
    /// Segment `k - 1`: `(1 / d, A2)`.
    seg_prev: (Lanes<T>, Lanes<T>),
    /// Corner `k - 2`'s contribution to `P_{k-1}`, corner `k - 1`'s to `P_k` and to
    /// `P_{k-1}`.
    to_next_2back: Lanes<T>,
    to_next_1back: Lanes<T>,
    to_self_1back: Lanes<T>,
}

impl<T: Real> WithCornerWeight<T> for Block<'_, T> {
    type Output = u32;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> u32 {
        let Block {
            ring,
            x,
            y,
            rows,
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
        if redo == ALL_LANES || n < 3 || scratch.len() != 2 * n {
            return ALL_LANES;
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

        pass.sweep(acc, to_w);
        let on = pass.on;

        let total = sum_in_fours(to_w);
        redo |= on.bits();
        let mut inv = Lanes::zero();
        for i in 0..LANES {
            let total = total.0[i];
            if !total.is_finite() || total <= ring.params.tiny {
                redo |= 1 << i;
            } else {
                inv.0[i] = T::one() / total;
            }
        }
        redo | scale_rows(rows, acc, inv, redo)
    }
}

/// Row `i` = lane `i` of `acc` times `inv[i]`, for every lane not in `redo`; the lanes where a
/// coordinate is not finite. The rows are written one after the other (a single stream of
/// stores: interleaving the four rows' stores stalls on some sizes), `LANES` vertices at a time;
/// `finite` sums zero exactly when every coordinate is finite.
#[inline(always)]
fn scale_rows<T: Real>(
    mut rows: [&mut [T]; LANES],
    acc: &[Lanes<T>],
    inv: Lanes<T>,
    redo: u32,
) -> u32 {
    let n = acc.len();
    let whole = n - n % LANES;
    let mut bad = 0;
    for (i, row) in rows.iter_mut().enumerate() {
        if redo & (1 << i) != 0 {
            continue;
        }
        let inv_i = Lanes::splat(inv.0[i]);
        let mut finite = Lanes::zero();
        let (body, rest) = row.split_at_mut(whole);
        for (out, from) in body.chunks_exact_mut(LANES).zip(acc.chunks_exact(LANES)) {
            let s = Lanes(std::array::from_fn(|j| from[j].0[i])) * inv_i;
            finite = finite + s.nan_unless_finite();
            out.copy_from_slice(&s.0);
        }
        for (j, (out, from)) in rest.iter_mut().zip(&acc[whole..]).enumerate() {
            *out = from.0[i] * inv_i.0[j];
            finite.0[j] += Lanes::splat(*out).nan_unless_finite().0[j];
        }
        if finite.0.iter().any(|f| *f != T::zero()) {
            bad |= 1 << i;
        }
    }
    bad
}
