//! Control shapes: vertices, simplicial facets, and the pairs of facets that share a ridge.

use crate::error::ShapeError;
use crate::simplex::{householder, robust_norm};
use crate::tolerance;
use crate::{cast, Point, Real};
use std::collections::{BTreeMap, HashMap};

/// Two facets `f1 = ridge + {a}` and `f2 = ridge + {b}` that share a ridge (an
/// `(N-2)`-simplex of `N - 1` vertices). Together they span the N-simplex
/// `S = (a, ridge..., b)` whose barycentric coordinates the family blends.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FacetPair<const N: usize> {
    /// The two facets, as indices into [`ControlShape::facets`].
    pub facets: [usize; 2],
    /// The vertex of the first facet that is not on the ridge (`a`).
    pub first_apex: usize,
    /// The ridge's `N - 1` vertices followed by the vertex of the second facet that is not on
    /// the ridge (`b`): the second facet, ordered ridge first.
    pub second: [usize; N],
    /// How many times the pair is counted, `m_p` in the book's formulas (under the default
    /// [`PairingRule`], 2 for a ridge with exactly two facets, read as a two-sided sheet; 1
    /// otherwise).
    pub multiplicity: u32,
}

impl<const N: usize> FacetPair<N> {
    /// The ridge's vertices.
    pub fn ridge(&self) -> &[usize] {
        &self.second[..N - 1]
    }
    /// The vertex of the second facet off the ridge (`b`).
    pub fn second_apex(&self) -> usize {
        self.second[N - 1]
    }
    /// The `N + 1` vertices of the simplex `S = (a, ridge..., b)`, in that order.
    pub fn simplex(&self) -> impl Iterator<Item = usize> + '_ {
        std::iter::once(self.first_apex).chain(self.second.iter().copied())
    }
}

/// A control shape in `R^N`: vertices, facets that are `(N-1)`-simplices, and the pairs of
/// facets over which the coordinates are built.
///
/// One type serves every dimension and topology: closed or open polygons, skeletons and graphs
/// in 2D; closed, open and non-manifold triangle meshes in 3D; simplicial complexes of
/// co-dimension 1 in any `N`.
#[derive(Clone, Debug)]
pub struct ControlShape<T: Real, const N: usize> {
    vertices: Vec<Point<T, N>>,
    facets: Vec<[usize; N]>,
    pairs: Vec<FacetPair<N>>,
}

/// A power of two close to the size of the vertex set (its largest coordinate spread), used to
/// scale geometry to unit size without rounding.
pub(crate) fn power_of_two_scale<T: Real, const N: usize>(vertices: &[Point<T, N>]) -> T {
    let mut spread = T::zero();
    if let Some(first) = vertices.first() {
        for v in vertices {
            spread = spread.max(robust_norm(&(v - first)));
        }
    }
    if spread == T::zero() || !spread.is_finite() {
        return T::one();
    }
    let two = cast::<T>(2.0);
    let mut s = T::one();
    // Bring s within a factor 2 of spread; at most a few thousand steps even for f64 extremes.
    while s < spread {
        s *= two;
    }
    while s > spread * two {
        s /= two;
    }
    s
}

/// Which pairs of facets [`ControlShape::with_rule`] takes around each ridge.
///
/// Around a ridge with `k` facets, ordered by angle in the plane orthogonal to the ridge:
///
/// | `k` | [`ConsecutiveBothSides`](Self::ConsecutiveBothSides) (default) | [`EveryPairOnce`](Self::EveryPairOnce) |
/// |---|---|---|
/// | 1 (boundary ridge) | none | none |
/// | 2 (manifold ridge) | the pair, counted twice | the pair, once |
/// | 3 | the 3 angular neighbours, once each | the same 3 pairs, once each |
/// | `k >= 4` | the `k` angular neighbours, once each | all `k (k - 1) / 2` pairs, once each |
///
/// On a closed manifold (every ridge with two facets) both rules give the same coordinates
/// (every pair has the same multiplicity, which the normalization removes). They differ on
/// shapes that mix manifold and other ridges: trees, graphs, open and non-manifold sheets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PairingRule {
    /// The crate's rule: the shape is read as a two-sided sheet, and every angular gap between
    /// consecutive facets around a ridge gives one pair (the pair of a manifold ridge once for
    /// each side, so twice). It extends the paper's 2D rules: a tree's edge list gives exactly
    /// the coordinates of the closed walk around it (Section 6.1) and a branching vertex gives
    /// its consecutive pairs (Section 6.2).
    #[default]
    ConsecutiveBothSides,
    /// The literal reading of Section 6.3 of the paper ("we iterate over pairs of triangles
    /// sharing a common edge"): every unordered pair of facets that share a ridge, each once.
    EveryPairOnce,
}

/// The facets around one ridge (with the position of their apex), ordered by the angle of the
/// apex in the plane orthogonal to the ridge. Fails if two facets lie at the same angle.
fn angular_order<T: Real, const N: usize>(
    vertices: &[Point<T, N>],
    facets: &[[usize; N]],
    scale: T,
    ridge: &[usize],
    around: &[(usize, usize)],
) -> Result<Vec<(usize, usize)>, ShapeError> {
    let origin = vertices[ridge[0]] / scale;
    let edges: Vec<Point<T, N>> = ridge[1..]
        .iter()
        .map(|&i| vertices[i] / scale - origin)
        .collect();
    let qr = householder(&edges);
    let e1 = qr.q.column(N - 2).into_owned();
    let e2 = qr.q.column(N - 1).into_owned();
    let mut angled: Vec<(T, usize, usize)> = around
        .iter()
        .map(|&(fi, pos)| {
            let d = vertices[facets[fi][pos]] / scale - origin;
            (d.dot(&e2).atan2(d.dot(&e1)), fi, pos)
        })
        .collect();
    angled.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap_or(std::cmp::Ordering::Equal));
    let k = angled.len();
    let tol = tolerance::coincident_facets::<T>();
    for i in 0..k {
        let (t0, f0, _) = angled[i];
        let (t1, f1, _) = angled[(i + 1) % k];
        let gap = if i + 1 == k {
            t1 + T::two_pi() - t0
        } else {
            t1 - t0
        };
        if gap <= tol {
            return Err(ShapeError::CoincidentFacets {
                first: f0.min(f1),
                second: f0.max(f1),
            });
        }
    }
    Ok(angled.into_iter().map(|(_, f, p)| (f, p)).collect())
}

impl<T: Real, const N: usize> ControlShape<T, N> {
    fn check_vertices_and_facets(
        vertices: &[Point<T, N>],
        facets: &[[usize; N]],
    ) -> Result<(), ShapeError> {
        if N < 2 {
            return Err(ShapeError::UnsupportedDimension { dimension: N });
        }
        if facets.is_empty() {
            return Err(ShapeError::NoFacets);
        }
        for (i, v) in vertices.iter().enumerate() {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(ShapeError::NonFiniteVertex { vertex: i });
            }
        }
        let scale = power_of_two_scale(vertices);
        for (fi, f) in facets.iter().enumerate() {
            for (k, &i) in f.iter().enumerate() {
                if i >= vertices.len() {
                    return Err(ShapeError::VertexOutOfRange {
                        facet: fi,
                        index: i,
                        vertex_count: vertices.len(),
                    });
                }
                if f[..k].contains(&i) {
                    return Err(ShapeError::RepeatedVertex {
                        facet: fi,
                        vertex: i,
                    });
                }
            }
            // Zero (N-1)-volume: a QR diagonal entry negligible against the facet's size.
            let edges: Vec<Point<T, N>> = f[1..]
                .iter()
                .map(|&i| (vertices[i] - vertices[f[0]]) / scale)
                .collect();
            let size = edges.iter().fold(T::zero(), |m, e| m.max(robust_norm(e)));
            let qr = householder(&edges);
            let tol = tolerance::degenerate_facet::<T>(N) * size;
            if qr.r_diag[..N - 1].iter().any(|r| r.abs() <= tol) {
                return Err(ShapeError::DegenerateFacet { facet: fi });
            }
        }
        Ok(())
    }

    /// A control shape from vertices and facets (each facet: `N` vertex indices), paired by the
    /// default rule, [`PairingRule::ConsecutiveBothSides`]:
    ///
    /// group the facets by ridge (a shared set of `N - 1` vertices); around a ridge with `k`
    /// facets, order them by angle (in the plane orthogonal to the ridge) and pair each with the
    /// next one cyclically, giving `k` pairs. The shape is read as a two-sided sheet, so a ridge
    /// with exactly two facets gives their pair counted twice (once per side), and a ridge with
    /// one facet (a boundary ridge) gives none.
    ///
    /// Consequences (tested): a closed polygon's edge list gives the same coordinates as the
    /// polygon; a tree's edge list gives the same coordinates as the closed walk around it
    /// (Figure 4 of the paper); a closed mesh gets every pair of adjacent triangles (twice, which
    /// the normalization removes).
    ///
    /// Fails with a typed error for non-finite vertices, indices out of range, repeated
    /// vertices in a facet, zero-volume facets, facets that coincide around a ridge, and facets
    /// that share no ridge with any other.
    pub fn new<P: Into<Point<T, N>>>(
        vertices: impl IntoIterator<Item = P>,
        facets: Vec<[usize; N]>,
    ) -> Result<Self, ShapeError> {
        Self::with_rule(vertices, facets, PairingRule::default())
    }

    /// A control shape from vertices and facets, paired by the given [`PairingRule`].
    ///
    /// Both rules group the facets by ridge and order the `k` facets around each ridge by angle;
    /// they differ in the pairs they take (see [`PairingRule`]). Fails as
    /// [`ControlShape::new`] does.
    pub fn with_rule<P: Into<Point<T, N>>>(
        vertices: impl IntoIterator<Item = P>,
        facets: Vec<[usize; N]>,
        rule: PairingRule,
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, N>> = vertices.into_iter().map(Into::into).collect();
        Self::check_vertices_and_facets(&vertices, &facets)?;
        let scale = power_of_two_scale(&vertices);
        // Ridge (sorted vertex set) -> the facets around it, with the position of the apex.
        let mut ridges: BTreeMap<Vec<usize>, Vec<(usize, usize)>> = BTreeMap::new();
        for (fi, f) in facets.iter().enumerate() {
            for apex_pos in 0..N {
                let mut key: Vec<usize> = (0..N).filter(|&k| k != apex_pos).map(|k| f[k]).collect();
                key.sort_unstable();
                ridges.entry(key).or_default().push((fi, apex_pos));
            }
        }
        let mut paired = vec![false; facets.len()];
        let mut pairs = Vec::new();
        for (ridge, around) in &ridges {
            if around.len() < 2 {
                continue;
            }
            let angled = angular_order(&vertices, &facets, scale, ridge, around)?;
            let make = |(f1, p1): (usize, usize), (f2, p2): (usize, usize), m| {
                let mut second = [0usize; N];
                second[..N - 1].copy_from_slice(ridge);
                second[N - 1] = facets[f2][p2];
                FacetPair {
                    facets: [f1, f2],
                    first_apex: facets[f1][p1],
                    second,
                    multiplicity: m,
                }
            };
            let k = angled.len();
            match rule {
                PairingRule::ConsecutiveBothSides if k == 2 => {
                    pairs.push(make(angled[0], angled[1], 2));
                }
                PairingRule::ConsecutiveBothSides => {
                    for i in 0..k {
                        pairs.push(make(angled[i], angled[(i + 1) % k], 1));
                    }
                }
                PairingRule::EveryPairOnce => {
                    for i in 0..k {
                        for j in i + 1..k {
                            pairs.push(make(angled[i], angled[j], 1));
                        }
                    }
                }
            }
            for &(fi, _) in &angled {
                paired[fi] = true;
            }
        }
        if let Some(facet) = paired.iter().position(|p| !p) {
            return Err(ShapeError::IsolatedFacet { facet });
        }
        Ok(Self {
            vertices,
            facets,
            pairs,
        })
    }

    /// A control shape with an explicit list of facet pairs (indices into `facets`), each counted
    /// once: full control over which N-simplices are blended.
    ///
    /// Each pair must name two facets that share exactly `N - 1` vertices. Fails as
    /// [`ControlShape::new`] does for bad vertices or facets, and with
    /// [`ShapeError::NotAdjacent`] or [`ShapeError::FacetOutOfRange`] for a bad pair.
    pub fn with_pairs<P: Into<Point<T, N>>>(
        vertices: impl IntoIterator<Item = P>,
        facets: Vec<[usize; N]>,
        pairs: &[[usize; 2]],
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, N>> = vertices.into_iter().map(Into::into).collect();
        Self::check_vertices_and_facets(&vertices, &facets)?;
        let mut out = Vec::with_capacity(pairs.len());
        for (pi, &[f1, f2]) in pairs.iter().enumerate() {
            for f in [f1, f2] {
                if f >= facets.len() {
                    return Err(ShapeError::FacetOutOfRange { pair: pi, facet: f });
                }
            }
            let (a, b) = (&facets[f1], &facets[f2]);
            let ridge: Vec<usize> = a.iter().copied().filter(|i| b.contains(i)).collect();
            if f1 == f2 || ridge.len() != N - 1 {
                return Err(ShapeError::NotAdjacent {
                    pair: pi,
                    first: f1,
                    second: f2,
                });
            }
            let first_apex = a.iter().copied().find(|i| !ridge.contains(i));
            let second_apex = b.iter().copied().find(|i| !ridge.contains(i));
            let (Some(first_apex), Some(second_apex)) = (first_apex, second_apex) else {
                return Err(ShapeError::NotAdjacent {
                    pair: pi,
                    first: f1,
                    second: f2,
                });
            };
            let mut second = [0usize; N];
            second[..N - 1].copy_from_slice(&ridge);
            second[N - 1] = second_apex;
            out.push(FacetPair {
                facets: [f1, f2],
                first_apex,
                second,
                multiplicity: 1,
            });
        }
        Ok(Self {
            vertices,
            facets,
            pairs: out,
        })
    }

    /// The vertex positions.
    pub fn vertices(&self) -> &[Point<T, N>] {
        &self.vertices
    }
    /// The facets, each as `N` vertex indices.
    pub fn facets(&self) -> &[[usize; N]] {
        &self.facets
    }
    /// The pairs of facets that the coordinates blend over (flat pairs included; they
    /// contribute nothing).
    pub fn pairs(&self) -> &[FacetPair<N>] {
        &self.pairs
    }
}

impl<T: Real> ControlShape<T, 2> {
    /// A closed vertex walk `walk[0], walk[1], ..., walk[n-1], walk[0]` (2D, Section 6.1):
    /// one pair per position, the corner `(walk[i-1], walk[i], walk[i+1])`, counted once.
    ///
    /// Repeated vertices are allowed, so a skeleton tree is given as the closed walk around it
    /// (Figure 4: `1,2,7,2,3,4,6,4,5,4,3,2`). A corner whose two neighbours coincide is flat and
    /// contributes nothing. Fails if the walk has fewer than two positions or repeats a vertex
    /// consecutively, and as [`ControlShape::new`] for bad vertices.
    pub fn closed_walk<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
        walk: &[usize],
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, 2>> = vertices.into_iter().map(Into::into).collect();
        let n = walk.len();
        if n < 2 {
            return Err(ShapeError::InvalidWalk { position: 0 });
        }
        for (i, &v) in walk.iter().enumerate() {
            if v < vertices.len() && walk[(i + 1) % n] == v {
                return Err(ShapeError::InvalidWalk { position: i });
            }
        }
        // Facets: the walk's segments, each unordered segment once.
        let mut facet_of: HashMap<[usize; 2], usize> = HashMap::new();
        let mut facets = Vec::new();
        let mut segment = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (walk[i], walk[(i + 1) % n]);
            let key = [a.min(b), a.max(b)];
            let id = *facet_of.entry(key).or_insert_with(|| {
                facets.push([a, b]);
                facets.len() - 1
            });
            segment.push(id);
        }
        Self::check_vertices_and_facets(&vertices, &facets)?;
        let pairs = (0..n)
            .map(|i| {
                let prev = walk[(i + n - 1) % n];
                let next = walk[(i + 1) % n];
                FacetPair {
                    facets: [segment[(i + n - 1) % n], segment[i]],
                    first_apex: prev,
                    second: [walk[i], next],
                    multiplicity: 1,
                }
            })
            .collect();
        Ok(Self {
            vertices,
            facets,
            pairs,
        })
    }

    /// A closed polygon through the vertices in order (convex or not): the closed walk
    /// `0, 1, ..., n-1`. Fails as [`ControlShape::closed_walk`] does.
    pub fn polygon<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, 2>> = vertices.into_iter().map(Into::into).collect();
        let walk: Vec<usize> = (0..vertices.len()).collect();
        Self::closed_walk(vertices, &walk)
    }

    /// An open polyline through the vertices in order: the edge list `(0,1), (1,2), ...` under
    /// the cyclic rule of [`ControlShape::new`] (each inner corner counted twice; the two ends
    /// have no pair of their own).
    pub fn polyline<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, 2>> = vertices.into_iter().map(Into::into).collect();
        let edges: Vec<[usize; 2]> = (1..vertices.len()).map(|i| [i - 1, i]).collect();
        Self::new(vertices, edges)
    }
}
