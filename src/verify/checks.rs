//! Identity checks on a user's shape and points: the worst residual and where it occurs.

use super::dd::DoubleDouble;
use super::literal::{crate_weights, kappa, measured_dihedral_sine, Literal};
use crate::error::EvalError;
use crate::simplex::kappa_free_sine;
use crate::{BarycentricCoordinates, ControlShape, Point, Real, Workspace, YanSchaefer};
use std::fmt;

/// Which identity a [`Report`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Identity {
    /// `sum_v lambda_v(x) = 1`.
    PartitionOfUnity,
    /// `sum_v lambda_v(x) P_v = x`.
    LinearPrecision,
    /// The crate's `W` (the sum of [`BarycentricCoordinates::weights`]) equals the closed form
    /// `sum_p m_p c_p Vol(S_p)^2 |Vol(r_p)| / (|Vol(f_1)| |Vol(f_2)| (d_1 d_2)^beta)`.
    ClosedFormW,
    /// The crate's coordinates equal the paper's literal formulas in double-double.
    LiteralFormulas,
    /// The crate's coordinates equal the blend `sum_p mu_p b_p / sum_p mu_p` of the pairs'
    /// simplex coordinates.
    Blend,
    /// `kappa_N` times the kappa-free sine is the sine of the dihedral angle, for every pair.
    LawOfSines,
    /// [`BarycentricCoordinates::evaluate_rows`] equals [`BarycentricCoordinates::evaluate`]
    /// point by point, bit for bit.
    BatchEqualsSingle,
}

impl fmt::Display for Identity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Identity::PartitionOfUnity => "partition of unity",
            Identity::LinearPrecision => "linear precision",
            Identity::ClosedFormW => "closed form of W",
            Identity::LiteralFormulas => "the paper's literal formulas (double-double)",
            Identity::Blend => "blend of simplex coordinates",
            Identity::LawOfSines => "law of sines (kappa_N)",
            Identity::BatchEqualsSingle => "batch equals single point (bit for bit)",
        })
    }
}

/// The outcome of a check: the largest residual over the points (or pairs) and where it
/// occurred. Each check documents how its residual is scaled.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The identity checked.
    pub identity: Identity,
    /// The largest residual (0 if nothing was checked).
    pub worst: f64,
    /// Index (into the points given) of the point with the largest residual.
    pub point: Option<usize>,
    /// The vertex (coordinate) at which the largest residual occurred, for per-vertex identities.
    pub vertex: Option<usize>,
    /// The pair (index into [`ControlShape::pairs`]) with the largest residual, for per-pair
    /// identities.
    pub pair: Option<usize>,
    /// How many points (or pairs) were checked.
    pub checked: usize,
    /// How many were skipped because the identity does not apply there (e.g. `W` on a facet,
    /// where it is infinite; flat pairs for the law of sines).
    pub skipped: usize,
}

impl Report {
    fn new(identity: Identity) -> Self {
        Self {
            identity,
            worst: 0.0,
            point: None,
            vertex: None,
            pair: None,
            checked: 0,
            skipped: 0,
        }
    }
    fn record(&mut self, residual: f64, point: Option<usize>, vertex: Option<usize>) {
        self.checked += 1;
        // The first residual, a larger one, or a NaN (the worst of all, and kept).
        let worse = self.point.is_none() || residual > self.worst || residual.is_nan();
        if worse && !self.worst.is_nan() {
            self.worst = residual;
            self.point = point;
            self.vertex = vertex;
        }
    }
    /// Whether the worst residual is at most `tolerance` (and not NaN).
    pub fn passes(&self, tolerance: f64) -> bool {
        self.worst <= tolerance
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: worst residual {:.2e}", self.identity, self.worst)?;
        if let Some(p) = self.point {
            write!(f, " at point {p}")?;
        }
        if let Some(v) = self.vertex {
            write!(f, " (vertex {v})")?;
        }
        if let Some(p) = self.pair {
            write!(f, " at pair {p}")?;
        }
        write!(f, "; {} checked", self.checked)?;
        if self.skipped > 0 {
            write!(f, ", {} skipped", self.skipped)?;
        }
        Ok(())
    }
}

/// An evaluation failed during a check: which point, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// Index of the point (into the points given).
    pub point: usize,
    /// The error the evaluation returned.
    pub error: EvalError,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "point {}: {}", self.point, self.error)
    }
}

impl std::error::Error for Failure {}

fn to_f64<T: Real>(t: T) -> f64 {
    nalgebra::try_convert::<T, f64>(t).unwrap_or(f64::NAN)
}

fn evaluate_at<T: Real, const N: usize, C: BarycentricCoordinates<T, N> + ?Sized>(
    coords: &C,
    points: &[Point<T, N>],
    mut visit: impl FnMut(usize, &Point<T, N>, &[T]),
) -> Result<(), Failure> {
    let mut ws = Workspace::new();
    let mut l = vec![T::zero(); coords.vertex_count()];
    for (i, x) in points.iter().enumerate() {
        coords
            .evaluate(x, &mut ws, &mut l)
            .map_err(|error| Failure { point: i, error })?;
        visit(i, x, &l);
    }
    Ok(())
}

/// Partition of unity at every point: residual `|sum_v lambda_v - 1| / max(1, max_v
/// |lambda_v|)`, in the arithmetic of `T` (the rounding scale of the sum).
///
/// Works for every construction of the crate. Fails with the first point whose evaluation
/// fails.
pub fn partition_of_unity<T: Real, const N: usize, C: BarycentricCoordinates<T, N> + ?Sized>(
    coords: &C,
    points: &[Point<T, N>],
) -> Result<Report, Failure> {
    let mut report = Report::new(Identity::PartitionOfUnity);
    evaluate_at(coords, points, |i, _, l| {
        let sum = l.iter().fold(T::zero(), |s, v| s + *v);
        let scale = l.iter().fold(T::one(), |m, v| m.max(v.abs()));
        report.record(to_f64((sum - T::one()).abs() / scale), Some(i), None);
    })?;
    Ok(report)
}

/// Linear precision at every point: residual `|sum_v lambda_v P_v - x| / (sum_v |lambda_v|
/// |P_v| + |x|)` (the size of the terms summed, so the residual is a multiple of the rounding
/// unit whatever the units and however far `x` is). The vertices are `vertices` (those of the
/// shape the coordinates were built on).
pub fn linear_precision<T: Real, const N: usize, C: BarycentricCoordinates<T, N> + ?Sized>(
    coords: &C,
    vertices: &[Point<T, N>],
    points: &[Point<T, N>],
) -> Result<Report, Failure> {
    let mut report = Report::new(Identity::LinearPrecision);
    evaluate_at(coords, points, |i, x, l| {
        let mut y = Point::<T, N>::zeros();
        let mut size = x.norm();
        for (v, w) in vertices.iter().zip(l) {
            y += v * *w;
            size += v.norm() * w.abs();
        }
        let r = (y - x).norm();
        report.record(
            to_f64(if size > T::zero() { r / size } else { r }),
            Some(i),
            None,
        );
    })?;
    Ok(report)
}

/// The closed form of `W`: residual `|W_crate / W_closed - 1|`, with `W_crate` the sum of the
/// crate's homogeneous weights ([`BarycentricCoordinates::weights`]) and `W_closed` the closed
/// form evaluated literally in double-double ([`Literal::closed_form_w`]). Points on the shape
/// (where `W` is infinite) are skipped.
///
/// The literal `d` in double-double has about `32 - 2 log10(L / h)` correct digits at distance
/// `h` from a facet of size `L`, so keep to points farther than about `1e-6 L` from the shape.
pub fn closed_form_w<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    points: &[Point<f64, N>],
) -> Result<Report, Failure> {
    let literal = Literal::of(coords);
    let mut report = Report::new(Identity::ClosedFormW);
    let mut ws = Workspace::new();
    let mut w = vec![0.0; coords.vertex_count()];
    for (i, x) in points.iter().enumerate() {
        let fail = |error| Failure { point: i, error };
        let Some(total) = crate_weights(coords, x, &mut ws, &mut w).map_err(fail)? else {
            report.skipped += 1;
            continue;
        };
        match literal.closed_form_w::<DoubleDouble>(x) {
            Ok(closed) => {
                let r = (DoubleDouble::new(total) / closed - DoubleDouble::ONE).abs();
                report.record(r.to_f64(), Some(i), None);
            }
            Err(EvalError::OnBoundary { .. }) => report.skipped += 1,
            Err(e) => return Err(fail(e)),
        }
    }
    Ok(report)
}

fn compare_with<const N: usize>(
    identity: Identity,
    coords: &YanSchaefer<f64, N>,
    points: &[Point<f64, N>],
    reference: impl Fn(&Point<f64, N>) -> Result<Vec<f64>, EvalError>,
) -> Result<Report, Failure> {
    let mut report = Report::new(identity);
    let mut ws = Workspace::new();
    let mut l = vec![0.0; coords.vertex_count()];
    for (i, x) in points.iter().enumerate() {
        let fail = |error| Failure { point: i, error };
        coords.evaluate(x, &mut ws, &mut l).map_err(fail)?;
        let exact = match reference(x) {
            Ok(e) => e,
            Err(EvalError::OnBoundary { .. }) => {
                report.skipped += 1;
                continue;
            }
            Err(e) => return Err(fail(e)),
        };
        let scale = exact.iter().fold(1.0f64, |m, e| m.max(e.abs()));
        let (mut worst, mut at) = (0.0f64, 0usize);
        for (v, (a, b)) in l.iter().zip(&exact).enumerate() {
            let r = (a - b).abs() / scale;
            if r > worst || r.is_nan() {
                worst = r;
                at = v;
            }
        }
        report.record(worst, Some(i), Some(at));
    }
    Ok(report)
}

/// The crate against the paper's literal formulas in double-double ([`Literal::of`]
/// `coords`): residual `max_v |lambda_v - exact_v| / max(1, max_v |exact_v|)`, the error
/// measure of the book's numerics chapter. Points on the shape are skipped (the literal
/// formulas are not defined there).
pub fn literal_formulas<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    points: &[Point<f64, N>],
) -> Result<Report, Failure> {
    let literal = Literal::of(coords);
    compare_with(Identity::LiteralFormulas, coords, points, |x| {
        literal.coordinates::<DoubleDouble>(x)
    })
}

/// The crate against the blend `sum_p mu_p b_p / sum_p mu_p` evaluated in double-double
/// ([`Literal::blend`]); residual as for [`literal_formulas`].
pub fn blend<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    points: &[Point<f64, N>],
) -> Result<Report, Failure> {
    let literal = Literal::of(coords);
    compare_with(Identity::Blend, coords, points, |x| {
        literal.blend::<DoubleDouble>(x)
    })
}

/// The law of sines for every pair of `shape`: residual `|kappa_N |s| / sin(phi) - 1|`, with `s`
/// the crate's kappa-free sine ([`crate::simplex::kappa_free_sine`]) and `sin(phi)` the sine of
/// the dihedral angle measured in the plane orthogonal to the ridge (double-double). Flat pairs
/// (measured sine below `1e-12`) are skipped.
pub fn law_of_sines<const N: usize>(shape: &ControlShape<f64, N>) -> Report {
    let mut report = Report::new(Identity::LawOfSines);
    let Some(kappa) = kappa(N) else {
        return report;
    };
    let v = shape.vertices();
    for (pi, p) in shape.pairs().iter().enumerate() {
        let ridge: Vec<Point<f64, N>> = p.ridge().iter().map(|&i| v[i]).collect();
        let (a, b) = (v[p.first_apex], v[p.second_apex()]);
        let measured = measured_dihedral_sine::<DoubleDouble, N>(&a, &ridge, &b).to_f64();
        let Some(s) = kappa_free_sine(&a, &ridge, &b) else {
            report.skipped += 1;
            continue;
        };
        if p.facets[0] == p.facets[1] || measured < 1e-12 {
            report.skipped += 1;
            continue;
        }
        let r = (kappa * s.abs() / measured - 1.0).abs();
        report.checked += 1;
        if r > report.worst || r.is_nan() || report.pair.is_none() {
            report.worst = r;
            report.pair = Some(pi);
        }
    }
    report
}

/// [`BarycentricCoordinates::evaluate_rows`] (the batch path, four points at a time where a
/// kernel exists) against [`BarycentricCoordinates::evaluate`] at each point: residual 0 where
/// the bits agree, else `|batch - single|` (or the smallest positive `f64` for `0.0` against
/// `-0.0`). Fails with the first failing point.
pub fn batch_equals_single<T: Real, const N: usize, C: BarycentricCoordinates<T, N> + ?Sized>(
    coords: &C,
    points: &[Point<T, N>],
) -> Result<Report, Failure> {
    let mut report = Report::new(Identity::BatchEqualsSingle);
    let n = coords.vertex_count();
    let mut rows = vec![T::zero(); n * points.len()];
    let mut ws = Workspace::new();
    if let Err(error) = coords.evaluate_rows(points, &mut ws, &mut rows) {
        // Find the point that fails one at a time.
        let mut l = vec![T::zero(); n];
        for (i, x) in points.iter().enumerate() {
            if let Err(e) = coords.evaluate(x, &mut ws, &mut l) {
                return Err(Failure { point: i, error: e });
            }
        }
        return Err(Failure { point: 0, error });
    }
    evaluate_at(coords, points, |i, _, l| {
        let row = &rows[i * n..(i + 1) * n];
        let (mut worst, mut at) = (0.0f64, 0usize);
        for (v, (a, b)) in row.iter().zip(l).enumerate() {
            let r = if a.to_bits_eq(b) {
                0.0
            } else {
                to_f64((*a - *b).abs()).max(f64::MIN_POSITIVE)
            };
            if r > worst {
                worst = r;
                at = v;
            }
        }
        report.record(worst, Some(i), Some(at));
    })?;
    Ok(report)
}

/// Bit equality for the crate's scalars (through `f64`, which holds `f32` and `f64` exactly;
/// other types compare by value and sign).
trait BitsEq {
    fn to_bits_eq(&self, other: &Self) -> bool;
}

impl<T: Real> BitsEq for T {
    fn to_bits_eq(&self, other: &Self) -> bool {
        let (a, b) = (to_f64(*self), to_f64(*other));
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }
}

/// The coordinates measured along a path approaching a point of the shape: the
/// result of [`interpolation_limit`].
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    /// The distances `h` of the points from the target.
    pub distances: Vec<f64>,
    /// At each distance, `max_v |lambda_v(target + h u) - lambda_v(target)|`, with
    /// `lambda(target)` the facet's barycentric coordinates at the target.
    pub errors: Vec<f64>,
    /// At each distance, the vertex where that maximum occurs.
    pub vertices: Vec<usize>,
    /// The least-squares slope of `log(error)` against `log(h)` (over the nonzero errors): 1
    /// for a linear rate; NaN if fewer than two errors are nonzero.
    pub rate: f64,
}

impl Limit {
    /// The largest `error / h`: a bound on the slope with which the coordinates approach
    /// their limit.
    pub fn worst_ratio(&self) -> f64 {
        self.errors
            .iter()
            .zip(&self.distances)
            .fold(0.0, |m, (e, h)| m.max(e / h))
    }
}

/// Interpolation as a limit: the coordinates at `target + h u` for each `h` in `distances`
/// (`u = direction / |direction|`), against their limit at `target`, the point of the facet
/// `facet` of `shape` with barycentric coordinates `in_facet` (non-negative, summing to 1; a
/// zero entry puts the target on a face of the facet, a single 1 on a vertex).
///
/// The limit is the facet's barycentric coordinates, spread onto the vertex indices: what the
/// paper's interpolation property says the coordinates tend to. Fails with
/// [`EvalError::InvalidWeight`] (as `pair: facet`) if `facet` is out of range or `in_facet`
/// is not a set of barycentric coordinates, and with the first failing point otherwise.
pub fn interpolation_limit<const N: usize, C: BarycentricCoordinates<f64, N> + ?Sized>(
    coords: &C,
    shape: &ControlShape<f64, N>,
    facet: usize,
    in_facet: &[f64; N],
    direction: &Point<f64, N>,
    distances: &[f64],
) -> Result<Limit, Failure> {
    let bad = Failure {
        point: 0,
        error: EvalError::InvalidWeight { pair: facet },
    };
    let Some(f) = shape.facets().get(facet) else {
        return Err(bad);
    };
    let sum: f64 = in_facet.iter().sum();
    if in_facet.iter().any(|w| w.is_nan() || *w < 0.0) || (sum - 1.0).abs() > 1e-12 {
        return Err(bad);
    }
    let v = shape.vertices();
    let target: Point<f64, N> = f.iter().zip(in_facet).map(|(&i, w)| v[i] * *w).sum();
    let mut expect = vec![0.0; coords.vertex_count()];
    for (&i, w) in f.iter().zip(in_facet) {
        expect[i] += *w;
    }
    let norm = direction.norm();
    let u = if norm > 0.0 {
        direction / norm
    } else {
        *direction
    };
    let points: Vec<Point<f64, N>> = distances.iter().map(|h| target + u * *h).collect();
    let mut out = Limit {
        distances: distances.to_vec(),
        errors: Vec::new(),
        vertices: Vec::new(),
        rate: f64::NAN,
    };
    evaluate_at(coords, &points, |_, _, l| {
        let (mut worst, mut at) = (0.0f64, 0usize);
        for (k, (a, b)) in l.iter().zip(&expect).enumerate() {
            if (a - b).abs() > worst {
                worst = (a - b).abs();
                at = k;
            }
        }
        out.errors.push(worst);
        out.vertices.push(at);
    })?;
    let logs: Vec<(f64, f64)> = out
        .distances
        .iter()
        .zip(&out.errors)
        .filter(|(h, e)| **e > 0.0 && **h > 0.0)
        .map(|(h, e)| (h.ln(), e.ln()))
        .collect();
    if logs.len() >= 2 {
        let n = logs.len() as f64;
        let (mx, my) = logs
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
        let (sxy, sxx) = logs.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
            (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
        });
        out.rate = sxy / sxx;
    }
    Ok(out)
}
