//! The Yan–Schaefer family of barycentric coordinates (Sections 4, 5 and 6 of the paper).
//!
//! For a query point `X`, every non-flat pair `p` of facets `f1 = r + {a}`, `f2 = r + {b}`
//! contributes its N-simplex `S_p = (a, r..., b)`:
//!
//! ```text
//! omega_p = c_p(X) sin(phi_p) / (d_f1(X) d_f2(X))^beta
//! w_P     = sum over pairs p containing P of omega_p V_p^j(P)(X)
//! lambda  = w / W,   W = sum_P w_P = sum_p omega_p Vol(S_p) > 0
//! ```
//!
//! where `V_p^j` is the signed volume of `S_p` with its `j`-th vertex replaced by `X` (Eq. 8),
//! `sin(phi_p)` the kappa-free dihedral sine ([`crate::simplex::kappa_free_sine`]) and `d_f`
//! the function of Eq. 4/12 that vanishes exactly on the facet `f`.
//!
//! The module, by idea:
//! - [`weighting`]: the weight function `c` ([`Weighting`], and its classified form);
//! - [`build`]: what is precomputed per ridge, facet and pair;
//! - [`formulas`]: the per-point formulas (`d`, the pair weight, the accumulation), generic
//!   over the number type;
//! - [`passes`]: the per-point quantities and the sweep over the pairs, generic over the
//!   number type;
//! - [`eval`]: the one-point evaluation (boundary, rescaling, log-domain fallback, raw weights);
//! - [`block`]: the same for four points at a time;
//! - [`planar`]: the 2D fast paths.
//!
//! Numerics, in brief (the book's chapter 7 has the details):
//! - geometry is scaled by a power of two to unit size (no rounding), so nothing depends on the
//!   units of the input;
//! - `d_f` is evaluated as `sum_i k_i (rho_i - u_i)`, with `rho_i - u_i` rewritten as
//!   `h^2 / (rho_i + u_i)` when `u_i > 0`: no cancellation near the facet, never zero or negative
//!   off it;
//! - `V_p^j` comes from precomputed cofactor vectors (ridge vertices) and facet heights (the two
//!   apexes), so nearly flat pairs stay well conditioned;
//! - the weights are rescaled by the largest `1 / (d1 d2)` before normalizing (and, should
//!   that still underflow or overflow, recomputed in the log domain), so nothing overflows or
//!   underflows, in `f32` too;
//! - on a facet (`d_f` below `eps^2` of the shape's size) the facet's barycentric coordinates are
//!   returned, and at a vertex the unit coordinate.

mod block;
mod build;
mod eval;
mod formulas;
mod gradient;
mod gradient_near;
mod passes;
pub(crate) mod planar;
mod weighting;

pub use weighting::Weighting;

use self::build::{Geometry, Pair};
use self::planar::{CornerInput, CornerWeight, LongRing, Planar, PlanarParams, Ring};
use self::weighting::PairC;
use crate::coordinates::{
    check_gradient_query, check_query, evaluate_each, BarycentricCoordinates, Workspace,
};
use crate::error::{EvalError, ShapeError};
use crate::kernel::{self, run_blocks, run_gradient_blocks};
use crate::lanes::{LANES, WIDE};
use crate::power::Power;
use crate::shape::{power_of_two_scale, ControlShape};
use crate::tolerance;
use crate::{Point, Real};

/// Which evaluation a shape takes (chosen once, at construction).
#[derive(Clone, Debug)]
pub(crate) enum FastPath<T> {
    /// The generic N-dimensional evaluation.
    Generic,
    /// The 2D fast path for any shape (beta in {1, 2}, c in {1, r, r^2}).
    Planar(Planar<T>),
    /// Its closed-polygon variant (every corner of `0..n` active, in order).
    Ring(Ring<T>),
}

/// The Yan–Schaefer family of barycentric coordinates over a [`ControlShape`], for a fall-off
/// exponent `beta >= 1` and a weight function `c` ([`Weighting`]).
///
/// Construction does all the work that does not depend on the query point (volumes, frames,
/// cofactors, dihedral sines); evaluation is then linear in the number of facets and pairs and
/// allocates nothing (see [`BarycentricCoordinates`]).
///
/// Properties (all tested): partition of unity, linear precision, `W > 0` everywhere,
/// interpolation on facets (exactly: on a facet the facet's barycentric coordinates are
/// returned), no NaN or infinity for any finite query, invariance under similarity
/// transformations and facet reorientation.
#[derive(Clone, Debug)]
pub struct YanSchaefer<T: Real, const N: usize> {
    shape: ControlShape<T, N>,
    weighting: Weighting<T, N>,
    /// `c`, classified.
    c: PairC<T, N>,
    beta: T,
    /// `beta`, classified.
    fall_off: Power<T>,
    scale: T,
    inv_scale: T,
    geometry: Geometry<T, N>,
    /// Below this value of `d` (in units of the shape's size) a point is on the facet.
    on_facet: T,
    /// Below this value of the smallest `d`, the per-point quantities are measured from the
    /// nearest vertices ([`tolerance::local_origins`]).
    local_origins: T,
    fast_path: FastPath<T>,
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// The standard member of the family: `c = 1`, `beta = 1`.
    pub fn standard(shape: ControlShape<T, N>) -> Result<Self, ShapeError> {
        Self::new(shape, T::one(), Weighting::Unit)
    }

    /// Coordinates with fall-off exponent `beta` (finite, `>= 1`) and weight function `c`.
    ///
    /// Fails with [`ShapeError::InvalidBeta`] or [`ShapeError::InvalidParameter`] for bad
    /// parameters, and [`ShapeError::NotSpanning`] when every pair is flat (the vertices do not
    /// span `R^N`).
    pub fn new(
        shape: ControlShape<T, N>,
        beta: T,
        weighting: Weighting<T, N>,
    ) -> Result<Self, ShapeError> {
        if !beta.is_finite() || beta < T::one() {
            return Err(ShapeError::InvalidBeta);
        }
        if let Weighting::RidgeDistance { alpha } = &weighting {
            if !alpha.is_finite() {
                return Err(ShapeError::InvalidParameter { name: "alpha" });
            }
        }
        // The size of the facets' vertices (a vertex no facet uses does not change the
        // coordinates, so it must not change the tolerances).
        let mut used = vec![false; shape.vertices().len()];
        shape
            .facets()
            .iter()
            .flatten()
            .for_each(|&v| used[v] = true);
        let facet_vertices: Vec<Point<T, N>> = shape
            .vertices()
            .iter()
            .zip(&used)
            .filter_map(|(p, &u)| u.then_some(*p))
            .collect();
        let scale = power_of_two_scale(&facet_vertices);
        let inv_scale = T::one() / scale;
        let vertices: Vec<Point<T, N>> = shape.vertices().iter().map(|v| v * inv_scale).collect();
        let geometry = Geometry::new(&shape, &vertices)?;
        let mut coords = Self {
            c: PairC::of(&weighting),
            fall_off: Power::beta(beta),
            shape,
            weighting,
            beta,
            scale,
            inv_scale,
            geometry,
            on_facet: tolerance::on_facet::<T>(),
            local_origins: tolerance::local_origins::<T>(),
            fast_path: FastPath::Generic,
        };
        coords.fast_path = coords.choose_fast_path();
        Ok(coords)
    }

    /// The 2D fast path this shape and these parameters can take.
    fn choose_fast_path(&self) -> FastPath<T> {
        if N != 2 {
            return FastPath::Generic;
        }
        let alpha = match &self.c {
            PairC::Unit => Power::Zero,
            PairC::Distance(power) => *power,
            PairC::Custom(_) | PairC::CustomWithGradient(_) => return FastPath::Generic,
        };
        let Some(weight) = CornerWeight::new(self.fall_off, alpha) else {
            return FastPath::Generic;
        };
        let params = PlanarParams::new(self.inv_scale, weight, self.on_facet);
        let vertices = self.shape.vertices();
        let shortest = tolerance::planar_shortest_segment::<T>();
        let short = self.geometry.facets.iter().any(|f| {
            let [a, b] = [f.vertices[0], f.vertices[1]].map(|v| vertices[v] * self.inv_scale);
            (b - a).norm() < shortest
        });
        if short {
            return FastPath::Generic;
        }
        if let Some(m_sin) = ring_corners(vertices.len(), &self.geometry.pairs) {
            return FastPath::Ring(Ring::new(vertices, params, &m_sin));
        }
        let segments: Vec<[usize; 2]> = self
            .geometry
            .facets
            .iter()
            .map(|f| [f.vertices[0], f.vertices[1]])
            .collect();
        let corners: Vec<CornerInput<T>> = self
            .geometry
            .pairs
            .iter()
            .map(|p| CornerInput {
                a: p.apex[0],
                r: p.ridge_vertices[0],
                b: p.apex[1],
                segments: p.facets,
                m_sin: p.m_sin,
            })
            .collect();
        FastPath::Planar(Planar::new(vertices, params, &segments, &corners))
    }

    /// The evaluation this shape takes.
    #[cfg(test)]
    pub(crate) fn fast_path(&self) -> &FastPath<T> {
        &self.fast_path
    }

    /// The coordinates at `x` by the generic N-dimensional evaluation, bypassing the 2D fast
    /// path (for testing that both agree).
    #[doc(hidden)]
    pub fn evaluate_generic(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        check_query(x, out, self.vertex_count())?;
        self.evaluate_rescaled(x, workspace, out)
    }

    /// The control shape.
    pub fn shape(&self) -> &ControlShape<T, N> {
        &self.shape
    }
    /// The fall-off exponent `beta`.
    pub fn beta(&self) -> T {
        self.beta
    }
    /// The weight function `c`.
    pub fn weighting(&self) -> &Weighting<T, N> {
        &self.weighting
    }
    /// The number of pairs that contribute (pairs whose simplex is not flat).
    pub fn active_pair_count(&self) -> usize {
        self.geometry.pairs.len()
    }
}

/// `m sin(phi)` of corner `k` for every `k`, if every vertex `k` is the corner `(k-1, k, k+1)`
/// of exactly one active pair (the `polygon` constructor, with no flat corner): the ring.
fn ring_corners<T: Real, const N: usize>(n: usize, pairs: &[Pair<T, N>]) -> Option<Vec<T>> {
    if n < 3 || pairs.len() != n {
        return None;
    }
    let mut m_sin = vec![None; n];
    for p in pairs {
        let r = p.ridge_vertices[0];
        if p.apex[0] != (r + n - 1) % n || p.apex[1] != (r + 1) % n || m_sin[r].is_some() {
            return None;
        }
        m_sin[r] = Some(p.m_sin);
    }
    m_sin.into_iter().collect()
}

impl<T: Real, const N: usize> BarycentricCoordinates<T, N> for YanSchaefer<T, N> {
    fn vertex_count(&self) -> usize {
        self.shape.vertices().len()
    }

    /// The coordinates at `x`. Never NaN or infinite for a finite `x`: on a facet they are the
    /// facet's barycentric coordinates, at a vertex the unit coordinate. A non-finite `x` is an
    /// error ([`EvalError::NonFinitePoint`]); so is a custom `c` that returns a non-positive or
    /// non-finite value. Points whose distance to the shape exceeds about `1e150` times its
    /// size (`1e18` in `f32`) may be reported as [`EvalError::OutOfRange`].
    fn evaluate(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        check_query(x, out, self.vertex_count())?;
        let done = match &self.fast_path {
            FastPath::Ring(ring) => {
                let (_, scratch) = workspace.buffers(0, ring.scratch_len());
                ring.evaluate(x[0], x[1], scratch, out)
            }
            FastPath::Planar(planar) => {
                let (_, scratch) = workspace.buffers(0, planar.scratch_len());
                planar.evaluate(x[0], x[1], scratch, out)
            }
            FastPath::Generic => None,
        };
        if done.is_some() {
            return Ok(());
        }
        self.evaluate_rescaled(x, workspace, out)
    }

    /// The coordinates at many points, equal bit for bit to [`evaluate`](Self::evaluate) at
    /// each, evaluated four at a time by the kernel of the path a point would take: the
    /// closed-polygon kernel (the `polygon` constructor), the 2D kernel (other 2D shapes with
    /// beta in {1, 2} and c in {1, r, r^2}), or the generic kernel (3D and up, and the rest).
    fn evaluate_rows(
        &self,
        points: &[Point<T, N>],
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        match &self.fast_path {
            // (Eight points at a time where the CPU has AVX-512: up to 12% faster, see the
            // README.)
            FastPath::Ring(ring) if ring.block_pays() && kernel::wide_lanes_pay::<T>() => {
                if ring.long_rows() {
                    let long = LongRing(ring);
                    run_blocks::<T, N, Self, _, WIDE>(self, &long, points, workspace, out)
                } else {
                    run_blocks::<T, N, Self, Ring<T>, WIDE>(self, ring, points, workspace, out)
                }
            }
            FastPath::Ring(ring) if ring.block_pays() => {
                run_blocks::<T, N, Self, Ring<T>, LANES>(self, ring, points, workspace, out)
            }
            // The one-point ring path, vectorized over the vertices, is as fast (measured).
            FastPath::Ring(_) => evaluate_each(self, points, workspace, out),
            FastPath::Planar(planar) => run_blocks(self, planar, points, workspace, out),
            FastPath::Generic => run_blocks(self, self, points, workspace, out),
        }
    }

    /// The coordinates at `x` and their gradients (see the trait method). Fails with
    /// [`EvalError::MissingWeightGradient`] for a [`Weighting::Custom`] `c` (give its gradient
    /// with [`Weighting::custom_with_gradient`]).
    fn evaluate_with_gradients(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        check_gradient_query(x, out, gradients, self.vertex_count())?;
        let done = match &self.fast_path {
            FastPath::Ring(ring) => {
                let scratch = workspace.duals(ring.gradient_scratch_len());
                ring.evaluate_gradients(x[0], x[1], scratch, out, gradients)
            }
            FastPath::Planar(planar) => {
                let scratch = workspace.duals(planar.gradient_scratch_len());
                planar.evaluate_gradients(x[0], x[1], scratch, out, gradients)
            }
            FastPath::Generic => false,
        };
        if done {
            return Ok(());
        }
        self.gradients_generic(x, workspace, out, gradients)?;
        if !matches!(self.fast_path, FastPath::Generic) {
            // The values as the fast path gives them.
            self.evaluate(x, workspace, out)?;
        }
        Ok(())
    }

    /// The coordinates and their gradients at many points, equal bit for bit to
    /// [`evaluate_with_gradients`](Self::evaluate_with_gradients) at each; four at a time in
    /// the generic path.
    fn gradient_rows(
        &self,
        points: &[Point<T, N>],
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        match &self.fast_path {
            FastPath::Generic => run_gradient_blocks(self, self, points, workspace, out, gradients),
            FastPath::Ring(ring) => {
                run_gradient_blocks(self, ring, points, workspace, out, gradients)
            }
            FastPath::Planar(planar) => {
                run_gradient_blocks(self, planar, points, workspace, out, gradients)
            }
        }
    }

    /// The paper's homogeneous weights `w_P` (Eq. 7, 11, 13; with the dimension constant kappa
    /// of the dihedral sine left out, and each pair counted with its multiplicity) and their sum
    /// `W`, unscaled. Fails with [`EvalError::OnBoundary`] on a facet or at a vertex.
    fn weights(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        check_query(x, out, self.vertex_count())?;
        self.raw_weights(x, workspace, out)
    }
}
