//! Gradients of the 2D fast path for any shape (polylines, skeletons, graphs): its passes with
//! dual numbers, for one point (`Dual<T, N>`) or four (`Dual<Lanes<T>, N>`), `N = 2`, with the
//! corner weights' gradients centred as in `family::gradient`. The values are those of the
//! value path, bit for bit. A point on a segment, next to three or more segments (a branching
//! vertex: there the boundary's form of the generic path is needed, see
//! `tolerance::gradient_near`), or out of the fast path's range is left to the generic path.

use super::super::gradient::{normalize_gradients, normalize_values};
use super::formulas::WithGradients;
use super::{Offsets, Planar};
use crate::dual::Dual;
use crate::kernel::{self, GradientKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::{Mask, Num};
use crate::tolerance;
use crate::{Point, Real};

impl<T: Real> Planar<T> {
    /// The duals the gradient pass needs: offsets per vertex, `1 / d` and `A2` per segment, a
    /// weight per corner, an accumulator per vertex.
    pub(crate) fn gradient_scratch_len(&self) -> usize {
        4 * self.px.len() + 2 * self.segments.len() + self.corners.len()
    }

    /// The gradient pass at the scaled point `(xs, ys)`: leaves the vertices' centred
    /// `(w_v, grad w_v)` in the accumulator part of `scratch` and returns the points it cannot
    /// take and `(W, grad W)`.
    #[inline(always)]
    fn gradient_pass<V: Num<Scalar = T>, const N: usize>(
        &self,
        xs: V,
        ys: V,
        scratch: &mut [Dual<V, N>],
    ) -> (V::Mask, Dual<V, N>) {
        let (nv, ns, nc) = (self.px.len(), self.segments.len(), self.corners.len());
        let (dx, rest) = scratch.split_at_mut(nv);
        let (dy, rest) = rest.split_at_mut(nv);
        let (r, rest) = rest.split_at_mut(nv);
        let (inv_d, rest) = rest.split_at_mut(ns);
        let (area2, rest) = rest.split_at_mut(ns);
        let (weights, acc) = rest.split_at_mut(nc);
        let inv = V::splat(self.params.inv_scale);
        let unit = |k: usize| std::array::from_fn(|j| if j == k { inv } else { V::zero() });
        self.offsets(
            Dual::new(xs, unit(0)),
            Dual::new(ys, unit(1)),
            [&mut *dx, &mut *dy, &mut *r],
        );
        let at = Offsets { x: dx, y: dy, r };
        let on = self.segments::<_, WithGradients>(at, inv_d, area2);
        // Three or more segments near: the generic path's form for the boundary.
        let limit = V::splat(T::one() / tolerance::gradient_near::<T>());
        let count = inv_d.iter().fold(V::zero(), |c, d| {
            c + V::select(d.v.ge(limit), V::one(), V::zero())
        });
        let at_least = nalgebra::convert::<f64, T>(tolerance::GRADIENT_NEAR_FACETS as f64);
        let near = count.ge(V::splat(at_least)) | near_a_vertex(r);
        // The weights with their raw gradients, W and the sum of omega Vol g (corner by
        // corner, as the sweep adds W), then the centring.
        let weight = self.params.weight;
        let mut raw = <Dual<V, N> as Num>::zero();
        for (w, c) in weights.iter_mut().zip(&self.corners) {
            *w = weight.apply(inv_d[c.f1], inv_d[c.f2], r[c.r]);
            raw = raw + w.scale(c.data.vw);
        }
        let mean: [V; N] = std::array::from_fn(|k| raw.g[k] / raw.v);
        for w in weights.iter_mut() {
            *w = w.centred(&mean);
        }
        let total = self.sweep_corners(at, area2, acc, &*weights);
        let tiny = V::splat(self.params.tiny);
        let in_range = total.v.is_finite() & total.v.gt(tiny);
        (on | near | !in_range, total)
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
        if N != 2 {
            return false;
        }
        let (bail, total) = self.gradient_pass(xs, ys, scratch);
        if bail {
            return false;
        }
        let acc = &scratch[scratch.len() - self.px.len()..];
        normalize_values(acc, total, out, T::one())
            & normalize_gradients(acc, total, gradients, T::one())
    }
}

/// The points within [`tolerance::gradient_near`] (in units of the shape's size) of a vertex,
/// from the distances `r` to every vertex. There the fast paths' gradients lose digits like
/// `eps / r` (measured: `4e-5` at `1e-12` from a vertex of a 7-gon with `c = r`), because
/// their `A2 = D_s x e` is rounded relative to the far end of each segment; such points take
/// the generic path's gradients (the values stay the fast path's).
#[inline(always)]
pub(crate) fn near_a_vertex<T: Real, V: Num<Scalar = T>, const N: usize>(
    r: &[Dual<V, N>],
) -> V::Mask {
    let near = V::splat(tolerance::gradient_near::<T>());
    r.iter()
        .fold(V::Mask::splat(false), |m, r| m | r.v.le(near))
}

/// The 2D gradients for [`LANES`] points at once: the one-point gradient pass with lanes (so
/// every row equals the one-point result bit for bit); the lanes it cannot take are handed
/// back.
impl<T: Real, const N: usize> GradientKernel<T, N> for Planar<T> {
    fn gradient_scratch_len(&self) -> usize {
        Planar::gradient_scratch_len(self)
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
        let n = self.px.len();
        let mut redo = kernel::unusable_lanes(x, &rows, n);
        redo |= kernel::short_gradient_rows(&grads, n * N);
        if N != 2 || redo == ALL_LANES || scratch.len() != Planar::gradient_scratch_len(self) {
            return ALL_LANES;
        }
        let (xs, ys, beyond) = self.params.scaled_lanes(x);
        let redo = redo | beyond;
        let (bail, total) = self.gradient_pass(xs, ys, scratch);
        let redo = redo | bail.bits();
        let acc = &scratch[scratch.len() - n..];
        let usable = !LaneMask::from_bits(redo);
        redo | kernel::write_gradient_rows(rows, grads, acc, total, usable)
    }
}
