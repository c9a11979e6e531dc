//! Gradients of the closed-polygon fast path: the passes of [`Ring::evaluate`] run with dual
//! numbers (for one point, `Dual<T, N>`, or for a block, `Dual<Lanes<T>, N>`; `N = 2`), with the
//! corner weights' gradients centred between the weights and the corner terms (as the generic
//! path does, see `family::gradient`): `omega_k (g_k - m)`, `m` the `omega Vol`-weighted mean
//! of the log-gradients `g_k`. (Next to a segment or a vertex of a closed polygon one corner
//! dominates and this form keeps its accuracy: see `tolerance::gradient_near`.) The values are
//! those of the value path, bit for bit. A point on a segment, or out of the fast path's
//! range, is left to the generic path's gradients.

use super::super::formulas::{CornerWeight, WithCornerWeight};
use super::super::Offsets;
use super::{sum_in_fours, vertex_sums, Ring};
use crate::dual::Dual;
use crate::kernel::{self, GradientKernel};
use crate::lanes::{Lanes, ALL_LANES, LANES};
use crate::num::Num;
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
        let on = v.segments(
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
            w.g = std::array::from_fn(|k| w.g[k] - w.v * mean[k]);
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
        (on | !in_range, total)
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

/// The closed-polygon gradients for [`LANES`] points at once: the one-point gradient pass with
/// lanes (so every row equals the one-point result bit for bit); the lanes it cannot take are
/// handed back.
impl<T: Real, const N: usize> GradientKernel<T, N> for Ring<T> {
    fn gradient_scratch_len(&self) -> usize {
        self.scratch_len()
    }

    #[inline(always)]
    fn gradient_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        grads: [&mut [T]; LANES],
        scratch: &mut [Dual<Lanes<T>, N>],
    ) -> u32 {
        let n = self.n;
        let mut redo = kernel::unusable_lanes(x, &rows, n);
        for (i, g) in grads.iter().enumerate() {
            if g.len() != n * N {
                redo |= 1 << i;
            }
        }
        if N != 2 || redo == ALL_LANES || scratch.len() != self.scratch_len() {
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

impl<T: Real, const N: usize> WithCornerWeight<T> for Block<'_, T, N> {
    type Output = u32;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> u32 {
        let Block {
            ring,
            xs,
            ys,
            mut rows,
            mut grads,
            scratch,
            redo,
        } = self;
        let (bail, total) = ring.gradient_pass(weight, xs, ys, scratch);
        let mut redo = redo | bail.bits();
        if redo == ALL_LANES {
            return redo;
        }
        let s = split(scratch, ring.n);
        // The vertices' sums (into the free weights array), then the rows lane by lane.
        vertex_sums([&*s.to_prev, &*s.to_next, &*s.to_self], |v, sum| {
            s.weights[v] = sum
        });
        let inv = Lanes::one() / total.v;
        let mut bad = 0u32;
        for (i, (row, grad)) in rows.iter_mut().zip(grads.iter_mut()).enumerate() {
            if redo & (1 << i) != 0 {
                continue;
            }
            let mut ok = true;
            for ((o, g), sum) in row
                .iter_mut()
                .zip(grad.chunks_exact_mut(N))
                .zip(&*s.weights)
            {
                let l = sum.v.0[i] * inv.0[i];
                *o = l;
                ok &= l.is_finite();
                for (k, gk) in g.iter_mut().enumerate() {
                    *gk = (sum.g[k].0[i] - l * total.g[k].0[i]) * inv.0[i];
                    ok &= gk.is_finite();
                }
            }
            if !ok {
                bad |= 1 << i;
            }
        }
        redo |= bad;
        redo
    }
}
