//! Mean value coordinates for closed triangle meshes (Ju, Schaefer & Warren 2005).

use super::{normalize, rescale};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::located::{unit_coordinates, Location};
use crate::shape::{power_of_two_scale, ControlShape};
use crate::tolerance;
use crate::{cast, Point, Real};
use std::collections::HashMap;

/// Mean value coordinates for a closed, consistently oriented triangle mesh (Ju, Schaefer &
/// Warren 2005). Per triangle, with `a_k = P_k - X`, the integral of the unit normal over the
/// triangle's projection on the unit sphere around `X` is `m = 1/2 sum_k theta_k n_k`
/// (`theta_k` the angle the edge opposite `k` subtends, `n_k` the unit normal of the plane
/// through `X` and that edge); writing `m = sum_k lambda_k a_k / |a_k|` gives the weights
///
/// ```text
/// w_k += lambda_k / |a_k| = ((a_{k+1} x a_{k+2}) . m) / det(a_0, a_1, a_2)
/// ```
///
/// The cross products are taken against the exact edge vectors
/// (`a_{k+1} x a_{k+2} = a_{k+1} x (P_{k+2} - P_{k+1})`), the angles with `atan2`, and the
/// determinant from the triangle's normal, so nothing cancels far from the mesh (unlike the
/// `sqrt(1 - c^2)` of the paper's pseudocode). As in the paper's robust treatment, a point on a
/// triangle gets that triangle's barycentric coordinates, a point at a vertex the unit
/// coordinate, and a triangle in whose plane the point lies (outside it) contributes nothing.
/// Open meshes are rejected: the coordinates lose linear precision without a closed cage.
#[derive(Clone, Debug)]
pub struct MeanValue3d<T: Real> {
    shape: ControlShape<T, 3>,
    triangles: Vec<Triangle<T>>,
    inv_scale: T,
}

/// A triangle's precomputed geometry (scaled to unit size).
#[derive(Clone, Debug)]
struct Triangle<T: Real> {
    vertices: [usize; 3],
    /// `edges[k] = p_{k+2} - p_{k+1}`: the edge opposite vertex `k`.
    edges: [Point<T, 3>; 3],
    /// `(p_1 - p_0) x (p_2 - p_0)`.
    normal: Point<T, 3>,
    /// Below this `|det|` a point is in the triangle's plane (within rounding).
    on_plane: T,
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
        let inv_scale = T::one() / scale;
        let triangles = shape
            .facets()
            .iter()
            .map(|&vertices| {
                let p = vertices.map(|v| shape.vertices()[v] * inv_scale);
                let edges = std::array::from_fn(|k| p[(k + 2) % 3] - p[(k + 1) % 3]);
                let normal = (p[1] - p[0]).cross(&(p[2] - p[0]));
                let size = (p[1] - p[0]).norm().max((p[2] - p[0]).norm());
                Triangle {
                    vertices,
                    edges,
                    normal,
                    on_plane: tolerance::on_plane::<T>() * normal.norm() * size,
                }
            })
            .collect();
        Ok(Self {
            shape,
            triangles,
            inv_scale,
        })
    }
    /// The mesh.
    pub fn shape(&self) -> &ControlShape<T, 3> {
        &self.shape
    }

    /// The first triangle that has vertex `v` (every vertex of a closed mesh has one).
    fn facet_of_vertex(&self, v: usize) -> usize {
        self.shape
            .facets()
            .iter()
            .position(|t| t.contains(&v))
            .unwrap_or(0)
    }

    /// Unnormalized weights (scaled geometry) into `out` and their sum, or the boundary
    /// coordinates in `out` and where the point is (at a vertex or on a triangle).
    fn compute(
        &self,
        x: &Point<T, 3>,
        diffs: &mut [Point<T, 3>],
        dist: &mut [T],
        out: &mut [T],
    ) -> Result<T, Location> {
        for ((a, d), v) in diffs
            .iter_mut()
            .zip(dist.iter_mut())
            .zip(self.shape.vertices())
        {
            *a = (v - x) * self.inv_scale;
            *d = a.norm();
        }
        if let Some(v) = dist.iter().position(|d| *d == T::zero()) {
            unit_coordinates(out, v);
            return Err(Location::Vertex(v));
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        let half = cast::<T>(0.5);
        for (ti, t) in self.triangles.iter().enumerate() {
            let a = t.vertices.map(|v| diffs[v]);
            // c_k = a_{k+1} x a_{k+2}, computed against the exact edge: no cancellation far away.
            let c: [Point<T, 3>; 3] = std::array::from_fn(|k| a[(k + 1) % 3].cross(&t.edges[k]));
            // det(a_0, a_1, a_2) = a_0 . ((p_1 - p_0) x (p_2 - p_0)).
            let det = t.normal.dot(&a[0]);
            if det.abs() <= t.on_plane {
                if c.iter().all(|ck| ck.dot(&t.normal) >= T::zero()) {
                    // On the triangle (within rounding): its barycentric coordinates.
                    let areas = c.map(|ck| ck.dot(&t.normal));
                    let s = areas[0] + areas[1] + areas[2];
                    out.iter_mut().for_each(|o| *o = T::zero());
                    for k in 0..3 {
                        out[t.vertices[k]] = areas[k] / s;
                    }
                    return Err(Location::Facet(ti));
                }
                continue; // in the triangle's plane, outside it: no contribution
            }
            // m: the integral of the unit normal over the spherical triangle,
            // 1/2 sum_k theta_k n_k with theta_k the angle subtended by edge k.
            let mut m = Point::<T, 3>::zeros();
            for k in 0..3 {
                let len = c[k].norm();
                if len > T::zero() {
                    let theta = len.atan2(a[(k + 1) % 3].dot(&a[(k + 2) % 3]));
                    m += c[k] * (half * theta / len);
                }
            }
            // m = sum_k lambda_k u_k, lambda_k = (n_k . m) / (n_k . u_k); w_k = lambda_k / d_k.
            for k in 0..3 {
                out[t.vertices[k]] += c[k].dot(&m) / det;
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
        let (diffs, dist) = workspace.buffers(n, n);
        match self.compute(x, diffs, dist, out) {
            Err(_) => Ok(()),
            Ok(total) => normalize(out, total),
        }
    }

    /// The weights `w_i` above, in the mesh's units; [`EvalError::OnBoundary`] on a triangle
    /// (or at a vertex: the first triangle that has it).
    fn weights(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        let n = self.vertex_count();
        check_query(x, out, n)?;
        let (diffs, dist) = workspace.buffers(n, n);
        match self.compute(x, diffs, dist, out) {
            Err(location) => Err(location
                .boundary_error(|v| self.facet_of_vertex(v))
                .unwrap_or(EvalError::Undefined)),
            Ok(_) => Ok(rescale(out, self.inv_scale)),
        }
    }
}
