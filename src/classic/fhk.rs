//! The Floater–Hormann–Kós family (Section 3 of the paper).

use super::{
    check_polygon, cross2, normalize, polygon_block, rescale, segment_coordinates, PolygonBlock,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::lanes::{self, BlockKernel, Lanes, LANES};
use crate::shape::power_of_two_scale;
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
    inv_scale: T,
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
            let c = cross2(&b, &a);
            let tol = T::default_epsilon() * cast::<T>(16.0) * a.norm() * b.norm();
            if c.abs() <= tol || (sign != T::zero() && c.signum() != sign) {
                return Err(ShapeError::UnsuitableShape {
                    reason: format!("the polygon must be strictly convex; corner {i} is not"),
                });
            }
            sign = c.signum();
            turning += c.atan2(-a.dot(&b));
        }
        if (turning.abs() - T::two_pi()).abs() > cast::<T>(1e-6) {
            return Err(ShapeError::UnsuitableShape {
                reason: "the polygon must be strictly convex; it winds more than once".into(),
            });
        }
        Ok(Self {
            vertices,
            alpha,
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

    /// Replaces each distance `r` by `c = r^alpha` (exactly 1 for Wachspress). The test on
    /// `alpha` is outside the loop: inside, the compiler may evaluate `powf` for both branches.
    #[inline(always)]
    fn weights_from_distances<'a>(&self, c: impl Iterator<Item = &'a mut T>)
    where
        T: 'a,
    {
        if self.alpha == T::zero() {
            c.for_each(|c| *c = T::one());
        } else {
            c.for_each(|c| *c = c.powf(self.alpha));
        }
    }

    /// Fills the differences; returns the boundary answer if `x` is at a vertex or on an edge.
    fn boundary(&self, diffs: &mut [Point<T, 2>], x: &Point<T, 2>, out: &mut [T]) -> Option<()> {
        let n = self.vertices.len();
        for (d, v) in diffs.iter_mut().zip(&self.vertices) {
            *d = (x - v) * self.inv_scale;
        }
        if let Some(v) = diffs
            .iter()
            .position(|d| d[0] == T::zero() && d[1] == T::zero())
        {
            out.iter_mut().for_each(|o| *o = T::zero());
            out[v] = T::one();
            return Some(());
        }
        for i in 0..n {
            let j = (i + 1) % n;
            let (da, db) = (&diffs[i], &diffs[j]);
            let a2 = cross2(da, db);
            let tol = T::default_epsilon() * T::default_epsilon() * da.norm() * db.norm();
            if a2.abs() <= tol && da.dot(db) < T::zero() {
                let (li, lj) = segment_coordinates(da, db);
                out.iter_mut().for_each(|o| *o = T::zero());
                out[i] = li;
                out[j] = lj;
                return Some(());
            }
        }
        None
    }

    /// The homogeneous weights (scaled geometry), into `out`; their sum. `c` is scratch for the
    /// `c_i = r_i^alpha`.
    fn raw(&self, diffs: &[Point<T, 2>], c: &mut [T], out: &mut [T]) -> Result<T, EvalError> {
        let n = self.vertices.len();
        let half = cast::<T>(0.5);
        for (c, d) in c.iter_mut().zip(diffs) {
            *c = d.norm();
        }
        self.weights_from_distances(c.iter_mut());
        let c = |i: usize| c[i];
        let mut total = T::zero();
        for i in 0..n {
            let (p, q) = ((i + n - 1) % n, (i + 1) % n);
            let a_prev = half * cross2(&diffs[p], &diffs[i]);
            let a_here = half * cross2(&diffs[i], &diffs[q]);
            // B_i: area of (P_{i-1}, X, P_{i+1}) = cross(P_{i+1} - P_{i-1}, X - P_{i-1}) / 2.
            let e = diffs[p] - diffs[q]; // P_{i+1} - P_{i-1}
            let b = half * cross2(&diffs[p], &e);
            let den = a_prev * a_here;
            if den == T::zero() {
                return Err(EvalError::Undefined);
            }
            out[i] = (c(q) * a_prev + c(i) * b + c(p) * a_here) / den;
            total += out[i];
        }
        Ok(total)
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
        let (diffs, c) = workspace.buffers(self.vertices.len(), self.vertices.len());
        if self.boundary(diffs, x, out).is_some() {
            return Ok(());
        }
        let total = self.raw(diffs, c, out)?;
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
        lanes::evaluate_rows(self, self, points, workspace, out)
    }

    /// The weights `w_i` above, in the polygon's units. [`EvalError::OnBoundary`] on an edge or
    /// at a vertex, [`EvalError::Undefined`] on the line through an edge outside the polygon.
    fn weights(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        check_query(x, out, self.vertices.len())?;
        let (diffs, c) = workspace.buffers(self.vertices.len(), self.vertices.len());
        if self.boundary(diffs, x, out).is_some() {
            let facet = out.iter().position(|o| *o != T::zero()).unwrap_or(0);
            return Err(EvalError::OnBoundary { facet });
        }
        self.raw(diffs, c, out)?;
        // Undo the scaling: c ~ L^alpha, numerator ~ L^2, denominator ~ L^4.
        let unit = (T::one() / self.inv_scale).powf(self.alpha - cast::<T>(2.0));
        Ok(rescale(out, unit))
    }
}

/// [`FloaterHormannKos::boundary`], [`FloaterHormannKos::raw`] and the normalization for
/// [`LANES`] points at once, with the same operations in the same order in every lane; lanes at
/// a vertex, on an edge, at a pole or not finite are handed back.
impl<T: Real> BlockKernel<T, 2> for FloaterHormannKos<T> {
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
        // (A zero distance flags the lanes at a vertex, and a few more where it underflows.)
        let PolygonBlock {
            redo,
            dx,
            dy,
            radii: c,
            rest: weights,
            at_vertex: mut boundary,
            ..
        } = match polygon_block(&self.vertices, self.inv_scale, x, &rows, scratch) {
            Ok(block) => block,
            Err(all) => return all,
        };
        // On an edge (as `boundary`): the edge's barycentric coordinates, by the one-point path.
        // `c` holds the distances |X - P_k| for now.
        let eps2 = Lanes::splat(T::default_epsilon() * T::default_epsilon());
        for i in 0..n {
            let j = if i + 1 < n { i + 1 } else { 0 };
            let a2 = cross(dx, dy, i, j);
            let tol = eps2 * Lanes(c[i]) * Lanes(c[j]);
            let dot = Lanes(dx[i]) * Lanes(dx[j]) + Lanes(dy[i]) * Lanes(dy[j]);
            for (k, b) in boundary.iter_mut().enumerate() {
                *b |= a2.0[k].abs() <= tol.0[k] && dot.0[k] < T::zero();
            }
        }
        self.weights_from_distances(c.iter_mut().flatten());
        let c = &*c;
        let half = Lanes::splat(cast::<T>(0.5));
        let mut total = Lanes::splat(T::zero());
        let mut pole = [false; LANES];
        for (i, w) in weights.iter_mut().enumerate() {
            let p = if i == 0 { n - 1 } else { i - 1 };
            let q = if i + 1 < n { i + 1 } else { 0 };
            let a_prev = half * cross(dx, dy, p, i);
            let a_here = half * cross(dx, dy, i, q);
            // e = P_{i+1} - P_{i-1} = d_p - d_q; B_i = cross(d_p, e) / 2.
            let (ex, ey) = (Lanes(dx[p]) - Lanes(dx[q]), Lanes(dy[p]) - Lanes(dy[q]));
            let b = half * (Lanes(dx[p]) * ey - Lanes(dy[p]) * ex);
            let den = a_prev * a_here;
            for (k, pole) in pole.iter_mut().enumerate() {
                *pole |= den.0[k] == T::zero();
            }
            let weight = (Lanes(c[q]) * a_prev + Lanes(c[i]) * b + Lanes(c[p]) * a_here) / den;
            *w = weight.0;
            total = total + weight;
        }
        // Normalize, as `normalize` does.
        let usable = std::array::from_fn(|i| {
            let total = total.0[i];
            redo & (1 << i) == 0
                && !boundary[i]
                && !pole[i]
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

/// `(X - P_a) x (X - P_b)` per lane, as `cross2`.
#[inline(always)]
fn cross<T: Real>(dx: &[[T; LANES]], dy: &[[T; LANES]], a: usize, b: usize) -> Lanes<T> {
    Lanes(dx[a]) * Lanes(dy[b]) - Lanes(dy[a]) * Lanes(dx[b])
}
