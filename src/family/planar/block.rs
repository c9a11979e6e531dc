//! The 2D kernel for any shape (open polylines, skeletons, graphs) for [`LANES`] points at
//! once: [`Planar::evaluate`]'s passes (the same generic functions) with a value per lane, so
//! every row equals the one-point evaluation bit for bit. Lanes on a segment, whose weights
//! leave the safe range, or not finite, are handed back.

use super::{Corners, Offsets, Planar};
use crate::kernel::{self, BlockKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::Num;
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
        let (xs, ys, mut redo) = self.params.scaled_lanes(p);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != nv {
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
        self.offsets(xs, ys, [&mut *dx, &mut *dy, &mut *r]);
        let at = Offsets { x: dx, y: dy, r };
        let on = self.segments::<_, super::formulas::Values>(at, inv_d, area2);
        let total = self.params.weight.dispatch(Corners {
            planar: self,
            at,
            inv_d,
            area2,
            acc: &mut *acc,
        });
        // Normalize, as Planar::evaluate does.
        let tiny = Lanes::splat(self.params.tiny);
        let usable = !(on | LaneMask::from_bits(redo)) & total.is_finite() & total.gt(tiny);
        redo | kernel::write_rows::<T, LANES, { kernel::LANE_BY_LANE }>(
            rows,
            acc,
            total,
            usable,
            |a, inv, _| a * inv,
        )
    }
}
