//! The Floater–Hormann–Kós family (Section 3 of the paper).

use super::{
    at, check_polygon, dot, edge_coordinates, normalize, normalized, polygon_offsets, rescale,
    Offset,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::kernel::{self, run_blocks, BlockKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::located::Location;
use crate::num::{reciprocals, Mask, Num, ProductRange};
use crate::power::Power;
use crate::shape::power_of_two_scale;
use crate::tolerance;
use crate::{cast, Point, Real};

/// The Floater–Hormann–Kós family of coordinates for a **strictly convex** polygon, with
/// `c_i = r_i^alpha` (`r_i = |P_i - X|`):
///
/// ```text
/// w_i = (c_{i+1} A_{i-1} + c_i B_i + c_{i-1} A_i) / (A_{i-1} A_i)
/// ```
///
/// with `A_i` the signed area of `(X, P_i, P_{i+1})` and `B_i` that of `(P_{i-1}, X, P_{i+1})`
/// (Eq. 3). `alpha = 0` gives Wachspress, `alpha = 1` mean value, `alpha = 2` discrete harmonic
/// coordinates.
///
/// **Inside** the polygon every `A_i > 0` and the coordinates are smooth. On an edge, the
/// edge's barycentric coordinates are returned; at a vertex, the unit coordinate.
/// **Outside**, the formula is a rational function with poles (where `W = 0`, and on the
/// lines through the edges): partition of unity and linear precision still hold away from them,
/// and at a pole [`EvalError::Undefined`] is returned, never NaN.
#[derive(Clone, Debug)]
pub struct FloaterHormannKos<T: Real> {
    vertices: Vec<Point<T, 2>>,
    alpha: T,
    /// `alpha`, classified.
    power: Power<T>,
    inv_scale: T,
    /// Per vertex and edge, scaled to unit size.
    geometry: Vec<VertexData<T>>,
    range: ProductRange<T>,
}

/// The edge from vertex `i` to `j`: whether `X` is on it (within rounding), from its doubled
/// area `a2` with `X` (as [`areas`] computes it) and the offsets to its ends:
/// `|a2| <= eps^2 r_i r_j` and the ends on opposite sides.
#[inline(always)]
fn on_edge<V: Num>(a2: V, di: Offset<V>, dj: Offset<V>) -> V::Mask {
    let tol = V::splat(tolerance::on_facet::<V::Scalar>()) * di.r * dj.r;
    a2.abs().le(tol) & dot(di, dj).lt(V::zero())
}

/// What the weights need of vertex `k` and of edge `k` (from `P_k` to `P_{k+1}`), scaled to
/// unit size, in one cache line.
#[derive(Clone, Copy, Debug)]
struct VertexData<T> {
    /// `P_k`.
    px: T,
    py: T,
    /// Edge `k`: `P_{k+1} - P_k`, and `16 eps |e|^2`: a doubled area `|A2_k|` above this
    /// leaves the point off the edge (and off the line through it, where the poles are) by
    /// far more than rounding, so that [`on_edge`] cannot hold.
    ex: T,
    ey: T,
    near: T,
    /// `P_{k+1} - P_{k-1}` (for `B_k`) and the doubled area of the corner triangle
    /// `(P_{k-1}, P_k, P_{k+1})`, the numerator of Wachspress weights.
    kx: T,
    ky: T,
    corner: T,
}

/// The weights' first pass, per edge `k` and vertex `k` of the point `(xs, ys)` (scaled): the
/// doubled area `A2_k = 2 A_k = (P_{k+1} - P_k) x (X - P_k)` into `a` and, when `with_c`,
/// `c_k = r_k^alpha` into `c` and `B2_k = 2 B_k = (X - P_{k-1}) x (P_{k+1} - P_{k-1})` into
/// `b`; returns the mask of points near an edge's line (`|A2_k| <= near_k`, see
/// [`VertexData::near`]).
#[inline(always)]
fn areas<T: Real, V: Num<Scalar = T>, const WITH_C: bool>(
    geometry: &[VertexData<T>],
    power: Power<T>,
    (xs, ys): (V, V),
    [a, c, b]: [&mut [V]; 3],
) -> V::Mask {
    let n = geometry.len();
    let mut near = V::Mask::splat(false);
    let last = &geometry[n - 1];
    let (mut px, mut py) = (xs - V::splat(last.px), ys - V::splat(last.py));
    for (k, g) in geometry.iter().enumerate() {
        let (dx, dy) = (xs - V::splat(g.px), ys - V::splat(g.py));
        let area = V::splat(g.ex) * dy - V::splat(g.ey) * dx;
        near = near | area.abs().le(V::splat(g.near));
        a[k] = area;
        if WITH_C {
            let s = dx * dx + dy * dy;
            c[k] = match power {
                Power::Zero => V::one(),
                Power::Two => s,
                Power::One => s.sqrt(),
                _ => power.apply(s.sqrt()),
            };
            b[k] = px * V::splat(g.ky) - py * V::splat(g.kx);
        }
        (px, py) = (dx, dy);
    }
    near
}

/// `1 / A2_k` of every edge into `q`, four at a time with one division ([`reciprocals`]), the
/// last `n % 4` by division.
#[inline(always)]
fn inverse_areas<T: Real, V: Num<Scalar = T>>(a: &[V], q: &mut [V], range: ProductRange<T>) {
    let (groups, rest) = a.as_chunks::<4>();
    let (q_groups, q_rest) = q.as_chunks_mut::<4>();
    for (g, out) in groups.iter().zip(q_groups) {
        *out = reciprocals(*g, range);
    }
    for (x, out) in rest.iter().zip(q_rest) {
        *out = V::one() / *x;
    }
}

/// The weights `w_k = N_k / (A2_{k-1} A2_k)` (half of Eq. 3's, whose areas are not doubled)
/// into `w`, with `N_k = c_{k+1} A2_{k-1} + c_k B2_k + c_{k-1} A2_k` (the corner's doubled area
/// when `c = 1`), from the first pass and the reciprocals `q`; their sum.
#[inline(always)]
fn weights<T: Real, V: Num<Scalar = T>, const WITH_C: bool>(
    geometry: &[VertexData<T>],
    [a, c, b]: [&[V]; 3],
    q: &[V],
    w: &mut [V],
) -> V {
    let n = geometry.len();
    let mut total = V::zero();
    for k in 0..n {
        let p = if k == 0 { n - 1 } else { k - 1 };
        let numerator = if WITH_C {
            let nx = if k + 1 < n { k + 1 } else { 0 };
            c[nx] * a[p] + c[k] * b[k] + c[p] * a[k]
        } else {
            V::splat(geometry[k].corner)
        };
        let weight = numerator * q[p] * q[k];
        w[k] = weight;
        total = total + weight;
    }
    total
}

impl<T: Real> FloaterHormannKos<T> {
    /// The member with exponent `alpha` (finite). Fails unless the polygon is strictly convex
    /// (either orientation), with at least 3 finite vertices.
    pub fn new<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
        alpha: T,
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, 2>> = vertices.into_iter().map(Into::into).collect();
        check_polygon(&vertices)?;
        if !alpha.is_finite() {
            return Err(ShapeError::InvalidParameter { name: "alpha" });
        }
        let scale = power_of_two_scale(&vertices);
        let n = vertices.len();
        // Strict convexity: every corner turns the same way, and the turns add up to one turn.
        let mut sign = T::zero();
        let mut turning = T::zero();
        for i in 0..n {
            let a = (vertices[(i + n - 1) % n] - vertices[i]) / scale;
            let b = (vertices[(i + 1) % n] - vertices[i]) / scale;
            let c = super::cross2(&b, &a);
            let tol = tolerance::convex_corner::<T>() * a.norm() * b.norm();
            if c.abs() <= tol || (sign != T::zero() && c.signum() != sign) {
                return Err(ShapeError::UnsuitableShape {
                    reason: format!("the polygon must be strictly convex; corner {i} is not"),
                });
            }
            sign = c.signum();
            turning += c.atan2(-a.dot(&b));
        }
        if (turning.abs() - T::two_pi()).abs() > tolerance::winding::<T>() {
            return Err(ShapeError::UnsuitableShape {
                reason: "the polygon must be strictly convex; it winds more than once".into(),
            });
        }
        let inv_scale = T::one() / scale;
        let p: Vec<Point<T, 2>> = vertices.iter().map(|v| v * inv_scale).collect();
        let sixteen_eps = tolerance::convex_corner::<T>();
        let geometry = (0..n)
            .map(|k| {
                let (prev, next) = (p[(k + n - 1) % n], p[(k + 1) % n]);
                let (e, spread) = (next - p[k], next - prev);
                VertexData {
                    px: p[k][0],
                    py: p[k][1],
                    ex: e[0],
                    ey: e[1],
                    near: sixteen_eps * e.norm_squared(),
                    kx: spread[0],
                    ky: spread[1],
                    corner: super::cross2(&(p[k] - prev), &spread),
                }
            })
            .collect();
        Ok(Self {
            vertices,
            alpha,
            power: Power::alpha(alpha),
            inv_scale,
            geometry,
            range: ProductRange::new(),
        })
    }
    /// Wachspress coordinates (`alpha = 0`).
    pub fn wachspress<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        Self::new(vertices, T::zero())
    }
    /// Mean value coordinates of a convex polygon (`alpha = 1`).
    pub fn mean_value<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        Self::new(vertices, T::one())
    }
    /// Discrete harmonic coordinates (`alpha = 2`).
    pub fn discrete_harmonic<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        Self::new(vertices, cast::<T>(2.0))
    }
    /// The polygon's vertices.
    pub fn vertices(&self) -> &[Point<T, 2>] {
        &self.vertices
    }
    /// The exponent `alpha`.
    pub fn alpha(&self) -> T {
        self.alpha
    }

    /// The offsets of `x` (into `offsets`) and where it is: at a vertex or on an edge (the
    /// boundary coordinates are then in `out`), or off the boundary; `area` holds the doubled
    /// areas of the first pass.
    fn locate(
        &self,
        x: &Point<T, 2>,
        area: &[T],
        offsets: &mut [[T; 3]],
        out: &mut [T],
    ) -> Location {
        let n = self.vertices.len();
        if let Some(vertex) = polygon_offsets(&self.vertices, self.inv_scale, x, offsets, out) {
            return vertex;
        }
        for (i, &a2) in area[..n].iter().enumerate() {
            let j = (i + 1) % n;
            let (di, dj) = (at(offsets, i), at(offsets, j));
            if on_edge(a2, di, dj) {
                return edge_coordinates(out, (i, j), (di, dj));
            }
        }
        Location::Off
    }

    /// The first pass ([`areas`]) for the scaled point `(xs, ys)`: whether it is near an
    /// edge's line.
    #[inline(always)]
    fn first_pass<V: Num<Scalar = T>>(&self, xs: V, ys: V, scratch: [&mut [V]; 3]) -> V::Mask {
        if self.power == Power::Zero {
            areas::<T, V, false>(&self.geometry, self.power, (xs, ys), scratch)
        } else {
            areas::<T, V, true>(&self.geometry, self.power, (xs, ys), scratch)
        }
    }

    /// The weights ([`weights`]) from the first pass, into `w`; their sum.
    #[inline(always)]
    fn weight_pass<V: Num<Scalar = T>>(&self, first: [&[V]; 3], q: &mut [V], w: &mut [V]) -> V {
        inverse_areas(first[0], q, self.range);
        if self.power == Power::Zero {
            weights::<T, V, false>(&self.geometry, first, q, w)
        } else {
            weights::<T, V, true>(&self.geometry, first, q, w)
        }
    }

    /// The homogeneous weights (scaled geometry, half of Eq. 3's) into `out` and their sum,
    /// for a point off the boundary, from the first pass in `scratch` (`3 n` values, then `n`
    /// of scratch); [`EvalError::Undefined`] on the line through an edge.
    fn raw(&self, scratch: &mut [T], out: &mut [T]) -> Result<T, EvalError> {
        let n = self.vertices.len();
        let (first, q) = scratch.split_at_mut(3 * n);
        let (a, rest) = first.split_at(n);
        let (c, b) = rest.split_at(n);
        if a.contains(&T::zero()) {
            return Err(EvalError::Undefined);
        }
        Ok(self.weight_pass([a, c, b], &mut q[..n], out))
    }

    /// The first pass for `x` into the first `3 n` values of `scratch`: whether `x` is near an
    /// edge's line.
    fn first_pass_at(&self, x: &Point<T, 2>, scratch: &mut [T]) -> bool {
        let n = self.vertices.len();
        let (xs, ys) = (x[0] * self.inv_scale, x[1] * self.inv_scale);
        let (a, rest) = scratch.split_at_mut(n);
        let (c, rest) = rest.split_at_mut(n);
        self.first_pass(xs, ys, [a, c, &mut rest[..n]])
    }

    /// Splits the workspace into the offsets (`[x, y, r]` per vertex) and `4 n` scalars for
    /// the weights' passes.
    fn scratch<'a>(&self, workspace: &'a mut Workspace<T, 2>) -> (&'a mut [[T; 3]], &'a mut [T]) {
        let n = self.vertices.len();
        let (_, scalars) = workspace.buffers(0, 7 * n);
        let (offsets, rest) = scalars.split_at_mut(3 * n);
        (offsets.as_chunks_mut::<3>().0, rest)
    }
}

impl<T: Real> BarycentricCoordinates<T, 2> for FloaterHormannKos<T> {
    fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// The coordinates at `x`; [`EvalError::Undefined`] at a pole outside the polygon.
    fn evaluate(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertices.len();
        check_query(x, out, n)?;
        let (offsets, scratch) = self.scratch(workspace);
        // Only a point near an edge's line can be on the boundary.
        if self.first_pass_at(x, scratch) && self.locate(x, scratch, offsets, out).on_boundary() {
            return Ok(());
        }
        let total = self.raw(scratch, out)?;
        normalize(out, total)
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

    /// The weights `w_i` above, in the polygon's units. [`EvalError::OnBoundary`] on an edge
    /// (edge `i` runs from vertex `i` to `i + 1`) or at a vertex (the edge that starts there),
    /// [`EvalError::Undefined`] on the line through an edge outside the polygon.
    fn weights(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        check_query(x, out, self.vertices.len())?;
        let (offsets, scratch) = self.scratch(workspace);
        self.first_pass_at(x, scratch);
        if let Some(error) = self.locate(x, scratch, offsets, out).boundary_error(|v| v) {
            return Err(error);
        }
        self.raw(scratch, out)?;
        // Undo the scaling (c ~ L^alpha, numerator ~ L^2, denominator ~ L^4) and the doubled
        // areas (a factor 2, exact).
        let unit = (T::one() / self.inv_scale).powf(self.alpha - cast::<T>(2.0));
        Ok(rescale(out, unit * cast::<T>(2.0)))
    }
}

/// [`FloaterHormannKos::evaluate`] for [`LANES`] points at once, through the same passes;
/// lanes near an edge's line (so possibly on the boundary or at a pole), or not finite, are
/// handed back.
impl<T: Real> BlockKernel<T, 2> for FloaterHormannKos<T> {
    fn block_scratch_len(&self) -> usize {
        5 * self.vertices.len()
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
        if redo == ALL_LANES || scratch.len() != 5 * n {
            return ALL_LANES;
        }
        let (a, rest) = scratch.split_at_mut(n);
        let (c, rest) = rest.split_at_mut(n);
        let (b, rest) = rest.split_at_mut(n);
        let (q, w) = rest.split_at_mut(n);
        let xs = Lanes(x.map(|p| p[0] * self.inv_scale));
        let ys = Lanes(x.map(|p| p[1] * self.inv_scale));
        let near = self.first_pass(xs, ys, [&mut *a, &mut *c, &mut *b]);
        let redo = redo | near.bits();
        if redo == ALL_LANES {
            return redo;
        }
        let total = self.weight_pass([a, c, b], q, w);
        // Normalize, as `normalize` does.
        let usable = !LaneMask::from_bits(redo) & !total.eq(Lanes::zero()) & total.is_finite();
        redo | kernel::write_rows(rows, w, total, usable, normalized)
    }
}
