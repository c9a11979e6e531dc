//! The 2D kernel for any shape (open polylines, skeletons, graphs) for [`LANES`] points at
//! once: [`Planar::evaluate`]'s passes with a value per lane, through the same formulas, so
//! every row equals the one-point evaluation bit for bit. Lanes on a segment, whose weights
//! leave the safe range, or not finite, are handed back.

use super::formulas::{corner, offset, segment};
use super::{Offsets, Planar};
use crate::kernel::{self, BlockKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::{Mask, Num};
use crate::{Point, Real};

impl<T: Real, const N: usize> BlockKernel<T, N> for Planar<T> {
    fn block_scratch_len(&self) -> usize {
        4 * self.px.len() + 2 * self.segments.len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        p: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [Lanes<T>],
    ) -> u32 {
        let nv = self.px.len();
        let ns = self.segments.len();
        if N != 2 || scratch.len() != BlockKernel::<T, N>::block_scratch_len(self) {
            return ALL_LANES;
        }
        let inv_scale = self.params.inv_scale;
        let xs = Lanes(std::array::from_fn(|i| p[i][0] * inv_scale));
        let ys = Lanes(std::array::from_fn(|i| p[i][1] * inv_scale));
        let mut redo = 0u32;
        for (i, row) in rows.iter().enumerate() {
            if !xs.0[i].is_finite() || !ys.0[i].is_finite() || row.len() != nv {
                redo |= 1 << i;
            }
        }
        if redo == ALL_LANES {
            return redo;
        }
        let (dx, rest) = scratch.split_at_mut(nv);
        let (dy, rest) = rest.split_at_mut(nv);
        let (r, rest) = rest.split_at_mut(nv);
        let (inv_d, rest) = rest.split_at_mut(ns);
        let (area2, acc) = rest.split_at_mut(ns);
        for (i, (px, py)) in self.px.iter().zip(&self.py).enumerate() {
            let o = offset(xs, ys, *px, *py);
            (dx[i], dy[i], r[i]) = (o.x, o.y, o.r);
        }
        let at = Offsets {
            x: &*dx,
            y: &*dy,
            r: &*r,
        };
        let mut on = LaneMask::splat(false);
        for (k, sg) in self.segments.iter().enumerate() {
            let terms = segment(at.at(sg.s), at.at(sg.t), sg.ex, sg.ey, sg.len);
            on = on | terms.on(self.params.on_facet);
            (inv_d[k], area2[k]) = (terms.inv_d(), terms.a2);
        }
        acc.iter_mut().for_each(|a| *a = Lanes::zero());
        let mut total = Lanes::zero();
        for c in &self.corners {
            let w = self.params.weight.apply(inv_d[c.f1], inv_d[c.f2], r[c.r]);
            let terms = corner(&c.data, w, area2[c.f1], area2[c.f2], at.at(c.a));
            acc[c.a] = acc[c.a] + terms.to_a;
            acc[c.b] = acc[c.b] + terms.to_b;
            acc[c.r] = acc[c.r] + terms.to_r;
            total = total + terms.to_w;
        }
        // Normalize, as Planar::evaluate does.
        let tiny = Lanes::splat(self.params.tiny);
        let usable = !(on | LaneMask::from_bits(redo)) & total.is_finite() & total.gt(tiny);
        redo | kernel::write_rows(rows, acc, total, usable, |a, inv, _| a * inv)
    }
}
