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
    let qr = householder(&edges);
    let mut vol = T::one();
    for r in qr.r_diag.iter().take(edges.len()) {
        vol *= r.abs();
    }
    Some(vol / factorial::<T>(edges.len()))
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
