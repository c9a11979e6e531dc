//! Mean value coordinates for closed triangle meshes (Ju, Schaefer & Warren 2005).

use super::mvc2d::power_of_two_near;
use super::{normalize, rescale};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::dual::Dual;
use crate::error::{EvalError, ShapeError};
use crate::lanes::{Lanes, LANES};
use crate::located::Location;
use crate::num::Num;
use crate::shape::{power_of_two_scale, ControlShape};
use crate::tolerance;
use crate::{cast, Point, Real};
use std::collections::HashMap;
use std::ops::{Add, Mul};

mod gradient;
mod twofold;

use twofold::Twofold;

/// Mean value coordinates for a closed, consistently oriented triangle mesh (Ju, Schaefer &
/// Warren 2005): the weights are `w_k = sum over triangles T at P_k of t_k(T)`, where, with
/// `m_T` the integral of the unit normal over the triangle's projection on the unit sphere
/// around `X`, `m_T = sum_k t_k (P_k - X)`.
///
/// The crate evaluates `t_k` from an equivalent integral over the triangle itself,
///
/// ```text
/// t_k = h ∫_T b_k(P) / |P - X|^4 dA
/// ```
///
/// (`h` the signed height of the triangle's plane over `X`, `b_k` the barycentric coordinates
/// on the triangle), whose integrand is positive, so that nothing cancels where the usual
/// formula (`m_T = 1/2 sum_k theta_k n_k`, then `t_k = (a_{k+1} x a_{k+2}).m_T / det(a)`) loses
/// digits: far from the triangle (like the square of the distance) and near its plane outside
/// it (like the inverse square of the height). Near the triangle (within 5 times its radius)
/// the integral is taken in closed form (edge integrals, with `h^2` divided out analytically);
/// farther away by Gauss–Legendre product rules on the collapsed triangle, whose order falls
/// with the distance (64 points down to Radon's 7), each accurate to a few units in the last
/// place there. Far from the whole mesh (beyond 2^20 times its size) the differences `P - X`
/// are divided by a power of two near their size, so nothing overflows, and the sum of the
/// weights `W` (which cancels there: the weights fall like the cube of the distance, `W` like
/// its fourth power) is taken from the identity of linear precision
/// `sum_k w_k (P_k - c) = W (X - c)` whenever that cancels less.
///
/// A point on a triangle (within rounding: eight units in the last place of the triangle's size
/// from it, edges and vertices included) gets that triangle's barycentric coordinates of its
/// foot, a point at a vertex the unit coordinate. Open meshes are rejected: the coordinates
/// lose linear precision without a closed cage.
#[derive(Clone, Debug)]
pub struct MeanValue3d<T: Real> {
    shape: ControlShape<T, 3>,
    triangles: Vec<Triangle<T>>,
    /// `(P_i - c) / L`, with `c` the centroid of the vertices: for `W` far away.
    offsets: Vec<Point<T, 3>>,
    rules: Rules<T>,
    inv_scale: T,
    /// The instruction set found at construction (for the quadrature's vectorized sums; AVX2,
    /// see [`crate::kernel::arch`]).
    arch: pulp::Arch,
}

/// A triangle's precomputed geometry (scaled to unit size). Edge `k` is the one opposite
/// vertex `k`, from `p_{k+1}` to `p_{k+2}`.
#[derive(Clone, Debug)]
struct Triangle<T: Real> {
    vertices: [usize; 3],
    /// Unit normal, oriented as `(p_1 - p_0) x (p_2 - p_0)`.
    normal: Point<T, 3>,
    /// Unit direction of each edge.
    along: [Point<T, 3>; 3],
    /// Unit normal of each edge in the triangle's plane, pointing away from the triangle.
    outward: [Point<T, 3>; 3],
    /// Length of each edge.
    length: [T; 3],
    /// Distance of vertex `k` from edge `k`.
    height: [T; 3],
    /// The unit vector in the plane perpendicular to edge 2 (`p_0` to `p_1`, `along[2]`),
    /// towards `p_2`, and `p_2 - p_0` in these two directions ([`InPlane`]).
    across: Point<T, 3>,
    apex: [T; 2],
    /// `along` and `outward` in that frame (`along[2]`, `across`): the foot's distances from
    /// the edges and positions along them from one in-plane position per vertex
    /// ([`MeanValue3d::foot`]).
    flat_along: [[T; 2]; 3],
    flat_outward: [[T; 2]; 3],
    area: T,
    /// The largest distance of a vertex from the centroid: distances are measured in it.
    radius: T,
    /// `1 / (3 radius)^2`: times `|a_0 + a_1 + a_2|^2` (`a_k = P_k - X`), the squared distance
    /// of `X` from the centroid in radii, without a division per triangle and point.
    inv_nine_radius2: T,
    /// Within this distance of the triangle (`tolerance::on_plane`, eight units in the last
    /// place, of its longest edge) a point is on it.
    on_triangle: T,
    /// `(p_1 - p_0) x (p_2 - p_0)` and, for each edge, that times the edge (pointing away
    /// from the triangle), in twice the working precision, with their lengths: the heights of
    /// the gradients' query points ([`MeanValue3d::exact_foot`]).
    exact_normal: [Twofold<T>; 3],
    normal_length: T,
    exact_outward: [[Twofold<T>; 3]; 3],
    outward_length: [T; 3],
    /// Each edge, `p_{k+2} - p_{k+1}`, in twice the working precision: the positions of the
    /// gradients' query points along it (its length is `length[k]`).
    exact_edge: [[Twofold<T>; 3]; 3],
}

/// A quadrature rule on a triangle: barycentric coordinates of the nodes and weights summing
/// to 1, [`LANES`] nodes to a [`Nodes`] (the last padded with nodes of weight zero).
type Rule<T> = Vec<Nodes<T>>;

/// [`LANES`] nodes of a rule: their barycentric coordinates and weights, side by side.
#[derive(Clone, Debug)]
pub(crate) struct Nodes<T> {
    b: [Lanes<T>; 3],
    w: Lanes<T>,
}

/// The nodes `(barycentric coordinates, weight)` as a [`Rule`].
fn chunked<T: Real>(nodes: &[([T; 3], T)]) -> Rule<T> {
    let third = T::one() / cast::<T>(3.0);
    nodes
        .chunks(LANES)
        .map(|chunk| {
            let at = |i: usize| chunk.get(i).copied().unwrap_or(([third; 3], T::zero()));
            Nodes {
                b: std::array::from_fn(|k| Lanes(std::array::from_fn(|i| at(i).0[k]))),
                w: Lanes(std::array::from_fn(|i| at(i).1)),
            }
        })
        .collect()
}

/// What multiplies the formulas' numbers `U` at a quadrature node: the nodes' barycentric
/// coordinates and weights and the triangle's shape, [`LANES`] nodes at a time for a scalar
/// (`U = Lanes<T>`, the point's offsets splat), one node at a time for a dual number
/// (`U = Dual<T, N>`: a constant, which scales).
pub(crate) trait Coefficient<U>: Copy + Add<Output = Self> + Mul<Output = Self> {
    /// `self * u`.
    fn times(self, u: U) -> U;
    /// `self / u`.
    fn over(self, u: U) -> U;
    /// `self` as a `U`.
    fn lift(self) -> U;
}

impl<T: Real> Coefficient<Lanes<T>> for Lanes<T> {
    #[inline(always)]
    fn times(self, u: Lanes<T>) -> Lanes<T> {
        u * self
    }
    #[inline(always)]
    fn over(self, u: Lanes<T>) -> Lanes<T> {
        self / u
    }
    #[inline(always)]
    fn lift(self) -> Lanes<T> {
        self
    }
}

impl<T: Real, const N: usize> Coefficient<Dual<T, N>> for T {
    #[inline(always)]
    fn times(self, u: Dual<T, N>) -> Dual<T, N> {
        u.scale(self)
    }
    #[inline(always)]
    fn over(self, u: Dual<T, N>) -> Dual<T, N> {
        Dual::splat(self) / u
    }
    #[inline(always)]
    fn lift(self) -> Dual<T, N> {
        Dual::splat(self)
    }
}

/// A triangle as the quadratures see it from `X`, in the frame of its plane with `p_0` at the
/// origin and `p_1` on the first axis (`p_1 = (edge, 0)`, `p_2 = apex`): `offset`, the
/// position of `p_0` from the foot of `X`; `h2`, the squared height of `X` over the plane.
/// So `|P - X|^2 = |p - p_0 + offset|^2 + h2` at a point `p` of the triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InPlane<C, U> {
    edge: C,
    apex: [C; 2],
    offset: [U; 2],
    h2: U,
}

/// The integrand of `t_k` at a node with barycentric coordinates `b` and weight `w`, `w b_k /
/// |P - X|^4`: the one formula of every quadrature (17 operations and a division).
#[inline(always)]
pub(crate) fn node_terms<U: Num, C: Coefficient<U>>(
    plane: &InPlane<C, U>,
    b: [C; 3],
    w: C,
) -> [U; 3] {
    let u = (b[1] * plane.edge + b[2] * plane.apex[0]).lift() + plane.offset[0];
    let v = (b[2] * plane.apex[1]).lift() + plane.offset[1];
    let r2 = (u * u + v * v) + plane.h2;
    let f = w.over(r2 * r2);
    std::array::from_fn(|k| b[k].times(f))
}

/// [`Smooth::node_sum`] for a scalar: [`LANES`] nodes at a time, in [`LANES`] partial sums
/// (added pairwise by the caller, outside: with the horizontal sum inside, the compiler split
/// the loop into two-lane halves with shuffles, 113 instructions per four nodes instead of 40,
/// and the 3D mean value coordinates were 1.5x slower), compiled for the widest instruction set
/// the processor has (`pulp`'s run-time dispatch).
struct NodeSum<'a, T> {
    rule: &'a Rule<T>,
    plane: InPlane<T, T>,
}

impl<T: Real> pulp::WithSimd for NodeSum<'_, T> {
    type Output = [Lanes<T>; 3];

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> [Lanes<T>; 3] {
        let p = self.plane;
        let plane = InPlane {
            edge: Lanes::splat(p.edge),
            apex: p.apex.map(Lanes::splat),
            offset: p.offset.map(Lanes::splat),
            h2: Lanes::splat(p.h2),
        };
        let mut acc = [Lanes::zero(); 3];
        for nodes in self.rule {
            let terms = node_terms(&plane, nodes.b, nodes.w);
            for k in 0..3 {
                acc[k] = acc[k] + terms[k];
            }
        }
        acc
    }
}

/// The rules by distance (in triangle radii), from near to far.
#[derive(Clone, Debug)]
struct Rules<T> {
    /// 8 x 8 Gauss–Legendre on the collapsed triangle: from 5 radii.
    near: Rule<T>,
    /// 6 x 6: from 16 radii.
    middle: Rule<T>,
    /// 4 x 4: from 128 radii.
    far: Rule<T>,
    /// Radon's 7-point rule (degree 5): from 512 radii.
    farthest: Rule<T>,
}

/// Beyond this distance to every vertex (in units of the mesh's size) the differences are
/// rescaled and every triangle uses Radon's rule.
const RESCALE_BEYOND: f64 = 1048576.0; // 2^20

/// Where the foot of `X` is in a triangle's plane ([`MeanValue3d::foot`]): the signed height,
/// the distances from the edges, and the positions of both ends of each edge from it.
type Foot<V> = (V, [V; 3], [V; 3], [V; 3]);

/// What [`MeanValue3d::compute`] found (weights `V`: scalars or duals).
enum Outcome<V, T> {
    /// `out` holds the coordinates of a point at a vertex or on a triangle.
    Boundary(Location),
    /// `out` holds the weights in units where the mesh's size is `1 / ratio` (a power of two);
    /// `sum` is their sum.
    Weights { sum: V, ratio: T },
    /// The differences `P - X` overflow.
    OutOfRange,
}

/// What the 3D mean value formulas need beyond [`Num`], for one point: the value to branch on
/// and the arctangents. Implemented by the scalar and by its dual numbers (for the
/// gradients, [`crate::dual::Dual`]).
pub(crate) trait Smooth: Num<Mask = bool> {
    /// The value (without derivatives).
    fn value(self) -> Self::Scalar;
    /// `self` with the value `v` (and the same derivatives).
    fn with_value(self, v: Self::Scalar) -> Self;
    /// `atan(self)`.
    fn atan(self) -> Self;
    /// `atan2(self, x)`, the angle of `(x, self)`.
    fn atan2(self, x: Self) -> Self;
    /// `atan(self) / self`: for a scalar the quotient itself (it does not cancel), for a dual
    /// number [`atan_ratio`], whose derivative does not cancel either.
    fn atan_ratio(self) -> Self;
    /// The sum of [`node_terms`] over the nodes of `rule`, inside a function compiled for
    /// `simd`'s instruction set.
    fn node_sum<S: pulp::Simd>(
        simd: S,
        rule: &Rule<Self::Scalar>,
        plane: InPlane<Self::Scalar, Self>,
    ) -> [Self; 3];
}

impl<T: Real> Smooth for T {
    #[inline(always)]
    fn value(self) -> T {
        self
    }
    #[inline(always)]
    fn with_value(self, v: T) -> T {
        v
    }
    #[inline(always)]
    fn atan(self) -> T {
        nalgebra::ComplexField::atan(self)
    }
    #[inline(always)]
    fn atan2(self, x: T) -> T {
        nalgebra::RealField::atan2(self, x)
    }
    /// (The quotient is within about 1.5 units in the last place, as the series is; the series'
    /// 24 terms below 1/2 cost more than `atan`.)
    #[inline(always)]
    fn atan_ratio(self) -> T {
        if self == T::zero() {
            T::one()
        } else {
            Smooth::atan(self) / self
        }
    }
    /// See [`NodeSum`].
    #[inline(always)]
    fn node_sum<S: pulp::Simd>(simd: S, rule: &Rule<T>, plane: InPlane<T, T>) -> [T; 3] {
        let acc = simd.vectorize(NodeSum { rule, plane });
        std::array::from_fn(|k| (acc[k].0[0] + acc[k].0[1]) + (acc[k].0[2] + acc[k].0[3]))
    }
}

/// `atan(z) / z` (from the series of [`atan_deficit`] for small `z`, so that its derivative
/// does not cancel either): [`Smooth::atan_ratio`] for dual numbers.
pub(crate) fn atan_ratio<V: Smooth>(z: V) -> V {
    if z.value().abs() < cast::<V::Scalar>(0.5) {
        V::one() - atan_deficit(z)
    } else {
        z.atan() / z
    }
}

/// The coefficients `(-1)^(n+1) / (2n + 1)`, `n = 1 ..= 24`, of the series of
/// [`atan_deficit`] (each the double nearest to it).
const ATAN_SERIES: [f64; 24] = {
    let mut c = [0.0; 24];
    let mut n = 1;
    while n <= 24 {
        let t = 1.0 / (2 * n + 1) as f64;
        c[n - 1] = if n % 2 == 1 { t } else { -t };
        n += 1;
    }
    c
};

/// How many terms of the series of [`atan_deficit`] keep its accuracy at `z = 1/2` (the
/// omitted tail, at most `z^(2N) / (2N + 3)`, within about `2.5e-16` of the sum, which is at
/// least `0.28`) for `z^2` below each bound: 4 terms below `1e-4`, 8 below `0.01`, 12 below
/// `0.05`, 16 below `0.1`, all 24 up to `1/4`.
fn series_terms(z2: f64) -> usize {
    match z2 {
        z2 if z2 < 1e-4 => 4,
        z2 if z2 < 0.01 => 8,
        z2 if z2 < 0.05 => 12,
        z2 if z2 < 0.1 => 16,
        _ => 24,
    }
}

/// `1 - atan(z) / z`, without cancellation for small `z` (its series below 1/2, with as many
/// terms as [`series_terms`] says, the coefficients from [`ATAN_SERIES`]).
fn atan_deficit<V: Smooth>(z: V) -> V {
    if z.value().abs() < cast::<V::Scalar>(0.5) {
        // z^2/3 - z^4/5 + z^6/7 - ...
        let z2 = z * z;
        let terms = nalgebra::try_convert::<V::Scalar, f64>(z2.value()).map_or(24, series_terms);
        let mut sum = V::zero();
        for c in ATAN_SERIES[..terms].iter().rev() {
            sum = V::splat(cast::<V::Scalar>(*c)) + z2 * sum;
        }
        z2 * sum
    } else {
        V::one() - z.atan() / z
    }
}

/// `∫_{s_1}^{s_2} ds / (c^2 + s^2)`, the angle the edge subtends from a point at distance `c`
/// from its line, over `c`: `atan2(c l, den) / c` with `den = c^2 + s_1 s_2` (`l` the edge's
/// length), from `atan(u) / u` (`u = c l / den`) up to `u = 1`, so that it stays finite and
/// smooth as `c` vanishes; beyond, `den` can be a cancelled difference and the derivatives of
/// `u` and `1 / den` would cancel as `1 / den^2`.
#[inline(always)]
fn angle_over<V: Smooth>(c: V, l: V::Scalar, den: V) -> V {
    let len = V::splat(l);
    if den.value() > V::Scalar::zero() && den.value() >= c.value() * l {
        (c * len / den).atan_ratio() * len / den
    } else {
        (c * len).atan2(den) / c
    }
}

/// `K = ∫_{s_1}^{s_2} ds / ((a^2 + s^2) (b^2 + s^2))` where the foot is beyond an end of the
/// edge (`s_1 s_2 > 0`) and near its line (`b <= |s|/8` on the whole edge): the series in
/// `t = 1/s`, `K = ∫ t^2 dt / ((1 + a^2 t^2) (1 + b^2 t^2)) = sum_n (-1)^n h_n(a^2, b^2)
/// (t_2^(2n+3) - t_1^(2n+3)) / (2n + 3)` (`h_n` the complete symmetric polynomial), each
/// power difference as `(t_2 - t_1)` times a sum of positive terms. Its terms fall at least
/// like `(n + 1) (b / |s|)^(2n)` and alternate, and nothing underflows: the partial fractions
/// of [`MeanValue3d::closed_form`] divide by `b (a + b)` (the coordinates were undefined
/// within `1e-154` of such a line) and lose `(s / b)^2` of `K`'s digits there (which `delta`
/// and `h` multiply away in the values).
fn beyond_the_end<V: Smooth>(a2: V, b2: V, s1: V, s2: V, len: V) -> V {
    let (near, far) = if s1.value() > V::Scalar::zero() {
        (s1, s2)
    } else {
        (-s2, -s1)
    };
    let inv_near2 = V::one() / (near * near);
    // In units of `t_2 = 1 / near`: x = b^2 t_2^2 <= 1/64, y = a^2 t_2^2 <= x, rho = t_1 / t_2.
    let (x, y, rho) = (b2 * inv_near2, a2 * inv_near2, near / far);
    let rho2 = rho * rho;
    let terms = beyond_the_end_terms(x.value());
    // h_n (in units of t_2^(2n)), e_(2n+3) = (1 - rho^(2n+3)) / (1 - rho) and rho^(2n+1).
    let (mut h, mut y_n) = (V::one(), V::one());
    let mut e = V::one() + rho + rho2;
    let mut rho_n = rho * rho2;
    let mut sum = e.scale(cast::<V::Scalar>(1.0 / 3.0));
    for n in 1..terms {
        y_n = y_n * y;
        h = x * h + y_n;
        e = e + rho_n * (V::one() + rho);
        rho_n = rho_n * rho2;
        let c = cast::<V::Scalar>(1.0 / (2 * n + 3) as f64);
        let term = (h * e).scale(c);
        sum = if n % 2 == 1 { sum - term } else { sum + term };
    }
    // (t_2 - t_1) t_2^2 = len / (near far near^2).
    len * inv_near2 / (near * far) * sum
}

/// How many terms [`beyond_the_end`] sums for `x = (b / near)^2 <= 1/64`: the smallest `N`
/// with `(N + 1)^2 x^N` below a quarter of the type's epsilon (the extra `N + 1` for the
/// derivatives of dual numbers), at most 40 (11 in `f64` at `x = 1/64`).
fn beyond_the_end_terms<T: Real>(x: T) -> usize {
    let bound = T::default_epsilon() * cast::<T>(0.25);
    let (mut n, mut power) = (1usize, x);
    while n < 40 && cast::<T>(((n + 1) * (n + 1)) as f64) * power >= bound {
        power *= x;
        n += 1;
    }
    n
}

/// Gauss–Legendre nodes and weights on `[0, 1]` (weights summing to 1), by Newton's method
/// on the Legendre polynomial.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let legendre = |x: f64| {
        let (mut p0, mut p1) = (1.0, x);
        for k in 2..=n {
            let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
            p0 = p1;
            p1 = p2;
        }
        (p1, n as f64 * (x * p1 - p0) / (x * x - 1.0))
    };
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (p, dp) = legendre(x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, dp) = legendre(x);
            ((x + 1.0) / 2.0, 1.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// The `n x n` Gauss–Legendre product rule on the triangle collapsed from the unit square
/// (Duffy): exact for polynomials of degree `2n - 2`.
fn collapsed_rule<T: Real>(n: usize) -> Rule<T> {
    let g = gauss_legendre(n);
    let mut rule = Vec::with_capacity(n * n);
    for &(xi, wx) in &g {
        for &(eta, wy) in &g {
            let (u, v) = (xi, eta * (1.0 - xi));
            rule.push((
                [cast(1.0 - u - v), cast(u), cast(v)],
                cast(2.0 * wx * wy * (1.0 - xi)),
            ));
        }
    }
    chunked(&rule)
}

/// Radon's 7-point rule of degree 5.
fn radon_rule<T: Real>() -> Rule<T> {
    let r = 15f64.sqrt();
    let (a1, b1) = ((6.0 - r) / 21.0, (9.0 + 2.0 * r) / 21.0);
    let (a2, b2) = ((6.0 + r) / 21.0, (9.0 - 2.0 * r) / 21.0);
    let (w1, w2) = ((155.0 - r) / 1200.0, (155.0 + r) / 1200.0);
    let nodes: Vec<([T; 3], T)> = [
        ([1.0 / 3.0; 3], 9.0 / 40.0),
        ([b1, a1, a1], w1),
        ([a1, b1, a1], w1),
        ([a1, a1, b1], w1),
        ([b2, a2, a2], w2),
        ([a2, b2, a2], w2),
        ([a2, a2, b2], w2),
    ]
    .iter()
    .map(|(b, w)| (b.map(cast), cast(*w)))
    .collect();
    chunked(&nodes)
}

impl<T: Real> MeanValue3d<T> {
    /// Mean value coordinates of the closed mesh with these vertices and triangles. Fails as
    /// [`ControlShape::new`] does for bad input, and with [`ShapeError::UnsuitableShape`] if
    /// an edge does not have exactly two triangles, traversed in opposite directions.
    pub fn new<P: Into<Point<T, 3>>>(
        vertices: impl IntoIterator<Item = P>,
        triangles: Vec<[usize; 3]>,
    ) -> Result<Self, ShapeError> {
        let shape = ControlShape::new(vertices, triangles)?;
        let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
        for (ti, t) in shape.facets().iter().enumerate() {
            for k in 0..3 {
                let e = (t[k], t[(k + 1) % 3]);
                if directed.insert(e, ti).is_some() {
                    return Err(ShapeError::UnsuitableShape {
                        reason: format!(
                            "the mesh must be closed and consistently oriented; edge {e:?} of triangle {ti} is used twice in one direction"
                        ),
                    });
                }
            }
        }
        for (&(a, b), &ti) in &directed {
            if !directed.contains_key(&(b, a)) {
                return Err(ShapeError::UnsuitableShape {
                    reason: format!(
                        "the mesh must be closed; edge ({a}, {b}) of triangle {ti} has no opposite triangle"
                    ),
                });
            }
        }
        let scale = power_of_two_scale(shape.vertices());
        let inv_scale = T::one() / scale;
        let three = cast::<T>(3.0);
        let triangles = shape
            .facets()
            .iter()
            .map(|&vertices| {
                let p = vertices.map(|v| shape.vertices()[v] * inv_scale);
                let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
                let double_area = n.norm();
                let normal = n / double_area;
                let centre = (p[0] + p[1] + p[2]) / three;
                let radius = p.iter().fold(T::zero(), |m, q| m.max((q - centre).norm()));
                let mut along = [Point::<T, 3>::zeros(); 3];
                let mut outward = [Point::<T, 3>::zeros(); 3];
                let mut length = [T::zero(); 3];
                let mut height = [T::zero(); 3];
                for k in 0..3 {
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    let e = p[j] - p[i];
                    length[k] = e.norm();
                    along[k] = e / length[k];
                    let mut o = normal.cross(&along[k]);
                    if o.dot(&(p[k] - p[i])) > T::zero() {
                        o = -o;
                    }
                    outward[k] = o;
                    height[k] = double_area / length[k];
                }
                let longest = length[0].max(length[1]).max(length[2]);
                let side = |i: usize, j: usize| -> [Twofold<T>; 3] {
                    std::array::from_fn(|c| Twofold::difference(p[j][c], p[i][c]))
                };
                let exact_normal = twofold::cross(&side(0, 1), &side(0, 2));
                let value = |a: &[Twofold<T>; 3]| Point::<T, 3>::from(a.map(|c| c.value()));
                let exact_outward: [[Twofold<T>; 3]; 3] = std::array::from_fn(|k| {
                    let m = twofold::cross(&exact_normal, &side((k + 1) % 3, (k + 2) % 3));
                    if value(&m).dot(&outward[k]) < T::zero() {
                        m.map(|c| -c)
                    } else {
                        m
                    }
                });
                Triangle {
                    vertices,
                    normal,
                    along,
                    outward,
                    length,
                    height,
                    across: -outward[2],
                    apex: [(p[2] - p[0]).dot(&along[2]), height[2]],
                    flat_along: along.map(|e| [e.dot(&along[2]), -e.dot(&outward[2])]),
                    flat_outward: outward.map(|e| [e.dot(&along[2]), -e.dot(&outward[2])]),
                    area: double_area / cast::<T>(2.0),
                    radius,
                    inv_nine_radius2: T::one() / (cast::<T>(9.0) * radius * radius),
                    on_triangle: tolerance::on_plane::<T>() * longest,
                    normal_length: value(&exact_normal).norm(),
                    outward_length: exact_outward.map(|m| value(&m).norm()),
                    exact_normal,
                    exact_outward,
                    exact_edge: std::array::from_fn(|k| side((k + 1) % 3, (k + 2) % 3)),
                }
            })
            .collect();
        let n = shape.vertices().len();
        let centre = shape
            .vertices()
            .iter()
            .map(|v| v * inv_scale)
            .sum::<Point<T, 3>>()
            / cast::<T>(n as f64);
        let offsets = shape
            .vertices()
            .iter()
            .map(|v| v * inv_scale - centre)
            .collect();
        let rules = Rules {
            near: collapsed_rule(8),
            middle: collapsed_rule(6),
            far: collapsed_rule(4),
            farthest: radon_rule(),
        };
        Ok(Self {
            shape,
            triangles,
            offsets,
            rules,
            inv_scale,
            arch: crate::kernel::arch(false),
        })
    }
    /// The mesh.
    pub fn shape(&self) -> &ControlShape<T, 3> {
        &self.shape
    }

    /// The first triangle that has vertex `v` (every vertex of a closed mesh has one).
    fn facet_of_vertex(&self, v: usize) -> usize {
        self.shape
            .facets()
            .iter()
            .position(|t| t.contains(&v))
            .unwrap_or(0)
    }

    /// Unnormalized weights into `out` (see [`Outcome`]) from `diff(k) = P_k - X` (in the
    /// user's units, for one point: scalars, or duals for the gradients), the quadratures'
    /// sums compiled for `simd`; `diffs` and `dist` receive `P - X` and `|P - X|` in the units
    /// of the weights. For the `gradients`, each
    /// quadrature rule is used up to a 4 times smaller distance (the derivatives' integrands
    /// are one power of the distance more peaked), and a point is on a triangle only within
    /// rounding of its distance to the triangle's nearest vertex (so that the gradients stay
    /// defined arbitrarily close to a vertex, where the values are the vertex's). With `exact`
    /// (the query point, for the gradients) the heights of the closed form are taken from it
    /// exactly ([`Self::exact_foot`]).
    #[inline(always)]
    fn compute<V: Smooth<Scalar = T>, S: pulp::Simd>(
        &self,
        simd: S,
        diff: impl Fn(usize) -> [V; 3],
        gradients: bool,
        exact: Option<&Point<T, 3>>,
        (diffs, dist): (&mut [[V; 3]], &mut [V]),
        out: &mut [V],
    ) -> Outcome<V, T> {
        for (k, (a, d)) in diffs.iter_mut().zip(dist.iter_mut()).enumerate() {
            *a = diff(k).map(|c| c.scale(self.inv_scale));
            *d = norm(a);
        }
        if let Some(v) = dist.iter().position(|d| d.value() == T::zero()) {
            out.iter_mut().for_each(|o| *o = V::zero());
            out[v] = V::one();
            return Outcome::Boundary(Location::Vertex(v));
        }
        out.iter_mut().for_each(|o| *o = V::zero());
        let limit = cast::<T>(RESCALE_BEYOND);
        let rescale = dist
            .iter()
            .any(|d| !d.value().is_finite() || d.value() > limit);
        let ratio = if rescale {
            self.rescale(&diff, diffs, dist)
        } else {
            Some(T::one())
        };
        let Some(ratio) = ratio else {
            return Outcome::OutOfRange;
        };
        let finer = cast::<T>(if gradients { 16.0 } else { 1.0 });
        for (ti, t) in self.triangles.iter().enumerate() {
            let a = t.vertices.map(|v| diffs[v]);
            let d = t.vertices.map(|v| dist[v]);
            let snap = if gradients {
                (d[nearest(&d)].value() / t.radius).min(T::one())
            } else {
                T::one()
            };
            let contribution = if rescale {
                self.quadrature(simd, &self.rules.farthest, t, &a, &d, ratio)
            } else {
                let sum: [T; 3] =
                    std::array::from_fn(|c| a[0][c].value() + a[1][c].value() + a[2][c].value());
                let q2 = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]) * t.inv_nine_radius2;
                if q2 < cast::<T>(25.0) {
                    let foot = Self::foot(t, &a, &d);
                    let foot = if gradients {
                        self.exact_foot(t, exact, &a, &d, foot)
                    } else {
                        foot
                    };
                    match Self::closed_form(t, foot, snap) {
                        Ok(c) => c,
                        Err(bary) => {
                            out.iter_mut().for_each(|o| *o = V::zero());
                            for k in 0..3 {
                                out[t.vertices[k]] = V::splat(bary[k]);
                            }
                            return Outcome::Boundary(Location::Facet(ti));
                        }
                    }
                } else if q2 < cast::<T>(256.0) * finer {
                    self.quadrature(simd, &self.rules.near, t, &a, &d, ratio)
                } else if q2 < cast::<T>(16384.0) * finer {
                    self.quadrature(simd, &self.rules.middle, t, &a, &d, ratio)
                } else if q2 < cast::<T>(262144.0) * finer {
                    self.quadrature(simd, &self.rules.far, t, &a, &d, ratio)
                } else {
                    self.quadrature(simd, &self.rules.farthest, t, &a, &d, ratio)
                }
            };
            for k in 0..3 {
                out[t.vertices[k]] = out[t.vertices[k]] + contribution[k];
            }
        }
        let sum = out.iter().fold(V::zero(), |a, b| a + *b);
        Outcome::Weights { sum, ratio }
    }

    /// `P - X` and `|P - X|` again, divided by a power of two `s` near the largest difference
    /// (in the user's units), so that no square overflows; returns `L / s` (`L` the mesh's
    /// size), or `None` if a difference overflows.
    fn rescale<V: Smooth<Scalar = T>>(
        &self,
        diff: &impl Fn(usize) -> [V; 3],
        diffs: &mut [[V; 3]],
        dist: &mut [V],
    ) -> Option<T> {
        let mut largest = T::zero();
        for (k, a) in diffs.iter_mut().enumerate() {
            *a = diff(k);
            largest = largest.max(a.iter().fold(T::zero(), |m, c| m.max(c.value().abs())));
        }
        if !largest.is_finite() {
            return None;
        }
        let inv_s = T::one() / power_of_two_near(largest);
        for (a, d) in diffs.iter_mut().zip(dist.iter_mut()) {
            *a = a.map(|c| c.scale(inv_s));
            *d = norm(a);
        }
        Some(inv_s / self.inv_scale)
    }

    /// `t_k = h ∫_T b_k / |P - X|^4 dA` by the quadrature `rule` (`a_k = P_k - X`).
    #[inline(always)]
    fn quadrature<V: Smooth<Scalar = T>, S: pulp::Simd>(
        &self,
        simd: S,
        rule: &Rule<T>,
        t: &Triangle<T>,
        a: &[[V; 3]; 3],
        d: &[V; 3],
        ratio: T,
    ) -> [V; 3] {
        let h = dot(&t.normal, &a[nearest(d)]);
        let plane = InPlane {
            edge: t.length[2] * ratio,
            apex: t.apex.map(|c| c * ratio),
            offset: [dot(&t.along[2], &a[0]), dot(&t.across, &a[0])],
            h2: h * h,
        };
        let acc = V::node_sum(simd, rule, plane);
        let scale = h.scale(t.area);
        acc.map(|v| v * scale)
    }

    /// `t_k = h ∫_T b_k / |P - X|^4 dA` in closed form from the foot ([`Self::foot`]), or
    /// `Err` with the barycentric coordinates of the foot of `X` if `X` is on the triangle
    /// (within `on_triangle` times `snap`).
    ///
    /// In the triangle's plane, with `f` the foot of `X`, `delta_k` the distance of `f` from
    /// edge `k` (positive inside), `nu_k` the edge's outward normal and `rho^2 = |P - f|^2 + h^2`:
    /// `∫ b_k / rho^4 = (delta_k I_0 - nu_k . I_1) / H_k` with `I_1 = ∫ (P - f) / rho^4 =
    /// -1/2 sum_e nu_e J_e` and `J_e = ∫_e ds / rho^2` (the divergence theorem), and `I_0 =
    /// ∫ 1 / rho^4` either `sum_e delta_e J_e / (2 h^2)` (foot inside: every term positive) or
    /// `-1/2 sum_e delta_e K_e`, `K_e = ∫_e ds / (rho^2 (rho^2 - h^2))` (foot outside), with the
    /// partial fractions of `K_e` divided by `h^2` analytically. Every projection is taken from
    /// the nearest vertex (or the nearer end of an edge), so that the rounding of `P - X` does
    /// not dominate next to a vertex or an edge.
    fn closed_form<V: Smooth<Scalar = T>>(
        t: &Triangle<T>,
        (signed, delta, start, end): Foot<V>,
        snap: T,
    ) -> Result<[V; 3], [T; 3]> {
        let h = signed.abs();
        let zero = T::zero();
        let on = t.on_triangle * snap;
        if h.value() <= on && delta.iter().all(|e| e.value() >= -on) {
            let b: [T; 3] = std::array::from_fn(|k| delta[k].value().max(zero) / t.height[k]);
            let s = b[0] + b[1] + b[2];
            return Err(b.map(|v| v / s));
        }
        let two = V::splat(cast::<T>(2.0));
        let half = V::splat(cast::<T>(0.5));
        // J_e = angle subtended / distance to the line, finite when that distance vanishes.
        let j: [V; 3] = std::array::from_fn(|k| {
            let dist = hypot(delta[k], h);
            let den = dist * dist + start[k] * end[k];
            angle_over(dist, t.length[k], den)
        });
        // The first form's terms are smooth in the foot, the second's turn with its direction
        // next to a vertex (their derivatives cancel there as `1 / r`); the first cancels only
        // where the foot is outside by much more than `h`.
        let i0 = if delta.iter().all(|e| e.value() >= -half.value() * h.value()) {
            (0..3).fold(V::zero(), |acc, k| acc + delta[k] * j[k]) / (two * h * h)
        } else {
            let mut sum = V::zero();
            for k in 0..3 {
                let (len, s1, s2) = (V::splat(t.length[k]), start[k], end[k]);
                let a = delta[k].abs();
                let b = hypot(a, h);
                let near = s1.value().abs().min(s2.value().abs());
                let beyond = s1.value() * s2.value() > zero;
                let k_e = if beyond && b.value() <= near * cast::<T>(0.125) {
                    beyond_the_end(a * a, b * b, s1, s2, len)
                } else {
                    // (K_e is even in a and smooth at a = 0 beyond the ends, where `angle / a`
                    // comes from `atan(u) / u`: so delta_e = 0 keeps its derivative.)
                    let den = a * a + s1 * s2;
                    if a.value() == zero && den.value() <= zero {
                        // (On the edge's segment: the first form's case, not this one.)
                        continue;
                    }
                    let angle_over_a = angle_over(a, t.length[k], den);
                    let ab = a * b;
                    let z = |s: V| s * h * h / ((a + b) * (ab + s * s));
                    let (q1, q2) = (ab + s1 * s1, ab + s2 * s2);
                    let diff = len * (ab - s1 * s2) / (q1 * q2)
                        - (s2 * atan_deficit(z(s2)) / q2 - s1 * atan_deficit(z(s1)) / q1);
                    (angle_over_a + diff) / (b * (a + b))
                };
                sum = sum + delta[k] * k_e;
            }
            -half * sum
        };
        let i1: [V; 3] = std::array::from_fn(|c| {
            (j[0].scale(t.outward[0][c])
                + j[1].scale(t.outward[1][c])
                + j[2].scale(t.outward[2][c]))
                * -half
        });
        Ok(std::array::from_fn(|k| {
            signed * (delta[k] * i0 - dot(&t.outward[k], &i1)) / V::splat(t.height[k])
        }))
    }

    /// Where the foot `f` of `X` is in the triangle's plane: the signed height `n . (P - X)`,
    /// the distances `delta_k` of `f` from the edges (positive inside) and the positions
    /// `start_k` of `f` along them from their first vertex (negated), each from the vertex (or
    /// the end of the edge) nearest to `X`, so that they keep their digits next to it.
    ///
    /// Where the foot is within `r` of a vertex, each edge's term in [`Self::closed_form`]
    /// turns with the foot's direction as `1 / r`, so the two edges at the vertex must see the
    /// same foot: both positions along an edge come from its nearer end (the other one from it
    /// plus or minus the length; as `(s_j - l) + l` the near one had an absolute error `eps l`),
    /// and all of them from one in-plane position `p_i - f` per vertex (`P_i - X` projected
    /// once: projected edge by edge, each had its own rounding of the height's part, `eps h`).
    /// Otherwise their sum was off by up to `eps h / r` (by 3 in `f64` on a cube, whose edges'
    /// lines pass over the vertices of the faces across).
    fn foot<V: Smooth<Scalar = T>>(t: &Triangle<T>, a: &[[V; 3]; 3], d: &[V; 3]) -> Foot<V> {
        let signed = dot(&t.normal, &a[nearest(d)]);
        let flat = in_plane(t, a);
        let mut delta = [V::zero(); 3];
        let mut start = [V::zero(); 3];
        let mut end = [V::zero(); 3];
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let length = V::splat(t.length[k]);
            if d[i].value() <= d[j].value() {
                delta[k] = dot2(&t.flat_outward[k], &flat[i]);
                start[k] = dot2(&t.flat_along[k], &flat[i]);
                end[k] = start[k] + length;
            } else {
                delta[k] = dot2(&t.flat_outward[k], &flat[j]);
                end[k] = dot2(&t.flat_along[k], &flat[j]);
                start[k] = end[k] - length;
            }
        }
        (signed, delta, start, end)
    }

    /// [`Self::foot`] for the gradients: the positions of both ends of each edge from their own
    /// vertices (next to a vertex, the one from the far end minus the edge's length would keep
    /// only an absolute accuracy of `eps`), and, given the exact query point `x` (in the user's
    /// units), the signed height, the distances from the edges and the positions along them
    /// from it in twice the working precision (see [`twofold`]), so that they keep their digits
    /// however small they are (the derivatives kept). All of them from the exact point, or all
    /// from the in-plane positions of the vertices: mixed, the two edges at a vertex would see
    /// feet `eps h` apart (as [`Self::foot`] explains).
    fn exact_foot<V: Smooth<Scalar = T>>(
        &self,
        t: &Triangle<T>,
        x: Option<&Point<T, 3>>,
        a: &[[V; 3]; 3],
        d: &[V; 3],
        (signed, delta, _, _): Foot<V>,
    ) -> Foot<V> {
        let flat = in_plane(t, a);
        let start: [V; 3] = std::array::from_fn(|k| dot2(&t.flat_along[k], &flat[(k + 1) % 3]));
        let end: [V; 3] = std::array::from_fn(|k| dot2(&t.flat_along[k], &flat[(k + 2) % 3]));
        let Some(x) = x else {
            return (signed, delta, start, end);
        };
        let vertices = self.shape.vertices();
        let from = |k: usize| -> [Twofold<T>; 3] {
            let p = &vertices[t.vertices[k]];
            std::array::from_fn(|c| {
                Twofold::difference(p[c] * self.inv_scale, x[c] * self.inv_scale)
            })
        };
        let height =
            |m: &[Twofold<T>; 3], length: T, k: usize| twofold::dot(m, &from(k)).value() / length;
        let signed = signed.with_value(height(&t.exact_normal, t.normal_length, nearest(d)));
        let delta = std::array::from_fn(|k| {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let end = if d[i].value() <= d[j].value() { i } else { j };
            delta[k].with_value(height(&t.exact_outward[k], t.outward_length[k], end))
        });
        let start = std::array::from_fn(|k| {
            start[k].with_value(height(&t.exact_edge[k], t.length[k], (k + 1) % 3))
        });
        let end = std::array::from_fn(|k| {
            end[k].with_value(height(&t.exact_edge[k], t.length[k], (k + 2) % 3))
        });
        (signed, delta, start, end)
    }

    /// `W`, from `sum_k w_k` or from `sum_k w_k (P_k - c).u / |X - c|`, whichever cancels less
    /// (`diffs` as [`Self::compute`] left them, in units of `1 / ratio` times the mesh's size).
    fn total<V: Smooth<Scalar = T>>(&self, out: &[V], diffs: &[[V; 3]], sum: V, ratio: T) -> V {
        let plain_abs = out.iter().fold(T::zero(), |m, w| m + w.value().abs());
        let e: [V; 3] = std::array::from_fn(|c| V::splat(self.offsets[0][c] * ratio) - diffs[0][c]);
        let distance = norm(&e);
        if !(distance.value() > T::zero() && distance.value().is_finite()) {
            return sum;
        }
        let u = e.map(|c| c / distance);
        let (mut moment, mut moment_abs) = (V::zero(), T::zero());
        for (w, o) in out.iter().zip(&self.offsets) {
            let t = *w * dot(o, &u);
            moment = moment + t;
            moment_abs += t.value().abs();
        }
        if moment_abs * sum.value().abs() < plain_abs * moment.value().abs() {
            moment.scale(ratio) / distance
        } else {
            sum
        }
    }

    /// The weights at `x` into `out` ([`Self::compute`] in one dispatch, for the values), with
    /// the differences and distances left in `diffs` and `dist`.
    fn weigh(
        &self,
        x: &Point<T, 3>,
        diffs: &mut [[T; 3]],
        dist: &mut [T],
        out: &mut [T],
    ) -> Outcome<T, T> {
        let vertices = self.shape.vertices();
        self.arch.dispatch(Weigh {
            coords: self,
            diff: |k: usize| std::array::from_fn(|c| vertices[k][c] - x[c]),
            gradients: false,
            exact: None,
            diffs,
            dist,
            out,
        })
    }

    /// Splits the workspace into the differences (`[x, y, z]` per vertex) and the distances.
    fn scratch<'a>(&self, workspace: &'a mut Workspace<T, 3>) -> (&'a mut [[T; 3]], &'a mut [T]) {
        let n = self.vertex_count();
        let (_, scalars) = workspace.buffers(0, 4 * n);
        let (diffs, dist) = scalars.split_at_mut(3 * n);
        (diffs.as_chunks_mut::<3>().0, dist)
    }
}

/// [`MeanValue3d::compute`] for one point (scalars, or duals for the gradients), compiled as a
/// whole (the quadratures' SIMD sums inlined) for the instruction set found at construction:
/// one dispatch per point, not one per triangle.
struct Weigh<'a, T: Real, V, F> {
    coords: &'a MeanValue3d<T>,
    /// `P_k - X` (in the user's units).
    diff: F,
    gradients: bool,
    exact: Option<&'a Point<T, 3>>,
    diffs: &'a mut [[V; 3]],
    dist: &'a mut [V],
    out: &'a mut [V],
}

impl<T: Real, V: Smooth<Scalar = T>, F: Fn(usize) -> [V; 3]> pulp::WithSimd for Weigh<'_, T, V, F> {
    type Output = Outcome<V, T>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Outcome<V, T> {
        self.coords.compute(
            simd,
            self.diff,
            self.gradients,
            self.exact,
            (self.diffs, self.dist),
            self.out,
        )
    }
}

/// `c . a` for a constant vector `c`.
#[inline(always)]
fn dot<V: Num>(c: &Point<V::Scalar, 3>, a: &[V; 3]) -> V {
    a[0].scale(c[0]) + a[1].scale(c[1]) + a[2].scale(c[2])
}

/// `P_i - X` in the plane of the triangle (in its frame, `along[2]` and `across`), for each of
/// its vertices: the foot's position from each, taken once ([`MeanValue3d::foot`]).
#[inline(always)]
fn in_plane<T: Real, V: Smooth<Scalar = T>>(t: &Triangle<T>, a: &[[V; 3]; 3]) -> [[V; 2]; 3] {
    std::array::from_fn(|i| [dot(&t.along[2], &a[i]), dot(&t.across, &a[i])])
}

/// `c . a` in a triangle's plane.
#[inline(always)]
fn dot2<V: Num>(c: &[V::Scalar; 2], a: &[V; 2]) -> V {
    a[0].scale(c[0]) + a[1].scale(c[1])
}

/// `|a|^2`.
#[inline(always)]
fn norm_squared<V: Num>(a: &[V; 3]) -> V {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

/// `|a|`.
#[inline(always)]
fn norm<V: Num>(a: &[V; 3]) -> V {
    norm_squared(a).sqrt()
}

/// `sqrt(x^2 + y^2)`: from the squares where they neither overflow nor underflow
/// ([`tolerance::hypot_from_squares`]; within about a unit in the last place, and several
/// times faster than the library's `hypot`), from `hypot` elsewhere.
#[inline(always)]
fn hypot<V: Smooth>(x: V, y: V) -> V {
    let m = x.value().abs().max(y.value().abs());
    let (low, high) = tolerance::hypot_from_squares::<V::Scalar>();
    if m > low && m < high {
        (x * x + y * y).sqrt()
    } else {
        x.hypot(y)
    }
}

/// The position of the smallest of three distances.
fn nearest<V: Smooth>(d: &[V; 3]) -> usize {
    let d = d.map(|d| d.value());
    if d[0] <= d[1] && d[0] <= d[2] {
        0
    } else if d[1] <= d[2] {
        1
    } else {
        2
    }
}

impl<T: Real> BarycentricCoordinates<T, 3> for MeanValue3d<T> {
    fn vertex_count(&self) -> usize {
        self.shape.vertices().len()
    }

    /// The coordinates at `x`; [`EvalError::Undefined`] if the weights' sum vanishes (possible
    /// for non-convex cages, not observed in practice), [`EvalError::OutOfRange`] if the
    /// differences `P - X` overflow.
    fn evaluate(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        let n = self.vertex_count();
        check_query(x, out, n)?;
        let (diffs, dist) = self.scratch(workspace);
        match self.weigh(x, diffs, dist, out) {
            Outcome::Boundary(_) => Ok(()),
            Outcome::Weights { sum, ratio } => {
                let total = self.total(out, diffs, sum, ratio);
                // A coordinate that overflows (with a finite W) is out of range.
                normalize(out, total).map_err(|e| {
                    if total != T::zero() && total.is_finite() {
                        EvalError::OutOfRange
                    } else {
                        e
                    }
                })
            }
            Outcome::OutOfRange => Err(EvalError::OutOfRange),
        }
    }

    /// The coordinates at `x` (as [`evaluate`](Self::evaluate)) and their gradients; fails as
    /// `evaluate` does, and with [`EvalError::OnBoundary`] on a triangle (or at a vertex: the
    /// first triangle that has it), where the gradients are not evaluated.
    fn evaluate_with_gradients(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        self.gradients(x, workspace, out, gradients)
    }

    /// The weights `w_i` above, in the mesh's units; [`EvalError::OnBoundary`] on a triangle
    /// (or at a vertex: the first triangle that has it). Far away they underflow (they fall
    /// like the cube of the distance).
    fn weights(
        &self,
        x: &Point<T, 3>,
        workspace: &mut Workspace<T, 3>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        let n = self.vertex_count();
        check_query(x, out, n)?;
        let (diffs, dist) = self.scratch(workspace);
        match self.weigh(x, diffs, dist, out) {
            Outcome::Boundary(location) => Err(location
                .boundary_error(|v| self.facet_of_vertex(v))
                .unwrap_or(EvalError::Undefined)),
            Outcome::Weights { ratio, .. } => {
                Ok(rescale(out, self.inv_scale * ratio * ratio * ratio))
            }
            Outcome::OutOfRange => Err(EvalError::OutOfRange),
        }
    }
}
