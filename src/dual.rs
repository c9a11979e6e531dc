//! A number with its gradient: the third instantiation of [`Num`], so the formulas written for
//! values also give derivatives (forward mode, one pass).
//!
//! `Dual<V, N>` holds a value `v` and its partial derivatives `g[k] = dv / dx_k` with respect to
//! the query point, for one point (`V = T`) or four side by side (`V = Lanes<T>`). Every
//! operation computes the value exactly as `V` would (the same IEEE operations, in the same
//! order), so values computed with duals equal those computed without, bit for bit; the
//! derivatives follow the chain rule.

use crate::num::Num;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value and its gradient with respect to the `N` coordinates of the query point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dual<V, const N: usize> {
    /// The value.
    pub v: V,
    /// `g[k] = dv / dx_k`.
    pub g: [V; N],
}

impl<V: Num, const N: usize> Dual<V, N> {
    /// The value `v` with gradient `g`.
    #[inline(always)]
    pub(crate) fn new(v: V, g: [V; N]) -> Self {
        Self { v, g }
    }

    /// The `k`-th coordinate of the query point, `x_k` (gradient: the unit vector `e_k`).
    #[inline(always)]
    pub(crate) fn variable(v: V, k: usize) -> Self {
        Self {
            v,
            g: std::array::from_fn(|j| if j == k { V::one() } else { V::zero() }),
        }
    }

    /// The same value with the gradient `g - v m`: the number times `exp(-m . x)`, to first
    /// order at the point (how the gradient passes centre the weights' log-gradients by their
    /// mean `m`, which the normalization cancels).
    #[inline(always)]
    pub(crate) fn centred(self, mean: &[V; N]) -> Self {
        Self::new(
            self.v,
            std::array::from_fn(|k| self.g[k] - self.v * mean[k]),
        )
    }

    /// `f(g[k])` for every `k` (by index: see [`crate::lanes::Lanes::map`]).
    #[inline(always)]
    fn map_g(self, f: impl Fn(V) -> V) -> [V; N] {
        std::array::from_fn(|k| f(self.g[k]))
    }
}

impl<V: Num, const N: usize> Add for Dual<V, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.v + o.v, std::array::from_fn(|k| self.g[k] + o.g[k]))
    }
}

impl<V: Num, const N: usize> Sub for Dual<V, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.v - o.v, std::array::from_fn(|k| self.g[k] - o.g[k]))
    }
}

impl<V: Num, const N: usize> Neg for Dual<V, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.v, self.map_g(|g| -g))
    }
}

// The product and quotient rules use + and - inside * and /.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<V: Num, const N: usize> Mul for Dual<V, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.v * o.v,
            std::array::from_fn(|k| self.g[k] * o.v + self.v * o.g[k]),
        )
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl<V: Num, const N: usize> Div for Dual<V, N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        // The value as V divides; the gradient with one more division, shared by the N
        // components.
        let v = self.v / o.v;
        let inv = V::one() / o.v;
        Self::new(v, std::array::from_fn(|k| (self.g[k] - v * o.g[k]) * inv))
    }
}

impl<V: Num, const N: usize> Num for Dual<V, N> {
    type Scalar = V::Scalar;
    type Mask = V::Mask;

    #[inline(always)]
    fn splat(x: Self::Scalar) -> Self {
        Self::new(V::splat(x), [V::zero(); N])
    }

    /// The square root; at 0 (where it has no derivative, e.g. a point on the line through
    /// an edge of a 3D facet) the gradient is taken as zero, never NaN.
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        let zero = s.eq(V::zero());
        let half_inv = V::select(zero, V::zero(), V::one() / (s + s));
        Self::new(s, self.map_g(|g| g * half_inv))
    }

    #[inline(always)]
    fn abs(self) -> Self {
        let negative = self.v.lt(V::zero());
        Self::new(self.v.abs(), self.map_g(|g| V::select(negative, -g, g)))
    }

    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // As V::min: the other where self is NaN.
        let take = self.v.le(o.v) | !o.v.eq(o.v);
        Self::select(take, self, o)
    }

    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let take = self.v.ge(o.v) | !o.v.eq(o.v);
        Self::select(take, self, o)
    }

    #[inline(always)]
    fn powi(self, k: i32) -> Self {
        let p = self.v.powi(k);
        let d = V::splat(nalgebra::convert(f64::from(k))) * self.v.powi(k - 1);
        Self::new(p, self.map_g(|g| d * g))
    }

    #[inline(always)]
    fn powf(self, e: Self::Scalar) -> Self {
        let p = self.v.powf(e);
        let one = <Self::Scalar as num_traits::One>::one();
        let d = V::splat(e) * self.v.powf(e - one);
        Self::new(p, self.map_g(|g| d * g))
    }

    #[inline(always)]
    fn ln(self) -> Self {
        let inv = V::one() / self.v;
        Self::new(self.v.ln(), self.map_g(|g| g * inv))
    }

    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.v.exp();
        Self::new(e, self.map_g(|g| e * g))
    }

    #[inline(always)]
    fn hypot(self, o: Self) -> Self {
        // d h = (a da + b db) / h, as (a / h) da + (b / h) db (no squares); 0 at h = 0.
        let h = self.v.hypot(o.v);
        let zero = h.eq(V::zero());
        let (a, b) = (
            V::select(zero, V::zero(), self.v / h),
            V::select(zero, V::zero(), o.v / h),
        );
        let mut g = self.g;
        for (k, gk) in g.iter_mut().enumerate() {
            *gk = a * self.g[k] + b * o.g[k];
        }
        Self::new(h, g)
    }

    #[inline(always)]
    fn ln_1p(self) -> Self {
        let inv = V::one() / (V::one() + self.v);
        Self::new(self.v.ln_1p(), self.map_g(|g| g * inv))
    }

    #[inline(always)]
    fn exp_m1(self) -> Self {
        let e = self.v.exp();
        Self::new(self.v.exp_m1(), self.map_g(|g| e * g))
    }

    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        self.v.gt(o.v)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        self.v.ge(o.v)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        self.v.lt(o.v)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self::Mask {
        self.v.le(o.v)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        self.v.eq(o.v)
    }
    /// Whether the value is finite (the gradient is checked where it is written).
    #[inline(always)]
    fn is_finite(self) -> Self::Mask {
        self.v.is_finite()
    }

    #[inline(always)]
    fn scale(self, s: Self::Scalar) -> Self {
        Self::new(self.v.scale(s), self.map_g(|g| g.scale(s)))
    }

    /// The value as `V` adds it; the gradient from the diagonal `db[k] / dx_k` alone (the
    /// other derivatives are zero by the trait's contract).
    #[inline(always)]
    fn dot_separable<const M: usize>(a: &[Self::Scalar; M], b: &[Self; M]) -> Self {
        let mut v = V::zero();
        if M > 0 {
            v = b[0].v.scale(a[0]);
            for i in 1..M {
                v = v + b[i].v.scale(a[i]);
            }
        }
        let g = std::array::from_fn(|k| {
            if k < M {
                b[k].g[k].scale(a[k])
            } else {
                V::zero()
            }
        });
        Self::new(v, g)
    }

    /// The value as `V` computes it; the gradient from the diagonal terms alone (by the
    /// trait's contract the others are zero).
    #[inline(always)]
    fn products_separable<const M: usize>(a: &[Self; M], b: &[Self; M]) -> Self {
        let mut v = a[0].v * b[0].v;
        for i in 1..M {
            v = v + a[i].v * b[i].v;
        }
        let g = std::array::from_fn(|k| {
            if k < M {
                a[k].g[k] * b[k].v + a[k].v * b[k].g[k]
            } else {
                V::zero()
            }
        });
        Self::new(v, g)
    }

    /// The value as `V` computes it; the gradient from `da / dx_I` and `db / dx_J` alone (by
    /// the trait's contract the others are zero).
    #[inline(always)]
    fn sub_scaled_separable<const I: usize, const J: usize>(
        a: Self,
        ca: Self::Scalar,
        b: Self,
        cb: Self::Scalar,
    ) -> Self {
        let v = a.v.scale(ca) - b.v.scale(cb);
        let g = std::array::from_fn(|k| {
            if k == I {
                a.g[I].scale(ca)
            } else if k == J {
                -b.g[J].scale(cb)
            } else {
                V::zero()
            }
        });
        Self::new(v, g)
    }

    /// The value as `V` computes it (`h * (h / s)`); the gradient
    /// `d(h^2 / s) = q (2 dh - q ds)` with `q = h / s`, without a second division.
    #[inline(always)]
    fn square_over(self, s: Self) -> Self {
        let q = self.v / s.v;
        Self::new(
            self.v * q,
            std::array::from_fn(|k| q * ((self.g[k] + self.g[k]) - q * s.g[k])),
        )
    }

    #[inline(always)]
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self {
        Self::new(
            V::select(mask, a.v, b.v),
            std::array::from_fn(|k| V::select(mask, a.g[k], b.g[k])),
        )
    }
}

/// Writes `grad lambda_v = (grad w_v - lambda_v grad W) / W` (`lambda_v = w_v / W`) into row
/// `v` of `gradients` for every one of the `n` weights `weight(v)` but the one with the
/// largest coordinate (the first on ties), and that one as minus the sum of the others: next
/// to a vertex its weight's gradient is large and its coordinate near 1, so the quotient rule
/// would cancel there, while the others' terms are of the size of their results. Whether `W`
/// is nonzero and every gradient finite. (For one point, [`quotient_rule_with`].)
#[inline(always)]
pub(crate) fn quotient_rule<T: crate::Real, const N: usize>(
    n: usize,
    weight: impl Fn(usize) -> Dual<T, N>,
    total: Dual<T, N>,
    gradients: &mut [T],
) -> bool {
    let inv = T::one() / total.v;
    if !(inv.is_finite() && total.v != T::zero()) {
        return false;
    }
    let put = |v: usize, g: [T; N]| {
        if let Some(row) = gradients.get_mut(v * N..v * N + N) {
            row.copy_from_slice(&g);
        }
    };
    let (dominant, g, ok) = quotient_rule_with(n, weight, total, |_, _| {}, put);
    let dominant = nalgebra::try_convert::<T, f64>(dominant).map_or(0, |d| d as usize);
    if let Some(row) = gradients.get_mut(dominant * N..dominant * N + N) {
        row.copy_from_slice(&g);
    }
    ok
}

/// The quotient rule of [`quotient_rule`] for one point (`V = T`) or several side by side
/// (`V = Lanes<T>`, lane by lane as one point): `value(v, lambda_v)` for every weight, then
/// `row(v, grad lambda_v)` for every weight (the dominant's, the largest `|lambda_v|` of its
/// lane and the first on ties, with a value the caller replaces). Returns the dominant's
/// index (as a number), its gradient (minus the sum of the others') and whether `1 / W` is
/// finite, `W` nonzero and every other gradient finite.
#[inline(always)]
pub(crate) fn quotient_rule_with<V: Num, const N: usize>(
    n: usize,
    weight: impl Fn(usize) -> Dual<V, N>,
    total: Dual<V, N>,
    mut value: impl FnMut(usize, V),
    mut row: impl FnMut(usize, [V; N]),
) -> (V, [V; N], V::Mask) {
    let index = |v: usize| V::splat(nalgebra::convert::<f64, V::Scalar>(v as f64));
    let inv = V::one() / total.v;
    let mut ok = inv.is_finite() & !total.v.eq(V::zero());
    let (mut largest, mut dominant) = (-V::one(), V::zero());
    for v in 0..n {
        let l = weight(v).v * inv;
        value(v, l);
        let a = l.abs();
        let larger = a.gt(largest);
        largest = V::select(larger, a, largest);
        dominant = V::select(larger, index(v), dominant);
    }
    let mut sum = [V::zero(); N];
    for v in 0..n {
        let w = weight(v);
        let l = w.v * inv;
        let g: [V; N] = std::array::from_fn(|k| (w.g[k] - l * total.g[k]) * inv);
        let other = !dominant.eq(index(v));
        for k in 0..N {
            sum[k] = V::select(other, sum[k] + g[k], sum[k]);
            ok = ok & (!other | g[k].is_finite());
        }
        row(v, g);
    }
    (dominant, sum.map(|s| -s), ok)
}

#[cfg(test)]
mod tests {
    use super::Dual;
    use crate::num::Num;

    /// `f(x, y) = sqrt(x^2 + y^2) / (x y) + x^3 - |y|` and its gradient by hand.
    #[test]
    fn derivatives_follow_the_chain_rule() {
        let (x, y) = (0.7f64, -1.3f64);
        let dx = Dual::<f64, 2>::variable(x, 0);
        let dy = Dual::<f64, 2>::variable(y, 1);
        let f = (dx * dx + dy * dy).sqrt() / (dx * dy) + dx.powi(3) - dy.abs();
        let r = (x * x + y * y).sqrt();
        let value = r / (x * y) + x.powi(3) - y.abs();
        let fx = (x / r) / (x * y) - r / (x * x * y) + 3.0 * x * x;
        let fy = (y / r) / (x * y) - r / (x * y * y) + 1.0;
        assert_eq!(f.v, value);
        assert!((f.g[0] - fx).abs() < 1e-14 * fx.abs().max(1.0));
        assert!((f.g[1] - fy).abs() < 1e-14 * fy.abs().max(1.0));
        let p = dx.powf(2.5);
        assert!((p.g[0] - 2.5 * x.powf(1.5)).abs() < 1e-15);
        // The square root at zero has a zero (not NaN) gradient.
        let z = (dx - dx).sqrt();
        assert_eq!(z.g, [0.0, 0.0]);
        // min and max pick a whole number by value.
        let m = dx.min(dy);
        assert_eq!((m.v, m.g), (y, [0.0, 1.0]));
    }

    /// `hypot`, `ln_1p` and `exp_m1` against their derivatives by hand, and `hypot` where the
    /// squares would overflow or underflow.
    #[test]
    fn hypot_ln_1p_and_exp_m1_follow_the_chain_rule() {
        let (x, y) = (0.7f64, -1.3f64);
        let dx = Dual::<f64, 2>::variable(x, 0);
        let dy = Dual::<f64, 2>::variable(y, 1);
        let h = dx.hypot(dy);
        let r = x.hypot(y);
        assert_eq!(h.v, r);
        assert!((h.g[0] - x / r).abs() < 1e-16 && (h.g[1] - y / r).abs() < 1e-16);
        let l = (dx * dy).ln_1p();
        assert_eq!(l.v, (x * y).ln_1p());
        assert!((l.g[0] - y / (1.0 + x * y)).abs() < 1e-15);
        assert!((l.g[1] - x / (1.0 + x * y)).abs() < 1e-15);
        let e = (dx * dy).exp_m1();
        assert_eq!(e.v, (x * y).exp_m1());
        assert!((e.g[0] - y * (x * y).exp()).abs() < 1e-15);
        for s in [1e-200, 1e200] {
            let big =
                Dual::<f64, 2>::new(3.0 * s, [1.0, 0.0]).hypot(Dual::new(4.0 * s, [0.0, 1.0]));
            assert!((big.v / (5.0 * s) - 1.0).abs() < 1e-15);
            assert!((big.g[0] - 0.6).abs() < 1e-15 && (big.g[1] - 0.8).abs() < 1e-15);
        }
        let zero = (dx - dx).hypot(dy - dy);
        assert_eq!((zero.v, zero.g), (0.0, [0.0, 0.0]));
    }
}
