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

use super::build::Pair;
use super::formulas::{builtin_c, pair_weight};
use super::passes::{PairWeights, PointData};
use super::weighting::PairC;
use super::YanSchaefer;
use crate::kernel::{self, BlockKernel};
use crate::lanes::{LaneMask, Lanes, ALL_LANES, LANES};
use crate::num::Num;
use crate::power::Power;
use crate::{Point, Real};

impl<T: Real, const N: usize> BlockKernel<T, N> for YanSchaefer<T, N> {
    /// (Its loops over ridges, facets and pairs keep many values live: they gain from
    /// AVX-512's 32 registers, see [`kernel::arch`].)
    const AVX512: bool = true;

    fn block_scratch_len(&self) -> usize {
        self.point_data_len() + self.shape.vertices().len()
    }

    #[inline(always)]
    fn evaluate_block(
        &self,
        x: &[Point<T, N>; LANES],
        rows: [&mut [T]; LANES],
        scratch: &mut [Lanes<T>],
    ) -> u32 {
        let nv = self.shape.vertices().len();
        let redo = kernel::unusable_lanes(x, &rows, nv);
        if redo == ALL_LANES || scratch.len() != self.block_scratch_len() {
            return ALL_LANES;
        }
        let (mut s, acc) = self.point_data(scratch);
        // A lane at a vertex, on a facet or next to one (where the one-point path measures
        // from the nearest vertices) is evaluated alone.
        let coords = std::array::from_fn(|c| Lanes(x.map(|p| p[c])));
        let (at_vertex, dmin) = self.per_point(coords, &mut s, T::one());
        let redo = redo
            | self.far_lanes(x)
            | (at_vertex | dmin.le(Lanes::splat(self.local_origins))).bits();
        if redo == ALL_LANES {
            return redo;
        }
        // The weights: rescaled by the smallest d1 d2 (and, for c = r^alpha, the extreme r).
        let (c_ref, qmin) = self.rescaling(&s);
        let omega = BlockWeights {
            coords: self,
            centre: s.centre,
            d: s.d,
            c_ref,
            qmin,
            x,
            unit_c: false,
            beta: self.fall_off,
            failed: 0,
        };
        // The sweep compiled once for each common weight (c = 1; beta = 1, 2), so the loop over
        // the pairs does not branch on them (the one-point path computes the same products).
        let unit_c = matches!(self.c, PairC::Unit);
        let (total, failed) = match (unit_c, self.fall_off) {
            (true, Power::One) => self.sweep_block(&s, omega.with(true, Power::One), acc),
            (true, Power::Two) => self.sweep_block(&s, omega.with(true, Power::Two), acc),
            (false, Power::One) => self.sweep_block(&s, omega.with(false, Power::One), acc),
            (false, Power::Two) => self.sweep_block(&s, omega.with(false, Power::Two), acc),
            (unit, beta) => self.sweep_block(&s, omega.with(unit, beta), acc),
        };
        let redo = redo | failed;
        // Normalize, as the one-point path does.
        let usable = !LaneMask::from_bits(redo) & total.gt(Lanes::zero()) & total.is_finite();
        redo | kernel::write_rows::<T, LANES, { kernel::LANE_BY_LANE }>(
            rows,
            acc,
            total,
            usable,
            |a, inv, _| a * inv,
        )
    }
}

/// The block kernel's pair weights: the rescaled `omega` of the one-point path, per lane.
struct BlockWeights<'a, T: Real, const N: usize> {
    coords: &'a YanSchaefer<T, N>,
    centre: &'a [Lanes<T>],
    d: &'a [Lanes<T>],
    c_ref: Lanes<T>,
    qmin: Lanes<T>,
    x: &'a [Point<T, N>; LANES],
    /// Whether `c = 1` (known at compile time in the sweeps of [`YanSchaefer::sweep_block`]).
    unit_c: bool,
    /// The fall-off exponent (the shape's, as a constant in those sweeps).
    beta: Power<T>,
    /// The lanes where a custom `c` failed.
    failed: u32,
}

impl<'a, T: Real, const N: usize> BlockWeights<'a, T, N> {
    /// The same weights, with `c = 1` known (`unit_c`) and `beta` given as a constant.
    #[inline(always)]
    fn with(self, unit_c: bool, beta: Power<T>) -> Self {
        Self {
            unit_c,
            beta,
            ..self
        }
    }
}

impl<T: Real, const N: usize> PairWeights<T, N, Lanes<T>> for BlockWeights<'_, T, N> {
    #[inline(always)]
    fn weight(&mut self, _: usize, p: &Pair<T, N>) -> Lanes<T> {
        let ys = self.coords;
        let c = if self.unit_c {
            Lanes::one()
        } else {
            match builtin_c(&ys.c, self.centre[p.ridge], self.c_ref) {
                Some(c) => c,
                None => {
                    let (c, failed) = ys.custom_c(p.source, self.x);
                    self.failed |= failed;
                    c
                }
            }
        };
        pair_weight(
            c,
            self.beta,
            self.qmin,
            self.d[p.facets[0]],
            self.d[p.facets[1]],
        )
    }
}

impl<T: Real, const N: usize> YanSchaefer<T, N> {
    /// [`Self::sweep`] with the block's weights; `(W, lanes where a custom c failed)`.
    #[inline(always)]
    fn sweep_block(
        &self,
        s: &PointData<'_, Lanes<T>, N>,
        mut omega: BlockWeights<'_, T, N>,
        acc: &mut [Lanes<T>],
    ) -> (Lanes<T>, u32) {
        let total = self.sweep(s, &mut omega, acc);
        (total, omega.failed)
    }

    /// The lanes (a bit mask) whose points the one-point path measures in a unit other than
    /// the shape's size ([`Self::far_factor`]).
    #[inline(always)]
    pub(super) fn far_lanes(&self, x: &[Point<T, N>; LANES]) -> u32 {
        x.iter().enumerate().fold(0, |m, (i, p)| {
            m | (u32::from(self.far_factor(p) != Ok(T::one())) << i)
        })
    }

    /// The user's `c` of the shape's pair `pair` at each lane's point, and the lanes where it is
    /// not finite and positive (evaluated alone, to report the error). Kept out of line: it
    /// calls the user's function once per lane, and the kernel's hot loops stay small.
    #[inline(never)]
    fn custom_c(&self, pair: usize, x: &[Point<T, N>; LANES]) -> (Lanes<T>, u32) {
        let mut failed = 0;
        let c = Lanes(std::array::from_fn(|i| match self.c.custom(pair, &x[i]) {
            Some(Ok(c)) => c,
            _ => {
                failed |= 1 << i;
                T::one()
            }
        }));
        (c, failed)
    }
}
