//! Everything the family precomputes, once per shape: per ridge a frame and centre, per facet
//! its normal and faces, per pair its cofactors, apex coefficients and share of `W`. Geometry
//! arrives scaled to unit size (by a power of two, exactly).

use crate::error::ShapeError;
use crate::shape::{ControlShape, FacetPair};
use crate::simplex::{determinant, facet_face, factorial, householder, signed_volume};
use crate::tolerance;
use crate::{cast, Point, Real};
use nalgebra::SMatrix;
use std::collections::HashMap;

/// One `(N-2)`-face of a facet, seen from inside the facet.
#[derive(Clone, Debug)]
pub(crate) struct Face<T: Real, const N: usize> {
    /// The ridge (index into `ridges`) this face is.
    pub ridge: usize,
    /// A vertex of the face: the reference point of `inward`.
    pub reference: usize,
    /// Unit normal of the face inside the facet's hyperplane, pointing into the facet.
    pub inward: Point<T, N>,
    /// `|Vol(face)| / (N - 1)`: the sub-simplex `(X, face)` has volume `k * dist(X, face)`.
    pub k: T,
}

/// An active facet (one that belongs to a non-flat pair).
#[derive(Clone, Debug)]
pub(crate) struct Facet<T: Real, const N: usize> {
    /// Index into the shape's facets.
    pub source: usize,
    pub vertices: [usize; N],
    /// Unit normal of the facet's hyperplane (through `vertices[0]`).
    pub normal: Point<T, N>,
    /// `faces[i]` is the face opposite `vertices[i]`.
    pub faces: [Face<T, N>; N],
}

/// A ridge of an active facet.
#[derive(Clone, Debug)]
pub(crate) struct Ridge<T: Real, const N: usize> {
    pub origin: usize,
    /// The ridge's vertices (the first `N - 1` entries).
    pub vertices: [usize; N],
    /// Orthonormal basis of the plane orthogonal to the ridge.
    pub across: [Point<T, N>; 2],
    /// Centroid of the ridge minus its origin vertex (scaled).
    pub centre_offset: Point<T, N>,
}

/// An active (non-flat) pair of facets.
#[derive(Clone, Debug)]
pub(crate) struct Pair<T: Real, const N: usize> {
    /// Index into the shape's pairs.
    pub source: usize,
    /// The two facets (indices into `facets`).
    pub facets: [usize; 2],
    /// `a` and `b`.
    pub apex: [usize; 2],
    /// The ridge's vertices (first `N - 1` entries used).
    pub ridge_vertices: [usize; N],
    pub ridge: usize,
    /// `m sin(phi) V^a / h_f2(X)` and `m sin(phi) V^b / h_f1(X)`: the apex terms from facet
    /// heights.
    pub apex_coef: [T; 2],
    /// `m sin(phi)` times the cofactor vectors of the ridge vertices: `V^j = g_j . (X - a)`.
    pub gradients: [Point<T, N>; N],
    /// `m sin(phi) Vol(S) >= 0`: the pair's share of `W` per unit of `omega`.
    pub volume_weight: T,
    /// `m sin(phi)`.
    pub m_sin: T,
}

/// The precomputed geometry of the active part of a shape.
#[derive(Clone, Debug)]
pub(crate) struct Geometry<T: Real, const N: usize> {
    pub ridges: Vec<Ridge<T, N>>,
    pub facets: Vec<Facet<T, N>>,
    pub pairs: Vec<Pair<T, N>>,
    /// Vertices of active facets (where the unit coordinate is returned exactly).
    pub boundary_vertices: Vec<usize>,
}

impl<T: Real, const N: usize> Geometry<T, N> {
    /// The geometry of `shape`, whose vertices scaled to unit size are `vertices`: every pair
    /// that is not flat, with its facets and ridges. Fails with [`ShapeError::NotSpanning`] when
    /// every pair is flat.
    pub(crate) fn new(
        shape: &ControlShape<T, N>,
        vertices: &[Point<T, N>],
    ) -> Result<Self, ShapeError> {
        let mut b = Builder {
            vertices,
            shape,
            ridge_index: HashMap::new(),
            ridges: Vec::new(),
            facet_index: HashMap::new(),
            facets: Vec::new(),
            facet_volume: Vec::new(),
        };
        let mut pairs = Vec::new();
        for (pi, fp) in shape.pairs().iter().enumerate() {
            if let Some(pair) = b.pair(pi, fp) {
                pairs.push(pair);
            }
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
        Ok(Self {
            ridges,
            facets,
            pairs,
            boundary_vertices,
        })
    }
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
        let mut ridge_vertices = [origin; N];
        ridge_vertices[..key.len()].copy_from_slice(&key);
        self.ridges.push(Ridge {
            origin,
            vertices: ridge_vertices,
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

    /// The precomputed pair for the shape's pair `fp` (index `pi`), or `None` if it is flat.
    fn pair(&mut self, pi: usize, fp: &FacetPair<N>) -> Option<Pair<T, N>> {
        if fp.facets[0] == fp.facets[1] {
            return None; // a walk's turn-back corner: flat
        }
        let vertices = self.vertices;
        let simplex: Vec<usize> = fp.simplex().collect();
        let a = vertices[simplex[0]];
        let others: [Point<T, N>; N] = std::array::from_fn(|k| vertices[simplex[k + 1]]);
        let vol_s = signed_volume(&a, &others);
        let f1 = self.facet(fp.facets[0]);
        let f2 = self.facet(fp.facets[1]);
        let ridge_edges: Vec<Point<T, N>> = fp.ridge()[1..]
            .iter()
            .map(|&i| vertices[i] - vertices[fp.ridge()[0]])
            .collect();
        let ridge_volume = householder(&ridge_edges).volume(N - 2);
        let sine = vol_s * ridge_volume / (self.facet_volume[f1] * self.facet_volume[f2]);
        if sine.abs() <= tolerance::flat_pair::<T>(N) || !sine.is_finite() {
            return None;
        }
        let ms = cast::<T>(fp.multiplicity as f64) * sine;
        let apex_coef = self.apex_coefficients(ms, vol_s, [f1, f2], &a, &others[N - 1]);
        let gradients = cofactors(&a, &others).map(|g| g * ms);
        let ridge = self.ridge(sorted_key(fp.ridge().iter().copied()));
        let mut ridge_vertices = [0usize; N];
        ridge_vertices[..N - 1].copy_from_slice(fp.ridge());
        Some(Pair {
            source: pi,
            facets: [f1, f2],
            apex: [fp.first_apex, fp.second_apex()],
            ridge_vertices,
            ridge,
            apex_coef,
            gradients,
            volume_weight: ms * vol_s,
            m_sin: ms,
        })
    }

    /// The apex terms of a pair with facets `f = [f1, f2]` and apexes `a`, `b`, times
    /// `ms = m sin(phi)`: `V^a(X) = sigma_a |f2| h_f2(X) / N`, with the sign `sigma_a` fixed by
    /// `V^a(a) = Vol(S)` (and the same for `b` with `f1`).
    fn apex_coefficients(
        &self,
        ms: T,
        vol_s: T,
        f: [usize; 2],
        a: &Point<T, N>,
        b: &Point<T, N>,
    ) -> [T; 2] {
        let n = cast::<T>(N as f64);
        let height =
            |f: &Facet<T, N>, p: &Point<T, N>| f.normal.dot(&(p - self.vertices[f.vertices[0]]));
        let sign = |x: T| if x < T::zero() { -T::one() } else { T::one() };
        let sa = sign(vol_s) * sign(height(&self.facets[f[1]], a));
        let sb = sign(vol_s) * sign(height(&self.facets[f[0]], b));
        [
            ms * sa * self.facet_volume[f[1]] / n,
            ms * sb * self.facet_volume[f[0]] / n,
        ]
    }
}

/// The cofactor vectors of the simplex `(a, others...)` for its first `N - 1` other vertices
/// (the last entry is zero): `V^j(X) = det(M with column j replaced by X - a) / N! = g_j . (X - a)`
/// with `M = [others - a]`.
fn cofactors<T: Real, const N: usize>(
    a: &Point<T, N>,
    others: &[Point<T, N>; N],
) -> [Point<T, N>; N] {
    let nf = factorial::<T>(N);
    let mut mat = SMatrix::<T, N, N>::zeros();
    for (k, o) in others.iter().enumerate() {
        mat.set_column(k, &(o - a));
    }
    std::array::from_fn(|j| {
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
        g
    })
}

fn sorted_key(v: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut k: Vec<usize> = v.collect();
    k.sort_unstable();
    k
}
