//! Gradients of the family's coordinates (the generic path, any `N`).
//!
//! The per-point quantities (`d`, `h`, the ridge distances, `V^j`) come with their gradients
//! from the same formulas evaluated with dual numbers ([`Dual`]). The normalization is
//! differentiated in a form that stays accurate arbitrarily close to the boundary: with
//! `lambda = sum_p omega_p V_p / sum_p omega_p Vol_p`, every weight is multiplied by the common
//! factor `exp(-m . (x - x0))` (which the normalization removes), with `m` the
//! `omega Vol`-weighted mean of the weights' log-gradients
//! `g_p = grad log omega_p = grad log c_p - beta (grad d_1 / d_1 + grad d_2 / d_2)`. The weights'
//! gradients become `omega_p (g_p - m)`, which are of the size of the coordinates' gradients even
//! where `g_p` is huge (`1 / h` at distance `h` from a facet), and the quotient rule
//! `grad lambda = (grad w - lambda grad W) / W` then subtracts numbers of that size only. (The
//! error of `g_p - m` multiplies `V_p - lambda Vol_p`, which is small exactly where `g_p` is
//! large.) The values are those of the value path, bit for bit.

use super::build::Pair;
use super::formulas::{builtin_c, centre_reference, pair_weight, smallest_product};
use super::passes::PointData;
use super::weighting::PairC;
use super::YanSchaefer;
use crate::coordinates::Workspace;
use crate::dual::Dual;
use crate::error::EvalError;
use crate::kernel::{self, GradientKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::Num;
use crate::power::Power;
use crate::tolerance::{self, largest_finite};
use crate::{Point, Real};

/// How the pair weights are scaled (the value path's choice, which the gradient pass repeats
/// to give the same values).
#[derive(Clone, Copy)]
pub(super) enum Scaling<V> {
    /// `omega = c (q* / (d1 d2))^beta`, with the smallest product `q*`.
    Rescaled,
    /// `omega = exp(log c - beta (log d1 + log d2) - lmax)` (the extreme range).
    Log(V),
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// The duals the gradient pass needs: the per-point quantities, a weight per pair, the
    /// inverse and log-gradient of `d` per facet and an accumulator per vertex.
    pub(super) fn gradient_data_len(&self) -> usize {
        let g = &self.geometry;
        self.point_data_len() + g.pairs.len() + g.facets.len() + self.shape.vertices().len()
    }

    /// Splits what follows the point data in the gradient scratch ([`Self::point_data`]'s
    /// rest) into the pair weights, the per-facet `(1 / d, grad d / d)` and the vertex
    /// accumulators.
    #[inline(always)]
    pub(super) fn gradient_parts<'a, V>(
        &self,
        rest: &'a mut [V],
    ) -> (&'a mut [V], &'a mut [V], &'a mut [V]) {
        let (weights, rest) = rest.split_at_mut(self.geometry.pairs.len());
        let (log_d, acc) = rest.split_at_mut(self.geometry.facets.len());
        (weights, log_d, acc)
    }

    /// The gradient of `log c` for pair `p` and `c` itself: `c` relative to `c_ref` for the
    /// built-in choices, the user's (with its gradient) otherwise.
    #[inline(always)]
    fn log_c_gradient<V: Num<Scalar = T>>(
        &self,
        p: &Pair<T, N>,
        s: &PointData<'_, Dual<V, N>, N>,
        c_ref: V,
        custom: &mut impl FnMut(usize) -> (V, [V; N]),
    ) -> (V, [V; N]) {
        match &self.c {
            PairC::Unit => (V::one(), [V::zero(); N]),
            PairC::Distance(power) => {
                let r = s.centre[p.ridge];
                let alpha = V::splat(power.value());
                // (At the ridge's centre itself, grad log c is not defined: 0.)
                let scale = V::select(r.v.eq(V::zero()), V::zero(), alpha / r.v);
                let c = builtin_c(&self.c, r.v, c_ref).unwrap_or(V::one());
                (c, std::array::from_fn(|k| scale * r.g[k]))
            }
            PairC::Custom(_) | PairC::CustomWithGradient(_) => {
                let (c, grad) = custom(p.source);
                let inv = V::one() / c;
                (c, std::array::from_fn(|k| grad[k] * inv))
            }
        }
    }

    /// Whether `c = 1`, and the fall-off exponent (the weights' kind, for
    /// [`Self::gradient_weights`]).
    pub(super) fn weight_kind(&self) -> (bool, Power<T>) {
        (matches!(self.c, PairC::Unit), self.fall_off)
    }

    /// The gradient pass for one point (`V = T`) or a block (`V = Lanes<T>`) at `x` (its
    /// coordinates): fills `scratch` and leaves in its accumulator part the centred
    /// `(w_v, grad w_v)` of every vertex; returns the snap mask (points in the value path's
    /// boundary zone) and `(W, grad W)`. `custom(pair)` gives a user's `c` and `grad c` (never
    /// called for the built-in `c`).
    #[inline(always)]
    pub(super) fn gradient_pass<V: Num<Scalar = T>>(
        &self,
        x: [V; N],
        scratch: &mut [Dual<V, N>],
        scaling: Scaling<V>,
        far: T,
        custom: impl FnMut(usize) -> (V, [V; N]),
    ) -> (V::Mask, Dual<V, N>) {
        let (mut s, rest) = self.point_data(scratch);
        let (weights, log_d, acc) = self.gradient_parts(rest);
        let xd: [Dual<V, N>; N] = std::array::from_fn(|c| Dual::variable(x[c], c));
        let (at_vertex, dmin) = self.per_point(xd, &mut s, far);
        let snap = at_vertex | dmin.v.le(V::splat(self.on_facet * far));
        // The weights compiled once for each common weight (c = 1; beta = 1, 2), so the loop
        // over the pairs does not branch on them.
        let unit = matches!(self.c, PairC::Unit);
        let (s, w, l) = (&s, &mut *weights, &mut *log_d);
        match (unit, self.fall_off) {
            (true, Power::One) => {
                self.gradient_weights(s, w, l, scaling, custom, (true, Power::One))
            }
            (true, Power::Two) => {
                self.gradient_weights(s, w, l, scaling, custom, (true, Power::Two))
            }
            (false, Power::One) => {
                self.gradient_weights(s, w, l, scaling, custom, (false, Power::One))
            }
            (false, Power::Two) => {
                self.gradient_weights(s, w, l, scaling, custom, (false, Power::Two))
            }
            (unit, beta) => self.gradient_weights(s, w, l, scaling, custom, (unit, beta)),
        };
        let total = self.sweep(s, &mut &*weights, acc);
        (snap, total)
    }

    /// Every pair's weight (its value as the value path computes it) with the centred
    /// gradient `omega_p (g_p - m)` into `weights`, using `log_d` (one per facet) for the
    /// facets' `(1 / d, grad d / d)`; returns `W`. `(unit_c, fall_off)` are the shape's
    /// ([`Self::weight_kind`]: whether `c = 1`, and `beta`), given by the caller as constants
    /// where it can.
    #[inline(always)]
    pub(super) fn gradient_weights<V: Num<Scalar = T>>(
        &self,
        s: &PointData<'_, Dual<V, N>, N>,
        weights: &mut [Dual<V, N>],
        log_d: &mut [Dual<V, N>],
        scaling: Scaling<V>,
        mut custom: impl FnMut(usize) -> (V, [V; N]),
        (unit_c, fall_off): (bool, Power<T>),
    ) -> V {
        let (c_ref, qmin) = self.rescaling_of_values(s);
        // grad log d once per facet (not once per pair it is in).
        for (l, d) in log_d.iter_mut().zip(s.d.iter()) {
            let inv = V::one() / d.v;
            *l = Dual::new(inv, std::array::from_fn(|k| d.g[k] * inv));
        }
        // The weights and their log-gradients; W and the omega Vol-weighted sum of the
        // log-gradients, pair by pair as the sweep adds W.
        let beta = V::splat(self.beta);
        let mut total = V::zero();
        let mut mean = [V::zero(); N];
        for (p, w) in self.geometry.pairs.iter().zip(weights.iter_mut()) {
            let (d1, d2) = (s.d[p.facets[0]], s.d[p.facets[1]]);
            let (l1, l2) = (&log_d[p.facets[0]].g, &log_d[p.facets[1]].g);
            let (c, log_c) = if unit_c {
                (V::one(), [V::zero(); N])
            } else {
                self.log_c_gradient(p, s, c_ref, &mut custom)
            };
            let omega = match scaling {
                Scaling::Rescaled => pair_weight(c, fall_off, qmin, d1.v, d2.v),
                Scaling::Log(lmax) => {
                    let l = c.ln() - beta * (d1.v.ln() + d2.v.ln());
                    (l - lmax).exp()
                }
            };
            let g: [V; N] = std::array::from_fn(|k| log_c[k] - beta * (l1[k] + l2[k]));
            let term = omega.scale(p.volume_weight);
            total = total + term;
            for (m, gk) in mean.iter_mut().zip(g) {
                *m = *m + term * gk;
            }
            *w = Dual::new(omega, g);
        }
        // Centre the log-gradients: the weights' gradients become omega (g - m).
        let inv = V::one() / total;
        let mean: [V; N] = std::array::from_fn(|k| mean[k] * inv);
        for w in weights.iter_mut() {
            w.g = std::array::from_fn(|k| w.v * (w.g[k] - mean[k]));
        }
        total
    }

    /// [`Self::rescaling`] from the values of the per-point quantities (the weights' rescaling
    /// needs no derivatives: the normalization cancels it).
    #[inline(always)]
    fn rescaling_of_values<V: Num<Scalar = T>>(&self, s: &PointData<'_, Dual<V, N>, N>) -> (V, V) {
        let pairs = &self.geometry.pairs;
        let largest = largest_finite::<T>();
        let c_ref = centre_reference(&self.c, pairs, |r| s.centre[r].v, largest);
        let qmin = smallest_product(pairs, |f| s.d[f].v, largest);
        (c_ref, qmin)
    }

    /// The points whose gradients take the boundary's form with nearest-vertex origins
    /// ([`Self::gradients_near_point`]): some `d` within [`tolerance::local_origins`] (where
    /// the values take them too), [`Self::needs_near_form`], or a vertex within
    /// [`tolerance::gradient_near_vertex`] (measured from a fixed vertex of each facet, `d` and
    /// its gradient there lose about `beta eps / r` at distance `r` from a vertex). The
    /// points only near a facet's inside keep the centred form, accurate there at any
    /// distance. The one-point path and the block kernels decide with this, alike.
    #[inline(always)]
    pub(super) fn takes_near_form<V: Num<Scalar = T>>(
        &self,
        s: &PointData<'_, Dual<V, N>, N>,
        far: T,
    ) -> V::Mask {
        let largest = V::splat(largest_finite::<T>());
        let mut dmin = largest;
        for d in s.d.iter() {
            dmin = dmin.min(d.v);
        }
        let mut rmin = largest;
        for diff in s.diffs.iter() {
            let mut r2 = diff[0].v * diff[0].v;
            for c in diff.iter().skip(1) {
                r2 = r2 + c.v * c.v;
            }
            rmin = rmin.min(r2);
        }
        let near = tolerance::gradient_near_vertex(self.beta) * far;
        dmin.le(V::splat(self.local_origins * far))
            | self.needs_near_form(s, far)
            | rmin.le(V::splat(near * near))
    }

    /// The points that need the boundary's form of the gradients: at least
    /// [`tolerance::GRADIENT_NEAR_FACETS`] facets with `d` below [`tolerance::gradient_near`].
    #[inline(always)]
    pub(super) fn needs_near_form<V: Num<Scalar = T>>(
        &self,
        s: &PointData<'_, Dual<V, N>, N>,
        far: T,
    ) -> V::Mask {
        let near = V::splat(tolerance::gradient_near::<T>() * far);
        let count = s.d.iter().fold(V::zero(), |c, d| {
            c + V::select(d.v.le(near), V::one(), V::zero())
        });
        let at_least = nalgebra::convert::<f64, T>(tolerance::GRADIENT_NEAR_FACETS as f64);
        count.ge(V::splat(at_least))
    }

    /// The largest log-weight `log c - beta (log d1 + log d2)` over the pairs (the log-domain
    /// fallback's reference), from the values in `s`.
    fn largest_log_weight(&self, s: &PointData<'_, Dual<T, N>, N>, x: &Point<T, N>) -> T {
        let (c_ref, _) = self.rescaling_of_values(s);
        let mut lmax = -largest_finite::<T>();
        for p in &self.geometry.pairs {
            let c = match builtin_c(&self.c, s.centre[p.ridge].v, c_ref) {
                Some(c) => c,
                None => self
                    .c
                    .custom(p.source, x)
                    .and_then(Result::ok)
                    .unwrap_or(T::one()),
            };
            let l = c.ln() - self.beta * (s.d[p.facets[0]].v.ln() + s.d[p.facets[1]].v.ln());
            lmax = lmax.max(l);
        }
        lmax
    }

    /// The coordinates and their gradients at `x` by the generic path.
    pub(super) fn gradients_generic(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        if matches!(self.c, PairC::Custom(_)) {
            return Err(EvalError::MissingWeightGradient);
        }
        let far = self.far_factor(x)?;
        let scratch = workspace.duals(self.gradient_data_len());
        // The per-point quantities first: the points that take the boundary's form need
        // nothing more of this pass.
        let (mut s, rest) = self.point_data(scratch);
        let xd: [Dual<T, N>; N] = std::array::from_fn(|c| Dual::variable(x[c], c));
        let (at_vertex, dmin) = self.per_point(xd, &mut s, far);
        if at_vertex || dmin.v <= self.on_facet * far || self.takes_near_form(&s, far) {
            return self.gradients_near_point(x, workspace, out, gradients);
        }
        let (weights, log_d, acc) = self.gradient_parts(rest);
        let mut error = None;
        let custom = |pair: usize| self.custom_gradient(pair, x, &mut error);
        let kind = self.weight_kind();
        self.gradient_weights(&s, weights, log_d, Scaling::Rescaled, custom, kind);
        if let Some(e) = error {
            return Err(e);
        }
        let total = self.sweep(&s, &mut &*weights, acc);
        let values_ok = normalize_values(acc, total, out, far);
        if values_ok && normalize_gradients(acc, total, gradients, far) {
            return Ok(());
        }
        // Extreme range: the weights in the log domain (the values too, if the rescaled ones
        // were out of range, as the value path does).
        let lmax = self.largest_log_weight(&s, x);
        let custom = |pair: usize| self.custom_gradient(pair, x, &mut None);
        let (_, total) = self.gradient_pass(x.data.0[0], scratch, Scaling::Log(lmax), far, custom);
        let (_, rest) = self.point_data(scratch);
        let (_, _, acc) = self.gradient_parts(rest);
        if !values_ok && !normalize_values(acc, total, out, far) {
            return Err(EvalError::OutOfRange);
        }
        if normalize_gradients(acc, total, gradients, far) {
            Ok(())
        } else {
            Err(EvalError::OutOfRange)
        }
    }

    /// The gradients next to the boundary ([`Self::gradients_near`]) with the per-point
    /// quantities measured from the nearest vertices, and the values from the value path.
    fn gradients_near_point(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        self.evaluate_rescaled(x, workspace, out)?;
        // (Within 1e-100 of a vertex, the gradient is that of the same direction at 1e-100:
        // they differ by about 1e-100, and nothing underflows.)
        let at = self.pulled_out(x);
        let scratch = workspace.duals(self.gradient_data_len());
        let (mut s, rest) = self.point_data(scratch);
        let (weights, log_d, acc) = self.gradient_parts(rest);
        let xd: [Dual<T, N>; N] = std::array::from_fn(|c| Dual::variable(at[c], c));
        self.per_point_local(xd, &mut s, T::one(), |d| d.v);
        if let Some(facet) = self.on_boundary_local(&s) {
            return Err(EvalError::OnBoundary { facet });
        }
        let mut error = None;
        let custom = |pair: usize| self.custom_gradient(pair, &at, &mut error);
        let kind = self.weight_kind();
        let mut total = self.gradient_weights(&s, weights, log_d, Scaling::Rescaled, custom, kind);
        if let Some(e) = error {
            return Err(e);
        }
        if !(total > T::zero() && total.is_finite()) {
            let lmax = self.largest_log_weight(&s, &at);
            let custom = |pair: usize| self.custom_gradient(pair, &at, &mut None);
            total = self.gradient_weights(&s, weights, log_d, Scaling::Log(lmax), custom, kind);
        }
        let near = tolerance::gradient_near_vertex(self.beta);
        if self.gradients_near(&s, weights, total, near, gradients) {
            return Ok(());
        }
        // No face common to the near facets (a point between two parts of the shape that
        // share none): the centred form (accurate to about eps / d of the second nearest).
        let total = self.sweep(&s, &mut &*weights, acc);
        if normalize_gradients(acc, total, gradients, T::one()) {
            Ok(())
        } else {
            Err(EvalError::OutOfRange)
        }
    }

    /// `x`, or if it is closer than [`tolerance::gradient_pull`] (in units of the shape's size)
    /// to a vertex of an active facet but not at it, the point in the same direction from that
    /// vertex at that distance.
    fn pulled_out(&self, x: &Point<T, N>) -> Point<T, N> {
        let vertices = self.shape.vertices();
        let distance = |v: usize| {
            ((x - vertices[v]) * self.inv_scale)
                .iter()
                .fold(T::zero(), |m, c| m.max(c.abs()))
        };
        let nearest = self
            .geometry
            .boundary_vertices
            .iter()
            .map(|&v| (v, distance(v)))
            .fold(None, |best: Option<(usize, T)>, (v, m)| match best {
                Some((_, b)) if b <= m => best,
                _ => Some((v, m)),
            });
        let pull = tolerance::gradient_pull::<T>();
        match nearest {
            Some((v, m)) if m > T::zero() && m < pull => {
                vertices[v] + (x - vertices[v]) * (pull / m)
            }
            _ => *x,
        }
    }

    /// A user's `c` and its gradient for the shape's pair `pair` at `x`; records the first
    /// invalid one in `error`.
    fn custom_gradient(
        &self,
        pair: usize,
        x: &Point<T, N>,
        error: &mut Option<EvalError>,
    ) -> (T, [T; N]) {
        if let PairC::CustomWithGradient(f) = &self.c {
            let (c, g) = f(pair, x);
            if c.is_finite() && c > T::zero() && g.iter().all(|g| g.is_finite()) {
                return (c, g.data.0[0]);
            }
            error.get_or_insert(EvalError::InvalidWeight { pair });
        }
        (T::one(), [T::zero(); N])
    }
}

/// `out[v] = w_v / W` as the value path normalizes (the sums taken in units `far` times the
/// shape's size); whether `W` and every value are finite (and `W > 0`).
pub(super) fn normalize_values<T: Real, const N: usize>(
    acc: &[Dual<T, N>],
    total: Dual<T, N>,
    out: &mut [T],
    far: T,
) -> bool {
    if total.v <= T::zero() || !total.v.is_finite() {
        return false;
    }
    let inv = T::one() / total.v;
    let mut ok = true;
    for (o, a) in out.iter_mut().zip(acc) {
        *o = a.v * inv;
        if far != T::one() {
            *o /= far;
        }
        ok &= o.is_finite();
    }
    ok
}

/// `grad lambda_v = (grad w_v - lambda_v grad W) / W` (with `lambda_v = w_v / W`, in units
/// `far` times the shape's size) into rows of `gradients`, the largest coordinate's as minus
/// the sum of the others ([`crate::dual::quotient_rule`]); whether every one is finite.
pub(super) fn normalize_gradients<T: Real, const N: usize>(
    acc: &[Dual<T, N>],
    total: Dual<T, N>,
    gradients: &mut [T],
    far: T,
) -> bool {
    if !crate::dual::quotient_rule(acc.len(), |v| acc[v], total, gradients) {
        return false;
    }
    if far != T::one() {
        for g in gradients.iter_mut() {
            *g /= far;
        }
    }
    true
}

/// The generic path's gradients for [`LANES`] points at once: [`YanSchaefer::gradient_pass`]
/// with lanes and the normalization of the one-point path; lanes next to the boundary (which
/// take the form of [`super::gradient_near`]), out of range or with a failing custom `c` are
/// handed back.
impl<T: Real, const N: usize> GradientKernel<T, N> for YanSchaefer<T, N> {
    /// AVX2, unlike the value kernel: with AVX-512 the compiler merges the duals' lanes into
    /// 512-bit vectors with permutations between them, and the gradients ran 20 to 30% slower
    /// (see [`crate::kernel::arch`]).
    const AVX512: bool = false;

    fn gradient_scratch_len(&self) -> usize {
        self.gradient_data_len()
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
        let nv = self.shape.vertices().len();
        let mut redo = kernel::unusable_lanes(x, &rows, nv);
        redo |= kernel::short_gradient_rows(&grads, nv * N);
        let custom_without_gradient = matches!(self.c, PairC::Custom(_));
        if redo == ALL_LANES || scratch.len() != self.gradient_data_len() || custom_without_gradient
        {
            return ALL_LANES;
        }
        let coords = std::array::from_fn(|c| Lanes(x.map(|p| p[c])));
        let mut failed = 0u32;
        let custom = |pair: usize| self.custom_gradient_lanes(pair, x, &mut failed);
        let (snap, total) =
            self.gradient_pass(coords, scratch, Scaling::Rescaled, T::one(), custom);
        let (s, rest) = self.point_data(scratch);
        // The lanes the one-point path gives the boundary's form; the others take the centred
        // form there too, exactly as here.
        let near = self.takes_near_form(&s, T::one());
        let redo = redo | failed | self.far_lanes(x) | (snap | near).bits();
        let usable = !LaneMask::from_bits(redo) & total.v.gt(Lanes::zero()) & total.v.is_finite();
        let (_, _, acc) = self.gradient_parts(rest);
        redo | kernel::write_gradient_rows(rows, grads, acc, total, usable)
    }
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// A user's `c` and `grad c` of the shape's pair `pair` at each lane's point; marks the
    /// lanes where they are not finite (or `c` not positive) in `failed`. Kept out of line, as
    /// the value kernel's `custom_c`.
    #[inline(never)]
    fn custom_gradient_lanes(
        &self,
        pair: usize,
        x: &[Point<T, N>; LANES],
        failed: &mut u32,
    ) -> (Lanes<T>, [Lanes<T>; N]) {
        let mut c = Lanes::one();
        let mut g = [Lanes::zero(); N];
        for (i, p) in x.iter().enumerate() {
            let mut error = None;
            let (ci, gi) = self.custom_gradient(pair, p, &mut error);
            if error.is_some() {
                *failed |= 1 << i;
            }
            c.0[i] = ci;
            for k in 0..N {
                g[k].0[i] = gi[k];
            }
        }
        (c, g)
    }
}
