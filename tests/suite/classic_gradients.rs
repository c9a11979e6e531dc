//! Gradients of the classic coordinates (`MeanValue2d`, `MeanValue3d`, `FloaterHormannKos`):
//! against an independent reference (dual numbers over double-double, about 32 digits, of the
//! constructions' formulas, so that nothing it computes loses the digits the tested code must
//! keep), at every distance from the boundary and far away; the differentiated identities
//! `sum_i grad lambda_i = 0` and `sum_i P_i (grad lambda_i)^T = I`; the values equal to
//! `evaluate`'s bit for bit; batches equal to one point at a time bit for bit; the boundary
//! reported; `f32`.

use super::common::*;
use super::dd::DD;
use gbc::{BarycentricCoordinates, EvalError, MeanValue2d, Point, Workspace};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A double-double with its gradient with respect to the query point (forward mode).
#[derive(Clone, Copy, Debug)]
struct Dual<const N: usize> {
    v: DD,
    g: [DD; N],
}

impl<const N: usize> Dual<N> {
    fn constant(v: DD) -> Self {
        Self {
            v,
            g: [DD::ZERO; N],
        }
    }
    fn zero() -> Self {
        Self::constant(DD::ZERO)
    }
    /// The coordinate `k` of a difference `X - P` (divided by `scale`, a power of two): the
    /// value given, the gradient `e_k / scale`.
    fn coordinate(v: DD, k: usize, inv_scale: f64) -> Self {
        let mut g = [DD::ZERO; N];
        g[k] = DD::new(inv_scale);
        Self { v, g }
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        let half_inv = DD::ONE / (s + s);
        Self {
            v: s,
            g: self.g.map(|g| g * half_inv),
        }
    }
    fn scale(self, s: DD) -> Self {
        Self {
            v: self.v * s,
            g: self.g.map(|g| g * s),
        }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            g: std::array::from_fn(|k| self.g[k] + o.g[k]),
        }
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            g: std::array::from_fn(|k| self.g[k] - o.g[k]),
        }
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            g: self.g.map(|g| -g),
        }
    }
}
// The product and quotient rules use + and - inside * and /.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            g: std::array::from_fn(|k| self.g[k] * o.v + self.v * o.g[k]),
        }
    }
}
#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Self {
            v: q,
            g: std::array::from_fn(|k| (self.g[k] - q * o.g[k]) / o.v),
        }
    }
}

/// A power of two near `v > 0`.
fn power_of_two(v: f64) -> f64 {
    2f64.powi(v.log2().floor() as i32)
}

/// `X - P_k` for every vertex, in double-double (exact), divided by a power of two `s` near
/// the largest (exact), as duals; and `1 / s`.
fn differences<const N: usize>(
    vertices: &[Point<f64, N>],
    x: &Point<f64, N>,
) -> (Vec<[Dual<N>; N]>, f64) {
    let largest = vertices
        .iter()
        .map(|p| (x - p).amax())
        .fold(0.0f64, f64::max);
    let inv = 1.0 / power_of_two(largest);
    let d = vertices
        .iter()
        .map(|p| {
            std::array::from_fn(|k| {
                Dual::coordinate((DD::new(x[k]) - DD::new(p[k])) * DD::new(inv), k, inv)
            })
        })
        .collect();
    (d, inv)
}

/// `|d|`, without underflow for tiny `d` (divided by a power of two near its largest entry).
fn length<const N: usize>(d: &[Dual<N>; N]) -> Dual<N> {
    let m = d.iter().map(|c| c.v.hi.abs()).fold(0.0f64, f64::max);
    let s = DD::new(power_of_two(m));
    let inv = DD::ONE / s;
    let mut sum = Dual::zero();
    for c in d {
        let c = c.scale(inv);
        sum = sum + c * c;
    }
    sum.sqrt().scale(s)
}

/// The coordinates and gradients from homogeneous weights `w` (any common factor) and their
/// sum `total`: the quotient rule, the largest coordinate's gradient as minus the others' (its
/// weight's gradient can be `1 / r` times larger than the result next to a vertex).
fn normalize<const N: usize>(w: &[Dual<N>], total: Dual<N>) -> (Vec<f64>, Vec<f64>) {
    let n = w.len();
    let lambda: Vec<DD> = w.iter().map(|w| w.v / total.v).collect();
    let dominant = (0..n)
        .max_by(|&a, &b| lambda[a].abs().partial_cmp(&lambda[b].abs()).unwrap())
        .unwrap();
    let mut g = vec![DD::ZERO; n * N];
    let mut sum = [DD::ZERO; N];
    for i in (0..n).filter(|&i| i != dominant) {
        for k in 0..N {
            let v = (w[i].g[k] - lambda[i] * total.g[k]) / total.v;
            g[i * N + k] = v;
            sum[k] = sum[k] + v;
        }
    }
    for k in 0..N {
        g[dominant * N + k] = -sum[k];
    }
    (
        lambda.iter().map(|l| l.to_f64()).collect(),
        g.iter().map(|v| v.to_f64()).collect(),
    )
}

/// `P_k - P_0` divided by `1 / inv` (a power of two), in double-double (exact).
fn spans<const N: usize>(vertices: &[Point<f64, N>], inv: f64) -> Vec<[DD; N]> {
    let p0 = vertices[0];
    vertices
        .iter()
        .map(|p| std::array::from_fn(|k| (DD::new(p[k]) - DD::new(p0[k])) * DD::new(inv)))
        .collect()
}

/// `W`: the plain sum of the weights near the shape, and far from it (beyond 8 times the
/// spread of the vertices) from linear precision, `W |X - P_0|^2 = sum_k w_k (P_k - P_0) .
/// (X - P_0)` (which does not cancel there). `spans` are the exact `P_k - P_0` in the units of
/// `d`.
fn total<const N: usize>(w: &[Dual<N>], d: &[[Dual<N>; N]], spans: &[[DD; N]]) -> Dual<N> {
    let r0 = length(&d[0]);
    let spread = spans
        .iter()
        .map(|s| s.iter().map(|c| c.hi.abs()).fold(0.0f64, f64::max))
        .fold(0.0f64, f64::max);
    if r0.v.hi > 8.0 * spread {
        let mut moment = Dual::zero();
        for (wk, sk) in w.iter().zip(spans) {
            let mut dot = Dual::zero();
            for c in 0..N {
                dot = dot + d[0][c].scale(sk[c]);
            }
            moment = moment + *wk * dot;
        }
        moment / (r0 * r0)
    } else {
        w.iter().fold(Dual::zero(), |s, w| s + *w)
    }
}

/// Mean value coordinates of a polygon and their gradients at `x` (off the boundary): `w_k =
/// (tan(alpha_{k-1} / 2) + tan(alpha_k / 2)) / r_k`, each tangent `A / (r r' + D)` or
/// `(r r' - D) / A` (`A`, `D` the cross and dot products of `X - P_k`, `X - P_{k+1}`; `A` as
/// `(P_{k+1} - P_k) x (X - P_k)` from the exact edge, so that it does not cancel far away), the
/// weights times the smallest distance.
fn mvc2d_reference(polygon: &[Point<f64, 2>], x: &Point<f64, 2>) -> (Vec<f64>, Vec<f64>) {
    let n = polygon.len();
    let (d, inv) = differences(polygon, x);
    let spans = spans(polygon, inv);
    let r: Vec<Dual<2>> = d.iter().map(length).collect();
    let tan: Vec<Dual<2>> = (0..n)
        .map(|i| {
            let j = (i + 1) % n;
            let (a, b) = (&d[i], &d[j]);
            let e = [spans[j][0] - spans[i][0], spans[j][1] - spans[i][1]];
            // From the nearer end (e x (X - P_i) = e x (X - P_j)), so that it keeps its
            // digits next to a vertex too.
            let near = if r[j].v < r[i].v { b } else { a };
            let cross = near[1].scale(e[0]) - near[0].scale(e[1]);
            let dot = a[0] * b[0] + a[1] * b[1];
            let rr = r[i] * r[j];
            if dot.v.hi >= 0.0 {
                cross / (rr + dot)
            } else {
                (rr - dot) / cross
            }
        })
        .collect();
    let nearest = (0..n)
        .min_by(|&a, &b| r[a].v.partial_cmp(&r[b].v).unwrap())
        .unwrap();
    let w: Vec<Dual<2>> = (0..n)
        .map(|k| {
            let t = tan[(k + n - 1) % n] + tan[k];
            if k == nearest {
                t
            } else {
                t * (r[nearest] / r[k])
            }
        })
        .collect();
    // Bring the weights near 1 (a power of two: exact), so that W stays in range far away.
    let m = w.iter().map(|w| w.v.hi.abs()).fold(0.0f64, f64::max);
    let unit = DD::new(1.0 / power_of_two(m));
    let w: Vec<Dual<2>> = w.iter().map(|w| w.scale(unit)).collect();
    let total = total(&w, &d, &spans);
    normalize(&w, total)
}

/// Values and gradients at `x`.
fn with_gradients<T: gbc::Real, const N: usize>(
    c: &dyn BarycentricCoordinates<T, N>,
    x: &Point<T, N>,
) -> Result<(Vec<T>, Vec<T>), EvalError> {
    let n = c.vertex_count();
    let (mut l, mut g) = (vec![T::zero(); n], vec![T::zero(); n * N]);
    c.evaluate_with_gradients(x, &mut Workspace::new(), &mut l, &mut g)?;
    Ok((l, g))
}

/// The residuals of the differentiated identities, relative to the largest gradient entry (at
/// least 1).
fn identity_residuals<const N: usize>(vertices: &[Point<f64, N>], g: &[f64]) -> (f64, f64) {
    let scale = g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let (mut sum, mut lin) = ([0.0; N], [[0.0; N]; N]);
    for (p, row) in vertices.iter().zip(g.chunks_exact(N)) {
        for k in 0..N {
            sum[k] += row[k];
            for j in 0..N {
                lin[j][k] += p[j] * row[k];
            }
        }
    }
    let mut r = (0.0f64, 0.0f64);
    for j in 0..N {
        r.0 = r.0.max(sum[j].abs() / scale);
        for k in 0..N {
            let id = if j == k { 1.0 } else { 0.0 };
            r.1 = r.1.max((lin[j][k] - id).abs() / scale);
        }
    }
    r
}

/// The largest difference of the gradients `g` (or values) from the reference's `reference`,
/// relative to the reference's largest entry (at least 1).
fn gradient_error(g: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    g.iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / scale))
}

/// The worst errors seen: against the reference, and of the two identities.
#[derive(Default)]
struct Worst {
    reference: f64,
    identities: f64,
}

impl Worst {
    /// Checks the coordinates at `x`: the values equal `evaluate`'s, the gradients are within
    /// `tol` of `reference` and satisfy the identities to `1e-13`.
    fn check<const N: usize>(
        &mut self,
        c: &dyn BarycentricCoordinates<f64, N>,
        vertices: &[Point<f64, N>],
        x: &Point<f64, N>,
        reference: &[f64],
        tol: f64,
    ) {
        self.check_with(c, vertices, x, reference, tol, 1e-13)
    }

    /// [`Self::check`] with the identities to `identity_tol`.
    fn check_with<const N: usize>(
        &mut self,
        c: &dyn BarycentricCoordinates<f64, N>,
        vertices: &[Point<f64, N>],
        x: &Point<f64, N>,
        reference: &[f64],
        tol: f64,
        identity_tol: f64,
    ) {
        let (l, g) = with_gradients(c, x).unwrap_or_else(|e| panic!("{e} at {x:?}"));
        assert_eq!(l, c.coordinates(x).unwrap(), "values at {x:?}");
        let error = gradient_error(&g, reference);
        assert!(
            error <= tol,
            "gradients at {x:?}: {error:e}\n{g:?}\n{reference:?}"
        );
        let (sum, lin) = identity_residuals(vertices, &g);
        assert!(
            sum <= identity_tol && lin <= identity_tol,
            "identities at {x:?}: {sum:e} {lin:e}"
        );
        self.reference = self.reference.max(error);
        self.identities = self.identities.max(sum).max(lin);
    }
}

/// A concave polygon (a star, shifted off the origin) and a convex one with a vertex at the
/// origin (so that points `1e-300` from that vertex are representable).
fn polygons() -> Vec<Vec<Point<f64, 2>>> {
    let star: Vec<Point<f64, 2>> = star_polygon(7)
        .iter()
        .map(|p| p + Point::from([0.3, -0.2]))
        .collect();
    let convex = perturb(&regular_polygon(9, 1.0), &mut Rng(3), 0.05);
    let convex: Vec<Point<f64, 2>> = convex.iter().map(|p| p - convex[0]).collect();
    vec![star, convex]
}

/// Points at distance `h` from edge `i` (at the fraction `t` along it), on both sides.
fn next_to_edge(v: &[Point<f64, 2>], i: usize, t: f64, h: f64) -> [Point<f64, 2>; 2] {
    let (a, b) = (v[i], v[(i + 1) % v.len()]);
    let e = b - a;
    let normal = Point::from([-e[1], e[0]]) / e.norm();
    let foot = a + e * t;
    [foot + normal * h, foot - normal * h]
}

#[test]
fn mean_value_2d_gradients_match_the_reference_away_from_the_boundary() {
    let mut worst = Worst::default();
    let mut rng = Rng(41);
    for v in polygons() {
        let c = MeanValue2d::new(v.clone()).unwrap();
        for _ in 0..200 {
            let x = rng.point::<2>(1.6) + v[1] * 0.2;
            let (_, reference) = mvc2d_reference(&v, &x);
            worst.check(&c, &v, &x, &reference, 1e-13);
        }
    }
    eprintln!(
        "MeanValue2d, random points: gradients {:.1e}, identities {:.1e}",
        worst.reference, worst.identities
    );
}

#[test]
fn mean_value_2d_gradients_stay_accurate_next_to_edges_and_vertices() {
    let (mut edges, mut vertices) = (Worst::default(), Worst::default());
    for v in polygons() {
        let c = MeanValue2d::new(v.clone()).unwrap();
        let n = v.len();
        for i in 0..n {
            for t in [0.5, 0.03, 0.97] {
                for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                    for x in next_to_edge(&v, i, t, h) {
                        let (_, reference) = mvc2d_reference(&v, &x);
                        edges.check(&c, &v, &x, &reference, 1e-12);
                    }
                }
            }
        }
        // Around every vertex, at distances down to a few units in the last place of the
        // vertex's coordinates; around the vertex at the origin down to 1e-300.
        let mut rng = Rng(9);
        for (k, p) in v.iter().enumerate() {
            let smallest = if p.amax() == 0.0 { 1e-300 } else { 1e-14 };
            for _ in 0..12 {
                let u = rng.unit::<2>();
                for r in [1e-2, 1e-5, 1e-8, 1e-12, 1e-14, 1e-50, 1e-150, 1e-300] {
                    if r < smallest {
                        continue;
                    }
                    let x = p + u * r;
                    if x == *p {
                        continue;
                    }
                    let (_, reference) = mvc2d_reference(&v, &x);
                    vertices.check(&c, &v, &x, &reference, 1e-12);
                }
            }
            let _ = k;
        }
    }
    eprintln!(
        "MeanValue2d next to edges (1e-3 to 1e-14): gradients {:.1e}, identities {:.1e}; \
         next to vertices (1e-2 to 1e-300): {:.1e}, {:.1e}",
        edges.reference, edges.identities, vertices.reference, vertices.identities
    );
}

#[test]
fn mean_value_2d_gradients_stay_accurate_far_away() {
    let mut worst = Worst::default();
    let mut rng = Rng(17);
    for v in polygons() {
        let c = MeanValue2d::new(v.clone()).unwrap();
        for _ in 0..20 {
            let u = rng.unit::<2>();
            for r in [1e2, 1e6, 1e10, 1e30, 1e100, 1e150] {
                let x = v[0] + u * r;
                let (_, reference) = mvc2d_reference(&v, &x);
                worst.check(&c, &v, &x, &reference, 1e-12);
                // Relative to the gradients themselves (they fall like 1 / r).
                let (_, g) = with_gradients(&c, &x).unwrap();
                let scale = reference.iter().fold(0.0f64, |m, g| m.max(g.abs()));
                let relative = g
                    .iter()
                    .zip(&reference)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / scale));
                assert!(relative < 1e-9, "relative error {relative:e} at {r:e}");
            }
        }
    }
    eprintln!(
        "MeanValue2d far away (1e2 to 1e150): gradients {:.1e}, identities {:.1e}",
        worst.reference, worst.identities
    );
}

/// The values of `MeanValue2d` (one point at a time and in a batch) against the reference's, at
/// random points, next to edges (1e-3 to 1e-14) and vertices (1e-2 to 1e-300) and far away
/// (1e2 to 1e150 sizes): the largest error relative to the largest coordinate (at least 1).
/// (The weights take one division per vertex, `(n_1 d_2 + n_2 d_1) / (d_1 d_2 r)` from the
/// half-angle tangents' fractions; the reference divides for each tangent.)
#[test]
fn mean_value_2d_values_match_the_reference_everywhere() {
    let mut rng = Rng(43);
    let mut worst = [0.0f64; 4];
    for v in polygons() {
        let c = MeanValue2d::new(v.clone()).unwrap();
        let n = v.len();
        let mut points: Vec<(usize, Point<f64, 2>)> = Vec::new();
        for _ in 0..200 {
            points.push((0, rng.point::<2>(1.6) + v[1] * 0.2));
        }
        for i in 0..n {
            for t in [0.5, 0.03, 0.97] {
                for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                    points.extend(next_to_edge(&v, i, t, h).map(|x| (1, x)));
                }
            }
        }
        for p in &v {
            let smallest = if p.amax() == 0.0 { 1e-300 } else { 1e-14 };
            for _ in 0..6 {
                let u = rng.unit::<2>();
                for r in [1e-2, 1e-5, 1e-8, 1e-12, 1e-14, 1e-50, 1e-150, 1e-300] {
                    if r >= smallest && p + u * r != *p {
                        points.push((2, p + u * r));
                    }
                }
            }
        }
        for _ in 0..20 {
            let u = rng.unit::<2>();
            for r in [1e2, 1e6, 1e10, 1e30, 1e100, 1e150] {
                points.push((3, v[0] + u * r));
            }
        }
        let xs: Vec<Point<f64, 2>> = points.iter().map(|(_, x)| *x).collect();
        let mut batch = vec![0.0; xs.len() * n];
        c.evaluate_rows(&xs, &mut Workspace::new(), &mut batch)
            .unwrap();
        for ((class, x), row) in points.iter().zip(batch.chunks(n)) {
            let (reference, _) = mvc2d_reference(&v, x);
            let l = c.coordinates(x).unwrap();
            assert_eq!(row, &l[..], "a batch row differs from one point at {x:?}");
            let error = gradient_error(&l, &reference);
            assert!(error < 4e-15, "{error:e} at {x:?}:\n{l:?}\n{reference:?}");
            worst[*class] = worst[*class].max(error);
        }
    }
    eprintln!(
        "MeanValue2d values: random {:.1e}, next to edges {:.1e}, next to vertices {:.1e}, \
         far away {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

/// Central differences of the values (Richardson-extrapolated, step `h` and `h / 2`), for
/// points away from the boundary: a check of the reference itself.
fn central_differences<const N: usize>(
    c: &dyn BarycentricCoordinates<f64, N>,
    x: &Point<f64, N>,
    h: f64,
) -> Vec<f64> {
    let n = c.vertex_count();
    let diff = |k: usize, h: f64| {
        let (mut xp, mut xm) = (*x, *x);
        xp[k] += h;
        xm[k] -= h;
        let (a, b) = (c.coordinates(&xp).unwrap(), c.coordinates(&xm).unwrap());
        a.iter()
            .zip(&b)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect::<Vec<f64>>()
    };
    let mut g = vec![0.0; n * N];
    for k in 0..N {
        let (coarse, fine) = (diff(k, h), diff(k, h / 2.0));
        for i in 0..n {
            g[i * N + k] = (4.0 * fine[i] - coarse[i]) / 3.0;
        }
    }
    g
}

#[test]
fn mean_value_2d_reference_agrees_with_central_differences() {
    let mut rng = Rng(5);
    for v in polygons() {
        let c = MeanValue2d::new(v.clone()).unwrap();
        let mut checked = 0;
        while checked < 30 {
            let x = rng.point::<2>(1.5);
            // At least 0.1 from every edge's line segment's ends and the edges.
            let far_enough = (0..v.len()).all(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                let e = b - a;
                let t = ((x - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                (a + e * t - x).norm() > 0.1
            });
            if !far_enough {
                continue;
            }
            checked += 1;
            let (_, reference) = mvc2d_reference(&v, &x);
            let fd = central_differences(&c, &x, 1e-3);
            let error = gradient_error(&fd, &reference);
            assert!(error < 1e-8, "{x:?}: {error:e}");
        }
    }
}

#[test]
fn mean_value_2d_gradients_on_the_boundary_are_errors() {
    // Edges 0, 1 and 4 are axis-parallel: their midpoints are exactly on them.
    let v: Vec<Point<f64, 2>> = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]]
        .map(Point::from)
        .to_vec();
    let c = MeanValue2d::new(v.clone()).unwrap();
    let n = v.len();
    for i in 0..n {
        let mid = (v[i] + v[(i + 1) % n]) / 2.0;
        let points = if [0, 1, 4].contains(&i) {
            vec![v[i], mid]
        } else {
            vec![v[i]]
        };
        for x in points {
            let (mut l, mut g) = (vec![0.0; n], vec![0.0; 2 * n]);
            let e = c.evaluate_with_gradients(&x, &mut Workspace::new(), &mut l, &mut g);
            assert_eq!(e, Err(EvalError::OnBoundary { facet: i }), "{x:?}");
            // The values are still written, as evaluate gives them.
            assert_eq!(l, c.coordinates(&x).unwrap());
        }
    }
    assert!(matches!(
        with_gradients(&c, &Point::from([f64::NAN, 0.0])),
        Err(EvalError::NonFinitePoint { axis: 0 })
    ));
    let mut g = vec![0.0; 3];
    assert!(matches!(
        c.evaluate_with_gradients(
            &Point::from([0.1, 0.1]),
            &mut Workspace::new(),
            &mut vec![0.0; n],
            &mut g
        ),
        Err(EvalError::BufferLength { .. })
    ));
}

/// Every batch function against one point at a time, bit for bit (values and gradients).
fn batches_equal_single_points<const N: usize>(
    c: &(dyn BarycentricCoordinates<f64, N> + Sync),
    points: &[Point<f64, N>],
) {
    use gbc::batch::{for_each_gradient_row, gradient_batch, par_gradient_batch};
    let n = c.vertex_count();
    let (mut values, mut grads) = (vec![0.0; points.len() * n], vec![0.0; points.len() * n * N]);
    let mut ws = Workspace::new();
    for (i, x) in points.iter().enumerate() {
        let (l, g) = (
            &mut values[i * n..(i + 1) * n],
            &mut grads[i * n * N..(i + 1) * n * N],
        );
        c.evaluate_with_gradients(x, &mut ws, l, g).unwrap();
    }
    let (mut bv, mut bg) = (vec![0.0; values.len()], vec![0.0; grads.len()]);
    gradient_batch(c, points, &mut bv, &mut bg).unwrap();
    assert_eq!(bv, values);
    assert_eq!(bg, grads);
    let (mut pv, mut pg) = (vec![0.0; values.len()], vec![0.0; grads.len()]);
    par_gradient_batch(c, points, &mut pv, &mut pg).unwrap();
    assert_eq!(pv, values);
    assert_eq!(pg, grads);
    for_each_gradient_row(c, points.iter().copied(), |i, l, g| {
        assert_eq!(l, &values[i * n..(i + 1) * n]);
        assert_eq!(g, &grads[i * n * N..(i + 1) * n * N]);
    })
    .unwrap();
}

#[test]
fn mean_value_2d_gradient_batches_equal_single_points_bit_for_bit() {
    let mut rng = Rng(8);
    for v in polygons() {
        let c = MeanValue2d::new(v.clone()).unwrap();
        let mut points: Vec<Point<f64, 2>> = (0..97).map(|_| rng.point::<2>(1.5)).collect();
        points.extend(next_to_edge(&v, 2, 0.4, 1e-10));
        points.extend((0..5).map(|k| v[k] + Point::from([1e-9, -2e-9])));
        points.push(v[0] + Point::from([3e7, 1e8]));
        batches_equal_single_points(&c, &points);
        // Within the pull distance of a vertex at the origin (the kernel hands these back).
        let shifted: Vec<Point<f64, 2>> = v.iter().map(|p| p - v[0]).collect();
        let c = MeanValue2d::new(shifted.clone()).unwrap();
        let mut points: Vec<Point<f64, 2>> = (0..9).map(|_| rng.point::<2>(1.5)).collect();
        points.extend([[3e-120, -1e-120], [1e-110, 2e-110], [-2e-150, 1e-150]].map(Point::from));
        batches_equal_single_points(&c, &points);
    }
}

#[test]
fn mean_value_2d_gradients_in_f32() {
    let mut rng = Rng(12);
    for v in polygons() {
        let c64 = MeanValue2d::new(v.clone()).unwrap();
        let c32 = MeanValue2d::new(to_f32(&v)).unwrap();
        let mut points: Vec<Point<f64, 2>> = (0..100).map(|_| rng.point::<2>(1.5)).collect();
        for i in 0..v.len() {
            points.extend(next_to_edge(&v, i, 0.3, 1e-4));
        }
        for x in points {
            let x32 = x.map(|c| c as f32);
            let (_, g) = with_gradients(&c64, &x32.map(f64::from)).unwrap();
            let (_, g32) = with_gradients(&c32, &x32).unwrap();
            let g32: Vec<f64> = g32.iter().map(|&v| f64::from(v)).collect();
            let error = gradient_error(&g32, &g);
            assert!(error < 1e-5, "{x:?}: {error:e}");
        }
    }
}

/// `atan(x)` in double-double: `atan(x) = pi / 2 - atan(1 / x)` above 1, five halvings
/// `atan(x) = 2 atan(x / (1 + sqrt(1 + x^2)))`, then 16 terms of the series (below `2.5e-2`
/// the next is below `1e-56`).
fn dd_atan(x: DD) -> DD {
    let pi_2 = DD {
        hi: std::f64::consts::FRAC_PI_2,
        lo: 6.123_233_995_736_766e-17,
    };
    if x.lt(DD::ZERO) {
        return -dd_atan(-x);
    }
    if DD::ONE.lt(x) {
        return pi_2 - dd_atan(DD::ONE / x);
    }
    let mut y = x;
    for _ in 0..5 {
        y = y / (DD::ONE + (DD::ONE + y * y).sqrt());
    }
    let y2 = y * y;
    let mut sum = DD::ZERO;
    for n in (0..16).rev() {
        let term = DD::ONE / DD::new((2 * n + 1) as f64);
        sum = (if n % 2 == 0 { term } else { -term }) + y2 * sum;
    }
    y * sum * DD::new(32.0)
}

impl<const N: usize> Dual<N> {
    fn atan(self) -> Self {
        let d = DD::ONE / (DD::ONE + self.v * self.v);
        Self {
            v: dd_atan(self.v),
            g: self.g.map(|g| g * d),
        }
    }
}

fn sub3(a: &[Dual<3>; 3], b: &[Dual<3>; 3]) -> [Dual<3>; 3] {
    std::array::from_fn(|c| a[c] - b[c])
}
fn add3(a: &[Dual<3>; 3], b: &[Dual<3>; 3]) -> [Dual<3>; 3] {
    std::array::from_fn(|c| a[c] + b[c])
}
fn cross3(a: &[Dual<3>; 3], b: &[Dual<3>; 3]) -> [Dual<3>; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot3(a: &[Dual<3>; 3], b: &[Dual<3>; 3]) -> Dual<3> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn unit3(a: &[Dual<3>; 3]) -> [Dual<3>; 3] {
    let l = length(a);
    a.map(|c| c / l)
}

/// 3D mean value coordinates of a closed triangle mesh and their gradients at `x` (off the
/// mesh), by the formula of Ju, Schaefer and Warren: per triangle `m_T = 1/2 sum_k theta_k
/// n_k` (`theta_k` the angle at `X` subtended by edge `k`, `2 atan(|u - u'| / |u + u'|)`;
/// `n_k` the unit normal of the plane through `X` and edge `k`), `t = [a_0 a_1 a_2]^{-1} m_T`
/// (`a_k = P_k - X`), `w_k = sum_T t_k`. Next to a vertex `v` every weight is multiplied by
/// `r_v` (and `a_v` replaced by `a_v / r_v` in its triangles, which multiplies `t_v` by `r_v`),
/// so that nothing overflows.
fn mvc3d_reference(
    vertices: &[Point<f64, 3>],
    triangles: &[[usize; 3]],
    x: &Point<f64, 3>,
) -> (Vec<f64>, Vec<f64>) {
    let n = vertices.len();
    let (d, inv) = differences(vertices, x);
    let spans = spans(vertices, inv);
    let a: Vec<[Dual<3>; 3]> = d.iter().map(|d| d.map(|c| -c)).collect();
    let r: Vec<Dual<3>> = a.iter().map(length).collect();
    let v = (0..n)
        .min_by(|&p, &q| r[p].v.partial_cmp(&r[q].v).unwrap())
        .unwrap();
    let scaled = r[v].v.hi < 1e-3;
    let mut w = vec![Dual::zero(); n];
    for t in triangles {
        let col: [[Dual<3>; 3]; 3] = std::array::from_fn(|m| {
            if scaled && t[m] == v {
                a[v].map(|c| c / r[v])
            } else {
                a[t[m]]
            }
        });
        let u: [[Dual<3>; 3]; 3] = std::array::from_fn(|m| unit3(&col[m]));
        let mut mt = [Dual::zero(); 3];
        for m in 0..3 {
            let (p, q) = (&u[(m + 1) % 3], &u[(m + 2) % 3]);
            let theta = (length(&sub3(p, q)) / length(&add3(p, q))).atan();
            let normal = unit3(&cross3(p, q));
            for c in 0..3 {
                mt[c] = mt[c] + theta * normal[c];
            }
        }
        let det = dot3(&col[0], &cross3(&col[1], &col[2]));
        for m in 0..3 {
            let tk = dot3(&cross3(&col[(m + 1) % 3], &col[(m + 2) % 3]), &mt) / det;
            w[t[m]] = w[t[m]] + if !scaled || t[m] == v { tk } else { tk * r[v] };
        }
    }
    let m = w.iter().map(|w| w.v.hi.abs()).fold(0.0f64, f64::max);
    let unit = DD::new(1.0 / power_of_two(m));
    let w: Vec<Dual<3>> = w.iter().map(|w| w.scale(unit)).collect();
    let total = total(&w, &d, &spans);
    normalize(&w, total)
}

/// A triangle mesh: vertices and triangles.
type Mesh = (Vec<Point<f64, 3>>, Vec<[usize; 3]>);

/// The dented cube turned by a generic rotation, so that no triangle's frame is exact.
fn rotated_dented_cube() -> Mesh {
    let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let (cube, faces) = dented_cube();
    (cube.iter().map(|p| rotation * p).collect(), faces)
}

/// Closed meshes: an icosphere, and a dented cube shifted so that vertex 0 is at the origin.
fn meshes() -> Vec<Mesh> {
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    let v: Vec<Point<f64, 3>> = v
        .iter()
        .map(|p| p + Point::from([0.1, -0.2, 0.05]))
        .collect();
    let (c, cf) = dented_cube();
    let c: Vec<Point<f64, 3>> = c.iter().map(|p| p - c[0]).collect();
    vec![(v, f), (c, cf)]
}

/// The errors of `MeanValue3d`'s gradients (against [`mvc3d_reference`]) and of the identities
/// at points next to faces, edges and vertices, at each distance.
fn mean_value_3d_errors(
    distances: &[f64],
    place: impl Fn(&[Point<f64, 3>], &[[usize; 3]], usize, f64) -> Vec<Point<f64, 3>>,
) -> Vec<(f64, f64, f64, usize)> {
    let mut rows = Vec::new();
    for &h in distances {
        let (mut worst, mut identities, mut failed) = (0.0f64, 0.0f64, 0usize);
        for (v, f) in meshes() {
            let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
            for i in 0..f.len().min(12) {
                for x in place(&v, &f, i, h) {
                    if c.coordinates(&x).is_err() {
                        // (The values themselves fail there: counted, reported.)
                        failed += 1;
                        continue;
                    }
                    let (l, g) = with_gradients(&c, &x).unwrap_or_else(|e| panic!("{e} at {x:?}"));
                    assert_eq!(l, c.coordinates(&x).unwrap());
                    // (The reference is checked down to 1e-12; below, the identities only.)
                    if h >= 1e-12 {
                        let (lr, reference) = mvc3d_reference(&v, &f, &x);
                        assert!(max_diff(&l, &lr) < 1e-12, "values at {x:?}");
                        worst = worst.max(gradient_error(&g, &reference));
                    }
                    let (s, lin) = identity_residuals(&v, &g);
                    identities = identities.max(s).max(lin);
                }
            }
        }
        rows.push((h, worst, identities, failed));
    }
    rows
}

/// Triangle `t` of `v`'s unit normal (by the orientation of its vertices).
fn triangle_normal(v: &[Point<f64, 3>], t: &[usize; 3]) -> Point<f64, 3> {
    (v[t[1]] - v[t[0]]).cross(&(v[t[2]] - v[t[0]])).normalize()
}

/// Triangle `t` of `v`'s unit normal `N`, the unit vector `u` along its first edge and
/// `w = N x u`.
fn triangle_frame(
    v: &[Point<f64, 3>],
    t: &[usize; 3],
) -> (Point<f64, 3>, Point<f64, 3>, Point<f64, 3>) {
    let normal = triangle_normal(v, t);
    let u = (v[t[1]] - v[t[0]]).normalize();
    (normal, u, normal.cross(&u))
}

/// Triangle `t` of `v`'s edges `(P_k, P_{k+1})`, `k = 0, 1, 2`.
fn triangle_edges(v: &[Point<f64, 3>], t: &[usize; 3]) -> [(Point<f64, 3>, Point<f64, 3>); 3] {
    std::array::from_fn(|k| (v[t[k]], v[t[(k + 1) % 3]]))
}

/// `MeanValue3d`'s values against the double-double reference ([`mvc3d_reference`]: the
/// textbook angles, which cancel far from a triangle but keep 32 digits), relative to
/// max(1, |lambda|), and batch rows against single points: random points (every rule of the
/// quadrature and the closed form), next to faces and edges (1e-3 to 1e-14), next to vertices
/// (1e-2 to 1e-12, and to 1e-300 at the dented cube's vertex at the origin), 1e2 to 1e8
/// sizes away (beyond 2^20 the differences are rescaled; beyond 1e8 the reference itself
/// cancels), and where a triangle's plane is near-degenerate for the closed form: over its
/// vertices (the foot within 1e-6 to 1e-14 of one, at heights 0.3 to 2) and next to the
/// lines of its edges beyond their ends (1e-6 to 1e-14 from them; on a cube the two are the
/// same points), also on the dented cube rotated, whose triangles' frames are not exact.
#[test]
fn mean_value_3d_values_match_the_reference_everywhere() {
    let mut rng = Rng(47);
    let mut worst = [0.0f64; 5];
    for (v, f) in meshes().into_iter().chain([rotated_dented_cube()]) {
        let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        let n = v.len();
        let mut points: Vec<(usize, Point<f64, 3>)> = Vec::new();
        for _ in 0..300 {
            points.push((0, rng.point::<3>(2.5)));
        }
        for t in f.iter().take(12) {
            let centre = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
            let normal = triangle_normal(&v, t);
            let mid = v[t[0]] * 0.6 + v[t[1]] * 0.4;
            let inward = (v[t[2]] - mid).normalize();
            for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                for x in [
                    centre + normal * h,
                    centre - normal * h,
                    mid + (normal + inward) * h,
                    mid + (normal - inward) * h,
                    mid + (inward - normal) * h,
                ] {
                    points.push((1, x));
                }
            }
        }
        for p in &v {
            let smallest = if p.amax() == 0.0 { 1e-300 } else { 1e-12 };
            for _ in 0..3 {
                let u = rng.unit::<3>();
                for r in [1e-2, 1e-5, 1e-8, 1e-12, 1e-50, 1e-150, 1e-300] {
                    if r >= smallest && p + u * r != *p {
                        points.push((2, p + u * r));
                    }
                }
            }
        }
        for _ in 0..20 {
            let u = rng.unit::<3>();
            for r in [1e2, 1e4, 1e6, 1e8] {
                points.push((3, v[0] + u * r));
            }
        }
        for t in f.iter().take(12) {
            let (normal, u, w) = triangle_frame(&v, t);
            for (p, q) in triangle_edges(&v, t) {
                for r in [1e-6, 1e-10, 1e-14] {
                    let turn = rng.uniform(0.0, std::f64::consts::TAU);
                    // (With a part in a generic direction: on a cube the point is otherwise
                    // in the plane of a neighbour, where the reference's determinant is zero.)
                    let in_plane =
                        u * turn.cos() + w * turn.sin() + Point::from([0.31, 0.47, 0.83]) * 0.3;
                    for height in [0.3, -2.0] {
                        points.push((4, p + normal * height + in_plane * r));
                    }
                    // (Off the plane of the neighbour too, which on a cube holds the normal:
                    // there the reference's determinant is zero.)
                    let off = normal + normal.cross(&(q - p)).normalize() * 0.37;
                    for side in [1.0, -1.0] {
                        points.push((4, q + (q - p) * 0.5 + off * (side * r)));
                    }
                }
            }
        }
        let xs: Vec<Point<f64, 3>> = points.iter().map(|(_, x)| *x).collect();
        let mut batch = vec![0.0; xs.len() * n];
        c.evaluate_rows(&xs, &mut Workspace::new(), &mut batch)
            .unwrap();
        for ((class, x), row) in points.iter().zip(batch.chunks(n)) {
            let (reference, _) = mvc3d_reference(&v, &f, x);
            let l = c.coordinates(x).unwrap();
            assert_eq!(row, &l[..], "a batch row differs from one point at {x:?}");
            let error = gradient_error(&l, &reference);
            // (Measured: 2.2e-14 at the random points; 1.7e-15 to 2.0e-15 next to the mesh and
            // up to 1e6 sizes away, 2.6e-13 at 1e8, where the coordinates are about 1e7;
            // 7.3e-15 over vertices and beyond the ends of edges, where the feet taken edge by
            // edge were off by up to 3.)
            let bound = [3e-14, 3e-15, 3e-15, 4e-13, 1.5e-14][*class];
            assert!(error < bound, "{error:e} at {x:?}:\n{l:?}\n{reference:?}");
            worst[*class] = worst[*class].max(error);
        }
    }
    eprintln!(
        "MeanValue3d values: random {:.1e}, next to faces and edges {:.1e}, next to vertices \
         {:.1e}, far away {:.1e}, over vertices and beyond edges {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
}

/// `MeanValue3d`'s values next to the line of an edge beyond its end, from 1e-20 down to
/// 1e-300 from it, on the (rotated) dented cube: defined, and within rounding of the values on
/// the line (the coordinates are smooth there). The closed form's partial fractions divided
/// by `a b` (`a`, `b` the distances of the foot and of the point from the line), which
/// underflowed below 1e-154: the coordinates were `Undefined` there.
#[test]
fn mean_value_3d_is_defined_arbitrarily_close_to_the_lines_of_edges() {
    let (cube, f) = dented_cube();
    let mut worst = 0.0f64;
    for v in [cube, rotated_dented_cube().0] {
        let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        for t in &f {
            let (normal, _, _) = triangle_frame(&v, t);
            for (p, q) in triangle_edges(&v, t) {
                let on_line = q + (q - p) * 0.5;
                let l0 = c.coordinates(&on_line).unwrap();
                // (At 1e-10 the coordinates differ by about that much.)
                for h in [1e-20, 1e-50, 1e-100, 1e-154, 1e-200, 1e-300] {
                    for x in [on_line + normal * h, on_line - normal * h] {
                        let l = c
                            .coordinates(&x)
                            .unwrap_or_else(|e| panic!("{e} at {h:e} from the line, {x:?}"));
                        let scale = l0.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                        worst = worst.max(max_diff(&l, &l0) / scale);
                    }
                }
            }
        }
    }
    // (Measured: 1.9e-21.)
    assert!(worst < 1e-15, "{worst:e}");
    eprintln!("MeanValue3d next to the lines of edges: {worst:.1e} from the values on them");
}

/// `MeanValue3d`'s gradients where the closed form's per-edge terms turn fastest with the foot
/// (see `mean_value_3d_values_match_the_reference_everywhere`): over vertices (at heights 0.3,
/// 1 and -2 over a triangle's plane, the foot 1e-6 to 1e-14 from the vertex) and next to the
/// lines of edges 1e-3 and half an edge beyond their ends (1e-6 to 1e-14 from them), on the
/// icosphere and the dented cube, rotated and not, against the double-double reference. (Before
/// the feet were taken consistently and the smooth form of `I_0` used for feet just outside,
/// the identities failed there by up to 2.6; next to the cube's vertices, before `J_e` kept
/// `atan(u) / u` to `u <= 1`, by up to 1.4.)
#[test]
fn mean_value_3d_gradients_over_vertices_and_beyond_edges() {
    let mut rng = Rng(48);
    let mut worst = Worst::default();
    let (mut count, mut compared) = (0, 0);
    for (v, f) in meshes().into_iter().chain([rotated_dented_cube()]) {
        let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        for t in f.iter().take(12) {
            let (normal, u, w) = triangle_frame(&v, t);
            for (p, q) in triangle_edges(&v, t) {
                let off = normal + normal.cross(&(q - p)).normalize() * 0.37;
                for r in [1e-6, 1e-10, 1e-14] {
                    let turn = rng.uniform(0.0, std::f64::consts::TAU);
                    let in_plane =
                        u * turn.cos() + w * turn.sin() + Point::from([0.31, 0.47, 0.83]) * 0.3;
                    // (At height 1 over the cube's vertices, and 1e-3 beyond its edges' ends,
                    // next to another vertex.)
                    let mut points: Vec<Point<f64, 3>> = [0.3, 1.0, -2.0]
                        .iter()
                        .map(|height| p + normal * *height + in_plane * r)
                        .collect();
                    for beyond in [1e-3, 0.5] {
                        for side in [1.0, -1.0] {
                            points.push(q + (q - p) * beyond + off * (side * r));
                        }
                    }
                    for x in points {
                        // (The reference's gradients lose 1 / h^2 of their 32 digits within h
                        // of any triangle's plane, which on the cube holds most of these
                        // points: there the identities only.)
                        let plane = f.iter().fold(f64::INFINITY, |m, t| {
                            let n = triangle_normal(&v, t);
                            m.min(n.dot(&(x - v[t[0]])).abs())
                        });
                        let (l, g) = with_gradients(&c, &x).unwrap();
                        assert_eq!(l, c.coordinates(&x).unwrap(), "values at {x:?}");
                        if plane >= 1e-6 {
                            let (_, reference) = mvc3d_reference(&v, &f, &x);
                            let error = gradient_error(&g, &reference);
                            assert!(error <= 1e-12, "gradients at {x:?}: {error:e}");
                            worst.reference = worst.reference.max(error);
                            compared += 1;
                        }
                        let (sum, lin) = identity_residuals(&v, &g);
                        assert!(
                            sum.max(lin) <= 1e-13,
                            "identities at {x:?}: {sum:e} {lin:e}"
                        );
                        worst.identities = worst.identities.max(sum).max(lin);
                        count += 1;
                    }
                }
            }
        }
    }
    // (Measured: gradients 1.2e-14 at the 285 points 1e-6 or more from every plane,
    // identities 9.5e-15; at 2a5f439 the gradients were 1.8e-7 off at the first point.)
    eprintln!(
        "MeanValue3d over vertices and beyond edges: gradients {:.1e} ({compared} of {count} \
         points), identities {:.1e}",
        worst.reference, worst.identities
    );
}

#[test]
fn mean_value_3d_gradients_match_the_reference_away_from_the_mesh() {
    let mut worst = Worst::default();
    let mut rng = Rng(31);
    for (v, f) in meshes() {
        let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        for _ in 0..60 {
            let x = rng.point::<3>(1.8);
            let (_, reference) = mvc3d_reference(&v, &f, &x);
            // (Measured: gradients 1.6e-14, identities 8.0e-15; the linear identity was 1.4e-13
            // at a point 0.1 from the sphere before `J_e` kept `atan(u) / u` to `u <= 1`.)
            worst.check_with(&c, &v, &x, &reference, 1e-12, 3e-13);
        }
    }
    eprintln!(
        "MeanValue3d, random points: gradients {:.1e}, identities {:.1e}",
        worst.reference, worst.identities
    );
}

#[test]
fn mean_value_3d_gradients_next_to_faces_edges_and_vertices() {
    let faces = mean_value_3d_errors(&[1e-3, 1e-6, 1e-9, 1e-12, 1e-14], |v, f, i, h| {
        let t = f[i];
        let centre = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
        let normal = triangle_normal(v, &t);
        vec![centre + normal * h, centre - normal * h]
    });
    let edges = mean_value_3d_errors(&[1e-3, 1e-6, 1e-9, 1e-12], |v, f, i, h| {
        let t = f[i];
        let mid = v[t[0]] * 0.6 + v[t[1]] * 0.4;
        let normal = triangle_normal(v, &t);
        let inward = (v[t[2]] - mid).normalize();
        vec![
            mid + (normal + inward) * h,
            mid + (normal - inward) * h,
            mid + (inward - normal) * h,
        ]
    });
    let vertices = mean_value_3d_errors(
        &[1e-3, 1e-6, 1e-9, 1e-12, 1e-50, 1e-150, 1e-300],
        |v, f, i, h| {
            // Around the vertex at the origin (the dented cube's vertex 0) only below 1e-12.
            let t = f[i];
            let p = v[t[0]];
            if h < 1e-12 && p.amax() != 0.0 {
                return Vec::new();
            }
            let mut rng = Rng(i as u64);
            (0..3)
                .map(|_| p + rng.unit::<3>() * h)
                .filter(|x| x != &p)
                .collect()
        },
    );
    // Next to faces and edges as accurate as anywhere (measured: 2.0e-15 next to edges), next
    // to vertices too (measured 2.1e-15, identities 1.9e-15; 9.7e-14 and 1.1e-14 before `J_e`
    // kept `atan(u) / u` to `u <= 1`), also within 1e-62 of a vertex, where the gradient is
    // the one at 1e-62 along the same ray.
    for &(h, g, id, _) in &faces {
        assert!(g <= 1e-12 && id <= 1e-13, "faces at {h:e}: {g:e} {id:e}");
    }
    for &(h, g, id, _) in &edges {
        assert!(g <= 1e-14 && id <= 1e-14, "edges at {h:e}: {g:e} {id:e}");
    }
    for &(h, g, id, _) in &vertices {
        assert!(g <= 1e-14 && id <= 1e-14, "vertices at {h:e}: {g:e} {id:e}");
    }
    for (name, rows) in [
        ("faces", &faces),
        ("edges", &edges),
        ("vertices", &vertices),
    ] {
        for (h, g, id, failed) in rows.iter() {
            eprintln!(
                "MeanValue3d next to {name} at {h:e}: gradients {g:.1e}, identities {id:.1e} \
                 (points where evaluate fails: {failed})"
            );
        }
    }
}

/// Next to the mesh's edges, at every distance from `1e-3` down to `1e-14`, at several places
/// along each edge (at least 5% of it from its ends: nearer, the vertices' `1e-13` shows) and
/// on every side of it (over either triangle, and off both): against the
/// reference at every distance (dual numbers over double-double; against 90-digit central
/// differences of the same formula it agrees to `3e-17` at these points, `1e-14` from an edge
/// included), the identities to `1e-14`, the values those of `evaluate`.
#[test]
fn mean_value_3d_gradients_next_to_edges_down_to_1e_14() {
    let mut worst = Worst::default();
    for (v, f) in meshes() {
        let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        for t in f.iter().take(10) {
            let normal = triangle_normal(&v, t);
            for along in [0.5, 0.75, 0.95] {
                let on = v[t[0]] * along + v[t[1]] * (1.0 - along);
                let inward = (v[t[2]] - on).normalize();
                for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                    for side in [
                        normal + inward * 0.1,
                        normal - inward,
                        -normal * 0.3 + inward,
                    ] {
                        let x = on + side.normalize() * h;
                        let (_, reference) = mvc3d_reference(&v, &f, &x);
                        worst.check_with(&c, &v, &x, &reference, 1e-14, 1e-14);
                    }
                }
            }
        }
    }
    eprintln!(
        "MeanValue3d next to edges (1e-3 to 1e-14): gradients {:.1e}, identities {:.1e}",
        worst.reference, worst.identities
    );
}

#[test]
fn mean_value_3d_gradients_far_away() {
    let mut worst = Worst::default();
    let mut rng = Rng(19);
    for (v, f) in meshes() {
        let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        for _ in 0..10 {
            let u = rng.unit::<3>();
            for r in [1e2, 1e4, 1e6] {
                let x = v[0] + u * r;
                let (_, reference) = mvc3d_reference(&v, &f, &x);
                worst.check(&c, &v, &x, &reference, 1e-12);
            }
        }
    }
    eprintln!(
        "MeanValue3d far away (1e2 to 1e6): gradients {:.1e}, identities {:.1e}",
        worst.reference, worst.identities
    );
}

/// Floater–Hormann–Kós coordinates (`c = r^alpha`, integer `alpha`) of a convex polygon and
/// their gradients at `x`: `w_i = (c_{i+1} A_{i-1} + c_i B_i + c_{i-1} A_i) / (A_{i-1} A_i)`
/// (Eq. 3), every weight multiplied by the product of the smallest area and its smaller
/// neighbour (cancelled where they divide), so that nothing overflows next to a vertex.
fn fhk_reference(polygon: &[Point<f64, 2>], alpha: i32, x: &Point<f64, 2>) -> (Vec<f64>, Vec<f64>) {
    let n = polygon.len();
    let (d, inv) = differences(polygon, x);
    let spans = spans(polygon, inv);
    let half = DD::new(0.5);
    let c: Vec<Dual<2>> = d
        .iter()
        .map(|d| {
            let r = length(d);
            match alpha {
                0 => Dual::constant(DD::ONE),
                1 => r,
                _ => r * r,
            }
        })
        .collect();
    let cross = |a: &[Dual<2>; 2], b: &[Dual<2>; 2]| a[0] * b[1] - a[1] * b[0];
    let area: Vec<Dual<2>> = (0..n)
        .map(|i| cross(&d[i], &d[(i + 1) % n]).scale(half))
        .collect();
    let num: Vec<Dual<2>> = (0..n)
        .map(|i| {
            let (p, q) = ((i + n - 1) % n, (i + 1) % n);
            // B_i = [P_{i-1}, X, P_{i+1}] = (X - P_{i-1}) x (P_{i+1} - P_{i-1}) / 2, from the
            // nearer of the two (the same product), so that it keeps its digits next to it.
            let e = [spans[p][0] - spans[q][0], spans[p][1] - spans[q][1]];
            let near = if length(&d[q]).v < length(&d[p]).v {
                &d[q]
            } else {
                &d[p]
            };
            let b = (near[0].scale(e[1]) - near[1].scale(e[0])).scale(-half);
            c[q] * area[p] + c[i] * b + c[p] * area[i]
        })
        .collect();
    let m = (0..n)
        .min_by(|&a, &b| area[a].v.abs().partial_cmp(&area[b].v.abs()).unwrap())
        .unwrap();
    let (before, after) = ((m + n - 1) % n, (m + 1) % n);
    let m2 = if area[before].v.abs() < area[after].v.abs() {
        before
    } else {
        after
    };
    let w: Vec<Dual<2>> = (0..n)
        .map(|k| {
            let den = [(k + n - 1) % n, k];
            let mut v = num[k];
            for i in [m, m2] {
                if !den.contains(&i) {
                    v = v * area[i];
                }
            }
            for i in den {
                if i != m && i != m2 {
                    v = v / area[i];
                }
            }
            v
        })
        .collect();
    normalize(&w, total(&w, &d, &spans))
}

/// Convex polygons: a perturbed 9-gon with vertex 0 at the origin, a stretched hexagon.
fn convex_polygons() -> Vec<Vec<Point<f64, 2>>> {
    let nine = perturb(&regular_polygon(9, 1.0), &mut Rng(3), 0.05);
    let nine: Vec<Point<f64, 2>> = nine.iter().map(|p| p - nine[0]).collect();
    let hexagon: Vec<Point<f64, 2>> = regular_polygon(6, 1.0)
        .iter()
        .map(|p| Point::from([2.0 * p[0] + 0.3, p[1] - 0.1]))
        .collect();
    vec![nine, hexagon]
}

#[test]
fn floater_hormann_kos_gradients_match_the_reference_at_every_distance() {
    let (mut inside, mut edges, mut vertices) =
        (Worst::default(), Worst::default(), Worst::default());
    let mut rng = Rng(61);
    for v in convex_polygons() {
        let n = v.len();
        let centre = v.iter().sum::<Point<f64, 2>>() / n as f64;
        for alpha in [0, 1, 2] {
            let c = gbc::FloaterHormannKos::new(v.clone(), alpha as f64).unwrap();
            for _ in 0..50 {
                // Inside: a convex combination of the centre and a vertex.
                let k = (rng.uniform(0.0, n as f64) as usize).min(n - 1);
                let x = centre + (v[k] - centre) * rng.uniform(0.0, 0.95);
                let (_, reference) = fhk_reference(&v, alpha, &x);
                inside.check(&c, &v, &x, &reference, 1e-12);
            }
            for i in 0..n {
                for t in [0.5, 0.03] {
                    for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                        for x in next_to_edge(&v, i, t, h) {
                            let (_, reference) = fhk_reference(&v, alpha, &x);
                            edges.check(&c, &v, &x, &reference, 1e-12);
                        }
                    }
                }
            }
            for (k, p) in v.iter().enumerate() {
                let inward = (centre - p).normalize();
                let smallest = if p.amax() == 0.0 { 1e-100 } else { 1e-14 };
                for turn in [-0.3, 0.0, 0.25] {
                    let (s, co) = f64::sin_cos(turn);
                    let u = Point::from([
                        co * inward[0] - s * inward[1],
                        s * inward[0] + co * inward[1],
                    ]);
                    for r in [1e-2, 1e-5, 1e-8, 1e-12, 1e-14, 1e-50, 1e-100, 1e-300] {
                        let x = p + u * r;
                        if x == *p {
                            continue;
                        }
                        // Below 1e-100 against the reference at 1e-100 in the same direction
                        // (the gradient's limit along the ray, to about 1e-100).
                        let at = if r < smallest { p + u * smallest } else { x };
                        if r < smallest && p.amax() != 0.0 {
                            continue;
                        }
                        let (_, reference) = fhk_reference(&v, alpha, &at);
                        vertices.check(&c, &v, &x, &reference, 1e-12);
                    }
                }
                let _ = k;
            }
        }
    }
    eprintln!(
        "FloaterHormannKos (alpha 0, 1, 2): inside {:.1e} (identities {:.1e}); next to edges \
         (1e-3 to 1e-14) {:.1e} ({:.1e}); next to vertices (1e-2 to 1e-300) {:.1e} ({:.1e})",
        inside.reference,
        inside.identities,
        edges.reference,
        edges.identities,
        vertices.reference,
        vertices.identities
    );
}

/// The values of Floater–Hormann–Kós coordinates (alpha 0, 1, 2: Wachspress, mean value,
/// discrete harmonic; one point at a time and in a batch) against the reference's, on convex
/// polygons of 3, 4, 6, 9, 11 and 32 vertices (no group of four, one, and every remainder): at
/// random points inside, next to edges from inside (1e-3 to 1e-14: the block kernel's form
/// down to the robust form's threshold and beyond), next to vertices (1e-2 to 1e-14) and
/// outside (the robust form), the largest error relative to the largest coordinate (at least
/// 1): 1.5e-15 where the block kernel's forms hold (inside, next to edges and vertices), 2e-13
/// outside (the robust form, 9e-14 at worst). Wachspress and discrete harmonic coordinates take
/// sweeps of their own (the corners' areas over two areas; the cotangent form `s_{k-1} /
/// A2_{k-1} - t_k / A2_k`), the other members the numerators of Eq. 3, which the reference
/// takes for all. (With Eq. 3's numerators, discrete harmonic coordinates were off by 1.8e-15
/// next to edges and vertices, which fails here; the cotangent form by 7.8e-16.)
#[test]
fn floater_hormann_kos_values_match_the_reference() {
    let mut rng = Rng(47);
    let mut worst = [[0.0f64; 4]; 3];
    let mut polygons = convex_polygons();
    polygons.push(
        gbc::shapes::regular_polygon(11, 1.0)
            .iter()
            .map(|p| Point::from([1.5 * p[0] - 0.2, p[1] + 0.4]))
            .collect(),
    );
    polygons.push(gbc::shapes::regular_polygon(32, 2.0));
    polygons.push(vec![
        Point::from([0.0, 0.0]),
        Point::from([1.0, 0.1]),
        Point::from([0.3, 0.8]),
    ]);
    polygons.push(gbc::shapes::regular_polygon(4, 1.0));
    for v in polygons {
        let n = v.len();
        let centre = v.iter().sum::<Point<f64, 2>>() / n as f64;
        let mut points: Vec<(usize, Point<f64, 2>)> = Vec::new();
        for _ in 0..100 {
            let k = (rng.next_u64() % n as u64) as usize;
            let edge = v[k] + (v[(k + 1) % n] - v[k]) * rng.uniform(0.0, 1.0);
            points.push((0, centre + (edge - centre) * rng.uniform(0.0, 0.99)));
        }
        for i in 0..n {
            for t in [0.5, 0.03, 0.97] {
                for h in [1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                    let [a, b] = next_to_edge(&v, i, t, h);
                    let inside = if (a - centre).norm() < (b - centre).norm() {
                        a
                    } else {
                        b
                    };
                    points.push((1, inside));
                }
            }
        }
        for p in &v {
            let inward = (centre - p).normalize();
            for r in [1e-2, 1e-5, 1e-8, 1e-12, 1e-14] {
                points.push((2, p + inward * r));
            }
        }
        for _ in 0..40 {
            let x = centre + rng.unit::<2>() * rng.uniform(1.2, 3.0) * (v[0] - centre).norm();
            points.push((3, x));
        }
        let xs: Vec<Point<f64, 2>> = points.iter().map(|(_, x)| *x).collect();
        for (m, alpha) in [0, 1, 2].into_iter().enumerate() {
            let c = gbc::FloaterHormannKos::new(v.clone(), f64::from(alpha)).unwrap();
            let mut batch = vec![0.0; xs.len() * n];
            c.evaluate_rows(&xs, &mut Workspace::new(), &mut batch)
                .unwrap();
            for ((class, x), row) in points.iter().zip(batch.chunks(n)) {
                let l = match c.coordinates(x) {
                    Ok(l) => l,
                    // Outside, at a pole (where the sum of the weights vanishes).
                    Err(EvalError::Undefined) if *class == 3 => continue,
                    Err(e) => panic!("{e} at {x:?}"),
                };
                assert_eq!(row, &l[..], "a batch row differs from one point at {x:?}");
                let (reference, _) = fhk_reference(&v, alpha, x);
                let error = gradient_error(&l, &reference);
                let bound = if *class == 3 { 2e-13 } else { 1.5e-15 };
                assert!(
                    error < bound,
                    "alpha {alpha}: {error:e} at {x:?}:\n{l:?}\n{reference:?}"
                );
                worst[m][*class] = worst[m][*class].max(error);
            }
        }
    }
    for (alpha, w) in worst.iter().enumerate() {
        eprintln!(
            "FloaterHormannKos alpha {alpha} values: inside {:.1e}, next to edges {:.1e}, next \
             to vertices {:.1e}, outside {:.1e}",
            w[0], w[1], w[2], w[3]
        );
    }
}

#[test]
fn floater_hormann_kos_gradients_far_away() {
    let mut worst = Worst::default();
    let mut fast = 1.0f64;
    let mut rng = Rng(29);
    for v in convex_polygons() {
        for alpha in [0, 1, 2] {
            let c = gbc::FloaterHormannKos::new(v.clone(), alpha as f64).unwrap();
            for _ in 0..20 {
                let u = rng.unit::<2>();
                // The reference's numerators cancel like the distance squared (to 1e-16 of
                // them at 1e8 in double-double): against it to 1e4; with alpha = 1 (the mean
                // value coordinates of the convex polygon) against `mvc2d_reference` to 1e150.
                // In some directions the Wachspress and discrete harmonic coordinates grow
                // like the distance squared (W cancels like 1 / r; at 1e4 they are 5e6): the
                // problem's condition grows with them.
                for r in [1e2, 1e4, 1e6, 1e10, 1e30, 1e150] {
                    let x = v[0] + u * r;
                    if alpha == 1 {
                        let (_, reference) = mvc2d_reference(&v, &x);
                        worst.check(&c, &v, &x, &reference, 1e-12);
                    } else if r <= 1e4 {
                        let (l, reference) = fhk_reference(&v, alpha, &x);
                        // Where the coordinates grow faster than the distance, both bounds
                        // grow with them.
                        let growth = l.iter().fold(1.0f64, |m, l| m.max(l.abs() / r / 10.0));
                        worst.check_with(&c, &v, &x, &reference, 1e-12 * growth, 1e-13 * growth);
                        fast = fast.max(growth);
                    }
                }
                // Farther, where squares of the distances overflow: finite where `evaluate`
                // succeeds (with its values), its error where it does not (Wachspress and
                // discrete harmonic coordinates grow like the distance squared in some
                // directions, and overflow).
                for r in [1e160, 1e300] {
                    let x = v[0] + u * r;
                    match (with_gradients(&c, &x), c.coordinates(&x)) {
                        (Ok((l, g)), Ok(values)) => {
                            assert_eq!(l, values);
                            assert!(g.iter().all(|g| g.is_finite()), "{x:?}: {g:?}");
                        }
                        (Err(e), Err(f)) => assert_eq!(e, f, "{x:?}"),
                        (g, l) => panic!("alpha {alpha} at {x:?}: {g:?} but {l:?}"),
                    }
                }
            }
        }
    }
    eprintln!(
        "FloaterHormannKos far away (1e2 to 1e4; alpha = 1 to 1e150): gradients {:.1e}, \
         identities {:.1e} (tolerances times up to {fast:.1e}, the coordinates' growth beyond \
         10 r)",
        worst.reference, worst.identities
    );
}

#[test]
fn classic_gradients_on_the_boundary_are_errors() {
    let square: Vec<Point<f64, 2>> = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
        .map(Point::from)
        .to_vec();
    let c = gbc::FloaterHormannKos::wachspress(square.clone()).unwrap();
    for (x, facet) in [
        ([1.0, 0.0], 0),
        ([2.0, 0.5], 1),
        ([2.0, 1.0], 2),
        ([0.0, 0.25], 3),
    ] {
        assert_eq!(
            with_gradients(&c, &Point::from(x)).unwrap_err(),
            EvalError::OnBoundary { facet },
            "{x:?}"
        );
    }
    let (v, f) = dented_cube();
    let c = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
    for (i, t) in f.iter().enumerate() {
        let centre = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
        match with_gradients(&c, &centre) {
            Err(EvalError::OnBoundary { facet }) => assert_eq!(facet, i),
            other => panic!("triangle {i}: {other:?}"),
        }
    }
    assert!(matches!(
        with_gradients(&c, &v[2]),
        Err(EvalError::OnBoundary { .. })
    ));
}

#[test]
fn classic_gradient_batches_equal_single_points_bit_for_bit() {
    let mut rng = Rng(88);
    let v = convex_polygons().remove(1);
    let points: Vec<Point<f64, 2>> = (0..41).map(|_| rng.point::<2>(0.8)).collect();
    let fhk = gbc::FloaterHormannKos::mean_value(v.clone()).unwrap();
    batches_equal_single_points(&fhk, &points);
    let (m, f) = meshes().remove(0);
    let c = gbc::MeanValue3d::new(m, f).unwrap();
    let points: Vec<Point<f64, 3>> = (0..23).map(|_| rng.point::<3>(1.2)).collect();
    batches_equal_single_points(&c, &points);
}

/// Floater–Hormann–Kós batches (their gradient kernel, four points at a time) against one point
/// at a time, bit for bit, for alpha 0 (Wachspress), 1 (mean value), 2 (discrete harmonic)
/// and 0.5: points inside, next to an edge from inside (1e-10), next to vertices (1e-9), and
/// for alpha 1 and 2 outside and far away (the one-point path's far form).
#[test]
fn floater_hormann_kos_gradient_batches_equal_single_points_bit_for_bit() {
    let mut rng = Rng(21);
    for v in convex_polygons() {
        let centre = v.iter().fold(Point::<f64, 2>::zeros(), |c, p| c + p) / v.len() as f64;
        for alpha in [0.0, 1.0, 2.0, 0.5] {
            let c = gbc::FloaterHormannKos::new(v.clone(), alpha).unwrap();
            let mut points: Vec<Point<f64, 2>> = (0..61)
                .map(|_| {
                    let t = rng.uniform(0.0, 0.95);
                    let k = (rng.next_u64() % v.len() as u64) as usize;
                    let s = rng.uniform(0.0, 1.0);
                    let edge = v[k] + (v[(k + 1) % v.len()] - v[k]) * s;
                    centre + (edge - centre) * t
                })
                .collect();
            for k in 0..v.len() {
                let inward = (centre - v[k]).normalize();
                points.push(v[k] + inward * 1e-9);
                let e = v[(k + 1) % v.len()] - v[k];
                let normal = Point::from([-e[1], e[0]]).normalize();
                let mid = v[k] + e * 0.37;
                let inside = if normal.dot(&(centre - mid)) > 0.0 {
                    normal
                } else {
                    -normal
                };
                points.push(mid + inside * 1e-10);
                // Within the pull distance of a vertex at the origin (handed back by the
                // kernel).
                if v[k] == Point::<f64, 2>::zeros() {
                    points.push(inward * 1e-120);
                }
            }
            if alpha >= 1.0 {
                points.extend((0..9).map(|_| rng.point::<2>(3.0) + Point::from([4.0, 0.0])));
                points.push(Point::from([3e7, 1e8]));
            }
            batches_equal_single_points(&c, &points);
        }
    }
}

/// `MeanValue3d` in f32 against f64 at the same points, relative to max(1, |lambda|): 20 000
/// random points around the octahedron (one of them the worst of 200 000 before the feet of
/// the closed form were taken consistently, 870 units in the last place of f32 off) and
/// next to the lines of the dented cube's edges beyond their ends (off by 0.34 there).
#[test]
fn mean_value_3d_in_f32_is_as_accurate_as_f32_allows() {
    let mut rng = Rng(32);
    let (cube, cube_faces) = dented_cube();
    let mut worst = 0.0f64;
    // The octahedron, its triangles oriented alike (not as `octahedron()`).
    let octahedron: Vec<Point<f64, 3>> = [1.0, -1.0]
        .iter()
        .flat_map(|&s| (0..3).map(move |k| Point::from_fn(|c, _| if c == k { s } else { 0.0 })))
        .collect();
    let octants: Vec<[usize; 3]> = (0..8usize)
        .map(|m| {
            let signs = [m >> 2 & 1, m >> 1 & 1, m & 1];
            let mut t: [usize; 3] = std::array::from_fn(|a| a + 3 * signs[a]);
            if (signs[0] + signs[1] + signs[2]) % 2 == 1 {
                t.swap(0, 1);
            }
            t
        })
        .collect();
    for (v, f, random) in [(octahedron, octants, true), (cube, cube_faces, false)] {
        let c64 = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        let c32 = gbc::MeanValue3d::new(to_f32(&v), f.clone()).unwrap();
        let mut points: Vec<Point<f32, 3>> = Vec::new();
        if random {
            points.push(Point::from([-0.762, 0.238, 0.762]));
            points.extend((0..20_000).map(|_| rng.point::<3>(1.5).map(|c| c as f32)));
        } else {
            for t in &f {
                let (normal, _, _) = triangle_frame(&v, t);
                for (p, q) in triangle_edges(&v, t) {
                    for h in [1e-3, 1e-6, 1e-10, -1e-3, -1e-6, -1e-10] {
                        points.push((q + (q - p) * 0.5 + normal * h).map(|c| c as f32));
                    }
                }
            }
        }
        for x in points {
            let l32: Vec<f64> = c32
                .coordinates(&x)
                .unwrap()
                .iter()
                .map(|&c| c.into())
                .collect();
            let l64 = c64.coordinates(&x.map(f64::from)).unwrap();
            let error = gradient_error(&l32, &l64);
            assert!(error < 64.0 * f64::from(f32::EPSILON), "{error:e} at {x:?}");
            worst = worst.max(error);
        }
    }
    // (Measured: 23 units in the last place; before, 1.2e-4 in a coordinate of 0.145 at the
    // first point, about 1000.)
    eprintln!(
        "MeanValue3d in f32 against f64: {:.0} units in the last place",
        worst / f64::from(f32::EPSILON)
    );
}

/// `MeanValue3d`'s gradients in f32 against f64 at the same points, relative to max(1,
/// |gradient|), where the closed form's terms turn fastest with the foot: 1e-2 to 1e-4 from
/// the lines of the dented cube's edges beyond their ends and over its vertices, the cube
/// rotated and not.
#[test]
fn mean_value_3d_gradients_in_f32_next_to_edges_lines_and_over_vertices() {
    let (cube, f) = dented_cube();
    let mut worst = 0.0f64;
    for v in [cube, rotated_dented_cube().0] {
        let c64 = gbc::MeanValue3d::new(v.clone(), f.clone()).unwrap();
        let c32 = gbc::MeanValue3d::new(to_f32(&v), f.clone()).unwrap();
        for t in &f {
            let (normal, _, _) = triangle_frame(&v, t);
            for (p, q) in triangle_edges(&v, t) {
                for h in [1e-2, 1e-3, 1e-4] {
                    for x in [
                        q + (q - p) * 0.5 + normal * h,
                        q + (q - p) * 0.01 + normal * h,
                        p + normal * 0.3 + (q - p) * h,
                    ] {
                        let x32 = x.map(|c| c as f32);
                        let (_, g32) = with_gradients(&c32, &x32).unwrap();
                        let (_, g) = with_gradients(&c64, &x32.map(f64::from)).unwrap();
                        let g32: Vec<f64> = g32.iter().map(|&v| f64::from(v)).collect();
                        let error = gradient_error(&g32, &g);
                        assert!(
                            error < 256.0 * f64::from(f32::EPSILON),
                            "{error:e} at {x32:?}"
                        );
                        worst = worst.max(error);
                    }
                }
            }
        }
    }
    // (Measured: 40 units in the last place of f32.)
    eprintln!(
        "MeanValue3d gradients in f32 next to edges' lines and over vertices: {:.0} ulps",
        worst / f64::from(f32::EPSILON)
    );
}

#[test]
fn classic_gradients_in_f32() {
    let mut rng = Rng(14);
    let v = convex_polygons().remove(1);
    for alpha in [0.0, 1.0, 2.0] {
        let c64 = gbc::FloaterHormannKos::new(v.clone(), alpha).unwrap();
        let c32 = gbc::FloaterHormannKos::new(to_f32(&v), alpha as f32).unwrap();
        for _ in 0..50 {
            let x32 = rng.point::<2>(0.8).map(|c| c as f32);
            let (_, g) = with_gradients(&c64, &x32.map(f64::from)).unwrap();
            let (_, g32) = with_gradients(&c32, &x32).unwrap();
            let g32: Vec<f64> = g32.iter().map(|&v| f64::from(v)).collect();
            assert!(gradient_error(&g32, &g) < 1e-5, "{x32:?}");
        }
    }
    let (m, f) = meshes().remove(0);
    let c64 = gbc::MeanValue3d::new(m.clone(), f.clone()).unwrap();
    let c32 = gbc::MeanValue3d::new(to_f32(&m), f).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..30 {
        let x32 = rng.point::<3>(0.8).map(|c| c as f32);
        let (_, g) = with_gradients(&c64, &x32.map(f64::from)).unwrap();
        let (_, g32) = with_gradients(&c32, &x32).unwrap();
        let g32: Vec<f64> = g32.iter().map(|&v| f64::from(v)).collect();
        let error = gradient_error(&g32, &g);
        assert!(error < 1e-3, "{x32:?}: {error:e}");
        worst = worst.max(error);
    }
    eprintln!("MeanValue3d in f32 against f64: {worst:.1e}");
}
