//! The paper's formulas written literally, once, over a number type ([`Arithmetic`]).

use super::dd::Arithmetic;
use crate::error::{EvalError, ShapeError};
use crate::{BarycentricCoordinates, ControlShape, Point, Weighting, YanSchaefer};

/// A point of `R^N` in the arithmetic `A`.
type P<A, const N: usize> = [A; N];

fn lift<A: Arithmetic, const N: usize>(p: &Point<f64, N>) -> P<A, N> {
    std::array::from_fn(|k| A::from_f64(p[k]))
}

fn sub<A: Arithmetic, const N: usize>(a: &P<A, N>, b: &P<A, N>) -> P<A, N> {
    std::array::from_fn(|k| a[k] - b[k])
}

fn dot<A: Arithmetic, const N: usize>(a: &P<A, N>, b: &P<A, N>) -> A {
    a.iter().zip(b).fold(A::zero(), |s, (x, y)| s + *x * *y)
}

/// The determinant of a square matrix (rows), by Gaussian elimination with partial pivoting.
fn det<A: Arithmetic>(mut m: Vec<Vec<A>>) -> A {
    let k = m.len();
    let mut d = A::one();
    for c in 0..k {
        let mut p = c;
        for r in c + 1..k {
            if m[r][c].abs() > m[p][c].abs() {
                p = r;
            }
        }
        if m[p][c] == A::zero() {
            return A::zero();
        }
        if p != c {
            m.swap(p, c);
            d = -d;
        }
        let pivot = m[c][c];
        d = d * pivot;
        let (top, bottom) = m.split_at_mut(c + 1);
        let row = &top[c];
        for r in bottom.iter_mut() {
            let f = r[c] / pivot;
            for (x, t) in r[c..].iter_mut().zip(&row[c..]) {
                *x = *x - f * *t;
            }
        }
    }
    d
}

fn factorial<A: Arithmetic>(k: usize) -> A {
    (1..=k).fold(A::one(), |f, i| f * A::from_f64(i as f64))
}

/// The signed N-volume of the N-simplex with the given `N + 1` vertices:
/// `det[p_1 - p_0, ..., p_N - p_0] / N!`.
fn signed_volume<A: Arithmetic, const N: usize>(p: &[P<A, N>]) -> A {
    let rows: Vec<Vec<A>> = p[1..].iter().map(|q| sub(q, &p[0]).to_vec()).collect();
    det(rows) / factorial::<A>(p.len() - 1)
}

/// The unsigned k-volume of the k-simplex with the given `k + 1` vertices, by the Gram
/// determinant `sqrt(det(E^T E)) / k!` (a point has volume 1).
fn unsigned_volume<A: Arithmetic, const N: usize>(p: &[P<A, N>]) -> A {
    let k = p.len().saturating_sub(1);
    if k == 0 {
        return A::one();
    }
    let e: Vec<P<A, N>> = p[1..].iter().map(|q| sub(q, &p[0])).collect();
    let g: Vec<Vec<A>> = (0..k)
        .map(|i| (0..k).map(|j| dot(&e[i], &e[j])).collect())
        .collect();
    det(g).sqrt() / factorial::<A>(k)
}

/// An orthonormal basis of the span of `vectors` (modified Gram–Schmidt; dependent vectors
/// are skipped).
fn orthonormal<A: Arithmetic, const N: usize>(vectors: &[P<A, N>]) -> Vec<P<A, N>> {
    let mut basis: Vec<P<A, N>> = Vec::new();
    for v in vectors {
        let mut e = *v;
        for b in &basis {
            let t = dot(&e, b);
            e = std::array::from_fn(|k| e[k] - t * b[k]);
        }
        let n = dot(&e, &e).sqrt();
        if n > A::zero() {
            basis.push(std::array::from_fn(|k| e[k] / n));
        }
    }
    basis
}

/// How [`Literal`] evaluates the function `d_f` of a facet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DForm {
    /// As the paper writes it (Eq. 4 and 12): the sum of the unsigned volumes of the `N`
    /// sub-simplices with one vertex replaced by `X` (Gram determinants), minus the facet's
    /// volume. Cancels near the facet: in `f64` it comes out zero or negative at distances
    /// below about `1e-8` of the facet's size.
    #[default]
    Literal,
    /// Without cancellation (the book's numerics chapter): `sum_i k_i (rho_i - u_i)` with
    /// `rho_i - u_i = h^2 / (rho_i + u_i)` when `u_i > 0`, from Gram–Schmidt frames of the
    /// facet and its faces.
    Stable,
}

/// `d_f` literally: `sum_j |Vol(q_1..X..q_N)| - |Vol(f)|`.
fn d_literal<A: Arithmetic, const N: usize>(q: &[P<A, N>], x: &P<A, N>) -> A {
    let mut s = -unsigned_volume(q);
    for j in 0..q.len() {
        let mut r = q.to_vec();
        r[j] = *x;
        s = s + unsigned_volume(&r);
    }
    s
}

/// `d_f` without cancellation.
fn d_stable<A: Arithmetic, const N: usize>(q: &[P<A, N>], x: &P<A, N>) -> A {
    let directions: Vec<P<A, N>> = q[1..].iter().map(|p| sub(p, &q[0])).collect();
    let mut n = sub(x, &q[0]);
    for e in orthonormal(&directions) {
        let t = dot(&n, &e);
        n = std::array::from_fn(|k| n[k] - t * e[k]);
    }
    let h2 = dot(&n, &n);
    let mut d = A::zero();
    let scale = A::from_f64((q.len() - 1).max(1) as f64);
    for i in 0..q.len() {
        let face: Vec<P<A, N>> = (0..q.len()).filter(|&j| j != i).map(|j| q[j]).collect();
        let reference = face[0];
        let along: Vec<P<A, N>> = face[1..].iter().map(|p| sub(p, &reference)).collect();
        let mut v = sub(&q[i], &reference);
        for e in orthonormal(&along) {
            let t = dot(&v, &e);
            v = std::array::from_fn(|k| v[k] - t * e[k]);
        }
        let len = dot(&v, &v).sqrt();
        let u = dot(&v, &sub(x, &reference)) / len;
        let k = unsigned_volume(&face) / scale;
        let rho = (u * u + h2).sqrt();
        let g = if u > A::zero() {
            h2 / (rho + u)
        } else {
            rho - u
        };
        d = d + k * g;
    }
    d
}

/// Homogeneous weights `w_P` (one per vertex) and their sum `W`, in the arithmetic `A`.
#[derive(Clone, Debug, PartialEq)]
pub struct LiteralWeights<A> {
    /// `w_P` for every vertex, in vertex order.
    pub w: Vec<A>,
    /// `W = sum_P w_P`.
    pub total: A,
}

impl<A: Arithmetic> LiteralWeights<A> {
    /// The normalized coordinates `w_P / W`, rounded to `f64`.
    pub fn coordinates(&self) -> Vec<f64> {
        self.w.iter().map(|w| (*w / self.total).to_f64()).collect()
    }
}

/// Every quantity of one pair `p` at a query point, as the paper's formulas define it.
#[derive(Clone, Debug, PartialEq)]
pub struct PairTerms<A> {
    /// Index of the pair in [`ControlShape::pairs`].
    pub pair: usize,
    /// The vertices of the simplex `S_p = (a, ridge..., b)`.
    pub simplex: Vec<usize>,
    /// `Vol(S_p)`, signed.
    pub volume: A,
    /// `|Vol(r_p)|`, the ridge's unsigned `(N-2)`-volume (1 in 2D).
    pub ridge_volume: A,
    /// `|Vol(f_1)|`, `|Vol(f_2)|`.
    pub facet_volumes: [A; 2],
    /// The kappa-free sine `Vol(S_p) |Vol(r_p)| / (|Vol(f_1)| |Vol(f_2)|)` (the dihedral sine
    /// divided by `kappa_N = N / (N - 1)`).
    pub sine: A,
    /// `d_{f_1}(X)`, `d_{f_2}(X)`.
    pub d: [A; 2],
    /// `c_p(X)`.
    pub c: A,
    /// `m_p`, the pair's multiplicity.
    pub multiplicity: u32,
    /// Whether the pair counts: `false` for a flat pair (`|sine|` at most the flat tolerance),
    /// which the crate drops; its `omega` is then zero.
    pub active: bool,
    /// `omega_p = m_p c_p sine / (d_1 d_2)^beta` (Eq. 5 and 10 with the kappa-free sine).
    pub omega: A,
    /// `V_p^j(X)`: `Vol(S_p)` with its `j`-th vertex replaced by `X`, for `j` along `simplex`.
    pub v: Vec<A>,
    /// `mu_p = omega_p Vol(S_p)`: the pair's weight in the blend and its share of `W`.
    pub mu: A,
}

/// The paper's coordinates evaluated literally, in `f64` or double-double, independently of the
/// crate's evaluation paths: Eq. 4/12 for `d` (or the cancellation-free form, [`DForm`]), the
/// kappa-free sine from Gram-determinant volumes, Eq. 5/10 for `omega`, and Eq. 7/11/13 for the
/// weights, summed over the shape's pairs with their multiplicities.
///
/// Conventions (the crate's): the sine is the kappa-free one, so `w_P` and `W` are
/// `1 / kappa_N` times those of the paper's Eq. 5 with the true sine (see
/// [`Literal::eq7_weights`] for that in 2D); pairs whose kappa-free sine is at most
/// `4 N eps` in absolute value are dropped, as the crate drops them
/// ([`Literal::with_flat_tolerance`] changes this).
#[derive(Clone, Debug)]
pub struct Literal<const N: usize> {
    shape: ControlShape<f64, N>,
    beta: f64,
    weighting: Weighting<f64, N>,
    d_form: DForm,
    flat: f64,
}

impl<const N: usize> Literal<N> {
    /// The literal coordinates over `shape` with exponent `beta` and weight function `c`.
    ///
    /// Accepts any finite `beta > 0` (the crate's coordinates need `beta >= 1`; this allows the
    /// experiments of the book below 1). Fails with [`ShapeError::InvalidBeta`] otherwise, and
    /// with [`ShapeError::InvalidParameter`] for a non-finite `alpha`.
    pub fn new(
        shape: ControlShape<f64, N>,
        beta: f64,
        weighting: Weighting<f64, N>,
    ) -> Result<Self, ShapeError> {
        if !beta.is_finite() || beta <= 0.0 {
            return Err(ShapeError::InvalidBeta);
        }
        if let Weighting::RidgeDistance { alpha } = &weighting {
            if !alpha.is_finite() {
                return Err(ShapeError::InvalidParameter { name: "alpha" });
            }
        }
        Ok(Self {
            shape,
            beta,
            weighting,
            d_form: DForm::Literal,
            flat: 4.0 * N as f64 * f64::EPSILON,
        })
    }

    /// The literal formulas for the same shape, `beta` and `c` as `coords`.
    pub fn of(coords: &YanSchaefer<f64, N>) -> Self {
        Self {
            shape: coords.shape().clone(),
            beta: coords.beta(),
            weighting: coords.weighting().clone(),
            d_form: DForm::Literal,
            flat: 4.0 * N as f64 * f64::EPSILON,
        }
    }

    /// The same, with `d` evaluated in the given form.
    pub fn with_d_form(mut self, form: DForm) -> Self {
        self.d_form = form;
        self
    }

    /// The same, dropping the pairs whose kappa-free sine is at most `tolerance` in absolute
    /// value (`0.0` keeps every pair whose simplex is not exactly flat).
    pub fn with_flat_tolerance(mut self, tolerance: f64) -> Self {
        self.flat = tolerance;
        self
    }

    /// The control shape.
    pub fn shape(&self) -> &ControlShape<f64, N> {
        &self.shape
    }

    /// The exponent `beta`.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    fn points<A: Arithmetic>(&self, ids: &[usize]) -> Vec<P<A, N>> {
        ids.iter()
            .map(|&i| lift(&self.shape.vertices()[i]))
            .collect()
    }

    /// `d_f(x)` of the facet with index `facet` (in the chosen [`DForm`]); `None` if there is no
    /// such facet.
    pub fn d<A: Arithmetic>(&self, facet: usize, x: &Point<f64, N>) -> Option<A> {
        let f = self.shape.facets().get(facet)?;
        let q = self.points::<A>(f);
        let x = lift(x);
        Some(match self.d_form {
            DForm::Literal => d_literal(&q, &x),
            DForm::Stable => d_stable(&q, &x),
        })
    }

    /// `d` of every facet at `x`; fails with [`EvalError::OnBoundary`] where some `d` is zero or
    /// negative in the arithmetic `A` (on the facet, where the weights are infinite; or, for the
    /// literal form, where cancellation has left nothing of `d`).
    fn all_d<A: Arithmetic>(&self, x: &Point<f64, N>) -> Result<Vec<A>, EvalError> {
        let mut out = Vec::with_capacity(self.shape.facets().len());
        for fi in 0..self.shape.facets().len() {
            let d = self.d::<A>(fi, x).unwrap_or_else(A::zero);
            if d <= A::zero() {
                return Err(EvalError::OnBoundary { facet: fi });
            }
            out.push(d);
        }
        Ok(out)
    }

    /// `c_p(x)` for the pair with index `pair`.
    fn c<A: Arithmetic>(
        &self,
        pair: usize,
        ridge: &[P<A, N>],
        x: &Point<f64, N>,
    ) -> Result<A, EvalError> {
        match &self.weighting {
            Weighting::Unit => Ok(A::one()),
            Weighting::RidgeDistance { alpha } => {
                let k = A::from_f64(ridge.len() as f64);
                let xa = lift::<A, N>(x);
                let e: P<A, N> = std::array::from_fn(|i| {
                    xa[i] - ridge.iter().fold(A::zero(), |s, r| s + r[i]) / k
                });
                Ok(dot(&e, &e).sqrt().powf(*alpha))
            }
            Weighting::Custom(_) | Weighting::CustomWithGradient(_) => {
                let c = match &self.weighting {
                    Weighting::Custom(f) => f(pair, x),
                    Weighting::CustomWithGradient(f) => f(pair, x).0,
                    _ => 1.0,
                };
                if c.is_finite() && c > 0.0 {
                    Ok(A::from_f64(c))
                } else {
                    Err(EvalError::InvalidWeight { pair })
                }
            }
        }
    }

    /// Every pair's quantities at `x` (the book's worked example tabulates them). Fails with
    /// [`EvalError::OnBoundary`] on a facet, [`EvalError::InvalidWeight`] for a bad custom `c`,
    /// and [`EvalError::NonFinitePoint`] for a non-finite `x`.
    pub fn pair_terms<A: Arithmetic>(
        &self,
        x: &Point<f64, N>,
    ) -> Result<Vec<PairTerms<A>>, EvalError> {
        if let Some(axis) = x.iter().position(|c| !c.is_finite()) {
            return Err(EvalError::NonFinitePoint { axis });
        }
        let d = self.all_d::<A>(x)?;
        let xa = lift::<A, N>(x);
        let mut out = Vec::with_capacity(self.shape.pairs().len());
        for (pi, p) in self.shape.pairs().iter().enumerate() {
            let simplex: Vec<usize> = p.simplex().collect();
            let s = self.points::<A>(&simplex);
            let volume = signed_volume(&s);
            let ridge_volume = unsigned_volume(&s[1..N]);
            let facet_volumes = [unsigned_volume(&s[..N]), unsigned_volume(&s[1..])];
            let sine = volume * ridge_volume / (facet_volumes[0] * facet_volumes[1]);
            let dp = [d[p.facets[0]], d[p.facets[1]]];
            let c = self.c(pi, &s[1..N], x)?;
            let active = p.facets[0] != p.facets[1] && sine.abs().to_f64() > self.flat;
            let m = A::from_f64(p.multiplicity as f64);
            let omega = if active {
                m * c * sine / (dp[0] * dp[1]).powf(self.beta)
            } else {
                A::zero()
            };
            let v: Vec<A> = (0..=N)
                .map(|j| {
                    let mut q = s.clone();
                    q[j] = xa;
                    signed_volume(&q)
                })
                .collect();
            out.push(PairTerms {
                pair: pi,
                simplex,
                volume,
                ridge_volume,
                facet_volumes,
                sine,
                d: dp,
                c,
                multiplicity: p.multiplicity,
                active,
                omega,
                v,
                mu: omega * volume,
            });
        }
        Ok(out)
    }

    /// The homogeneous weights of Eq. 13 (11 in 3D, 7 in 2D, all with the kappa-free sine),
    /// `w_P = sum over pairs p containing P of omega_p V_p^j(P)`, and `W`. Fails as
    /// [`pair_terms`](Self::pair_terms) does.
    pub fn weights<A: Arithmetic>(
        &self,
        x: &Point<f64, N>,
    ) -> Result<LiteralWeights<A>, EvalError> {
        let mut w = vec![A::zero(); self.shape.vertices().len()];
        for t in self.pair_terms::<A>(x)? {
            if !t.active {
                continue;
            }
            for (j, &vertex) in t.simplex.iter().enumerate() {
                w[vertex] = w[vertex] + t.omega * t.v[j];
            }
        }
        let total = w.iter().fold(A::zero(), |s, v| s + *v);
        Ok(LiteralWeights { w, total })
    }

    /// The normalized coordinates `w_P / W`, rounded to `f64`. Fails as
    /// [`pair_terms`](Self::pair_terms) does.
    pub fn coordinates<A: Arithmetic>(&self, x: &Point<f64, N>) -> Result<Vec<f64>, EvalError> {
        Ok(self.weights::<A>(x)?.coordinates())
    }

    /// The closed form of `W` (Sections 4 and 5):
    /// `sum_p m_p c_p Vol(S_p)^2 |Vol(r_p)| / (|Vol(f_1)| |Vol(f_2)| (d_1 d_2)^beta)`.
    pub fn closed_form_w<A: Arithmetic>(&self, x: &Point<f64, N>) -> Result<A, EvalError> {
        let mut total = A::zero();
        for t in self.pair_terms::<A>(x)? {
            if t.active {
                let m = A::from_f64(t.multiplicity as f64);
                total = total
                    + m * t.c * t.volume * t.volume * t.ridge_volume
                        / (t.facet_volumes[0]
                            * t.facet_volumes[1]
                            * (t.d[0] * t.d[1]).powf(self.beta));
            }
        }
        Ok(total)
    }

    /// The blend of simplex coordinates (the book's blend chapter):
    /// `sum_p mu_p b_p(x) / sum_p mu_p`, with `b_p` the barycentric coordinates of `x` in `S_p`
    /// (Cramer's rule) and `mu_p = omega_p Vol(S_p)`.
    pub fn blend<A: Arithmetic>(&self, x: &Point<f64, N>) -> Result<Vec<f64>, EvalError> {
        let mut num = vec![A::zero(); self.shape.vertices().len()];
        let mut den = A::zero();
        for t in self.pair_terms::<A>(x)? {
            if !t.active {
                continue;
            }
            for (j, &vertex) in t.simplex.iter().enumerate() {
                num[vertex] = num[vertex] + t.mu * (t.v[j] / t.volume);
            }
            den = den + t.mu;
        }
        Ok(num.iter().map(|v| (*v / den).to_f64()).collect())
    }
}

impl Literal<2> {
    /// The paper's 2D weights exactly as Eqs. 4 to 7 write them: per corner `(P_{i-1}, P_i,
    /// P_{i+1})` (a pair), the signed areas `A_{i-1} = [X, P_{i-1}, P_i]`,
    /// `A_i = [X, P_i, P_{i+1}]`, `B_i = [P_{i-1}, X, P_{i+1}]`, the **true** signed sine of the
    /// angle at `P_i` (`(P_i - P_{i-1}) x (P_{i+1} - P_i) / (|P_i - P_{i-1}| |P_{i+1} - P_i|)`),
    /// `d` by Eq. 4, `omega_i = m_i c_i sin(phi_i) / (d_{i-1} d_i)^beta`, and
    /// `w_{i-1} += omega_i A_i`, `w_i += omega_i B_i`, `w_{i+1} += omega_i A_{i-1}`.
    ///
    /// These are `kappa_2 = 2` times [`weights`](Literal::weights). Fails as
    /// [`pair_terms`](Literal::pair_terms) does.
    pub fn eq7_weights<A: Arithmetic>(
        &self,
        x: &Point<f64, 2>,
    ) -> Result<LiteralWeights<A>, EvalError> {
        if let Some(axis) = x.iter().position(|c| !c.is_finite()) {
            return Err(EvalError::NonFinitePoint { axis });
        }
        let d = self.all_d::<A>(x)?;
        let xa = lift::<A, 2>(x);
        let area = |u: &P<A, 2>, v: &P<A, 2>, w: &P<A, 2>| {
            ((v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])) / A::from_f64(2.0)
        };
        let norm = |u: &P<A, 2>| dot(u, u).sqrt();
        let mut w = vec![A::zero(); self.shape.vertices().len()];
        for (pi, p) in self.shape.pairs().iter().enumerate() {
            if p.facets[0] == p.facets[1] {
                continue;
            }
            let (a, r, b) = (p.first_apex, p.second[0], p.second[1]);
            let pts = self.points::<A>(&[a, r, b]);
            let (pa, pr, pb) = (pts[0], pts[1], pts[2]);
            let a_prev = area(&xa, &pa, &pr);
            let a_i = area(&xa, &pr, &pb);
            let b_i = area(&pa, &xa, &pb);
            let (u, v) = (sub(&pr, &pa), sub(&pb, &pr));
            let sine = (u[0] * v[1] - u[1] * v[0]) / (norm(&u) * norm(&v));
            if (sine / A::from_f64(2.0)).abs().to_f64() <= self.flat {
                continue;
            }
            let c = self.c(pi, &[pr], x)?;
            let m = A::from_f64(p.multiplicity as f64);
            let omega = m * c * sine / (d[p.facets[0]] * d[p.facets[1]]).powf(self.beta);
            w[a] = w[a] + omega * a_i;
            w[r] = w[r] + omega * b_i;
            w[b] = w[b] + omega * a_prev;
        }
        let total = w.iter().fold(A::zero(), |s, v| s + *v);
        Ok(LiteralWeights { w, total })
    }
}

/// The Floater–Hormann–Kós weights of Section 3 for the closed polygon `polygon` (any polygon:
/// no convexity check, so that the formula can be examined where it fails):
/// `w_i = (c_{i+1} A_{i-1} + c_i B_i + c_{i-1} A_i) / (A_{i-1} A_i)` with `c_i = |P_i - X|^alpha`,
/// `A_i = [X, P_i, P_{i+1}]`, `B_i = [P_{i-1}, X, P_{i+1}]`, and `W = sum_i w_i`.
///
/// Fails with [`EvalError::Undefined`] where some `A_i` is exactly zero (on the line through an
/// edge: a pole of the formula as written, removable for `alpha = 1`) and with
/// [`EvalError::NonFinitePoint`] for a non-finite `x`.
pub fn fhk_weights<A: Arithmetic>(
    polygon: &[Point<f64, 2>],
    alpha: f64,
    x: &Point<f64, 2>,
) -> Result<LiteralWeights<A>, EvalError> {
    if let Some(axis) = x.iter().position(|c| !c.is_finite()) {
        return Err(EvalError::NonFinitePoint { axis });
    }
    let n = polygon.len();
    let xa = lift::<A, 2>(x);
    let p: Vec<P<A, 2>> = polygon.iter().map(lift).collect();
    let area = |u: &P<A, 2>, v: &P<A, 2>, w: &P<A, 2>| {
        ((v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])) / A::from_f64(2.0)
    };
    let a: Vec<A> = (0..n).map(|i| area(&xa, &p[i], &p[(i + 1) % n])).collect();
    if a.iter().any(|v| *v == A::zero()) {
        return Err(EvalError::Undefined);
    }
    let c: Vec<A> = p
        .iter()
        .map(|q| {
            let e = sub(q, &xa);
            dot(&e, &e).sqrt().powf(alpha)
        })
        .collect();
    let w: Vec<A> = (0..n)
        .map(|i| {
            let (prev, next) = ((i + n - 1) % n, (i + 1) % n);
            let b = area(&p[prev], &xa, &p[next]);
            (c[next] * a[prev] + c[i] * b + c[prev] * a[i]) / (a[prev] * a[i])
        })
        .collect();
    let total = w.iter().fold(A::zero(), |s, v| s + *v);
    Ok(LiteralWeights { w, total })
}

/// `kappa_N = N / (N - 1)`: the constant of the law of sines for simplices, `sin(phi_p) =
/// kappa_N Vol(S_p) |Vol(r_p)| / (|Vol(f_1)| |Vol(f_2)|)` (2 in 2D, 3/2 in 3D). `None` for
/// `N < 2`.
pub fn kappa(n: usize) -> Option<f64> {
    (n >= 2).then(|| n as f64 / (n as f64 - 1.0))
}

/// The sine of the dihedral angle between the facets `ridge + {a}` and `ridge + {b}`, measured
/// in the plane orthogonal to the ridge (Gram–Schmidt in the arithmetic `A`), unsigned: the
/// angle itself, not the law of sines.
pub(crate) fn measured_dihedral_sine<A: Arithmetic, const N: usize>(
    a: &Point<f64, N>,
    ridge: &[Point<f64, N>],
    b: &Point<f64, N>,
) -> A {
    let r: Vec<P<A, N>> = ridge.iter().map(lift).collect();
    let along: Vec<P<A, N>> = r[1..].iter().map(|p| sub(p, &r[0])).collect();
    let basis = orthonormal(&along);
    let project = |p: &Point<f64, N>| {
        let mut e = sub(&lift(p), &r[0]);
        for q in &basis {
            let t = dot(&e, q);
            e = std::array::from_fn(|k| e[k] - t * q[k]);
        }
        e
    };
    let (u, w) = (project(a), project(b));
    let nu = dot(&u, &u).sqrt();
    let u: P<A, N> = std::array::from_fn(|k| u[k] / nu);
    let t = dot(&u, &w);
    let perp: P<A, N> = std::array::from_fn(|k| w[k] - t * u[k]);
    dot(&perp, &perp).sqrt() / dot(&w, &w).sqrt()
}

/// Helper for the checks: the crate's homogeneous weights at `x` (`None` on the boundary).
pub(crate) fn crate_weights<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    x: &Point<f64, N>,
    workspace: &mut crate::Workspace<f64, N>,
    out: &mut [f64],
) -> Result<Option<f64>, EvalError> {
    match coords.weights(x, workspace, out) {
        Ok(total) => Ok(Some(total)),
        Err(EvalError::OnBoundary { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}
