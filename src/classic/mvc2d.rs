//! Mean value coordinates for polygons (Floater 2003; Hormann & Floater 2006).

use super::{check_polygon, cross2, normalize, rescale, segment_coordinates};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::shape::power_of_two_scale;
use crate::{Point, Real};

/// Mean value coordinates for a closed polygon, convex or not, on the whole plane
/// (Hormann & Floater 2006):
///
/// ```text
/// w_i = (tan(alpha_{i-1} / 2) + tan(alpha_i / 2)) / r_i
/// ```
///
/// with `r_i = |P_i - X|` and `alpha_i` the signed angle at `X` from `P_i` to `P_{i+1}`.
///
/// The half-angle tangent is evaluated as `A_i / (r_i r_{i+1} + D_i)` when `D_i >= 0` and
/// `(r_i r_{i+1} - D_i) / A_i` otherwise (`A_i`, `D_i`: cross and dot products of `P_i - X` and
/// `P_{i+1} - X`); both are exact, and each is used where it does not cancel, so the coordinates
/// stay accurate next to the edges. On an edge the edge's barycentric coordinates are returned,
/// at a vertex the unit coordinate. For a simple polygon the weights' sum never vanishes; for a
/// self-intersecting one it can, and such points give [`EvalError::Undefined`].
#[derive(Clone, Debug)]
pub struct MeanValue2d<T: Real> {
    vertices: Vec<Point<T, 2>>,
    /// `(P_{i+1} - P_i) / L`, precomputed so no cross product cancels far away.
    edges: Vec<Point<T, 2>>,
    inv_scale: T,
}

impl<T: Real> MeanValue2d<T> {
    /// Mean value coordinates of the closed polygon through `vertices` in order. Fails for
    /// fewer than 3 vertices, non-finite ones, or a zero-length edge.
    pub fn new<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, 2>> = vertices.into_iter().map(Into::into).collect();
        check_polygon(&vertices)?;
        let scale = power_of_two_scale(&vertices);
        let n = vertices.len();
        let edges = (0..n)
            .map(|i| (vertices[(i + 1) % n] - vertices[i]) / scale)
            .collect();
        Ok(Self {
            vertices,
            edges,
            inv_scale: T::one() / scale,
        })
    }
    /// The polygon's vertices.
    pub fn vertices(&self) -> &[Point<T, 2>] {
        &self.vertices
    }

    /// Weights (scaled geometry, each multiplied by `r_min`) into `out`, or the boundary answer.
    /// Returns `Ok(Some(sum))` for weights, `Ok(None)` when `out` holds boundary coordinates.
    fn compute(
        &self,
        x: &Point<T, 2>,
        diffs: &mut [Point<T, 2>],
        radii: &mut [T],
        tans: &mut [T],
        out: &mut [T],
    ) -> Result<Option<(T, T)>, usize> {
        let n = self.vertices.len();
        let mut rmin = T::max_value().unwrap_or(T::one());
        for ((d, r), v) in diffs.iter_mut().zip(radii.iter_mut()).zip(&self.vertices) {
            *d = (x - v) * self.inv_scale;
            *r = d.norm();
            rmin = rmin.min(*r);
        }
        if let Some(v) = radii.iter().position(|r| *r == T::zero()) {
            out.iter_mut().for_each(|o| *o = T::zero());
            out[v] = T::one();
            return Err(v);
        }
        let eps2 = T::default_epsilon() * T::default_epsilon();
        for i in 0..n {
            let j = (i + 1) % n;
            // (P_i - X) x (P_j - X) = (P_i - X) x (P_j - P_i): no cancellation far away.
            let a = cross2(&self.edges[i], &diffs[i]);
            let d = diffs[i].dot(&diffs[j]);
            let rr = radii[i] * radii[j];
            tans[i] = if d >= T::zero() {
                a / (rr + d)
            } else if a.abs() <= eps2 * rr {
                // On the edge (within rounding): its barycentric coordinates.
                let (li, lj) = segment_coordinates(&diffs[i], &diffs[j]);
                out.iter_mut().for_each(|o| *o = T::zero());
                out[i] = li;
                out[j] = lj;
                return Err(i);
            } else {
                (rr - d) / a
            };
        }
        let mut total = T::zero();
        for i in 0..n {
            let w = (tans[(i + n - 1) % n] + tans[i]) * (rmin / radii[i]);
            out[i] = w;
            total += w;
        }
        Ok(Some((total, rmin)))
    }
}

impl<T: Real> BarycentricCoordinates<T, 2> for MeanValue2d<T> {
    fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// The coordinates at `x`, finite everywhere for a simple polygon.
    fn evaluate(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertices.len();
        check_query(x, out, n)?;
        let (diffs, scalars) = workspace.buffers(n, 2 * n);
        let (radii, tans) = scalars.split_at_mut(n);
        match self.compute(x, diffs, radii, tans, out) {
            Err(_) => Ok(()),
            Ok(Some((total, _))) => normalize(out, total),
            Ok(None) => Err(EvalError::Undefined),
        }
    }

    /// The weights `w_i` above, in the polygon's units; [`EvalError::OnBoundary`] on an edge.
    fn weights(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        let n = self.vertices.len();
        check_query(x, out, n)?;
        let (diffs, scalars) = workspace.buffers(n, 2 * n);
        let (radii, tans) = scalars.split_at_mut(n);
        match self.compute(x, diffs, radii, tans, out) {
            Err(facet) => Err(EvalError::OnBoundary { facet }),
            Ok(Some((_, rmin))) => Ok(rescale(out, self.inv_scale / rmin)),
            Ok(None) => Err(EvalError::Undefined),
        }
    }
}
