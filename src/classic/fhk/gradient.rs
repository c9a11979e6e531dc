//! Gradients of the Floater–Hormann–Kós coordinates: the value path's formulas
//! ([`doubled_area`], [`distance_power`], [`spread_area`], [`numerator`]) with dual numbers
//! ([`Dual`]), normalized in a form that stays accurate next to the boundary.
//!
//! Next to edge `m` (where `A2_m`, the doubled area of `(X, P_m, P_{m+1})`, vanishes) the
//! weights of its two vertices grow like `1 / A2_m`, next to a vertex like
//! `1 / (A2_{m-1} A2_m)`, and the quotient rule `grad lambda = (grad w - lambda grad W) / W`
//! would lose that factor of the digits (it subtracts numbers of the size of `grad w / W`). So
//! every weight `N_k / (A2_{k-1} A2_k)` is multiplied by `A2_m A2_m'` (the smallest `|A2_m|`
//! and the smaller of its two neighbours), with the areas that the two products share
//! cancelled rather than divided: the scaled weights and their gradients are then of the size
//! of the coordinates and their gradients. Every area is the cross product from the nearer end
//! of its edge (and `B2_k` from the nearer of `P_{k-1}`, `P_{k+1}`), whose difference
//! `X - P_j` keeps its digits next to `P_j`. Next to a vertex one coordinate is near 1 with a
//! weight whose gradient can still be large: the others come from the quotient rule and it
//! from `sum_i grad lambda_i = 0` ([`quotient_gradients`]). Far away, `W` is taken from the
//! moment of linear precision where the plain sum cancels more, and the differences are
//! divided by a power of two at the largest of them (the weights are homogeneous, so this is a
//! common factor) so that nothing overflows.
//!
//! Closer to a vertex than [`crate::tolerance::gradient_pull`] the gradient is that of the
//! point in the same direction at that distance. On an edge or at a vertex:
//! [`EvalError::OnBoundary`].

use super::FloaterHormannKos;
use super::{
    distance_power, doubled_area, numerator, power_of_two_below, robust_weights, spread_area,
    Robust,
};
use crate::classic::{gradient_differences, quotient_gradients};
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::located::Location;
use crate::num::Num;
use crate::power::Power;
use crate::{cast, Point, Real};

type D2<T> = Dual<T, 2>;

impl<T: Real> FloaterHormannKos<T> {
    /// The coordinates at `x` (as `evaluate`) and their gradients (see the module).
    pub(super) fn gradients(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertices.len();
        check_gradient_query(x, out, gradients, n)?;
        match self.evaluate_located(x, workspace, out)? {
            // Within the range where distances underflow the values are the vertex's: the
            // gradient is still defined.
            Location::Vertex(v) if self.vertices[v] != *x => {}
            location => {
                if let Some(error) = location.boundary_error(|v| v) {
                    return Err(error);
                }
            }
        }
        let (xs, ys) = (x[0] * self.inv_scale, x[1] * self.inv_scale);
        let (cx, cy) = (xs - self.centre.0, ys - self.centre.1);
        if cx.hypot(cy) > cast::<T>(2.0) * self.diagonal {
            return self.far_gradients((xs, ys), workspace, gradients);
        }
        let diff = gradient_differences(&self.vertices, self.inv_scale, x);
        // In units of the scaled polygon, divided further by a power of two at the largest
        // difference when that is above 1 (far away).
        let size = |d: &Point<T, 2>| d[0].abs().max(d[1].abs()) * self.inv_scale;
        let mut largest = T::zero();
        for k in 0..n {
            largest = largest.max(size(&diff(k)));
        }
        if !largest.is_finite() {
            return Err(EvalError::OutOfRange);
        }
        let unit = if largest > T::one() {
            self.inv_scale / power_of_two_below(largest)
        } else {
            self.inv_scale
        };
        let scratch = workspace.duals(6 * n);
        let (d, rest) = scratch.split_at_mut(2 * n);
        let (d, _) = d.as_chunks_mut::<2>();
        let (r, rest) = rest.split_at_mut(n);
        let (c, rest) = rest.split_at_mut(n);
        let (areas, weights) = rest.split_at_mut(n);
        for k in 0..n {
            let e = diff(k);
            let dx = D2::new(e[0] * unit, [unit, T::zero()]);
            let dy = D2::new(e[1] * unit, [T::zero(), unit]);
            d[k] = [dx, dy];
            r[k] = (dx * dx + dy * dy).sqrt();
            c[k] = distance_power(self.power, (dx, dy));
        }
        let g = &self.geometry;
        let nearer = |i: usize, j: usize| if r[j].v < r[i].v { j } else { i };
        // The areas from the nearer end of each edge; the smallest.
        let mut m = 0;
        for k in 0..n {
            let [dx, dy] = d[nearer(k, (k + 1) % n)];
            areas[k] = doubled_area(&g[k], (dx, dy));
            if areas[k].v.abs() < areas[m].v.abs() {
                m = k;
            }
        }
        let (before, after) = ((m + n - 1) % n, (m + 1) % n);
        let m2 = if areas[before].v.abs() < areas[after].v.abs() {
            before
        } else {
            after
        };
        let scale = [m, m2];
        // The numerators, times A2_m A2_m' / (A2_{k-1} A2_k) with the shared areas cancelled.
        for (k, w) in weights.iter_mut().enumerate() {
            let (p, q) = ((k + n - 1) % n, (k + 1) % n);
            let mut value = if self.power == Power::Zero {
                D2::splat(g[k].corner)
            } else {
                let [bx, by] = d[nearer(p, q)];
                let b = spread_area(&g[k], (bx, by));
                numerator([c[p], c[k], c[q]], [areas[p], areas[k]], b)
            };
            let den = [p, k];
            for &i in scale.iter().filter(|i| !den.contains(i)) {
                value = value * areas[i];
            }
            for &i in den.iter().filter(|i| !scale.contains(i)) {
                value = value / areas[i];
            }
            *w = value;
        }
        let weights = &*weights;
        let total = self.gradient_total(weights, d, unit / self.inv_scale)?;
        if quotient_gradients(weights, total, gradients) {
            Ok(())
        } else {
            Err(EvalError::OutOfRange)
        }
    }

    /// The gradients at the scaled point `(xs, ys)` far from the polygon (beyond twice its
    /// diagonal from its centre), where the numerators `N_k` cancel (their terms grow like the
    /// distance squared, they do not): from [`robust_weights`], as the value path takes them
    /// there.
    fn far_gradients(
        &self,
        (xs, ys): (T, T),
        workspace: &mut Workspace<T, 2>,
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertices.len();
        // Derivatives with respect to X / L (L a power of two at the distance, in the scaled
        // polygon's units), which are of the size of the weights (the weights' gradients,
        // about `w / L`, and W's, about `W / L`, would underflow at large L).
        let (cx, cy) = (xs - self.centre.0, ys - self.centre.1);
        let unit = power_of_two_below(cx.hypot(cy));
        let xs = D2::new(xs, [unit, T::zero()]);
        let ys = D2::new(ys, [T::zero(), unit]);
        let (areas, weights) = workspace.duals(2 * n).split_at_mut(n);
        for (a, v) in areas.iter_mut().zip(&self.geometry) {
            *a = doubled_area(v, (xs - D2::splat(v.px), ys - D2::splat(v.py)));
        }
        match robust_weights(self, (xs, ys), areas, weights)? {
            Robust::Weights(total, _) if quotient_gradients(weights, total, gradients) => {
                let inv = self.inv_scale;
                gradients.iter_mut().for_each(|g| *g = *g / unit * inv);
                Ok(())
            }
            Robust::Weights(..) => Err(EvalError::OutOfRange),
            Robust::OnEdge(facet, _) => Err(EvalError::OnBoundary { facet }),
        }
    }

    /// `W` with its gradient from the scaled weights and the differences `d` (as the value
    /// path takes it): the plain sum, or where that cancels more, the moment of linear
    /// precision `sum_k w_k (P_k - C).u / |X - C|` (`C` the bounding box's centre, `u` the unit
    /// vector along `X - C`; `ratio` converts the scaled polygon's units into those of `d`).
    /// [`EvalError::Undefined`] where it is zero (a pole).
    fn gradient_total(
        &self,
        weights: &[D2<T>],
        d: &[[D2<T>; 2]],
        ratio: T,
    ) -> Result<D2<T>, EvalError> {
        let (mut plain, mut plain_abs) = (D2::zero(), T::zero());
        for w in weights {
            plain = plain + *w;
            plain_abs += w.v.abs();
        }
        // X - C = (X - P_0) + (P_0 - C), in the units of `d`.
        let towards = |k: usize| {
            let v = &self.geometry[k];
            [v.px - self.centre.0, v.py - self.centre.1]
        };
        let c0 = towards(0);
        let ex = d[0][0] + D2::splat(c0[0] * ratio);
        let ey = d[0][1] + D2::splat(c0[1] * ratio);
        let distance = (ex * ex + ey * ey).sqrt();
        let mut total = plain;
        if distance.v > T::zero() && distance.v.is_finite() {
            let (ux, uy) = (ex / distance, ey / distance);
            let (mut moment, mut moment_abs) = (D2::zero(), T::zero());
            for (k, w) in weights.iter().enumerate() {
                let c = towards(k);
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
        Ok(total)
    }
}
