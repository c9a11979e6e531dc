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
#[cfg(test)]
pub(crate) use fhk::LongRows;
pub use mvc2d::MeanValue2d;
pub use mvc3d::MeanValue3d;

use crate::dual::Dual;
use crate::error::{EvalError, ShapeError};
use crate::located::{unit_coordinates, Location};
use crate::num::Num;
use crate::tolerance;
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

/// `X - P` and `|X - P|` for one polygon vertex, per point.
#[derive(Clone, Copy)]
pub(crate) struct Offset<V> {
    pub x: V,
    pub y: V,
    pub r: V,
}

/// `X - P` (scaled by `inv_scale`) and its length.
#[inline(always)]
pub(crate) fn offset<T: Real, V: Num<Scalar = T>>(
    x: V,
    y: V,
    p: &Point<T, 2>,
    inv_scale: T,
) -> Offset<V> {
    let u = (x - V::splat(p[0])) * V::splat(inv_scale);
    let w = (y - V::splat(p[1])) * V::splat(inv_scale);
    Offset {
        x: u,
        y: w,
        r: (u * u + w * w).sqrt(),
    }
}

/// `(X - P_a) . (X - P_b)`.
#[inline(always)]
pub(crate) fn dot<V: Num>(a: Offset<V>, b: Offset<V>) -> V {
    a.x * b.x + a.y * b.y
}

/// The coordinates of a point on the edge from `a` to `b` (by projection), from `da = X - P_a`
/// and `db = X - P_b`.
pub(crate) fn segment_coordinates<T: Real>(da: Offset<T>, db: Offset<T>) -> (T, T) {
    // The coordinate of a is |x - b| along the segment over its length.
    let (ex, ey) = (da.x - db.x, da.y - db.y); // b - a
    let len2 = ex * ex + ey * ey;
    let t = (da.x * ex + da.y * ey) / len2; // position of x from a towards b
    (T::one() - t, t)
}

/// Writes the coordinates of a point on edge `i` (from vertex `i` to `j`) into `out`.
pub(crate) fn edge_coordinates<T: Real>(
    out: &mut [T],
    (i, j): (usize, usize),
    (di, dj): (Offset<T>, Offset<T>),
) -> Location {
    let (li, lj) = segment_coordinates(di, dj);
    out.iter_mut().for_each(|o| *o = T::zero());
    out[i] = li;
    out[j] = lj;
    Location::Facet(i)
}

/// One homogeneous weight `w` divided by the sum `total` of all of them, with `inv = 1 /
/// total`: one multiplication, or a division where the reciprocal overflows (a subnormal sum).
#[inline(always)]
pub(crate) fn normalized<T: Real>(w: T, inv: T, total: T) -> T {
    if inv.is_finite() {
        w * inv
    } else {
        w / total
    }
}

/// Normalizes homogeneous weights by their sum; [`EvalError::Undefined`] where the sum
/// vanishes or a coordinate is not finite (a pole of the construction), never NaN.
pub(crate) fn normalize<T: Real>(out: &mut [T], total: T) -> Result<(), EvalError> {
    if total == T::zero() || !total.is_finite() {
        return Err(EvalError::Undefined);
    }
    let inv = T::one() / total;
    let mut ok = true;
    for o in out.iter_mut() {
        *o = normalized(*o, inv, total);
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

/// The per-vertex offsets of a polygon for one point, as `[x, y, r]` triples into `offsets`
/// (read with [`at`]); the vertex the point is at (a distance of zero: the unit coordinate is
/// then in `out`), or `None`.
pub(crate) fn polygon_offsets<T: Real>(
    vertices: &[Point<T, 2>],
    inv_scale: T,
    x: &Point<T, 2>,
    offsets: &mut [[T; 3]],
    out: &mut [T],
) -> Option<Location> {
    for (o, v) in offsets.iter_mut().zip(vertices) {
        let off = offset(x[0], x[1], v, inv_scale);
        *o = [off.x, off.y, off.r];
    }
    let v = offsets.iter().position(|o| o[2] == T::zero())?;
    unit_coordinates(out, v);
    Some(Location::Vertex(v))
}

/// The offset stored as the triple `[x, y, r]` (how the kernels keep them in scratch).
#[inline(always)]
pub(crate) fn at<V: Copy>(triples: &[[V; 3]], k: usize) -> Offset<V> {
    let [x, y, r] = triples[k];
    Offset { x, y, r }
}

/// The distance within which a point's gradient is taken at the same direction from the vertex
/// (in units of the polygon's size): [`tolerance::gradient_pull`], or `eps^2` for a type whose
/// range does not reach it.
pub(crate) fn pull_distance<T: Real>() -> T {
    let p = tolerance::gradient_pull::<T>();
    if p > T::zero() {
        p
    } else {
        T::default_epsilon() * T::default_epsilon()
    }
}

/// The differences `X - P_k` of a polygon's gradients, as a function of `k`: for a point
/// closer to a vertex than [`pull_distance`] (largest coordinate difference, in units
/// `1 / inv_scale`), those of the point in the same direction at that distance, taken from
/// that vertex so that they keep their digits.
pub(crate) fn gradient_differences<'a, T: Real>(
    vertices: &'a [Point<T, 2>],
    inv_scale: T,
    x: &Point<T, 2>,
) -> impl Fn(usize) -> Point<T, 2> + 'a {
    let size = |d: &Point<T, 2>| d[0].abs().max(d[1].abs()) * inv_scale;
    let (nearest, m) = vertices
        .iter()
        .enumerate()
        .map(|(k, p)| (k, size(&(x - p))))
        .fold((0, tolerance::largest_finite::<T>()), |b, c| {
            if c.1 < b.1 {
                c
            } else {
                b
            }
        });
    let pull = pull_distance::<T>();
    let pulled = (m < pull).then(|| (x - vertices[nearest]) * (pull / m));
    let x = *x;
    move |k: usize| match pulled {
        Some(d) => d + (vertices[nearest] - vertices[k]),
        None => x - vertices[k],
    }
}

/// [`quotient_gradients`] after checking `W`: [`EvalError::Undefined`] where it is zero or not
/// finite, [`EvalError::OutOfRange`] where a gradient is not finite.
pub(crate) fn normalized_gradients<T: Real, const N: usize>(
    weights: &[Dual<T, N>],
    total: Dual<T, N>,
    gradients: &mut [T],
) -> Result<(), EvalError> {
    if total.v == T::zero() || !total.v.is_finite() {
        return Err(EvalError::Undefined);
    }
    if quotient_gradients(weights, total, gradients) {
        Ok(())
    } else {
        Err(EvalError::OutOfRange)
    }
}

/// The quotient rule of [`crate::dual::quotient_rule`] for the weights `weights` and their sum
/// `total`. Whether every gradient is finite.
pub(crate) fn quotient_gradients<T: Real, const N: usize>(
    weights: &[Dual<T, N>],
    total: Dual<T, N>,
    gradients: &mut [T],
) -> bool {
    crate::dual::quotient_rule(weights.len(), |v| weights[v], total, gradients)
}
