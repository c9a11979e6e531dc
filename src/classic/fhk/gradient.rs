//! Gradients of the Floater–Hormann–Kós coordinates: the value path's formulas
//! ([`doubled_area`], [`distance_power`], [`spread_area`], [`numerator`]: Eq. 3's numerators
//! for every `alpha`, where the values of Wachspress and discrete harmonic coordinates take
//! sweeps of their own, equal to them in exact arithmetic) with dual numbers ([`Dual`]),
//! normalized in a form that stays accurate next to the boundary.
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
//! Batches run the same formulas four points at a time ([`FloaterHormannKos::scaled_weights`]
//! and `gradient_total` are generic over [`Num`]; each lane's smallest area and its neighbour
//! are selects), with the values from the value kernel, so they equal one point at a time bit
//! for bit; points far away take the one-point path.
//!
//! Closer to a vertex than [`crate::tolerance::gradient_pull`] the gradient is that of the
//! point in the same direction at that distance. On an edge or at a vertex:
//! [`EvalError::OnBoundary`].

use super::FloaterHormannKos;
use super::{
    distance_power, doubled_area, numerator, power_of_two_below, robust_weights, spread_area,
    Robust,
};
use crate::classic::{
    gradient_differences, normalized_gradients, pull_distance, quotient_gradients,
};
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::kernel::{self, BlockKernel, GradientKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::located::Location;
use crate::num::Num;
use crate::power::Power;
use crate::tolerance::largest_finite;
use crate::{cast, Point, Real};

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

/// The gradient pass's scratch: the differences `X - P_k` (in units `1 / unit`), their
/// lengths, the distance powers `c_k`, the areas `A2_k` and the scaled weights.
struct Parts<'a, V: Num> {
    d: &'a mut [[D2<V>; 2]],
    r: &'a mut [D2<V>],
    c: &'a mut [D2<V>],
    areas: &'a mut [D2<V>],
    weights: &'a mut [D2<V>],
}

/// Splits `scratch` (`6 n` duals) into [`Parts`].
fn parts<V: Num>(scratch: &mut [D2<V>], n: usize) -> Parts<'_, V> {
    let (d, rest) = scratch.split_at_mut(2 * n);
    let (d, _) = d.as_chunks_mut::<2>();
    let (r, rest) = rest.split_at_mut(n);
    let (c, rest) = rest.split_at_mut(n);
    let (areas, weights) = rest.split_at_mut(n);
    Parts {
        d,
        r,
        c,
        areas,
        weights,
    }
}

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
        let mut p = parts(workspace.duals(6 * n), n);
        for k in 0..n {
            let e = diff(k);
            p.d[k] = self.difference_duals([e[0], e[1]], unit);
        }
        self.scaled_weights(&mut p);
        let total = self.gradient_total(p.weights, p.d, unit / self.inv_scale);
        normalized_gradients(p.weights, total, gradients)
    }

    /// `X - P` (`e`) in units `1 / unit`, with its gradient.
    #[inline(always)]
    fn difference_duals<V: Num<Scalar = T>>(&self, e: [V; 2], unit: V) -> [D2<V>; 2] {
        [
            D2::new(e[0] * unit, [unit, V::zero()]),
            D2::new(e[1] * unit, [V::zero(), unit]),
        ]
    }

    /// The scaled weights of the module (with their gradients) into `p.weights`, from the
    /// differences `p.d`, for one point (`V = T`) or four (`V = Lanes<T>`, lane by lane as one
    /// point: the nearer ends, the smallest area and its smaller neighbour are selects).
    #[inline(always)]
    fn scaled_weights<V: Num<Scalar = T>>(&self, p: &mut Parts<'_, V>) {
        let n = self.vertices.len();
        for k in 0..n {
            let [dx, dy] = p.d[k];
            p.r[k] = (dx * dx + dy * dy).sqrt();
            p.c[k] = distance_power(self.power, (dx, dy));
        }
        let (d, r) = (&*p.d, &*p.r);
        let g = &self.geometry;
        // The difference from the nearer of P_i and P_j (P_i on ties).
        let nearer = |i: usize, j: usize| {
            let closer = r[j].v.lt(r[i].v);
            (
                D2::select(closer, d[j][0], d[i][0]),
                D2::select(closer, d[j][1], d[i][1]),
            )
        };
        // The areas from the nearer end of each edge; the smallest (the first on ties).
        let mut m = V::zero();
        let mut smallest = V::splat(largest_finite::<T>());
        let mut a_m = D2::zero();
        for (k, (slot, gk)) in p.areas.iter_mut().zip(g).enumerate() {
            let a = doubled_area(gk, nearer(k, (k + 1) % n));
            *slot = a;
            let below = if k == 0 {
                <V::Mask as crate::num::Mask>::splat(true)
            } else {
                a.v.abs().lt(smallest)
            };
            smallest = V::select(below, a.v.abs(), smallest);
            m = V::select(below, index(k), m);
            a_m = D2::select(below, a, a_m);
        }
        let areas = &*p.areas;
        // Its neighbours, and the smaller of them (the one after on ties). (m - 1 and m + 1
        // are exact: small integers.)
        let last = index::<V>(n - 1);
        let before = V::select(m.eq(V::zero()), last, m - V::one());
        let after = V::select(m.eq(last), V::zero(), m + V::one());
        let (mut a_before, mut a_after) = (D2::zero(), D2::zero());
        for (k, a) in areas.iter().enumerate() {
            a_before = D2::select(before.eq(index(k)), *a, a_before);
            a_after = D2::select(after.eq(index(k)), *a, a_after);
        }
        let first = a_before.v.abs().lt(a_after.v.abs());
        let m2 = V::select(first, before, after);
        let a_m2 = D2::select(first, a_before, a_after);
        // The numerators, times A2_m A2_m' / (A2_{k-1} A2_k) with the shared areas cancelled
        // (the products by A2_m, then A2_m', then the quotients by A2_{k-1}, then A2_k, each
        // where its area is not shared).
        for (k, w) in p.weights.iter_mut().enumerate() {
            let (prev, next) = ((k + n - 1) % n, (k + 1) % n);
            let mut value = if self.power == Power::Zero {
                D2::splat(g[k].corner)
            } else {
                let b = spread_area(&g[k], nearer(prev, next));
                numerator([p.c[prev], p.c[k], p.c[next]], [areas[prev], areas[k]], b)
            };
            let (ip, ik) = (index::<V>(prev), index::<V>(k));
            let in_den = |i: V| i.eq(ip) | i.eq(ik);
            let in_scale = |i: V| i.eq(m) | i.eq(m2);
            value = D2::select(in_den(m), value, value * a_m);
            value = D2::select(in_den(m2), value, value * a_m2);
            value = D2::select(in_scale(ip), value, value / areas[prev]);
            value = D2::select(in_scale(ik), value, value / areas[k]);
            *w = value;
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
    /// Zero at a pole (the callers' error).
    #[inline(always)]
    fn gradient_total<V: Num<Scalar = T>>(
        &self,
        weights: &[D2<V>],
        d: &[[D2<V>; 2]],
        ratio: V,
    ) -> D2<V> {
        let (mut plain, mut plain_abs) = (D2::zero(), V::zero());
        for w in weights {
            plain = plain + *w;
            plain_abs = plain_abs + w.v.abs();
        }
        // X - C = (X - P_0) + (P_0 - C), in the units of `d`.
        let towards = |k: usize| {
            let v = &self.geometry[k];
            [v.px - self.centre.0, v.py - self.centre.1]
        };
        let c0 = towards(0);
        let ex = d[0][0] + D2::new(V::splat(c0[0]) * ratio, [V::zero(); 2]);
        let ey = d[0][1] + D2::new(V::splat(c0[1]) * ratio, [V::zero(); 2]);
        let distance = (ex * ex + ey * ey).sqrt();
        let (ux, uy) = (ex / distance, ey / distance);
        let (mut moment, mut moment_abs) = (D2::zero(), V::zero());
        for (k, w) in weights.iter().enumerate() {
            let c = towards(k);
            let t = *w * (ux.scale(c[0]) + uy.scale(c[1]));
            moment = moment + t;
            moment_abs = moment_abs + t.v.abs();
        }
        let valid = distance.v.gt(V::zero()) & distance.v.is_finite();
        let better = (moment_abs * plain.v.abs()).lt(plain_abs * moment.v.abs());
        D2::select(valid & better, times(moment, ratio) / distance, plain)
    }
}

/// The gradients of [`FloaterHormannKos::gradients`] for [`LANES`] points at once: the values
/// from the value kernel ([`BlockKernel::evaluate_block`], so the rows equal `evaluate`'s),
/// the scaled weights and `W` through the one-point path's generic formulas lane by lane, and
/// its quotient rule; lanes the value kernel hands back, far away (beyond twice the diagonal,
/// [`FloaterHormannKos::far_gradients`]), within [`pull_distance`] of a vertex, at a pole or
/// out of range are handed back.
impl<T: Real> GradientKernel<T, 2> for FloaterHormannKos<T> {
    fn gradient_scratch_len(&self) -> usize {
        6 * self.vertices.len()
    }

    fn value_scratch_len(&self) -> usize {
        BlockKernel::<T, 2, LANES>::block_scratch_len(self)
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
        if redo == ALL_LANES || scratch.len() != 6 * n {
            return ALL_LANES;
        }
        let px = Lanes(x.map(|p| p[0]));
        let py = Lanes(x.map(|p| p[1]));
        // The largest and smallest coordinate difference (in the scaled polygon's units).
        let mut largest = Lanes::zero();
        let mut smallest = Lanes::splat(largest_finite::<T>());
        for v in &self.vertices {
            let (dx, dy) = (px - Lanes::splat(v[0]), py - Lanes::splat(v[1]));
            let m = dx.abs().max(dy.abs()).scale(self.inv_scale);
            largest = largest.max(m);
            smallest = smallest.min(m);
        }
        let mut unit = Lanes::splat(self.inv_scale);
        for (i, p) in x.iter().enumerate() {
            let (xs, ys) = (p[0] * self.inv_scale, p[1] * self.inv_scale);
            let (cx, cy) = (xs - self.centre.0, ys - self.centre.1);
            let l = largest.0[i];
            if cx.hypot(cy) > cast::<T>(2.0) * self.diagonal || !l.is_finite() {
                redo |= 1 << i;
            } else if l > T::one() {
                unit.0[i] = self.inv_scale / power_of_two_below(l);
            }
        }
        redo |= smallest.lt(Lanes::splat(pull_distance::<T>())).bits();
        if redo == ALL_LANES {
            return ALL_LANES;
        }
        let mut p = parts(scratch, n);
        for (k, (d, v)) in p.d.iter_mut().zip(&self.vertices).enumerate() {
            kernel::prefetch_rows(&grads, k, 2);
            *d = self.difference_duals([px - Lanes::splat(v[0]), py - Lanes::splat(v[1])], unit);
        }
        self.scaled_weights(&mut p);
        let total = self.gradient_total(p.weights, p.d, unit / Lanes::splat(self.inv_scale));
        let usable = !LaneMask::from_bits(redo) & !total.v.eq(Lanes::zero()) & total.v.is_finite();
        redo | kernel::write_gradients_only(grads, p.weights, total, usable)
    }
}
