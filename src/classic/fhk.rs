//! The Floater–Hormann–Kós family (Section 3 of the paper).

use super::{
    at, check_polygon, dot, edge_coordinates, normalize, normalized, polygon_offsets, rescale,
    Offset,
};
use crate::coordinates::{check_query, BarycentricCoordinates, Workspace};
use crate::error::{EvalError, ShapeError};
use crate::kernel::{self, run_blocks, run_gradient_blocks, BlockKernel};
use crate::lanes::{all_lanes, LaneMask, Lanes, LANES, WIDE};
use crate::located::Location;
use crate::num::{reciprocals, Num, ProductRange};
use crate::power::Power;
use crate::shape::power_of_two_scale;
use crate::tolerance;
use crate::{cast, Point, Real};

mod gradient;

/// The Floater–Hormann–Kós family of coordinates for a **strictly convex** polygon, with
/// `c_i = r_i^alpha` (`r_i = |P_i - X|`):
///
/// ```text
/// w_i = (c_{i+1} A_{i-1} + c_i B_i + c_{i-1} A_i) / (A_{i-1} A_i)
/// ```
///
/// with `A_i` the signed area of `(X, P_i, P_{i+1})` and `B_i` that of `(P_{i-1}, X, P_{i+1})`
/// (Eq. 3). `alpha = 0` gives Wachspress, `alpha = 1` mean value, `alpha = 2` discrete harmonic
/// coordinates.
///
/// **Inside** the polygon every `A_i > 0` and the coordinates are smooth. On an edge, the
/// edge's barycentric coordinates are returned; at a vertex, the unit coordinate.
/// **Outside**, the formula is a rational function with poles (where `W = 0`, and on the
/// lines through the edges): partition of unity and linear precision still hold away from them,
/// and at a pole [`EvalError::Undefined`] is returned, never NaN.
#[derive(Clone, Debug)]
pub struct FloaterHormannKos<T: Real> {
    vertices: Vec<Point<T, 2>>,
    alpha: T,
    /// `alpha`, classified.
    power: Power<T>,
    inv_scale: T,
    /// Per vertex and edge, scaled to unit size.
    geometry: Vec<VertexData<T>>,
    /// The centre of the scaled polygon's bounding box, and the box's diagonal.
    centre: (T, T),
    diagonal: T,
    /// `(2 diagonal)^2`: a point farther than `2 diagonal` from the last vertex takes
    /// [`robust_weights`].
    far2: T,
    /// `1` for a counter-clockwise polygon, `-1` for a clockwise one: the sign of every `A_k`
    /// inside.
    side: T,
}

/// The largest power of two not above `x` (positive and finite), found without rounding
/// (from the value of a dual number).
fn power_of_two_below<T: Real, V: Num<Scalar = T, Mask = bool>>(x: V) -> T {
    let two = cast::<T>(2.0);
    let big = cast::<T>(1152921504606846976.0); // 2^60
    let mut s = T::one();
    while x.ge(V::splat(s * big)) {
        s *= big;
    }
    while x.lt(V::splat(s / big)) {
        s /= big;
    }
    while x.ge(V::splat(s * two)) {
        s *= two;
    }
    while x.lt(V::splat(s)) {
        s /= two;
    }
    s
}

/// What [`robust_weights`] found.
enum Robust<V, T> {
    /// The weights times a common factor (in `out`): their sum and the factor (as two
    /// factors, whose product may overflow).
    Weights(V, [T; 2]),
    /// The point is on edge `(k, k + 1)` (within rounding).
    OnEdge(usize, usize),
}

/// The weights at the scaled point `(xs, ys)` in a form without cancellation, overflow or
/// underflow at any distance (for the points the first pass flags: far away, next to a
/// vertex, near an edge's line), from the doubled areas `a` of
/// [`FloaterHormannKos::locate`], into `out`, as `w_k f_0 f_1` for common factors `f_i > 0`;
/// returns their sum (far away, the sum from linear precision, without cancellation) and
/// `[f_0, f_1]`. [`EvalError::Undefined`] where an area is zero (on the line through an edge, off
/// the boundary). For one point (`V = T`) or one point with its gradient (`V` a dual number).
///
/// With `D_k = P_k - X`, `r_k = |D_k|` and `e_k = P_{k+1} - P_k`, the identity
/// `A_k D_{k-1} - B_k D_k + A_{k-1} D_{k+1} = 0` turns Eq. 3 into
/// `w_k = t+_k / A_k + t-_k / A_{k-1}`, `t+_k = c_{k+1} - c_k D_k.D_{k+1} / r_k^2`,
/// `t-_k = c_{k-1} - c_k D_{k-1}.D_k / r_k^2`: for `alpha = 0` the cotangent form
/// `(D_k.e_{k-1} / A_{k-1} - D_k.e_k / A_k) / r_k^2`, for `alpha = 2`
/// `D_{k+1}.e_k / A_k - D_{k-1}.e_{k-1} / A_{k-1}`, for `alpha = 1` the half-angle tangents
/// `(tan(theta_{k-1} / 2) + tan(theta_k / 2)) / r_k`; otherwise
/// `t+_k = (c_k / r_k) (r_k (rho^alpha - 1) - D_k.e_k / r_k)` with `rho = r_{k+1} / r_k`
/// (and `t-_k` alike), `rho^alpha - 1` from `exp_m1` and `ln_1p` of `(r_{k+1} - r_k) / r_k`.
/// Every division by a small area or distance is by `A_k / mu_A` or `r_k / mu_r`, with
/// `mu_A`, `mu_r` powers of two at the smallest of them.
fn robust_weights<T: Real, V: Num<Scalar = T, Mask = bool>>(
    coords: &FloaterHormannKos<T>,
    (xs, ys): (V, V),
    a: &mut [V],
    out: &mut [V],
) -> Result<Robust<V, T>, EvalError> {
    let g = &coords.geometry;
    let n = g.len();
    let zero = V::zero();
    let mut min_a = V::splat(tolerance::largest_finite::<T>());
    let (mut min_r, mut max_r) = (min_a, zero);
    let at_vertex = |v: &VertexData<T>| (V::splat(v.px) - xs, V::splat(v.py) - ys);
    for (k, v) in g.iter().enumerate() {
        // The area from the nearer end of the edge where the first pass's (from P_k) is zero:
        // next to P_{k+1}, X - P_k may have rounded X onto P_{k+1}.
        let j = (k + 1) % n;
        if a[k].eq(zero) {
            let w = &g[j];
            a[k] = doubled_area(v, (xs - V::splat(w.px), ys - V::splat(w.py)));
        }
        if a[k].eq(zero) {
            // On the edge's line within rounding: on the edge itself (closer than `locate`
            // looks), or at a pole.
            let ((ix, iy), (jx, jy)) = (at_vertex(v), at_vertex(&g[j]));
            if (ix * jx + iy * jy).lt(zero) {
                return Ok(Robust::OnEdge(k, j));
            }
            return Err(EvalError::Undefined);
        }
        min_a = min_a.min(a[k].abs());
        let (dx, dy) = at_vertex(v);
        let r = dx.hypot(dy);
        min_r = min_r.min(r);
        max_r = max_r.max(r);
    }
    if min_r.eq(zero) || !max_r.is_finite() {
        return Err(EvalError::Undefined);
    }
    let mu_a = power_of_two_below(min_a);
    let mu_r = power_of_two_below(min_r);
    let nu = power_of_two_below(max_r);
    // Per vertex k: D_k, r_k, the unit vector u_k = D_k / r_k.
    let vertex = |k: usize| {
        let (dx, dy) = at_vertex(&g[k]);
        let r = dx.hypot(dy);
        (dx, dy, r, dx / r, dy / r)
    };
    let q = |k: usize| V::splat(mu_a) / a[k];
    let edge = |k: usize| (g[k].ex, g[k].ey);
    let dot2 = |(x, y): (V, V), (u, v): (T, T)| x.scale(u) + y.scale(v);
    // (Two factors, whose product may overflow.)
    let factor = match coords.power {
        Power::Zero => [mu_a, mu_r],
        Power::One => [mu_r, nu],
        Power::Two => [mu_a, T::one() / nu],
        _ => [mu_a, mu_r.powf(T::one() - coords.alpha)],
    };
    // tan(theta_k / 2) of edge k, theta_k the signed angle from D_k to D_{k+1}.
    let half_tangent = |k: usize| {
        let (_, _, r0, ux0, uy0) = vertex(k);
        let (_, _, r1, ux1, uy1) = vertex((k + 1) % n);
        let cos = ux0 * ux1 + uy0 * uy1;
        let sin = a[k] / r0 / r1;
        if cos.ge(zero) {
            sin / (V::one() + cos)
        } else {
            (V::one() - cos) / sin
        }
    };
    for (k, o) in out.iter_mut().enumerate().take(n) {
        let p = (k + n - 1) % n;
        let nx = (k + 1) % n;
        let (dx, dy, r, ux, uy) = vertex(k);
        *o = match coords.power {
            Power::Zero => {
                let m = dot2((ux, uy), edge(p)) * q(p) - dot2((ux, uy), edge(k)) * q(k);
                (V::splat(mu_r) / r) * m
            }
            // (The tangents fall like 1 / r far away: times nu, their sum's digits stay
            // normal to far beyond the square root of the largest number.)
            Power::One => (V::splat(mu_r) / r) * (half_tangent(p) + half_tangent(k)).scale(nu),
            Power::Two => {
                let (_, _, r1, ux1, uy1) = vertex(nx);
                let (_, _, r0, ux0, uy0) = vertex(p);
                let plus = (r1 / V::splat(nu)) * dot2((ux1, uy1), edge(k)) * q(k);
                let minus = (r0 / V::splat(nu)) * dot2((ux0, uy0), edge(p)) * q(p);
                plus - minus
            }
            _ => {
                let alpha = coords.alpha;
                // r_k (rho^alpha - 1) for the neighbour at offset D_j, through edge e between
                // them (e = D_j - D_k up to sign, given as `toward`).
                let grow = |j: usize, toward: (T, T)| {
                    let (djx, djy, rj, _, _) = vertex(j);
                    let diff = dot2((dx + djx, dy + djy), toward) / (r + rj);
                    r * ((diff / r).ln_1p().scale(alpha)).exp_m1()
                };
                let (ex, ey) = edge(k);
                let (fx, fy) = edge(p);
                let plus = grow(nx, (ex, ey)) - dot2((ux, uy), (ex, ey));
                let minus = grow(p, (-fx, -fy)) + dot2((ux, uy), (fx, fy));
                (r / V::splat(mu_r)).powf(alpha - T::one()) * (plus * q(k) + minus * q(p))
            }
        };
    }
    let (cx, cy) = (
        xs - V::splat(coords.centre.0),
        ys - V::splat(coords.centre.1),
    );
    let distance = cx.hypot(cy);
    let total = if distance.gt(V::splat(cast::<T>(2.0) * coords.diagonal)) {
        // W (X - C) = sum w_k (P_k - C) (linear precision), along X - C.
        let (ux, uy) = (cx / distance, cy / distance);
        let mut along = zero;
        for (w, v) in out.iter().zip(g) {
            along = along + *w * dot2((ux, uy), (v.px - coords.centre.0, v.py - coords.centre.1));
        }
        along / distance
    } else {
        out.iter().fold(zero, |s, w| s + *w)
    };
    Ok(Robust::Weights(total, factor))
}

/// The edge from vertex `i` to `j`: whether `X` is on it (within rounding), from its doubled
/// area `a2` with `X` (as [`areas`] computes it) and the offsets to its ends:
/// `|a2| <= eps^2 r_i r_j` and the ends on opposite sides.
#[inline(always)]
fn on_edge<V: Num>(a2: V, di: Offset<V>, dj: Offset<V>) -> V::Mask {
    let tol = V::splat(tolerance::on_facet::<V::Scalar>()) * di.r * dj.r;
    a2.abs().le(tol) & dot(di, dj).lt(V::zero())
}

/// What the weights need of vertex `k` and of edge `k` (from `P_k` to `P_{k+1}`), scaled to
/// unit size, in one cache line.
#[derive(Clone, Copy, Debug)]
struct VertexData<T> {
    /// `P_k`.
    px: T,
    py: T,
    /// Edge `k`: `P_{k+1} - P_k`, and the larger of `16 eps |e|^2` and the smallest area that
    /// [`reciprocals`] takes ([`ProductRange`]): a doubled area `|A2_k|` above `16 eps |e|^2`
    /// leaves the point off the edge (and off the line through it, where the poles are) by
    /// far more than rounding, so that [`on_edge`] cannot hold.
    ex: T,
    ey: T,
    near: T,
    /// `P_{k+1} - P_{k-1}` (for `B_k`) and the doubled area of the corner triangle
    /// `(P_{k-1}, P_k, P_{k+1})`, the numerator of Wachspress weights.
    kx: T,
    ky: T,
    corner: T,
}

/// The per-edge and per-vertex values of the first pass of [`weights`], `n` each (unused for
/// `alpha` = 0 and 2), and the areas that [`FloaterHormannKos::locate`] puts in `a` for
/// [`robust_weights`].
struct FirstPass<'a, V> {
    /// `A2_k = 2 A_k = (P_{k+1} - P_k) x (X - P_k)`, the doubled area of `(X, P_k, P_{k+1})`.
    a: &'a mut [V],
    /// `1 / A2_k`.
    q: &'a mut [V],
    /// `c_k = r_k^alpha` and `B2_k = 2 B_k = (X - P_{k-1}) x (P_{k+1} - P_{k-1})` (for
    /// `alpha` other than 0 and 2).
    c: &'a mut [V],
    b: &'a mut [V],
}

impl<'a, V> FirstPass<'a, V> {
    /// The first pass's arrays, from `4 n` values of scratch.
    fn split(scratch: &'a mut [V], n: usize) -> Self {
        let (a, rest) = scratch.split_at_mut(n);
        let (q, rest) = rest.split_at_mut(n);
        let (c, b) = rest.split_at_mut(n);
        Self {
            a,
            q,
            c,
            b: &mut b[..n],
        }
    }
}

/// Edge `k`'s doubled area `A2_k = (P_{k+1} - P_k) x (X - P_j)`, from `D_j = X - P_j` for
/// either end `j` of the edge (the same product).
#[inline(always)]
fn doubled_area<T: Real, V: Num<Scalar = T>>(g: &VertexData<T>, (dx, dy): (V, V)) -> V {
    V::splat(g.ex) * dy - V::splat(g.ey) * dx
}

/// `c_k = r_k^alpha` from `D_k = X - P_k`.
#[inline(always)]
fn distance_power<T: Real, V: Num<Scalar = T>>(power: Power<T>, (dx, dy): (V, V)) -> V {
    let s = dx * dx + dy * dy;
    match power {
        Power::Zero => V::one(),
        Power::Two => s,
        Power::One => s.sqrt(),
        _ => power.apply(s.sqrt()),
    }
}

/// Vertex `k`'s doubled area `B2_k = (X - P_j) x (P_{k+1} - P_{k-1})` of `(P_{k-1}, X,
/// P_{k+1})`, from `D_j = X - P_j` for `j = k - 1` or `k + 1` (the same product).
#[inline(always)]
fn spread_area<T: Real, V: Num<Scalar = T>>(g: &VertexData<T>, (px, py): (V, V)) -> V {
    px * V::splat(g.ky) - py * V::splat(g.kx)
}

/// The numerator `N_k = c_{k+1} A2_{k-1} + c_k B2_k + c_{k-1} A2_k` of vertex `k`'s weight
/// (`c` and `a` of vertices / edges `k - 1`, `k`, `k + 1`).
#[inline(always)]
fn numerator<V: Num>([c_prev, c_k, c_next]: [V; 3], [a_prev, a_k]: [V; 2], b_k: V) -> V {
    c_next * a_prev + c_k * b_k + c_prev * a_k
}

/// Whether the point `(xs, ys)` is farther than `sqrt(far2)` from the last vertex, and the
/// start of the least `side A2_k - near_k` ([`edge_area`]).
#[inline(always)]
fn reliability_start<T: Real, V: Num<Scalar = T>>(
    geometry: &[VertexData<T>],
    (xs, ys): (V, V),
    far2: T,
) -> (V::Mask, V) {
    let last = &geometry[geometry.len() - 1];
    let d = (xs - V::splat(last.px), ys - V::splat(last.py));
    let far = (d.0 * d.0 + d.1 * d.1).gt(V::splat(far2));
    (far, V::splat(tolerance::largest_finite::<T>()))
}

/// Edge `k`'s `D_k = X - P_k` and doubled area `A2_k`, with the least `side A2_k - near_k` so
/// far into `least`. (`side A2_k` is `|A2_k|` where the point is on the polygon's side of the
/// edge's line, negative beyond; the difference is zero or below exactly where `side A2_k <=
/// near_k`: two numbers' difference rounds to zero only where they are equal. One subtraction
/// and one `minpd` per edge, where a comparison per edge compiled to several instructions on
/// the masks.)
#[inline(always)]
fn edge_area<T: Real, V: Num<Scalar = T>>(
    g: &VertexData<T>,
    (xs, ys, side): (V, V, T),
    least: &mut V,
) -> ((V, V), V) {
    let d = (xs - V::splat(g.px), ys - V::splat(g.py));
    let area = doubled_area(g, d);
    *least = least.lesser(area * V::splat(side) - V::splat(g.near));
    (d, area)
}

/// Edge `k` of the first pass of [`weights`], from `D_{k-1}` in `d` ([`edge_area`], `D_k` into
/// `d`): its area into `f.a`, `c_k` and `B2_k` into `f.c` and `f.b`; its area.
#[inline(always)]
fn first_edge<T: Real, V: Num<Scalar = T>>(
    (g, k): (&VertexData<T>, usize),
    power: Power<T>,
    point: (V, V, T),
    (d, least): (&mut (V, V), &mut V),
    f: &mut FirstPass<'_, V>,
) -> V {
    let prev = *d;
    let area;
    (*d, area) = edge_area(g, point, least);
    (f.c[k], f.b[k]) = (distance_power(power, *d), spread_area(g, prev));
    f.a[k] = area;
    area
}

/// Vertex `k`'s weight (with `p = k - 1` and `nx = k + 1`, cyclically) of [`weights`].
#[inline(always)]
fn vertex_weight<V: Num>(f: &FirstPass<'_, V>, (k, p, nx): (usize, usize, usize)) -> V {
    numerator([f.c[p], f.c[k], f.c[nx]], [f.a[p], f.a[k]], f.b[k]) * f.q[p] * f.q[k]
}

/// The weight of vertex `k` (neither the first nor the last) into `w[k]`; the weight.
#[inline(always)]
fn put_weight<V: Num>(f: &FirstPass<'_, V>, k: usize, w: &mut [V]) -> V {
    w[k] = vertex_weight(f, (k, k - 1, k + 1));
    w[k]
}

/// The weights of vertices `k` to `k + 3` (none of them the first or the last) into `w`; their
/// sum, added in pairs.
#[inline(always)]
fn four_weights<V: Num>(f: &FirstPass<'_, V>, k: usize, w: &mut [V]) -> V {
    let group = [
        vertex_weight(f, (k, k - 1, k + 1)),
        vertex_weight(f, (k + 1, k, k + 2)),
        vertex_weight(f, (k + 2, k + 1, k + 3)),
        vertex_weight(f, (k + 3, k + 2, k + 4)),
    ];
    w[k..k + 4].copy_from_slice(&group);
    (group[0] + group[1]) + (group[2] + group[3])
}

/// [`weights`] for `alpha = 0` (Wachspress coordinates, whose numerators are the corners'
/// doubled areas): `w_k = corner_k / (A2_{k-1} A2_k)`, vertex `k`'s with edge `k`, vertex 0's
/// last (from edge `n - 1`'s), nothing per vertex through memory; returns what [`weights`]
/// does. `rows` are the block's rows, whose cache lines it asks for ahead
/// ([`kernel::prefetch_rows`]; none for one point, nor for blocks of fewer than
/// [`tolerance::PREFETCH_FROM`] vertices).
#[inline(always)]
fn wachspress_weights<T: Real, V: Num<Scalar = T>, const R: usize>(
    geometry: &[VertexData<T>],
    (xs, ys): (V, V),
    (far2, side): (T, T),
    w: &mut [V],
    rows: &[&mut [T]; R],
) -> (V::Mask, V) {
    let n = geometry.len();
    let w = &mut w[..n];
    let (far, mut least) = reliability_start(geometry, (xs, ys), far2);
    let point = (xs, ys, side);
    // `1 / A2` of the previous edge and of edge 0.
    let (mut q_prev, mut q_first) = (V::zero(), V::zero());
    let mut total = V::zero();
    let whole = n - n % 4;
    for k in (0..whole).step_by(4) {
        kernel::prefetch_rows(rows, k, 1);
        let mut area = [V::zero(); 4];
        for (j, a) in area.iter_mut().enumerate() {
            (_, *a) = edge_area(&geometry[k + j], point, &mut least);
        }
        let q = reciprocals(area);
        let ws = [
            V::splat(geometry[k].corner) * q_prev * q[0],
            V::splat(geometry[k + 1].corner) * q[0] * q[1],
            V::splat(geometry[k + 2].corner) * q[1] * q[2],
            V::splat(geometry[k + 3].corner) * q[2] * q[3],
        ];
        w[k..k + 4].copy_from_slice(&ws);
        total = if k == 0 {
            q_first = q[0];
            (ws[1] + ws[2]) + ws[3]
        } else {
            total + ((ws[0] + ws[1]) + (ws[2] + ws[3]))
        };
        q_prev = q[3];
    }
    for (k, g) in geometry.iter().enumerate().skip(whole) {
        kernel::prefetch_rows(rows, k, 1);
        let (_, area) = edge_area(g, point, &mut least);
        let q = V::one() / area;
        if k == 0 {
            q_first = q;
        } else {
            w[k] = V::splat(g.corner) * q_prev * q;
            total = total + w[k];
        }
        q_prev = q;
    }
    w[0] = V::splat(geometry[0].corner) * q_prev * q_first;
    let unusual = far | least.le(V::zero());
    (unusual, total + w[0])
}

/// `D . e` for an offset `D` and an edge `e`.
#[inline(always)]
fn along<T: Real, V: Num<Scalar = T>>((dx, dy): (V, V), (ex, ey): (T, T)) -> V {
    dx * V::splat(ex) + dy * V::splat(ey)
}

/// [`weights`] for `alpha = 2` (discrete harmonic coordinates) in the form of the cotangents:
/// `w_k = s_{k-1} / A2_{k-1} - t_k / A2_k` with `s_k = D_k . e_k` and `t_k = D_{k+1} . e_k` the
/// offsets of edge `k`'s ends along the edge (`s_k / A2_k` and `-t_k / A2_k` are the cotangents
/// of the angles at `P_k` and `P_{k+1}` in the triangle `(X, P_k, P_{k+1})`). It equals
/// `N_k / (A2_{k-1} A2_k)` with `c = r^2` in exact arithmetic, with two dot products and two
/// multiplications per edge and one difference per vertex instead of `c_k`, `B2_k` and the
/// three terms of `N_k`, and nothing per vertex through memory. Vertex `k`'s weight comes with
/// edge `k + 1` (its `D_{k+1}`), vertex 0's last; returns what [`weights`] does, and asks for
/// the cache lines of `rows` as [`wachspress_weights`] does.
#[inline(always)]
fn harmonic_weights<T: Real, V: Num<Scalar = T>, const R: usize>(
    geometry: &[VertexData<T>],
    (xs, ys): (V, V),
    (far2, side): (T, T),
    w: &mut [V],
    rows: &[&mut [T]; R],
) -> (V::Mask, V) {
    let n = geometry.len();
    let w = &mut w[..n];
    let (far, mut least) = reliability_start(geometry, (xs, ys), far2);
    let point = (xs, ys, side);
    let last = &geometry[n - 1];
    // Carried from edge to edge: the previous edge, `1 / A2` of the previous edge, `s / A2` of
    // the two before; `t_{n-1}` (from `D_0`) and `t_0 / A2_0`, for the last vertex and the first.
    let mut e_prev = (last.ex, last.ey);
    let mut q_prev = V::zero();
    let (mut sigma_2, mut sigma_1) = (V::zero(), V::zero());
    let (mut t_last, mut tau_first) = (V::zero(), V::zero());
    let mut total = V::zero();
    let whole = n - n % 4;
    for k in (0..whole).step_by(4) {
        kernel::prefetch_rows(rows, k, 1);
        let (mut area, mut s, mut t) = ([V::zero(); 4], [V::zero(); 4], [V::zero(); 4]);
        for j in 0..4 {
            let g = &geometry[k + j];
            let d;
            (d, area[j]) = edge_area(g, point, &mut least);
            (s[j], t[j]) = (along(d, (g.ex, g.ey)), along(d, e_prev));
            e_prev = (g.ex, g.ey);
        }
        let q = reciprocals(area);
        let sigma = [s[0] * q[0], s[1] * q[1], s[2] * q[2], s[3] * q[3]];
        // `t_{k+j-1} / A2_{k+j-1}`, and the weights of vertices `k - 1` to `k + 2`.
        let tau = [t[0] * q_prev, t[1] * q[0], t[2] * q[1], t[3] * q[2]];
        let ws = [
            sigma_2 - tau[0],
            sigma_1 - tau[1],
            sigma[0] - tau[2],
            sigma[1] - tau[3],
        ];
        if k == 0 {
            (t_last, tau_first) = (t[0], tau[1]);
            w[1..3].copy_from_slice(&ws[2..]);
            total = ws[2] + ws[3];
        } else {
            w[k - 1..k + 3].copy_from_slice(&ws);
            total = total + ((ws[0] + ws[1]) + (ws[2] + ws[3]));
        }
        (sigma_2, sigma_1, q_prev) = (sigma[2], sigma[3], q[3]);
    }
    for (k, g) in geometry.iter().enumerate().skip(whole) {
        kernel::prefetch_rows(rows, k, 1);
        let (d, area) = edge_area(g, point, &mut least);
        let q = V::one() / area;
        let (sigma, t) = (along(d, (g.ex, g.ey)) * q, along(d, e_prev));
        e_prev = (g.ex, g.ey);
        match k {
            0 => t_last = t,
            1 => tau_first = t * q_prev,
            _ => {
                w[k - 1] = sigma_2 - t * q_prev;
                total = total + w[k - 1];
            }
        }
        (sigma_2, sigma_1, q_prev) = (sigma_1, sigma, q);
    }
    w[n - 1] = sigma_2 - t_last * q_prev;
    w[0] = sigma_1 - tau_first;
    let unusual = far | least.le(V::zero());
    (unusual, (total + w[n - 1]) + w[0])
}

/// The weights for the point `(xs, ys)` (scaled) into `w`, for any `alpha` (but 0 and 2, which
/// have sweeps of their own, [`wachspress_weights`] and [`harmonic_weights`]): vertex `k`'s
/// `w_k = N_k / (A2_{k-1} A2_k)` (half of Eq. 3's, whose areas are not doubled), with `N_k =
/// c_{k+1} A2_{k-1} + c_k B2_k + c_{k-1} A2_k`. One sweep over the edges, four at a time with
/// one division for their `1 / A2` ([`reciprocals`]; the last `n % 4` by division), into `f`;
/// each weight as soon as the edges it needs are done (`c_{k+1}` the last: the weights of
/// vertices `k - 1` to `k + 2` after edges `k` to `k + 3`), vertex 0's last.
///
/// Returns the mask of points whose weights are not reliable, for which the caller takes
/// [`robust_weights`], and the weights' sum (four at a time in pairs). Not reliable: the
/// weights of a point farther than `sqrt(far2)` from the last vertex (their numerators
/// cancel), and of one with an area of unusual size, `side A2_k <= near_k` (outside the
/// polygon, near an edge's line, or too small for [`reciprocals`], see
/// [`VertexData::near`]). No area of a nearer point is too large for [`reciprocals`]: the
/// polygon is scaled to within a factor 2 of unit size, so that its bounding box's diagonal
/// `L` is at most `2 sqrt(2)`, and `|A2_k| <= |e_k| |D_k| <= L (2L + L) <= 24`, far below the
/// largest number [`reciprocals`] takes ([`ProductRange`]: `2^28` in `f32`).
#[inline(always)]
fn weights<T: Real, V: Num<Scalar = T>>(
    geometry: &[VertexData<T>],
    power: Power<T>,
    (xs, ys): (V, V),
    (far2, side): (T, T),
    f: &mut FirstPass<'_, V>,
    w: &mut [V],
) -> (V::Mask, V) {
    let n = geometry.len();
    let w = &mut w[..n];
    let last = &geometry[n - 1];
    let mut d = (xs - V::splat(last.px), ys - V::splat(last.py));
    let (far, mut least) = reliability_start(geometry, (xs, ys), far2);
    let point = (xs, ys, side);
    let mut total = V::zero();
    let whole = n - n % 4;
    for k in (0..whole).step_by(4) {
        let mut group = [V::zero(); 4];
        for (j, area) in group.iter_mut().enumerate() {
            let state = (&mut d, &mut least);
            let edge = (&geometry[k + j], k + j);
            *area = first_edge(edge, power, point, state, f);
        }
        f.q[k..k + 4].copy_from_slice(&reciprocals(group));
        if k == 0 {
            // Vertex 0 needs edge n - 1, vertex 3 `c_4`.
            for v in 1..3 {
                total = total + put_weight(f, v, w);
            }
        } else {
            total = total + four_weights(f, k - 1, w);
        }
    }
    for (k, g) in geometry.iter().enumerate().skip(whole) {
        let state = (&mut d, &mut least);
        let area = first_edge((g, k), power, point, state, f);
        f.q[k] = V::one() / area;
    }
    let done = if whole == 0 { 1 } else { whole - 1 };
    for v in done..n - 1 {
        total = total + put_weight(f, v, w);
    }
    w[n - 1] = vertex_weight(f, (n - 1, n - 2, 0));
    w[0] = vertex_weight(f, (0, n - 1, 1));
    let unusual = far | least.le(V::zero());
    (unusual, (total + w[n - 1]) + w[0])
}

impl<T: Real> FloaterHormannKos<T> {
    /// The member with exponent `alpha` (finite). Fails unless the polygon is strictly convex
    /// (either orientation), with at least 3 finite vertices.
    pub fn new<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
        alpha: T,
    ) -> Result<Self, ShapeError> {
        let vertices: Vec<Point<T, 2>> = vertices.into_iter().map(Into::into).collect();
        check_polygon(&vertices)?;
        if !alpha.is_finite() {
            return Err(ShapeError::InvalidParameter { name: "alpha" });
        }
        let scale = power_of_two_scale(&vertices);
        let n = vertices.len();
        // Strict convexity: every corner turns the same way, and the turns add up to one turn.
        let mut sign = T::zero();
        let mut turning = T::zero();
        for i in 0..n {
            let a = (vertices[(i + n - 1) % n] - vertices[i]) / scale;
            let b = (vertices[(i + 1) % n] - vertices[i]) / scale;
            let c = super::cross2(&b, &a);
            let tol = tolerance::convex_corner::<T>() * a.norm() * b.norm();
            if c.abs() <= tol || (sign != T::zero() && c.signum() != sign) {
                return Err(ShapeError::UnsuitableShape {
                    reason: format!("the polygon must be strictly convex; corner {i} is not"),
                });
            }
            sign = c.signum();
            turning += c.atan2(-a.dot(&b));
        }
        // Every corner turns the same way, so the turning angles add up to 2 pi k with an
        // integer k >= 1 (to within the rounding of n `atan2`, which in `f32` exceeds any fixed
        // tolerance for large n): k = 1 exactly when the sum is below 3 pi.
        if turning.abs() > cast::<T>(3.0) * T::pi() {
            return Err(ShapeError::UnsuitableShape {
                reason: "the polygon must be strictly convex; it winds more than once".into(),
            });
        }
        let inv_scale = T::one() / scale;
        let p: Vec<Point<T, 2>> = vertices.iter().map(|v| v * inv_scale).collect();
        let (mut lo, mut hi) = (p[0], p[0]);
        for v in &p {
            for d in 0..2 {
                lo[d] = lo[d].min(v[d]);
                hi[d] = hi[d].max(v[d]);
            }
        }
        let centre = (
            (lo[0] + hi[0]) / cast::<T>(2.0),
            (lo[1] + hi[1]) / cast::<T>(2.0),
        );
        let diagonal = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
        let far = cast::<T>(2.0) * diagonal;
        let sixteen_eps = tolerance::convex_corner::<T>();
        let range = ProductRange::new();
        let geometry = (0..n)
            .map(|k| {
                let (prev, next) = (p[(k + n - 1) % n], p[(k + 1) % n]);
                let (e, spread) = (next - p[k], next - prev);
                VertexData {
                    px: p[k][0],
                    py: p[k][1],
                    ex: e[0],
                    ey: e[1],
                    near: (sixteen_eps * e.norm_squared()).max(range.lo()),
                    kx: spread[0],
                    ky: spread[1],
                    corner: super::cross2(&(p[k] - prev), &spread),
                }
            })
            .collect();
        Ok(Self {
            vertices,
            alpha,
            power: Power::alpha(alpha),
            inv_scale,
            geometry,
            centre,
            diagonal,
            far2: far * far,
            side: sign,
        })
    }
    /// Wachspress coordinates (`alpha = 0`).
    pub fn wachspress<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        Self::new(vertices, T::zero())
    }
    /// Mean value coordinates of a convex polygon (`alpha = 1`).
    pub fn mean_value<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        Self::new(vertices, T::one())
    }
    /// Discrete harmonic coordinates (`alpha = 2`).
    pub fn discrete_harmonic<P: Into<Point<T, 2>>>(
        vertices: impl IntoIterator<Item = P>,
    ) -> Result<Self, ShapeError> {
        Self::new(vertices, cast::<T>(2.0))
    }
    /// The polygon's vertices.
    pub fn vertices(&self) -> &[Point<T, 2>] {
        &self.vertices
    }
    /// The exponent `alpha`.
    pub fn alpha(&self) -> T {
        self.alpha
    }

    /// The offsets of `x` (into `offsets`) and where it is: at a vertex or on an edge (the
    /// boundary coordinates are then in `out`), or off the boundary. `area` holds the doubled
    /// areas of the first pass (from the first end of each edge); they are replaced by the
    /// cross products from the nearer end, which keep their digits next to either end.
    fn locate(
        &self,
        x: &Point<T, 2>,
        area: &mut [T],
        offsets: &mut [[T; 3]],
        out: &mut [T],
    ) -> Location {
        let n = self.vertices.len();
        if let Some(vertex) = polygon_offsets(&self.vertices, self.inv_scale, x, offsets, out) {
            return vertex;
        }
        for (i, a2) in area[..n].iter_mut().enumerate() {
            let j = (i + 1) % n;
            let (di, dj) = (at(offsets, i), at(offsets, j));
            let near = if dj.r < di.r { dj } else { di };
            *a2 = doubled_area(&self.geometry[i], (near.x, near.y));
            if on_edge(*a2, di, dj) {
                return edge_coordinates(out, (i, j), (di, dj));
            }
        }
        Location::Off
    }

    /// The first pass and the weights ([`weights`]) for the scaled point `(xs, ys)`, into `f`
    /// and `w`: the points with an area of unusual size (whose weights are not reliable) and
    /// the weights' sum (`rows`: see [`wachspress_weights`]; used for `alpha` 0 and 2 only).
    #[inline(always)]
    fn first_and_weights<V: Num<Scalar = T>, const R: usize>(
        &self,
        (xs, ys): (V, V),
        f: &mut FirstPass<'_, V>,
        w: &mut [V],
        rows: &[&mut [T]; R],
    ) -> (V::Mask, V) {
        let (g, p, limits) = (&self.geometry, self.power, (self.far2, self.side));
        match self.power {
            Power::Zero => wachspress_weights(g, (xs, ys), limits, w, rows),
            Power::Two => harmonic_weights(g, (xs, ys), limits, w, rows),
            _ => weights(g, p, (xs, ys), limits, f, w),
        }
    }

    /// The first pass and the weights for `x` (into `out`); whether `x` has an area of unusual
    /// size, and the weights' sum.
    fn first_at<'a>(
        &self,
        x: &Point<T, 2>,
        scratch: &'a mut [T],
        out: &mut [T],
    ) -> (FirstPass<'a, T>, bool, T) {
        let mut f = FirstPass::split(scratch, self.vertices.len());
        let xs = (x[0] * self.inv_scale, x[1] * self.inv_scale);
        let (unusual, total) = self.first_and_weights(xs, &mut f, out, &[]);
        (f, unusual, total)
    }

    /// [`robust_weights`] at `x`, from the areas of [`locate`].
    fn robust(
        &self,
        x: &Point<T, 2>,
        a: &mut [T],
        out: &mut [T],
    ) -> Result<Robust<T, T>, EvalError> {
        let xs = (x[0] * self.inv_scale, x[1] * self.inv_scale);
        robust_weights(self, xs, a, out)
    }

    /// The coordinates at `x` into `out`, and where `x` is: on the boundary (the boundary's
    /// coordinates) or off it (the normalized weights).
    fn evaluate_located(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<Location, EvalError> {
        check_query(x, out, self.vertices.len())?;
        let (offsets, scratch) = self.scratch(workspace);
        let (f, unusual, total) = self.first_at(x, scratch, out);
        // Only a point near an edge's line can be on the boundary.
        let total = if unusual {
            let location = self.locate(x, f.a, offsets, out);
            if location.on_boundary() {
                return Ok(location);
            }
            match self.robust(x, f.a, out)? {
                Robust::Weights(total, _) => total,
                Robust::OnEdge(i, j) => {
                    let ends = (at(offsets, i), at(offsets, j));
                    return Ok(edge_coordinates(out, (i, j), ends));
                }
            }
        } else {
            total
        };
        normalize(out, total).map(|_| Location::Off)
    }

    /// Splits the workspace into the offsets (`[x, y, r]` per vertex) and `4 n` scalars for
    /// the first pass.
    fn scratch<'a>(&self, workspace: &'a mut Workspace<T, 2>) -> (&'a mut [[T; 3]], &'a mut [T]) {
        let n = self.vertices.len();
        let (_, scalars) = workspace.buffers(0, 7 * n);
        let (offsets, rest) = scalars.split_at_mut(3 * n);
        (offsets.as_chunks_mut::<3>().0, rest)
    }
}

impl<T: Real> BarycentricCoordinates<T, 2> for FloaterHormannKos<T> {
    fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// The coordinates at `x`; [`EvalError::Undefined`] at a pole outside the polygon.
    fn evaluate(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        self.evaluate_located(x, workspace, out).map(|_| ())
    }

    /// The coordinates at `x` (as [`evaluate`](Self::evaluate)) and their gradients, accurate
    /// next to the edges and vertices too; fails as `evaluate` does, and with
    /// [`EvalError::OnBoundary`] on an edge (edge `i` runs from vertex `i` to `i + 1`) or at a
    /// vertex (the edge that starts there), where the coordinates are not differentiable.
    fn evaluate_with_gradients(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        self.gradients(x, workspace, out, gradients)
    }

    /// The coordinates at many points, equal bit for bit to [`evaluate`](Self::evaluate) at
    /// each, evaluated four at a time, or eight where the CPU has AVX-512 (`f64`), whose 512-bit
    /// divisions take as long as 256-bit ones: on the README's AMD machine Wachspress coordinates
    /// 7 to 27% faster than four, discrete harmonic 15 to 33%, `alpha` = 1 and 1/2 3 to 17%.
    fn evaluate_rows(
        &self,
        points: &[Point<T, 2>],
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<(), EvalError> {
        if kernel::wide_lanes_pay::<T>() && self.vertices.len() >= tolerance::TRANSPOSE_LONG {
            let long = LongRows(self);
            run_blocks::<T, 2, Self, _, WIDE>(self, &long, points, workspace, out)
        } else if kernel::wide_lanes_pay::<T>() {
            run_blocks::<T, 2, Self, Self, WIDE>(self, self, points, workspace, out)
        } else {
            run_blocks::<T, 2, Self, Self, LANES>(self, self, points, workspace, out)
        }
    }

    /// The coordinates and their gradients at many points, equal bit for bit to
    /// [`evaluate_with_gradients`](Self::evaluate_with_gradients) at each, four at a time (the
    /// values by the value kernel, the gradients in lanes by the one-point path's formulas).
    fn gradient_rows(
        &self,
        points: &[Point<T, 2>],
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
        gradients: &mut [T],
    ) -> Result<(), EvalError> {
        run_gradient_blocks(self, self, points, workspace, out, gradients)
    }

    /// The weights `w_i` above, in the polygon's units. [`EvalError::OnBoundary`] on an edge
    /// (edge `i` runs from vertex `i` to `i + 1`) or at a vertex (the edge that starts there),
    /// [`EvalError::Undefined`] on the line through an edge outside the polygon.
    fn weights(
        &self,
        x: &Point<T, 2>,
        workspace: &mut Workspace<T, 2>,
        out: &mut [T],
    ) -> Result<T, EvalError> {
        check_query(x, out, self.vertices.len())?;
        let (offsets, scratch) = self.scratch(workspace);
        let (f, unusual, _) = self.first_at(x, scratch, out);
        if let Some(error) = self.locate(x, f.a, offsets, out).boundary_error(|v| v) {
            return Err(error);
        }
        // Undo the scaling (c ~ L^alpha, numerator ~ L^2, denominator ~ L^4) and the doubled
        // areas (a factor 2, exact).
        let unit = (T::one() / self.inv_scale).powf(self.alpha - cast::<T>(2.0)) * cast::<T>(2.0);
        if unusual {
            let factor = match self.robust(x, f.a, out)? {
                Robust::Weights(_, factor) => factor,
                Robust::OnEdge(facet, _) => return Err(EvalError::OnBoundary { facet }),
            };
            let mut total = T::zero();
            for o in out.iter_mut() {
                *o = *o / factor[0] / factor[1] * unit;
                total += *o;
            }
            return Ok(total);
        }
        Ok(rescale(out, unit))
    }
}

/// [`FloaterHormannKos::evaluate`] for `L` points at once, through the same sweeps;
/// lanes with an area of unusual size (near an edge's line: possibly on the boundary or at a
/// pole), far away, or not finite, are handed back.
///
/// Four or eight points at a time (see [`FloaterHormannKos::evaluate_rows`]).
impl<T: Real, const L: usize> BlockKernel<T, 2, L> for FloaterHormannKos<T> {
    /// (Eight lanes at a time with AVX-512; see [`kernel::arch`].)
    const AVX512: bool = L == WIDE;

    fn block_scratch_len(&self) -> usize {
        5 * self.vertices.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, 2>; L],
        rows: [&mut [T]; L],
        scratch: &mut [Lanes<T, L>],
    ) -> u32 {
        self.block::<L, false>(x, rows, scratch)
    }
}

/// The kernel of [`FloaterHormannKos`] for long rows (from [`tolerance::TRANSPOSE_LONG`]
/// vertices, eight lanes), compiled apart from the other: its rows are written from tiles
/// transposed in registers, out of line ([`kernel::scale_rows`], [`kernel::OUT_OF_LINE`]).
/// Best of four interleaved rounds, 100 000 points (the points inside), on the README's AMD
/// machine: Wachspress 67.2 -> 61.7 and 301 -> 242 ns per point at n = 128 and 512, discrete
/// harmonic 80.6 -> 71.8 and 324 -> 264. In one kernel with the short rows (a run-time test)
/// the short ones were 12 to 47% slower; inlined, in a kernel of its own, it gained nothing.
pub(crate) struct LongRows<'a, T: Real>(pub &'a FloaterHormannKos<T>);

impl<T: Real, const L: usize> BlockKernel<T, 2, L> for LongRows<'_, T> {
    /// (As [`FloaterHormannKos`]'s.)
    const AVX512: bool = L == WIDE;

    fn block_scratch_len(&self) -> usize {
        5 * self.0.vertices.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, 2>; L],
        rows: [&mut [T]; L],
        scratch: &mut [Lanes<T, L>],
    ) -> u32 {
        self.0.block::<L, true>(x, rows, scratch)
    }
}

impl<T: Real> FloaterHormannKos<T> {
    /// Both block kernels: with `LONG`, [`LongRows`]'.
    #[inline(always)]
    fn block<const L: usize, const LONG: bool>(
        &self,
        x: &[Point<T, 2>; L],
        rows: [&mut [T]; L],
        scratch: &mut [Lanes<T, L>],
    ) -> u32 {
        let n = self.vertices.len();
        let redo = kernel::unusable_lanes(x, &rows, n);
        if redo != 0 || scratch.len() != 5 * n {
            return all_lanes::<L>();
        }
        let (pass, w) = scratch.split_at_mut(4 * n);
        let mut f = FirstPass::split(pass, n);
        let xs = Lanes(std::array::from_fn(|i| x[i][0] * self.inv_scale));
        let ys = Lanes(std::array::from_fn(|i| x[i][1] * self.inv_scale));
        // (The rows' cache lines asked for ahead only where they are long: at n = 32 that cost
        // 4 to 6%, see `tolerance::PREFETCH_FROM`.)
        let (unusual, total) = if n >= tolerance::PREFETCH_FROM {
            self.first_and_weights((xs, ys), &mut f, w, &rows)
        } else {
            self.first_and_weights((xs, ys), &mut f, w, &[])
        };
        let redo = unusual.bits();
        // Normalize, as `normalize` does.
        let usable = !LaneMask::from_bits(redo) & !total.eq(Lanes::zero()) & total.is_finite();
        if LONG {
            kernel::write_rows::<T, L, { kernel::OUT_OF_LINE }>(rows, w, total, usable, normalized)
        } else {
            kernel::write_rows::<T, L, { kernel::LANE_BY_LANE }>(rows, w, total, usable, normalized)
        }
    }
}
