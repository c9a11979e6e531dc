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
