//! Double-double arithmetic (about 32 significant digits) and the small number trait the
//! literal formulas are written over.

use std::cmp::Ordering;
use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The operations the paper's literal formulas ([`super::Literal`]) need, implemented for `f64`
/// and for [`DoubleDouble`]: each formula is written once and evaluated in either.
pub trait Arithmetic:
    Copy
    + fmt::Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The unit roundoff of the type (`2^-53` for `f64`, `2^-104` for double-double).
    const EPSILON: f64;
    /// The value of an `f64` (exact).
    fn from_f64(x: f64) -> Self;
    /// The nearest `f64`.
    fn to_f64(self) -> f64;
    /// The square root; zero for zero and for negative arguments (which only rounding produces
    /// in the formulas, e.g. a Gram determinant of a flat simplex).
    fn sqrt(self) -> Self;
    /// `e^x`.
    fn exp(self) -> Self;
    /// The natural logarithm (`x > 0`; negative infinity for `x <= 0`).
    fn ln(self) -> Self;
    /// Zero.
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    /// One.
    fn one() -> Self {
        Self::from_f64(1.0)
    }
    /// The absolute value.
    fn abs(self) -> Self {
        if self < Self::zero() {
            -self
        } else {
            self
        }
    }
    /// `x^k` by repeated multiplication (`k` may be negative).
    fn powi(self, k: i32) -> Self {
        let mut r = Self::one();
        let mut base = self;
        let mut e = k.unsigned_abs();
        while e > 0 {
            if e & 1 == 1 {
                r = r * base;
            }
            base = base * base;
            e >>= 1;
        }
        if k < 0 {
            Self::one() / r
        } else {
            r
        }
    }
    /// `x^e` for `x >= 0`: by [`powi`](Self::powi) for integer `e`, by a square root for half
    /// integers, and as `exp(e ln x)` otherwise.
    fn powf(self, e: f64) -> Self {
        if e == e.round() && e.abs() <= 1024.0 {
            return self.powi(e as i32);
        }
        let twice = 2.0 * e;
        if twice == twice.round() && twice.abs() <= 1024.0 {
            return self.sqrt().powi(twice as i32);
        }
        if self <= Self::zero() {
            return if e > 0.0 {
                Self::zero()
            } else {
                Self::from_f64(f64::INFINITY)
            };
        }
        (Self::from_f64(e) * self.ln()).exp()
    }
}

impl Arithmetic for f64 {
    const EPSILON: f64 = f64::EPSILON / 2.0;
    fn from_f64(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn sqrt(self) -> Self {
        if self > 0.0 {
            f64::sqrt(self)
        } else {
            0.0
        }
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn ln(self) -> Self {
        if self > 0.0 {
            f64::ln(self)
        } else {
            f64::NEG_INFINITY
        }
    }
    fn powf(self, e: f64) -> Self {
        if self <= 0.0 {
            return if e > 0.0 { 0.0 } else { f64::INFINITY };
        }
        f64::powf(self, e)
    }
}

/// A double-double number: the unevaluated sum `hi + lo` of two `f64` with `|lo| <= ulp(hi)/2`,
/// about 32 significant digits (Dekker, Knuth; the algorithms of the QD library).
///
/// Every `f64` is exactly representable, so the literal formulas evaluated in it see the exact
/// floating-point inputs; the result, rounded to `f64`, is what a correctly rounded evaluation
/// would give except in extreme cancellation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoubleDouble {
    /// The leading part.
    pub hi: f64,
    /// The trailing part.
    pub lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// ln 2 in double-double (the QD library's constant).
const LN2: DoubleDouble = DoubleDouble {
    hi: std::f64::consts::LN_2,
    lo: 2.319_046_813_846_299_6e-17,
};

impl DoubleDouble {
    /// Zero.
    pub const ZERO: DoubleDouble = DoubleDouble { hi: 0.0, lo: 0.0 };
    /// One.
    pub const ONE: DoubleDouble = DoubleDouble { hi: 1.0, lo: 0.0 };

    /// The double-double equal to `x`.
    pub fn new(x: f64) -> DoubleDouble {
        DoubleDouble { hi: x, lo: 0.0 }
    }
    /// The absolute value.
    pub fn abs(self) -> DoubleDouble {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }
    /// The square root (one Newton step from the `f64` root); zero for `x <= 0`.
    pub fn sqrt(self) -> DoubleDouble {
        if self.hi <= 0.0 {
            return DoubleDouble::ZERO;
        }
        let s = DoubleDouble::new(self.hi.sqrt());
        s + (self - s * s) / (s * DoubleDouble::new(2.0))
    }
    /// `x^k` by repeated multiplication.
    pub fn powi(self, k: i32) -> DoubleDouble {
        Arithmetic::powi(self, k)
    }
    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
    /// `self < other`.
    pub fn lt(self, other: DoubleDouble) -> bool {
        self.hi < other.hi || (self.hi == other.hi && self.lo < other.lo)
    }
    /// Multiplies by a power of two `2^k` (exact unless it overflows or underflows).
    fn ldexp(self, k: i32) -> DoubleDouble {
        // In two steps, so that 2^k itself stays finite for |k| up to about 2000.
        let (a, b) = (k / 2, k - k / 2);
        let fa = 2f64.powi(a);
        let fb = 2f64.powi(b);
        DoubleDouble {
            hi: self.hi * fa * fb,
            lo: self.lo * fa * fb,
        }
    }
}

impl From<f64> for DoubleDouble {
    fn from(x: f64) -> Self {
        DoubleDouble::new(x)
    }
}

impl fmt::Display for DoubleDouble {
    /// The leading and trailing parts, e.g. `0.3333333333333333 + 1.850371707708594e-17`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:e} + {:e}", self.hi, self.lo)
    }
}

impl PartialOrd for DoubleDouble {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        match self.hi.partial_cmp(&other.hi) {
            Some(Ordering::Equal) => self.lo.partial_cmp(&other.lo),
            o => o,
        }
    }
}

impl Add for DoubleDouble {
    type Output = DoubleDouble;
    fn add(self, y: DoubleDouble) -> DoubleDouble {
        let (s, e) = two_sum(self.hi, y.hi);
        let (t, f) = two_sum(self.lo, y.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        DoubleDouble { hi, lo }
    }
}

impl Neg for DoubleDouble {
    type Output = DoubleDouble;
    fn neg(self) -> DoubleDouble {
        DoubleDouble {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for DoubleDouble {
    type Output = DoubleDouble;
    fn sub(self, y: DoubleDouble) -> DoubleDouble {
        self + (-y)
    }
}

impl Mul for DoubleDouble {
    type Output = DoubleDouble;
    fn mul(self, y: DoubleDouble) -> DoubleDouble {
        let p = self.hi * y.hi;
        let e = self.hi.mul_add(y.hi, -p) + (self.hi * y.lo + self.lo * y.hi);
        let (hi, lo) = quick_two_sum(p, e);
        DoubleDouble { hi, lo }
    }
}

impl Div for DoubleDouble {
    type Output = DoubleDouble;
    fn div(self, y: DoubleDouble) -> DoubleDouble {
        let q1 = self.hi / y.hi;
        let r = self - y * DoubleDouble::new(q1);
        let q2 = r.hi / y.hi;
        let r = r - y * DoubleDouble::new(q2);
        let q3 = r.hi / y.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        DoubleDouble { hi, lo } + DoubleDouble::new(q3)
    }
}

impl Arithmetic for DoubleDouble {
    const EPSILON: f64 = 4.930_380_657_631_324e-32; // 2^-104
    fn from_f64(x: f64) -> Self {
        DoubleDouble::new(x)
    }
    fn to_f64(self) -> f64 {
        DoubleDouble::to_f64(self)
    }
    fn sqrt(self) -> Self {
        DoubleDouble::sqrt(self)
    }
    fn abs(self) -> Self {
        DoubleDouble::abs(self)
    }
    /// Argument reduction `x = k ln 2 + 16 r`, a Taylor series for `e^r`, four squarings.
    fn exp(self) -> Self {
        if self.hi > 709.8 {
            return DoubleDouble::new(f64::INFINITY);
        }
        if self.hi < -745.2 {
            return DoubleDouble::ZERO;
        }
        let k = (self.hi / LN2.hi).round();
        let r = (self - LN2 * DoubleDouble::new(k)) * DoubleDouble::new(1.0 / 16.0);
        let mut term = DoubleDouble::ONE;
        let mut sum = DoubleDouble::ONE;
        for n in 1..=24 {
            term = term * r / DoubleDouble::new(n as f64);
            sum = sum + term;
            if term.hi.abs() < 1e-36 {
                break;
            }
        }
        for _ in 0..4 {
            sum = sum * sum;
        }
        sum.ldexp(k as i32)
    }
    /// Two Newton steps `y + x e^-y - 1` from the `f64` logarithm (one leaves an error of
    /// `(y eps)^2 / 2`, too much for large `|y|`).
    fn ln(self) -> Self {
        if self.hi <= 0.0 {
            return DoubleDouble::new(f64::NEG_INFINITY);
        }
        let mut y = DoubleDouble::new(self.hi.ln());
        for _ in 0..2 {
            y = y + self * (-y).exp() - DoubleDouble::ONE;
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DoubleDouble, b: DoubleDouble, tol: f64) -> bool {
        ((a - b).to_f64()).abs() <= tol * b.to_f64().abs().max(1e-300)
    }

    #[test]
    fn exp_and_ln_keep_thirty_digits() {
        let e = DoubleDouble {
            hi: std::f64::consts::E,
            lo: 1.445_646_891_729_250_2e-16,
        };
        assert!(close(DoubleDouble::ONE.exp(), e, 1e-30));
        assert!(close(e.ln(), DoubleDouble::ONE, 1e-30));
        assert!(close(DoubleDouble::new(2.0).ln(), LN2, 1e-30));
        // exp amplifies the rounding of its argument y by |y|: allow 1e-31 |ln x|. (Near
        // 1e+-300 the trailing part of a double-double is subnormal: fewer digits there.)
        for x in [1e-200, 1e-20, 0.3, 7.0, 1e10, 1e200] {
            let tol = 1e-31 * x.ln().abs().max(10.0);
            let x = DoubleDouble::new(x);
            assert!(close(x.ln().exp(), x, tol), "{x}");
        }
        // x^1.5 two ways: exp(1.5 ln x) and sqrt(x)^3.
        let x = DoubleDouble::new(0.7);
        let a = (DoubleDouble::new(1.5) * x.ln()).exp();
        assert!(close(a, x.sqrt().powi(3), 1e-30));
        assert!(close(
            x.powf(1.25),
            (DoubleDouble::new(1.25) * x.ln()).exp(),
            0.0
        ));
    }

    #[test]
    fn powi_and_sqrt() {
        let x = DoubleDouble::new(3.0);
        assert_eq!(x.powi(3), DoubleDouble::new(27.0));
        let third = x.powi(-1);
        assert!(((third * x) - DoubleDouble::ONE).to_f64().abs() < 1e-31);
        let r2 = DoubleDouble::new(2.0).sqrt();
        assert!((r2 * r2 - DoubleDouble::new(2.0)).to_f64().abs() < 1e-31);
        assert_eq!(DoubleDouble::new(-1.0).sqrt(), DoubleDouble::ZERO);
    }
}
