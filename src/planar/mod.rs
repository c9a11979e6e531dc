//! The 2D fast path of the Yan–Schaefer family: the same formulas as the generic evaluation,
//! specialised to segments and corners, with one square root per vertex and one division per
//! segment.
//!
//! In 2D a ridge is a vertex and a facet a segment `(s, t)`. With `D_v = X - P_v`,
//! `r_v = |D_v|`, `e = P_t - P_s` and `A2 = D_s x D_t` (computed as `-(D_s x e)`, exact far away):
//!
//! ```text
//! d = |D_s| + |D_t| - |e| = 2 (r_s r_t + D_s.D_t) / (r_s + r_t + |e|)
//! r_s r_t + D_s.D_t = A2^2 / (r_s r_t - D_s.D_t)      (used when D_s.D_t < 0)
//! ```
//!
//! so `1 / d` costs one division and never cancels. A corner `(a, r, b)` then needs one cross
//! product for `V^r` and reuses the segments' `A2` for `V^a` and `V^b`.

use crate::{Point, Real};

mod block;
use block::BlockVertex;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PlanarWeight {
    Unit,
    Distance,
    DistanceSquared,
}

#[derive(Clone, Debug)]
struct Segment<T> {
    s: usize,
    t: usize,
    ex: T,
    ey: T,
    len: T,
    len2: T,
}

#[derive(Clone, Debug)]
struct Corner<T> {
    a: usize,
    r: usize,
    b: usize,
    f1: usize,
    f2: usize,
    /// `V^a = coef_a A2[f2]`, `V^b = coef_b A2[f1]` (times `m sin(phi)`).
    coef_a: T,
    coef_b: T,
    /// `m sin(phi) (P_b - P_a) / 2`: `V^r = D_a x g`.
    gx: T,
    gy: T,
    /// `m sin(phi) Vol(S)`.
    volume_weight: T,
}

/// One corner's data for [`Planar::new`]: vertex indices `(a, r, b)`, indices of its two
/// segments, and `m sin(phi)`.
pub(crate) struct CornerInput<T> {
    pub a: usize,
    pub r: usize,
    pub b: usize,
    pub segments: [usize; 2],
    pub m_sin: T,
}

#[derive(Clone, Debug)]
pub(crate) struct Planar<T> {
    inv_scale: T,
    px: Vec<T>,
    py: Vec<T>,
    segments: Vec<Segment<T>>,
    corners: Vec<Corner<T>>,
    weight: PlanarWeight,
    squared: bool,
    on_facet: T,
    /// Below this total weight the rescaled generic evaluation takes over (underflow).
    tiny: T,
}

/// What the fast path concluded.
pub(crate) enum PlanarResult {
    /// `out` holds the coordinates.
    Done,
    /// The point needs the generic, rescaled evaluation (extreme range).
    Fallback,
}

impl<T: Real> Planar<T> {
    /// `segments`: the active facets `[s, t]`; `corners`: the active pairs. Vertex positions are
    /// scaled by `inv_scale` (a power of two).
    pub(crate) fn new<const N: usize>(
        vertices: &[Point<T, N>],
        inv_scale: T,
        segments: &[[usize; 2]],
        corners: &[CornerInput<T>],
        weight: PlanarWeight,
        squared: bool,
        on_facet: T,
    ) -> Self {
        let px: Vec<T> = vertices.iter().map(|p| p[0] * inv_scale).collect();
        let py: Vec<T> = vertices.iter().map(|p| p[1] * inv_scale).collect();
        let segs: Vec<Segment<T>> = segments
            .iter()
            .map(|&[s, t]| {
                let (ex, ey) = (px[t] - px[s], py[t] - py[s]);
                let len2 = ex * ex + ey * ey;
                Segment {
                    s,
                    t,
                    ex,
                    ey,
                    len: len2.sqrt(),
                    len2,
                }
            })
            .collect();
        let half = T::one() / (T::one() + T::one());
        let corners = corners
            .iter()
            .map(|c| {
                // V^a = area(X, r, b) = D_r x D_b / 2; V^b = area(a, r, X) = D_a x D_r / 2.
                let orient = |f: usize, from: usize| {
                    if segs[f].s == from {
                        half
                    } else {
                        -half
                    }
                };
                let (ax, ay) = (px[c.a], py[c.a]);
                let (bx, by) = (px[c.b], py[c.b]);
                let (rx, ry) = (px[c.r], py[c.r]);
                let area = half * ((rx - ax) * (by - ay) - (ry - ay) * (bx - ax));
                Corner {
                    a: c.a,
                    r: c.r,
                    b: c.b,
                    f1: c.segments[0],
                    f2: c.segments[1],
                    coef_a: c.m_sin * orient(c.segments[1], c.r),
                    coef_b: c.m_sin * orient(c.segments[0], c.a),
                    gx: c.m_sin * half * (bx - ax),
                    gy: c.m_sin * half * (by - ay),
                    volume_weight: c.m_sin * area,
                }
            })
            .collect();
        Self {
            inv_scale,
            px,
            py,
            segments: segs,
            corners,
            weight,
            squared,
            on_facet,
            tiny: T::max_value().map_or(T::zero(), |m| (T::one() / m).sqrt()),
        }
    }

    /// The weight function and whether beta = 2.
    pub(crate) fn kind(&self) -> (PlanarWeight, bool) {
        (self.weight, self.squared)
    }

    /// Scratch needed: `dx, dy, r` per vertex and `1/d, A2` per segment.
    pub(crate) fn scratch_len(&self) -> usize {
        3 * self.px.len() + 2 * self.segments.len()
    }

    /// The coordinates at `(x, y)` into `out` (zeroed here).
    pub(crate) fn evaluate(&self, x: T, y: T, scratch: &mut [T], out: &mut [T]) -> PlanarResult {
        let n = self.px.len();
        let xs = x * self.inv_scale;
        let ys = y * self.inv_scale;
        if !xs.is_finite() || !ys.is_finite() {
            return PlanarResult::Fallback;
        }
        let (dx, rest) = scratch.split_at_mut(n);
        let (dy, rest) = rest.split_at_mut(n);
        let (r, rest) = rest.split_at_mut(n);
        let (inv_d, area2) = rest.split_at_mut(self.segments.len());
        for i in 0..n {
            let (u, v) = (xs - self.px[i], ys - self.py[i]);
            dx[i] = u;
            dy[i] = v;
            r[i] = (u * u + v * v).sqrt();
        }
        let two = T::one() + T::one();
        let mut snap = None;
        for (k, sg) in self.segments.iter().enumerate() {
            let (dsx, dsy, rs) = (dx[sg.s], dy[sg.s], r[sg.s]);
            let (dtx, dty, rt) = (dx[sg.t], dy[sg.t], r[sg.t]);
            let a2 = dsy * sg.ex - dsx * sg.ey;
            let dot = dsx * dtx + dsy * dty;
            let p = rs * rt + dot.abs();
            let sum = rs + rt + sg.len;
            let (num, den) = if dot >= T::zero() {
                (sum, two * p)
            } else {
                (sum * p, two * a2 * a2)
            };
            let on = den <= self.on_facet * num;
            let w = if on { T::zero() } else { num / den };
            inv_d[k] = w;
            area2[k] = a2;
            if on && snap.is_none() {
                snap = Some(k);
            }
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        if let Some(k) = snap {
            // On a segment (or at a vertex): its barycentric coordinates.
            let sg = &self.segments[k];
            let (dsx, dsy) = (dx[sg.s], dy[sg.s]);
            let (dtx, dty) = (dx[sg.t], dy[sg.t]);
            if r[sg.s] == T::zero() {
                out[sg.s] = T::one();
            } else if r[sg.t] == T::zero() {
                out[sg.t] = T::one();
            } else {
                out[sg.s] = -(dtx * sg.ex + dty * sg.ey) / sg.len2;
                out[sg.t] = (dsx * sg.ex + dsy * sg.ey) / sg.len2;
            }
            return PlanarResult::Done;
        }
        let mut total = T::zero();
        for c in &self.corners {
            let mut w = inv_d[c.f1] * inv_d[c.f2];
            if self.squared {
                w *= w;
            }
            match self.weight {
                PlanarWeight::Unit => {}
                PlanarWeight::Distance => w *= r[c.r],
                PlanarWeight::DistanceSquared => w *= r[c.r] * r[c.r],
            }
            out[c.a] += w * c.coef_a * area2[c.f2];
            out[c.b] += w * c.coef_b * area2[c.f1];
            out[c.r] += w * (dx[c.a] * c.gy - dy[c.a] * c.gx);
            total += w * c.volume_weight;
        }
        if !total.is_finite() || total <= self.tiny {
            return PlanarResult::Fallback;
        }
        let inv = T::one() / total;
        let mut ok = true;
        for o in out.iter_mut() {
            *o *= inv;
            ok &= o.is_finite();
        }
        if ok {
            PlanarResult::Done
        } else {
            PlanarResult::Fallback
        }
    }
}

/// A closed polygon whose corners are all active (`polygon` constructor, no flat corner):
/// segment `k = (k, k+1)` and corner `k = (k-1, k, k+1)`, so every pass is a contiguous loop
/// over shifted arrays that the compiler vectorizes.
#[derive(Clone, Debug)]
pub(crate) struct Ring<T> {
    inv_scale: T,
    px: Vec<T>,
    py: Vec<T>,
    /// Segment `k`: `P_{k+1} - P_k`, its length and squared length.
    ex: Vec<T>,
    ey: Vec<T>,
    len: Vec<T>,
    len2: Vec<T>,
    /// Corner `k`: `m sin(phi) / 2`, `m sin(phi) (P_{k+1} - P_{k-1}) / 2`, `m sin(phi) Vol(S)`.
    half_ms: Vec<T>,
    gx: Vec<T>,
    gy: Vec<T>,
    volume_weight: Vec<T>,
    /// The same data vertex by vertex, for the block kernel.
    block_vertices: Vec<BlockVertex<T>>,
    weight: PlanarWeight,
    squared: bool,
    on_facet: T,
    tiny: T,
}

impl<T: Real> Ring<T> {
    /// `m_sin[k]` for corner `k`, or `None` if the shape is not such a ring.
    pub(crate) fn new<const N: usize>(
        vertices: &[Point<T, N>],
        inv_scale: T,
        m_sin: &[T],
        weight: PlanarWeight,
        squared: bool,
        on_facet: T,
    ) -> Self {
        let n = vertices.len();
        let px: Vec<T> = vertices.iter().map(|p| p[0] * inv_scale).collect();
        let py: Vec<T> = vertices.iter().map(|p| p[1] * inv_scale).collect();
        let half = T::one() / (T::one() + T::one());
        let next = |k: usize| (k + 1) % n;
        let prev = |k: usize| (k + n - 1) % n;
        let ex: Vec<T> = (0..n).map(|k| px[next(k)] - px[k]).collect();
        let ey: Vec<T> = (0..n).map(|k| py[next(k)] - py[k]).collect();
        let len2: Vec<T> = (0..n).map(|k| ex[k] * ex[k] + ey[k] * ey[k]).collect();
        let len: Vec<T> = len2.iter().map(|l| l.sqrt()).collect();
        let half_ms: Vec<T> = m_sin.iter().map(|m| *m * half).collect();
        let gx: Vec<T> = (0..n)
            .map(|k| half_ms[k] * (px[next(k)] - px[prev(k)]))
            .collect();
        let gy: Vec<T> = (0..n)
            .map(|k| half_ms[k] * (py[next(k)] - py[prev(k)]))
            .collect();
        let volume_weight = (0..n)
            .map(|k| {
                let (a, b) = (prev(k), next(k));
                let area = (px[k] - px[a]) * (py[b] - py[a]) - (py[k] - py[a]) * (px[b] - px[a]);
                half_ms[k] * area
            })
            .collect::<Vec<T>>();
        let block_vertices = (0..n)
            .map(|k| BlockVertex {
                px: px[k],
                py: py[k],
                ex: ex[k],
                ey: ey[k],
                len: len[k],
                hm: half_ms[k],
                gx: gx[k],
                gy: gy[k],
                vw: volume_weight[k],
            })
            .collect();
        Self {
            inv_scale,
            px,
            py,
            ex,
            ey,
            len,
            len2,
            half_ms,
            gx,
            gy,
            volume_weight,
            block_vertices,
            weight,
            squared,
            on_facet,
            tiny: T::max_value().map_or(T::zero(), |m| (T::one() / m).sqrt()),
        }
    }

    pub(crate) fn scratch_len(&self) -> usize {
        let n = self.px.len();
        3 * (n + 2) + 2 * (n + 1) + 4 * n
    }

    pub(crate) fn evaluate(&self, x: T, y: T, scratch: &mut [T], out: &mut [T]) -> PlanarResult {
        let n = self.px.len();
        let xs = x * self.inv_scale;
        let ys = y * self.inv_scale;
        if !xs.is_finite() || !ys.is_finite() || out.len() != n {
            return PlanarResult::Fallback;
        }
        // Vertex arrays shifted by one: index i holds vertex (i - 1) mod n.
        let (dx, rest) = scratch.split_at_mut(n + 2);
        let (dy, rest) = rest.split_at_mut(n + 2);
        let (r, rest) = rest.split_at_mut(n + 2);
        // Segment arrays shifted by one: index k + 1 holds segment k.
        let (inv_d, rest) = rest.split_at_mut(n + 1);
        let (area2, rest) = rest.split_at_mut(n + 1);
        let (to_prev, rest) = rest.split_at_mut(n);
        let (to_next, rest) = rest.split_at_mut(n);
        let (to_self, rest) = rest.split_at_mut(n);
        let weights = &mut rest[..n];
        for ((((d_x, d_y), rr), px), py) in dx[1..=n]
            .iter_mut()
            .zip(dy[1..=n].iter_mut())
            .zip(r[1..=n].iter_mut())
            .zip(&self.px)
            .zip(&self.py)
        {
            let (u, v) = (xs - *px, ys - *py);
            *d_x = u;
            *d_y = v;
            *rr = (u * u + v * v).sqrt();
        }
        for a in [&mut *dx, &mut *dy, &mut *r] {
            a[0] = a[n];
            a[n + 1] = a[1];
        }
        let two = T::one() + T::one();
        let tau = self.on_facet;
        // Exact-length views, so the loops below carry no bounds checks and vectorize.
        let (ex, ey, len, len2) = (
            &self.ex[..n],
            &self.ey[..n],
            &self.len[..n],
            &self.len2[..n],
        );
        let (s_x, t_x) = (&dx[1..=n], &dx[2..n + 2]);
        let (s_y, t_y) = (&dy[1..=n], &dy[2..n + 2]);
        let (s_r, t_r) = (&r[1..=n], &r[2..n + 2]);
        let v = SegmentViews {
            s_x,
            s_y,
            s_r,
            t_x,
            t_y,
            t_r,
            ex,
            ey,
            len,
            two,
        };
        let segment = |k: usize| v.terms(k);
        let mut on_any = false;
        {
            let (inv_d1, area1) = (&mut inv_d[1..=n], &mut area2[1..=n]);
            for k in 0..n {
                let (num, den, a2) = segment(k);
                on_any |= den <= tau * num;
                inv_d1[k] = num / den;
                area1[k] = a2;
            }
        }
        inv_d[0] = inv_d[n];
        area2[0] = area2[n];
        if on_any {
            let k = (0..n)
                .find(|&k| {
                    let (num, den, _) = segment(k);
                    den <= tau * num
                })
                .unwrap_or(0);
            out.iter_mut().for_each(|o| *o = T::zero());
            let t = (k + 1) % n;
            if s_r[k] == T::zero() {
                out[k] = T::one();
            } else if t_r[k] == T::zero() {
                out[t] = T::one();
            } else {
                out[k] = -(t_x[k] * ex[k] + t_y[k] * ey[k]) / len2[k];
                out[t] = (s_x[k] * ex[k] + s_y[k] * ey[k]) / len2[k];
            }
            return PlanarResult::Done;
        }
        // Corner k: a = k - 1, r = k, b = k + 1; segments k - 1 and k.
        let (d_prev, d_next) = (&inv_d[..n], &inv_d[1..=n]);
        let (a_prev, a_next) = (&area2[..n], &area2[1..=n]);
        let (ax, ay, rk) = (&dx[..n], &dy[..n], &r[1..=n]);
        let (hm, gx, gy, vw) = (
            &self.half_ms[..n],
            &self.gx[..n],
            &self.gy[..n],
            &self.volume_weight[..n],
        );
        // The corner weights omega_k, in simple loops that vectorize.
        let w = &mut weights[..n];
        for k in 0..n {
            w[k] = d_prev[k] * d_next[k];
        }
        if self.squared {
            w.iter_mut().for_each(|x| *x *= *x);
        }
        match self.weight {
            PlanarWeight::Unit => {}
            PlanarWeight::Distance => w.iter_mut().zip(rk).for_each(|(x, r)| *x *= *r),
            PlanarWeight::DistanceSquared => w.iter_mut().zip(rk).for_each(|(x, r)| *x *= *r * *r),
        }
        for k in 0..n {
            let wh = w[k] * hm[k];
            to_prev[k] = wh * a_next[k];
            to_next[k] = wh * a_prev[k];
            to_self[k] = w[k] * (ax[k] * gy[k] - ay[k] * gx[k]);
        }
        // W = sum omega_k m sin Vol: four partial sums (all terms are >= 0), so it vectorizes.
        let mut part = [T::zero(); 4];
        let (wc, vc) = (w.chunks_exact(4), vw.chunks_exact(4));
        let (wr, vr) = (wc.remainder(), vc.remainder());
        for (a, b) in wc.zip(vc) {
            for i in 0..4 {
                part[i] += a[i] * b[i];
            }
        }
        let mut total = (part[0] + part[1]) + (part[2] + part[3]);
        for (a, b) in wr.iter().zip(vr) {
            total += *a * *b;
        }
        if !total.is_finite() || total <= self.tiny {
            return PlanarResult::Fallback;
        }
        let inv = T::one() / total;
        // out[v] = to_prev[v + 1] + to_next[v - 1] + to_self[v], cyclically.
        out[0] = (to_prev[1] + to_next[n - 1] + to_self[0]) * inv;
        out[n - 1] = (to_prev[0] + to_next[n - 2] + to_self[n - 1]) * inv;
        let m = n - 2;
        let (o, p, q, t) = (
            &mut out[1..=m],
            &to_prev[2..m + 2],
            &to_next[..m],
            &to_self[1..=m],
        );
        for v in 0..m {
            o[v] = (p[v] + q[v] + t[v]) * inv;
        }
        let ok = out.iter().fold(true, |ok, o| ok & o.is_finite());
        if ok {
            PlanarResult::Done
        } else {
            PlanarResult::Fallback
        }
    }
}

/// Exact-length views of the shifted arrays for the ring's segment pass.
struct SegmentViews<'a, T> {
    s_x: &'a [T],
    s_y: &'a [T],
    s_r: &'a [T],
    t_x: &'a [T],
    t_y: &'a [T],
    t_r: &'a [T],
    ex: &'a [T],
    ey: &'a [T],
    len: &'a [T],
    two: T,
}

impl<T: Real> SegmentViews<'_, T> {
    /// Segment k: (numerator and denominator of 1 / d, A2), branch-free.
    #[inline(always)]
    fn terms(&self, k: usize) -> (T, T, T) {
        let a2 = self.s_y[k] * self.ex[k] - self.s_x[k] * self.ey[k];
        let dot = self.s_x[k] * self.t_x[k] + self.s_y[k] * self.t_y[k];
        let p = self.s_r[k] * self.t_r[k] + dot.abs();
        let sum = self.s_r[k] + self.t_r[k] + self.len[k];
        let positive = dot >= T::zero();
        let num = if positive { sum } else { sum * p };
        let den = if positive {
            self.two * p
        } else {
            self.two * a2 * a2
        };
        (num, den, a2)
    }
}
