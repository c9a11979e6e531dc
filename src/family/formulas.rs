//! The formulas of the family's generic (any `N`) path, written once over [`Num`]: the one-point
//! evaluation calls them with the scalar, the block kernel with [`Lanes`](crate::lanes::Lanes).
//!
//! For a query `X` with (scaled) vertex differences `D_v = X - P_v`:
//! - per ridge, the distance to its affine hull `rho = |(s1, s2)|`, `s_k = across_k . D_origin`,
//!   and (for `c = r^alpha`) the distance to its centre;
//! - per facet, its height `h = normal . D_0` and
//!   `d = sum_i k_i (rho_i - u_i)` with `rho_i - u_i = h^2 / (rho_i + u_i)` (at most `rho_i`) when `u_i > 0`
//!   (`u_i = inward_i . D_ref`): the cancellation-free form of Eq. 4/12;
//! - per pair, `omega = c (q* / (d1 d2))^beta` rescaled by the smallest product `q*`, and its
//!   contributions `omega V^j` (apexes from facet heights, ridge vertices from cofactors) and
//!   `omega Vol(S)` to `W`.

use super::build::{Facet, Pair, Ridge};
use super::weighting::PairC;
use crate::num::Num;
use crate::power::Power;
use crate::{Point, Real};

/// `sum a[i] * b[i]` in index order (the one order every path uses), for `b` a vertex
/// difference `X - P` (its `i`-th value depends on `x_i` alone: [`Num::dot_separable`]).
#[inline(always)]
pub(crate) fn dot<T: Real, V: Num<Scalar = T>, const N: usize>(a: &Point<T, N>, b: &[V; N]) -> V {
    V::dot_separable(&a.data.0[0], b)
}

/// The distance from `X` to the ridge's affine hull, from `D = X - P_origin`.
#[inline(always)]
pub(crate) fn ridge_distance<T: Real, V: Num<Scalar = T>, const N: usize>(
    ridge: &Ridge<T, N>,
    d: &[V; N],
) -> V {
    let s1 = dot(&ridge.across[0], d);
    let s2 = dot(&ridge.across[1], d);
    (s1 * s1 + s2 * s2).sqrt()
}

/// The distance from `X` to the ridge's centre, from `D = X - P_origin` and the distance `rho`
/// to its hull (the same in 2D, where a ridge is a vertex), all in units `far` times the
/// shape's size (see [`YanSchaefer::far_factor`](super::YanSchaefer)).
#[inline(always)]
pub(crate) fn centre_distance<T: Real, V: Num<Scalar = T>, const N: usize>(
    ridge: &Ridge<T, N>,
    d: &[V; N],
    rho: V,
    far: T,
) -> V {
    if N == 2 {
        return rho;
    }
    let mut s = V::zero();
    for (c, dc) in d.iter().enumerate() {
        let e = *dc - V::splat(ridge.centre_offset[c] * far);
        s = s + e * e;
    }
    s.sqrt()
}

/// The facet's height `h` over its hyperplane and its `d` (Eq. 4/12, without cancellation),
/// from the vertex differences `diff(v)` and the ridge distances `rho(r)`.
#[inline(always)]
pub(crate) fn facet_height_and_d<'a, T: Real, V: Num<Scalar = T> + 'a, const N: usize>(
    facet: &Facet<T, N>,
    diff: impl Fn(usize) -> &'a [V; N],
    rho: impl Fn(usize) -> V,
) -> (V, V) {
    let references = |i: usize| facet.faces[i].reference;
    facet_height_and_d_from(facet, facet.vertices[0], references, diff, rho)
}

/// [`facet_height_and_d`] with the height measured from the facet's vertex `origin` and face
/// `i`'s in-plane distance from its vertex `reference(i)` (each is the same linear function
/// from any vertex of the facet or the face, rounded relative to that vertex).
#[inline(always)]
pub(crate) fn facet_height_and_d_from<'a, T: Real, V: Num<Scalar = T> + 'a, const N: usize>(
    facet: &Facet<T, N>,
    origin: usize,
    reference: impl Fn(usize) -> usize,
    diff: impl Fn(usize) -> &'a [V; N],
    rho: impl Fn(usize) -> V,
) -> (V, V) {
    let h = dot(&facet.normal, diff(origin));
    let mut d = V::zero();
    for (i, face) in facet.faces.iter().enumerate() {
        let u = dot(&face.inward, diff(reference(i)));
        let r = rho(face.ridge);
        // h (h / (rho + u)), not h^2 / (rho + u): h^2 underflows long before d does. It equals
        // rho - u <= rho; the min keeps it so where h, rounded from a far vertex, exceeds a
        // tiny rho (within eps of the ridge), so that d stays small next to the ridge.
        let g = V::select(u.gt(V::zero()), h.square_over(r + u).min(r), r - u);
        d = d + g.scale(face.k);
    }
    (h, d)
}

/// The reference value `c_ref` of the ridge distances that the built-in `c = r^alpha` is
/// divided by (so the ratios stay near 1): the largest distance over the pairs for
/// `alpha > 0`, the smallest for `alpha < 0`; 1 for any other `c`.
#[inline(always)]
pub(crate) fn centre_reference<T: Real, V: Num<Scalar = T>, const N: usize>(
    c: &PairC<T, N>,
    pairs: &[Pair<T, N>],
    centre: impl Fn(usize) -> V,
    largest: T,
) -> V {
    // (Loops, not `fold`: a `fold` over the pairs is not always inlined into the kernels.)
    match c.distance_power() {
        Some(power) if power.value() > T::zero() => {
            let mut m = V::zero();
            for p in pairs {
                m = m.max(centre(p.ridge));
            }
            m
        }
        Some(_) => {
            let mut m = V::splat(largest);
            for p in pairs {
                m = m.min(centre(p.ridge));
            }
            m
        }
        None => V::one(),
    }
}

/// The smallest product `d1 d2` over the pairs: the weights are rescaled by it, so every
/// `(q* / (d1 d2))^beta` is at most 1.
#[inline(always)]
pub(crate) fn smallest_product<T: Real, V: Num<Scalar = T>, const N: usize>(
    pairs: &[Pair<T, N>],
    d: impl Fn(usize) -> V,
    largest: T,
) -> V {
    let mut m = V::splat(largest);
    for p in pairs {
        m = m.min(d(p.facets[0]) * d(p.facets[1]));
    }
    m
}

/// The built-in part of `c` for a pair: 1, or `(r / c_ref)^alpha` with `r` the distance to its
/// ridge's centre (1 where both are 0). `None` for a user's function (the caller evaluates
/// it).
#[inline(always)]
pub(crate) fn builtin_c<T: Real, V: Num<Scalar = T>, const N: usize>(
    c: &PairC<T, N>,
    centre: V,
    c_ref: V,
) -> Option<V> {
    match c {
        PairC::Unit => Some(V::one()),
        PairC::Distance(power) => {
            // 0 / 0 where the point is at this ridge's centre and c_ref = 0 (for alpha > 0 the
            // largest distance, so the point is at every pair's ridge centre, where all the c
            // are equal; for alpha < 0 the smallest, and the others' ratios are infinite): 1.
            // (Not `centre == c_ref`: for a dual-number scalar, ridges at the same distance can
            // differ in their derivatives.)
            let zero = V::zero();
            let at_centre = centre.eq(zero) & c_ref.eq(zero);
            Some(power.apply(V::select(at_centre, V::one(), centre / c_ref)))
        }
        PairC::Custom(_) | PairC::CustomWithGradient(_) => None,
    }
}

/// The rescaled pair weight `omega = c (q* / (d1 d2))^beta`.
#[inline(always)]
pub(crate) fn pair_weight<T: Real, V: Num<Scalar = T>>(
    c: V,
    beta: Power<T>,
    qmin: V,
    d1: V,
    d2: V,
) -> V {
    c * beta.apply(qmin / (d1 * d2))
}

/// Adds the pair's `omega V^j` into `acc` (indexed by vertex) and returns its term
/// `omega Vol(S)` of `W`, from the facet heights `height(f)` and `D_a = X - a`. A lane whose
/// weight is zero is left exactly as it was (`+0` is added there, not the term, which could be
/// `0 * inf`).
#[inline(always)]
pub(crate) fn accumulate_pair<T: Real, V: Num<Scalar = T>, const N: usize>(
    pair: &Pair<T, N>,
    w: V,
    height: impl Fn(usize) -> V,
    da: &[V; N],
    acc: &mut [V],
) -> V {
    let skip = w.eq(V::zero());
    add_unless(
        acc,
        pair.apex[0],
        w.scale(pair.apex_coef[0]) * height(pair.facets[1]),
        skip,
    );
    add_unless(
        acc,
        pair.apex[1],
        w.scale(pair.apex_coef[1]) * height(pair.facets[0]),
        skip,
    );
    for j in 0..N - 1 {
        add_unless(
            acc,
            pair.ridge_vertices[j],
            w * dot(&pair.gradients[j], da),
            skip,
        );
    }
    // (W needs no such care: it is +0 or positive, and w = 0 adds +0.)
    w.scale(pair.volume_weight)
}

/// `acc[i] += term`, except where `skip` (those values are left exactly as they were: `+0`
/// is added there, and a sum that starts at `+0` is never `-0`, so adding `+0` changes nothing;
/// `term` itself could be `0 * inf`). The select is on the term, not on the sum: selecting the
/// sum compiled to a masked store, from which the next pair's load of the same vertex (pairs
/// around a ridge share their vertices) could not be forwarded.
#[inline(always)]
fn add_unless<V: Num>(acc: &mut [V], i: usize, term: V, skip: V::Mask) {
    acc[i] = acc[i] + V::select(skip, V::zero(), term);
}
