//! The 2D kernels for [`LANES`] query points at once: the closed polygon's in one fused pass
//! over the vertices, and any other 2D shape's ([`Planar`]) pass by pass.
//!
//! [`Ring::evaluate`] runs one point through several vectorized passes over per-vertex arrays;
//! the ring kernel loads each vertex's data once and applies it to `LANES` points held side by
//! side (the lanes of one SIMD register after vectorization), and every intermediate value —
//! vertex distances, `1 / d` and `A2` of the segment, the corner weight and its three
//! contributions — lives in registers, carried from one vertex to the next. Nothing is written
//! but the unnormalized coordinates, which a second pass scales by `1 / W`.
//!
//! Every lane performs exactly the operations of the one-point path, in the same order
//! (including the four partial sums of `W` in the ring), so the rows are equal bit for bit to
//! one-point evaluations. A lane that needs anything else (a point on or next to the boundary,
//! weights out of range, a non-finite point) is reported to the caller, who evaluates that point
//! alone.

use super::{Planar, PlanarWeight, Ring};
use crate::lanes::{self, BlockKernel, Lanes, LANES};
use crate::{Point, Real};

/// `X - P` and `|X - P|` for the lanes' points and one vertex.
#[derive(Clone, Copy)]
struct Offset<T> {
    x: Lanes<T>,
    y: Lanes<T>,
    r: Lanes<T>,
}

/// The closed-polygon kernel for [`LANES`] points at once; lanes on or next to a segment, whose
/// weights leave the safe range, or not finite, are handed back.
impl<T: Real, const N: usize> BlockKernel<T, N> for Ring<T> {
    fn block_scratch_len(&self) -> usize {
        self.px.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        p: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [[T; LANES]],
    ) -> u32 {
        if N != 2 {
            return (1 << LANES) - 1;
        }
        let x = std::array::from_fn(|i| p[i][0]);
        let y = std::array::from_fn(|i| p[i][1]);
        match (self.weight, self.squared) {
            (PlanarWeight::Unit, false) => self.block::<false, 0>(x, y, rows, scratch),
            (PlanarWeight::Unit, true) => self.block::<true, 0>(x, y, rows, scratch),
            (PlanarWeight::Distance, false) => self.block::<false, 1>(x, y, rows, scratch),
            (PlanarWeight::Distance, true) => self.block::<true, 1>(x, y, rows, scratch),
            (PlanarWeight::DistanceSquared, false) => self.block::<false, 2>(x, y, rows, scratch),
            (PlanarWeight::DistanceSquared, true) => self.block::<true, 2>(x, y, rows, scratch),
        }
    }
}

impl<T: Real> Ring<T> {
    /// Whether the block kernel beats the one-point path, which vectorizes over the vertices
    /// (measured on an AVX2 machine): in `f64` when AVX2 is there (four lanes in one register;
    /// with two-lane SIMD the one-point path is faster), in `f32` (whose four lanes fill only
    /// half an AVX2 register) up to about 100 vertices.
    pub(crate) fn block_pays(&self) -> bool {
        if std::mem::size_of::<T>() >= 8 {
            lanes::wide_simd()
        } else {
            self.px.len() < 96
        }
    }

    /// The block kernel for beta = 2 (`SQUARED`) or 1 and `c = r^POWER`.
    #[inline(always)]
    fn block<const SQUARED: bool, const POWER: u8>(
        &self,
        x: [T; LANES],
        y: [T; LANES],
        mut rows: [&mut [T]; LANES],
        scratch: &mut [[T; LANES]],
    ) -> u32 {
        let n = self.px.len();
        let xs = Lanes(x).map(|v| v * self.inv_scale);
        let ys = Lanes(y).map(|v| v * self.inv_scale);
        let mut redo = 0u32;
        for (i, row) in rows.iter().enumerate() {
            if !xs.0[i].is_finite() || !ys.0[i].is_finite() || row.len() != n {
                redo |= 1 << i;
            }
        }
        if redo == (1 << LANES) - 1 || n < 3 || scratch.len() != n {
            return redo;
        }
        let ctx = Block {
            xs,
            ys,
            vertices: &self.block_vertices[..n],
            two: Lanes::splat(T::one() + T::one()),
        };
        let mut sums = Sums::new(n);

        // Corner 0 (segments n - 1 and 0) and corner 1.
        let first = ctx.offset(0);
        let last = ctx.offset(n - 1);
        let second = ctx.offset(1);
        let seg_last = ctx.segment(n - 1, last, first);
        let seg_0 = ctx.segment(0, first, second);
        let (to_prev_0, to_next_0, to_self_0, term) =
            ctx.corner::<SQUARED, POWER>(0, seg_last, seg_0, last, first.r);
        sums.add(0, term, seg_last.0.max(seg_0.0));
        let third = if n > 3 { ctx.offset(2) } else { last };
        let seg_1 = ctx.segment(1, second, third);
        let (to_prev_1, to_next_1, to_self_1, term) =
            ctx.corner::<SQUARED, POWER>(1, seg_0, seg_1, first, second.r);
        sums.add(1, term, seg_1.0);

        // Corners 2 ..= n - 1: corner k completes the coordinate of vertex k - 1, which also
        // takes contributions from corners k - 2 and k - 1.
        let mut carry = Carry {
            behind: second,
            here: third,
            seg_prev: seg_1,
            to_next_2back: to_next_0,
            to_next_1back: to_next_1,
            to_self_1back: to_self_1,
        };
        // (The last two corners reuse vertex n - 1 and segment n - 1 from above.)
        for k in 2..n.saturating_sub(2) {
            let ahead = ctx.offset(k + 1);
            let seg = ctx.segment(k, carry.here, ahead);
            ctx.step::<SQUARED, POWER>(k, &mut carry, ahead, seg, &mut sums, scratch);
        }
        if n >= 4 {
            let seg = ctx.segment(n - 2, carry.here, last);
            ctx.step::<SQUARED, POWER>(n - 2, &mut carry, last, seg, &mut sums, scratch);
        }
        ctx.step::<SQUARED, POWER>(n - 1, &mut carry, first, seg_last, &mut sums, scratch);
        // Vertex n - 1 (corners n - 2, n - 1, 0) and vertex 0 (corners n - 1, 0, 1).
        let s = carry;
        scratch[n - 1] = (to_prev_0 + s.to_next_2back + s.to_self_1back).0;
        scratch[0] = (to_prev_1 + s.to_next_1back + to_self_0).0;

        let (total, largest) = (sums.total(), sums.largest);
        // Ring::evaluate snaps to a segment where den <= tau num, so where 1 / d is at least
        // about 1 / tau: a lane whose largest 1 / d reaches 1 / (2 tau) is evaluated alone (a
        // superset, whatever the rounding). A NaN 1 / d (lost by `max`) makes W NaN.
        let near = T::one() / (self.on_facet + self.on_facet);
        let mut inv = Lanes::splat(T::zero());
        for i in 0..LANES {
            let total = total.0[i];
            if largest.0[i] >= near || !total.is_finite() || total <= self.tiny {
                redo |= 1 << i;
            } else {
                inv.0[i] = T::one() / total;
            }
        }
        // The rows, one after the other (a single stream of stores: interleaving the four
        // rows' stores stalls on some sizes): lane i of the scratch times 1 / W, LANES vertices
        // at a time. `finite` sums zero exactly when every coordinate is finite.
        let whole = n - n % LANES;
        for (i, row) in rows.iter_mut().enumerate() {
            let inv_i = Lanes::splat(inv.0[i]);
            let mut finite = Lanes::splat(T::zero());
            let (body, rest) = row.split_at_mut(whole);
            for (out, from) in body
                .chunks_exact_mut(LANES)
                .zip(scratch.chunks_exact(LANES))
            {
                let s = Lanes(std::array::from_fn(|j| from[j][i])) * inv_i;
                finite = finite + s.nan_unless_finite();
                out.copy_from_slice(&s.0);
            }
            for (j, (out, from)) in rest.iter_mut().zip(&scratch[whole..]).enumerate() {
                *out = from[i] * inv_i.0[j];
                finite.0[j] += Lanes::splat(*out).nan_unless_finite().0[j];
            }
            if finite.0.iter().any(|f| *f != T::zero()) {
                redo |= 1 << i;
            }
        }
        redo
    }
}

/// `W` as [`Ring::evaluate`] sums it: four partial sums over the first `full` corners (in a
/// rotating array, so `part[0]` is always the one for the current corner), combined pairwise,
/// then the remaining corners one by one; and the largest `1 / d` seen. (Only fixed indices, so
/// all of it stays in registers.)
struct Sums<T> {
    part: [Lanes<T>; 4],
    total: Lanes<T>,
    largest: Lanes<T>,
    full: usize,
    n: usize,
}

impl<T: Real> Sums<T> {
    #[inline(always)]
    fn new(n: usize) -> Self {
        Self {
            part: [Lanes::splat(T::zero()); 4],
            total: Lanes::splat(T::zero()),
            largest: Lanes::splat(T::zero()),
            full: n - n % 4,
            n,
        }
    }

    /// Corner `k`'s term of `W` (corners in order), and `1 / d` of a segment.
    #[inline(always)]
    fn add(&mut self, k: usize, term: Lanes<T>, inv_d: Lanes<T>) {
        let p = &mut self.part;
        if k < self.full {
            *p = [p[1], p[2], p[3], p[0] + term];
        } else {
            if k == self.full {
                self.total = (p[0] + p[1]) + (p[2] + p[3]);
            }
            self.total = self.total + term;
        }
        self.largest = self.largest.max(inv_d);
    }

    /// `W`, once every corner is in.
    #[inline(always)]
    fn total(&self) -> Lanes<T> {
        let p = &self.part;
        if self.full == self.n {
            (p[0] + p[1]) + (p[2] + p[3])
        } else {
            self.total
        }
    }
}

/// What the block kernel carries from one corner to the next.
#[derive(Clone, Copy)]
struct Carry<T> {
    /// `X - P_{k-1}` and `X - P_k`.
    behind: Offset<T>,
    here: Offset<T>,
    /// Segment `k - 1`: `(1 / d, A2)`.
    seg_prev: (Lanes<T>, Lanes<T>),
    /// Corner `k - 2`'s contribution to `P_{k-1}`, corner `k - 1`'s to `P_k` and to
    /// `P_{k-1}`.
    to_next_2back: Lanes<T>,
    to_next_1back: Lanes<T>,
    to_self_1back: Lanes<T>,
}

/// Everything the block kernel reads about vertex `k`, its segment `k` and its corner `k`, side
/// by side (one or two cache lines per vertex, and loads that do not march in step with the
/// stores into the rows, which in separate arrays can alias them modulo 4 KiB and stall).
#[derive(Clone, Debug)]
pub(crate) struct BlockVertex<T> {
    /// `P_k`.
    pub px: T,
    pub py: T,
    /// Segment `k`: `P_{k+1} - P_k` and its length.
    pub ex: T,
    pub ey: T,
    pub len: T,
    /// Corner `k`: `m sin(phi) / 2`, `m sin(phi) (P_{k+1} - P_{k-1}) / 2`, `m sin(phi) Vol(S)`.
    pub hm: T,
    pub gx: T,
    pub gy: T,
    pub vw: T,
}

/// What the block kernel reads: the lanes' points and the ring's per-vertex data.
struct Block<'a, T> {
    xs: Lanes<T>,
    ys: Lanes<T>,
    vertices: &'a [BlockVertex<T>],
    two: Lanes<T>,
}

impl<T: Real> Block<'_, T> {
    /// Corner `k` (`2 <= k < n`), with `X - P_{k+1}` in `ahead` and segment `k` in `seg`:
    /// accumulates its terms, writes the coordinate of vertex `k - 1` and moves `carry` on by
    /// one vertex.
    #[inline(always)]
    fn step<const SQUARED: bool, const POWER: u8>(
        &self,
        k: usize,
        carry: &mut Carry<T>,
        ahead: Offset<T>,
        seg: (Lanes<T>, Lanes<T>),
        sums: &mut Sums<T>,
        scratch: &mut [[T; LANES]],
    ) {
        let s = *carry;
        let (to_prev, to_next, to_self, term) =
            self.corner::<SQUARED, POWER>(k, s.seg_prev, seg, s.behind, s.here.r);
        sums.add(k, term, seg.0);
        scratch[k - 1] = (to_prev + s.to_next_2back + s.to_self_1back).0;
        *carry = Carry {
            behind: s.here,
            here: ahead,
            seg_prev: seg,
            to_next_2back: s.to_next_1back,
            to_next_1back: to_next,
            to_self_1back: to_self,
        };
    }

    /// `X - P_k` and its length.
    #[inline(always)]
    fn offset(&self, k: usize) -> Offset<T> {
        let dx = self.xs - Lanes::splat(self.vertices[k].px);
        let dy = self.ys - Lanes::splat(self.vertices[k].py);
        Offset {
            x: dx,
            y: dy,
            r: (dx * dx + dy * dy).sqrt(),
        }
    }

    /// Segment `k` from `s = X - P_k` to `t = X - P_{k+1}`: `(1 / d, A2)`.
    #[inline(always)]
    fn segment(&self, k: usize, s: Offset<T>, t: Offset<T>) -> (Lanes<T>, Lanes<T>) {
        let (ex, ey) = (
            Lanes::splat(self.vertices[k].ex),
            Lanes::splat(self.vertices[k].ey),
        );
        let a2 = s.y * ex - s.x * ey;
        let dot = s.x * t.x + s.y * t.y;
        let p = s.r * t.r + dot.abs();
        let sum = s.r + t.r + Lanes::splat(self.vertices[k].len);
        let num = Lanes::select_nonnegative(dot, sum, sum * p);
        let den = Lanes::select_nonnegative(dot, self.two * p, self.two * a2 * a2);
        (num / den, a2)
    }

    /// Corner `k` with segments `k - 1` and `k`, `a = X - P_{k-1}` and `r = |X - P_k|`: the
    /// contributions of its weight to `P_{k-1}`, `P_{k+1}`, `P_k` and `W`.
    #[inline(always)]
    fn corner<const SQUARED: bool, const POWER: u8>(
        &self,
        k: usize,
        (d_prev, a_prev): (Lanes<T>, Lanes<T>),
        (d_next, a_next): (Lanes<T>, Lanes<T>),
        a: Offset<T>,
        r: Lanes<T>,
    ) -> (Lanes<T>, Lanes<T>, Lanes<T>, Lanes<T>) {
        let mut w = d_prev * d_next;
        if SQUARED {
            w = w * w;
        }
        match POWER {
            0 => {}
            1 => w = w * r,
            _ => w = w * (r * r),
        }
        let wh = w * Lanes::splat(self.vertices[k].hm);
        let to_self =
            w * (a.x * Lanes::splat(self.vertices[k].gy) - a.y * Lanes::splat(self.vertices[k].gx));
        (
            wh * a_next,
            wh * a_prev,
            to_self,
            w * Lanes::splat(self.vertices[k].vw),
        )
    }
}

/// The 2D kernel for any shape (open polylines, skeletons, graphs) for [`LANES`] points at
/// once: [`Planar::evaluate`]'s passes with a value per lane; lanes on or next to a segment,
/// whose weights leave the safe range, or not finite, are handed back.
impl<T: Real, const N: usize> BlockKernel<T, N> for Planar<T> {
    fn block_scratch_len(&self) -> usize {
        4 * self.px.len() + 2 * self.segments.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        p: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [[T; LANES]],
    ) -> u32 {
        let nv = self.px.len();
        let ns = self.segments.len();
        if N != 2 || scratch.len() != BlockKernel::<T, N>::block_scratch_len(self) {
            return (1 << LANES) - 1;
        }
        let xs = Lanes(std::array::from_fn(|i| p[i][0] * self.inv_scale));
        let ys = Lanes(std::array::from_fn(|i| p[i][1] * self.inv_scale));
        let mut redo = 0u32;
        for (i, row) in rows.iter().enumerate() {
            if !xs.0[i].is_finite() || !ys.0[i].is_finite() || row.len() != nv {
                redo |= 1 << i;
            }
        }
        if redo == (1 << LANES) - 1 {
            return redo;
        }
        let (dx, rest) = scratch.split_at_mut(nv);
        let (dy, rest) = rest.split_at_mut(nv);
        let (r, rest) = rest.split_at_mut(nv);
        let (inv_d, rest) = rest.split_at_mut(ns);
        let (area2, acc) = rest.split_at_mut(ns);
        for ((((dx, dy), r), px), py) in dx
            .iter_mut()
            .zip(dy.iter_mut())
            .zip(r.iter_mut())
            .zip(&self.px)
            .zip(&self.py)
        {
            let u = xs - Lanes::splat(*px);
            let v = ys - Lanes::splat(*py);
            (*dx, *dy, *r) = (u.0, v.0, (u * u + v * v).sqrt().0);
        }
        let two = Lanes::splat(T::one() + T::one());
        let tau = Lanes::splat(self.on_facet);
        let mut on = [false; LANES];
        for ((sg, inv_d), area2) in self
            .segments
            .iter()
            .zip(inv_d.iter_mut())
            .zip(area2.iter_mut())
        {
            let (dsx, dsy, rs) = (Lanes(dx[sg.s]), Lanes(dy[sg.s]), Lanes(r[sg.s]));
            let (dtx, dty, rt) = (Lanes(dx[sg.t]), Lanes(dy[sg.t]), Lanes(r[sg.t]));
            let a2 = dsy * Lanes::splat(sg.ex) - dsx * Lanes::splat(sg.ey);
            let dot = dsx * dtx + dsy * dty;
            let p = rs * rt + dot.abs();
            let sum = rs + rt + Lanes::splat(sg.len);
            let num = Lanes::select_nonnegative(dot, sum, sum * p);
            let den = Lanes::select_nonnegative(dot, two * p, two * a2 * a2);
            let limit = tau * num;
            for (o, (den, limit)) in on.iter_mut().zip(den.0.iter().zip(limit.0)) {
                *o |= *den <= limit;
            }
            (*inv_d, *area2) = ((num / den).0, a2.0);
        }
        acc.iter_mut().for_each(|a| *a = [T::zero(); LANES]);
        let mut total = Lanes::splat(T::zero());
        for c in &self.corners {
            let mut w = Lanes(inv_d[c.f1]) * Lanes(inv_d[c.f2]);
            if self.squared {
                w = w * w;
            }
            let rc = Lanes(r[c.r]);
            match self.weight {
                PlanarWeight::Unit => {}
                PlanarWeight::Distance => w = w * rc,
                PlanarWeight::DistanceSquared => w = w * (rc * rc),
            }
            let add = |to: &mut [T; LANES], term: Lanes<T>| *to = (Lanes(*to) + term).0;
            add(
                &mut acc[c.a],
                w * Lanes::splat(c.coef_a) * Lanes(area2[c.f2]),
            );
            add(
                &mut acc[c.b],
                w * Lanes::splat(c.coef_b) * Lanes(area2[c.f1]),
            );
            let to_r = Lanes(dx[c.a]) * Lanes::splat(c.gy) - Lanes(dy[c.a]) * Lanes::splat(c.gx);
            add(&mut acc[c.r], w * to_r);
            total = total + w * Lanes::splat(c.volume_weight);
        }
        // Normalize, as Planar::evaluate does.
        let usable = std::array::from_fn(|i| {
            let total = total.0[i];
            redo & (1 << i) == 0 && !on[i] && total.is_finite() && total > self.tiny
        });
        redo | lanes::write_rows(rows, acc, total, usable, |a, inv, _| a * inv)
    }
}
