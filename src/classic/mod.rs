//! The classic coordinates that the paper compares with, behind the same
//! [`BarycentricCoordinates`](crate::BarycentricCoordinates) interface:
//! - [`FloaterHormannKos`]: the 2D family of Section 3 for strictly convex polygons
//!   (Wachspress, mean value and discrete harmonic as named constructors);
//! - [`MeanValue2d`]: mean value coordinates for any simple polygon, on the whole plane
//!   (Hormann & Floater 2006);
//! - [`MeanValue3d`]: mean value coordinates for closed triangle meshes (Ju, Schaefer & Warren
//!   2005).

mod fhk;
mod mvc2d;
mod mvc3d;

pub use fhk::FloaterHormannKos;
pub use mvc2d::MeanValue2d;
pub use mvc3d::MeanValue3d;

use crate::error::{EvalError, ShapeError};
use crate::lanes::{self, Lanes, LANES};
use crate::{Point, Real};

/// Checks a closed polygon's vertices: at least three, finite, no zero-length edge.
pub(crate) fn check_polygon<T: Real>(v: &[Point<T, 2>]) -> Result<(), ShapeError> {
    if v.len() < 3 {
        return Err(ShapeError::UnsuitableShape {
            reason: format!("a polygon needs at least 3 vertices, got {}", v.len()),
        });
    }
    for (i, p) in v.iter().enumerate() {
        if p.iter().any(|c| !c.is_finite()) {
            return Err(ShapeError::NonFiniteVertex { vertex: i });
        }
    }
    for i in 0..v.len() {
        if v[i] == v[(i + 1) % v.len()] {
            return Err(ShapeError::DegenerateFacet { facet: i });
        }
    }
    Ok(())
}

/// `(a - x) x (b - x)`, the doubled signed area of the triangle `(x, a, b)`.
#[inline]
pub(crate) fn cross2<T: Real>(a: &Point<T, 2>, b: &Point<T, 2>) -> T {
    a[0] * b[1] - a[1] * b[0]
}

/// Barycentric coordinates of `x` on the segment from `a` to `b` (by projection).
pub(crate) fn segment_coordinates<T: Real>(da: &Point<T, 2>, db: &Point<T, 2>) -> (T, T) {
    // da = x - a, db = x - b; the coordinate of a is |x - b| along the segment over its length.
    let e = da - db; // b - a
    let len2 = e.norm_squared();
    let t = da.dot(&e) / len2; // position of x from a towards b
    (T::one() - t, t)
}

/// Normalizes homogeneous weights by their sum; [`EvalError::Undefined`] where the sum
/// vanishes or a coordinate is not finite (a pole of the construction), never NaN.
pub(crate) fn normalize<T: Real>(out: &mut [T], total: T) -> Result<(), EvalError> {
    if total == T::zero() || !total.is_finite() {
        return Err(EvalError::Undefined);
    }
    // One division; a subnormal sum (whose reciprocal overflows) divides instead.
    let inv = T::one() / total;
    let mut ok = true;
    for o in out.iter_mut() {
        *o = if inv.is_finite() {
            *o * inv
        } else {
            *o / total
        };
        ok &= o.is_finite();
    }
    if ok {
        Ok(())
    } else {
        Err(EvalError::Undefined)
    }
}

/// Multiplies the weights by `unit` (undoing the geometry's scaling) and returns their sum.
pub(crate) fn rescale<T: Real>(out: &mut [T], unit: T) -> T {
    let mut total = T::zero();
    for o in out.iter_mut() {
        *o *= unit;
        total += *o;
    }
    total
}

/// What a polygon's block kernel starts from: per vertex `X - P_k` (scaled) and `|X - P_k|` for
/// each lane's point, computed as the one-point paths compute them, `n` lanes of scratch for the
/// rest, the smallest distance, the lanes at a vertex (a distance of zero) and the lanes that
/// cannot be taken at all ([`lanes::unusable_lanes`]).
pub(crate) struct PolygonBlock<'a, T> {
    pub redo: u32,
    pub dx: &'a [[T; LANES]],
    pub dy: &'a [[T; LANES]],
    pub radii: &'a mut [[T; LANES]],
    pub rest: &'a mut [[T; LANES]],
    pub rmin: Lanes<T>,
    pub at_vertex: [bool; LANES],
}

/// The first pass of a polygon's block kernel over `scratch` (`4 n` lanes); `Err` with every
/// lane when there is nothing the kernel can do.
#[inline(always)]
pub(crate) fn polygon_block<'a, T: Real>(
    vertices: &[Point<T, 2>],
    inv_scale: T,
    x: &[Point<T, 2>; LANES],
    rows: &[&mut [T]; LANES],
    scratch: &'a mut [[T; LANES]],
) -> Result<PolygonBlock<'a, T>, u32> {
    let n = vertices.len();
    let redo = lanes::unusable_lanes(x, rows, n);
    if redo == (1 << LANES) - 1 || scratch.len() != 4 * n || n < 3 {
        return Err((1 << LANES) - 1);
    }
    let (dx, rest) = scratch.split_at_mut(n);
    let (dy, rest) = rest.split_at_mut(n);
    let (radii, rest) = rest.split_at_mut(n);
    let mut rmin = Lanes::splat(T::max_value().unwrap_or(T::one()));
    let mut at_vertex = [false; LANES];
    for (((v, dx), dy), r) in vertices
        .iter()
        .zip(dx.iter_mut())
        .zip(dy.iter_mut())
        .zip(radii.iter_mut())
    {
        let u = Lanes(std::array::from_fn(|i| (x[i][0] - v[0]) * inv_scale));
        let w = Lanes(std::array::from_fn(|i| (x[i][1] - v[1]) * inv_scale));
        let len = (u * u + w * w).sqrt();
        rmin = rmin.min(len);
        for (a, l) in at_vertex.iter_mut().zip(len.0) {
            *a |= l == T::zero();
        }
        (*dx, *dy, *r) = (u.0, w.0, len.0);
    }
    Ok(PolygonBlock {
        redo,
        dx,
        dy,
        radii,
        rest,
        rmin,
        at_vertex,
    })
}
