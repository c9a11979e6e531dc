//! The closed-polygon fast path: segment `k = (k, k+1)` and corner `k = (k-1, k, k+1)`, every
//! corner active. The one-point evaluation (here) runs contiguous passes over shifted arrays
//! (which the compiler vectorizes over the vertices); the block kernel ([`block`]) runs one
//! fused pass over the vertices for four points side by side. Both evaluate the formulas of
//! [`formulas`](super::formulas) and add `W` with [`sum_in_fours`], so they agree bit for bit.

mod block;
pub(crate) use block::LongRing;
mod gradient;

use super::formulas::{
    corner, offset, segment, CornerData, CornerWeight, Offset, SegmentForm, SegmentTerms, Values,
    WithCornerWeight,
};
use super::{Offsets, PlanarParams, Segment};
use crate::kernel;
use crate::located::Location;
use crate::num::{Mask, Num};
use crate::tolerance::RING_BLOCK_F32_VERTICES;
use crate::{Point, Real};

/// A closed polygon whose corners are all active (the `polygon` constructor, no flat corner).
#[derive(Clone, Debug)]
pub(crate) struct Ring<T> {
    params: PlanarParams<T>,
    n: usize,
    /// The per-vertex quantities ([`Field`]), one array each, in one allocation: array `f`
    /// holds vertex `k`'s value at `f * stride + k`.
    data: Vec<T>,
    stride: usize,
}

/// The per-vertex quantities of a ring: vertex `k`, its segment `k = (k, k+1)` and its corner
/// `k = (k-1, k, k+1)`.
#[derive(Clone, Copy)]
enum Field {
    /// `P_k`.
    Px,
    Py,
    /// Segment `k`: `P_{k+1} - P_k`, its length and squared length.
    Ex,
    Ey,
    Len,
    Len2,
    /// Corner `k`: `m sin(phi) / 2` (both apex coefficients), `m sin(phi) (P_{k+1} - P_{k-1})
    /// / 2`, `m sin(phi) Vol(S)`.
    HalfMs,
    Gx,
    Gy,
    VolumeWeight,
}

/// How many [`Field`]s there are.
const FIELDS: usize = 10;

/// The distance between consecutive arrays of `n` values of `size` bytes: at least `n`, and such
/// that no two of the arrays start at the same offset modulo 4 KiB (within a cache line), which
/// would put the values of one vertex into one set of the L1 cache (its sets repeat every 4 KiB)
/// and evict each other in the passes that read them all.
fn padded_stride(n: usize, size: usize) -> usize {
    const LINE: usize = 64;
    const SETS: usize = 4096;
    let per_line = (LINE / size.max(1)).max(1);
    let mut stride = n.div_ceil(per_line) * per_line;
    let clashes = |stride: usize| {
        (1..FIELDS).any(|d| {
            let offset = (d * stride * size) % SETS;
            !(LINE..=SETS - LINE).contains(&offset)
        })
    };
    if FIELDS * stride * size > SETS {
        while clashes(stride) {
            stride += per_line;
        }
    }
    stride
}

/// `sum terms[k]` in the order both ring paths use: four partial sums over the first
/// `n - n % 4` terms (term `k` into sum `k % 4`), combined pairwise, then the rest one by one.
/// (So the one-point sum vectorizes, and every lane of a block adds in the same order.)
#[inline(always)]
pub(crate) fn sum_in_fours<V: Num>(terms: &[V]) -> V {
    let mut part = [V::zero(); 4];
    let chunks = terms.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for i in 0..4 {
            part[i] = part[i] + c[i];
        }
    }
    let mut total = (part[0] + part[1]) + (part[2] + part[3]);
    for t in rest {
        total = total + *t;
    }
    total
}

impl<T: Real> Ring<T> {
    /// The ring through `vertices` with `m_sin[k]` for corner `k` (`n >= 3`).
    pub(crate) fn new<const N: usize>(
        vertices: &[Point<T, N>],
        params: PlanarParams<T>,
        m_sin: &[T],
    ) -> Self {
        let n = vertices.len();
        let px: Vec<T> = vertices.iter().map(|p| p[0] * params.inv_scale).collect();
        let py: Vec<T> = vertices.iter().map(|p| p[1] * params.inv_scale).collect();
        let next = |k: usize| (k + 1) % n;
        let prev = |k: usize| (k + n - 1) % n;
        let segments: Vec<Segment<T>> =
            (0..n).map(|k| Segment::new(&px, &py, k, next(k))).collect();
        let corners: Vec<CornerData<T>> = (0..n)
            .map(|k| CornerData::new(&px, &py, [prev(k), k, next(k)], [true, true], m_sin[k]))
            .collect();
        let stride = padded_stride(n, std::mem::size_of::<T>());
        let mut data = vec![T::zero(); FIELDS * stride];
        for k in 0..n {
            let (sg, c) = (&segments[k], &corners[k]);
            let values = [
                px[k], py[k], sg.ex, sg.ey, sg.len, sg.len2, c.coef_a, c.gx, c.gy, c.vw,
            ];
            for (f, value) in values.into_iter().enumerate() {
                data[f * stride + k] = value;
            }
        }
        Self {
            params,
            n,
            data,
            stride,
        }
    }

    /// One quantity for every vertex (exactly `n` values).
    #[inline(always)]
    fn field(&self, f: Field) -> &[T] {
        let start = f as usize * self.stride;
        &self.data[start..start + self.n]
    }

    /// The per-vertex arrays as the formulas read them, each exactly `n` long (so loops over
    /// them need no bounds checks).
    #[inline(always)]
    fn view(&self) -> View<'_, T> {
        View {
            px: self.field(Field::Px),
            py: self.field(Field::Py),
            ex: self.field(Field::Ex),
            ey: self.field(Field::Ey),
            len: self.field(Field::Len),
            half_ms: self.field(Field::HalfMs),
            gx: self.field(Field::Gx),
            gy: self.field(Field::Gy),
            volume_weight: self.field(Field::VolumeWeight),
        }
    }

    /// Segment `k` (for the coordinates of a point on it).
    fn segment(&self, k: usize) -> Segment<T> {
        Segment {
            s: k,
            t: (k + 1) % self.n,
            ex: self.field(Field::Ex)[k],
            ey: self.field(Field::Ey)[k],
            len: self.field(Field::Len)[k],
            len2: self.field(Field::Len2)[k],
        }
    }

    pub(crate) fn scratch_len(&self) -> usize {
        let n = self.n;
        3 * (n + 2) + 2 * (n + 1) + 4 * n
    }

    /// Whether the block kernel beats the one-point path, which vectorizes over the vertices
    /// (measured on an AVX2 machine): in `f64` when AVX2 is there (four lanes in one register;
    /// with two-lane SIMD the one-point path is faster), in `f32` (whose four lanes fill only
    /// half an AVX2 register) below [`RING_BLOCK_F32_VERTICES`] vertices.
    pub(crate) fn block_pays(&self) -> bool {
        if std::mem::size_of::<T>() >= 8 {
            kernel::wide_simd()
        } else {
            self.n < RING_BLOCK_F32_VERTICES
        }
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
        let (xs, ys) = self.params.scaled(x, y)?;
        if out.len() != self.n {
            return None;
        }
        self.params.weight.dispatch(OnePoint {
            ring: self,
            xs,
            ys,
            scratch,
            out,
        })
    }
}

/// [`Ring`]'s arrays, each exactly `n` long.
#[derive(Clone, Copy)]
struct View<'a, T> {
    px: &'a [T],
    py: &'a [T],
    ex: &'a [T],
    ey: &'a [T],
    len: &'a [T],
    half_ms: &'a [T],
    gx: &'a [T],
    gy: &'a [T],
    volume_weight: &'a [T],
}

impl<T: Real> View<'_, T> {
    /// Corner `k`'s data.
    #[inline(always)]
    fn corner(&self, k: usize) -> CornerData<T> {
        CornerData {
            coef_a: self.half_ms[k],
            coef_b: self.half_ms[k],
            gx: self.gx[k],
            gy: self.gy[k],
            vw: self.volume_weight[k],
        }
    }

    /// The number of vertices.
    #[inline(always)]
    fn len(&self) -> usize {
        self.px.len()
    }

    /// `X - P_k` and its length for the scaled point `(xs, ys)`.
    #[inline(always)]
    fn offset<V: Num<Scalar = T>>(&self, xs: V, ys: V, k: usize) -> Offset<V> {
        offset(xs, ys, self.px[k], self.py[k])
    }

    /// Segment `k` from `s = X - P_k` to `t = X - P_{k+1}`.
    #[inline(always)]
    fn segment<V: Num<Scalar = T>>(&self, k: usize, s: Offset<V>, t: Offset<V>) -> SegmentTerms<V> {
        segment(s, t, self.ex[k], self.ey[k], self.len[k])
    }
}

/// [`Ring::evaluate`] with its corner weight known at compile time.
struct OnePoint<'a, T> {
    ring: &'a Ring<T>,
    xs: T,
    ys: T,
    scratch: &'a mut [T],
    out: &'a mut [T],
}

impl<T: Real> WithCornerWeight<T> for OnePoint<'_, T> {
    type Output = Option<Location>;

    #[inline(always)]
    fn run(self, weight: CornerWeight<T>) -> Option<Location> {
        let OnePoint {
            ring,
            xs,
            ys,
            scratch,
            out,
        } = self;
        let v = ring.view();
        let n = v.len();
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
        v.offsets(xs, ys, [&mut *dx, &mut *dy, &mut *r]);
        // Exact-length views, so the loops below carry no bounds checks and vectorize:
        // segment k runs from s[k] (vertex k) to t[k] (vertex k + 1).
        let s = Offsets {
            x: &dx[1..=n],
            y: &dy[1..=n],
            r: &r[1..=n],
        };
        let t = Offsets {
            x: &dx[2..n + 2],
            y: &dy[2..n + 2],
            r: &r[2..n + 2],
        };
        let tau = ring.params.on_facet;
        if v.segments::<_, Values>(s, t, tau, [&mut *inv_d, &mut *area2])
            .any()
        {
            let k = (0..n)
                .find(|&k| v.segment(k, s.at(k), t.at(k)).on(tau))
                .unwrap_or(0);
            return Some(ring.segment(k).snap(k, s.at(k), t.at(k), out));
        }
        // Corner k: a = k - 1, r = k, b = k + 1; segments k - 1 and k.
        let a = Offsets {
            x: &dx[..n],
            y: &dy[..n],
            r: &r[1..=n],
        };
        v.corner_weights(weight, a.r, inv_d, weights);
        v.corner_terms(
            a,
            area2,
            [&mut *to_prev, &mut *to_next, &mut *to_self],
            weights,
        );
        let total = sum_in_fours(weights);
        if !total.is_finite() || total <= ring.params.tiny {
            return None;
        }
        let inv = T::one() / total;
        vertex_sums([to_prev, to_next, to_self], |v, s| out[v] = s * inv);
        out.iter()
            .fold(true, |ok, o| ok & o.is_finite())
            .then_some(Location::Off)
    }
}

impl<T: Real> View<'_, T> {
    /// `X - P_k` and `|X - P_k|` for every vertex into `[dx, dy, r]`, shifted by one (index
    /// `k + 1` holds vertex `k`) and wrapped around at both ends.
    #[inline(always)]
    fn offsets<V: Num<Scalar = T>>(&self, xs: V, ys: V, [dx, dy, r]: [&mut [V]; 3]) {
        let n = self.len();
        {
            let (d_x, d_y, rr) = (&mut dx[1..=n], &mut dy[1..=n], &mut r[1..=n]);
            for k in 0..n {
                let o = self.offset(xs, ys, k);
                (d_x[k], d_y[k], rr[k]) = (o.x, o.y, o.r);
            }
        }
        for a in [dx, dy, r] {
            a[0] = a[n];
            a[n + 1] = a[1];
        }
    }

    /// `1 / d` and `A2` of every segment `k` (from `s[k]` to `t[k]`) into `[inv_d, area2]`,
    /// shifted by one (index `k + 1` holds segment `k`, index 0 segment `n - 1`); where the
    /// point is on a segment.
    #[inline(always)]
    fn segments<V: Num<Scalar = T>, F: SegmentForm<T, V>>(
        &self,
        s: Offsets<'_, V>,
        t: Offsets<'_, V>,
        tau: T,
        [inv_d, area2]: [&mut [V]; 2],
    ) -> V::Mask {
        let n = self.len();
        let mut on_any = V::Mask::splat(false);
        {
            let (inv_d1, area1) = (&mut inv_d[1..=n], &mut area2[1..=n]);
            for k in 0..n {
                let (on, inv, a2) =
                    F::parts(s.at(k), t.at(k), self.ex[k], self.ey[k], self.len[k], tau);
                on_any = on_any | on;
                inv_d1[k] = inv;
                area1[k] = a2;
            }
        }
        inv_d[0] = inv_d[n];
        area2[0] = area2[n];
        on_any
    }

    /// Every corner `k`'s weight `omega_k` into `w`, from `|X - P_k|` (`r`) and the shifted
    /// `1 / d` (`inv_d`), in a simple loop that vectorizes.
    #[inline(always)]
    fn corner_weights<V: Num<Scalar = T>>(
        &self,
        weight: CornerWeight<T>,
        r: &[V],
        inv_d: &[V],
        w: &mut [V],
    ) {
        let n = self.len();
        let (d_prev, d_next, r, w) = (&inv_d[..n], &inv_d[1..=n], &r[..n], &mut w[..n]);
        for k in 0..n {
            w[k] = weight.apply(d_prev[k], d_next[k], r[k]);
        }
    }

    /// Every corner `k`'s contributions to its three vertices into `[to_prev, to_next,
    /// to_self]`, from its weight in `w` (replaced by its term of `W`), `X - P_{k-1}` (`a`)
    /// and the shifted `A2` (`area2`).
    #[inline(always)]
    fn corner_terms<V: Num<Scalar = T>>(
        &self,
        a: Offsets<'_, V>,
        area2: &[V],
        [to_prev, to_next, to_self]: [&mut [V]; 3],
        w: &mut [V],
    ) {
        let n = self.len();
        let (a_prev, a_next) = (&area2[..n], &area2[1..=n]);
        let (to_prev, to_next, to_self, w) = (
            &mut to_prev[..n],
            &mut to_next[..n],
            &mut to_self[..n],
            &mut w[..n],
        );
        for k in 0..n {
            let da = Offset {
                x: a.x[k],
                y: a.y[k],
                r: V::zero(),
            };
            let c = corner(&self.corner(k), w[k], a_prev[k], a_next[k], da);
            (to_prev[k], to_next[k], to_self[k]) = (c.to_a, c.to_b, c.to_r);
            w[k] = c.to_w;
        }
    }
}

/// `sink(v, to_prev[v + 1] + to_next[v - 1] + to_self[v])` for every vertex `v`, cyclically:
/// vertex `v` collects corner `v + 1`'s `V^a`, corner `v - 1`'s `V^b` and its own corner's
/// `V^r` (in a loop over exact-length views that vectorizes).
#[inline(always)]
pub(super) fn vertex_sums<V: Num>(
    [to_prev, to_next, to_self]: [&[V]; 3],
    mut sink: impl FnMut(usize, V),
) {
    let n = to_self.len();
    sink(0, to_prev[1] + to_next[n - 1] + to_self[0]);
    let m = n - 2;
    let (p, q, t) = (&to_prev[2..m + 2], &to_next[..m], &to_self[1..=m]);
    for v in 0..m {
        sink(v + 1, p[v] + q[v] + t[v]);
    }
    sink(n - 1, to_prev[0] + to_next[n - 2] + to_self[n - 1]);
}
