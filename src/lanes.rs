//! Several query points side by side: [`Lanes`] holds one value per point and is a [`Num`], so
//! every formula written over [`Num`] evaluates four points at once (or [`WIDE`], eight, for the
//! kernels that take them). Its element-wise operations compile to SIMD instructions (AVX2, or
//! AVX-512 for some kernels, where the CPU has it: the kernels that use it run under `pulp`'s
//! run-time dispatch, see [`crate::kernel`]).
//!
//! Each lane performs exactly the IEEE operations a one-point evaluation performs, so a formula
//! evaluated with lanes gives the one-point results bit for bit.

use crate::num::{Mask, Num};
use crate::Real;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Points per block.
pub(crate) const LANES: usize = 4;

/// Points per block of the kernels that take eight (with AVX-512, one 512-bit register of
/// `f64`; see [`crate::kernel::arch`]).
pub(crate) const WIDE: usize = 8;

/// The bit mask with every lane of a block of [`LANES`] set (bit `i` for lane `i`).
pub(crate) const ALL_LANES: u32 = all_lanes::<LANES>();

/// The bit mask with each of `L` lanes set.
#[inline(always)]
pub(crate) const fn all_lanes<const L: usize>() -> u32 {
    (1 << L) - 1
}

/// One value per lane; the element-wise operations below compile to SIMD instructions.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lanes<T, const L: usize = LANES>(pub(crate) [T; L]);

/// One `bool` per lane: the outcome of comparing [`Lanes`]. Each lane is all ones (true) or
/// all zeros (false), the form of a SIMD comparison's result, so that masks combined across a
/// loop stay in vector registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LaneMask<const L: usize = LANES>([u64; L]);

impl<const L: usize> LaneMask<L> {
    /// The mask with `set[i]` in lane `i`.
    #[inline(always)]
    pub(crate) fn new(set: [bool; L]) -> Self {
        Self(std::array::from_fn(|i| if set[i] { u64::MAX } else { 0 }))
    }

    /// Whether lane `i` is set.
    #[inline(always)]
    pub(crate) fn lane(self, i: usize) -> bool {
        self.0[i] != 0
    }

    /// The lanes that are set, as a bit mask (bit `i` for lane `i`).
    #[inline(always)]
    pub(crate) fn bits(self) -> u32 {
        let mut bits = 0;
        for (i, m) in self.0.into_iter().enumerate() {
            bits |= ((m >> 63) as u32) << i;
        }
        bits
    }
}

impl<const L: usize> LaneMask<L> {
    /// The mask of the lanes whose bits are set in `bits`.
    #[inline(always)]
    pub(crate) fn from_bits(bits: u32) -> Self {
        Self::new(std::array::from_fn(|i| bits & (1 << i) != 0))
    }
}

impl<const L: usize> BitOr for LaneMask<L> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, other: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] | other.0[i]))
    }
}

impl<const L: usize> BitAnd for LaneMask<L> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] & other.0[i]))
    }
}

impl<const L: usize> Not for LaneMask<L> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(std::array::from_fn(|i| !self.0[i]))
    }
}

impl<const L: usize> Mask for LaneMask<L> {
    #[inline(always)]
    fn splat(value: bool) -> Self {
        Self::new([value; L])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.bits() != 0
    }
}

impl<T: Real, const L: usize> Lanes<T, L> {
    /// `f` applied to every lane. (By index, not with `array::map`, whose `try_map` the
    /// compiler does not always inline: a call out of a kernel runs without its instruction set
    /// and costs a `vzeroupper` and a stall each time.)
    #[inline(always)]
    pub(crate) fn map(self, f: impl Fn(T) -> T) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i])))
    }

    /// `f` applied lane by lane to `self` and `other`.
    #[inline(always)]
    pub(crate) fn zip(self, other: Self, f: impl Fn(T, T) -> T) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i], other.0[i])))
    }

    /// Lane by lane: `test(self, other)`.
    #[inline(always)]
    fn compare(self, other: Self, test: impl Fn(T, T) -> bool) -> LaneMask<L> {
        LaneMask::new(std::array::from_fn(|i| test(self.0[i], other.0[i])))
    }

    /// Per lane: zero for a finite value, NaN for an infinite or NaN one (`x - x`), so a sum of
    /// these is zero exactly when every term was finite.
    #[allow(clippy::eq_op)]
    #[inline(always)]
    pub(crate) fn nan_unless_finite(self) -> Self {
        self.map(|x| x - x)
    }
}

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<T: Real, const L: usize> $trait for Lanes<T, L> {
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

impl<T: Real, const L: usize> Neg for Lanes<T, L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

impl<T: Real, const L: usize> Num for Lanes<T, L> {
    type Scalar = T;
    type Mask = LaneMask<L>;

    #[inline(always)]
    fn splat(x: T) -> Self {
        Self([x; L])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(|x| <T as Num>::sqrt(x))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(|x| <T as Num>::abs(x))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.zip(other, <T as Num>::min)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.zip(other, <T as Num>::max)
    }
    #[inline(always)]
    fn lesser(self, other: Self) -> Self {
        self.zip(other, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    fn powi(self, k: i32) -> Self {
        self.map(|x| <T as Num>::powi(x, k))
    }
    #[inline(always)]
    fn powf(self, e: T) -> Self {
        self.map(|x| <T as Num>::powf(x, e))
    }
    #[inline(always)]
    fn ln(self) -> Self {
        self.map(<T as Num>::ln)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        self.map(<T as Num>::exp)
    }
    #[inline(always)]
    fn hypot(self, other: Self) -> Self {
        self.zip(other, <T as Num>::hypot)
    }
    #[inline(always)]
    fn ln_1p(self) -> Self {
        self.map(<T as Num>::ln_1p)
    }
    #[inline(always)]
    fn exp_m1(self) -> Self {
        self.map(<T as Num>::exp_m1)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> LaneMask<L> {
        self.compare(other, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> LaneMask<L> {
        self.compare(other, |a, b| a >= b)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> LaneMask<L> {
        self.compare(other, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, other: Self) -> LaneMask<L> {
        self.compare(other, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> LaneMask<L> {
        self.compare(other, |a, b| a == b)
    }
    #[inline(always)]
    fn is_finite(self) -> LaneMask<L> {
        LaneMask::new(std::array::from_fn(|i| <T as Num>::is_finite(self.0[i])))
    }
    #[inline(always)]
    fn select(mask: LaneMask<L>, a: Self, b: Self) -> Self {
        Self(std::array::from_fn(|i| {
            if mask.lane(i) {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }
}
