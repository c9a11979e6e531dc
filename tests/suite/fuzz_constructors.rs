//! Constructor fuzzing (issue 11): every constructor of the crate given arbitrary input — NaN
//! and infinite coordinates, coincident vertices, degenerate, repeated and reversed facets,
//! indices out of range, empty lists, coordinates from 1e-300 to 1e300, arbitrary `beta`,
//! `alpha` and custom weights — never panics. It returns a typed error, or a shape whose
//! coordinates then evaluate cleanly: finite values (or, where the construction allows it, a
//! typed error) at its vertices, inside, next to it and far away; a NaN query is
//! `NonFinitePoint`; batches equal single points bit for bit.
//!
//! Half of the inputs are standard shapes (polygons, icospheres, cross-polytopes, simplex
//! boundaries) at a random scale with a few random defects, so that the constructors see
//! nearly valid input as often as nonsense.

use gbc::{
    BarycentricCoordinates, ControlShape, EvalError, FloaterHormannKos, MeanValue2d, MeanValue3d,
    Point, Weighting, Workspace, YanSchaefer,
};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngSeed};

/// 512 cases from a fixed seed (CI sees the same inputs every run; `GBC_FUZZ_SEED` picks
/// another, to explore), and no regression file: a failure found here becomes a test of its
/// own.
fn config() -> Config {
    let seed = std::env::var("GBC_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0xF0CC_0011);
    Config {
        cases: 512,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A coordinate: mostly ordinary, sometimes at an extreme scale, sometimes special.
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -2.0f64..2.0,
        3 => (-1.0f64..1.0, -300i32..=300).prop_map(|(m, e)| m * 10f64.powi(e)),
        1 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
        ]),
    ]
}

/// An index: mostly below `n + 2` (so some are out of range), sometimes huge.
fn index(n: usize) -> impl Strategy<Value = usize> {
    prop_oneof![9 => 0..n + 2, 1 => Just(usize::MAX)]
}

/// One defect applied to a shape given by vertices and facets.
#[derive(Clone, Debug)]
enum Defect {
    /// Set one coordinate of a vertex to this value.
    Coordinate(Index, Index, f64),
    /// Move a vertex onto another.
    Coincide(Index, Index),
    /// Repeat a facet.
    RepeatFacet(Index),
    /// Reverse a facet's orientation.
    ReverseFacet(Index),
    /// Replace an index of a facet.
    SetIndex(Index, Index, usize),
    /// Remove a facet.
    RemoveFacet(Index),
}

fn defect() -> impl Strategy<Value = Defect> {
    prop_oneof![
        (any::<Index>(), any::<Index>(), coordinate())
            .prop_map(|(v, c, x)| Defect::Coordinate(v, c, x)),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Defect::Coincide(a, b)),
        any::<Index>().prop_map(Defect::RepeatFacet),
        any::<Index>().prop_map(Defect::ReverseFacet),
        (any::<Index>(), any::<Index>(), index(12)).prop_map(|(f, k, i)| Defect::SetIndex(f, k, i)),
        any::<Index>().prop_map(Defect::RemoveFacet),
    ]
}

fn apply<const N: usize>(v: &mut [Point<f64, N>], f: &mut Vec<[usize; N]>, d: &Defect) {
    match d {
        Defect::Coordinate(i, c, x) if !v.is_empty() => {
            let vi = i.index(v.len());
            v[vi][c.index(N)] = *x
        }
        Defect::Coincide(a, b) if !v.is_empty() => {
            let (a, b) = (a.index(v.len()), b.index(v.len()));
            v[a] = v[b]
        }
        Defect::RepeatFacet(i) if !f.is_empty() => {
            let fi = i.index(f.len());
            f.push(f[fi])
        }
        Defect::ReverseFacet(i) if !f.is_empty() => {
            let fi = i.index(f.len());
            f[fi].swap(0, N - 1)
        }
        Defect::SetIndex(i, k, to) if !f.is_empty() => {
            let fi = i.index(f.len());
            f[fi][k.index(N)] = *to
        }
        Defect::RemoveFacet(i) if !f.is_empty() => {
            f.remove(i.index(f.len()));
        }
        _ => {}
    }
}

/// Vertices and facets.
type Input<const N: usize> = (Vec<Point<f64, N>>, Vec<[usize; N]>);

/// Vertices and facets: either random, or a standard shape at scale `10^e` with defects.
fn input<const N: usize>(
    standard: fn() -> Input<N>,
) -> impl Strategy<Value = (Vec<Point<f64, N>>, Vec<[usize; N]>)> {
    let random = (
        prop::collection::vec(prop::array::uniform::<_, N>(coordinate()), 0..8),
        prop::collection::vec(prop::array::uniform::<_, N>(index(8)), 0..10),
    )
        .prop_map(|(v, f)| (v.into_iter().map(Point::from).collect(), f));
    let damaged = (
        -300i32..=300,
        prop::array::uniform::<_, N>(-3.0f64..3.0),
        prop::collection::vec(defect(), 0..4),
    )
        .prop_map(move |(e, t, defects)| {
            let (v, mut f) = standard();
            let s = 10f64.powi(e);
            let mut v: Vec<Point<f64, N>> = v.iter().map(|p| (p + Point::from(t)) * s).collect();
            for d in &defects {
                apply(&mut v, &mut f, d);
            }
            (v, f)
        });
    prop_oneof![random, damaged]
}

fn polygon() -> Input<2> {
    let v = gbc::shapes::star_polygon(7, 1.0, 0.6);
    let n = v.len();
    (v, (0..n).map(|i| [i, (i + 1) % n]).collect())
}

fn hexagon() -> Input<2> {
    let v = gbc::shapes::regular_polygon(6, 1.0);
    (v, (0..6).map(|i| [i, (i + 1) % 6]).collect())
}

fn icosahedron() -> Input<3> {
    gbc::shapes::icosphere(0)
}

fn cross_polytope_4d() -> Input<4> {
    gbc::shapes::cross_polytope()
}

/// The weight function of the family, from `c = 1` to custom functions returning garbage.
fn weighting<const N: usize>() -> impl Strategy<Value = Weighting<f64, N>> {
    prop_oneof![
        Just(Weighting::Unit),
        coordinate().prop_map(Weighting::ridge_distance),
        coordinate().prop_map(|c| Weighting::custom(move |pair, _| if pair % 2 == 0 {
            1.0
        } else {
            c
        })),
    ]
}

fn beta() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => 1.0f64..9.0,
        1 => prop::sample::select(vec![1.0, 2.0, 64.0, 65.0, 1e300, 0.5, 0.0, -1.0, f64::NAN, f64::INFINITY]),
        1 => coordinate(),
    ]
}

/// The query points: every finite vertex, the centroid of the finite vertices, points next to
/// them, far away and very close to the origin, and one with a NaN coordinate.
fn probes<const N: usize>(v: &[Point<f64, N>], seed: u64) -> Vec<Point<f64, N>> {
    let finite: Vec<Point<f64, N>> = v
        .iter()
        .filter(|p| p.iter().all(|c| c.is_finite()))
        .copied()
        .collect();
    let mut out = finite.clone();
    use super::common::RandomPoints;
    let mut rng = super::common::Rng(seed);
    if let Some(first) = finite.first() {
        let centre = finite
            .iter()
            .fold(Point::<f64, N>::zeros(), |s, p| s + p / finite.len() as f64);
        let spread = finite.iter().fold(0.0f64, |m, p| m.max((p - first).amax()));
        out.push(centre);
        for p in finite.iter().take(3) {
            out.push(p + rng.unit::<N>() * (spread * 1e-9));
        }
        out.push(centre + rng.unit::<N>() * (spread * 1e3));
    }
    out.push(rng.unit::<N>() * 1e300);
    out.push(rng.unit::<N>() * 1e-300);
    out.retain(|p| p.iter().all(|c| c.is_finite()));
    out
}

/// Evaluates `coords` at the probes: no panic, finite values or one of the `allowed` errors,
/// `NonFinitePoint` for a NaN query, and the rows of the points that evaluate equal to the
/// single points.
fn evaluates_cleanly<const N: usize, C: BarycentricCoordinates<f64, N>>(
    coords: &C,
    v: &[Point<f64, N>],
    allowed: &[EvalError],
    seed: u64,
) -> Result<(), TestCaseError> {
    let n = coords.vertex_count();
    let mut ws = Workspace::new();
    let mut ok = Vec::new();
    for x in probes(v, seed) {
        let mut l = vec![0.0; n];
        match coords.evaluate(&x, &mut ws, &mut l) {
            Ok(()) => {
                prop_assert!(l.iter().all(|w| w.is_finite()), "x = {x:?}: {l:?}");
                ok.push((x, l));
            }
            Err(e) => prop_assert!(
                allowed
                    .iter()
                    .any(|a| std::mem::discriminant(a) == std::mem::discriminant(&e)),
                "x = {x:?}: {e:?}"
            ),
        }
    }
    let mut nan = Point::<f64, N>::zeros();
    nan[N - 1] = f64::NAN;
    let mut l = vec![0.0; n];
    prop_assert_eq!(
        coords.evaluate(&nan, &mut ws, &mut l),
        Err(EvalError::NonFinitePoint { axis: N - 1 })
    );
    let points: Vec<Point<f64, N>> = ok.iter().map(|(x, _)| *x).collect();
    let mut rows = vec![0.0; points.len() * n];
    coords
        .evaluate_rows(&points, &mut ws, &mut rows)
        .map_err(|e| TestCaseError::fail(format!("evaluate_rows: {e:?}")))?;
    if n > 0 {
        for (row, (x, single)) in rows.chunks_exact(n).zip(&ok) {
            prop_assert!(
                row.iter()
                    .zip(single)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "x = {x:?}: batch {row:?} vs single {single:?}"
            );
        }
    }
    Ok(())
}

/// The family on whatever shape was built: never `Undefined` (it is defined everywhere);
/// `OutOfRange` far away and `InvalidWeight` for a custom `c` are typed errors.
fn family<const N: usize>(
    shape: ControlShape<f64, N>,
    beta: f64,
    weighting: Weighting<f64, N>,
    seed: u64,
) -> Result<(), TestCaseError> {
    let v = shape.vertices().to_vec();
    for f in shape.facets() {
        prop_assert!(f.iter().all(|&i| i < v.len()));
    }
    for p in shape.pairs() {
        prop_assert!(p.facets.iter().all(|&f| f < shape.facets().len()));
    }
    if let Ok(coords) = YanSchaefer::new(shape, beta, weighting) {
        evaluates_cleanly(
            &coords,
            &v,
            &[EvalError::OutOfRange, EvalError::InvalidWeight { pair: 0 }],
            seed,
        )?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn control_shape_new_2d(
        (v, f) in input::<2>(polygon), beta in beta(), w in weighting::<2>(), seed in any::<u64>()
    ) {
        if let Ok(shape) = ControlShape::new(v, f) {
            family(shape, beta, w, seed)?;
        }
    }

    #[test]
    fn control_shape_new_3d(
        (v, f) in input::<3>(icosahedron), beta in beta(), w in weighting::<3>(), seed in any::<u64>()
    ) {
        if let Ok(shape) = ControlShape::new(v, f) {
            family(shape, beta, w, seed)?;
        }
    }

    #[test]
    fn control_shape_new_4d(
        (v, f) in input::<4>(cross_polytope_4d), beta in beta(), w in weighting::<4>(), seed in any::<u64>()
    ) {
        if let Ok(shape) = ControlShape::new(v, f) {
            family(shape, beta, w, seed)?;
        }
    }

    #[test]
    fn control_shape_with_pairs(
        (v, f) in input::<3>(icosahedron),
        pairs in prop::collection::vec(prop::array::uniform2(index(24)), 0..12),
        beta in beta(),
        w in weighting::<3>(),
        seed in any::<u64>(),
    ) {
        if let Ok(shape) = ControlShape::with_pairs(v, f, &pairs) {
            family(shape, beta, w, seed)?;
        }
    }

    #[test]
    fn closed_walks_polygons_and_polylines(
        (v, _) in input::<2>(polygon),
        walk in prop::collection::vec(index(9), 0..14),
        which in 0..3usize,
        beta in beta(),
        w in weighting::<2>(),
        seed in any::<u64>(),
    ) {
        let shape = match which {
            0 => ControlShape::closed_walk(v, &walk),
            1 => ControlShape::polygon(v),
            _ => ControlShape::polyline(v),
        };
        if let Ok(shape) = shape {
            family(shape, beta, w, seed)?;
        }
    }

    /// Floater–Hormann–Kós has poles outside its polygon (`Undefined`).
    #[test]
    fn floater_hormann_kos(
        (v, _) in input::<2>(hexagon),
        alpha in prop_oneof![Just(0.0), Just(1.0), Just(2.0), coordinate()],
        seed in any::<u64>(),
    ) {
        if let Ok(c) = FloaterHormannKos::new(v.clone(), alpha) {
            evaluates_cleanly(&c, &v, &[EvalError::Undefined, EvalError::OutOfRange], seed)?;
        }
        for c in [
            FloaterHormannKos::wachspress(v.clone()),
            FloaterHormannKos::mean_value(v.clone()),
            FloaterHormannKos::discrete_harmonic(v.clone()),
        ]
        .into_iter()
        .flatten()
        {
            evaluates_cleanly(&c, &v, &[EvalError::Undefined, EvalError::OutOfRange], seed)?;
        }
    }

    /// Mean value coordinates are `Undefined` only where a self-intersecting polygon's weights
    /// sum to zero (or `OutOfRange` where the differences overflow).
    #[test]
    fn mean_value_2d((v, _) in input::<2>(polygon), seed in any::<u64>()) {
        if let Ok(c) = MeanValue2d::new(v.clone()) {
            evaluates_cleanly(&c, &v, &[EvalError::Undefined, EvalError::OutOfRange], seed)?;
        }
    }

    #[test]
    fn mean_value_3d((v, f) in input::<3>(icosahedron), seed in any::<u64>()) {
        if let Ok(c) = MeanValue3d::new(v.clone(), f) {
            evaluates_cleanly(&c, &v, &[EvalError::Undefined, EvalError::OutOfRange], seed)?;
        }
    }
}
