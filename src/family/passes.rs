//! The two passes of the family's generic evaluation, written once over [`Num`] and run by the
//! one-point path ([`super::eval`], `V = T`) and the block kernel ([`super::block`],
//! `V = Lanes<T>`):
//!
//! 1. [`YanSchaefer::per_point`]: the vertex differences, one distance per ridge (to its affine
//!    hull, and to its centre if `c` needs it), a height and `d` per facet;
//! 2. [`YanSchaefer::sweep`]: one sweep over the pairs, accumulating `omega_p V_p^j` and `W`
//!    from the pairs' weights (computed by the caller, with the formulas of
//!    [`super::formulas`]).

use super::build::Pair;
use super::formulas::{
    accumulate_pair, centre_distance, centre_reference, facet_height_and_d,
    facet_height_and_d_from, ridge_distance, smallest_product,
};
use super::YanSchaefer;
use crate::error::EvalError;
use crate::num::{Mask, Num};
use crate::tolerance::{self, largest_finite};
use crate::{Point, Real};

/// The per-point quantities of the generic path, for one point or a block of points.
pub(super) struct PointData<'a, V, const N: usize> {
    /// `(X - P_v) / L` per vertex.
    pub diffs: &'a mut [[V; N]],
    /// Per ridge: the distance to its affine hull and (for `c = r^alpha`) to its centre.
    pub rho: &'a mut [V],
    pub centre: &'a mut [V],
    /// Per active facet: its height and `d`.
    pub heights: &'a mut [V],
    pub d: &'a mut [V],
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// The length of the scratch [`Self::point_data`] splits, in values of `V`.
    pub(super) fn point_data_len(&self) -> usize {
        let g = &self.geometry;
        N * self.shape.vertices().len() + 2 * g.ridges.len() + 2 * g.facets.len()
    }

    /// Splits `scratch` (at least [`Self::point_data_len`] long) into the per-point quantities;
    /// returns the rest.
    pub(super) fn point_data<'a, V>(
        &self,
        scratch: &'a mut [V],
    ) -> (PointData<'a, V, N>, &'a mut [V]) {
        let g = &self.geometry;
        let (nv, nr, nf) = (self.shape.vertices().len(), g.ridges.len(), g.facets.len());
        let (diffs, rest) = scratch.split_at_mut(nv * N);
        let (diffs, _) = diffs.as_chunks_mut::<N>();
        let (rho, rest) = rest.split_at_mut(nr);
        let (centre, rest) = rest.split_at_mut(nr);
        let (heights, rest) = rest.split_at_mut(nf);
        let (d, rest) = rest.split_at_mut(nf);
        let data = PointData {
            diffs,
            rho,
            centre,
            heights,
            d,
        };
        (data, rest)
    }

    /// Fills `s` for the point `x` (its coordinates, one value of `V` each), in units `far`
    /// times the shape's size ([`Self::far_factor`]; 1 but for the farthest points): returns
    /// the mask of points exactly at a vertex (any vertex) and the smallest `d` over the
    /// active facets.
    #[inline(always)]
    pub(super) fn per_point<V: Num<Scalar = T>>(
        &self,
        x: [V; N],
        s: &mut PointData<'_, V, N>,
        far: T,
    ) -> (V::Mask, V) {
        let g = &self.geometry;
        // (`scale`, not a product with a splat: a dual number's gradient is then the seed's
        // unit vector scaled, without the products with the constant's zero gradient.)
        let inv_scale = self.inv_scale * far;
        let mut at_vertex = V::Mask::splat(false);
        for (d, v) in s.diffs.iter_mut().zip(self.shape.vertices()) {
            let mut zero = V::Mask::splat(true);
            for (c, dc) in d.iter_mut().enumerate() {
                *dc = (x[c] - V::splat(v[c])).scale(inv_scale);
                zero = zero & dc.eq(V::zero());
            }
            at_vertex = at_vertex | zero;
        }
        let diffs = &*s.diffs;
        for (r, out) in g.ridges.iter().zip(s.rho.iter_mut()) {
            *out = ridge_distance(r, &diffs[r.origin]);
        }
        if self.c.distance_power().is_some() {
            for ((r, out), rh) in g.ridges.iter().zip(s.centre.iter_mut()).zip(s.rho.iter()) {
                *out = centre_distance(r, &diffs[r.origin], *rh, far);
            }
        }
        let rho = &*s.rho;
        let mut dmin = V::splat(largest_finite::<T>());
        for ((f, h_out), d_out) in g
            .facets
            .iter()
            .zip(s.heights.iter_mut())
            .zip(s.d.iter_mut())
        {
            let (h, d) = facet_height_and_d(f, |v| &diffs[v], |r| rho[r]);
            (*h_out, *d_out) = (h, d);
            dmin = dmin.min(d);
        }
        (at_vertex, dmin)
    }

    /// [`Self::per_point`] with every height and in-plane distance measured from the vertex of
    /// its facet, face or ridge nearest to the point (each is the same linear function from any
    /// of them, but rounded relative to that vertex's distance: from the nearest, it keeps its
    /// digits next to a vertex; see [`crate::tolerance::local_origins`]). For one point, in scalars
    /// (`value` the identity) or duals (`value` the value part); returns the smallest `d`.
    pub(super) fn per_point_local<V: Num<Scalar = T>>(
        &self,
        x: [V; N],
        s: &mut PointData<'_, V, N>,
        far: T,
        value: impl Fn(V) -> T,
    ) -> T {
        let g = &self.geometry;
        let inv_scale = self.inv_scale * far;
        for (d, v) in s.diffs.iter_mut().zip(self.shape.vertices()) {
            for (c, dc) in d.iter_mut().enumerate() {
                *dc = (x[c] - V::splat(v[c])).scale(inv_scale);
            }
        }
        let diffs = &*s.diffs;
        let r2 = |v: usize| {
            diffs[v].iter().fold(T::zero(), |a, c| {
                let c = value(*c);
                a + c * c
            })
        };
        let nearest = |vs: &mut dyn Iterator<Item = usize>| {
            vs.fold(None, |best: Option<(usize, T)>, v| {
                let r = r2(v);
                match best {
                    Some((_, b)) if b <= r => best,
                    _ => Some((v, r)),
                }
            })
            .map(|(v, _)| v)
        };
        for (r, out) in g.ridges.iter().zip(s.rho.iter_mut()) {
            let base = nearest(&mut r.vertices[..N - 1].iter().copied()).unwrap_or(r.origin);
            *out = ridge_distance(r, &diffs[base]);
        }
        if self.c.distance_power().is_some() {
            for ((r, out), rh) in g.ridges.iter().zip(s.centre.iter_mut()).zip(s.rho.iter()) {
                *out = centre_distance(r, &diffs[r.origin], *rh, far);
            }
        }
        let rho = &*s.rho;
        let mut dmin = largest_finite::<T>();
        for ((f, h_out), d_out) in g
            .facets
            .iter()
            .zip(s.heights.iter_mut())
            .zip(s.d.iter_mut())
        {
            let origin = nearest(&mut f.vertices.iter().copied()).unwrap_or(f.vertices[0]);
            let reference = |i: usize| {
                let others = f.vertices.iter().enumerate().filter(|(j, _)| *j != i);
                nearest(&mut others.map(|(_, v)| *v)).unwrap_or(f.faces[i].reference)
            };
            let (h, d) = facet_height_and_d_from(f, origin, reference, |v| &diffs[v], |r| rho[r]);
            (*h_out, *d_out) = (h, d);
            dmin = dmin.min(value(d));
        }
        dmin
    }

    /// The unit (a power of two, times the shape's size) the per-point quantities of `x` are
    /// measured in: 1, or for a point so far away (beyond [`tolerance::reach`] sizes) that
    /// their squares would overflow, about `1 / distance`. Every `V^j` is linear in the vertex
    /// differences and every weight is scale-free, so the coordinates are the sums in that
    /// unit divided by it. [`EvalError::OutOfRange`] if the distance is not finite.
    pub(super) fn far_factor(&self, x: &Point<T, N>) -> Result<T, EvalError> {
        let Some(&v) = self.geometry.boundary_vertices.first() else {
            return Ok(T::one());
        };
        let p = &self.shape.vertices()[v];
        let m = x
            .iter()
            .zip(p.iter())
            .fold(T::zero(), |m, (a, b)| m.max((*a - *b).abs()))
            * self.inv_scale;
        if m <= tolerance::reach::<T>() {
            return Ok(T::one());
        }
        if !m.is_finite() {
            return Err(EvalError::OutOfRange);
        }
        let two = T::one() + T::one();
        let mut far = T::one();
        while m * far > T::one() {
            far /= two;
        }
        Ok(far)
    }

    /// The reference distance `c_ref` of the built-in `c = r^alpha` and the smallest product
    /// `q* = min d1 d2` that the weights are rescaled by.
    #[inline(always)]
    pub(super) fn rescaling<V: Num<Scalar = T>>(&self, s: &PointData<'_, V, N>) -> (V, V) {
        let pairs = &self.geometry.pairs;
        let largest = largest_finite::<T>();
        let c_ref = centre_reference(&self.c, pairs, |r| s.centre[r], largest);
        let qmin = smallest_product(pairs, |f| s.d[f], largest);
        (c_ref, qmin)
    }

    /// Adds `omega_p V_p^j` into `acc` (zeroed here) for every pair, with the pair weights
    /// `omega`; returns `W = sum omega_p Vol(S_p)`.
    #[inline(always)]
    pub(super) fn sweep<V: Num<Scalar = T>>(
        &self,
        s: &PointData<'_, V, N>,
        omega: &mut impl PairWeights<T, N, V>,
        acc: &mut [V],
    ) -> V {
        acc.iter_mut().for_each(|a| *a = V::zero());
        let mut total = V::zero();
        for (pi, p) in self.geometry.pairs.iter().enumerate() {
            let w = omega.weight(pi, p);
            let da = &s.diffs[p.apex[0]];
            total = total + accumulate_pair(p, w, |f| s.heights[f], da, acc);
        }
        total
    }
}

/// The weight `omega_p` of each pair in [`YanSchaefer::sweep`] (an implementation per path and
/// per use: the rescaled weights, the log-domain fallback, the raw weights; its method is
/// `#[inline(always)]`, so it compiles into the kernel with the kernel's instruction set).
pub(super) trait PairWeights<T: Real, const N: usize, V> {
    /// The weight of pair `p` (index `pi` among the active pairs).
    fn weight(&mut self, pi: usize, p: &Pair<T, N>) -> V;
}

/// A slice of precomputed weights, one per active pair.
impl<T: Real, const N: usize, V: Copy> PairWeights<T, N, V> for &[V] {
    #[inline(always)]
    fn weight(&mut self, pi: usize, _: &Pair<T, N>) -> V {
        self[pi]
    }
}
