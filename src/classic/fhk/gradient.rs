//! Gradients of the Floater–Hormann–Kós coordinates: the value path's formulas ([`weight_terms`],
//! the `c_i = r_i^alpha` of [`crate::power::Power`]) with dual numbers ([`Dual`]), normalized in
//! a form that stays accurate next to the boundary.
//!
//! Next to edge `m` (where `A_m`, the area of `(X, P_m, P_{m+1})`, vanishes) the weights of its
//! two vertices grow like `1 / A_m`, next to a vertex like `1 / (A_{m-1} A_m)`, and the quotient
//! rule would lose that factor of the digits; so every weight `num_k / (A_{k-1} A_k)` is
//! multiplied by `A_m A_m'` (the smallest `|A_m|` and the smaller of its neighbours), with the
//! areas that the two products share cancelled rather than divided. Next to a vertex one
//! coordinate is near 1 with a weight whose gradient can still be large: the others come from
//! the quotient rule (each term of their size) and it from `sum_i grad lambda_i = 0`. Closer to a
//! vertex than [`crate::tolerance::gradient_pull`] the gradient is that of the point in the
//! same direction at that distance. On an edge or at a vertex: [`EvalError::OnBoundary`].

use super::{on_edge, weight_terms, FloaterHormannKos};
use crate::classic::{at, pull_distance, quotient_gradients, Offset};
use crate::coordinates::{check_gradient_query, Workspace};
use crate::dual::Dual;
use crate::error::EvalError;
use crate::num::Num;
use crate::tolerance::largest_finite;
use crate::{Point, Real};

type D2<T> = Dual<T, 2>;

impl<T: Real> FloaterHormannKos<T> {
    /// The coordinates at `x` (as `evaluate`) and their gradients (see the module).
    pub(super) fn gradients(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        use crate::BarycentricCoordinates;
        let n = self.vertices.len();
        check_gradient_query(x, out, gradients, n)?;
        self.evaluate(x, workspace, out)?;
        if let Some(v) = self.vertices.iter().position(|p| p == x) {
            return Err(EvalError::OnBoundary { facet: v });
        }
        let (offsets, _) = self.scratch(workspace);
        // The offsets, from the point in the same direction at the pull distance next to a
        // vertex (measured from it, so that they keep their digits).
        let (nearest, m) = self
            .vertices
            .iter()
            .enumerate()
            .map(|(k, p)| (k, (x - p).amax() * self.inv_scale))
            .fold(
                (0, largest_finite::<T>()),
                |b, c| if c.1 < b.1 { c } else { b },
            );
        let pull = pull_distance::<T>();
        let pulled = (m < pull).then(|| (x - self.vertices[nearest]) * (pull / m));
        let diff = |k: usize| match pulled {
            Some(d) => d + (self.vertices[nearest] - self.vertices[k]),
            None => x - self.vertices[k],
        };
        for (k, o) in offsets.iter_mut().enumerate() {
            let d = diff(k) * self.inv_scale;
            *o = [d[0], d[1], d.norm()];
        }
        for i in 0..n {
            let j = (i + 1) % n;
            if on_edge(at(offsets, i), at(offsets, j)) {
                return Err(EvalError::OnBoundary { facet: i });
            }
        }
        let scratch = workspace.duals(6 * n);
        let (duals, rest) = scratch.split_at_mut(3 * n);
        let (duals, _) = duals.as_chunks_mut::<3>();
        let (c, rest) = rest.split_at_mut(n);
        let (weights, areas) = rest.split_at_mut(n);
        let inv = self.inv_scale;
        for (k, (o, ck)) in duals.iter_mut().zip(c.iter_mut()).enumerate() {
            let d = diff(k);
            let dx = D2::new(d[0] * inv, [inv, T::zero()]);
            let dy = D2::new(d[1] * inv, [T::zero(), inv]);
            let r = (dx * dx + dy * dy).sqrt();
            *ck = self.power.apply(r);
            *o = [dx, dy, r];
        }
        let offset = |k: usize| -> Offset<D2<T>> { at(duals, k) };
        // Numerators and areas (A_{i-1} of vertex i is A_i of vertex i - 1).
        let mut m = 0;
        for i in 0..n {
            let (p, q) = ((i + n - 1) % n, (i + 1) % n);
            let (num, _, a_here) =
                weight_terms((offset(p), offset(i), offset(q)), (c[p], c[i], c[q]));
            if a_here.v == T::zero() {
                return Err(EvalError::Undefined);
            }
            if a_here.v.abs() < areas[m].v.abs() || i == 0 {
                m = i;
            }
            (weights[i], areas[i]) = (num, a_here);
        }
        // The weights times S = A_m A_m' (m' the neighbour of m with the smaller area): each
        // w_k = num_k / (A_{k-1} A_k) with the areas the two products share cancelled.
        let m2 = if areas[(m + n - 1) % n].v.abs() < areas[(m + 1) % n].v.abs() {
            (m + n - 1) % n
        } else {
            (m + 1) % n
        };
        let scale = [m, m2];
        for (k, w) in weights.iter_mut().enumerate() {
            let den = [(k + n - 1) % n, k];
            let mut value = *w;
            for &i in scale.iter().filter(|i| !den.contains(i)) {
                value = value * areas[i];
            }
            for &i in den.iter().filter(|i| !scale.contains(i)) {
                value = value / areas[i];
            }
            *w = value;
        }
        let total = weights.iter().fold(D2::zero(), |s, w| s + *w);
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
