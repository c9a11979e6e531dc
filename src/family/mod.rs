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
//! Numerics, in brief (the book's chapter 7 has the details):
//! - geometry is scaled by a power of two to unit size (no rounding), so nothing depends on the
//!   units of the input;
//! - `d_f` is evaluated as `sum_i k_i (rho_i - u_i)`, with `rho_i - u_i` rewritten as
//!   `h^2 / (rho_i + u_i)` when `u_i > 0`: no cancellation near the facet, never zero or negative
//!   off it (`h` is the height of `X` over the facet's hyperplane, `u_i` its in-plane distance
//!   to the `i`-th face, `rho_i` its distance to that face's affine hull, shared by every facet
//!   around that ridge);
//! - `V_p^j` comes from precomputed cofactor vectors (ridge vertices) and facet heights (the two
//!   apexes), so nearly flat pairs stay well conditioned;
//! - the weights are rescaled by the largest `1 / (d1 d2)` before normalizing (and, should
//!   that still underflow or overflow, recomputed in the log domain), so nothing overflows or
//!   underflows, in `f32` too;
//! - on a facet (`d_f` below `eps^2` of the shape's size) the facet's barycentric coordinates are
//!   returned, and at a vertex the unit coordinate.

mod block;

use crate::coordinates::{check_query, evaluate_each, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::lanes;
use crate::planar::{CornerInput, Planar, PlanarResult, PlanarWeight, Ring};
use crate::shape::{power_of_two_scale, ControlShape};
use crate::simplex::{determinant, facet_face, factorial, householder, signed_volume};
use crate::{cast, Point, Real};
use nalgebra::SMatrix;
use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

/// A user weight function `c`: called with the pair's index in [`ControlShape::pairs`] and the
/// query point; must return a finite positive value.
pub type PairWeightFn<T, const N: usize> = dyn Fn(usize, &Point<T, N>) -> T + Send + Sync;

/// The positive function `c_p(X)` that scales each pair's contribution.
#[derive(Clone)]
pub enum Weighting<T: Real, const N: usize> {
    /// `c = 1` (the paper's default; the analogue of Wachspress coordinates).
    Unit,
    /// `c = |X - centre of the pair's ridge|^alpha`. In 2D the ridge is the corner vertex `P_i`,
    /// so this is the paper's `|P_i - X|^alpha` (`alpha = 1` is the analogue of mean value
    /// coordinates).
    RidgeDistance {
        /// The exponent (any finite real).
        alpha: T,
    },
    /// Any user function of the pair and the point.
    Custom(Arc<PairWeightFn<T, N>>),
}

impl<T: Real, const N: usize> fmt::Debug for Weighting<T, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Weighting::Unit => write!(f, "Unit"),
            Weighting::RidgeDistance { alpha } => write!(f, "RidgeDistance {{ alpha: {alpha:?} }}"),
            Weighting::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

impl<T: Real, const N: usize> Weighting<T, N> {
    /// `c = |X - centre of the ridge|^alpha`.
    pub fn ridge_distance(alpha: T) -> Self {
        Weighting::RidgeDistance { alpha }
    }
    /// `c` given by a closure of the pair index and the point.
    pub fn custom(f: impl Fn(usize, &Point<T, N>) -> T + Send + Sync + 'static) -> Self {
        Weighting::Custom(Arc::new(f))
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Exponent {
    One,
    Two,
    Integer(i32),
    Real,
}

/// One `(N-2)`-face of a facet, seen from inside the facet.
#[derive(Clone, Debug)]
struct Face<T: Real, const N: usize> {
    /// The ridge (index into `ridges`) this face is.
    ridge: usize,
    /// A vertex of the face: the reference point of `inward`.
    reference: usize,
    /// Unit normal of the face inside the facet's hyperplane, pointing into the facet.
    inward: Point<T, N>,
    /// `|Vol(face)| / (N - 1)`: the sub-simplex `(X, face)` has volume `k * dist(X, face)`.
    k: T,
}

#[derive(Clone, Debug)]
struct Facet<T: Real, const N: usize> {
    /// Index into the shape's facets.
    source: usize,
    vertices: [usize; N],
    /// Unit normal of the facet's hyperplane (through `vertices[0]`).
    normal: Point<T, N>,
    /// `faces[i]` is the face opposite `vertices[i]`.
    faces: [Face<T, N>; N],
}

#[derive(Clone, Debug)]
struct Ridge<T: Real, const N: usize> {
    origin: usize,
    /// Orthonormal basis of the plane orthogonal to the ridge.
    across: [Point<T, N>; 2],
    /// Centroid of the ridge minus its origin vertex (scaled).
    centre_offset: Point<T, N>,
}

#[derive(Clone, Debug)]
struct Pair<T: Real, const N: usize> {
    /// Index into the shape's pairs.
    source: usize,
    /// The two facets (indices into `facets`).
    facets: [usize; 2],
    /// `a` and `b`.
    apex: [usize; 2],
    /// The ridge's vertices (first `N - 1` entries used).
    ridge_vertices: [usize; N],
    ridge: usize,
    /// `m sin(phi) V^a / h_f2(X)` and `m sin(phi) V^b / h_f1(X)`: the apex terms from facet heights.
    apex_coef: [T; 2],
    /// `m sin(phi)` times the cofactor vectors of the ridge vertices: `V^j = g_j . (X - a)`.
    gradients: [Point<T, N>; N],
    /// `m sin(phi) Vol(S) >= 0`: the pair's share of `W` per unit of `omega`.
    volume_weight: T,
    /// `m sin(phi)`.
    m_sin: T,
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
    beta: T,
    exponent: Exponent,
    scale: T,
    inv_scale: T,
    /// Vertices of active facets (where the unit coordinate is returned exactly).
    boundary_vertices: Vec<usize>,
    ridges: Vec<Ridge<T, N>>,
    facets: Vec<Facet<T, N>>,
    pairs: Vec<Pair<T, N>>,
    /// Below this value of `d` (in units of the shape's size) a point is on the facet.
    on_facet: T,
    /// The 2D fast path, when it applies (N = 2, beta in {1, 2}, c = 1 or r or r^2).
    planar: Option<Planar<T>>,
    /// Its closed-polygon variant (every corner of `0..n` active, in order).
    ring: Option<Ring<T>>,
}

/// Construction-time state: facets and ridges are built on first use, once each.
struct Builder<'a, T: Real, const N: usize> {
    vertices: &'a [Point<T, N>],
    shape: &'a ControlShape<T, N>,
    ridge_index: HashMap<Vec<usize>, usize>,
    ridges: Vec<Ridge<T, N>>,
    facet_index: HashMap<usize, usize>,
    facets: Vec<Facet<T, N>>,
    facet_volume: Vec<T>,
}

impl<T: Real, const N: usize> Builder<'_, T, N> {
    fn ridge(&mut self, key: Vec<usize>) -> usize {
        if let Some(&i) = self.ridge_index.get(&key) {
            return i;
        }
        let vertices = self.vertices;
        let origin = key[0];
        let edges: Vec<Point<T, N>> = key[1..]
            .iter()
            .map(|&i| vertices[i] - vertices[origin])
            .collect();
        let qr = householder(&edges);
        let mut centre_offset = Point::<T, N>::zeros();
        for e in &edges {
            centre_offset += e;
        }
        centre_offset /= cast::<T>(key.len() as f64);
        self.ridges.push(Ridge {
            origin,
            across: [
                qr.q.column(N - 2).into_owned(),
                qr.q.column(N - 1).into_owned(),
            ],
            centre_offset,
        });
        self.ridge_index.insert(key, self.ridges.len() - 1);
        self.ridges.len() - 1
    }

    fn facet(&mut self, fi: usize) -> usize {
        if let Some(&i) = self.facet_index.get(&fi) {
            return i;
        }
        let vertices = self.vertices;
        let fv = self.shape.facets()[fi];
        let p0 = vertices[fv[0]];
        let edges: Vec<Point<T, N>> = fv[1..].iter().map(|&i| vertices[i] - p0).collect();
        let qr = householder(&edges);
        let normal = qr.q.column(N - 1).into_owned();
        let volume = qr.volume(N - 1);
        let points: [Point<T, N>; N] = std::array::from_fn(|k| vertices[fv[k]]);
        let faces: [Face<T, N>; N] = std::array::from_fn(|i| {
            let (reference, inward, k) = facet_face(&points, i);
            Face {
                ridge: self.ridge(sorted_key((0..N).filter(|&k| k != i).map(|k| fv[k]))),
                reference: fv[reference],
                inward,
                k,
            }
        });
        self.facets.push(Facet {
            source: fi,
            vertices: fv,
            normal,
            faces,
        });
        self.facet_volume.push(volume);
        self.facet_index.insert(fi, self.facets.len() - 1);
        self.facets.len() - 1
    }
}

fn sorted_key(v: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut k: Vec<usize> = v.collect();
    k.sort_unstable();
    k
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
        let exponent = if beta == T::one() {
            Exponent::One
        } else if beta == cast::<T>(2.0) {
            Exponent::Two
        } else if beta == beta.round() && beta <= cast::<T>(64.0) {
            let mut k = 0i32;
            let mut b = beta;
            while b >= T::one() {
                b -= T::one();
                k += 1;
            }
            Exponent::Integer(k)
        } else {
            Exponent::Real
        };
        let scale = power_of_two_scale(shape.vertices());
        let inv_scale = T::one() / scale;
        let vertices: Vec<Point<T, N>> = shape.vertices().iter().map(|v| v * inv_scale).collect();
        let eps = T::default_epsilon();
        let flat = eps * cast::<T>(4.0 * N as f64);
        let nf = factorial::<T>(N);
        let n_t = cast::<T>(N as f64);

        let mut b = Builder {
            vertices: &vertices,
            shape: &shape,
            ridge_index: HashMap::new(),
            ridges: Vec::new(),
            facet_index: HashMap::new(),
            facets: Vec::new(),
            facet_volume: Vec::new(),
        };
        let mut pairs = Vec::new();
        for (pi, fp) in shape.pairs().iter().enumerate() {
            if fp.facets[0] == fp.facets[1] {
                continue; // a walk's turn-back corner: flat
            }
            let simplex: Vec<usize> = fp.simplex().collect();
            let a = vertices[simplex[0]];
            let others: [Point<T, N>; N] = std::array::from_fn(|k| vertices[simplex[k + 1]]);
            let vol_s = signed_volume(&a, &others);
            let f1 = b.facet(fp.facets[0]);
            let f2 = b.facet(fp.facets[1]);
            let ridge_key = sorted_key(fp.ridge().iter().copied());
            let ridge_edges: Vec<Point<T, N>> = fp.ridge()[1..]
                .iter()
                .map(|&i| vertices[i] - vertices[fp.ridge()[0]])
                .collect();
            let ridge_volume = householder(&ridge_edges).volume(N - 2);
            let sine = vol_s * ridge_volume / (b.facet_volume[f1] * b.facet_volume[f2]);
            if sine.abs() <= flat || !sine.is_finite() {
                continue;
            }
            let m = cast::<T>(fp.multiplicity as f64);
            let ms = m * sine;
            // Apex terms: V^a(X) = sigma_a |f2| h_f2(X) / N, sigma from V^a(a) = Vol(S).
            let height = |f: usize, p: &Point<T, N>| {
                b.facets[f]
                    .normal
                    .dot(&(p - vertices[b.facets[f].vertices[0]]))
            };
            let sign = |x: T| if x < T::zero() { -T::one() } else { T::one() };
            let sa = sign(vol_s) * sign(height(f2, &a));
            let sb = sign(vol_s) * sign(height(f1, &others[N - 1]));
            let apex_coef = [
                ms * sa * b.facet_volume[f2] / n_t,
                ms * sb * b.facet_volume[f1] / n_t,
            ];
            // Cofactor vectors: V^j(X) = det(M with column j replaced by X - a) / N!.
            let mut mat = SMatrix::<T, N, N>::zeros();
            for (k, o) in others.iter().enumerate() {
                mat.set_column(k, &(o - a));
            }
            let gradients: [Point<T, N>; N] = std::array::from_fn(|j| {
                let mut g = Point::<T, N>::zeros();
                if j + 1 < N {
                    for k in 0..N {
                        let mut mk = mat;
                        let mut e = Point::<T, N>::zeros();
                        e[k] = T::one();
                        mk.set_column(j, &e);
                        g[k] = determinant(&mk) / nf;
                    }
                }
                g * ms
            });
            let ridge = b.ridge(ridge_key);
            let mut ridge_vertices = [0usize; N];
            ridge_vertices[..N - 1].copy_from_slice(fp.ridge());
            pairs.push(Pair {
                source: pi,
                facets: [f1, f2],
                apex: [fp.first_apex, fp.second_apex()],
                ridge_vertices,
                ridge,
                apex_coef,
                gradients,
                volume_weight: ms * vol_s,
                m_sin: ms,
            });
        }
        if pairs.is_empty() {
            return Err(ShapeError::NotSpanning);
        }
        let Builder { ridges, facets, .. } = b;
        let mut boundary_vertices: Vec<usize> = facets
            .iter()
            .flat_map(|f| f.vertices.iter().copied())
            .collect();
        boundary_vertices.sort_unstable();
        boundary_vertices.dedup();
        let planar = Self::planar(
            &shape,
            &weighting,
            exponent,
            inv_scale,
            &facets,
            &pairs,
            eps * eps,
        );
        let ring = planar
            .as_ref()
            .and_then(|p| Self::ring(&shape, p, inv_scale, &pairs, eps * eps));
        Ok(Self {
            planar,
            ring,
            shape,
            weighting,
            beta,
            exponent,
            scale,
            inv_scale,
            boundary_vertices,
            ridges,
            facets,
            pairs,
            on_facet: eps * eps,
        })
    }

    fn planar(
        shape: &ControlShape<T, N>,
        weighting: &Weighting<T, N>,
        exponent: Exponent,
        inv_scale: T,
        facets: &[Facet<T, N>],
        pairs: &[Pair<T, N>],
        on_facet: T,
    ) -> Option<Planar<T>> {
        if N != 2 {
            return None;
        }
        let weight = match weighting {
            Weighting::Unit => PlanarWeight::Unit,
            Weighting::RidgeDistance { alpha } if *alpha == T::zero() => PlanarWeight::Unit,
            Weighting::RidgeDistance { alpha } if *alpha == T::one() => PlanarWeight::Distance,
            Weighting::RidgeDistance { alpha } if *alpha == cast::<T>(2.0) => {
                PlanarWeight::DistanceSquared
            }
            _ => return None,
        };
        let squared = match exponent {
            Exponent::One => false,
            Exponent::Two => true,
            _ => return None,
        };
        let segments: Vec<[usize; 2]> = facets
            .iter()
            .map(|f| [f.vertices[0], f.vertices[1]])
            .collect();
        let corners: Vec<CornerInput<T>> = pairs
            .iter()
            .map(|p| CornerInput {
                a: p.apex[0],
                r: p.ridge_vertices[0],
                b: p.apex[1],
                segments: p.facets,
                m_sin: p.m_sin,
            })
            .collect();
        Some(Planar::new(
            shape.vertices(),
            inv_scale,
            &segments,
            &corners,
            weight,
            squared,
            on_facet,
        ))
    }

    /// The ring variant of the fast path, if every vertex `k` is the corner `(k-1, k, k+1)` of
    /// exactly one active pair (the `polygon` constructor, with no flat corner).
    fn ring(
        shape: &ControlShape<T, N>,
        planar: &Planar<T>,
        inv_scale: T,
        pairs: &[Pair<T, N>],
        on_facet: T,
    ) -> Option<Ring<T>> {
        let n = shape.vertices().len();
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
        let m_sin: Option<Vec<T>> = m_sin.into_iter().collect();
        let (weight, squared) = planar.kind();
        Some(Ring::new(
            shape.vertices(),
            inv_scale,
            &m_sin?,
            weight,
            squared,
            on_facet,
        ))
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
        self.pairs.len()
    }

    fn scratch_len(&self) -> usize {
        2 * self.ridges.len() + 2 * self.facets.len() + self.pairs.len()
    }

    /// The per-point scratch of the generic path, split by meaning.
    fn split<'a>(&self, scalars: &'a mut [T]) -> Scratch<'a, T> {
        let (nr, nf) = (self.ridges.len(), self.facets.len());
        let (rho, rest) = scalars.split_at_mut(nr);
        let (centre, rest) = rest.split_at_mut(nr);
        let (heights, rest) = rest.split_at_mut(nf);
        let (d, logs) = rest.split_at_mut(nf);
        Scratch {
            rho,
            centre,
            heights,
            d,
            logs,
        }
    }

    /// Fills the per-point quantities: differences, ridge distances, facet heights and `d`.
    /// Returns the vertex hit exactly, or the active facet with the smallest `d` and that `d`.
    fn prepare(
        &self,
        x: &Point<T, N>,
        diffs: &mut [Point<T, N>],
        scalars: &mut [T],
    ) -> Prepared<T> {
        for (d, v) in diffs.iter_mut().zip(self.shape.vertices()) {
            *d = (x - v) * self.inv_scale;
        }
        for &v in &self.boundary_vertices {
            if diffs[v].iter().all(|c| *c == T::zero()) {
                return Prepared::Vertex(v);
            }
        }
        let Scratch {
            rho,
            centre,
            heights,
            d: dvals,
            ..
        } = self.split(scalars);
        for (r, out) in self.ridges.iter().zip(rho.iter_mut()) {
            let d = &diffs[r.origin];
            let s1 = dot(&r.across[0], d);
            let s2 = dot(&r.across[1], d);
            *out = (s1 * s1 + s2 * s2).sqrt();
        }
        if let Weighting::RidgeDistance { alpha } = self.weighting {
            if alpha != T::zero() {
                for ((r, out), rh) in self.ridges.iter().zip(centre.iter_mut()).zip(rho.iter()) {
                    *out = if N == 2 {
                        *rh
                    } else {
                        let e = diffs[r.origin] - r.centre_offset;
                        dot(&e, &e).sqrt()
                    };
                }
            }
        }
        let mut best = (
            0usize,
            T::max_value().unwrap_or(T::one() / T::default_epsilon()),
        );
        for (fi, f) in self.facets.iter().enumerate() {
            let h = dot(&f.normal, &diffs[f.vertices[0]]);
            let mut d = T::zero();
            for face in &f.faces {
                let u = dot(&face.inward, &diffs[face.reference]);
                let r = rho[face.ridge];
                let g = if u > T::zero() {
                    h * h / (r + u)
                } else {
                    r - u
                };
                d += face.k * g;
            }
            heights[fi] = h;
            dvals[fi] = d;
            if d < best.1 {
                best = (fi, d);
            }
        }
        Prepared::Off {
            facet: best.0,
            d: best.1,
        }
    }

    /// Barycentric coordinates of `x` in an active facet, from the in-plane face distances.
    fn facet_coordinates(&self, fi: usize, diffs: &[Point<T, N>], out: &mut [T]) {
        let f = &self.facets[fi];
        let mut total = T::zero();
        let mut vals = [T::zero(); N];
        for (val, face) in vals.iter_mut().zip(&f.faces) {
            *val = face.k * face.inward.dot(&diffs[face.reference]);
            total += *val;
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        for (i, &v) in f.vertices.iter().enumerate() {
            out[v] += vals[i] / total;
        }
    }

    /// The pair's weight function value `c`, relative to `c_ref` for the built-in choices.
    fn pair_c(
        &self,
        p: &Pair<T, N>,
        x: &Point<T, N>,
        centre: &[T],
        c_ref: T,
    ) -> Result<T, EvalError> {
        match &self.weighting {
            Weighting::Unit => Ok(T::one()),
            Weighting::RidgeDistance { alpha } => {
                let ratio = centre[p.ridge] / c_ref;
                Ok(if *alpha == T::zero() {
                    T::one()
                } else if *alpha == T::one() {
                    ratio
                } else if *alpha == cast::<T>(2.0) {
                    ratio * ratio
                } else {
                    ratio.powf(*alpha)
                })
            }
            Weighting::Custom(f) => {
                let c = f(p.source, x);
                if c.is_finite() && c > T::zero() {
                    Ok(c)
                } else {
                    Err(EvalError::InvalidWeight { pair: p.source })
                }
            }
        }
    }

    fn pow_beta(&self, t: T) -> T {
        match self.exponent {
            Exponent::One => t,
            Exponent::Two => t * t,
            Exponent::Integer(k) => t.powi(k),
            Exponent::Real => t.powf(self.beta),
        }
    }

    /// Adds `omega_p V_p^j` into `out` for every pair; returns `W = sum omega_p Vol(S_p)`.
    fn accumulate(
        &self,
        diffs: &[Point<T, N>],
        heights: &[T],
        out: &mut [T],
        mut omega: impl FnMut(usize, &Pair<T, N>) -> Result<T, EvalError>,
    ) -> Result<T, EvalError> {
        out.iter_mut().for_each(|o| *o = T::zero());
        let mut total = T::zero();
        for (pi, p) in self.pairs.iter().enumerate() {
            let w = omega(pi, p)?;
            if w == T::zero() {
                continue;
            }
            out[p.apex[0]] += w * p.apex_coef[0] * heights[p.facets[1]];
            out[p.apex[1]] += w * p.apex_coef[1] * heights[p.facets[0]];
            let da = &diffs[p.apex[0]];
            for j in 0..N - 1 {
                out[p.ridge_vertices[j]] += w * dot(&p.gradients[j], da);
            }
            total += w * p.volume_weight;
        }
        Ok(total)
    }

    fn normalize(out: &mut [T], total: T) -> bool {
        if total <= T::zero() || !total.is_finite() {
            return false;
        }
        let inv = T::one() / total;
        let mut ok = true;
        for o in out.iter_mut() {
            *o *= inv;
            ok &= o.is_finite();
        }
        ok
    }
}

/// Per-point quantities of the generic path: a distance per ridge (to its affine hull and to
/// its centroid), a height and `d` per facet, a log-weight per pair (fallback only).
struct Scratch<'a, T> {
    rho: &'a mut [T],
    centre: &'a mut [T],
    heights: &'a mut [T],
    d: &'a mut [T],
    logs: &'a mut [T],
}

/// The dot product summed in index order: the per-point evaluation and the block kernel
/// ([`block`]) use this one order, so their results agree bit for bit.
#[inline(always)]
fn dot<T: Real, const N: usize>(a: &Point<T, N>, b: &Point<T, N>) -> T {
    a.iter()
        .zip(b.iter())
        .fold(T::zero(), |s, (x, y)| s + *x * *y)
}

enum Prepared<T> {
    Vertex(usize),
    Off { facet: usize, d: T },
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
        if let Some(ring) = &self.ring {
            let (_, scratch) = workspace.buffers(0, ring.scratch_len());
            if let PlanarResult::Done = ring.evaluate(x[0], x[1], scratch, out) {
                return Ok(());
            }
        } else if let Some(planar) = &self.planar {
            let (_, scratch) = workspace.buffers(0, planar.scratch_len());
            if let PlanarResult::Done = planar.evaluate(x[0], x[1], scratch, out) {
                return Ok(());
            }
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
        match (&self.ring, &self.planar) {
            (Some(ring), _) if ring.block_pays() => {
                lanes::evaluate_rows(self, ring, points, workspace, out)
            }
            // The one-point ring path, vectorized over the vertices, is as fast (measured).
            (Some(_), _) => evaluate_each(self, points, workspace, out),
            (None, Some(planar)) => lanes::evaluate_rows(self, planar, points, workspace, out),
            (None, None) => lanes::evaluate_rows(self, self, points, workspace, out),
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
        self.raw_weights(x, workspace, out)
    }
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// The generic evaluation, with weights rescaled by the smallest `d1 d2` and a log-domain
    /// fallback.
    fn evaluate_rescaled(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let (diffs, scalars) = workspace.buffers(self.vertex_count(), self.scratch_len());
        let (facet, dmin) = match self.prepare(x, diffs, scalars) {
            Prepared::Vertex(v) => {
                out.iter_mut().for_each(|o| *o = T::zero());
                out[v] = T::one();
                return Ok(());
            }
            Prepared::Off { facet, d } => (facet, d),
        };
        if dmin <= self.on_facet {
            self.facet_coordinates(facet, diffs, out);
            return Ok(());
        }
        let Scratch {
            centre,
            heights,
            d: dvals,
            logs,
            ..
        } = self.split(scalars);
        let c_ref = match self.weighting {
            Weighting::RidgeDistance { alpha } if alpha != T::zero() => {
                let it = self.pairs.iter().map(|p| centre[p.ridge]);
                if alpha > T::zero() {
                    it.fold(T::zero(), |m, c| m.max(c))
                } else {
                    it.fold(T::max_value().unwrap_or(T::one()), |m, c| m.min(c))
                }
            }
            _ => T::one(),
        };
        // Rescale by the smallest product d1 d2, so every (q* / (d1 d2))^beta is at most 1.
        let qmin = self
            .pairs
            .iter()
            .map(|p| dvals[p.facets[0]] * dvals[p.facets[1]])
            .fold(T::max_value().unwrap_or(T::one()), |m, q| m.min(q));
        let total = self.accumulate(diffs, heights, out, |_, p| {
            let c = self.pair_c(p, x, centre, c_ref)?;
            Ok(c * self.pow_beta(qmin / (dvals[p.facets[0]] * dvals[p.facets[1]])))
        })?;
        if Self::normalize(out, total) {
            return Ok(());
        }
        // Extreme range: recompute the weights in the log domain.
        let mut lmax = -T::max_value().unwrap_or(T::one());
        for (p, l) in self.pairs.iter().zip(logs.iter_mut()) {
            let c = self.pair_c(p, x, centre, c_ref)?;
            *l = c.ln() - self.beta * (dvals[p.facets[0]].ln() + dvals[p.facets[1]].ln());
            lmax = lmax.max(*l);
        }
        let total = self.accumulate(diffs, heights, out, |pi, _| Ok((logs[pi] - lmax).exp()))?;
        if Self::normalize(out, total) {
            Ok(())
        } else {
            Err(EvalError::OutOfRange)
        }
    }

    /// The unscaled homogeneous weights, by the generic path (see the trait method).
    fn raw_weights(
        &self,
        x: &Point<T, N>,
        workspace: &mut Workspace<T, N>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        check_query(x, out, self.vertex_count())?;
        let (diffs, scalars) = workspace.buffers(self.vertex_count(), self.scratch_len());
        match self.prepare(x, diffs, scalars) {
            Prepared::Vertex(v) => {
                let facet = self
                    .shape
                    .facets()
                    .iter()
                    .position(|f| f.contains(&v))
                    .unwrap_or(0);
                return Err(EvalError::OnBoundary { facet });
            }
            Prepared::Off { facet, d } if d <= self.on_facet => {
                return Err(EvalError::OnBoundary {
                    facet: self.facets[facet].source,
                })
            }
            Prepared::Off { .. } => {}
        }
        let Scratch {
            centre,
            heights,
            d: dvals,
            ..
        } = self.split(scalars);
        // Undo the scaling by L: d ~ L^(N-1), V ~ L^N, c ~ L^alpha.
        let d_unit = self.scale.powi(N as i32 - 1);
        let c_unit = match self.weighting {
            Weighting::RidgeDistance { .. } => self.scale,
            _ => T::one(),
        };
        self.accumulate(diffs, heights, out, |_, p| {
            let c = self.pair_c(p, x, centre, T::one() / c_unit)?;
            let q = dvals[p.facets[0]] * d_unit * dvals[p.facets[1]] * d_unit;
            Ok(c / q.powf(self.beta))
        })?;
        let v_unit = self.scale.powi(N as i32);
        let mut total = T::zero();
        for o in out.iter_mut() {
            *o *= v_unit;
            total += *o;
        }
        Ok(total)
    }
}
