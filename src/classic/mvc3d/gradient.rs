//! Gradients of the 3D mean value coordinates: the value path's formulas (closed form near a
//! triangle, quadrature farther away, differences rescaled far from the mesh, `W` from the sum
//! or the moment of linear precision) evaluated with dual numbers ([`Dual`]), through the same
//! generic functions ([`Smooth`]); then the quotient rule, with the largest coordinate's
//! gradient as minus the sum of the others (next to a vertex its weight's gradient is `1 / r`
//! times larger than the result, the others' terms are of the size of their results).
//!
//! Next to the mesh, three things would lose digits, and are avoided:
//! - The heights of `X` over the triangles' planes and the edges' lines (of size `h`) come from
//!   differences `P - X` and unit normals rounded to `eps` of the mesh's size: the values do not
//!   mind, but the gradients vary on the scale `h` and would lose `eps / h` (the triangles at an
//!   edge: measured `2e-17 / h` in their weights). The gradients take them from `X` exactly, in
//!   twice the working precision ([`MeanValue3d::exact_foot`]).
//! - The position of an edge's far end from the foot, as the near end's minus the edge's length,
//!   keeps an absolute accuracy of `eps` only: next to a vertex the closed form's weights of its
//!   triangles lost `1e-16 / r` that way. The gradients take both ends from their own
//!   differences.
//! - Next to a triangle's inside, an edge or a vertex, the weights of its vertices grow like
//!   `1 / h` and the quotient rule would lose `1 / h` of the digits (`2.4e-4` at `1e-12` from an
//!   edge): there the coordinates come from linear precision, in one form for the three
//!   ([`linear_precision_gradients`]), whose numerators and denominators are of the size of the
//!   coordinates.
//!
//! Measured against dual numbers over double-double of Ju, Schaefer and Warren's formula (itself
//! checked against 90-digit central differences): `1.8e-15` of `max(1, |gradient|)` from `1e-3`
//! down to `1e-14` from the triangles and the edges, `1e-13` from `1e-3` to `1e-12` from the
//! vertices (the identities to `1.1e-14` down to `1e-300`). Closer to a vertex than [`pull`]
//! (`2e-62`) the gradient is that of the point in the same direction at that distance. On a
//! triangle or at a vertex: [`EvalError::OnBoundary`] with the triangle.

use super::{
    atan_ratio, dot, node_terms, Coefficient, InPlane, MeanValue3d, Outcome, Rule, Smooth, Weigh,
};
use crate::cast;
use crate::classic::normalized_gradients;
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::lanes::Lanes;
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
    fn with_value(self, v: T) -> Self {
        Dual::new(v, self.g)
    }

    #[inline(always)]
    fn atan(self) -> Self {
        let d = T::one() / (T::one() + self.v * self.v);
        Dual::new(Smooth::atan(self.v), self.g.map(|g| g * d))
    }

    #[inline(always)]
    fn atan_ratio(self) -> Self {
        atan_ratio(self)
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

    /// [`LANES`] nodes at a time, as for a scalar ([`DualNodeSum`]).
    #[inline(always)]
    fn node_sum<S: pulp::Simd>(simd: S, rule: &Rule<T>, plane: InPlane<T, Self>) -> [Self; 3] {
        let acc = simd.vectorize(DualNodeSum { rule, plane });
        let sum = |l: Lanes<T>| (l.0[0] + l.0[1]) + (l.0[2] + l.0[3]);
        acc.map(|d| Dual::new(sum(d.v), d.g.map(sum)))
    }
}

/// The nodes' coefficients for [`LANES`] nodes side by side, multiplying duals whose values
/// and derivatives are [`Lanes`].
impl<T: Real, const N: usize> Coefficient<Dual<Lanes<T>, N>> for Lanes<T> {
    #[inline(always)]
    fn times(self, u: Dual<Lanes<T>, N>) -> Dual<Lanes<T>, N> {
        Dual::new(u.v * self, u.g.map(|g| g * self))
    }
    #[inline(always)]
    fn over(self, u: Dual<Lanes<T>, N>) -> Dual<Lanes<T>, N> {
        Dual::new(self, [Lanes::zero(); N]) / u
    }
    #[inline(always)]
    fn lift(self) -> Dual<Lanes<T>, N> {
        Dual::new(self, [Lanes::zero(); N])
    }
}

/// [`Smooth::node_sum`] for a dual number: [`LANES`] nodes at a time (`Dual<Lanes<T>, N>`), in
/// [`LANES`] partial sums added pairwise by the caller, compiled for the instruction set the
/// point's dispatch found ([`super::Weigh`]).
struct DualNodeSum<'a, T: Real, const N: usize> {
    rule: &'a Rule<T>,
    plane: InPlane<T, Dual<T, N>>,
}

impl<T: Real, const N: usize> pulp::WithSimd for DualNodeSum<'_, T, N> {
    type Output = [Dual<Lanes<T>, N>; 3];

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> [Dual<Lanes<T>, N>; 3] {
        let p = self.plane;
        let splat = |d: Dual<T, N>| Dual::new(Lanes::splat(d.v), d.g.map(Lanes::splat));
        let plane = InPlane {
            edge: Lanes::splat(p.edge),
            apex: p.apex.map(Lanes::splat),
            offset: p.offset.map(splat),
            h2: splat(p.h2),
        };
        let mut acc = [Dual::new(Lanes::zero(), [Lanes::zero(); N]); 3];
        for nodes in self.rule {
            let terms = node_terms(&plane, nodes.b, nodes.w);
            for k in 0..3 {
                acc[k] = acc[k] + terms[k];
            }
        }
        acc
    }
}

/// The distance (in units of the mesh's size) within which the gradient is that of the point
/// in the same direction at this distance: the fifth root of the smallest normal number
/// (`2e-62` in `f64`, `2e-8` in `f32`), so that no fourth power of a distance underflows (the
/// closed form divides by cubes of the distances, their derivatives by fourth powers). Next to
/// a vertex the gradient depends on the direction and changes by about the distance along the
/// ray, so the two differ by about this.
fn pull<T: Real>() -> T {
    (T::one() / largest_finite::<T>()).powf(cast::<T>(0.2))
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
        let exact = pulled.is_none().then_some(x);
        match self.arch.dispatch(Weigh {
            coords: self,
            diff,
            gradients: true,
            exact,
            diffs,
            dist,
            out: weights,
        }) {
            Outcome::Boundary(Location::Facet(facet)) => Err(EvalError::OnBoundary { facet }),
            Outcome::Boundary(Location::Vertex(v)) => Err(EvalError::OnBoundary {
                facet: self.facet_of_vertex(v),
            }),
            Outcome::Boundary(Location::Off) => Err(EvalError::Undefined),
            Outcome::OutOfRange => Err(EvalError::OutOfRange),
            Outcome::Weights { sum, ratio } => {
                if ratio == T::one() && self.near_gradients(exact, diffs, dist, weights, gradients)
                {
                    return Ok(());
                }
                let total = self.total(weights, diffs, sum, ratio);
                normalized_gradients(weights, total, gradients)
            }
        }
    }

    /// The gradients next to a triangle's inside, an edge or a vertex of the mesh (whichever
    /// is nearest, within a triangle's radius), from linear precision
    /// ([`linear_precision_gradients`]); `false` (nothing written) if none is that near.
    fn near_gradients(
        &self,
        x: Option<&Point<T, 3>>,
        diffs: &[[Dual<T, 3>; 3]],
        dist: &[Dual<T, 3>],
        weights: &[Dual<T, 3>],
        gradients: &mut [T],
    ) -> bool {
        // The nearest: (distance, triangle, what: 3 the inside, k < 3 edge k).
        let mut best: Option<(T, usize, usize)> = None;
        let mut consider = |h: T, ti: usize, what: usize| {
            if best.is_none_or(|(b, _, _)| h < b) {
                best = Some((h, ti, what));
            }
        };
        for (ti, t) in self.triangles.iter().enumerate() {
            let near = t.vertices[super::nearest(&t.vertices.map(|v| dist[v]))];
            if dot(&t.normal, &diffs[near]).v.abs() > t.radius {
                // (Farther from its plane than its radius: from its inside and edges too.)
                continue;
            }
            let foot = self.foot_at(t, x, diffs, dist);
            let (signed, delta, start) = (foot.0.v, foot.1.map(|e| e.v), foot.2.map(|e| e.v));
            let h = signed.abs();
            let inside = delta.iter().fold(largest_finite::<T>(), |m, &e| m.min(e));
            if h <= t.radius && h < inside {
                consider(h, ti, 3);
            }
            for k in 0..3 {
                let rho = Num::hypot(signed, delta[k]);
                if rho <= t.radius && start[k] < T::zero() && start[k] > -t.length[k] {
                    consider(rho, ti, k);
                }
            }
        }
        let (v, r) = dist
            .iter()
            .enumerate()
            .fold((0, largest_finite::<T>()), |b, (k, d)| {
                if d.v < b.1 {
                    (k, d.v)
                } else {
                    b
                }
            });
        let reach = self
            .triangles
            .iter()
            .filter(|t| t.vertices.contains(&v))
            .fold(T::zero(), |m, t| m.max(t.radius));
        let one = Dual::<T, 3>::splat(T::one());
        let constant =
            |p: &Point<T, 3>| -> [Dual<T, 3>; 3] { std::array::from_fn(|c| Dual::splat(p[c])) };
        match best {
            Some((h, ti, what)) if h < r || r > reach => {
                let t = &self.triangles[ti];
                let (signed, delta, _, _) = self.foot_at(t, x, diffs, dist);
                if what == 3 {
                    // The inside: b_k = delta_k / H_k, and sum_k b_k (P_k - f) = 0 with
                    // (P_k - f) . nu_j / H_j the change of b_j, so mu_k = Q . nu_k / H_k.
                    let dominant: [(usize, Dual<T, 3>, Point<T, 3>); 3] =
                        std::array::from_fn(|k| {
                            let inv = T::one() / t.height[k];
                            (t.vertices[k], delta[k].scale(inv), t.outward[k] * inv)
                        });
                    linear_precision_gradients(
                        &dominant,
                        &constant(&t.normal),
                        signed,
                        weights,
                        diffs,
                        gradients,
                    )
                } else {
                    // Edge `what` from P_i to P_j: the foot f = l_i P_i + l_j P_j with l_i =
                    // (P_j - X) . u / L, and mu_i = -mu_j = Q . u / L; f - X = s n + delta nu.
                    let k = what;
                    let (i, j) = (t.vertices[(k + 1) % 3], t.vertices[(k + 2) % 3]);
                    let inv = T::one() / t.length[k];
                    let u = &t.along[k];
                    let dominant = [
                        (i, dot(u, &diffs[j]).scale(inv), u * inv),
                        (j, -dot(u, &diffs[i]).scale(inv), u * -inv),
                    ];
                    let offset: [Dual<T, 3>; 3] = std::array::from_fn(|c| {
                        signed.scale(t.normal[c]) + delta[k].scale(t.outward[k][c])
                    });
                    let square = signed * signed + delta[k] * delta[k];
                    linear_precision_gradients(
                        &dominant, &offset, square, weights, diffs, gradients,
                    )
                }
            }
            _ if r <= reach => {
                let dominant = [(v, one, Point::<T, 3>::zeros())];
                linear_precision_gradients(
                    &dominant,
                    &diffs[v],
                    dist[v] * dist[v],
                    weights,
                    diffs,
                    gradients,
                )
            }
            _ => false,
        }
    }

    /// [`Self::foot`] for the gradients ([`Self::exact_foot`]).
    fn foot_at(
        &self,
        t: &super::Triangle<T>,
        x: Option<&Point<T, 3>>,
        diffs: &[[Dual<T, 3>; 3]],
        dist: &[Dual<T, 3>],
    ) -> super::Foot<Dual<T, 3>> {
        let a = t.vertices.map(|v| diffs[v]);
        let d = t.vertices.map(|v| dist[v]);
        self.exact_foot(t, x, &a, &d, Self::foot(t, &a, &d))
    }
}

/// The gradients from linear precision next to a face, an edge or a vertex `D` of the mesh,
/// whose weights grow like `1 / h` (`h` the distance) and would make the quotient rule lose
/// `1 / h` of the digits. With `f` the foot of `X` on `D`'s span, `l_k` its barycentric
/// coordinates there and `Q = sum_{j not in D} w_j (P_j - X)`, linear precision `sum_k w_k
/// (P_k - X) = 0` splits in the part normal to the span, `sum_{k in D} w_k = -Q . (f - X) /
/// |f - X|^2`, and the part along it, `w_k = l_k sum_{k in D} w_k + mu_k` with `sum mu_k = 0`,
/// `sum mu_k P_k = -Q` along the span (`mu_k = m_k . Q`). So, with `W` the sum of the weights and
/// `R = sum_{j not in D} w_j`,
///
/// ```text
/// lambda_k = l_k + c (mu_k - l_k R) / (c W)   (k in D),    lambda_j = c w_j / (c W)
/// c W = -Q . o + c R,   o = c (f - X) / |f - X|^2
/// ```
///
/// (`c` the signed height and `o` the unit normal next to a face, `c = |f - X|^2`, `o = f - X`
/// next to an edge or a vertex), where every numerator and denominator is of the size of the
/// coordinates and `l_k` is affine in `X`: nothing cancels. `dominant`: `(k, l_k, m_k)`.
fn linear_precision_gradients<T: Real>(
    dominant: &[(usize, Dual<T, 3>, Point<T, 3>)],
    offset: &[Dual<T, 3>; 3],
    c: Dual<T, 3>,
    weights: &[Dual<T, 3>],
    diffs: &[[Dual<T, 3>; 3]],
    gradients: &mut [T],
) -> bool {
    let mut q = [Dual::zero(); 3];
    let mut rest = Dual::zero();
    for (j, (w, a)) in weights.iter().zip(diffs).enumerate() {
        if dominant.iter().any(|d| d.0 == j) {
            continue;
        }
        for k in 0..3 {
            q[k] = q[k] + *w * a[k];
        }
        rest = rest + *w;
    }
    let total = c * rest - (q[0] * offset[0] + q[1] * offset[1] + q[2] * offset[2]);
    if total.v == T::zero() || !total.v.is_finite() {
        return false;
    }
    let mut ok = true;
    for (j, (w, row)) in weights
        .iter()
        .zip(gradients.chunks_exact_mut(3))
        .enumerate()
    {
        let lambda = match dominant.iter().find(|d| d.0 == j) {
            Some((_, l, m)) => *l + c * (dot(m, &q) - *l * rest) / total,
            None => c * *w / total,
        };
        row.copy_from_slice(&lambda.g);
        ok &= lambda.g.iter().all(|g| g.is_finite());
    }
    ok
}
