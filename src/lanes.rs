//! Several query points side by side: [`Lanes`] holds one value per point, and its
//! element-wise operations compile to SIMD instructions (AVX2 where the CPU has it: the kernels
//! that use it run under `pulp`'s run-time dispatch).
//!
//! Each lane performs exactly the IEEE operations a one-point evaluation performs, so kernels
//! written with it can give the same results bit for bit.

use crate::Real;
use std::ops::{Add, Div, Mul, Sub};

/// Points per block.
pub(crate) const LANES: usize = 4;

/// One value per lane; the element-wise operations below compile to SIMD instructions.
#[derive(Clone, Copy)]
pub(crate) struct Lanes<T>(pub(crate) [T; LANES]);

impl<T: Real> Lanes<T> {
    #[inline(always)]
    pub(crate) fn splat(x: T) -> Self {
        Self([x; LANES])
    }

    #[inline(always)]
    pub(crate) fn map(self, f: impl Fn(T) -> T) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    pub(crate) fn zip(self, other: Self, f: impl Fn(T, T) -> T) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i], other.0[i])))
    }

    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        self.map(|x| x.sqrt())
    }

    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        self.map(|x| x.abs())
    }

    /// Per lane: zero for a finite value, NaN for an infinite or NaN one (`x - x`), so a sum of
    /// these is zero exactly when every term was finite.
    #[allow(clippy::eq_op)]
    #[inline(always)]
    pub(crate) fn nan_unless_finite(self) -> Self {
        self.map(|x| x - x)
    }

    /// Per lane: the larger of the two (the first where they are unordered).
    #[inline(always)]
    pub(crate) fn max(self, other: Self) -> Self {
        self.zip(other, |a, b| if a > b { a } else { b })
    }

    /// Per lane: the smaller of the two (as `T::min`).
    #[inline(always)]
    pub(crate) fn min(self, other: Self) -> Self {
        self.zip(other, |a, b| a.min(b))
    }

    /// Per lane: `if c > 0 { a } else { b }`.
    #[inline(always)]
    pub(crate) fn select_positive(c: Self, a: Self, b: Self) -> Self {
        Self(std::array::from_fn(|i| {
            if c.0[i] > T::zero() {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }

    /// Per lane: `if c == 0 { a } else { b }`.
    #[inline(always)]
    pub(crate) fn select_zero(c: Self, a: Self, b: Self) -> Self {
        Self(std::array::from_fn(|i| {
            if c.0[i] == T::zero() {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }

    /// Per lane: `if c >= 0 { a } else { b }`.
    #[inline(always)]
    pub(crate) fn select_nonnegative(c: Self, a: Self, b: Self) -> Self {
        Self(std::array::from_fn(|i| {
            if c.0[i] >= T::zero() {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }
}

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<T: Real> $trait for Lanes<T> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                self.zip(other, |a, b| a $op b)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);
