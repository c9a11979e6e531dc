//! The family's generic evaluation for one point: the per-point quantities, the boundary
//! (exact values at vertices and on facets), the weights rescaled by the smallest `d1 d2`, the
//! log-domain fallback for the extreme range, and the unscaled homogeneous weights.

use super::build::Pair;
use super::formulas::{builtin_c, pair_weight};
use super::passes::PointData;
use super::weighting::PairC;
use super::YanSchaefer;
use crate::coordinates::Workspace;
use crate::error::EvalError;
use crate::located::{unit_coordinates, Location};
use crate::tolerance::largest_finite;
use crate::{Point, Real};

/// The point's coordinates as the formulas take them.
#[inline(always)]
fn coords<T: Real, const N: usize>(p: &Point<T, N>) -> [T; N] {
    p.data.0[0]
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// The scalars the one-point path needs: the per-point quantities and a weight per pair.
    pub(super) fn scratch_len(&self) -> usize {
        self.point_data_len() + self.geometry.pairs.len()
    }

    /// Fills the per-point quantities and returns where the point is: at a vertex of an
    /// active facet (hit exactly), on the active facet with the smallest `d` (if that `d` is at
    /// most the on-facet tolerance; the index is into the active facets), or off the boundary.
    fn prepare(&self, x: &Point<T, N>, s: &mut PointData<'_, T, N>, far: T) -> Location {
        let (at_vertex, mut dmin) = self.per_point(coords(x), s, far);
        if at_vertex {
            let zero = |v: usize| s.diffs[v].iter().all(|c| *c == T::zero());
            if let Some(&v) = self.geometry.boundary_vertices.iter().find(|&&v| zero(v)) {
                return Location::Vertex(v);
            }
        }
        if dmin <= self.local_origins * far {
            dmin = self.per_point_local(coords(x), s, far, |v| v);
        }
        if dmin <= self.on_facet * far {
            // The first facet with the smallest d.
            if let Some(f) = s.d.iter().position(|d| *d == dmin) {
                return Location::Facet(f);
            }
        }
        Location::Off
    }

    /// Barycentric coordinates of `x` in an active facet, from the in-plane face distances
    /// (each measured from the face's vertex nearest to `x`, so they keep their digits next to
    /// a vertex).
    fn facet_coordinates(&self, fi: usize, s: &PointData<'_, T, N>, out: &mut [T]) {
        let f = &self.geometry.facets[fi];
        let r2 = |v: usize| s.diffs[v].iter().fold(T::zero(), |a, c| a + *c * *c);
        let mut total = T::zero();
        let mut vals = [T::zero(); N];
        for (i, (val, face)) in vals.iter_mut().zip(&f.faces).enumerate() {
            let reference = f
                .vertices
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, &v)| (v, r2(v)))
                .fold(None, |best: Option<(usize, T)>, (v, r)| match best {
                    Some((_, b)) if b <= r => best,
                    _ => Some((v, r)),
                })
                .map_or(face.reference, |(v, _)| v);
            let d = &s.diffs[reference];
            *val = face.k
                * face
                    .inward
                    .iter()
                    .zip(d)
                    .fold(T::zero(), |a, (x, y)| a + *x * *y);
            total += *val;
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        for (i, &v) in f.vertices.iter().enumerate() {
            out[v] += vals[i] / total;
        }
    }

    /// The pair's `c`: the built-in weight relative to `c_ref`, or the user's function (an
    /// error unless finite and positive).
    fn pair_c(&self, p: &Pair<T, N>, x: &Point<T, N>, centre: T, c_ref: T) -> Result<T, EvalError> {
        match builtin_c(&self.c, centre, c_ref) {
            Some(c) => Ok(c),
            None => self.c.custom(p.source, x).unwrap_or(Ok(T::one())),
        }
    }

    /// Every pair's weight `omega(pair)` into `weights`: the first error, if any.
    fn pair_weights(
        &self,
        weights: &mut [T],
        mut omega: impl FnMut(&Pair<T, N>) -> Result<T, EvalError>,
    ) -> Result<(), EvalError> {
        for (p, w) in self.geometry.pairs.iter().zip(weights.iter_mut()) {
            *w = omega(p)?;
        }
        Ok(())
    }

    /// `out[v] = w_v / W`, in units of the shape's size (the sums were taken in units `far`
    /// times it); whether `W > 0` and everything is finite.
    fn normalize(out: &mut [T], total: T, far: T) -> bool {
        if total <= T::zero() || !total.is_finite() {
            return false;
        }
        let inv = T::one() / total;
        let mut ok = true;
        for o in out.iter_mut() {
            *o *= inv;
            if far != T::one() {
                *o /= far;
            }
            ok &= o.is_finite();
        }
        ok
    }

    /// Writes the boundary coordinates for `location` (from [`Self::prepare`]) into `out`;
    /// whether the point is on the boundary.
    fn boundary(&self, location: Location, s: &PointData<'_, T, N>, out: &mut [T]) -> bool {
        match location {
            Location::Vertex(v) => unit_coordinates(out, v),
            Location::Facet(f) => self.facet_coordinates(f, s, out),
            Location::Off => return false,
        }
        true
    }

    /// The generic evaluation, with weights rescaled by the smallest `d1 d2` and a log-domain
    /// fallback.
    pub(super) fn evaluate_rescaled(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let (_, scalars) = workspace.buffers(0, self.scratch_len());
        let far = self.far_factor(x)?;
        let (mut s, weights) = self.point_data(scalars);
        let location = self.prepare(x, &mut s, far);
        if self.boundary(location, &s, out) {
            return Ok(());
        }
        let (c_ref, qmin) = self.rescaling(&s);
        self.pair_weights(weights, |p| {
            let c = self.pair_c(p, x, s.centre[p.ridge], c_ref)?;
            Ok(pair_weight(
                c,
                self.fall_off,
                qmin,
                s.d[p.facets[0]],
                s.d[p.facets[1]],
            ))
        })?;
        let total = self.sweep(&s, &mut &*weights, out);
        if Self::normalize(out, total, far) {
            return Ok(());
        }
        // Extreme range: recompute the weights in the log domain.
        self.pair_weights(weights, |p| {
            let c = self.pair_c(p, x, s.centre[p.ridge], c_ref)?;
            Ok(c.ln() - self.beta * (s.d[p.facets[0]].ln() + s.d[p.facets[1]].ln()))
        })?;
        let lmax = weights
            .iter()
            .fold(-largest_finite::<T>(), |m, l| m.max(*l));
        weights.iter_mut().for_each(|l| *l = (*l - lmax).exp());
        let total = self.sweep(&s, &mut &*weights, out);
        if Self::normalize(out, total, far) {
            Ok(())
        } else {
            Err(EvalError::OutOfRange)
        }
    }

    /// The unscaled homogeneous weights, by the generic path (see the trait method).
    pub(super) fn raw_weights(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        let (_, scalars) = workspace.buffers(0, self.scratch_len());
        let (mut s, weights) = self.point_data(scalars);
        let location = match self.prepare(x, &mut s, T::one()) {
            Location::Facet(f) => Location::Facet(self.geometry.facets[f].source),
            other => other,
        };
        if let Some(error) = location.boundary_error(|v| self.facet_of_vertex(v)) {
            return Err(error);
        }
        // Undo the scaling by L: d ~ L^(N-1), V ~ L^N, c ~ L^alpha.
        let d_unit = self.scale.powi(N as i32 - 1);
        let c_ref = match self.c {
            PairC::Distance(_) => T::one() / self.scale,
            _ => T::one(),
        };
        self.pair_weights(weights, |p| {
            let c = self.pair_c(p, x, s.centre[p.ridge], c_ref)?;
            let q = s.d[p.facets[0]] * d_unit * s.d[p.facets[1]] * d_unit;
            Ok(c / q.powf(self.beta))
        })?;
        self.sweep(&s, &mut &*weights, out);
        let v_unit = self.scale.powi(N as i32);
        let mut total = T::zero();
        for o in out.iter_mut() {
            *o *= v_unit;
            total += *o;
        }
        Ok(total)
    }

    /// A facet of the shape that contains vertex `v` (the first one).
    pub(super) fn facet_of_vertex(&self, v: usize) -> usize {
        self.shape
            .facets()
            .iter()
            .position(|f| f.contains(&v))
            .unwrap_or(0)
    }
}
