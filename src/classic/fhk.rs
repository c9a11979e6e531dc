//! The Floater–Hormann–Kós family (Section 3 of the paper).

use super::{
    at, check_polygon, cross, dot, edge_coordinates, normalize, normalized, polygon_block,
    polygon_block_len, polygon_offsets, rescale, Offset, PolygonBlock,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::kernel::{self, run_blocks, BlockKernel};
use crate::lanes::{LaneMask, Lanes, LANES};
use crate::located::Location;
use crate::num::{Mask, Num};
use crate::power::Power;
use crate::shape::power_of_two_scale;
use crate::tolerance;
use crate::{cast, Point, Real};

mod gradient;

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
}

/// The edge from vertex `i` to `j`: whether `X` is on it (within rounding), from the offsets
/// to its ends: `|A| <= eps^2 r_i r_j` and the ends on opposite sides.
#[inline(always)]
fn on_edge<V: Num>(di: Offset<V>, dj: Offset<V>) -> V::Mask {
    let a2 = cross(di, dj);
    let tol = V::splat(tolerance::on_facet::<V::Scalar>()) * di.r * dj.r;
    a2.abs().le(tol) & dot(di, dj).lt(V::zero())
}

/// The weight `w_i` of vertex `i` from the offsets of its neighbours `p = i - 1`, `q = i + 1`
/// and the `c` of the three; and whether it is at a pole (`A_{i-1} A_i = 0`).
#[inline(always)]
fn weight<V: Num>(offsets: (Offset<V>, Offset<V>, Offset<V>), c: (V, V, V)) -> (V, V::Mask) {
    let (numerator, a_prev, a_here) = weight_terms(offsets, c);
    let den = a_prev * a_here;
    (numerator / den, den.eq(V::zero()))
}

/// The numerator `c_{i+1} A_{i-1} + c_i B_i + c_{i-1} A_i` of [`weight`] and the two areas
/// `A_{i-1}`, `A_i` of its denominator.
#[inline(always)]
fn weight_terms<V: Num>(
    (dp, di, dq): (Offset<V>, Offset<V>, Offset<V>),
    (cp, ci, cq): (V, V, V),
) -> (V, V, V) {
    let half = V::splat(cast::<V::Scalar>(0.5));
    let a_prev = half * cross(dp, di);
    let a_here = half * cross(di, dq);
    // B_i: area of (P_{i-1}, X, P_{i+1}) = cross(X - P_{i-1}, P_{i+1} - P_{i-1}) / 2, with
    // P_{i+1} - P_{i-1} = d_p - d_q.
    let e = Offset {
        x: dp.x - dq.x,
        y: dp.y - dq.y,
        r: V::zero(),
    };
    // From the nearer of P_{i-1}, P_{i+1} (the same cross product, as X - P_{i-1} and X - P_{i+1}
    // differ by a multiple of e), so that it keeps its digits next to either. Nearer by the
    // 1-norm: the block kernel keeps c_i, not r_i, in the offsets' `r`.
    let nearer = (dq.x.abs() + dq.y.abs()).lt(dp.x.abs() + dp.y.abs());
    let near = Offset {
        x: V::select(nearer, dq.x, dp.x),
        y: V::select(nearer, dq.y, dp.y),
        r: V::zero(),
    };
    let b = half * cross(near, e);
    (cq * a_prev + ci * b + cp * a_here, a_prev, a_here)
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
        Ok(Self {
            vertices,
            alpha,
            power: Power::alpha(alpha),
            inv_scale: T::one() / scale,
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
    /// boundary coordinates are then in `out`), or off the boundary.
    fn locate(&self, x: &Point<T, 2>, offsets: &mut [[T; 3]], out: &mut [T]) -> Location {
        let n = self.vertices.len();
        if let Some(vertex) = polygon_offsets(&self.vertices, self.inv_scale, x, offsets, out) {
            return vertex;
        }
        for i in 0..n {
            let j = (i + 1) % n;
            let (di, dj) = (at(offsets, i), at(offsets, j));
            if on_edge(di, dj) {
                return edge_coordinates(out, (i, j), (di, dj));
            }
        }
        Location::Off
    }

    /// The homogeneous weights (scaled geometry), into `out`; their sum. `c` is scratch for the
    /// `c_i = r_i^alpha`.
    fn raw(&self, offsets: &[[T; 3]], c: &mut [T], out: &mut [T]) -> Result<T, EvalError> {
        let n = self.vertices.len();
        for (c, o) in c.iter_mut().zip(offsets) {
            *c = o[2];
        }
        self.power.apply_each(c.iter_mut());
        let mut total = T::zero();
        for i in 0..n {
            let (p, q) = ((i + n - 1) % n, (i + 1) % n);
            let (w, pole) = weight(
                (at(offsets, p), at(offsets, i), at(offsets, q)),
                (c[p], c[i], c[q]),
            );
            if pole {
                return Err(EvalError::Undefined);
            }
            out[i] = w;
            total += w;
        }
        Ok(total)
    }

    /// Splits the workspace into the offsets (`[x, y, r]` per vertex) and the `c_i`.
    fn scratch<'a>(&self, workspace: &'a mut Workspace<T, 2>) -> (&'a mut [[T; 3]], &'a mut [T]) {
        let n = self.vertices.len();
        let (_, scalars) = workspace.buffers(0, 4 * n);
        let (offsets, c) = scalars.split_at_mut(3 * n);
        (offsets.as_chunks_mut::<3>().0, c)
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
        check_query(x, out, self.vertices.len())?;
        let (offsets, c) = self.scratch(workspace);
        if self.locate(x, offsets, out).on_boundary() {
            return Ok(());
        }
        let total = self.raw(offsets, c, out)?;
        normalize(out, total)
    }

    /// The coordinates at `x` (as [`evaluate`](Self::evaluate)) and their gradients, accurate
    /// next to the edges and vertices too; fails as `evaluate` does (at a pole), and with
    /// [`EvalError::OnBoundary`] on an edge (edge `i` runs from vertex `i` to `i + 1`) or at a
    /// vertex (the edge that starts there), where the gradient jumps.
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
        let (offsets, c) = self.scratch(workspace);
        if let Some(error) = self.locate(x, offsets, out).boundary_error(|v| v) {
            return Err(error);
        }
        self.raw(offsets, c, out)?;
        // Undo the scaling: c ~ L^alpha, numerator ~ L^2, denominator ~ L^4.
        let unit = (T::one() / self.inv_scale).powf(self.alpha - cast::<T>(2.0));
        Ok(rescale(out, unit))
    }
}

/// [`FloaterHormannKos::locate`], [`FloaterHormannKos::raw`] and the normalization for
/// [`LANES`] points at once, through the same formulas; lanes at a vertex, on an edge, at a
/// pole or not finite are handed back.
impl<T: Real> BlockKernel<T, 2> for FloaterHormannKos<T> {
    fn block_scratch_len(&self) -> usize {
        polygon_block_len(self.vertices.len())
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, 2>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [Lanes<T>],
    ) -> u32 {
        let n = self.vertices.len();
        let PolygonBlock {
            redo,
            offsets,
            rest: weights,
            at_vertex,
            ..
        } = match polygon_block(&self.vertices, self.inv_scale, x, &rows, scratch) {
            Ok(block) => block,
            Err(all) => return all,
        };
        let mut boundary = at_vertex;
        for i in 0..n {
            let j = if i + 1 < n { i + 1 } else { 0 };
            boundary = boundary | on_edge(at(offsets, i), at(offsets, j));
        }
        // The c_i replace the distances (which the weights do not use).
        self.power.apply_each(offsets.iter_mut().map(|o| &mut o[2]));
        let offsets = &*offsets;
        let mut total = Lanes::zero();
        let mut pole = LaneMask::splat(false);
        for (i, w) in weights.iter_mut().enumerate() {
            let p = if i == 0 { n - 1 } else { i - 1 };
            let q = if i + 1 < n { i + 1 } else { 0 };
            let (weight, at_pole) = weight(
                (at(offsets, p), at(offsets, i), at(offsets, q)),
                (offsets[p][2], offsets[i][2], offsets[q][2]),
            );
            pole = pole | at_pole;
            *w = weight;
            total = total + weight;
        }
        // Normalize, as `normalize` does.
        let usable = !(LaneMask::from_bits(redo) | boundary | pole)
            & !total.eq(Lanes::zero())
            & total.is_finite();
        redo | kernel::write_rows(rows, weights, total, usable, normalized)
    }
}
