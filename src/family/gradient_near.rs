//! The family's gradients next to the boundary, accurate at any distance from it.
//!
//! Near a boundary face `E` (a vertex, a ridge, a facet: the face common to every facet whose
//! `d` is small) several pairs can dominate with log-gradients of size `1 / dist`, and the
//! centred form of [`super::gradient`] would multiply them by `V_p - lambda Vol_p`, a small
//! number computed as the difference of two large ones. Here that difference is computed
//! without cancellation: with `x0` the projection of `x` onto the affine hull of `E` and `b` the
//! barycentric coordinates of `x0` in `E`,
//!
//! ```text
//! V_p^i - lambda_i Vol_p = (V_p^i - b_i Vol_p) - (lambda_i - b_i) Vol_p
//! V_p^i - b_i Vol_p      = grad V_p^i . (x - x0)                  (pairs whose simplex holds E)
//! lambda_i - b_i         = sum_p omega_p (V_p^i - b_i Vol_p) / W
//! ```
//!
//! where `x - x0` comes from dot products with an orthonormal basis of the directions across
//! `E` (so it keeps its relative accuracy however small it is), and then
//! `grad lambda_i = sum_p omega_p [u_p (V_p^i - lambda_i Vol_p) + grad V_p^i] / W` with the
//! centred log-gradients `u_p`.

use super::passes::PointData;
use super::YanSchaefer;
use crate::dual::Dual;
use crate::num::Num;
use crate::simplex::householder;
use crate::tolerance::{self, largest_finite};
use crate::{Point, Real};
use std::cmp::Ordering;

/// A boundary face that the point is next to: its vertices, the barycentric coordinates of
/// the point's projection onto its affine hull, and `x - x0` (scaled).
struct Reference<T, const N: usize> {
    vertices: Vec<usize>,
    bary: Vec<T>,
    across: [T; N],
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// Whether the point is on a facet for the gradients (not evaluated there): exactly at a
    /// vertex, or some facet's `d` at most `16 eps^2` times its distance `r` to the facet's
    /// nearest vertex (at most 1). Measured from that vertex, as [`Self::per_point_local`] does,
    /// the height of a point on the facet comes out as about `eps r`, and `d` as about
    /// `eps^2 r`; so a point `1e-300` from a vertex but at an angle to its facets is off them.
    /// The facet (a shape facet's index) if so.
    pub(super) fn on_boundary_local(&self, s: &PointData<'_, Dual<T, N>, N>) -> Option<usize> {
        let r2 = |v: usize| s.diffs[v].iter().fold(T::zero(), |a, c| a + c.v * c.v);
        if let Some(&v) = self
            .geometry
            .boundary_vertices
            .iter()
            .find(|&&v| r2(v) == T::zero())
        {
            return Some(self.facet_of_vertex(v));
        }
        let tol = tolerance::on_facet::<T>() * nalgebra::convert::<f64, T>(16.0);
        self.geometry
            .facets
            .iter()
            .zip(s.d.iter())
            .find_map(|(f, d)| {
                let r = f
                    .vertices
                    .iter()
                    .map(|&v| r2(v))
                    .fold(largest_finite::<T>(), |m, r| m.min(r))
                    .sqrt();
                (d.v <= tol * r.min(T::one())).then_some(f.source)
            })
    }

    /// The face common to the active facets with `d <= near`, nearest first, as many of them
    /// as have one (`None` if no facet is that near), with the projection of the point onto
    /// it. (Next to a vertex of a 5D cross-polytope its 16 facets are within `1e-9` and a
    /// facet without it within `1e-3`: the face is the vertex.) A facet is left out, with the
    /// farther ones, if the face it leaves is farther from the point than `1e-3` and than
    /// `1e3 d_min` (the nearest facet's `d`): the linear forms `grad V . (x - x0)` lose about
    /// `eps |x - x0| / d_min`. (Next to an edge of an open 5D cross-polytope, `1e-11` from one
    /// end, a facet `1e-3` away holding only the other end left that end as the face: `x - x0`
    /// of `0.24` against `d` of `4e-15`, and the identities were off by `1e-5`; `1e-12` off an
    /// edge of the dented cube and `3e-3` from its end, that end as the face cost `1.4e-12`.)
    fn reference(&self, s: &PointData<'_, Dual<T, N>, N>, near: T) -> Option<Reference<T, N>> {
        let mut order: Vec<usize> = (0..s.d.len()).filter(|&f| s.d[f].v <= near).collect();
        order.sort_by(|&a, &b| s.d[a].v.partial_cmp(&s.d[b].v).unwrap_or(Ordering::Equal));
        // How far the face may be from the point: `1e-3` ([`tolerance::gradient_near`]), or
        // further if the nearest facet is not much nearer than that.
        let dmin = s.d[*order.first()?].v;
        let reach = tolerance::gradient_near::<T>().max(nalgebra::convert::<f64, T>(1e3) * dmin);
        let mut best: Option<Reference<T, N>> = None;
        for f in order {
            let facet = &self.geometry.facets[f].vertices;
            let next: Vec<usize> = match &best {
                None => facet.to_vec(),
                Some(e) => e
                    .vertices
                    .iter()
                    .copied()
                    .filter(|v| facet.contains(v))
                    .collect(),
            };
            if next.is_empty() {
                break;
            }
            if best
                .as_ref()
                .is_some_and(|e| e.vertices.len() == next.len())
            {
                continue;
            }
            let candidate = self.projection(s, next);
            let away = candidate
                .across
                .iter()
                .fold(T::zero(), |a, c| a + *c * *c)
                .sqrt();
            if best.is_some() && away > reach {
                break;
            }
            best = Some(candidate);
        }
        best
    }

    /// The face with `vertices` and the projection of the point onto its affine hull.
    fn projection(
        &self,
        s: &PointData<'_, Dual<T, N>, N>,
        vertices: Vec<usize>,
    ) -> Reference<T, N> {
        let e0 = vertices[0];
        let diff0: Point<T, N> = Point::from(s.diffs[e0].map(|d| d.v));
        if vertices.len() == 1 {
            return Reference {
                vertices,
                bary: vec![T::one()],
                across: diff0.data.0[0],
            };
        }
        // An orthonormal basis of the face's directions (the first k columns of Q) and of the
        // directions across it (the others).
        let p0 = self.shape.vertices()[e0];
        let edges: Vec<Point<T, N>> = vertices[1..]
            .iter()
            .map(|&v| (self.shape.vertices()[v] - p0) * self.inv_scale)
            .collect();
        let k = edges.len();
        let qr = householder(&edges);
        let mut across = Point::<T, N>::zeros();
        for c in k..N {
            let q = qr.q.column(c);
            across += q * q.dot(&diff0);
        }
        // The projection's coordinates along the edges: R t = Q_k^T (x - p0).
        let y: Vec<T> = (0..k).map(|c| qr.q.column(c).dot(&diff0)).collect();
        let mut t = vec![T::zero(); k];
        for i in (0..k).rev() {
            let mut r = y[i];
            for j in i + 1..k {
                r -= qr.q.column(i).dot(&edges[j]) * t[j];
            }
            t[i] = r / qr.q.column(i).dot(&edges[i]);
        }
        let mut bary = vec![T::one() - t.iter().fold(T::zero(), |a, b| a + *b)];
        bary.extend(t);
        Reference {
            vertices,
            bary,
            across: across.data.0[0],
        }
    }

    /// The gradients at a point next to the boundary (see the module), from the dual
    /// per-point quantities `s`, the centred weights `(omega_p, omega_p u_p)` and `W`, into
    /// `gradients`. `false` if no face is common to the near facets (the caller then uses the
    /// centred form) or a gradient is not finite.
    // (Index loops over the coordinates k, as in the formulas.)
    #[allow(clippy::needless_range_loop)]
    pub(super) fn gradients_near(
        &self,
        s: &PointData<'_, Dual<T, N>, N>,
        weights: &[Dual<T, N>],
        total: T,
        near: T,
        gradients: &mut [T],
    ) -> bool {
        let Some(e) = self.reference(s, near) else {
            return false;
        };
        let n = self.shape.vertices().len();
        let inv_w = T::one() / total;
        let b_of = |i: usize| {
            e.vertices
                .iter()
                .position(|&v| v == i)
                .map_or(T::zero(), |k| e.bary[k])
        };
        let dot =
            |a: &Point<T, N>, b: &[T; N]| a.iter().zip(b).fold(T::zero(), |s, (x, y)| s + *x * *y);
        // Per pair: its simplex's vertices, V^j, grad V^j and V^j - b_j Vol (the linear form
        // when the simplex holds E).
        let terms = |p: &super::build::Pair<T, N>| {
            let mut out: Vec<(usize, T, [T; N], T)> = Vec::with_capacity(N + 1);
            let simplex: Vec<usize> = std::iter::once(p.apex[0])
                .chain(p.ridge_vertices[..N - 1].iter().copied())
                .chain(std::iter::once(p.apex[1]))
                .collect();
            let holds = e.vertices.iter().all(|v| simplex.contains(v));
            let facets = &self.geometry.facets;
            for (slot, &j) in simplex.iter().enumerate() {
                let (value, grad, linear) = if slot == 0 || slot == N {
                    let (coef, f) = if slot == 0 {
                        (p.apex_coef[0], p.facets[1])
                    } else {
                        (p.apex_coef[1], p.facets[0])
                    };
                    let h = s.heights[f];
                    (
                        coef * h.v,
                        h.g.map(|g| coef * g),
                        coef * dot(&facets[f].normal, &e.across),
                    )
                } else {
                    let g = &p.gradients[slot - 1];
                    let da = &s.diffs[p.apex[0]];
                    let value = g.iter().zip(da).fold(T::zero(), |a, (x, y)| a + *x * y.v);
                    let grad = std::array::from_fn(|k| {
                        g.iter()
                            .zip(da)
                            .fold(T::zero(), |a, (x, y)| a + *x * y.g[k])
                    });
                    (value, grad, dot(g, &e.across))
                };
                let delta = if holds {
                    linear
                } else {
                    value - b_of(j) * p.volume_weight
                };
                out.push((j, value, grad, delta));
            }
            out
        };
        let pairs: Vec<_> = self.geometry.pairs.iter().map(terms).collect();
        // lambda - b, accurately.
        let mut dl = vec![T::zero(); n];
        for ((p, w), t) in self.geometry.pairs.iter().zip(weights).zip(&pairs) {
            for &(j, _, _, delta) in t {
                dl[j] += w.v * delta;
            }
            for (k, &v) in e.vertices.iter().enumerate() {
                if !t.iter().any(|(j, ..)| *j == v) {
                    dl[v] -= w.v * p.volume_weight * e.bary[k];
                }
            }
        }
        dl.iter_mut().for_each(|d| *d *= inv_w);
        // The gradient sums: over the pairs holding each vertex, and the rest through
        // U = sum omega u Vol (for the vertices of E, the pairs without them directly).
        let mut g = vec![[T::zero(); N]; n];
        let mut held = vec![[T::zero(); N]; n];
        let mut u_all = [T::zero(); N];
        let mut without = vec![[T::zero(); N]; e.vertices.len()];
        for ((p, w), t) in self.geometry.pairs.iter().zip(weights).zip(&pairs) {
            let vol = p.volume_weight;
            for k in 0..N {
                u_all[k] += w.g[k] * vol;
            }
            for &(j, _, grad, delta) in t {
                let m = delta - dl[j] * vol;
                for k in 0..N {
                    g[j][k] += w.g[k] * m + w.v * grad[k];
                    held[j][k] += w.g[k] * vol;
                }
            }
            for (slot, &v) in e.vertices.iter().enumerate() {
                if !t.iter().any(|(j, ..)| *j == v) {
                    for k in 0..N {
                        without[slot][k] += w.g[k] * vol;
                    }
                }
            }
        }
        let mut ok = true;
        for i in 0..n {
            let rest: [T; N] = match e.vertices.iter().position(|&v| v == i) {
                // lambda_i (the pairs without i are not the dominant ones: a direct sum).
                Some(slot) => {
                    let lambda = e.bary[slot] + dl[i];
                    without[slot].map(|u| lambda * u)
                }
                None => std::array::from_fn(|k| dl[i] * (u_all[k] - held[i][k])),
            };
            for k in 0..N {
                let v = (g[i][k] - rest[k]) * inv_w;
                gradients[i * N + k] = v;
                ok &= v.is_finite();
            }
        }
        ok
    }
}
