//! An independent reference for the gradients of the family's coordinates: dual numbers over
//! double-double (a value and its `N` partial derivatives, each about 32 digits), evaluating
//! `lambda = w / W` with `w_i = sum_p omega_p V_p^i`, `omega_p = m_p c_p sin_p / (d_1 d_2)^beta`
//! written from the paper, sharing no code with the crate's evaluation:
//!
//! - `V_p^i`: the determinant of the simplex `S_p` with vertex `i` replaced by `x`, by Gaussian
//!   elimination in dual numbers;
//! - `sin_p = Vol(S_p) |Vol(r)| / (|Vol(f_1)| |Vol(f_2)|)` (kappa-free, signed) from a determinant
//!   and Gram determinants (constants);
//! - `d_f` (Eq. 4/12) without cancellation: the sub-simplex with vertex `i` replaced by `x` has
//!   volume `k_i rho_i`, `k_i = |Vol(face_i)| / (N - 1)` and `rho_i` the distance from `x` to the
//!   affine hull of the face opposite vertex `i`; the facet's own volume is `sum_i k_i u_i` with
//!   `u_i` the signed distance, within the facet's hyperplane, from that hull towards vertex `i`
//!   (a point of the hyperplane splits the facet into those sub-simplices). With `h` the height
//!   of `x` over the hyperplane, `rho_i^2 = u_i^2 + h^2`, so
//!   `d = sum_i k_i (rho_i - u_i)` with `rho_i - u_i = h^2 / (rho_i + u_i)` for `u_i > 0` (and
//!   no cancellation for `u_i <= 0`). Frames by Gram–Schmidt in double-double;
//! - `c = 1`, `c = |x - ridge centroid|^alpha`, or a user function of dual numbers;
//! - the weights divided by the constant `(q*)^beta` (`q*` the smallest value of `d_1 d_2`), which
//!   the normalization removes (a constant has no gradient), so nothing under- or overflows.
//!
//! Every input is an `f64` (exact in double-double); the relative error of the gradients is
//! about `eps_dd / dist` (`eps_dd = 2^-104`) at a distance `dist` from the boundary.
#![allow(dead_code)]

use gbc::verify::{Arithmetic, DoubleDouble as DD};
use gbc::{ControlShape, Point};
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::sync::Arc;

/// A double-double value and its gradient with respect to the query point.
#[derive(Clone, Copy, Debug)]
pub struct DualDD<const N: usize> {
    /// The value.
    pub v: DD,
    /// `g[k] = dv / dx_k`.
    pub g: [DD; N],
}

impl<const N: usize> DualDD<N> {
    /// A constant.
    pub fn constant(v: DD) -> Self {
        Self {
            v,
            g: [DD::ZERO; N],
        }
    }
    /// The `k`-th coordinate of the query point, with value `v`.
    pub fn variable(v: DD, k: usize) -> Self {
        let mut g = [DD::ZERO; N];
        g[k] = DD::ONE;
        Self { v, g }
    }
    /// `c * self` for a constant `c`.
    pub fn scale(self, c: DD) -> Self {
        Self {
            v: self.v * c,
            g: self.g.map(|g| g * c),
        }
    }
    /// The square root (of a positive value).
    pub fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        let f = DD::ONE / (s + s);
        Self {
            v: s,
            g: self.g.map(|g| g * f),
        }
    }
    /// `self^e` (of a positive value).
    pub fn powf(self, e: f64) -> Self {
        let p = Arithmetic::powf(self.v, e);
        let f = DD::new(e) * p / self.v;
        Self {
            v: p,
            g: self.g.map(|g| g * f),
        }
    }
}

impl<const N: usize> Add for DualDD<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            g: std::array::from_fn(|k| self.g[k] + o.g[k]),
        }
    }
}

impl<const N: usize> Sub for DualDD<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            g: std::array::from_fn(|k| self.g[k] - o.g[k]),
        }
    }
}

impl<const N: usize> Neg for DualDD<N> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            g: self.g.map(|g| -g),
        }
    }
}

// The product and quotient rules use + and - inside * and /.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Mul for DualDD<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            g: std::array::from_fn(|k| self.g[k] * o.v + self.v * o.g[k]),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Div for DualDD<N> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Self {
            v: q,
            g: std::array::from_fn(|k| (self.g[k] - q * o.g[k]) / o.v),
        }
    }
}

type V<const N: usize> = [DD; N];

fn lift<const N: usize>(p: &Point<f64, N>) -> V<N> {
    std::array::from_fn(|k| DD::new(p[k]))
}

fn sub<const N: usize>(a: &V<N>, b: &V<N>) -> V<N> {
    std::array::from_fn(|k| a[k] - b[k])
}

fn dot<const N: usize>(a: &V<N>, b: &V<N>) -> DD {
    a.iter().zip(b).fold(DD::ZERO, |s, (x, y)| s + *x * *y)
}

fn factorial(k: usize) -> DD {
    (1..=k).fold(DD::ONE, |f, i| f * DD::new(i as f64))
}

/// `v` minus its projections on the orthonormal `basis`.
fn reject<const N: usize>(v: &V<N>, basis: &[V<N>]) -> V<N> {
    let mut e = *v;
    // Twice (re-orthogonalization): the frames are used to 32 digits.
    for _ in 0..2 {
        for b in basis {
            let t = dot(&e, b);
            e = std::array::from_fn(|k| e[k] - t * b[k]);
        }
    }
    e
}

/// An orthonormal basis of the span of `vectors` (Gram–Schmidt; all independent).
fn orthonormal<const N: usize>(vectors: &[V<N>]) -> Vec<V<N>> {
    let mut basis: Vec<V<N>> = Vec::new();
    for v in vectors {
        let e = reject(v, &basis);
        let n = dot(&e, &e).sqrt();
        assert!(n.hi > 0.0, "dependent vectors in a frame");
        basis.push(e.map(|c| c / n));
    }
    basis
}

/// The determinant of a square matrix of constants (Gaussian elimination, partial pivoting).
fn det(mut m: Vec<Vec<DD>>) -> DD {
    let k = m.len();
    let mut d = DD::ONE;
    for c in 0..k {
        let p = (c..k)
            .max_by(|&a, &b| m[a][c].abs().partial_cmp(&m[b][c].abs()).unwrap())
            .unwrap();
        if m[p][c].hi == 0.0 {
            return DD::ZERO;
        }
        if p != c {
            m.swap(p, c);
            d = -d;
        }
        let pivot = m[c][c];
        d = d * pivot;
        for r in c + 1..k {
            let f = m[r][c] / pivot;
            for j in c..k {
                let t = m[c][j];
                m[r][j] = m[r][j] - f * t;
            }
        }
    }
    d
}

/// The determinant of a square matrix of dual numbers (Gaussian elimination, pivoting on the
/// values).
fn det_dual<const N: usize>(mut m: Vec<Vec<DualDD<N>>>) -> DualDD<N> {
    let k = m.len();
    let mut d = DualDD::constant(DD::ONE);
    for c in 0..k {
        let p = (c..k)
            .max_by(|&a, &b| m[a][c].v.abs().partial_cmp(&m[b][c].v.abs()).unwrap())
            .unwrap();
        if m[p][c].v.hi == 0.0 {
            // A zero column of values: the determinant is zero, its gradient the cofactor
            // expansion along that column (rows of the gradient are what is left).
            let mut g = [DD::ZERO; N];
            for r in c..k {
                let mut minor: Vec<Vec<DualDD<N>>> = Vec::new();
                for (i, row) in m.iter().enumerate().skip(c) {
                    if i != r {
                        minor.push(
                            row.iter()
                                .enumerate()
                                .filter(|(j, _)| *j > c)
                                .map(|(_, x)| *x)
                                .collect(),
                        );
                    }
                }
                let sign = if (r - c) % 2 == 0 { DD::ONE } else { -DD::ONE };
                let cof = if minor.is_empty() {
                    DD::ONE
                } else {
                    det_dual(minor).v
                };
                for (gk, mk) in g.iter_mut().zip(m[r][c].g) {
                    *gk = *gk + sign * cof * mk;
                }
            }
            let g = g.map(|gk| gk * d.v);
            return DualDD { v: DD::ZERO, g };
        }
        if p != c {
            m.swap(p, c);
            d = -d;
        }
        let pivot = m[c][c];
        d = d * pivot;
        for r in c + 1..k {
            let f = m[r][c] / pivot;
            for j in c..k {
                let t = m[c][j];
                m[r][j] = m[r][j] - f * t;
            }
        }
    }
    d
}

/// The signed N-volume of the simplex with the `N + 1` given vertices.
fn signed_volume<const N: usize>(p: &[V<N>]) -> DD {
    let rows: Vec<Vec<DD>> = p[1..].iter().map(|q| sub(q, &p[0]).to_vec()).collect();
    det(rows) / factorial(p.len() - 1)
}

/// The unsigned k-volume of a k-simplex (Gram determinant; a point has volume 1).
fn unsigned_volume<const N: usize>(p: &[V<N>]) -> DD {
    let k = p.len() - 1;
    if k == 0 {
        return DD::ONE;
    }
    let e: Vec<V<N>> = p[1..].iter().map(|q| sub(q, &p[0])).collect();
    let g: Vec<Vec<DD>> = (0..k)
        .map(|i| (0..k).map(|j| dot(&e[i], &e[j])).collect())
        .collect();
    det(g).sqrt() / factorial(k)
}

/// A user's `c(pair, x)` over dual numbers.
pub type RefWeightFn<const N: usize> = dyn Fn(usize, &[DualDD<N>; N]) -> DualDD<N> + Send + Sync;

/// The weight function `c` of the reference.
#[derive(Clone)]
pub enum RefWeight<const N: usize> {
    /// `c = 1`.
    Unit,
    /// `c = |x - ridge centroid|^alpha`.
    Distance(f64),
    /// `c(pair, x)` written over dual numbers.
    Custom(Arc<RefWeightFn<N>>),
}

/// The face of a facet opposite one of its vertices.
struct Face<const N: usize> {
    /// A vertex of the face (its hull passes through it).
    reference: V<N>,
    /// An orthonormal basis of the face's directions (`N - 2` vectors).
    along: Vec<V<N>>,
    /// The unit vector in the facet's hyperplane, orthogonal to the face, towards the opposite
    /// vertex.
    inward: V<N>,
    /// `|Vol(face)| / (N - 1)`.
    k: DD,
}

struct Facet<const N: usize> {
    origin: V<N>,
    normal: V<N>,
    faces: Vec<Face<N>>,
}

struct Pair<const N: usize> {
    /// The shape's pair index (for a custom `c`).
    index: usize,
    /// The simplex `(a, ridge..., b)`, vertex indices.
    simplex: Vec<usize>,
    facets: [usize; 2],
    /// The ridge's centroid.
    centre: V<N>,
    /// `m_p sin_p` (kappa-free, signed).
    factor: DD,
    /// `Vol(S_p)`, signed.
    volume: DD,
}

/// The reference coordinates over a shape, for one `beta` and `c`.
pub struct Reference<const N: usize> {
    vertices: Vec<V<N>>,
    facets: Vec<Facet<N>>,
    pairs: Vec<Pair<N>>,
    beta: f64,
    weight: RefWeight<N>,
}

/// The coordinates and their gradients at a point, in double-double.
pub struct RefValues<const N: usize> {
    /// `lambda_v` with its gradient, per vertex.
    pub lambda: Vec<DualDD<N>>,
}

impl<const N: usize> RefValues<N> {
    /// The values rounded to `f64`.
    pub fn values(&self) -> Vec<f64> {
        self.lambda.iter().map(|l| l.v.to_f64()).collect()
    }
    /// The gradients rounded to `f64`, row-major (`[v * N + k] = d lambda_v / d x_k`).
    pub fn gradients(&self) -> Vec<f64> {
        self.lambda
            .iter()
            .flat_map(|l| l.g.map(|g| g.to_f64()))
            .collect()
    }
}

impl<const N: usize> Reference<N> {
    /// The reference over `shape` (its vertices, facets and pairs) with exponent `beta` and `c`.
    pub fn new(shape: &ControlShape<f64, N>, beta: f64, weight: RefWeight<N>) -> Self {
        let vertices: Vec<V<N>> = shape.vertices().iter().map(lift).collect();
        let facets = shape
            .facets()
            .iter()
            .map(|f| {
                let q: Vec<V<N>> = f.iter().map(|&i| vertices[i]).collect();
                let edges: Vec<V<N>> = q[1..].iter().map(|p| sub(p, &q[0])).collect();
                let plane = orthonormal(&edges);
                // The normal: the first unit vector with a component off the hyperplane.
                let normal = (0..N)
                    .map(|k| {
                        let mut e = [DD::ZERO; N];
                        e[k] = DD::ONE;
                        reject(&e, &plane)
                    })
                    .max_by(|a, b| dot(a, a).partial_cmp(&dot(b, b)).unwrap())
                    .unwrap();
                let n = dot(&normal, &normal).sqrt();
                let normal = normal.map(|c| c / n);
                let faces = (0..N)
                    .map(|i| {
                        let face: Vec<V<N>> = (0..N).filter(|&j| j != i).map(|j| q[j]).collect();
                        let reference = face[0];
                        let dirs: Vec<V<N>> =
                            face[1..].iter().map(|p| sub(p, &reference)).collect();
                        let along = orthonormal(&dirs);
                        let towards = reject(&sub(&q[i], &reference), &along);
                        let len = dot(&towards, &towards).sqrt();
                        Face {
                            reference,
                            inward: towards.map(|c| c / len),
                            k: unsigned_volume(&face) / DD::new((N - 1) as f64),
                            along,
                        }
                    })
                    .collect();
                Facet {
                    origin: q[0],
                    normal,
                    faces,
                }
            })
            .collect();
        let flat = 4.0 * N as f64 * f64::EPSILON;
        let pairs = shape
            .pairs()
            .iter()
            .enumerate()
            .filter_map(|(index, p)| {
                if p.facets[0] == p.facets[1] {
                    return None;
                }
                let simplex: Vec<usize> = p.simplex().collect();
                let s: Vec<V<N>> = simplex.iter().map(|&i| vertices[i]).collect();
                let volume = signed_volume(&s);
                let ridge = &s[1..N];
                let sine = volume * unsigned_volume(ridge)
                    / (unsigned_volume(&s[..N]) * unsigned_volume(&s[1..]));
                if sine.abs().to_f64() <= flat {
                    return None;
                }
                let k = DD::new(ridge.len() as f64);
                let centre =
                    std::array::from_fn(|c| ridge.iter().fold(DD::ZERO, |a, r| a + r[c]) / k);
                Some(Pair {
                    index,
                    simplex,
                    facets: p.facets,
                    centre,
                    factor: DD::new(p.multiplicity as f64) * sine,
                    volume,
                })
            })
            .collect();
        Self {
            vertices,
            facets,
            pairs,
            beta,
            weight,
        }
    }

    /// `d_f` with its gradient at `x` (see the module).
    fn d(&self, f: &Facet<N>, x: &[DualDD<N>; N]) -> DualDD<N> {
        let rel =
            |p: &V<N>| -> [DualDD<N>; N] { std::array::from_fn(|k| x[k] - DualDD::constant(p[k])) };
        let ddot = |a: &V<N>, y: &[DualDD<N>; N]| {
            a.iter()
                .zip(y)
                .fold(DualDD::constant(DD::ZERO), |s, (a, y)| s + y.scale(*a))
        };
        let h = ddot(&f.normal, &rel(&f.origin));
        let mut d = DualDD::constant(DD::ZERO);
        for face in &f.faces {
            let y = rel(&face.reference);
            let u = ddot(&face.inward, &y);
            let mut perp = y;
            for b in &face.along {
                let t = ddot(b, &perp);
                perp = std::array::from_fn(|k| perp[k] - t.scale(b[k]));
            }
            let rho = perp
                .iter()
                .fold(DualDD::constant(DD::ZERO), |s, p| s + *p * *p)
                .sqrt();
            let term = if u.v.hi > 0.0 {
                h * (h / (rho + u))
            } else {
                rho - u
            };
            d = d + term.scale(face.k);
        }
        d
    }

    /// `V_p^j` with its gradient for every vertex of the pair's simplex: the simplex's volume
    /// with vertex `j` replaced by `x`, `(-1)^j det[s_k - x]_{k != j} / N!`.
    fn replaced_volumes(&self, p: &Pair<N>, x: &[DualDD<N>; N]) -> Vec<DualDD<N>> {
        let nf = DD::ONE / factorial(N);
        (0..=N)
            .map(|j| {
                let rows: Vec<Vec<DualDD<N>>> = p
                    .simplex
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != j)
                    .map(|(_, &v)| {
                        (0..N)
                            .map(|c| DualDD::constant(self.vertices[v][c]) - x[c])
                            .collect()
                    })
                    .collect();
                let sign = if j % 2 == 0 { nf } else { -nf };
                det_dual(rows).scale(sign)
            })
            .collect()
    }

    /// `c_p` with its gradient.
    fn c(&self, p: &Pair<N>, x: &[DualDD<N>; N]) -> DualDD<N> {
        match &self.weight {
            RefWeight::Unit => DualDD::constant(DD::ONE),
            RefWeight::Distance(alpha) => {
                let r2 = (0..N).fold(DualDD::constant(DD::ZERO), |s, k| {
                    let e = x[k] - DualDD::constant(p.centre[k]);
                    s + e * e
                });
                r2.powf(alpha / 2.0)
            }
            RefWeight::Custom(f) => f(p.index, x),
        }
    }

    /// The coordinates and their gradients at the double-double point `x`; `None` on a facet
    /// (some `d` zero).
    pub fn at_dd(&self, x: &V<N>) -> Option<RefValues<N>> {
        let xd: [DualDD<N>; N] = std::array::from_fn(|k| DualDD::variable(x[k], k));
        let d: Vec<DualDD<N>> = self.facets.iter().map(|f| self.d(f, &xd)).collect();
        if d.iter().any(|d| d.v.hi <= 0.0) {
            return None;
        }
        let qmin = self
            .pairs
            .iter()
            .map(|p| d[p.facets[0]].v * d[p.facets[1]].v)
            .min_by(|a, b| a.partial_cmp(b).unwrap())?;
        let n = self.vertices.len();
        let mut w = vec![DualDD::constant(DD::ZERO); n];
        let mut total = DualDD::constant(DD::ZERO);
        for p in &self.pairs {
            let t = DualDD::constant(qmin) / (d[p.facets[0]] * d[p.facets[1]]);
            let omega = (self.c(p, &xd) * t.powf(self.beta)).scale(p.factor);
            for (&v, vol) in p.simplex.iter().zip(self.replaced_volumes(p, &xd)) {
                w[v] = w[v] + omega * vol;
            }
            total = total + omega.scale(p.volume);
        }
        Some(RefValues {
            lambda: w.into_iter().map(|w| w / total).collect(),
        })
    }

    /// The coordinates and their gradients at the `f64` point `x` (exact in double-double).
    pub fn at(&self, x: &Point<f64, N>) -> Option<RefValues<N>> {
        self.at_dd(&lift(x))
    }

    /// The gradient of every coordinate by central differences of the double-double values
    /// (eighth order, step `h`, a power of two so that `x +- k h` is exact when it fits).
    pub fn central_differences(&self, x: &Point<f64, N>, h: f64) -> Option<Vec<DD>> {
        let n = self.vertices.len();
        let coef = [
            (1.0, DD::new(4.0) / DD::new(5.0)),
            (2.0, -DD::ONE / DD::new(5.0)),
            (3.0, DD::new(4.0) / DD::new(105.0)),
            (4.0, -DD::ONE / DD::new(280.0)),
        ];
        let mut out = vec![DD::ZERO; n * N];
        let base = lift(x);
        for k in 0..N {
            for &(m, c) in &coef {
                let mut xp = base;
                let mut xm = base;
                xp[k] = xp[k] + DD::new(m * h);
                xm[k] = xm[k] - DD::new(m * h);
                let (a, b) = (self.at_dd(&xp)?, self.at_dd(&xm)?);
                for v in 0..n {
                    out[v * N + k] = out[v * N + k] + c * (a.lambda[v].v - b.lambda[v].v);
                }
            }
        }
        let inv = DD::ONE / DD::new(h);
        Some(out.into_iter().map(|g| g * inv).collect())
    }
}

// ---------------------------------------------------------------------------------------------
// Query points by distance class, and the measures the gradient tests share.

use super::common::{RandomPoints, Rng};

/// A unit normal of the hyperplane through the `N` points (Gram–Schmidt in `f64`).
pub fn normal_of<const N: usize>(p: &[Point<f64, N>]) -> Point<f64, N> {
    complement(p).swap_remove(0)
}

/// An orthonormal basis of the directions orthogonal to the affine hull of `p` (in `f64`).
pub fn complement<const N: usize>(p: &[Point<f64, N>]) -> Vec<Point<f64, N>> {
    let mut basis: Vec<Point<f64, N>> = Vec::new();
    for q in &p[1..] {
        let mut e = q - p[0];
        for b in &basis {
            e -= b * b.dot(&e);
        }
        basis.push(e.normalize());
    }
    let k = basis.len();
    // Greedily the axis with the largest part off the span so far.
    while basis.len() < N {
        let best = (0..N)
            .map(|axis| {
                let mut e = Point::<f64, N>::zeros();
                e[axis] = 1.0;
                for _ in 0..2 {
                    for b in &basis {
                        e -= b * b.dot(&e);
                    }
                }
                e
            })
            .max_by(|a, b| a.norm().partial_cmp(&b.norm()).unwrap())
            .unwrap();
        basis.push(best.normalize());
    }
    basis.split_off(k)
}

/// A random point of the simplex with the given vertices, every barycentric coordinate at least
/// `min / len`.
pub fn interior<const N: usize>(p: &[Point<f64, N>], rng: &mut Rng, min: f64) -> Point<f64, N> {
    let mut w: Vec<f64> = p.iter().map(|_| rng.uniform(min, 1.0)).collect();
    let s: f64 = w.iter().sum();
    w.iter_mut().for_each(|x| *x /= s);
    p.iter().zip(&w).map(|(q, &wi)| q * wi).sum()
}

/// A random unit vector orthogonal to the hull of `p`, at least `min` away (in cosine) from the
/// hyperplane of every facet whose unit normal is in `facets` (so a point at distance `r` along
/// it is at least `min r` from them).
pub fn transverse<const N: usize>(
    p: &[Point<f64, N>],
    facets: &[Point<f64, N>],
    rng: &mut Rng,
    min: f64,
) -> Point<f64, N> {
    let across = complement(p);
    loop {
        let mut u = Point::<f64, N>::zeros();
        for b in &across {
            u += b * rng.uniform(-1.0, 1.0);
        }
        let n = u.norm();
        if n < 0.2 {
            continue;
        }
        let u = u / n;
        if facets.iter().all(|m| m.dot(&u).abs() >= min) {
            return u;
        }
    }
}

/// A query point and the class of distance it belongs to.
pub struct Probe<const N: usize> {
    /// The distance class (the rows of the table).
    pub class: &'static str,
    /// The point.
    pub x: Point<f64, N>,
}

/// Distances from facet interiors: the smallest.
pub const FACET_NEAR: [f64; 3] = [1e-14, 1e-12, 1e-10];
/// Distances from facet interiors: the rest (around the switch of forms at `d = 1e-2`).
pub const FACET_MID: [f64; 7] = [1e-8, 1e-6, 1e-4, 1e-2, 3e-2, 0.1, 0.3];
/// In-plane distances from a facet's face (relative to the facet's height over it).
pub const EDGE_IN_PLANE: [f64; 4] = [1e-2, 1e-6, 1e-10, 1e-12];
/// Distances from a facet near its faces.
pub const EDGE_OFF: [f64; 2] = [1e-14, 1e-10];
/// Distances from ridges (3D and up), in directions at least 0.1 (cosine) off every facet of
/// the ridge.
pub const RIDGE: [f64; 3] = [1e-13, 1e-10, 1e-6];
/// Distances from vertices, in directions at least 0.1 (cosine) off every facet of the vertex.
pub const VERTEX: [f64; 4] = [1e-12, 1e-9, 1e-6, 1e-3];
/// Distances from the shape's centre, in units of its size.
pub const FAR: [f64; 4] = [1.0, 10.0, 1e3, 1e6];

/// Which probes to make.
pub struct ProbeCounts {
    /// Facets sampled (interior classes).
    pub facets: usize,
    /// Facets sampled near their faces.
    pub edges: usize,
    /// Ridges sampled (3D and up); `spine` forces one ridge's vertices.
    pub ridges: usize,
    /// Vertices sampled (`usize::MAX`: every vertex on a facet).
    pub vertices: usize,
    /// Directions per far distance.
    pub far: usize,
}

/// Probes around `shape` in every distance class (both sides of facets). `spine`: a ridge to
/// sample for sure (its class is then "spine").
pub fn probes<const N: usize>(
    shape: &ControlShape<f64, N>,
    counts: &ProbeCounts,
    spine: Option<&[usize]>,
    rng: &mut Rng,
) -> Vec<Probe<N>> {
    let v = shape.vertices();
    let facets = shape.facets();
    let pick = |rng: &mut Rng, n: usize| (rng.next_u64() % n as u64) as usize;
    let pts = |f: &[usize]| -> Vec<Point<f64, N>> { f.iter().map(|&i| v[i]).collect() };
    let mut out = Vec::new();
    for _ in 0..counts.facets {
        let f = pts(&facets[pick(rng, facets.len())]);
        let n = normal_of(&f);
        let foot = interior(&f, rng, 0.2);
        for side in [1.0, -1.0] {
            for &t in &FACET_NEAR {
                out.push(Probe {
                    class: "facet 1e-14..1e-10",
                    x: foot + n * (side * t),
                });
            }
            for &t in &FACET_MID {
                out.push(Probe {
                    class: "facet 1e-8..0.3",
                    x: foot + n * (side * t),
                });
            }
        }
    }
    for _ in 0..counts.edges {
        let fi = facets[pick(rng, facets.len())];
        let f = pts(&fi);
        let n = normal_of(&f);
        let i = pick(rng, N);
        let face: Vec<Point<f64, N>> = (0..N).filter(|&j| j != i).map(|j| f[j]).collect();
        let on_face = if face.len() == 1 {
            face[0]
        } else {
            interior(&face, rng, 0.2)
        };
        for &t in &EDGE_IN_PLANE {
            let foot = on_face * (1.0 - t) + f[i] * t;
            for side in [1.0, -1.0] {
                for &h in &EDGE_OFF {
                    out.push(Probe {
                        class: "facet near its faces",
                        x: foot + n * (side * h),
                    });
                }
            }
        }
    }
    if N >= 3 {
        let mut ridges: Vec<(Vec<usize>, &'static str)> = Vec::new();
        if let Some(s) = spine {
            ridges.push((s.to_vec(), "spine"));
        }
        for _ in 0..counts.ridges {
            let p = &shape.pairs()[pick(rng, shape.pairs().len())];
            ridges.push((p.ridge().to_vec(), "ridge"));
        }
        for (ridge, class) in ridges {
            let r = pts(&ridge);
            let around: Vec<Point<f64, N>> = facets
                .iter()
                .filter(|f| ridge.iter().all(|v| f.contains(v)))
                .map(|f| normal_of(&pts(f)))
                .collect();
            let foot = interior(&r, rng, 0.2);
            for _ in 0..2 {
                let u = transverse(&r, &around, rng, 0.1);
                for &t in &RIDGE {
                    out.push(Probe {
                        class,
                        x: foot + u * t,
                    });
                }
            }
        }
    }
    let mut on_facets: Vec<usize> = facets.iter().flatten().copied().collect();
    on_facets.sort_unstable();
    on_facets.dedup();
    let chosen: Vec<usize> = if counts.vertices >= on_facets.len() {
        on_facets
    } else {
        (0..counts.vertices)
            .map(|_| on_facets[pick(rng, on_facets.len())])
            .collect()
    };
    for vi in chosen {
        let around: Vec<Point<f64, N>> = facets
            .iter()
            .filter(|f| f.contains(&vi))
            .map(|f| normal_of(&pts(f)))
            .collect();
        for _ in 0..2 {
            let u = transverse(&[v[vi]], &around, rng, 0.1);
            for &t in &VERTEX {
                out.push(Probe {
                    class: "vertex 1e-12..1e-3",
                    x: v[vi] + u * t,
                });
            }
        }
    }
    let centre: Point<f64, N> = v.iter().sum::<Point<f64, N>>() / v.len() as f64;
    let size = v.iter().fold(0.0f64, |m, p| m.max((p - centre).norm()));
    for &t in &FAR {
        for _ in 0..counts.far {
            out.push(Probe {
                class: "far 1..1e6",
                x: centre + rng.unit::<N>() * (t * size),
            });
        }
    }
    out
}

/// `max |g - g_ref| / max(1, max |g_ref|)`.
pub fn gradient_error(g: &[f64], exact: &[f64]) -> f64 {
    let scale = exact.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    g.iter()
        .zip(exact)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// The residuals of `sum_v grad lambda_v = 0` and `sum_v P_v (grad lambda_v)^T = I`, relative
/// to `max(1, max |g|)` (and, for the second, `max(1, max |P|)`), computed in double-double so
/// that the check adds no rounding of its own.
pub fn identity_residuals<const N: usize>(vertices: &[Point<f64, N>], g: &[f64]) -> (f64, f64) {
    let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let size = vertices
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(1.0f64, |m, c| m.max(c.abs()));
    let mut sum = [DD::ZERO; N];
    let mut lin = [[DD::ZERO; N]; N];
    for (p, row) in vertices.iter().zip(g.chunks_exact(N)) {
        for k in 0..N {
            sum[k] = sum[k] + DD::new(row[k]);
            for j in 0..N {
                lin[j][k] = lin[j][k] + DD::new(p[j]) * DD::new(row[k]);
            }
        }
    }
    let mut r = (0.0f64, 0.0f64);
    for j in 0..N {
        r.0 = r.0.max(sum[j].to_f64().abs() / scale);
        for k in 0..N {
            let id = if j == k { DD::ONE } else { DD::ZERO };
            r.1 = r.1.max((lin[j][k] - id).to_f64().abs() / (scale * size));
        }
    }
    r
}

impl<const N: usize> Reference<N> {
    /// How fast the gradients change at `x`: `max_k max |d grad / d x_k| / max(1, max |grad|)`,
    /// by central differences (step `1e-18`) of the double-double gradients.
    pub fn sensitivity(&self, x: &Point<f64, N>) -> f64 {
        let at = self.at(x).expect("off the shape");
        let scale = at
            .lambda
            .iter()
            .flat_map(|l| l.g)
            .fold(1.0f64, |m, g| m.max(g.to_f64().abs()));
        let step = 1e-18;
        let mut s = 0.0f64;
        for k in 0..N {
            let mut xp = lift(x);
            let mut xm = xp;
            xp[k] = xp[k] + DD::new(step);
            xm[k] = xm[k] - DD::new(step);
            let (a, b) = (self.at_dd(&xp).unwrap(), self.at_dd(&xm).unwrap());
            for (la, lb) in a.lambda.iter().zip(&b.lambda) {
                for j in 0..N {
                    s = s.max((la.g[j] - lb.g[j]).to_f64().abs() / (2.0 * step) / scale);
                }
            }
        }
        s
    }

    /// The error that rounding the point's position relative to its nearest vertex (by
    /// `eps |x - P|`, what `f64` frames applied to the exact differences `x - P` give) makes in
    /// the gradients: `sensitivity * eps * |x - P_nearest|`.
    pub fn conditioning(&self, shape: &ControlShape<f64, N>, x: &Point<f64, N>) -> f64 {
        let near = shape
            .vertices()
            .iter()
            .map(|v| (x - v).norm())
            .fold(f64::INFINITY, f64::min);
        self.sensitivity(x) * near * (f64::EPSILON / 2.0)
    }
}
