//! Mean value coordinates for polygons (Floater 2003; Hormann & Floater 2006).

use super::{
    at, check_polygon, dot, edge_coordinates, normalize, normalized, offset, polygon_offsets,
    rescale, Offset,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::kernel::{self, run_blocks, run_gradient_blocks, BlockKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::located::Location;
use crate::num::{Mask, Num};
use crate::shape::power_of_two_scale;
use crate::tolerance::{self, largest_finite};
use crate::{cast, Point, Real};

mod gradient;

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
/// representable (beyond, [`EvalError::OutOfRange`]). Within a few thousand units in the last
/// place of a vertex the cross products are taken from the nearer end of each edge. For a
/// simple polygon the weights' sum never vanishes; for a self-intersecting one it can, and such
/// points give [`EvalError::Undefined`].
#[derive(Clone, Debug)]
pub struct MeanValue2d<T: Real> {
    vertices: Vec<Point<T, 2>>,
    /// `(P_{i+1} - P_i) / L`, precomputed so no cross product cancels far away.
    edges: Vec<Point<T, 2>>,
    /// `(P_i - c) / L`, with `c` the centroid of the vertices: for `W` far away.
    centred: Vec<Point<T, 2>>,
    inv_scale: T,
}

/// From this smallest distance to a vertex on (in units of the polygon's size, a power of two
/// within a factor 2 of its largest coordinate spread), the coordinates are computed by
/// [`MeanValue2d::far`]: up to here the plain sum of the weights loses at most about 5 bits to
/// cancellation.
const FAR: f64 = 16.0;

/// Below this smallest distance to a vertex, in units of the machine epsilon times the size
/// (`2^12 eps`: 2^-40 in f64), the point is also for [`MeanValue2d::far`], which takes each
/// cross product `A_i` from the nearer end of its edge: from the farther end its rounding
/// (about `eps |e|^2`) exceeds its value (`|e|` times the distance) within a few units in the
/// last place of the vertex, and a weight can vanish.
const NEAR: f64 = 4096.0;

/// `tan(alpha_i / 2)` for the edge `e = P_j - P_i` from the offsets `di = X - P_i`,
/// `dj = X - P_j`, as a numerator and a denominator chosen so that neither cancels
/// (`A / (r_i r_j + D)` where `D >= 0`, `(r_i r_j - D) / A` where not), and whether `X` is on
/// the edge (within rounding: `D < 0` and `|A| <= eps^2 r_i r_j`).
#[inline(always)]
fn half_tan<V: Num>(
    e: &Point<V::Scalar, 2>,
    di: Offset<V>,
    dj: Offset<V>,
) -> (Tangent<V>, V::Mask) {
    // (P_i - X) x (P_j - X) = (P_i - X) x (P_j - P_i): no cancellation far away.
    let a = V::splat(e[0]) * di.y - V::splat(e[1]) * di.x;
    let d = dot(di, dj);
    let rr = di.r * dj.r;
    let on = d.lt(V::zero())
        & a.abs()
            .le(V::splat(tolerance::on_facet::<V::Scalar>()) * rr);
    let positive = d.ge(V::zero());
    let tangent = Tangent {
        num: V::select(positive, a, rr - d),
        den: V::select(positive, rr + d, a),
    };
    (tangent, on)
}

/// A half-angle tangent `num / den` ([`half_tan`]), kept as a fraction so that a vertex's
/// weight costs one division ([`weight`]).
#[derive(Clone, Copy)]
struct Tangent<V> {
    num: V,
    den: V,
}

/// The weight of a vertex, `(tan_prev + tan_next) / r`, from the half-angle tangents of its
/// two edges and its distance `r`, with one division:
///
/// ```text
/// (n_1 d_2 + n_2 d_1) / (d_1 d_2 r)
/// ```
///
/// (Where it is used, between [`NEAR`] and [`FAR`], nothing overflows: a tangent is at most
/// `2 / eps^2` off the edges, `1 / r` at most `1 / (NEAR eps)`.)
///
/// Where the denominator is below `normal` ([`tolerance::smallest_normal`]; only in `f32`,
/// next to an edge and a vertex at once) it has lost digits: `tiny` is set, and the weights
/// are taken with a division per tangent instead (the block kernel hands the point back).
/// Without `CHECK` (where it cannot be: [`subnormal_possible`]) nothing is checked.
#[inline(always)]
fn weight<V: Num, const CHECK: bool>(
    prev: Tangent<V>,
    next: Tangent<V>,
    r: V,
    normal: V,
    tiny: &mut V::Mask,
) -> V {
    let den = prev.den * next.den * r;
    if CHECK {
        *tiny = *tiny | den.abs().lt(normal);
    }
    (prev.num * next.den + next.num * prev.den) / den
}

/// Whether a weight's denominator in [`weight`] can be subnormal. Off the edges it is at least
/// `eps^4 r^5` (each of the two tangents' denominators at least `eps^2` times the product of
/// the distances to its edge's ends, see [`half_tan`]), and every distance is at least
/// `NEAR eps` where the weights are used: so at least `NEAR^5 eps^9`, 1.5e-123 in `f64` (no),
/// 0 in `f32` (yes).
fn subnormal_possible<T: Real>() -> bool {
    let bound = cast::<T>(NEAR).powi(5) * T::default_epsilon().powi(9);
    bound < tolerance::smallest_normal::<T>()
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
        let centre = vertices.iter().map(|v| v / scale).sum::<Point<T, 2>>() / cast::<T>(n as f64);
        let centred = vertices.iter().map(|v| v / scale - centre).collect();
        Ok(Self {
            vertices,
            edges,
            centred,
            inv_scale: T::one() / scale,
        })
    }
    /// The polygon's vertices.
    pub fn vertices(&self) -> &[Point<T, 2>] {
        &self.vertices
    }

    /// The weights (scaled geometry) into `out`, their sum and the smallest distance `r_min`;
    /// or the boundary coordinates in `out` and where the point is; or `None` when a distance
    /// overflows (the point is for [`Self::far`]).
    fn compute(
        &self,
        x: &Point<T, 2>,
        offsets: &mut [[T; 3]],
        tans: &mut [T],
        out: &mut [T],
    ) -> Result<Option<(T, T)>, Location> {
        let n = self.vertices.len();
        if let Some(vertex) = polygon_offsets(&self.vertices, self.inv_scale, x, offsets, out) {
            return Err(vertex);
        }
        if offsets.iter().any(|o| !o[2].is_finite()) {
            return Ok(None);
        }
        let offsets = &*offsets;
        let rmin = offsets
            .iter()
            .fold(largest_finite::<T>(), |m, o| m.min(o[2]));
        let (nums, dens) = tans.split_at_mut(n);
        for (i, e) in self.edges.iter().enumerate() {
            let j = (i + 1) % n;
            let (di, dj) = (at(offsets, i), at(offsets, j));
            let (t, on) = half_tan(e, di, dj);
            if on {
                return Err(edge_coordinates(out, (i, j), (di, dj)));
            }
            (nums[i], dens[i]) = (t.num, t.den);
        }
        let tangent = |i: usize| Tangent {
            num: nums[i],
            den: dens[i],
        };
        let normal = tolerance::smallest_normal::<T>();
        let mut tiny = false;
        let mut total = T::zero();
        for i in 0..n {
            let w = weight::<T, true>(
                tangent((i + n - 1) % n),
                tangent(i),
                offsets[i][2],
                normal,
                &mut tiny,
            );
            out[i] = w;
            total += w;
        }
        if tiny {
            // (f32 only) The same weights with a division per tangent.
            total = T::zero();
            for i in 0..n {
                let (prev, next) = (tangent((i + n - 1) % n), tangent(i));
                let w = (prev.num / prev.den + next.num / next.den) / offsets[i][2];
                out[i] = w;
                total += w;
            }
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
        offsets: &mut [[T; 3]],
        tans: &mut [T],
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertices.len();
        let mut largest = T::zero();
        for (o, v) in offsets.iter_mut().zip(&self.vertices) {
            let (dx, dy) = (x[0] - v[0], x[1] - v[1]);
            largest = largest.max(dx.abs()).max(dy.abs());
            *o = [dx, dy, T::zero()];
        }
        if !largest.is_finite() || largest == T::zero() {
            return Err(EvalError::OutOfRange);
        }
        let inv_s = T::one() / power_of_two_near(largest);
        // L / s, with L = 1 / inv_scale: both powers of two, so exact unless out of range.
        let ratio = inv_s / self.inv_scale;
        let mut rmin = largest_finite::<T>();
        for o in offsets.iter_mut() {
            let (dx, dy) = (o[0] * inv_s, o[1] * inv_s);
            let r = (dx * dx + dy * dy).sqrt();
            rmin = rmin.min(r);
            *o = [dx, dy, r];
        }
        let offsets = &*offsets;
        let on_edge = tolerance::on_facet::<T>();
        for (i, (tan, e)) in tans.iter_mut().zip(&self.edges).enumerate() {
            let j = (i + 1) % n;
            let (di, dj) = (at(offsets, i), at(offsets, j));
            // e x (X - P_i) = e x (X - P_j): from the nearer end it keeps its digits there.
            let near = if dj.r < di.r { dj } else { di };
            let edge_cross = e[0] * near.y - e[1] * near.x; // A_i / ratio
            let d = dot(di, dj);
            let rr = di.r * dj.r;
            *tan = if d >= T::zero() {
                edge_cross / (rr + d)
            } else {
                let a = edge_cross * ratio;
                if a.abs() <= on_edge * rr {
                    edge_coordinates(out, (i, j), (di, dj));
                    return Ok(());
                }
                (rr - d) / a / ratio
            };
        }
        let (mut plain, mut plain_abs) = (T::zero(), T::zero());
        for i in 0..n {
            let w = (tans[(i + n - 1) % n] + tans[i]) * (rmin / offsets[i][2]);
            out[i] = w;
            plain += w;
            plain_abs += w.abs();
        }
        // X - c in the same units, from the first vertex: (X - P_0) / s + (P_0 - c) / s.
        let e = Point::<T, 2>::new(offsets[0][0], offsets[0][1]) + self.centred[0] * ratio;
        let distance = e.norm();
        let total = if distance > T::zero() && distance.is_finite() {
            let u = e / distance;
            let (mut moment, mut moment_abs) = (T::zero(), T::zero());
            for (w, c) in out.iter().zip(&self.centred) {
                let t = *w * c.dot(&u);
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
        // Off the boundary W does not vanish (simple polygon): a coordinate that overflows is
        // out of range.
        normalize(out, total).map_err(|e| {
            if total != T::zero() && total.is_finite() {
                EvalError::OutOfRange
            } else {
                e
            }
        })
    }

    /// Splits the workspace into the offsets (`[x, y, r]` per vertex) and the tangents (their
    /// numerators, then their denominators; [`Self::far`] takes the first half for the
    /// tangents themselves).
    fn scratch<'a>(&self, workspace: &'a mut Workspace<T, 2>) -> (&'a mut [[T; 3]], &'a mut [T]) {
        let n = self.vertices.len();
        let (_, scalars) = workspace.buffers(0, 5 * n);
        let (offsets, tans) = scalars.split_at_mut(3 * n);
        (offsets.as_chunks_mut::<3>().0, tans)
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
        check_query(x, out, self.vertices.len())?;
        let (offsets, tans) = self.scratch(workspace);
        match self.compute(x, offsets, tans, out) {
            Err(_) => Ok(()),
            Ok(Some((total, rmin)))
                if rmin <= cast::<T>(FAR) && rmin >= cast::<T>(NEAR) * T::default_epsilon() =>
            {
                normalize(out, total).or_else(|_| self.far(x, offsets, tans, out))
            }
            Ok(_) => self.far(x, offsets, tans, out),
        }
    }

    /// The coordinates at `x` (as [`evaluate`](Self::evaluate)) and their gradients, accurate
    /// at any distance from the polygon (next to an edge or a vertex too); fails as `evaluate`
    /// does, and with [`EvalError::OnBoundary`] on an edge (edge `i` runs from vertex `i` to
    /// `i + 1`) or at a vertex (the edge that starts there), where the gradients are not
    /// evaluated (the coordinates are not differentiable at a vertex).
    fn evaluate_with_gradients(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        self.gradients(x, workspace, out, gradients)
    }

    /// The coordinates at many points, equal bit for bit to [`evaluate`](Self::evaluate) at
    /// each, evaluated four at a time.
    fn evaluate_rows(
        &self,
        points: &[Point<T, 2>],
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        run_blocks(self, self, points, workspace, out)
    }

    /// The coordinates and their gradients at many points, equal bit for bit to
    /// [`evaluate_with_gradients`](Self::evaluate_with_gradients) at each, four at a time (the
    /// values by the value kernel, the gradients in lanes by the one-point path's formulas).
    fn gradient_rows(
        &self,
        points: &[Point<T, 2>],
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        run_gradient_blocks(self, self, points, workspace, out, gradients)
    }

    /// The weights `w_i` above, in the polygon's units; [`EvalError::OnBoundary`] on an edge
    /// (edge `i` runs from vertex `i` to `i + 1`) or at a vertex (the edge that starts there).
    fn weights(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        check_query(x, out, self.vertices.len())?;
        let (offsets, tans) = self.scratch(workspace);
        match self.compute(x, offsets, tans, out) {
            Err(location) => Err(location
                .boundary_error(|v| v)
                .unwrap_or(EvalError::Undefined)),
            Ok(Some(_)) => Ok(rescale(out, self.inv_scale)),
            Ok(None) => Err(EvalError::OutOfRange),
        }
    }
}

/// [`MeanValue2d::compute`] and the normalization for [`LANES`] points at once, through the
/// same formulas, in one pass over the vertices (each offset computed once and carried to the
/// next vertex, only the weights written); lanes at a vertex, on an edge, at a pole, not
/// finite, far away or next to a vertex (for [`MeanValue2d::far`]) are handed back.
impl<T: Real> BlockKernel<T, 2> for MeanValue2d<T> {
    fn block_scratch_len(&self) -> usize {
        self.vertices.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, 2>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [Lanes<T>],
    ) -> u32 {
        let n = self.vertices.len();
        let redo = kernel::unusable_lanes(x, &rows, n);
        if redo == ALL_LANES || scratch.len() != n || n < 3 {
            return ALL_LANES;
        }
        let weights = scratch;
        let (xs, ys) = (Lanes(x.map(|p| p[0])), Lanes(x.map(|p| p[1])));
        let Sweep {
            total,
            rmin,
            on_edge,
            tiny,
        } = if subnormal_possible::<T>() {
            self.sweep::<true>(xs, ys, weights, &rows)
        } else {
            self.sweep::<false>(xs, ys, weights, &rows)
        };
        // (A distance of zero is the smallest: at a vertex exactly when `rmin` is zero.)
        let at_vertex = rmin.eq(Lanes::zero());
        // Normalize, as `normalize` does.
        let near = cast::<T>(NEAR) * T::default_epsilon();
        let usable = !(LaneMask::from_bits(redo) | at_vertex | on_edge | tiny)
            & !total.eq(Lanes::zero())
            & total.is_finite()
            & rmin.le(Lanes::splat(cast::<T>(FAR)))
            & rmin.ge(Lanes::splat(near));
        redo | kernel::write_rows::<T, LANES, { kernel::LANE_BY_LANE }>(
            rows, weights, total, usable, normalized,
        )
    }
}

/// What the block kernel's pass over the vertices finds: `W`, the smallest distance, the
/// lanes on an edge and those with a subnormal denominator.
struct Sweep<T: Real> {
    total: Lanes<T>,
    rmin: Lanes<T>,
    on_edge: LaneMask,
    tiny: LaneMask,
}

impl<T: Real> MeanValue2d<T> {
    /// The block kernel's one pass over the vertices for the scaled points `(xs, ys)`: each
    /// offset computed once and carried to the next vertex, the weights into `weights` (`n`);
    /// with `CHECK`, the test of [`weight`] for subnormal denominators; the cache lines of
    /// `rows` asked for on the way ([`kernel::prefetch_rows`]).
    #[inline(always)]
    fn sweep<const CHECK: bool>(
        &self,
        xs: Lanes<T>,
        ys: Lanes<T>,
        weights: &mut [Lanes<T>],
        rows: &[&mut [T]; LANES],
    ) -> Sweep<T> {
        let n = self.vertices.len();
        let (v, inv_scale) = (&self.vertices, self.inv_scale);
        let first = offset(xs, ys, &v[0], inv_scale);
        let (last, on_edge) = half_tan(
            &self.edges[n - 1],
            offset(xs, ys, &v[n - 1], inv_scale),
            first,
        );
        let mut sweep = Sweep {
            total: Lanes::zero(),
            rmin: Lanes::splat(largest_finite::<T>()),
            on_edge,
            tiny: LaneMask::splat(false),
        };
        let normal = Lanes::splat(tolerance::smallest_normal::<T>());
        let (mut here, mut previous) = (first, last);
        let (body, end) = weights[..n].split_at_mut(n - 1);
        for (i, w) in body.iter_mut().enumerate() {
            kernel::prefetch_rows(rows, i, 1);
            let ahead = offset(xs, ys, &v[i + 1], inv_scale);
            let (t, on) = half_tan(&self.edges[i], here, ahead);
            sweep.on_edge = sweep.on_edge | on;
            *w = sweep.vertex::<CHECK>(here.r, previous, t, normal);
            (here, previous) = (ahead, t);
        }
        kernel::prefetch_rows(rows, n - 1, 1);
        end[0] = sweep.vertex::<CHECK>(here.r, previous, last, normal);
        sweep
    }
}

impl<T: Real> Sweep<T> {
    /// The weight of the vertex at distance `r` whose edges have the tangents `previous` and
    /// `next`, taken into `W`, the smallest distance and (with `CHECK`) the subnormal test.
    #[inline(always)]
    fn vertex<const CHECK: bool>(
        &mut self,
        r: Lanes<T>,
        previous: Tangent<Lanes<T>>,
        next: Tangent<Lanes<T>>,
        normal: Lanes<T>,
    ) -> Lanes<T> {
        self.rmin = self.rmin.min(r);
        let w = weight::<_, CHECK>(previous, next, r, normal, &mut self.tiny);
        self.total = self.total + w;
        w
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Inside a sliver (a spike of the polygon 4e-3 long and 1e-16 wide), 2e-3 from its three
    /// vertices, a vertex's weight has a denominator (`A_1 A_2 r`, about 1e-42 in the
    /// polygon's units) below the smallest normal `f32`. The kernel hands such points back,
    /// and the one-point path takes the weights with a division per tangent: the coordinates
    /// equal those in `f64` to `f32`'s precision, and a batch equals one point at a time.
    #[test]
    fn weights_whose_denominator_is_subnormal_in_f32() {
        let polygon = [
            [0.004, 0.0],
            [0.0, 0.0],
            [0.004, 1e-16],
            [1.0, 1.0],
            [1.0, -1.0],
        ];
        // (In f64 the denominators are at least 1.5e-123 where they are used: no test.)
        assert!(subnormal_possible::<f32>() && !subnormal_possible::<f64>());
        let x = [0.002f32, 2.5e-17];
        let wide = MeanValue2d::<f64>::new(polygon.map(Point::<f64, 2>::from)).unwrap();
        let narrow = MeanValue2d::<f32>::new(
            polygon.map(|p| Point::<f32, 2>::new(p[0] as f32, p[1] as f32)),
        )
        .unwrap();
        // The kernel hands every lane back (not for being on an edge or too near a vertex).
        let points = [Point::<f32, 2>::from(x); LANES];
        let n = narrow.vertices().len();
        let mut rows = vec![0.0f32; LANES * n];
        let mut scratch = vec![Lanes::zero(); narrow.block_scratch_len()];
        let (r0, rest) = rows.split_at_mut(n);
        let (r1, rest) = rest.split_at_mut(n);
        let (r2, r3) = rest.split_at_mut(n);
        let redo = narrow.evaluate_block(&points, [r0, r1, r2, r3], &mut scratch);
        assert_eq!(redo, ALL_LANES);
        let mut ws = Workspace::default();
        let (offsets, tans) = narrow.scratch(&mut ws);
        let mut out = vec![0.0f32; n];
        let Ok(Some((total, rmin))) = narrow.compute(&points[0], offsets, tans, &mut out) else {
            panic!("the point is off the boundary and not for `far`");
        };
        assert!(total.is_finite() && rmin >= NEAR as f32 * f32::EPSILON);
        let offsets = &*offsets;
        let (prev, next) = (
            half_tan(&narrow.edges[0], at(offsets, 0), at(offsets, 1)).0,
            half_tan(&narrow.edges[1], at(offsets, 1), at(offsets, 2)).0,
        );
        assert!((prev.den * next.den * offsets[1][2]).abs() < f32::MIN_POSITIVE);
        // The coordinates, one at a time and in a batch, against f64.
        let single = narrow.coordinates(&points[0]).unwrap();
        let reference = wide
            .coordinates(&Point::<f64, 2>::new(x[0] as f64, x[1] as f64))
            .unwrap();
        for (a, b) in single.iter().zip(&reference) {
            assert!(
                (*a as f64 - b).abs() < 1e-6,
                "{single:?} against {reference:?}"
            );
        }
        let mut batch = vec![0.0f32; 5 * n];
        narrow
            .evaluate_rows(&[points[0]; 5], &mut ws, &mut batch)
            .unwrap();
        for row in batch.chunks(n) {
            assert_eq!(row, &single[..]);
        }
    }
}
