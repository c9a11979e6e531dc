//! Exponents, classified once at construction: `beta` (the fall-off of the family's weights)
//! and `alpha` (the weight function `c = r^alpha`). Every path raises a number to a power
//! through [`Power::apply`], so the special values (0, 1, 2, small integers) are recognised in
//! one place and evaluated exactly and fast.

use crate::num::Num;
use crate::tolerance::LARGEST_INTEGER_EXPONENT;
use crate::{cast, Real};

/// How to raise a number to a fixed exponent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Power<T> {
    /// `x^0 = 1`.
    Zero,
    /// `x^1 = x`.
    One,
    /// `x^2 = x * x`.
    Two,
    /// `x^k` by `powi` (an integer exponent up to [`LARGEST_INTEGER_EXPONENT`]).
    Integer(i32),
    /// `x^e` by `powf`.
    Real(T),
}

impl<T: Real> Power<T> {
    /// The fall-off exponent `beta >= 1`: 1, 2, other integers up to
    /// [`LARGEST_INTEGER_EXPONENT`], or any other real.
    pub(crate) fn beta(beta: T) -> Self {
        if beta == T::one() {
            Power::One
        } else if beta == cast::<T>(2.0) {
            Power::Two
        } else if beta == beta.round() && beta <= cast::<T>(LARGEST_INTEGER_EXPONENT as f64) {
            // Counted, not converted: T need not convert to an integer.
            let mut k = 0i32;
            let mut b = beta;
            while b >= T::one() {
                b -= T::one();
                k += 1;
            }
            Power::Integer(k)
        } else {
            Power::Real(beta)
        }
    }

    /// The exponent `alpha` of `c = r^alpha` (any finite real): 0, 1 and 2 exactly, any other
    /// value by `powf`.
    pub(crate) fn alpha(alpha: T) -> Self {
        if alpha == T::zero() {
            Power::Zero
        } else if alpha == T::one() {
            Power::One
        } else if alpha == cast::<T>(2.0) {
            Power::Two
        } else {
            Power::Real(alpha)
        }
    }

    /// `x^self`.
    #[inline(always)]
    pub(crate) fn apply<V: Num<Scalar = T>>(self, x: V) -> V {
        match self {
            Power::Zero => V::one(),
            Power::One => x,
            Power::Two => x * x,
            Power::Integer(k) => x.powi(k),
            Power::Real(e) => x.powf(e),
        }
    }

    /// The exponent as a number.
    pub(crate) fn value(self) -> T {
        match self {
            Power::Zero => T::zero(),
            Power::One => T::one(),
            Power::Two => cast::<T>(2.0),
            Power::Integer(k) => cast::<T>(f64::from(k)),
            Power::Real(e) => e,
        }
    }
}
