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
//! Closer to a vertex than [`tolerance::gradient_pull`] (where squares of the distances
//! underflow) the gradient is that of the point in the same direction at that distance. On an
//! edge or at a vertex: [`EvalError::OnBoundary`] with the edge.

use super::{power_of_two_near, MeanValue2d};
use crate::classic::{gradient_differences, quotient_gradients, Offset};
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::num::Num;
use crate::tolerance::{self, largest_finite};
use crate::{Point, Real};

type D2<T> = Dual<T, 2>;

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
        let mut rmin = (0, largest_finite::<T>());
        for (k, o) in offsets.iter_mut().enumerate() {
            let d = diff(k);
            let dx = D2::new(d[0] * inv_s, [inv_s, T::zero()]);
            let dy = D2::new(d[1] * inv_s, [T::zero(), inv_s]);
            let r = (dx * dx + dy * dy).sqrt();
            if r.v < rmin.1 {
                rmin = (k, r.v);
            }
            *o = [dx, dy, r];
        }
        let at = |k: usize| {
            let [x, y, r] = offsets[k];
            Offset { x, y, r }
        };
        // The tangents (divided by `ratio`, as in `far`) into the weights' slots, and the
        // reciprocal of the largest.
        let on_edge = tolerance::on_facet::<T>();
        let ratio2 = ratio * ratio;
        let mut cot_max = D2::one();
        let mut largest_tan = -T::one();
        let mut m_edge = 0;
        for (i, slot) in weights.iter_mut().enumerate() {
            let j = (i + 1) % n;
            let (di, dj) = (at(i), at(j));
            let near = if dj.r.v < di.r.v { dj } else { di };
            let e = &self.edges[i];
            let a = near.y.scale(e[0]) - near.x.scale(e[1]); // A / ratio
            let d = di.x * dj.x + di.y * dj.y;
            let rr = di.r * dj.r;
            let (tan, cot) = if d.v >= T::zero() {
                let s = rr + d;
                (a / s, s / a)
            } else {
                if (a.v * ratio).abs() <= on_edge * rr.v {
                    return Err(EvalError::OnBoundary { facet: i });
                }
                let s = rr - d;
                (s / a.scale(ratio2), a.scale(ratio2) / s)
            };
            *slot = tan;
            if tan.v.abs() > largest_tan {
                (largest_tan, cot_max, m_edge) = (tan.v.abs(), cot, i);
            }
        }
        // The scaled weights: (tan_{k-1} + tan_k) cot_max r_min / r_k, with tan_m cot_max = 1
        // and r_min / r_min = 1 exactly. The tangents are read before their slots are
        // overwritten (slot k - 1 is kept in `previous`).
        let scaled = |k: usize, tan: D2<T>| {
            if k == m_edge {
                D2::one()
            } else {
                tan * cot_max
            }
        };
        let rn = at(rmin.0).r;
        let last = scaled(n - 1, weights[n - 1]);
        let mut previous = last;
        for (k, w) in weights.iter_mut().enumerate() {
            let t = if k + 1 < n { scaled(k, *w) } else { last };
            let sum = previous + t;
            *w = if k == rmin.0 {
                sum
            } else {
                sum * (rn / at(k).r)
            };
            previous = t;
        }
        let weights = &*weights;
        // W, from the plain sum or the moment of linear precision (whichever cancels less).
        let (mut plain, mut plain_abs) = (D2::zero(), T::zero());
        for w in weights {
            plain = plain + *w;
            plain_abs += w.v.abs();
        }
        let c0 = self.centred[0] * ratio;
        let ex = at(0).x + D2::splat(c0[0]);
        let ey = at(0).y + D2::splat(c0[1]);
        let distance = (ex * ex + ey * ey).sqrt();
        let mut total = plain;
        if distance.v > T::zero() && distance.v.is_finite() {
            let (ux, uy) = (ex / distance, ey / distance);
            let (mut moment, mut moment_abs) = (D2::zero(), T::zero());
            for (w, c) in weights.iter().zip(&self.centred) {
                let t = *w * (ux.scale(c[0]) + uy.scale(c[1]));
                moment = moment + t;
                moment_abs += t.v.abs();
            }
            if moment_abs * plain.v.abs() < plain_abs * moment.v.abs() {
                total = moment.scale(ratio) / distance;
            }
        }
        if total.v == T::zero() || !total.v.is_finite() {
            return Err(EvalError::Undefined);
        }
        if quotient_gradients(weights, total, gradients) {
            Ok(())
        } else {
            Err(EvalError::OutOfRange)
        }
    }
}
