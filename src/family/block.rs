//! The generic (any N) evaluation of the family for [`LANES`] query points at once.
//!
//! The same passes as the one-point path ([`super::eval`]) — vertex differences, one distance
//! per ridge, `h` and `d` per facet, then one sweep over the pairs — through the same formulas
//! ([`super::formulas`]) with every per-point quantity held for `LANES` points side by side, so
//! each index, normal and cofactor is loaded once per block and the square roots and divisions
//! run `LANES` wide. The rows are equal bit for bit to one-point evaluations. A lane that needs
//! anything else — a point at a vertex or on a facet, weights that leave the range of the
//! rescaled evaluation, a custom `c` that fails — is reported to the caller, who evaluates that
//! point alone.

use super::formulas::{
    accumulate_pair, builtin_c, centre_distance, centre_reference, facet_height_and_d, pair_weight,
    ridge_distance, smallest_product,
};
use super::weighting::PairC;
use super::YanSchaefer;
use crate::kernel::{self, BlockKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::{Mask, Num};
use crate::tolerance::largest_finite;
use crate::{Point, Real};

impl<T: Real, const N: usize> BlockKernel<T, N> for YanSchaefer<T, N> {
    fn block_scratch_len(&self) -> usize {
        let g = &self.geometry;
        let v = self.shape.vertices().len();
        v * N + 2 * g.ridges.len() + 2 * g.facets.len() + v
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [Lanes<T>],
    ) -> u32 {
        let g = &self.geometry;
        let nv = self.shape.vertices().len();
        let (nr, nf) = (g.ridges.len(), g.facets.len());
        let redo = kernel::unusable_lanes(x, &rows, nv);
        if redo == ALL_LANES || scratch.len() != self.block_scratch_len() {
            return ALL_LANES;
        }
        let (diffs, rest) = scratch.split_at_mut(nv * N);
        let (diffs, _) = diffs.as_chunks_mut::<N>();
        let (rho, rest) = rest.split_at_mut(nr);
        let (centre, rest) = rest.split_at_mut(nr);
        let (heights, rest) = rest.split_at_mut(nf);
        let (dvals, acc) = rest.split_at_mut(nf);

        // X - P, scaled; a lane at a vertex is evaluated alone.
        let mut at_vertex = LaneMask::splat(false);
        for (d, v) in diffs.iter_mut().zip(self.shape.vertices()) {
            let mut zero = LaneMask::splat(true);
            for (c, dc) in d.iter_mut().enumerate() {
                *dc = Lanes(std::array::from_fn(|i| (x[i][c] - v[c]) * self.inv_scale));
                zero = zero & dc.eq(Lanes::zero());
            }
            at_vertex = at_vertex | zero;
        }
        let diffs = &*diffs;

        // One distance per ridge (to its affine hull, and to its centroid if c needs it).
        for (r, out) in g.ridges.iter().zip(rho.iter_mut()) {
            *out = ridge_distance(r, &diffs[r.origin]);
        }
        if self.c.distance_power().is_some() {
            for ((r, out), rh) in g.ridges.iter().zip(centre.iter_mut()).zip(rho.iter()) {
                *out = centre_distance(r, &diffs[r.origin], *rh);
            }
        }

        // Per facet: its height h and d (cancellation-free), and the smallest d.
        let largest = largest_finite::<T>();
        let mut dmin = Lanes::splat(largest);
        for ((f, h_out), d_out) in g
            .facets
            .iter()
            .zip(heights.iter_mut())
            .zip(dvals.iter_mut())
        {
            let (h, d) = facet_height_and_d(f, |v| &diffs[v], |r| rho[r]);
            (*h_out, *d_out) = (h, d);
            dmin = dmin.min(d);
        }
        let mut redo = redo | (at_vertex | dmin.le(Lanes::splat(self.on_facet))).bits();
        if redo == ALL_LANES {
            return redo;
        }

        // The weights: rescaled by the smallest d1 d2 (and, for c = r^alpha, the extreme r).
        let c_ref = centre_reference(&self.c, &g.pairs, |r| centre[r], largest);
        let qmin = smallest_product(&g.pairs, |f| dvals[f], largest);
        acc.iter_mut().for_each(|a| *a = Lanes::zero());
        let mut total = Lanes::zero();
        let mut failed = 0u32;
        for p in &g.pairs {
            let c = builtin_c(&self.c, centre[p.ridge], c_ref).unwrap_or_else(|| {
                let PairC::Custom(f) = &self.c else {
                    return Lanes::one();
                };
                Lanes(std::array::from_fn(|i| {
                    let c = f(p.source, &x[i]);
                    if c.is_finite() && c > T::zero() {
                        c
                    } else {
                        failed |= 1 << i;
                        T::one()
                    }
                }))
            });
            let w = pair_weight(
                c,
                self.fall_off,
                qmin,
                dvals[p.facets[0]],
                dvals[p.facets[1]],
            );
            total = total + accumulate_pair(p, w, |f| heights[f], &diffs[p.apex[0]], acc);
        }
        redo |= failed;

        // Normalize, as the one-point path does.
        let usable = !LaneMask::from_bits(redo) & total.gt(Lanes::zero()) & total.is_finite();
        redo | kernel::write_rows(rows, acc, total, usable, |a, inv, _| a * inv)
    }
}
