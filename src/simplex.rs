//! Simplex geometry: volumes, frames and barycentric coordinates of simplices in `R^N`.
//!
//! These are the building blocks of every construction in the crate. Conventions:
//! - the **signed N-volume** of an N-simplex `v_0..v_N` is `det[v_1 - v_0, ..., v_N - v_0] / N!`
//!   (an nalgebra determinant);
//! - the **unsigned k-volume** of a k-simplex with `k < N` is `|r_11 ... r_kk| / k!`, where `r_ii`
//!   is the diagonal of a Householder QR factorization of the edge matrix
//!   `[v_1 - v_0, ..., v_k - v_0]`. It equals the Gram-determinant formula
//!   `sqrt(det(E^T E)) / k!` but does not square the condition number, so thin simplices keep
//!   their digits. A point (k = 0) has volume 1.

use crate::{cast, Point, Real};
use nalgebra::SMatrix;

/// The determinant of a square matrix, by nalgebra (closed forms up to 3 x 3, LU beyond).
///
/// Taken through a dynamically sized copy, so generic code needs no extra dimension bounds
/// (`Const<N>: DimMin<...>`) on stable Rust; used at construction time only, never per query.
pub(crate) fn determinant<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> T {
    nalgebra::DMatrix::from_column_slice(N, N, m.as_slice()).determinant()
}

/// `k!` as a scalar.
pub(crate) fn factorial<T: Real>(k: usize) -> T {
    let mut f = T::one();
    for i in 2..=k {
        f *= cast::<T>(i as f64);
    }
    f
}

/// A Householder QR factorization of up to `N` columns of length `N`.
///
/// `q` is orthogonal; its first `k` columns span the given columns (when they are independent)
/// and the remaining `N - k` columns are an orthonormal basis of their orthogonal complement.
/// `r_diag[j]` is the `j`-th diagonal entry of `R` (signed), zero for dependent columns.
pub(crate) struct Qr<T: Real, const N: usize> {
    pub q: SMatrix<T, N, N>,
    pub r_diag: [T; N],
}

impl<T: Real, const N: usize> Qr<T, N> {
    /// `|r_11 ... r_kk| / k!`: the k-volume of the simplex whose first `k` edges were factorized.
    pub(crate) fn volume(&self, k: usize) -> T {
        let mut v = T::one();
        for r in &self.r_diag[..k] {
            v *= r.abs();
        }
        v / factorial::<T>(k)
    }
}

/// The face of a facet opposite its vertex `i`, seen from inside the facet: the position (in the
/// facet) of the face's reference vertex, the face's unit normal within the facet's hyperplane
/// pointing into the facet, and `k = |face| / (N - 1)`, so that the sub-simplex `(x, face)` has
/// volume `k dist(x, face)`.
pub(crate) fn facet_face<T: Real, const N: usize>(
    facet: &[Point<T, N>; N],
    i: usize,
) -> (usize, Point<T, N>, T) {
    let reference = (i + 1) % N;
    let pr = facet[reference];
    let mut cols: Vec<Point<T, N>> = (0..N)
        .filter(|&k| k != i && k != reference)
        .map(|k| facet[k] - pr)
        .collect();
    let to_apex = facet[i] - pr;
    cols.push(to_apex);
    let qr = householder(&cols);
    let mut inward = qr.q.column(N - 2).into_owned();
    if inward.dot(&to_apex) < T::zero() {
        inward = -inward;
    }
    let k = qr.volume(N - 2) / cast::<T>((N - 1) as f64);
    (reference, inward, k)
}

/// Euclidean norm that does not overflow or underflow for extreme entries.
pub(crate) fn robust_norm<T: Real, const N: usize>(v: &Point<T, N>) -> T {
    let m = v.iter().fold(T::zero(), |m, x| m.max(x.abs()));
    if m == T::zero() {
        return m;
    }
    (v / m).norm() * m
}

pub(crate) fn householder<T: Real, const N: usize>(columns: &[Point<T, N>]) -> Qr<T, N> {
    let k = columns.len().min(N);
    let mut a = SMatrix::<T, N, N>::zeros();
    for (j, c) in columns.iter().take(k).enumerate() {
        a.set_column(j, c);
    }
    let mut reflectors: [Option<Point<T, N>>; N] = [None; N];
    let mut r_diag = [T::zero(); N];
    for j in 0..k {
        let mut x = Point::<T, N>::zeros();
        for i in j..N {
            x[i] = a[(i, j)];
        }
        let norm = robust_norm(&x);
        if norm == T::zero() {
            continue;
        }
        let alpha = if x[j] >= T::zero() { -norm } else { norm };
        let mut v = x;
        v[j] -= alpha;
        let vn = robust_norm(&v);
        if vn == T::zero() {
            r_diag[j] = x[j];
            continue;
        }
        v /= vn;
        for c in j..k {
            let mut col = a.column(c).into_owned();
            let s = v.dot(&col) * cast::<T>(2.0);
            col -= v * s;
            a.set_column(c, &col);
        }
        r_diag[j] = alpha;
        reflectors[j] = Some(v);
    }
    let mut q = SMatrix::<T, N, N>::identity();
    for v in reflectors.iter().take(k).rev().flatten() {
        for c in 0..N {
            let mut col = q.column(c).into_owned();
            let s = v.dot(&col) * cast::<T>(2.0);
            col -= v * s;
            q.set_column(c, &col);
        }
    }
    Qr { q, r_diag }
}

/// Signed N-volume of the N-simplex `(v_0, v_1, ..., v_N)`, with `v_0 = apex` and
/// `v_1..v_N = others`: `det[v_1 - v_0, ..., v_N - v_0] / N!`.
///
/// Positive when the vertices are positively oriented; zero when they do not span `R^N`.
pub fn signed_volume<T: Real, const N: usize>(apex: &Point<T, N>, others: &[Point<T, N>; N]) -> T {
    let mut m = SMatrix::<T, N, N>::zeros();
    for (j, v) in others.iter().enumerate() {
        m.set_column(j, &(v - apex));
    }
    determinant(&m) / factorial::<T>(N)
}

/// Unsigned k-volume of the k-simplex with the given `k + 1` vertices, `0 <= k <= N`.
///
/// Computed from a QR factorization of the edge matrix, so it keeps its relative accuracy for
/// thin simplices. A single point has volume 1. Returns `None` for no vertices or more than
/// `N + 1` vertices.
pub fn unsigned_volume<T: Real, const N: usize>(vertices: &[Point<T, N>]) -> Option<T> {
    let (first, rest) = vertices.split_first()?;
    if rest.len() > N {
        return None;
    }
    let edges: Vec<Point<T, N>> = rest.iter().map(|v| v - first).collect();
    Some(householder(&edges).volume(edges.len()))
}

/// Barycentric coordinates of `x` in the N-simplex `(apex, others[0], ..., others[N-1])`,
/// written into `out` (length `N + 1`, apex first).
///
/// Returns `None` when `out` has the wrong length or the simplex is flat (zero volume).
/// Uses Cramer's rule in the form `V^j / Vol`, where `V^j` is the signed volume with vertex `j`
/// replaced by `x`.
pub fn simplex_coordinates<T: Real, const N: usize>(
    apex: &Point<T, N>,
    others: &[Point<T, N>; N],
    x: &Point<T, N>,
    out: &mut [T],
) -> Option<()> {
    if out.len() != N + 1 {
        return None;
    }
    let vol = signed_volume(apex, others);
    if vol == T::zero() || !vol.is_finite() {
        return None;
    }
    out[0] = signed_volume(x, others) / vol;
    for j in 0..N {
        let mut replaced = *others;
        replaced[j] = *x;
        out[j + 1] = signed_volume(apex, &replaced) / vol;
    }
    Some(())
}

/// The kappa-free sine of the dihedral angle between two facets `f1 = ridge + {a}` and
/// `f2 = ridge + {b}` that share the ridge (`N - 1` vertices):
/// `Vol(S) |Vol(ridge)| / (|Vol(f1)| |Vol(f2)|)`, with `S = (a, ridge..., b)` and `Vol(S)` signed.
///
/// The law of sines for simplices gives `sin(phi) = N / (N - 1)` times this value; the constant
/// cancels in the coordinates, so the crate leaves it out. Returns `None` if `ridge` does not
/// have `N - 1` vertices or a facet is degenerate.
pub fn kappa_free_sine<T: Real, const N: usize>(
    a: &Point<T, N>,
    ridge: &[Point<T, N>],
    b: &Point<T, N>,
) -> Option<T> {
    if ridge.len() + 1 != N {
        return None;
    }
    let mut others = [Point::<T, N>::zeros(); N];
    others[..N - 1].copy_from_slice(ridge);
    others[N - 1] = *b;
    let vol_s = signed_volume(a, &others);
    let mut f1: Vec<Point<T, N>> = ridge.to_vec();
    f1.push(*a);
    let mut f2: Vec<Point<T, N>> = ridge.to_vec();
    f2.push(*b);
    let vr = unsigned_volume(ridge)?;
    let v1 = unsigned_volume(&f1)?;
    let v2 = unsigned_volume(&f2)?;
    if v1 == T::zero() || v2 == T::zero() {
        return None;
    }
    Some(vol_s * vr / (v1 * v2))
}

/// The function `d_f(x)` of the paper (Eq. 4 and 12) for the facet `f` with the given `N`
/// vertices: the sum of the unsigned (N-1)-volumes of the N sub-simplices with one vertex of `f`
/// replaced by `x`, minus the volume of `f`. Zero exactly on the facet, positive elsewhere.
///
/// Evaluated without cancellation: with `h` the height of `x` over the facet's hyperplane and
/// `u_i` its signed in-plane distance to the face opposite vertex `i`, each sub-volume is
/// `k_i sqrt(u_i^2 + h^2)` and `sum k_i u_i = Vol(f)`, so `d = sum k_i (sqrt(u_i^2 + h^2) - u_i)`,
/// where `sqrt(u^2 + h^2) - u = h^2 / (sqrt(u^2 + h^2) + u)` for `u > 0`. (For a segment in 2D
/// this is `|a| + |b| - |e|` without its cancellation.) The coordinates use the same formula
/// with precomputed frames; this function recomputes them, for plotting and teaching.
pub fn facet_d<T: Real, const N: usize>(vertices: &[Point<T, N>; N], x: &Point<T, N>) -> T {
    let p0 = vertices[0];
    let edges: Vec<Point<T, N>> = vertices[1..].iter().map(|v| v - p0).collect();
    let normal = householder(&edges).q.column(N - 1).into_owned();
    let h = normal.dot(&(x - p0));
    let mut d = T::zero();
    for i in 0..N {
        let (reference, inward, k) = facet_face(vertices, i);
        let reference = vertices[reference];
        let u = inward.dot(&(x - reference));
        let rho = robust_norm(&Point::<T, 2>::new(u, h));
        let g = if u > T::zero() {
            h * h / (rho + u)
        } else {
            rho - u
        };
        d += k * g;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_triangle_area_keeps_digits() {
        // A triangle of base 1 and height 1e-10: the Gram determinant would lose ~10 digits.
        let a = Point::<f64, 3>::new(0.0, 0.0, 0.0);
        let b = Point::<f64, 3>::new(1.0, 0.0, 0.0);
        let c = Point::<f64, 3>::new(0.5, 1e-10, 0.0);
        let area = unsigned_volume(&[a, b, c]).unwrap();
        assert!((area / 0.5e-10 - 1.0).abs() < 1e-15, "{area}");
    }

    #[test]
    fn point_and_segment_volumes() {
        let a = Point::<f64, 2>::new(1.0, 2.0);
        let b = Point::<f64, 2>::new(4.0, 6.0);
        assert_eq!(unsigned_volume(&[a]).unwrap(), 1.0);
        assert!((unsigned_volume(&[a, b]).unwrap() - 5.0).abs() < 1e-15);
        assert!(unsigned_volume::<f64, 2>(&[]).is_none());
        assert!(unsigned_volume(&[a, b, a, b]).is_none());
    }

    #[test]
    fn facet_d_matches_the_literal_formula_and_vanishes_on_the_facet() {
        let a = Point::<f64, 2>::new(0.0, 0.0);
        let b = Point::<f64, 2>::new(2.0, 0.0);
        let x = Point::<f64, 2>::new(0.5, 1.0);
        let literal = (x - a).norm() + (x - b).norm() - 2.0;
        assert!((facet_d(&[a, b], &x) - literal).abs() < 1e-15);
        assert_eq!(facet_d(&[a, b], &Point::from([0.7, 0.0])), 0.0);
        // Near the segment the literal formula cancels; the stable one keeps its digits.
        let near = Point::<f64, 2>::new(1.0, 1e-9);
        // Exactly 2 (sqrt(1 + 1e-18) - 1) = 1e-18 (1 - 2.5e-19): the literal formula gives 0.
        assert!((facet_d(&[a, b], &near) - 1e-18).abs() < 1e-30);
        // A triangle in 3D: positive off it, zero on it.
        let t = [
            Point::<f64, 3>::new(0.0, 0.0, 0.0),
            Point::from([1.0, 0.0, 0.0]),
            Point::from([0.0, 1.0, 0.0]),
        ];
        assert_eq!(facet_d(&t, &Point::from([0.2, 0.3, 0.0])), 0.0);
        assert!(facet_d(&t, &Point::from([2.0, 0.3, 0.0])) > 0.0);
        assert!(facet_d(&t, &Point::from([0.2, 0.3, 1e-12])) > 0.0);
    }

    #[test]
    fn complement_is_orthonormal() {
        let e = [
            Point::<f64, 4>::from([1.0, 2.0, 0.5, -1.0]),
            Point::from([0.0, 1.0, 3.0, 1.0]),
        ];
        let qr = householder(&e);
        let qtq = qr.q.transpose() * qr.q;
        assert!((qtq - SMatrix::<f64, 4, 4>::identity()).norm() < 1e-14);
        for c in 2..4 {
            for v in &e {
                assert!(qr.q.column(c).dot(v).abs() < 1e-14);
            }
        }
    }
}
