//! Mean value coordinates for polygons (Floater 2003; Hormann & Floater 2006).

use super::{
    check_polygon, cross2, normalize, polygon_block, rescale, segment_coordinates, PolygonBlock,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::lanes::{self, BlockKernel, Lanes, LANES};
use crate::shape::power_of_two_scale;
use crate::{cast, Point, Real};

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
/// at a vertex the unit coordinate.
///
/// Far from the polygon (beyond 16 times its size) the weights fall like the inverse square
/// of the distance but their sum `W` like its cube, so `W = sum_i w_i` cancels; there the
/// coordinates are computed from distances scaled by a power of two (nothing overflows) and
/// `W` from the identity of linear precision, `sum_i w_i (P_i - c) = W (X - c)`, whichever of the
/// two sums cancels less. They stay accurate at any distance whose coordinates are
/// representable. For a simple polygon the weights' sum never vanishes; for a self-intersecting
/// one it can, and such points give [`EvalError::Undefined`].
#[derive(Clone, Debug)]
pub struct MeanValue2d<T: Real> {
    vertices: Vec<Point<T, 2>>,
    /// `(P_{i+1} - P_i) / L`, precomputed so no cross product cancels far away.
    edges: Vec<Point<T, 2>>,
    /// `(P_i - c) / L`, with `c` the centroid of the vertices: for `W` far away.
    offsets: Vec<Point<T, 2>>,
    inv_scale: T,
}

/// From this smallest distance to a vertex on (in units of the polygon's size, a power of two
/// within a factor 2 of its largest coordinate spread), the sum of the weights is computed by
/// [`MeanValue2d::far`]: up to here it loses at most about 5 bits to cancellation.
const FAR: f64 = 16.0;

/// Below this smallest distance to a vertex, in units of the machine epsilon times the size
/// (`2^12 eps`: 2^-40 in f64), the point is also for [`MeanValue2d::far`], which takes each
/// cross product `A_i` from the nearer end of its edge: from the farther end its rounding
/// (about `eps |e|^2`) exceeds its value (`|e|` times the distance) within a few units in the
/// last place of the vertex, and a weight can vanish.
const NEAR: f64 = 4096.0;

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
        let centre = vertices.iter().map(|v| v / scale).sum::<Point<T, 2>>() / cast::<T>(n as f64);
        let offsets = vertices.iter().map(|v| v / scale - centre).collect();
        Ok(Self {
            vertices,
            edges,
            offsets,
            inv_scale: T::one() / scale,
        })
    }
    /// The polygon's vertices.
    pub fn vertices(&self) -> &[Point<T, 2>] {
        &self.vertices
    }

    /// Weights (scaled geometry, each multiplied by `r_min`) into `out`: `Ok(Some((sum,
    /// r_min)))`; `Err(vertex or edge)` when `out` holds boundary coordinates; `Ok(None)` when a
    /// distance overflows (the point is for [`Self::far`]).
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
        if radii.iter().any(|r| !r.is_finite()) {
            return Ok(None); // so far away that a distance overflows: for `far`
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

    /// The coordinates at `x` off the boundary (which [`Self::compute`] has ruled out), for
    /// points far away, next to a vertex, or where the plain sum of the weights failed: the
    /// same half-angle tangents from the differences `X - P_i` divided by a power of two `s`
    /// near their size (so no square overflows or underflows), each cross product from the
    /// nearer end of its edge, the weights times the smallest distance (as in `compute`), and
    /// `W` from the better-conditioned of `sum_i w_i` and `sum_i w_i (P_i - c).u / |X - c|` (`u`
    /// the direction of `X - c`; the identity `sum_i w_i (P_i - X) = 0` of linear precision),
    /// which does not cancel far away. A point on an edge to rounding gets its coordinates.
    ///
    /// In these units the cross product of an edge (in units of `L`) with `(X - P_i) / s` is
    /// `A_i` divided by `ratio = L / s`; the tangents are kept divided by `ratio` as well (they
    /// fall like `L / |X|`), which every weight then shares, and the second sum has the factor
    /// once more, written out.
    fn far(
        &self,
        x: &Point<T, 2>,
        diffs: &mut [Point<T, 2>],
        radii: &mut [T],
        tans: &mut [T],
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertices.len();
        let mut largest = T::zero();
        for (d, v) in diffs.iter_mut().zip(&self.vertices) {
            *d = x - v;
            largest = largest.max(d[0].abs()).max(d[1].abs());
        }
        if !largest.is_finite() || largest == T::zero() {
            return Err(EvalError::OutOfRange);
        }
        let s = power_of_two_near(largest);
        let inv_s = T::one() / s;
        // L / s, with L = 1 / inv_scale: both powers of two, so exact unless out of range.
        let ratio = inv_s / self.inv_scale;
        let mut rmin = T::max_value().unwrap_or(T::one());
        for (d, r) in diffs.iter_mut().zip(radii.iter_mut()) {
            *d *= inv_s;
            *r = d.norm();
            rmin = rmin.min(*r);
        }
        let eps2 = T::default_epsilon() * T::default_epsilon();
        for i in 0..n {
            let j = (i + 1) % n;
            // e x (X - P_i) = e x (X - P_j): from the nearer end, it keeps its digits there.
            let near = if radii[j] < radii[i] { j } else { i };
            let edge_cross = cross2(&self.edges[i], &diffs[near]); // A_i / ratio
            let d = diffs[i].dot(&diffs[j]);
            let rr = radii[i] * radii[j];
            let a = edge_cross * ratio;
            tans[i] = if d >= T::zero() {
                edge_cross / (rr + d)
            } else if a.abs() <= eps2 * rr {
                // On the edge (within rounding): its barycentric coordinates.
                let (li, lj) = segment_coordinates(&diffs[i], &diffs[j]);
                out.iter_mut().for_each(|o| *o = T::zero());
                out[i] = li;
                out[j] = lj;
                return Ok(());
            } else {
                (rr - d) / a / ratio
            };
        }
        let (mut plain, mut plain_abs) = (T::zero(), T::zero());
        for i in 0..n {
            let w = (tans[(i + n - 1) % n] + tans[i]) * (rmin / radii[i]);
            out[i] = w;
            plain += w;
            plain_abs += w.abs();
        }
        // X - c in the same units, from the first vertex: (X - P_0) / s + (P_0 - c) / s.
        let e = diffs[0] + self.offsets[0] * ratio;
        let distance = e.norm();
        let total = if distance > T::zero() && distance.is_finite() {
            let u = e / distance;
            let (mut moment, mut moment_abs) = (T::zero(), T::zero());
            for (w, o) in out.iter().zip(&self.offsets) {
                let t = *w * o.dot(&u);
                moment += t;
                moment_abs += t.abs();
            }
            // The sum whose terms cancel less (condition number sum |t| / |sum t|).
            if moment_abs * plain.abs() < plain_abs * moment.abs() {
                moment * ratio / distance
            } else {
                plain
            }
        } else {
            plain
        };
        // Far away W does not vanish (simple polygon): a coordinate that overflows is out of range.
        normalize(out, total).map_err(|e| {
            if total != T::zero() && total.is_finite() {
                EvalError::OutOfRange
            } else {
                e
            }
        })
    }
}

/// A power of two within a factor 2 of `v` (finite, positive).
pub(super) fn power_of_two_near<T: Real>(v: T) -> T {
    let two = cast::<T>(2.0);
    let exponent: f64 = v.log2().floor().to_subset().unwrap_or(0.0);
    let p = two.powi(exponent as i32);
    // log2 may round across a power of two; one step fixes it.
    if p > v {
        p / two
    } else if p * two <= v {
        p * two
    } else {
        p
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
            Ok(Some((total, rmin)))
                if rmin <= cast::<T>(FAR) && rmin >= cast::<T>(NEAR) * T::default_epsilon() =>
            {
                normalize(out, total).or_else(|_| self.far(x, diffs, radii, tans, out))
            }
            Ok(Some(_)) | Ok(None) => self.far(x, diffs, radii, tans, out),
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
            Ok(None) => Err(EvalError::OutOfRange),
        }
    }
}

/// [`MeanValue2d::compute`] and the normalization for [`LANES`] points at once, with the same
/// operations in the same order in every lane; lanes at a vertex, on an edge, at a pole, not
/// finite, far away or next to a vertex (for [`MeanValue2d::far`]) are handed back.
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
        let (far, near) = (cast::<T>(FAR), cast::<T>(NEAR) * T::default_epsilon());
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
                && rmin.0[i] <= far
                && rmin.0[i] >= near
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
