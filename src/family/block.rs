//! The generic (any N) evaluation of the family for [`LANES`] query points at once.
//!
//! The same passes as the one-point path — vertex differences, one distance per ridge, `h` and
//! `d` per facet, then one sweep over the pairs — with every per-point quantity held for
//! `LANES` points side by side, so each index, normal and cofactor is loaded once per block and
//! the square roots and divisions run `LANES` wide. Every lane performs the operations of
//! [`YanSchaefer::evaluate`] in the same order (the dot products in index order, the sums pair
//! by pair), so the rows are equal bit for bit to one-point evaluations. A lane that needs
//! anything else — a point at a vertex or on a facet, weights that leave the range of the
//! rescaled evaluation, a custom `c` that fails — is reported to the caller, who evaluates that
//! point alone.

use super::{Exponent, Weighting, YanSchaefer};
use crate::lanes::{self, BlockKernel, Lanes, LANES};
use crate::{cast, Point, Real};

/// `sum a[i] * b[i]` in index order, for a vector given per lane.
#[inline(always)]
fn dot<T: Real, const N: usize>(a: &Point<T, N>, b: &[[T; LANES]]) -> Lanes<T> {
    let mut s = Lanes::splat(T::zero());
    for (a, b) in a.iter().zip(b) {
        s = s + Lanes::splat(*a) * Lanes(*b);
    }
    s
}

/// The generic path for [`LANES`] points at once.
impl<T: Real, const N: usize> BlockKernel<T, N> for YanSchaefer<T, N> {
    fn block_scratch_len(&self) -> usize {
        let (v, r, f) = (
            self.shape.vertices().len(),
            self.ridges.len(),
            self.facets.len(),
        );
        v * N + 2 * r + 2 * f + v
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [[T; LANES]],
    ) -> u32 {
        let nv = self.shape.vertices().len();
        let (nr, nf) = (self.ridges.len(), self.facets.len());
        let mut redo = lanes::unusable_lanes(x, &rows, nv);
        if redo == (1 << LANES) - 1 || scratch.len() != self.block_scratch_len() {
            return (1 << LANES) - 1;
        }
        let (diffs, rest) = scratch.split_at_mut(nv * N);
        let (rho, rest) = rest.split_at_mut(nr);
        let (centre, rest) = rest.split_at_mut(nr);
        let (heights, rest) = rest.split_at_mut(nf);
        let (dvals, acc) = rest.split_at_mut(nf);

        // X - P, scaled; a lane at a vertex is evaluated alone.
        let mut at_vertex = [false; LANES];
        for (d, v) in diffs.chunks_exact_mut(N).zip(self.shape.vertices()) {
            let mut zero = [true; LANES];
            for (c, dc) in d.iter_mut().enumerate() {
                *dc = std::array::from_fn(|i| (x[i][c] - v[c]) * self.inv_scale);
                for (z, value) in zero.iter_mut().zip(dc.iter()) {
                    *z &= *value == T::zero();
                }
            }
            for (a, z) in at_vertex.iter_mut().zip(zero) {
                *a |= z;
            }
        }
        let diff = |v: usize| &diffs[v * N..(v + 1) * N];

        // One distance per ridge (to its affine hull, and to its centroid if c needs it).
        for (r, out) in self.ridges.iter().zip(rho.iter_mut()) {
            let d = diff(r.origin);
            let s1 = dot(&r.across[0], d);
            let s2 = dot(&r.across[1], d);
            *out = (s1 * s1 + s2 * s2).sqrt().0;
        }
        let alpha = match self.weighting {
            Weighting::RidgeDistance { alpha } if alpha != T::zero() => Some(alpha),
            _ => None,
        };
        if alpha.is_some() {
            for ((r, out), rh) in self.ridges.iter().zip(centre.iter_mut()).zip(rho.iter()) {
                *out = if N == 2 {
                    *rh
                } else {
                    let d = diff(r.origin);
                    let mut s = Lanes::splat(T::zero());
                    for (c, dc) in d.iter().enumerate() {
                        let e = Lanes(*dc) - Lanes::splat(r.centre_offset[c]);
                        s = s + e * e;
                    }
                    s.sqrt().0
                };
            }
        }

        // Per facet: its height h and d (cancellation-free), and the smallest d.
        let mut dmin = Lanes::splat(T::max_value().unwrap_or(T::one() / T::default_epsilon()));
        for ((f, h_out), d_out) in self
            .facets
            .iter()
            .zip(heights.iter_mut())
            .zip(dvals.iter_mut())
        {
            let h = dot(&f.normal, diff(f.vertices[0]));
            let mut d = Lanes::splat(T::zero());
            for face in &f.faces {
                let u = dot(&face.inward, diff(face.reference));
                let r = Lanes(rho[face.ridge]);
                let g = Lanes::select_positive(u, h * h / (r + u), r - u);
                d = d + Lanes::splat(face.k) * g;
            }
            *h_out = h.0;
            *d_out = d.0;
            dmin = dmin.min(d);
        }
        for (i, (at, d)) in at_vertex.iter().zip(dmin.0).enumerate() {
            if *at || d <= self.on_facet {
                redo |= 1 << i;
            }
        }
        if redo == (1 << LANES) - 1 {
            return redo;
        }

        // The weights: rescaled by the smallest d1 d2 (and, for c = r^alpha, the extreme r).
        let c_ref = match alpha {
            Some(alpha) => {
                let mut m = Lanes::splat(if alpha > T::zero() {
                    T::zero()
                } else {
                    T::max_value().unwrap_or(T::one())
                });
                for p in &self.pairs {
                    let c = Lanes(centre[p.ridge]);
                    m = if alpha > T::zero() {
                        m.zip(c, |m, c| m.max(c))
                    } else {
                        m.min(c)
                    };
                }
                m
            }
            None => Lanes::splat(T::one()),
        };
        let mut qmin = Lanes::splat(T::max_value().unwrap_or(T::one()));
        for p in &self.pairs {
            qmin = qmin.min(Lanes(dvals[p.facets[0]]) * Lanes(dvals[p.facets[1]]));
        }

        acc.iter_mut().for_each(|a| *a = [T::zero(); LANES]);
        let mut total = Lanes::splat(T::zero());
        let mut failed = [false; LANES];
        let two = cast::<T>(2.0);
        for p in &self.pairs {
            let c = match &self.weighting {
                Weighting::Unit => Lanes::splat(T::one()),
                Weighting::RidgeDistance { alpha } => {
                    let ratio = Lanes(centre[p.ridge]) / c_ref;
                    if *alpha == T::zero() {
                        Lanes::splat(T::one())
                    } else if *alpha == T::one() {
                        ratio
                    } else if *alpha == two {
                        ratio * ratio
                    } else {
                        ratio.map(|r| r.powf(*alpha))
                    }
                }
                Weighting::Custom(f) => Lanes(std::array::from_fn(|i| {
                    let c = f(p.source, &x[i]);
                    if c.is_finite() && c > T::zero() {
                        c
                    } else {
                        failed[i] = true;
                        T::one()
                    }
                })),
            };
            let t = qmin / (Lanes(dvals[p.facets[0]]) * Lanes(dvals[p.facets[1]]));
            let w = c * match self.exponent {
                Exponent::One => t,
                Exponent::Two => t * t,
                Exponent::Integer(k) => t.map(|t| t.powi(k)),
                Exponent::Real => t.map(|t| t.powf(self.beta)),
            };
            // A zero weight leaves everything as it is (the one-point path skips the pair).
            let add = |to: &mut [T; LANES], term: Lanes<T>| {
                *to = Lanes::select_zero(w, Lanes(*to), Lanes(*to) + term).0;
            };
            let term = w * Lanes::splat(p.apex_coef[0]) * Lanes(heights[p.facets[1]]);
            add(&mut acc[p.apex[0]], term);
            let term = w * Lanes::splat(p.apex_coef[1]) * Lanes(heights[p.facets[0]]);
            add(&mut acc[p.apex[1]], term);
            let da = diff(p.apex[0]);
            for j in 0..N - 1 {
                let term = w * dot(&p.gradients[j], da);
                add(&mut acc[p.ridge_vertices[j]], term);
            }
            // (W needs no such care: it is +0 or positive, and w = 0 adds +0.)
            total = total + w * Lanes::splat(p.volume_weight);
        }

        // Normalize, as the one-point path does.
        let usable = std::array::from_fn(|i| {
            let total = total.0[i];
            redo & (1 << i) == 0 && !failed[i] && total > T::zero() && total.is_finite()
        });
        redo | lanes::write_rows(rows, acc, total, usable, |a, inv, _| a * inv)
    }
}

#[cfg(test)]
mod tests {
    use crate::lanes::{BlockKernel, LANES};
    use crate::{shapes, ControlShape, Point, Weighting, YanSchaefer};

    /// Runs `kernel` on four ordinary points (off the boundary and the poles) and returns the lanes it hands
    /// back: none, or the block kernels would silently do nothing (and batches lose their
    /// speed, not their results).
    fn handed_back<const N: usize>(
        kernel: &impl BlockKernel<f64, N>,
        n: usize,
        x: [Point<f64, N>; LANES],
    ) -> u32 {
        let mut rows = vec![0.0; LANES * n];
        let mut scratch = vec![[0.0; LANES]; kernel.block_scratch_len()];
        let mut split = rows.chunks_exact_mut(n);
        let rows = std::array::from_fn(|_| split.next().unwrap());
        kernel.evaluate_block(&x, rows, &mut scratch)
    }

    #[test]
    fn block_kernels_take_ordinary_points() {
        let x2 = [[0.1, 0.2], [-0.3, 0.05], [2.0, 1.0], [0.0, -0.6]].map(Point::from);
        let polygon = ControlShape::polygon(shapes::regular_polygon(12, 1.0)).unwrap();
        let ring = YanSchaefer::standard(polygon.clone()).unwrap();
        assert_eq!(handed_back(ring.ring.as_ref().unwrap(), 12, x2), 0);
        let open = ControlShape::polyline(shapes::regular_polygon(12, 1.0)).unwrap();
        let planar = YanSchaefer::standard(open).unwrap();
        assert!(planar.ring.is_none());
        assert_eq!(handed_back(planar.planar.as_ref().unwrap(), 12, x2), 0);
        let generic = YanSchaefer::new(polygon, 3.0, Weighting::Unit).unwrap();
        assert!(generic.planar.is_none());
        assert_eq!(handed_back(&generic, 12, x2), 0);
        let (v, f) = shapes::icosphere::<f64>(1);
        let sphere = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
        let x3 = [
            [0.1, 0.2, 0.3],
            [-0.3, 0.05, 0.0],
            [2.0, 1.0, -1.0],
            [0.0, -0.6, 0.1],
        ];
        assert_eq!(handed_back(&sphere, 42, x3.map(Point::from)), 0);
        let mean_value = crate::MeanValue2d::new(shapes::regular_polygon(12, 1.0)).unwrap();
        assert_eq!(handed_back(&mean_value, 12, x2), 0);
        for alpha in [0.0, 1.0, 2.0] {
            let fhk = crate::FloaterHormannKos::new(shapes::regular_polygon(12, 1.0), alpha);
            let x_inside = [[0.1, 0.2], [-0.3, 0.05], [0.5, -0.5], [0.0, -0.6]].map(Point::from);
            assert_eq!(handed_back(&fhk.unwrap(), 12, x_inside), 0);
        }
    }
}
