//! The weight function `c_p(X)` of the family, as the user gives it ([`Weighting`]) and as the
//! evaluation uses it ([`PairC`], classified once at construction).

use crate::error::EvalError;
use crate::power::Power;
use crate::{Point, Real};
use std::fmt;
use std::sync::Arc;

/// A user weight function `c`: called with the pair's index in
/// [`ControlShape::pairs`](crate::ControlShape::pairs) and the query point; must return a finite
/// positive value.
pub type PairWeightFn<T, const N: usize> = dyn Fn(usize, &Point<T, N>) -> T + Send + Sync;

/// A user weight function `c` with its gradient: called with the pair's index in
/// [`ControlShape::pairs`](crate::ControlShape::pairs) and the query point; returns `c` (finite,
/// positive) and `grad c` at that point.
pub type PairWeightGradientFn<T, const N: usize> =
    dyn Fn(usize, &Point<T, N>) -> (T, Point<T, N>) + Send + Sync;

/// The positive function `c_p(X)` that scales each pair's contribution.
#[derive(Clone)]
pub enum Weighting<T: Real, const N: usize> {
    /// `c = 1` (the paper's default; the analogue of Wachspress coordinates).
    Unit,
    /// `c = |X - centre of the pair's ridge|^alpha`. In 2D the ridge is the corner vertex `P_i`,
    /// so this is the paper's `|P_i - X|^alpha` (`alpha = 1` is the analogue of mean value
    /// coordinates).
    RidgeDistance {
        /// The exponent (any finite real).
        alpha: T,
    },
    /// Any user function of the pair and the point.
    Custom(Arc<PairWeightFn<T, N>>),
    /// Any user function of the pair and the point, with its gradient (so that the coordinates'
    /// gradients can be computed).
    CustomWithGradient(Arc<PairWeightGradientFn<T, N>>),
}

impl<T: Real, const N: usize> fmt::Debug for Weighting<T, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Weighting::Unit => write!(f, "Unit"),
            Weighting::RidgeDistance { alpha } => write!(f, "RidgeDistance {{ alpha: {alpha:?} }}"),
            Weighting::Custom(_) => write!(f, "Custom(..)"),
            Weighting::CustomWithGradient(_) => write!(f, "CustomWithGradient(..)"),
        }
    }
}

impl<T: Real, const N: usize> Weighting<T, N> {
    /// `c = |X - centre of the ridge|^alpha`.
    pub fn ridge_distance(alpha: T) -> Self {
        Weighting::RidgeDistance { alpha }
    }
    /// `c` given by a closure of the pair index and the point.
    pub fn custom(f: impl Fn(usize, &Point<T, N>) -> T + Send + Sync + 'static) -> Self {
        Weighting::Custom(Arc::new(f))
    }
    /// `c` given by a closure of the pair index and the point that returns `c` and its
    /// gradient `grad c` (needed for the coordinates' gradients).
    pub fn custom_with_gradient(
        f: impl Fn(usize, &Point<T, N>) -> (T, Point<T, N>) + Send + Sync + 'static,
    ) -> Self {
        Weighting::CustomWithGradient(Arc::new(f))
    }
}

/// The weight function as the evaluation sees it: a constant, a power of the distance to the
/// ridge's centre (the exponent classified, never zero), or the user's function.
#[derive(Clone)]
pub(crate) enum PairC<T: Real, const N: usize> {
    /// `c = 1` (also `RidgeDistance` with `alpha = 0`).
    Unit,
    /// `c = |X - ridge centre|^alpha`, `alpha != 0`.
    Distance(Power<T>),
    /// The user's function.
    Custom(Arc<PairWeightFn<T, N>>),
    /// The user's function with its gradient.
    CustomWithGradient(Arc<PairWeightGradientFn<T, N>>),
}

impl<T: Real, const N: usize> fmt::Debug for PairC<T, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PairC::Unit => write!(f, "Unit"),
            PairC::Distance(power) => write!(f, "Distance({power:?})"),
            PairC::Custom(_) => write!(f, "Custom(..)"),
            PairC::CustomWithGradient(_) => write!(f, "CustomWithGradient(..)"),
        }
    }
}

impl<T: Real, const N: usize> PairC<T, N> {
    /// The classification of `weighting`.
    pub(crate) fn of(weighting: &Weighting<T, N>) -> Self {
        match weighting {
            Weighting::Unit => PairC::Unit,
            Weighting::RidgeDistance { alpha } => match Power::alpha(*alpha) {
                Power::Zero => PairC::Unit,
                power => PairC::Distance(power),
            },
            Weighting::Custom(f) => PairC::Custom(f.clone()),
            Weighting::CustomWithGradient(f) => PairC::CustomWithGradient(f.clone()),
        }
    }

    /// The user's `c` of the shape's pair `pair` at `x` (`None` for the built-in choices):
    /// `Err` with the pair unless it is finite and positive.
    pub(crate) fn custom(&self, pair: usize, x: &Point<T, N>) -> Option<Result<T, EvalError>> {
        let c = match self {
            PairC::Custom(f) => f(pair, x),
            PairC::CustomWithGradient(f) => f(pair, x).0,
            _ => return None,
        };
        Some(if c.is_finite() && c > T::zero() {
            Ok(c)
        } else {
            Err(EvalError::InvalidWeight { pair })
        })
    }

    /// The exponent of the ridge distance, if `c` is one.
    pub(crate) fn distance_power(&self) -> Option<Power<T>> {
        match self {
            PairC::Distance(power) => Some(*power),
            _ => None,
        }
    }
}
