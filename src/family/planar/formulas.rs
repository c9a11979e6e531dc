//! The formulas of the 2D fast paths, written once over [`Num`]: the one-point paths
//! ([`Planar::evaluate`](super::Planar), [`Ring::evaluate`](super::Ring)) call them with the
//! scalar, the block kernels with [`Lanes`](crate::lanes::Lanes).
//!
//! With `D_v = X - P_v`, `r_v = |D_v|`, a segment `(s, t)` with `e = P_t - P_s` and
//! `A2 = D_s x D_t` (computed as `-(D_s x e)`, exact far away):
//!
//! ```text
//! d = |D_s| + |D_t| - |e| = 2 (r_s r_t + D_s.D_t) / (r_s + r_t + |e|)
//! r_s r_t + D_s.D_t = A2^2 / (r_s r_t - D_s.D_t)      (used when D_s.D_t < 0)
//! ```
//!
//! so `1 / d` costs one division and never cancels. A corner `(a, r, b)` with segments `f1`,
//! `f2` then has the weight `omega = (1 / (d1 d2))^beta r_r^alpha` and contributes
//! `omega V^a = omega coef_a A2(f2)`, `omega V^b = omega coef_b A2(f1)`,
//! `omega V^r = omega (D_a x g)` and `omega Vol(S)` to `W`.

use crate::dual::Dual;
use crate::num::Num;
use crate::power::Power;
use crate::Real;

/// `X - P` and `|X - P|` for one vertex.
#[derive(Clone, Copy)]
pub(crate) struct Offset<V> {
    pub x: V,
    pub y: V,
    pub r: V,
}

/// `X - P` and its length, for the (scaled) point `(xs, ys)` and vertex `(px, py)`.
#[inline(always)]
pub(crate) fn offset<T: Real, V: Num<Scalar = T>>(xs: V, ys: V, px: T, py: T) -> Offset<V> {
    let x = xs - V::splat(px);
    let y = ys - V::splat(py);
    Offset {
        x,
        y,
        r: V::products_separable(&[x, y], &[x, y]).sqrt(),
    }
}

/// A segment's `1 / d` as a numerator and a denominator, and `A2`.
#[derive(Clone, Copy)]
pub(crate) struct SegmentTerms<V> {
    pub num: V,
    pub den: V,
    pub a2: V,
}

impl<V: Num> SegmentTerms<V> {
    /// `1 / d`.
    #[inline(always)]
    pub(crate) fn inv_d(self) -> V {
        self.num / self.den
    }

    /// Whether the point is on the segment: `d <= tau` (as `den <= tau num`, no division).
    #[inline(always)]
    pub(crate) fn on(self, tau: V::Scalar) -> V::Mask {
        self.den.le(V::splat(tau) * self.num)
    }
}

/// The segment from `s = X - P_s` to `t = X - P_t`, whose edge `P_t - P_s` is `(ex, ey)` of
/// length `len`.
#[inline(always)]
pub(crate) fn segment<T: Real, V: Num<Scalar = T>>(
    s: Offset<V>,
    t: Offset<V>,
    ex: T,
    ey: T,
    len: T,
) -> SegmentTerms<V> {
    let two = T::one() + T::one();
    let a2 = V::sub_scaled_separable::<1, 0>(s.y, ex, s.x, ey);
    let dot = V::products_separable(&[s.x, s.y], &[t.x, t.y]);
    let p = s.r * t.r + dot.abs();
    let sum = s.r + t.r + V::splat(len);
    // num = sum and den = 2 p where D >= 0, num = sum p and den = 2 A2^2 where not (the
    // factors chosen first, so each path multiplies once).
    let positive = dot.ge(V::zero());
    SegmentTerms {
        num: sum * V::select(positive, V::one(), p),
        den: V::select(positive, p, a2 * a2).scale(two),
        a2,
    }
}

/// A segment's `1 / d` and `A2` with their gradients (the gradient passes'
/// [`segment`]), from the offsets of its ends with theirs: the values are [`segment`]'s, with
/// `V` (so bit for bit the value path's); the gradients are those of `d = r_s + r_t - |e|` and
/// `A2 = D_s x e`,
///
/// ```text
/// grad (1 / d) = -(1 / d)^2 (grad r_s + grad r_t),    grad A2 = grad D_s x e,
/// ```
///
/// with `grad r` the unit vector from the vertex (the offsets' own gradients). Next to the
/// segment, `grad r_s + grad r_t` cancels to an absolute accuracy of `eps`: an error of the
/// log-gradient of `1 / d` that both of the segment's corners share, which the centring of the
/// weights' gradients takes out (`family::gradient`). Differentiating the value formula's
/// steps instead (num, den, their quotient) costs about three times as much.
#[inline(always)]
pub(crate) fn segment_gradient<T: Real, V: Num<Scalar = T>, const N: usize>(
    s: Offset<Dual<V, N>>,
    t: Offset<Dual<V, N>>,
    ex: T,
    ey: T,
    len: T,
) -> SegmentGradient<V, N> {
    let value = |o: Offset<Dual<V, N>>| Offset {
        x: o.x.v,
        y: o.y.v,
        r: o.r.v,
    };
    let terms = segment(value(s), value(t), ex, ey, len);
    let inv_d = terms.inv_d();
    let minus_square = -(inv_d * inv_d);
    SegmentGradient {
        terms,
        inv_d: Dual::new(
            inv_d,
            std::array::from_fn(|k| minus_square * (s.r.g[k] + t.r.g[k])),
        ),
        a2: Dual::sub_scaled_separable::<1, 0>(s.y, ex, s.x, ey),
    }
}

/// What a pass takes of each segment: where the point is on it (`d <= tau`), its `1 / d` and
/// its `A2`, as values ([`Values`], by [`segment`]) or with their gradients
/// ([`WithGradients`], by [`segment_gradient`]), so the passes over the segments are written
/// once for both.
pub(crate) trait SegmentForm<T: Real, D: Num<Scalar = T>> {
    /// The segment from `s` to `t` with edge `(ex, ey)` of length `len`.
    fn parts(s: Offset<D>, t: Offset<D>, ex: T, ey: T, len: T, tau: T) -> (D::Mask, D, D);
}

/// The segments' values ([`segment`]).
pub(crate) struct Values;

impl<T: Real, V: Num<Scalar = T>> SegmentForm<T, V> for Values {
    #[inline(always)]
    fn parts(s: Offset<V>, t: Offset<V>, ex: T, ey: T, len: T, tau: T) -> (V::Mask, V, V) {
        let terms = segment(s, t, ex, ey, len);
        (terms.on(tau), terms.inv_d(), terms.a2)
    }
}

/// The segments with their gradients ([`segment_gradient`]).
pub(crate) struct WithGradients;

impl<T: Real, V: Num<Scalar = T>, const N: usize> SegmentForm<T, Dual<V, N>> for WithGradients {
    #[inline(always)]
    fn parts(
        s: Offset<Dual<V, N>>,
        t: Offset<Dual<V, N>>,
        ex: T,
        ey: T,
        len: T,
        tau: T,
    ) -> (V::Mask, Dual<V, N>, Dual<V, N>) {
        let sg = segment_gradient(s, t, ex, ey, len);
        (sg.terms.on(tau), sg.inv_d, sg.a2)
    }
}

/// A segment's terms ([`SegmentTerms`], for the test of a point on it) and its `1 / d` and
/// `A2` with their gradients ([`segment_gradient`]).
#[derive(Clone, Copy)]
pub(crate) struct SegmentGradient<V, const N: usize> {
    pub terms: SegmentTerms<V>,
    pub inv_d: Dual<V, N>,
    pub a2: Dual<V, N>,
}

/// The corner weight's exponents: `omega = (1 / (d1 d2))^beta r^alpha` with beta in {1, 2} and
/// alpha in {0, 1, 2} (the shapes of the 2D fast paths).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CornerWeight<T> {
    pub beta: Power<T>,
    pub alpha: Power<T>,
}

impl<T: Real> CornerWeight<T> {
    /// The fast paths' weight for `beta` and `c = r^alpha`, if they take it.
    pub(crate) fn new(beta: Power<T>, alpha: Power<T>) -> Option<Self> {
        let fast = matches!(beta, Power::One | Power::Two)
            && matches!(alpha, Power::Zero | Power::One | Power::Two);
        fast.then_some(Self { beta, alpha })
    }

    /// The weight with the exponents given as constants (0, 1 or 2), for the kernels compiled
    /// once per weight.
    #[inline(always)]
    fn constant<const BETA: u8, const ALPHA: u8>() -> Self {
        Self {
            beta: Self::power(BETA),
            alpha: Self::power(ALPHA),
        }
    }

    /// The power 0, 1 or 2 (and its code, [`Self::code`]).
    #[inline(always)]
    fn power(code: u8) -> Power<T> {
        match code {
            0 => Power::Zero,
            1 => Power::One,
            _ => Power::Two,
        }
    }

    /// The code of a power 0, 1 or 2.
    #[inline(always)]
    fn code(power: Power<T>) -> u8 {
        match power {
            Power::Zero => 0,
            Power::One => 1,
            _ => 2,
        }
    }

    /// `omega` of a corner from the `1 / d` of its two segments and the distance `r` to its
    /// vertex.
    #[inline(always)]
    pub(crate) fn apply<V: Num<Scalar = T>>(self, inv_d1: V, inv_d2: V, r: V) -> V {
        let distances = self.beta.apply(inv_d1 * inv_d2);
        match self.alpha {
            // (No product with 1: a dual number would still multiply its value by zeros.)
            Power::Zero => distances,
            alpha => distances * alpha.apply(r),
        }
    }

    /// `op` run with this weight as a compile-time constant (one monomorphized kernel per
    /// weight, so its branches vanish from the loops).
    #[inline(always)]
    pub(crate) fn dispatch<O: WithCornerWeight<T>>(self, op: O) -> O::Output {
        match (Self::code(self.beta), Self::code(self.alpha)) {
            (1, 0) => op.run(Self::constant::<1, 0>()),
            (1, 1) => op.run(Self::constant::<1, 1>()),
            (1, _) => op.run(Self::constant::<1, 2>()),
            (_, 0) => op.run(Self::constant::<2, 0>()),
            (_, 1) => op.run(Self::constant::<2, 1>()),
            (_, _) => op.run(Self::constant::<2, 2>()),
        }
    }
}

/// An operation to run with a [`CornerWeight`] known at compile time.
pub(crate) trait WithCornerWeight<T> {
    type Output;
    /// Runs with `weight` (a constant after inlining).
    fn run(self, weight: CornerWeight<T>) -> Self::Output;
}

/// A corner's contributions: `omega V^a`, `omega V^b`, `omega V^r` and `omega Vol(S)`.
#[derive(Clone, Copy)]
pub(crate) struct CornerTerms<V> {
    pub to_a: V,
    pub to_b: V,
    pub to_r: V,
    pub to_w: V,
}

/// The precomputed data of a corner `(a, r, b)`: `V^a = coef_a A2(f2)`, `V^b = coef_b A2(f1)`
/// (times `m sin(phi)`), `V^r = D_a x g` with `g = m sin(phi) (P_b - P_a) / 2`, and
/// `vw = m sin(phi) Vol(S)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CornerData<T> {
    pub coef_a: T,
    pub coef_b: T,
    pub gx: T,
    pub gy: T,
    pub vw: T,
}

/// The contributions of a corner of weight `w`, from the `A2` of its segments `f1 = (a, r)` and
/// `f2 = (r, b)` and `D_a = X - P_a`.
#[inline(always)]
pub(crate) fn corner<T: Real, V: Num<Scalar = T>>(
    c: &CornerData<T>,
    w: V,
    a2_f1: V,
    a2_f2: V,
    da: Offset<V>,
) -> CornerTerms<V> {
    CornerTerms {
        to_a: w.scale(c.coef_a) * a2_f2,
        to_b: w.scale(c.coef_b) * a2_f1,
        to_r: w * V::sub_scaled_separable::<0, 1>(da.x, c.gy, da.y, c.gx),
        to_w: w.scale(c.vw),
    }
}
