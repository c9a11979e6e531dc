//! The family's generic evaluation for one point: the per-point quantities, the boundary
//! (exact values at vertices and on facets), the weights rescaled by the smallest `d1 d2`, the
//! log-domain fallback for the extreme range, and the unscaled homogeneous weights.

use super::formulas::{
    accumulate_pair, builtin_c, centre_distance, centre_reference, facet_height_and_d, pair_weight,
    ridge_distance, smallest_product,
};
use super::weighting::PairC;
use super::YanSchaefer;
use crate::coordinates::{BarycentricCoordinates, Workspace};
use crate::error::EvalError;
use crate::located::{unit_coordinates, Location};
use crate::tolerance::largest_finite;
use crate::{Point, Real};

/// Per-point quantities of the generic path: a distance per ridge (to its affine hull and to
/// its centroid), a height and `d` per facet, a log-weight per pair (fallback only).
pub(super) struct Scratch<'a, T> {
    pub rho: &'a mut [T],
    pub centre: &'a mut [T],
    pub heights: &'a mut [T],
    pub d: &'a mut [T],
    pub logs: &'a mut [T],
}

/// The vertex difference as the formulas take it.
#[inline(always)]
fn coords<T: Real, const N: usize>(p: &Point<T, N>) -> &[T; N] {
    &p.data.0[0]
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    pub(super) fn scratch_len(&self) -> usize {
        let g = &self.geometry;
        2 * g.ridges.len() + 2 * g.facets.len() + g.pairs.len()
    }

    /// The per-point scratch of the generic path, split by meaning.
    pub(super) fn split<'a>(&self, scalars: &'a mut [T]) -> Scratch<'a, T> {
        let (nr, nf) = (self.geometry.ridges.len(), self.geometry.facets.len());
        let (rho, rest) = scalars.split_at_mut(nr);
        let (centre, rest) = rest.split_at_mut(nr);
        let (heights, rest) = rest.split_at_mut(nf);
        let (d, logs) = rest.split_at_mut(nf);
        Scratch {
            rho,
            centre,
            heights,
            d,
            logs,
        }
    }

    /// Fills the per-point quantities: differences, ridge distances, facet heights and `d`.
    /// Returns where the point is: at a vertex (hit exactly), on the active facet with the
    /// smallest `d` (if that `d` is at most the on-facet tolerance; the index is into the
    /// active facets), or off the boundary.
    fn prepare(&self, x: &Point<T, N>, diffs: &mut [Point<T, N>], scalars: &mut [T]) -> Location {
        for (d, v) in diffs.iter_mut().zip(self.shape.vertices()) {
            *d = (x - v) * self.inv_scale;
        }
        for &v in &self.geometry.boundary_vertices {
            if diffs[v].iter().all(|c| *c == T::zero()) {
                return Location::Vertex(v);
            }
        }
        let Scratch {
            rho,
            centre,
            heights,
            d: dvals,
            ..
        } = self.split(scalars);
        let diff = |v: usize| coords(&diffs[v]);
        for (r, out) in self.geometry.ridges.iter().zip(rho.iter_mut()) {
            *out = ridge_distance(r, diff(r.origin));
        }
        if self.c.distance_power().is_some() {
            for ((r, out), rh) in self
                .geometry
                .ridges
                .iter()
                .zip(centre.iter_mut())
                .zip(rho.iter())
            {
                *out = centre_distance(r, diff(r.origin), *rh);
            }
        }
        let mut best = (0usize, largest_finite::<T>());
        for (fi, f) in self.geometry.facets.iter().enumerate() {
            let (h, d) = facet_height_and_d(f, diff, |r| rho[r]);
            heights[fi] = h;
            dvals[fi] = d;
            if d < best.1 {
                best = (fi, d);
            }
        }
        if best.1 <= self.on_facet {
            Location::Facet(best.0)
        } else {
            Location::Off
        }
    }

    /// Barycentric coordinates of `x` in an active facet, from the in-plane face distances.
    fn facet_coordinates(&self, fi: usize, diffs: &[Point<T, N>], out: &mut [T]) {
        let f = &self.geometry.facets[fi];
        let mut total = T::zero();
        let mut vals = [T::zero(); N];
        for (val, face) in vals.iter_mut().zip(&f.faces) {
            *val = face.k * face.inward.dot(&diffs[face.reference]);
            total += *val;
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        for (i, &v) in f.vertices.iter().enumerate() {
            out[v] += vals[i] / total;
        }
    }

    /// The pair's `c`: the built-in weight relative to `c_ref`, or the user's function (an
    /// error unless finite and positive).
    fn pair_c(&self, pair: usize, x: &Point<T, N>, centre: T, c_ref: T) -> Result<T, EvalError> {
        if let Some(c) = builtin_c(&self.c, centre, c_ref) {
            return Ok(c);
        }
        let p = &self.geometry.pairs[pair];
        match &self.c {
            PairC::Custom(f) => {
                let c = f(p.source, x);
                if c.is_finite() && c > T::zero() {
                    Ok(c)
                } else {
                    Err(EvalError::InvalidWeight { pair: p.source })
                }
            }
            _ => Ok(T::one()),
        }
    }

    /// Adds `omega_p V_p^j` into `out` (zeroed here) for every pair, with `omega(pair index)`;
    /// returns `W = sum omega_p Vol(S_p)`.
    fn accumulate(
        &self,
        diffs: &[Point<T, N>],
        heights: &[T],
        out: &mut [T],
        mut omega: impl FnMut(usize) -> Result<T, EvalError>,
    ) -> Result<T, EvalError> {
        out.iter_mut().for_each(|o| *o = T::zero());
        let mut total = T::zero();
        for (pi, p) in self.geometry.pairs.iter().enumerate() {
            let w = omega(pi)?;
            let da = coords(&diffs[p.apex[0]]);
            total += accumulate_pair(p, w, |f| heights[f], da, out);
        }
        Ok(total)
    }

    fn normalize(out: &mut [T], total: T) -> bool {
        if total <= T::zero() || !total.is_finite() {
            return false;
        }
        let inv = T::one() / total;
        let mut ok = true;
        for o in out.iter_mut() {
            *o *= inv;
            ok &= o.is_finite();
        }
        ok
    }

    /// Writes the boundary coordinates for `location` (from [`Self::prepare`]) into `out`;
    /// whether the point is on the boundary.
    fn boundary(&self, location: Location, diffs: &[Point<T, N>], out: &mut [T]) -> bool {
        match location {
            Location::Vertex(v) => unit_coordinates(out, v),
            Location::Facet(f) => self.facet_coordinates(f, diffs, out),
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
        let (diffs, scalars) = workspace.buffers(self.vertex_count(), self.scratch_len());
        let location = self.prepare(x, diffs, scalars);
        if self.boundary(location, diffs, out) {
            return Ok(());
        }
        let s = self.split(scalars);
        let pairs = &self.geometry.pairs;
        let largest = largest_finite::<T>();
        let c_ref = centre_reference(&self.c, pairs, |r| s.centre[r], largest);
        let qmin = smallest_product(pairs, |f| s.d[f], largest);
        let total = self.accumulate(diffs, s.heights, out, |pi| {
            let p = &pairs[pi];
            let c = self.pair_c(pi, x, s.centre[p.ridge], c_ref)?;
            Ok(pair_weight(
                c,
                self.fall_off,
                qmin,
                s.d[p.facets[0]],
                s.d[p.facets[1]],
            ))
        })?;
        if Self::normalize(out, total) {
            return Ok(());
        }
        // Extreme range: recompute the weights in the log domain.
        let mut lmax = -largest;
        for (pi, (p, l)) in pairs.iter().zip(s.logs.iter_mut()).enumerate() {
            let c = self.pair_c(pi, x, s.centre[p.ridge], c_ref)?;
            *l = c.ln() - self.beta * (s.d[p.facets[0]].ln() + s.d[p.facets[1]].ln());
            lmax = lmax.max(*l);
        }
        let logs = &*s.logs;
        let total = self.accumulate(diffs, s.heights, out, |pi| Ok((logs[pi] - lmax).exp()))?;
        if Self::normalize(out, total) {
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
        let (diffs, scalars) = workspace.buffers(self.vertex_count(), self.scratch_len());
        let location = match self.prepare(x, diffs, scalars) {
            Location::Facet(f) => Location::Facet(self.geometry.facets[f].source),
            other => other,
        };
        if let Some(error) = location.boundary_error(|v| self.facet_of_vertex(v)) {
            return Err(error);
        }
        let s = self.split(scalars);
        let pairs = &self.geometry.pairs;
        // Undo the scaling by L: d ~ L^(N-1), V ~ L^N, c ~ L^alpha.
        let d_unit = self.scale.powi(N as i32 - 1);
        let c_ref = match self.c {
            PairC::Distance(_) => T::one() / self.scale,
            _ => T::one(),
        };
        self.accumulate(diffs, s.heights, out, |pi| {
            let p = &pairs[pi];
            let c = self.pair_c(pi, x, s.centre[p.ridge], c_ref)?;
            let q = s.d[p.facets[0]] * d_unit * s.d[p.facets[1]] * d_unit;
            Ok(c / q.powf(self.beta))
        })?;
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
