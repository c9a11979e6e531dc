//! Gradients of the 2D mean value coordinates, accurate at every distance from the polygon.
//!
//! The weights are evaluated with dual numbers ([`Dual`]) from the differences `X - P_k`
//! divided by a power of two near the largest of them (as [`MeanValue2d::far`] does, so nothing
//! overflows far away), each half-angle tangent `tau_k = tan(alpha_k / 2)` and its reciprocal
//! from the form that does not cancel (`A / (r r' + D)` or `(r r' - D) / A`, the cross product
//! from the nearer end of the edge). The quotient rule `grad lambda = (grad w - lambda grad W) /
//! W` is exact but subtracts numbers of the size of `grad w / W`, which grows like `1 / h` at
//! distance `h` from an edge unless the weights are first divided by what makes them large;
//! so every weight is multiplied by two common factors, which the normalization removes:
//!
//! - `cot(alpha_m / 2)`, for the edge `m` with the largest tangent (next to an edge, the one
//!   that grows like `1 / h`): its own tangent times it is exactly 1, and every other product
//!   is a product of accurate numbers;
//! - `r_min / r_k`, the smallest distance over each distance (next to a vertex, `1 / r_k`
//!   grows like `1 / r`): exactly 1 for the nearest vertex.
//!
//! The scaled weights and their gradients are then of the size of the coordinates and of their
//! gradients next to an edge. Next to a vertex `v` one weight still has a gradient of size
//! `1 / r` (the angles turn with the direction of `X - P_v`), while the coordinate `lambda_v`
//! is within `r` of 1: the other coordinates' gradients come from the quotient rule (each term
//! of their size), and `grad lambda_v` from `sum_k grad lambda_k = 0`. Far away `W` is taken as
//! the value path takes it (the sum of the weights or the moment of linear precision, whichever
//! cancels less), differentiated.
//!
//! Batches run the same formulas four points at a time ([`MeanValue2d::scaled_weights`] is
//! generic over [`Num`]: each lane's choices, the nearest vertex, the largest tangent, the form
//! of the tangent and of `W`, are selects), with the values from the value kernel, so they
//! equal one point at a time bit for bit.
//!
//! Closer to a vertex than [`tolerance::gradient_pull`] (where squares of the distances
//! underflow) the gradient is that of the point in the same direction at that distance. On an
//! edge or at a vertex: [`EvalError::OnBoundary`] with the edge.

use super::{power_of_two_near, MeanValue2d};
use crate::classic::{gradient_differences, normalized_gradients, pull_distance, Offset};
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::kernel::{self, BlockKernel, GradientKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::{Mask, Num};
use crate::tolerance::{self, largest_finite};
use crate::{Point, Real};

type D2<V> = Dual<V, 2>;

/// `d` times `s` (value and gradient), for a factor `s` that varies by lane: as
/// [`Num::scale`] does for a scalar factor.
#[inline(always)]
fn times<V: Num>(d: D2<V>, s: V) -> D2<V> {
    Dual::new(d.v * s, d.g.map(|g| g * s))
}

/// `k` as a number (the index of a vertex or an edge, lane by lane).
#[inline(always)]
fn index<V: Num>(k: usize) -> V {
    V::splat(nalgebra::convert::<f64, V::Scalar>(k as f64))
}

/// What [`MeanValue2d::scaled_weights`] gives: `W` with its gradient, and the points on an edge
/// to rounding (with the first such edge).
struct Scaled<V: Num> {
    total: D2<V>,
    on_edge: V::Mask,
    edge: V,
}

impl<T: Real> MeanValue2d<T> {
    /// The coordinates at `x` (as `evaluate`) and their gradients (see the module).
    pub(super) fn gradients(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        use crate::BarycentricCoordinates;
        let n = self.vertices.len();
        check_gradient_query(x, out, gradients, n)?;
        self.evaluate(x, workspace, out)?;
        if let Some(v) = self.vertices.iter().position(|p| p == x) {
            return Err(EvalError::OnBoundary { facet: v });
        }
        let diff = gradient_differences(&self.vertices, self.inv_scale, x);
        let scratch = workspace.duals(4 * n);
        let (offsets, rest) = scratch.split_at_mut(3 * n);
        let (offsets, _) = offsets.as_chunks_mut::<3>();
        let weights = &mut rest[..n];
        let mut largest = T::zero();
        for k in 0..n {
            let d = diff(k);
            largest = largest.max(d[0].abs()).max(d[1].abs());
        }
        if !largest.is_finite() || largest == T::zero() {
            return Err(EvalError::OutOfRange);
        }
        let inv_s = T::one() / power_of_two_near(largest);
        let ratio = inv_s / self.inv_scale;
        for (k, o) in offsets.iter_mut().enumerate() {
            let d = diff(k);
            *o = self.offset_duals([d[0], d[1]], inv_s);
        }
        let scaled = self.scaled_weights(offsets, ratio, weights);
        if scaled.on_edge {
            let facet = nalgebra::try_convert::<T, f64>(scaled.edge).map_or(0, |e| e as usize);
            return Err(EvalError::OnBoundary { facet });
        }
        normalized_gradients(weights, scaled.total, gradients)
    }

    /// `[dx, dy, r]` of `X - P` (`d`) divided by `s` (`inv_s = 1 / s`), with their gradients.
    #[inline(always)]
    fn offset_duals<V: Num<Scalar = T>>(&self, d: [V; 2], inv_s: V) -> [D2<V>; 3] {
        let dx = D2::new(d[0] * inv_s, [inv_s, V::zero()]);
        let dy = D2::new(d[1] * inv_s, [V::zero(), inv_s]);
        let r = (dx * dx + dy * dy).sqrt();
        [dx, dy, r]
    }

    /// The scaled weights of the module (with their gradients) into `weights`, for one point
    /// (`V = T`) or four (`V = Lanes<T>`, lane by lane as one point), from the offsets
    /// `[dx, dy, r]` in units `s` and `ratio = L / s`; `W`, and the points on an edge.
    #[inline(always)]
    fn scaled_weights<V: Num<Scalar = T>>(
        &self,
        offsets: &[[D2<V>; 3]],
        ratio: V,
        weights: &mut [D2<V>],
    ) -> Scaled<V> {
        let n = offsets.len();
        let at = |k: usize| {
            let [x, y, r] = offsets[k];
            Offset { x, y, r }
        };
        // The nearest vertex (the first on ties) and its distance.
        let mut rmin = V::splat(largest_finite::<T>());
        let mut nearest = V::zero();
        let mut rn = offsets[0][2];
        for (k, o) in offsets.iter().enumerate() {
            let closer = o[2].v.lt(rmin);
            rmin = V::select(closer, o[2].v, rmin);
            nearest = V::select(closer, index(k), nearest);
            rn = D2::select(closer, o[2], rn);
        }
        // The tangents (divided by `ratio`, as in `far`) into the weights' slots, and the
        // reciprocal of the largest (the first on ties).
        let on_edge_tol = tolerance::on_facet::<T>();
        let ratio2 = ratio * ratio;
        let mut cot_max = D2::one();
        let mut largest_tan = -V::one();
        let mut m_edge = V::zero();
        let mut on_edge = V::Mask::splat(false);
        let mut edge = V::zero();
        for (i, slot) in weights.iter_mut().enumerate() {
            let j = (i + 1) % n;
            let (di, dj) = (at(i), at(j));
            let nearer = dj.r.v.lt(di.r.v);
            let (nx, ny) = (
                D2::select(nearer, dj.x, di.x),
                D2::select(nearer, dj.y, di.y),
            );
            let e = &self.edges[i];
            let a = ny.scale(e[0]) - nx.scale(e[1]); // A / ratio
            let d = di.x * dj.x + di.y * dj.y;
            let rr = di.r * dj.r;
            // tan = A / (r r' + D) where D >= 0, (r r' - D) / A (from A / ratio) otherwise.
            let positive = d.v.ge(V::zero());
            let here = !positive & (a.v * ratio).abs().le(rr.v.scale(on_edge_tol));
            edge = V::select(here & !on_edge, index(i), edge);
            on_edge = on_edge | here;
            let s = D2::select(positive, rr + d, rr - d);
            let num = D2::select(positive, a, s);
            let den = D2::select(positive, s, times(a, ratio2));
            let (tan, cot) = (num / den, den / num);
            *slot = tan;
            let larger = tan.v.abs().gt(largest_tan);
            largest_tan = V::select(larger, tan.v.abs(), largest_tan);
            cot_max = D2::select(larger, cot, cot_max);
            m_edge = V::select(larger, index(i), m_edge);
        }
        // The scaled weights: (tan_{k-1} + tan_k) cot_max r_min / r_k, with tan_m cot_max = 1
        // and r_min / r_min = 1 exactly. The tangents are read before their slots are
        // overwritten (slot k - 1 is kept in `previous`).
        let scaled =
            |k: usize, tan: D2<V>| D2::select(m_edge.eq(index(k)), D2::one(), tan * cot_max);
        let last = scaled(n - 1, weights[n - 1]);
        let mut previous = last;
        for (k, w) in weights.iter_mut().enumerate() {
            let t = if k + 1 < n { scaled(k, *w) } else { last };
            let sum = previous + t;
            *w = D2::select(nearest.eq(index(k)), sum, sum * (rn / at(k).r));
            previous = t;
        }
        let weights = &*weights;
        // W, from the plain sum or the moment of linear precision (whichever cancels less).
        let (mut plain, mut plain_abs) = (D2::zero(), V::zero());
        for w in weights {
            plain = plain + *w;
            plain_abs = plain_abs + w.v.abs();
        }
        let c0 = self.centred[0];
        let ex = at(0).x + D2::new(V::splat(c0[0]) * ratio, [V::zero(); 2]);
        let ey = at(0).y + D2::new(V::splat(c0[1]) * ratio, [V::zero(); 2]);
        let distance = (ex * ex + ey * ey).sqrt();
        let (ux, uy) = (ex / distance, ey / distance);
        let (mut moment, mut moment_abs) = (D2::zero(), V::zero());
        for (w, c) in weights.iter().zip(&self.centred) {
            let t = *w * (ux.scale(c[0]) + uy.scale(c[1]));
            moment = moment + t;
            moment_abs = moment_abs + t.v.abs();
        }
        let valid = distance.v.gt(V::zero()) & distance.v.is_finite();
        let better = (moment_abs * plain.v.abs()).lt(plain_abs * moment.v.abs());
        let total = D2::select(valid & better, times(moment, ratio) / distance, plain);
        Scaled {
            total,
            on_edge,
            edge,
        }
    }
}

/// The gradients of [`MeanValue2d::gradients`] for [`LANES`] points at once: the values from
/// the value kernel ([`BlockKernel::evaluate_block`], so the rows equal `evaluate`'s), the
/// scaled weights through [`MeanValue2d::scaled_weights`] lane by lane as one point, and the
/// quotient rule of the one-point path; lanes the value kernel hands back, within
/// [`pull_distance`] of a vertex, on an edge or out of range are handed back.
impl<T: Real> GradientKernel<T, 2> for MeanValue2d<T> {
    /// AVX-512 where the CPU has it, unlike its value kernel: 4 to 12% faster on the README's
    /// 128-gon (see [`crate::kernel::arch`]).
    const AVX512: bool = true;

    fn gradient_scratch_len(&self) -> usize {
        4 * self.vertices.len()
    }

    fn value_scratch_len(&self) -> usize {
        self.block_scratch_len()
    }

    #[inline(always)]
    fn gradient_block(
        &self,
        x: &[Point<T, 2>; LANES],
        mut rows: [&mut [T]; LANES],
        grads: [&mut [T]; LANES],
        scratch: &mut [D2<Lanes<T>>],
        values: &mut [Lanes<T>],
    ) -> u32 {
        let n = self.vertices.len();
        let mut redo = self.evaluate_block(x, rows.each_mut().map(|r| &mut **r), values);
        redo |= kernel::short_gradient_rows(&grads, 2 * n);
        if redo == ALL_LANES || scratch.len() != 4 * n {
            return ALL_LANES;
        }
        let (offsets, rest) = scratch.split_at_mut(3 * n);
        let (offsets, _) = offsets.as_chunks_mut::<3>();
        let weights = &mut rest[..n];
        let px = Lanes(x.map(|p| p[0]));
        let py = Lanes(x.map(|p| p[1]));
        // The largest coordinate difference (the scale `s`) and the smallest (against the
        // one-point path's pull distance).
        let mut largest = Lanes::zero();
        let mut smallest = Lanes::splat(largest_finite::<T>());
        for v in &self.vertices {
            let (dx, dy) = (px - Lanes::splat(v[0]), py - Lanes::splat(v[1]));
            let m = dx.abs().max(dy.abs());
            largest = largest.max(m);
            smallest = smallest.min(m.scale(self.inv_scale));
        }
        let mut inv_s = Lanes::one();
        for i in 0..LANES {
            let l = largest.0[i];
            if l.is_finite() && l > T::zero() {
                inv_s.0[i] = T::one() / power_of_two_near(l);
            } else {
                redo |= 1 << i;
            }
        }
        redo |= smallest.lt(Lanes::splat(pull_distance::<T>())).bits();
        let ratio = inv_s / Lanes::splat(self.inv_scale);
        for (k, (o, v)) in offsets.iter_mut().zip(&self.vertices).enumerate() {
            kernel::prefetch_rows(&grads, k, 2);
            let d = [px - Lanes::splat(v[0]), py - Lanes::splat(v[1])];
            *o = self.offset_duals(d, inv_s);
        }
        let scaled = self.scaled_weights(offsets, ratio, weights);
        let total = scaled.total;
        let usable = !LaneMask::from_bits(redo)
            & !scaled.on_edge
            & !total.v.eq(Lanes::zero())
            & total.v.is_finite();
        redo | kernel::write_gradients_only(grads, weights, total, usable)
    }
}
