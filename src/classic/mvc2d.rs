//! Mean value coordinates for polygons (Floater 2003; Hormann & Floater 2006).

use super::{
    check_polygon, cross2, normalize, polygon_block, rescale, segment_coordinates, PolygonBlock,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::lanes::{self, BlockKernel, Lanes, LANES};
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

    /// The coordinates at many points, equal bit for bit to [`evaluate`](Self::evaluate) at
    /// each, evaluated four at a time.
    fn evaluate_rows(
        &self,
        points: &[Point<T, 2>],
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        lanes::evaluate_rows(self, self, points, workspace, out)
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

/// [`MeanValue2d::compute`] and the normalization for [`LANES`] points at once, with the same
/// operations in the same order in every lane; lanes at a vertex, on an edge, at a pole or not
/// finite are handed back.
impl<T: Real> BlockKernel<T, 2> for MeanValue2d<T> {
    fn block_scratch_len(&self) -> usize {
        4 * self.vertices.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, 2>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [[T; LANES]],
    ) -> u32 {
        let n = self.vertices.len();
        let PolygonBlock {
            redo,
            dx,
            dy,
            radii,
            rest: weights,
            rmin,
            at_vertex,
        } = match polygon_block(&self.vertices, self.inv_scale, x, &rows, scratch) {
            Ok(block) => block,
            Err(all) => return all,
        };
        let eps2 = Lanes::splat(T::default_epsilon() * T::default_epsilon());
        let mut on_edge = [false; LANES];
        let at = Offsets {
            dx,
            dy,
            radii: &*radii,
        };
        let last = at.half_tan(&self.edges[n - 1], (n - 1, 0), eps2, &mut on_edge);
        let mut previous = last;
        let mut total = Lanes::splat(T::zero());
        for (i, w) in weights.iter_mut().enumerate() {
            let t = if i + 1 < n {
                at.half_tan(&self.edges[i], (i, i + 1), eps2, &mut on_edge)
            } else {
                last
            };
            let weight = (previous + t) * (rmin / Lanes(at.radii[i]));
            *w = weight.0;
            total = total + weight;
            previous = t;
        }
        // Normalize, as `normalize` does.
        let usable = std::array::from_fn(|i| {
            let total = total.0[i];
            redo & (1 << i) == 0
                && !at_vertex[i]
                && !on_edge[i]
                && total != T::zero()
                && total.is_finite()
        });
        redo | lanes::write_rows(rows, weights, total, usable, |w, inv, total| {
            if inv.is_finite() {
                w * inv
            } else {
                w / total
            }
        })
    }
}

/// The block kernel's per-vertex `X - P_i` and `|X - P_i|`, per lane.
struct Offsets<'a, T> {
    dx: &'a [[T; LANES]],
    dy: &'a [[T; LANES]],
    radii: &'a [[T; LANES]],
}

impl<T: Real> Offsets<'_, T> {
    /// `tan(alpha_i / 2)` for the edge `e` from vertex `i` to `j`, per lane, as in
    /// [`MeanValue2d::compute`] (one division: numerator and denominator are chosen first);
    /// marks the lanes on the edge.
    #[inline(always)]
    fn half_tan(
        &self,
        e: &Point<T, 2>,
        (i, j): (usize, usize),
        eps2: Lanes<T>,
        on_edge: &mut [bool; LANES],
    ) -> Lanes<T> {
        let (di_x, di_y) = (Lanes(self.dx[i]), Lanes(self.dy[i]));
        let a = Lanes::splat(e[0]) * di_y - Lanes::splat(e[1]) * di_x;
        let d = di_x * Lanes(self.dx[j]) + di_y * Lanes(self.dy[j]);
        let rr = Lanes(self.radii[i]) * Lanes(self.radii[j]);
        let near = eps2 * rr;
        for (k, on) in on_edge.iter_mut().enumerate() {
            *on |= d.0[k] < T::zero() && a.0[k].abs() <= near.0[k];
        }
        Lanes::select_nonnegative(d, a, rr - d) / Lanes::select_nonnegative(d, rr + d, a)
    }
}
