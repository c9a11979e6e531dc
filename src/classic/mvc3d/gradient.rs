//! Gradients of the 3D mean value coordinates: the value path's formulas (closed form near a
//! triangle, quadrature farther away, differences rescaled far from the mesh, `W` from the sum
//! or the moment of linear precision) evaluated with dual numbers ([`Dual`]), through the same
//! generic functions ([`Smooth`]); then the quotient rule, with the largest coordinate's
//! gradient as minus the sum of the others (next to a vertex its weight's gradient is `1 / r`
//! times larger than the result, the others' terms are of the size of their results).
//!
//! Next to a triangle's inside the weights of its vertices grow like `1 / h` and the quotient
//! rule would lose `1 / h` of the digits: there the coordinates come from linear precision
//! ([`MeanValue3d::face_gradients`]), accurate at any distance. Next to an edge of the mesh and
//! next to a vertex the quotient rule still loses about `eps / h` (measured: `2.4e-16 / h` from
//! an edge, `5e-16 / r` from a vertex); closer to a vertex than `sqrt(eps)` (see [`pull`]) the
//! gradient is that of the point in the same direction at that distance, so it stays within
//! about `sqrt(eps)` there. On a triangle or at a vertex:
//! [`EvalError::OnBoundary`] with the triangle.

use super::{dot, MeanValue3d, Outcome, Smooth};
use crate::classic::quotient_gradients;
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::located::Location;
use crate::num::Num;
use crate::tolerance::largest_finite;
use crate::{Point, Real};

impl<T: Real, const N: usize> Smooth for Dual<T, N> {
    #[inline(always)]
    fn value(self) -> T {
        self.v
    }

    #[inline(always)]
    fn atan(self) -> Self {
        let d = T::one() / (T::one() + self.v * self.v);
        Dual::new(Smooth::atan(self.v), self.g.map(|g| g * d))
    }

    /// The angle of `(x, self)`; its gradient `(x dy - y dx) / (x^2 + y^2)` (zero at the
    /// origin).
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        let r = Num::hypot(self.v, x.v);
        let angle = Smooth::atan2(self.v, x.v);
        if r == T::zero() {
            return Dual::new(angle, [T::zero(); N]);
        }
        let (c, s) = (x.v / r, self.v / r);
        Dual::new(
            angle,
            std::array::from_fn(|k| (c * self.g[k] - s * x.g[k]) / r),
        )
    }
}

/// The distance (in units of the mesh's size) within which the gradient is that of the point
/// in the same direction at this distance: `sqrt(eps)`. Next to a vertex the quotient rule
/// still loses about `eps / r` here (measured: `5e-16 / r`; the weights of the vertex's
/// neighbours carry it), while the gradient changes by about `r` along the ray: so the
/// gradient is within about `sqrt(eps)` of the true one at any distance, rather than losing
/// every digit below `eps`.
fn pull<T: Real>() -> T {
    T::default_epsilon().sqrt()
}

impl<T: Real> MeanValue3d<T> {
    /// The coordinates at `x` (as `evaluate`) and their gradients (see the module).
    pub(super) fn gradients(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        use crate::BarycentricCoordinates;
        let n = self.vertex_count();
        check_gradient_query(x, out, gradients, n)?;
        self.evaluate(x, workspace, out)?;
        let vertices = self.shape.vertices();
        if let Some(v) = vertices.iter().position(|p| p == x) {
            return Err(EvalError::OnBoundary {
                facet: self.facet_of_vertex(v),
            });
        }
        // Next to a vertex, the differences of the point in the same direction at the pull
        // distance (from that vertex, so that they keep their digits).
        let (nearest, m) = vertices
            .iter()
            .enumerate()
            .map(|(k, p)| (k, (x - p).amax() * self.inv_scale))
            .fold(
                (0, largest_finite::<T>()),
                |b, c| if c.1 < b.1 { c } else { b },
            );
        let pull = pull::<T>();
        let pulled = (m < pull).then(|| (x - vertices[nearest]) * (pull / m));
        let scratch = workspace.duals(5 * n);
        let (diffs, rest) = scratch.split_at_mut(3 * n);
        let diffs = diffs.as_chunks_mut::<3>().0;
        let (dist, weights) = rest.split_at_mut(n);
        let diff = |k: usize| -> [Dual<T, 3>; 3] {
            let p = &vertices[k];
            match pulled {
                Some(d) => {
                    let base = &vertices[nearest];
                    std::array::from_fn(|c| Dual::splat(p[c] - base[c]) - Dual::variable(d[c], c))
                }
                None => std::array::from_fn(|c| Dual::splat(p[c]) - Dual::variable(x[c], c)),
            }
        };
        match self.compute(diff, true, diffs, dist, weights) {
            Outcome::Boundary(Location::Facet(facet)) => Err(EvalError::OnBoundary { facet }),
            Outcome::Boundary(Location::Vertex(v)) => Err(EvalError::OnBoundary {
                facet: self.facet_of_vertex(v),
            }),
            Outcome::Boundary(Location::Off) => Err(EvalError::Undefined),
            Outcome::OutOfRange => Err(EvalError::OutOfRange),
            Outcome::Weights { sum, ratio } => {
                if ratio == T::one() && self.face_gradients(diffs, dist, weights, gradients) {
                    return Ok(());
                }
                let total = self.total(weights, diffs, sum, ratio);
                if total.v == T::zero() || !total.v.is_finite() {
                    return Err(EvalError::Undefined);
                }
                if quotient_gradients(weights, total, gradients) {
                    Ok(())
                } else {
                    Err(EvalError::OutOfRange)
                }
            }
        }
    }

    /// The gradients next to the inside of a triangle `T` (closer to its plane than to its
    /// edges, within its radius), where the weights of its three vertices grow like `1 / h` and the quotient rule
    /// would lose `1 / h` of the digits. Linear precision, `sum_k w_k (P_k - X) = 0`, gives
    /// them from the others' (`R`, at a distance from `X`): with `Q = sum_{j in R} w_j (P_j -
    /// X)`, `s = n . (P - X)` the signed height and `b_k`, `nu_k`, `H_k` the barycentric
    /// coordinates of the foot, the outward edge normals and the heights of `T`,
    ///
    /// ```text
    /// w_k = (-(Q . n) b_k + s (nu_k . Q) / H_k) / s        (k in T)
    /// lambda_k = s w_k / (-(Q . n) + s sum_{j in R} w_j)   (every k)
    /// ```
    ///
    /// whose numerators and denominator are of the size of the coordinates, with gradients of
    /// the size of theirs. `false` (nothing written) if no triangle is that near.
    fn face_gradients(
        &self,
        diffs: &[[Dual<T, 3>; 3]],
        dist: &[Dual<T, 3>],
        weights: &mut [Dual<T, 3>],
        gradients: &mut [T],
    ) -> bool {
        let mut best: Option<(usize, T)> = None;
        for (ti, t) in self.triangles.iter().enumerate() {
            let a = t.vertices.map(|v| diffs[v]);
            let d = t.vertices.map(|v| dist[v]);
            let (signed, delta, _) = Self::foot(t, &a, &d);
            let h = signed.v.abs();
            let inside = delta.iter().fold(largest_finite::<T>(), |m, e| m.min(e.v));
            if h <= t.radius && h < inside && best.is_none_or(|(_, b)| h < b) {
                best = Some((ti, h));
            }
        }
        let Some((ti, _)) = best else {
            return false;
        };
        let t = &self.triangles[ti];
        let a = t.vertices.map(|v| diffs[v]);
        let d = t.vertices.map(|v| dist[v]);
        let (signed, delta, _) = Self::foot(t, &a, &d);
        let mut q = [Dual::zero(); 3];
        let mut rest = Dual::zero();
        for (j, (w, a)) in weights.iter().zip(diffs).enumerate() {
            if t.vertices.contains(&j) {
                continue;
            }
            for c in 0..3 {
                q[c] = q[c] + *w * a[c];
            }
            rest = rest + *w;
        }
        let qn = -dot(&t.normal, &q);
        for (j, w) in weights.iter_mut().enumerate() {
            *w = match t.vertices.iter().position(|&v| v == j) {
                Some(k) => {
                    qn * delta[k].scale(T::one() / t.height[k])
                        + signed * dot(&t.outward[k], &q).scale(T::one() / t.height[k])
                }
                None => signed * *w,
            };
        }
        let total = qn + signed * rest;
        total.v != T::zero() && quotient_gradients(weights, total, gradients)
    }
}
