//! Gradients of the closed-polygon fast path: the passes of [`Ring::evaluate`] run with dual
//! numbers (for one point, `Dual<T, N>`, or for a block, `Dual<Lanes<T>, N>`; `N = 2`), with the
//! corner weights' gradients centred between the weights and the corner terms (as the generic
//! path does, see `family::gradient`): `omega_k (g_k - m)`, `m` the `omega Vol`-weighted mean
//! of the log-gradients `g_k`. (Next to a segment or a vertex of a closed polygon one corner
//! dominates and this form keeps its accuracy: see `tolerance::gradient_near`.) The values are
//! those of the value path, bit for bit. A point on a segment, or out of the fast path's
//! range, is left to the generic path's gradients.

use super::super::formulas::{
    corner, segment_gradient, CornerTerms, CornerWeight, Offset, SegmentGradient, WithCornerWeight,
    WithGradients,
};
use super::super::gradient::near_a_vertex;
use super::super::Offsets;
use super::{sum_in_fours, vertex_sums, Ring, View};
use crate::dual::Dual;
use crate::kernel::{self, GradientKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::{Mask, Num};
use crate::{Point, Real};

impl<T: Real> Ring<T> {
    /// The duals the gradient pass needs (the value path's layout).
    pub(crate) fn gradient_scratch_len(&self) -> usize {
        self.scratch_len()
    }

    /// The gradient pass at the scaled point `(xs, ys)`: fills `scratch` (the one-point
    /// layout) and returns the points it cannot take (on or next to a segment, or `W` out of
    /// range) and `(W, grad W)`; the vertices' centred `(w_v, grad w_v)` are then
    /// [`vertex_sums`] of the three contribution arrays ([`split`]).
    #[inline(always)]
    fn gradient_pass<V: Num<Scalar = T>, const N: usize>(
        &self,
        weight: CornerWeight<T>,
        xs: V,
        ys: V,
        scratch: &mut [Dual<V, N>],
    ) -> (V::Mask, Dual<V, N>) {
        let v = self.view();
        let n = v.len();
        let s = split(scratch, n);
        let inv = V::splat(self.params.inv_scale);
        let unit = |k: usize| std::array::from_fn(|j| if j == k { inv } else { V::zero() });
        v.offsets(
            Dual::new(xs, unit(0)),
            Dual::new(ys, unit(1)),
            [&mut *s.dx, &mut *s.dy, &mut *s.r],
        );
        let (from, to) = (
            Offsets {
                x: &s.dx[1..=n],
                y: &s.dy[1..=n],
                r: &s.r[1..=n],
            },
            Offsets {
                x: &s.dx[2..n + 2],
                y: &s.dy[2..n + 2],
                r: &s.r[2..n + 2],
            },
        );
        let on = v.segments::<_, WithGradients>(
            from,
            to,
            self.params.on_facet,
            [&mut *s.inv_d, &mut *s.area2],
        );
        let a = Offsets {
            x: &s.dx[..n],
            y: &s.dy[..n],
            r: &s.r[1..=n],
        };
        v.corner_weights(weight, a.r, s.inv_d, s.weights);
        // Centre the weights' gradients: W and the sum of omega Vol g from the raw gradients.
        for (t, (w, vw)) in s
            .to_self
            .iter_mut()
            .zip(s.weights.iter().zip(v.volume_weight))
        {
            *t = w.scale(*vw);
        }
        let raw = sum_in_fours(&s.to_self[..n]);
        let mean: [V; N] = std::array::from_fn(|k| raw.g[k] / raw.v);
        for w in s.weights.iter_mut() {
            *w = w.centred(&mean);
        }
        v.corner_terms(
            a,
            s.area2,
            [&mut *s.to_prev, &mut *s.to_next, &mut *s.to_self],
            s.weights,
        );
        let total = sum_in_fours(&s.weights[..n]);
        let tiny = V::splat(self.params.tiny);
        let in_range = total.v.is_finite() & total.v.gt(tiny);
        (on | near_a_vertex(&s.r[1..=n]) | !in_range, total)
    }

    /// The values and gradients at `(x, y)` into `out` and `gradients` (`n x N`); `false` if
    /// the generic path must give them.
    pub(crate) fn evaluate_gradients<const N: usize>(
        &self,
        x: T,
        y: T,
        scratch: &mut [Dual<T, N>],
        out: &mut [T],
        gradients: &mut [T],
    ) -> bool {
        let Some((xs, ys)) = self.params.scaled(x, y) else {
            return false;
        };
        if N != 2 || out.len() != self.n {
            return false;
        }
        self.params.weight.dispatch(OnePoint {
            ring: self,
            xs,
            ys,
            scratch,
            out,
            gradients,
        })
    }
}

impl<T: Real> View<'_, T> {
    /// Segment `k` from `s = X - P_k` to `t = X - P_{k+1}`, with gradients
    /// ([`segment_gradient`]).
    #[inline(always)]
    fn segment_gradient<V: Num<Scalar = T>, const N: usize>(
        &self,
        k: usize,
        s: Offset<Dual<V, N>>,
        t: Offset<Dual<V, N>>,
    ) -> SegmentGradient<V, N> {
        segment_gradient(s, t, self.ex[k], self.ey[k], self.len[k])
    }
}

/// The gradient pass's scratch, by meaning (the value path's layout, in duals).
struct Split<'a, D> {
    dx: &'a mut [D],
    dy: &'a mut [D],
    r: &'a mut [D],
    inv_d: &'a mut [D],
    area2: &'a mut [D],
    to_prev: &'a mut [D],
    to_next: &'a mut [D],
    to_self: &'a mut [D],
    weights: &'a mut [D],
}

#[inline(always)]
fn split<D>(scratch: &mut [D], n: usize) -> Split<'_, D> {
    let (dx, rest) = scratch.split_at_mut(n + 2);
    let (dy, rest) = rest.split_at_mut(n + 2);
    let (r, rest) = rest.split_at_mut(n + 2);
    let (inv_d, rest) = rest.split_at_mut(n + 1);
    let (area2, rest) = rest.split_at_mut(n + 1);
    let (to_prev, rest) = rest.split_at_mut(n);
    let (to_next, rest) = rest.split_at_mut(n);
    let (to_self, rest) = rest.split_at_mut(n);
    Split {
        dx,
        dy,
        r,
        inv_d,
        area2,
        to_prev,
        to_next,
        to_self,
        weights: &mut rest[..n],
    }
}

/// [`Ring::evaluate_gradients`] with its corner weight known at compile time.
struct OnePoint<'a, T, const N: usize> {
    ring: &'a Ring<T>,
    xs: T,
    ys: T,
    scratch: &'a mut [Dual<T, N>],
    out: &'a mut [T],
    gradients: &'a mut [T],
}

impl<T: Real, const N: usize> WithCornerWeight<T> for OnePoint<'_, T, N> {
    type Output = bool;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> bool {
        let OnePoint {
            ring,
            xs,
            ys,
            scratch,
            out,
            gradients,
        } = self;
        let (bail, total) = ring.gradient_pass(weight, xs, ys, scratch);
        if bail {
            return false;
        }
        let s = split(scratch, ring.n);
        let inv = T::one() / total.v;
        let mut ok = true;
        vertex_sums([&*s.to_prev, &*s.to_next, &*s.to_self], |v, sum| {
            let l = sum.v * inv;
            out[v] = l;
            ok &= l.is_finite();
            for k in 0..N {
                let g = (sum.g[k] - l * total.g[k]) * inv;
                gradients[v * N + k] = g;
                ok &= g.is_finite();
            }
        });
        ok
    }
}

/// The closed-polygon gradients for [`LANES`] points at once: the one-point gradient pass's
/// formulas in two fused sweeps over the vertices (see [`Sweeps`]), so every row equals the
/// one-point result bit for bit; the lanes it cannot take are handed back.
impl<T: Real, const N: usize> GradientKernel<T, N> for Ring<T> {
    /// AVX-512 where the CPU has it (with four lanes: eight were 3.5 times slower): the duals of
    /// the first sweep keep more values live than AVX2's 16 registers hold (8 to 13% faster on
    /// the README's 128-gon; see [`crate::kernel::arch`]).
    const AVX512: bool = true;

    fn gradient_scratch_len(&self) -> usize {
        3 * self.n
    }

    #[inline(always)]
    fn gradient_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        grads: [&mut [T]; LANES],
        scratch: &mut [Dual<Lanes<T>, N>],
        _: &mut [Lanes<T>],
    ) -> u32 {
        let n = self.n;
        let mut redo = kernel::unusable_lanes(x, &rows, n);
        redo |= kernel::short_gradient_rows(&grads, n * N);
        if N != 2 || redo == ALL_LANES || n < 3 || scratch.len() != 3 * n {
            return ALL_LANES;
        }
        let (xs, ys, beyond) = self.params.scaled_lanes(x);
        let redo = redo | beyond;
        self.params.weight.dispatch(Block {
            ring: self,
            xs,
            ys,
            rows,
            grads,
            scratch,
            redo,
        })
    }
}

/// The block gradient kernel with its corner weight known at compile time.
struct Block<'a, T, const N: usize> {
    ring: &'a Ring<T>,
    xs: Lanes<T>,
    ys: Lanes<T>,
    rows: [&'a mut [T]; LANES],
    grads: [&'a mut [T]; LANES],
    scratch: &'a mut [Dual<Lanes<T>, N>],
    redo: u32,
}

/// The gradient pass of [`Ring::gradient_pass`] for a block, fused into two sweeps over the
/// vertices whose intermediate values live in registers, carried from one vertex to the next
/// (as in the value kernel, `ring/block.rs`): the first computes the offsets, the segments'
/// `1 / d` and `A2` and the corner weights with their raw gradients (kept: the weights, the
/// `A2`, and the terms of the centring's sum), the second the centred corner terms and the
/// vertices' sums. Every quantity is computed by the same formula, in the same order, as in the
/// one-point passes, and the sums over all corners go through [`sum_in_fours`] as there.
struct Sweeps<'a, T: Real, const N: usize> {
    v: View<'a, T>,
    xs: Dual<Lanes<T>, N>,
    ys: Dual<Lanes<T>, N>,
    weight: CornerWeight<T>,
    tau: T,
}

impl<T: Real, const N: usize> Sweeps<'_, T, N> {
    /// `X - P_k` and its length.
    #[inline(always)]
    fn offset(&self, k: usize) -> Offset<Dual<Lanes<T>, N>> {
        self.v.offset(self.xs, self.ys, k)
    }

    /// The first sweep: corner `k`'s weight into `weights[k]`, segment `k`'s `A2` into
    /// `area2[k]` and `omega_k m sin(phi) Vol(S)` into `to_w[k]`, asking for the cache lines of
    /// the rows and gradient rows the block will write ([`kernel::prefetch_rows`]); returns the
    /// lanes on a segment or within [`crate::tolerance::gradient_near`] of a vertex.
    #[inline(always)]
    fn weights(
        &self,
        weights: &mut [Dual<Lanes<T>, N>],
        area2: &mut [Dual<Lanes<T>, N>],
        to_w: &mut [Dual<Lanes<T>, N>],
        (rows, grads): (&[&mut [T]; LANES], &[&mut [T]; LANES]),
    ) -> LaneMask {
        let n = self.v.len();
        let near = Lanes::splat(crate::tolerance::gradient_near::<T>());
        let (weights, area2, to_w) = (&mut weights[..n], &mut area2[..n], &mut to_w[..n]);
        let first = self.offset(0);
        let last = self.offset(n - 1);
        let closing = self.v.segment_gradient(n - 1, last, first);
        let mut on = closing.terms.on(self.tau) | last.r.v.le(near);
        let mut prev_inv_d = closing.inv_d;
        let mut here = first;
        for k in 0..n {
            let (ahead, seg) = if k + 1 < n {
                let ahead = self.offset(k + 1);
                let seg = self.v.segment_gradient(k, here, ahead);
                on = on | seg.terms.on(self.tau);
                (ahead, seg)
            } else {
                (first, closing)
            };
            on = on | here.r.v.le(near);
            kernel::prefetch_rows(rows, k, 1);
            kernel::prefetch_rows(grads, k, N);
            let inv_d = seg.inv_d;
            let w = self.weight.apply(prev_inv_d, inv_d, here.r);
            weights[k] = w;
            area2[k] = seg.a2;
            to_w[k] = w.scale(self.v.volume_weight[k]);
            prev_inv_d = inv_d;
            here = ahead;
        }
        on
    }

    /// Corner `k`'s contributions, from its (centred) weight.
    #[inline(always)]
    fn corner(
        &self,
        weights: &[Dual<Lanes<T>, N>],
        area2: &[Dual<Lanes<T>, N>],
        k: usize,
    ) -> CornerTerms<Dual<Lanes<T>, N>> {
        let w = weights[k];
        let a = if k == 0 { weights.len() - 1 } else { k - 1 };
        let da = Offset {
            x: self.xs - Dual::splat(self.v.px[a]),
            y: self.ys - Dual::splat(self.v.py[a]),
            r: Dual::zero(),
        };
        corner(&self.v.corner(k), w, area2[a], area2[k], da)
    }

    /// The second sweep, from the centred weights: every vertex's sum of its three corners'
    /// contributions, `(w_v, grad w_v)`, normalized into `rows` (its cached buffer) as soon
    /// as it is complete; [`Rows::write`] writes them out after the sweep.
    #[inline(always)]
    fn terms(
        &self,
        weights: &[Dual<Lanes<T>, N>],
        area2: &[Dual<Lanes<T>, N>],
        rows: &mut Rows<'_, T, N>,
    ) {
        let n = self.v.len();
        let (weights, area2) = (&weights[..n], &area2[..n]);
        let c0 = self.corner(weights, area2, 0);
        let c1 = self.corner(weights, area2, 1);
        // Corner k (k >= 2) completes vertex k - 1: corner k's V^a, corner k - 2's V^b and
        // corner k - 1's V^r.
        let (mut to_b_2back, mut to_b_1back, mut to_r_1back) = (c0.to_b, c1.to_b, c1.to_r);
        for k in 2..n {
            let c = self.corner(weights, area2, k);
            rows.put(k - 1, c.to_a + to_b_2back + to_r_1back);
            (to_b_2back, to_b_1back, to_r_1back) = (to_b_1back, c.to_b, c.to_r);
        }
        rows.put(n - 1, c0.to_a + to_b_2back + to_r_1back);
        rows.put(0, c1.to_a + to_b_1back + c0.to_r);
    }
}

/// The rows of a block's lanes: `lambda_v = w_v / W` and `(grad w_v - lambda_v grad W) / W`,
/// as [`Ring::evaluate_gradients`] computes them, vertex by vertex into `done` (in the
/// caches), then row by row for the lanes in `write` ([`Rows::write`]: one row at a time, so
/// the stores stream into memory); `finite` collects whether every value and gradient is
/// finite.
struct Rows<'a, T: Real, const N: usize> {
    rows: [&'a mut [T]; LANES],
    grads: [&'a mut [T]; LANES],
    done: &'a mut [Dual<Lanes<T>, N>],
    /// `(W, grad W)` and `1 / W`.
    total: Dual<Lanes<T>, N>,
    inv: Lanes<T>,
    write: [bool; LANES],
    finite: LaneMask,
}

impl<T: Real, const N: usize> Rows<'_, T, N> {
    /// Vertex `v`'s value and gradient from its sum.
    #[inline(always)]
    fn put(&mut self, v: usize, sum: Dual<Lanes<T>, N>) {
        let l = sum.v * self.inv;
        let mut finite = l.is_finite();
        let g: [Lanes<T>; N] = std::array::from_fn(|k| (sum.g[k] - l * self.total.g[k]) * self.inv);
        for gk in &g {
            finite = finite & gk.is_finite();
        }
        self.finite = self.finite & finite;
        self.done[v] = Dual::new(l, g);
    }

    /// Every lane's row and gradient rows from `done`, for the lanes in `write`.
    #[inline(always)]
    fn write(self) {
        let n = self.done.len();
        for (i, (row, grad)) in self.rows.into_iter().zip(self.grads).enumerate() {
            if !self.write[i] {
                continue;
            }
            let rows = row[..n].iter_mut().zip(grad[..n * N].chunks_exact_mut(N));
            for ((value, gradient), d) in rows.zip(&*self.done) {
                *value = d.v.0[i];
                for (g, dg) in gradient.iter_mut().zip(&d.g) {
                    *g = dg.0[i];
                }
            }
        }
    }
}

impl<T: Real, const N: usize> WithCornerWeight<T> for Block<'_, T, N> {
    type Output = u32;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> u32 {
        let Block {
            ring,
            xs,
            ys,
            rows,
            grads,
            scratch,
            redo,
        } = self;
        let n = ring.n;
        let inv = Lanes::splat(ring.params.inv_scale);
        let unit = |k: usize| std::array::from_fn(|j| if j == k { inv } else { Lanes::zero() });
        let sweeps = Sweeps {
            v: ring.view(),
            xs: Dual::new(xs, unit(0)),
            ys: Dual::new(ys, unit(1)),
            weight,
            tau: ring.params.on_facet,
        };
        let (weights, rest) = scratch.split_at_mut(n);
        let (area2, to_w) = rest.split_at_mut(n);
        let on = sweeps.weights(weights, area2, to_w, (&rows, &grads));
        // W (as the one-point path adds the centred terms, whose values are these) and the
        // centring.
        let raw = sum_in_fours(&to_w[..n]);
        let tiny = Lanes::splat(ring.params.tiny);
        let in_range = raw.v.is_finite() & raw.v.gt(tiny);
        let redo = redo | (on | !in_range).bits();
        if redo == ALL_LANES {
            return redo;
        }
        // The centring, and W with the centred gradients (whose values are the same terms).
        let mean: [Lanes<T>; N] = std::array::from_fn(|k| raw.g[k] / raw.v);
        let volume_weight = &ring.view().volume_weight[..n];
        for ((w, t), vw) in weights.iter_mut().zip(to_w.iter_mut()).zip(volume_weight) {
            *w = w.centred(&mean);
            *t = w.scale(*vw);
        }
        let total = sum_in_fours(&to_w[..n]);
        let mut out = Rows {
            rows,
            grads,
            done: &mut to_w[..n],
            total,
            inv: Lanes::one() / total.v,
            write: std::array::from_fn(|i| redo & (1 << i) == 0),
            finite: LaneMask::splat(true),
        };
        sweeps.terms(weights, area2, &mut out);
        let finite = out.finite;
        out.write();
        redo | (!finite).bits()
    }
}
