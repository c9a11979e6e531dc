//! The number type the formulas are written over.
//!
//! Every formula of the crate that is evaluated both for one point and for a block of points
//! (and, through the same code, with derivatives) is one generic function over [`Num`]: the
//! one-point paths instantiate it with the scalar `T`, the block kernels with
//! [`Lanes<T>`](crate::lanes::Lanes) (four points side by side). Each instantiation performs the
//! same IEEE operations in the same order, so the block kernels agree with the one-point paths
//! bit for bit by construction.
//!
//! The trait has only what the formulas use: arithmetic, square root, absolute value,
//! `min`/`max`, powers for the exponents, constants (`splat`),
//! comparisons that give a [`Mask`], and `select`. A comparison of lanes compares lane by lane;
//! `select` picks lane by lane. For the scalar a mask is a `bool` and `select` an `if`.

use crate::Real;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// The outcome of a comparison: one `bool` per point.
pub(crate) trait Mask:
    Copy + BitOr<Output = Self> + BitAnd<Output = Self> + Not<Output = Self>
{
    /// The same answer for every point.
    fn splat(value: bool) -> Self;
    /// Whether any point's answer is `true`.
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn splat(value: bool) -> Self {
        value
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

/// A number the formulas can be evaluated with: the scalar `T` itself, or several values of
/// `T` side by side. Every operation acts value by value, with the IEEE semantics of `T`.
pub(crate) trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The scalar each value is made of.
    type Scalar: Real;
    /// The outcome of comparing two of these.
    type Mask: Mask;

    /// The constant `x` (in every lane).
    fn splat(x: Self::Scalar) -> Self;
    /// The square root.
    fn sqrt(self) -> Self;
    /// The absolute value.
    fn abs(self) -> Self;
    /// The smaller of the two, as [`nalgebra::RealField::min`] (a NaN loses to a number).
    fn min(self, other: Self) -> Self;
    /// The larger of the two, as [`nalgebra::RealField::max`] (a NaN loses to a number).
    fn max(self, other: Self) -> Self;
    /// `self^k` for an integer `k`.
    fn powi(self, k: i32) -> Self;
    /// `self^e` for a real `e`.
    fn powf(self, e: Self::Scalar) -> Self;
    /// The natural logarithm.
    fn ln(self) -> Self;
    /// The exponential.
    fn exp(self) -> Self;
    /// `sqrt(self^2 + other^2)`, without overflow or underflow in the squares.
    fn hypot(self, other: Self) -> Self;
    /// `ln(1 + self)`, accurate for small `self`.
    fn ln_1p(self) -> Self;
    /// `exp(self) - 1`, accurate for small `self`.
    fn exp_m1(self) -> Self;

    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn eq(self, other: Self) -> Self::Mask;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> Self::Mask;

    /// `if mask { a } else { b }`, value by value.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;

    /// `self` where it is below `other`, else `other` (so `other` where either is NaN): one
    /// instruction (`minpd`) where [`Num::min`], which lets a number win over a NaN, takes three.
    #[inline(always)]
    fn lesser(self, other: Self) -> Self {
        Self::select(self.lt(other), self, other)
    }

    /// `self * s` for a constant `s` (the same operation as `self * Self::splat(s)`; a dual
    /// number skips the derivative of the constant).
    #[inline(always)]
    fn scale(self, s: Self::Scalar) -> Self {
        self * Self::splat(s)
    }

    /// `sum_i a[i] b[i]`, added in index order (`s + b[i].scale(a[i])` from the first
    /// product, 0 if `M = 0`), for
    /// `b[i]` that each depend on the `i`-th coordinate of the query point alone (the vertex
    /// differences `X - P`): a dual number's gradient is then `a[k] db[k] / dx_k` for each `k`,
    /// which it computes without the products with zeros.
    #[inline(always)]
    fn dot_separable<const M: usize>(a: &[Self::Scalar; M], b: &[Self; M]) -> Self {
        if M == 0 {
            return Self::zero();
        }
        let mut s = b[0].scale(a[0]);
        for i in 1..M {
            s = s + b[i].scale(a[i]);
        }
        s
    }

    /// `sum_i a[i] b[i]` (`a[0] b[0] + a[1] b[1] + ...`, in index order) for `a[i]` and `b[i]`
    /// that depend on the `i`-th coordinate of the query point alone (vertex differences in
    /// 2D): a dual number's gradient then has the diagonal terms only.
    #[inline(always)]
    fn products_separable<const M: usize>(a: &[Self; M], b: &[Self; M]) -> Self {
        let mut s = a[0] * b[0];
        for i in 1..M {
            s = s + a[i] * b[i];
        }
        s
    }

    /// `a ca - b cb` for constants `ca`, `cb`, where `a` depends on the `I`-th coordinate of the
    /// query point alone and `b` on the `J`-th (`I != J`; 2D cross products of vertex
    /// differences with constant vectors): a dual number skips the products with zeros.
    #[inline(always)]
    fn sub_scaled_separable<const I: usize, const J: usize>(
        a: Self,
        ca: Self::Scalar,
        b: Self,
        cb: Self::Scalar,
    ) -> Self {
        a.scale(ca) - b.scale(cb)
    }

    /// `self * (self / s)` (a square over a positive `s` without the square, which would
    /// underflow first): a dual number takes its gradient as `q (2 grad self - q grad s)` with
    /// `q = self / s`, one division where the chain rule through the quotient takes two.
    #[inline(always)]
    fn square_over(self, s: Self) -> Self {
        self * (self / s)
    }

    /// The constant 0.
    #[inline(always)]
    fn zero() -> Self {
        Self::splat(<Self::Scalar as num_traits::Zero>::zero())
    }
    /// The constant 1.
    #[inline(always)]
    fn one() -> Self {
        Self::splat(<Self::Scalar as num_traits::One>::one())
    }
}

impl<T: Real> Num for T {
    type Scalar = T;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: T) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        nalgebra::ComplexField::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        nalgebra::ComplexField::abs(self)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        nalgebra::RealField::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        nalgebra::RealField::max(self, other)
    }
    #[inline(always)]
    fn powi(self, k: i32) -> Self {
        nalgebra::ComplexField::powi(self, k)
    }
    #[inline(always)]
    fn powf(self, e: T) -> Self {
        nalgebra::ComplexField::powf(self, e)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        nalgebra::ComplexField::ln(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        nalgebra::ComplexField::exp(self)
    }
    #[inline(always)]
    fn hypot(self, other: Self) -> Self {
        nalgebra::ComplexField::hypot(self, other)
    }
    #[inline(always)]
    fn ln_1p(self) -> Self {
        nalgebra::ComplexField::ln_1p(self)
    }
    #[inline(always)]
    fn exp_m1(self) -> Self {
        nalgebra::ComplexField::exp_m1(self)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        nalgebra::ComplexField::is_finite(&self)
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask {
            a
        } else {
            b
        }
    }
}

/// The range of values [`reciprocals`] takes: `[1 / hi, hi]` with
/// `hi = largest finite^(1/4) / 16` (`2^252` in `f64`, `2^28` in `f32`), so that a product of
/// up to four of them, its reciprocal and every partial product stay normal and finite
/// (within `2^-1008 .. 2^1008` in `f64`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ProductRange<T> {
    hi: T,
}

impl<T: Real> ProductRange<T> {
    /// The range for `T`.
    pub(crate) fn new() -> Self {
        let quarter = crate::tolerance::largest_finite::<T>().sqrt().sqrt();
        Self {
            hi: quarter / crate::cast::<T>(16.0),
        }
    }
    /// The smallest magnitude in the range.
    pub(crate) fn lo(self) -> T {
        T::one() / self.hi
    }
}

/// `1 / a_k` for four numbers with one division: `r = 1 / ((a_0 a_1) (a_2 a_3))`, then
/// `1 / a_0 = (r a_2 a_3) a_1` and so on (three multiplications per value instead of a
/// division; each result within about two units in the last place of `1 / a_k`). The caller
/// makes sure every `|a_k|` is within [`ProductRange`] (else a result may have overflowed or
/// lost its precision). Every path that needs these reciprocals calls this, so they agree bit
/// for bit; a dual number differentiates it like any product.
#[inline(always)]
pub(crate) fn reciprocals<V: Num>(a: [V; 4]) -> [V; 4] {
    let p01 = a[0] * a[1];
    let p23 = a[2] * a[3];
    let r = V::one() / (p01 * p23);
    let (r01, r23) = (r * p23, r * p01);
    [r01 * a[1], r01 * a[0], r23 * a[3], r23 * a[2]]
}
