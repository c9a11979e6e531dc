//! Mean value coordinates for closed triangle meshes (Ju, Schaefer & Warren 2005).

use super::{normalize, rescale};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::shape::{power_of_two_scale, ControlShape};
use crate::{cast, Point, Real};
use std::collections::HashMap;

/// Mean value coordinates for a closed, consistently oriented triangle mesh (Ju, Schaefer &
/// Warren 2005), with their robust evaluation: per triangle, the spherical angles `theta_i`
/// from `|u_{i+1} - u_{i-1}|` (unit vectors towards the vertices), and
///
/// ```text
/// w_i += (theta_i - c_{i+1} theta_{i-1} - c_{i-1} theta_{i+1}) / (d_i sin(theta_{i+1}) s_{i-1})
/// ```
///
/// A point on a triangle gets that triangle's barycentric coordinates, a point at a vertex the
/// unit coordinate; a triangle in whose plane the point lies (outside it) contributes nothing,
/// as in the paper's pseudocode. Open meshes are rejected: the coordinates lose linear
/// precision without a closed cage.
#[derive(Clone, Debug)]
pub struct MeanValue3d<T: Real> {
    shape: ControlShape<T, 3>,
    inv_scale: T,
}

impl<T: Real> MeanValue3d<T> {
    /// Mean value coordinates of the closed mesh with these vertices and triangles. Fails as
    /// [`ControlShape::new`] does for bad input, and with [`ShapeError::UnsuitableShape`] if
    /// an edge does not have exactly two triangles, traversed in opposite directions.
    pub fn new<P: Into<Point<T, 3>>>(
        vertices: impl IntoIterator<Item = P>,
        triangles: Vec<[usize; 3]>,
    ) -> Result<Self, ShapeError> {
        let shape = ControlShape::new(vertices, triangles)?;
        let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
        for (ti, t) in shape.facets().iter().enumerate() {
            for k in 0..3 {
                let e = (t[k], t[(k + 1) % 3]);
                if directed.insert(e, ti).is_some() {
                    return Err(ShapeError::UnsuitableShape {
                        reason: format!(
                            "the mesh must be closed and consistently oriented; edge {e:?} of triangle {ti} is used twice in one direction"
                        ),
                    });
                }
            }
        }
        for (&(a, b), &ti) in &directed {
            if !directed.contains_key(&(b, a)) {
                return Err(ShapeError::UnsuitableShape {
                    reason: format!(
                        "the mesh must be closed; edge ({a}, {b}) of triangle {ti} has no opposite triangle"
                    ),
                });
            }
        }
        let scale = power_of_two_scale(shape.vertices());
        Ok(Self {
            shape,
            inv_scale: T::one() / scale,
        })
    }
    /// The mesh.
    pub fn shape(&self) -> &ControlShape<T, 3> {
        &self.shape
    }

    /// Unnormalized weights (scaled geometry) into `out`; `Err(facet)` if `out` holds boundary
    /// coordinates instead.
    fn compute(
        &self,
        x: &Point<T, 3>,
        units: &mut [Point<T, 3>],
        dist: &mut [T],
        out: &mut [T],
    ) -> Result<T, usize> {
        for ((u, d), v) in units
            .iter_mut()
            .zip(dist.iter_mut())
            .zip(self.shape.vertices())
        {
            let diff = (v - x) * self.inv_scale;
            *d = diff.norm();
            *u = if *d > T::zero() { diff / *d } else { diff };
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        if let Some(v) = dist.iter().position(|d| *d == T::zero()) {
            out[v] = T::one();
            return Err(0);
        }
        let eps = T::default_epsilon();
        let two = cast::<T>(2.0);
        for (ti, t) in self.shape.facets().iter().enumerate() {
            // On the triangle (within rounding): its barycentric coordinates.
            let p = |k: usize| self.shape.vertices()[t[k]] * self.inv_scale;
            let xs = x * self.inv_scale;
            let normal = (p(1) - p(0)).cross(&(p(2) - p(0)));
            let areas: [T; 3] = std::array::from_fn(|k| {
                (p((k + 1) % 3) - xs)
                    .cross(&(p((k + 2) % 3) - xs))
                    .dot(&normal)
            });
            let height = normal.dot(&(xs - p(0)));
            let nn = normal.norm();
            let size = (p(1) - p(0)).norm().max((p(2) - p(0)).norm());
            let on_plane = height.abs() <= cast::<T>(8.0) * eps * nn * size;
            if on_plane && areas.iter().all(|a| *a >= T::zero()) {
                let s = areas[0] + areas[1] + areas[2];
                out.iter_mut().for_each(|o| *o = T::zero());
                for k in 0..3 {
                    out[t[k]] = areas[k] / s;
                }
                return Err(ti);
            }
            let theta: [T; 3] = std::array::from_fn(|k| {
                let l = (units[t[(k + 1) % 3]] - units[t[(k + 2) % 3]]).norm();
                two * (l / two).min(T::one()).asin()
            });
            let h = (theta[0] + theta[1] + theta[2]) / two;
            let sin_t: [T; 3] = std::array::from_fn(|k| theta[k].sin());
            let c: [T; 3] = std::array::from_fn(|k| {
                two * h.sin() * (h - theta[k]).sin() / (sin_t[(k + 1) % 3] * sin_t[(k + 2) % 3])
                    - T::one()
            });
            let det = nalgebra::Matrix3::from_columns(&[units[t[0]], units[t[1]], units[t[2]]])
                .determinant();
            let sign = if det < T::zero() { -T::one() } else { T::one() };
            let s: [T; 3] =
                std::array::from_fn(|k| sign * (T::one() - c[k] * c[k]).max(T::zero()).sqrt());
            if s.iter().any(|v| v.abs() <= eps) || sin_t.iter().any(|v| *v == T::zero()) {
                continue; // x lies in the triangle's plane, outside it
            }
            for k in 0..3 {
                let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
                let num = theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1];
                out[t[k]] += num / (dist[t[k]] * sin_t[k1] * s[k2]);
            }
        }
        Ok(out.iter().fold(T::zero(), |a, b| a + *b))
    }
}

impl<T: Real> BarycentricCoordinates<T, 3> for MeanValue3d<T> {
    fn vertex_count(&self) -> usize {
        self.shape.vertices().len()
    }

    /// The coordinates at `x`; [`EvalError::Undefined`] if the weights' sum vanishes
    /// (possible for non-convex cages far from the mesh, not observed in practice).
    fn evaluate(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertex_count();
        check_query(x, out, n)?;
        let (units, dist) = workspace.buffers(n, n);
        match self.compute(x, units, dist, out) {
            Err(_) => Ok(()),
            Ok(total) => normalize(out, total),
        }
    }

    /// The weights `w_i` above, in the mesh's units; [`EvalError::OnBoundary`] on a triangle.
    fn weights(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        let n = self.vertex_count();
        check_query(x, out, n)?;
        let (units, dist) = workspace.buffers(n, n);
        match self.compute(x, units, dist, out) {
            Err(facet) => Err(EvalError::OnBoundary { facet }),
            Ok(_) => Ok(rescale(out, self.inv_scale)),
        }
    }
}
