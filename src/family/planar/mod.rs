//! The 2D fast paths of the Yan–Schaefer family: the same mathematics as the generic
//! evaluation, specialised to segments and corners, with one square root per vertex and one
//! division per segment (the formulas are in [`formulas`]).
//!
//! - [`Planar`]: any 2D shape (open polylines, skeletons, graphs), pass by pass over vertices,
//!   segments and corners;
//! - [`Ring`]: a closed polygon whose corners are all active, where every pass is a contiguous
//!   loop (and the block kernel one fused pass over the vertices).
//!
//! Both take beta in {1, 2} and `c` in {1, r, r^2} ([`CornerWeight`]) and hand a point whose
//! weights leave the safe range to the generic evaluation.

mod block;
pub(crate) mod formulas;
mod gradient;
mod ring;

pub(crate) use formulas::CornerWeight;
pub(crate) use ring::{LongRing, Ring};

use self::formulas::{
    corner, offset, segment, CornerData, Offset, SegmentForm, Values, WithCornerWeight,
};
use crate::lanes::Lanes;
use crate::located::{unit_coordinates, Location};
use crate::num::{Mask, Num};
use crate::tolerance;
use crate::{Point, Real};

/// What the 2D fast paths share: the scaling, the corner weight and the two thresholds.
#[derive(Clone, Debug)]
pub(crate) struct PlanarParams<T> {
    /// The power of two that scales the geometry to unit size.
    pub inv_scale: T,
    pub weight: CornerWeight<T>,
    /// `d` below which a point is on a segment.
    pub on_facet: T,
    /// Below this total weight the rescaled generic evaluation takes over (underflow).
    pub tiny: T,
    /// Beyond this scaled coordinate the generic evaluation takes over (overflow).
    pub reach: T,
}

impl<T: Real> PlanarParams<T> {
    pub(crate) fn new(inv_scale: T, weight: CornerWeight<T>, on_facet: T) -> Self {
        Self {
            inv_scale,
            weight,
            on_facet,
            tiny: tolerance::planar_underflow::<T>(),
            reach: tolerance::reach::<T>(),
        }
    }

    /// The point scaled to unit size, if it is within the fast paths' reach
    /// ([`tolerance::reach`]; `None` also for a coordinate that is not finite).
    #[inline(always)]
    fn scaled(&self, x: T, y: T) -> Option<(T, T)> {
        let (xs, ys) = (x * self.inv_scale, y * self.inv_scale);
        (xs.abs() <= self.reach && ys.abs() <= self.reach).then_some((xs, ys))
    }

    /// The points of a block scaled to unit size, and the lanes (a bit mask) beyond the fast
    /// paths' reach, as [`Self::scaled`] decides for one point.
    #[inline(always)]
    pub(crate) fn scaled_lanes<const N: usize, const L: usize>(
        &self,
        x: &[Point<T, N>; L],
    ) -> (Lanes<T, L>, Lanes<T, L>, u32) {
        let xs = Lanes(std::array::from_fn(|i| x[i][0] * self.inv_scale));
        let ys = Lanes(std::array::from_fn(|i| x[i][1] * self.inv_scale));
        let reach = Lanes::splat(self.reach);
        let within = xs.abs().le(reach) & ys.abs().le(reach);
        (xs, ys, (!within).bits())
    }
}

/// A segment `s -> t` and its edge `P_t - P_s` (scaled), length and squared length.
#[derive(Clone, Debug)]
pub(crate) struct Segment<T> {
    pub s: usize,
    pub t: usize,
    pub ex: T,
    pub ey: T,
    pub len: T,
    pub len2: T,
}

impl<T: Real> Segment<T> {
    fn new(px: &[T], py: &[T], s: usize, t: usize) -> Self {
        let (ex, ey) = (px[t] - px[s], py[t] - py[s]);
        let len2 = ex * ex + ey * ey;
        Self {
            s,
            t,
            ex,
            ey,
            len: len2.sqrt(),
            len2,
        }
    }

    /// The coordinates of a point on this segment (or at one of its ends), from `X - P_s` and
    /// `X - P_t`, into `out` (zeroed first); where the point is. `index` is the segment's
    /// index among the facets.
    pub(crate) fn snap(&self, index: usize, s: Offset<T>, t: Offset<T>, out: &mut [T]) -> Location {
        if s.r == T::zero() {
            unit_coordinates(out, self.s);
            return Location::Vertex(self.s);
        }
        if t.r == T::zero() {
            unit_coordinates(out, self.t);
            return Location::Vertex(self.t);
        }
        out.iter_mut().for_each(|o| *o = T::zero());
        out[self.s] = -(t.x * self.ex + t.y * self.ey) / self.len2;
        out[self.t] = (s.x * self.ex + s.y * self.ey) / self.len2;
        Location::Facet(index)
    }
}

/// Per-vertex offsets in three arrays, read as [`Offset`]s.
#[derive(Clone, Copy)]
pub(crate) struct Offsets<'a, V> {
    pub x: &'a [V],
    pub y: &'a [V],
    pub r: &'a [V],
}

impl<V: Copy> Offsets<'_, V> {
    /// The offset of vertex `v`.
    #[inline(always)]
    pub(crate) fn at(&self, v: usize) -> Offset<V> {
        Offset {
            x: self.x[v],
            y: self.y[v],
            r: self.r[v],
        }
    }
}

/// A corner `(a, r, b)` with segments `f1 = (a, r)` and `f2 = (r, b)` (indices into the
/// segments) and its data.
#[derive(Clone, Debug)]
pub(crate) struct Corner<T> {
    a: usize,
    r: usize,
    b: usize,
    f1: usize,
    f2: usize,
    data: CornerData<T>,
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

impl<T: Real> CornerData<T> {
    /// The data of the corner `(a, r, b)` (scaled positions `px`, `py`) whose segments start
    /// at `a` and `r` when `forward` (and run the other way otherwise), times `m_sin`.
    pub(crate) fn new(
        px: &[T],
        py: &[T],
        [a, r, b]: [usize; 3],
        forward: [bool; 2],
        m_sin: T,
    ) -> Self {
        // V^a = area(X, r, b) = D_r x D_b / 2; V^b = area(a, r, X) = D_a x D_r / 2, each
        // A2(segment) / 2 up to the segment's direction.
        let half = T::one() / (T::one() + T::one());
        let orient = |forward: bool| if forward { half } else { -half };
        let (ax, ay) = (px[a], py[a]);
        let (bx, by) = (px[b], py[b]);
        let (rx, ry) = (px[r], py[r]);
        let area = half * ((rx - ax) * (by - ay) - (ry - ay) * (bx - ax));
        Self {
            coef_a: m_sin * orient(forward[1]),
            coef_b: m_sin * orient(forward[0]),
            gx: m_sin * half * (bx - ax),
            gy: m_sin * half * (by - ay),
            vw: m_sin * area,
        }
    }
}

impl<T: Real> Planar<T> {
    /// `X - P_v` and `|X - P_v|` of every vertex into `[dx, dy, r]`, for the scaled point.
    #[inline(always)]
    fn offsets<V: Num<Scalar = T>>(&self, xs: V, ys: V, [dx, dy, r]: [&mut [V]; 3]) {
        for (i, (px, py)) in self.px.iter().zip(&self.py).enumerate() {
            let o = offset(xs, ys, *px, *py);
            (dx[i], dy[i], r[i]) = (o.x, o.y, o.r);
        }
    }

    /// `1 / d` and `A2` of every segment into `inv_d` and `area2`; where the point is on a
    /// segment.
    #[inline(always)]
    fn segments<V: Num<Scalar = T>, F: SegmentForm<T, V>>(
        &self,
        at: Offsets<'_, V>,
        inv_d: &mut [V],
        area2: &mut [V],
    ) -> V::Mask {
        let mut on = V::Mask::splat(false);
        for (k, sg) in self.segments.iter().enumerate() {
            let tau = self.params.on_facet;
            let (on_k, inv, a2) = F::parts(at.at(sg.s), at.at(sg.t), sg.ex, sg.ey, sg.len, tau);
            on = on | on_k;
            (inv_d[k], area2[k]) = (inv, a2);
        }
        on
    }
}

/// The weight of each corner in [`Planar::sweep_corners`]: from the segments (the value
/// path) or given (the gradient path's centred duals).
pub(crate) trait CornerWeights<T, V> {
    /// The weight of corner `k`.
    fn weight(&self, k: usize, c: &Corner<T>) -> V;
}

/// `omega = (1 / (d1 d2))^beta r^alpha` from the segments' `1 / d` and the distances.
struct FromSegments<'a, T, V> {
    weight: CornerWeight<T>,
    inv_d: &'a [V],
    r: &'a [V],
}

impl<T: Real, V: Num<Scalar = T>> CornerWeights<T, V> for FromSegments<'_, T, V> {
    #[inline(always)]
    fn weight(&self, _: usize, c: &Corner<T>) -> V {
        self.weight
            .apply(self.inv_d[c.f1], self.inv_d[c.f2], self.r[c.r])
    }
}

impl<T, V: Copy> CornerWeights<T, V> for &[V] {
    #[inline(always)]
    fn weight(&self, k: usize, _: &Corner<T>) -> V {
        self[k]
    }
}

impl<T: Real> Planar<T> {
    /// Every corner's terms into `acc` (zeroed first), with the weights `weights`; returns `W`.
    #[inline(always)]
    pub(crate) fn sweep_corners<V: Num<Scalar = T>>(
        &self,
        at: Offsets<'_, V>,
        area2: &[V],
        acc: &mut [V],
        weights: impl CornerWeights<T, V>,
    ) -> V {
        acc.iter_mut().for_each(|a| *a = V::zero());
        let mut total = V::zero();
        for (k, c) in self.corners.iter().enumerate() {
            let w = weights.weight(k, c);
            let terms = corner(&c.data, w, area2[c.f1], area2[c.f2], at.at(c.a));
            acc[c.a] = acc[c.a] + terms.to_a;
            acc[c.b] = acc[c.b] + terms.to_b;
            acc[c.r] = acc[c.r] + terms.to_r;
            total = total + terms.to_w;
        }
        total
    }
}

/// The sweep over the corners of [`Planar`] (one point or a block) with its weight known at
/// compile time: each corner's terms into `acc` (zeroed first); returns `W`.
struct Corners<'a, T, V> {
    planar: &'a Planar<T>,
    at: Offsets<'a, V>,
    inv_d: &'a [V],
    area2: &'a [V],
    acc: &'a mut [V],
}

impl<T: Real, V: Num<Scalar = T>> WithCornerWeight<T> for Corners<'_, T, V> {
    type Output = V;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> V {
        let weights = FromSegments {
            weight,
            inv_d: self.inv_d,
            r: self.at.r,
        };
        self.planar
            .sweep_corners(self.at, self.area2, self.acc, weights)
    }
}

/// The 2D fast path for any shape.
#[derive(Clone, Debug)]
pub(crate) struct Planar<T> {
    params: PlanarParams<T>,
    px: Vec<T>,
    py: Vec<T>,
    segments: Vec<Segment<T>>,
    corners: Vec<Corner<T>>,
}

impl<T: Real> Planar<T> {
    /// `segments`: the active facets `[s, t]`; `corners`: the active pairs. Vertex positions are
    /// scaled by `params.inv_scale` (a power of two).
    pub(crate) fn new<const N: usize>(
        vertices: &[Point<T, N>],
        params: PlanarParams<T>,
        segments: &[[usize; 2]],
        corners: &[CornerInput<T>],
    ) -> Self {
        let px: Vec<T> = vertices.iter().map(|p| p[0] * params.inv_scale).collect();
        let py: Vec<T> = vertices.iter().map(|p| p[1] * params.inv_scale).collect();
        let segments: Vec<Segment<T>> = segments
            .iter()
            .map(|&[s, t]| Segment::new(&px, &py, s, t))
            .collect();
        let corners = corners
            .iter()
            .map(|c| {
                let [f1, f2] = c.segments;
                let forward = [segments[f1].s == c.a, segments[f2].s == c.r];
                Corner {
                    a: c.a,
                    r: c.r,
                    b: c.b,
                    f1,
                    f2,
                    data: CornerData::new(&px, &py, [c.a, c.r, c.b], forward, c.m_sin),
                }
            })
            .collect();
        Self {
            params,
            px,
            py,
            segments,
            corners,
        }
    }

    /// Scratch needed: `dx, dy, r` per vertex and `1/d, A2` per segment.
    pub(crate) fn scratch_len(&self) -> usize {
        3 * self.px.len() + 2 * self.segments.len()
    }

    /// The coordinates at `(x, y)` into `out`, and where the point is; `None` if the point
    /// needs the generic, rescaled evaluation (extreme range).
    pub(crate) fn evaluate(
        &self,
        x: T,
        y: T,
        scratch: &mut [T],
        out: &mut [T],
    ) -> Option<Location> {
        let n = self.px.len();
        let (xs, ys) = self.params.scaled(x, y)?;
        let (dx, rest) = scratch.split_at_mut(n);
        let (dy, rest) = rest.split_at_mut(n);
        let (r, rest) = rest.split_at_mut(n);
        let (inv_d, area2) = rest.split_at_mut(self.segments.len());
        self.offsets(xs, ys, [&mut *dx, &mut *dy, &mut *r]);
        let at = Offsets { x: dx, y: dy, r };
        if self.segments::<_, Values>(at, inv_d, area2) {
            // On a segment (or at a vertex): its barycentric coordinates.
            let tau = self.params.on_facet;
            let (k, sg) =
                self.segments.iter().enumerate().find(|(_, sg)| {
                    segment(at.at(sg.s), at.at(sg.t), sg.ex, sg.ey, sg.len).on(tau)
                })?;
            return Some(sg.snap(k, at.at(sg.s), at.at(sg.t), out));
        }
        let total = self.params.weight.dispatch(Corners {
            planar: self,
            at,
            inv_d,
            area2,
            acc: &mut *out,
        });
        if !total.is_finite() || total <= self.params.tiny {
            return None;
        }
        let inv = T::one() / total;
        let mut ok = true;
        for o in out.iter_mut() {
            *o *= inv;
            ok &= o.is_finite();
        }
        ok.then_some(Location::Off)
    }
}
