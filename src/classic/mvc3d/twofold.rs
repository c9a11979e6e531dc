//! Twice the working precision for the few small lengths the gradients need exactly: the
//! heights of the query point over a triangle's plane and over its edges' lines, from the exact
//! inputs (error-free sums and products: `two_sum`, and `two_prod` by a fused multiply-add).
//! Next to an edge these lengths `h` are far below the differences `P - X` they come from, whose
//! rounding (and that of the unit normals) would leave them an absolute error of `eps` times
//! the mesh's size: the values do not mind (they are continuous there), but the gradients vary
//! on the scale `h` and would lose `eps / h`.

use crate::Real;

/// `hi + lo`, with `|lo|` at most half a unit in the last place of `hi`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Twofold<T> {
    hi: T,
    lo: T,
}

/// `a + b = s + e` exactly.
#[inline(always)]
fn two_sum<T: Real>(a: T, b: T) -> (T, T) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a * b = p + e` exactly (the fused multiply-add rounds once).
#[inline(always)]
fn two_prod<T: Real>(a: T, b: T) -> (T, T) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl<T: Real> Twofold<T> {
    /// `a - b`, exactly.
    pub(super) fn difference(a: T, b: T) -> Self {
        let (hi, lo) = two_sum(a, -b);
        Self { hi, lo }
    }

    /// The nearest working-precision number.
    pub(super) fn value(self) -> T {
        self.hi + self.lo
    }

    fn renormalized(hi: T, lo: T) -> Self {
        let s = hi + lo;
        Self {
            hi: s,
            lo: lo - (s - hi),
        }
    }
}

impl<T: Real> std::ops::Add for Twofold<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        let (s, e) = two_sum(self.hi, o.hi);
        Self::renormalized(s, e + (self.lo + o.lo))
    }
}

impl<T: Real> std::ops::Neg for Twofold<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl<T: Real> std::ops::Sub for Twofold<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + -o
    }
}

impl<T: Real> std::ops::Mul for Twofold<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let (p, e) = two_prod(self.hi, o.hi);
        Self::renormalized(p, e + (self.hi * o.lo + self.lo * o.hi))
    }
}

/// `a x b`.
pub(super) fn cross<T: Real>(a: &[Twofold<T>; 3], b: &[Twofold<T>; 3]) -> [Twofold<T>; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a . b`.
pub(super) fn dot<T: Real>(a: &[Twofold<T>; 3], b: &[Twofold<T>; 3]) -> Twofold<T> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
