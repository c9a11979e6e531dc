//! The adversarial sweep of issue 11, shared by the test suite (`tests/suite/adversarial.rs`)
//! and `examples/adversarial.rs` (which includes this file with `#[path]`).
//!
//! From a fixed seed it makes random shapes of every topology in 2D to 5D (convex and
//! non-convex polygons, open polylines, trees given by edges and as closed walks, graphs with
//! cycles, branches and two components, perturbed icospheres closed and open, non-manifold fins
//! on one spine, perturbed 4D cross-polytopes and 5D simplex boundaries), placed at scales from
//! 1e-150 to 1e150 (f64; 1e-12 to 1e12 in f32) with a random translation and rotated so that one
//! facet lies exactly in a coordinate hyperplane (so that points exactly on it are representable).
//! It queries every construction of the crate (the family with beta in {1, 1.5, 2, 3, 8} and
//! c in {1, r, r^2}; Floater–Hormann–Kós alpha 0, 1, 2 on convex polygons; mean value
//! coordinates on simple polygons and closed meshes) at points of the classes of [`Class`], and
//! checks at every point:
//! - no error (the only one allowed is `Undefined` for Floater–Hormann–Kós on the line through
//!   an edge outside the polygon, where it has a pole), no NaN or infinity, no panic;
//! - partition of unity to `450 eps` (1e-13 in f64) of the sum of `|lambda|`;
//! - linear precision to `4500 eps` (1e-12 in f64) of `max(size, distance) sum |lambda|`;
//! - at a vertex the unit coordinate exactly, exactly on a facet zero off the facet and the
//!   facet's barycentric coordinates to `1024 eps`;
//! - next to the boundary (within `eps^2` relative, or at the rounded centre of a ridge) the
//!   boundary's values to `450 eps` (continuity: what a point indistinguishable from a boundary
//!   point must give);
//! - `evaluate_rows` over all points (shuffled, so blocks of four mix classes) equal to
//!   one-point `evaluate` bit for bit.
#![allow(dead_code)]

use super::common::{perturb, RandomPoints, Rng};
use gbc::{
    BarycentricCoordinates, ControlShape, EvalError, FloaterHormannKos, MeanValue2d, MeanValue3d,
    Point, Real, Weighting, Workspace, YanSchaefer,
};
use nalgebra::DMatrix;
use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::sync::atomic::{AtomicU64, Ordering};

/// A construction and the kind of shape it is evaluated on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// The family on a perturbed convex polygon (`ControlShape::polygon`).
    ConvexPolygon,
    /// The family on a star-shaped non-convex polygon.
    StarPolygon,
    /// The family on an open polyline (`ControlShape::polyline`).
    Polyline,
    /// The family on a random tree given by its edges (`ControlShape::new`).
    Tree,
    /// The family on a random tree given as the closed walk around it.
    Walk,
    /// The family on a graph: a cycle with chords and branches, and a second component.
    Graph,
    /// The family on a perturbed icosphere (closed).
    ClosedMesh,
    /// The family on a perturbed icosphere with a cap removed.
    OpenMesh,
    /// The family on two to five fins around one spine (non-manifold), sometimes with a tail.
    Fins,
    /// The family on a perturbed 4D cross-polytope boundary.
    CrossPolytope4,
    /// The family on a perturbed 5D simplex boundary.
    Simplex5,
    /// Wachspress coordinates (alpha = 0) of a convex polygon.
    Wachspress,
    /// Floater–Hormann–Kós with alpha = 1 (mean value) on a convex polygon.
    FhkMeanValue,
    /// Discrete harmonic coordinates (alpha = 2) of a convex polygon.
    DiscreteHarmonic,
    /// `MeanValue2d` on a simple polygon (convex or star-shaped).
    MeanValue2d,
    /// `MeanValue3d` on a closed perturbed icosphere.
    MeanValue3d,
}

impl Kind {
    /// Every kind: the family's shapes first, then the classic constructions.
    pub const ALL: [Kind; 16] = [
        Kind::ConvexPolygon,
        Kind::StarPolygon,
        Kind::Polyline,
        Kind::Tree,
        Kind::Walk,
        Kind::Graph,
        Kind::ClosedMesh,
        Kind::OpenMesh,
        Kind::Fins,
        Kind::CrossPolytope4,
        Kind::Simplex5,
        Kind::Wachspress,
        Kind::FhkMeanValue,
        Kind::DiscreteHarmonic,
        Kind::MeanValue2d,
        Kind::MeanValue3d,
    ];

    fn name(self) -> &'static str {
        match self {
            Kind::ConvexPolygon => "family, convex polygon 2D",
            Kind::StarPolygon => "family, star polygon 2D",
            Kind::Polyline => "family, polyline 2D",
            Kind::Tree => "family, tree (edges) 2D",
            Kind::Walk => "family, tree (walk) 2D",
            Kind::Graph => "family, graph 2D",
            Kind::ClosedMesh => "family, closed mesh 3D",
            Kind::OpenMesh => "family, open mesh 3D",
            Kind::Fins => "family, fins on a spine 3D",
            Kind::CrossPolytope4 => "family, cross-polytope 4D",
            Kind::Simplex5 => "family, simplex boundary 5D",
            Kind::Wachspress => "Wachspress 2D",
            Kind::FhkMeanValue => "FHK alpha=1 2D",
            Kind::DiscreteHarmonic => "discrete harmonic 2D",
            Kind::MeanValue2d => "MeanValue2d",
            Kind::MeanValue3d => "MeanValue3d",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// Where a query point lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// Exactly at a vertex.
    Vertex,
    /// At `10^-300 .. 10^-2` times the size from a vertex (f32: from `10^-30`).
    NearVertex,
    /// Exactly on the facet that lies in a coordinate hyperplane.
    OnFacet,
    /// At `10^-300 .. 10^-2` times the size from a point on that facet.
    NearFacet,
    /// Exactly on that facet's hyperplane, outside the facet.
    Extension,
    /// The centre of a ridge, rounded (in 2D: the midpoint of a facet).
    Ridge,
    /// At `10^-300 .. 10^-2` times the size from the centre of a ridge.
    NearRidge,
    /// At `10 .. 10^140` times the size away (f32: up to `10^12`).
    Far,
    /// Anywhere in the box of 1.5 times the size around the shape.
    Around,
}

impl Class {
    /// Every class, in the order of the report's columns.
    pub const ALL: [Class; 9] = [
        Class::Vertex,
        Class::NearVertex,
        Class::OnFacet,
        Class::NearFacet,
        Class::Extension,
        Class::Ridge,
        Class::NearRidge,
        Class::Far,
        Class::Around,
    ];

    fn name(self) -> &'static str {
        match self {
            Class::Vertex => "vertex",
            Class::NearVertex => "near vtx",
            Class::OnFacet => "on facet",
            Class::NearFacet => "near fct",
            Class::Extension => "extension",
            Class::Ridge => "ridge",
            Class::NearRidge => "near rdg",
            Class::Far => "far",
            Class::Around => "around",
        }
    }
}

/// What a query can fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Check {
    /// The constructor rejected a valid generated shape.
    Construct,
    /// The evaluation panicked.
    Panic,
    /// An error where the construction is defined.
    Error,
    /// A NaN or infinite coordinate.
    NonFinite,
    /// Partition of unity.
    Partition,
    /// Linear precision.
    Linear,
    /// The exact value at a vertex or on a facet.
    Exact,
    /// The boundary's value next to the boundary.
    Continuity,
    /// `evaluate_rows` differs from `evaluate`.
    Batch,
}

impl Check {
    /// Every check, in report order.
    pub const ALL: [Check; 9] = [
        Check::Construct,
        Check::Panic,
        Check::Error,
        Check::NonFinite,
        Check::Partition,
        Check::Linear,
        Check::Exact,
        Check::Continuity,
        Check::Batch,
    ];
}

/// The scalar a case computes in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Scalar {
    /// `f64`.
    F64,
    /// `f32`.
    F32,
}

/// Which cases to run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The kinds, taken in turn.
    pub kinds: Vec<Kind>,
    /// The scalars, taken in turn (one case per kind and scalar before the parameters change).
    pub scalars: Vec<Scalar>,
    /// Stop after about this many queries (each case adds about 40).
    pub queries: u64,
    /// The seed; every case is generated from it and its index alone.
    pub seed: u64,
    /// Threads to run on (cases are dealt out by index, so the results do not depend on it).
    pub threads: usize,
    /// Run only this case (to reproduce a failure).
    pub only_case: Option<u64>,
    /// Evaluate only points of these classes (every class is generated either way, so a case
    /// is the same whatever is filtered).
    pub classes: Vec<Class>,
}

impl Plan {
    /// The plan the test suite and the example use by default: these kinds, both scalars.
    pub fn new(kinds: &[Kind], queries: u64) -> Self {
        Plan {
            kinds: kinds.to_vec(),
            scalars: vec![Scalar::F64, Scalar::F64, Scalar::F32],
            queries,
            seed: 0x5EED_0011,
            threads: 1,
            only_case: None,
            classes: Class::ALL.to_vec(),
        }
    }
}

/// Counts for one construction, scalar and class.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Queries evaluated.
    pub queries: u64,
    /// Errors that are allowed (poles of Floater–Hormann–Kós).
    pub allowed: u64,
    /// Queries that failed at least one check.
    pub failed: u64,
    /// Failures per check.
    pub by_check: BTreeMap<Check, u64>,
}

/// One failed check, with what is needed to reproduce it.
#[derive(Clone, Debug)]
pub struct Failure {
    /// The construction.
    pub kind: Kind,
    /// The scalar.
    pub scalar: Scalar,
    /// The class of the point.
    pub class: Class,
    /// The check.
    pub check: Check,
    /// The case index (`Plan::only_case` reruns it).
    pub case: u64,
    /// The case's parameters, the point and what went wrong.
    pub detail: String,
}

/// The sweep's results.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Counts per construction, scalar and class.
    pub tally: BTreeMap<(Kind, Scalar, Class), Tally>,
    /// The first failures of each construction and check (at most [`KEEP`]).
    pub failures: Vec<Failure>,
    /// Cases (shapes with parameters) run.
    pub cases: u64,
    /// Queries run.
    pub queries: u64,
    /// Rows compared between `evaluate_rows` and `evaluate`.
    pub batch_rows: u64,
}

/// Failures kept per construction and check (`GBC_SWEEP_KEEP` overrides it).
pub const KEEP: usize = 4;

fn keep_limit() -> usize {
    std::env::var("GBC_SWEEP_KEEP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(KEEP)
}

impl Report {
    /// Queries that failed a check.
    pub fn failed(&self) -> u64 {
        self.tally.values().map(|t| t.failed).sum::<u64>() + self.construct_failures()
    }

    fn construct_failures(&self) -> u64 {
        self.failures
            .iter()
            .filter(|f| f.check == Check::Construct)
            .count() as u64
    }

    fn merge(&mut self, other: Report) {
        for (k, t) in other.tally {
            let mine = self.tally.entry(k).or_default();
            mine.queries += t.queries;
            mine.allowed += t.allowed;
            mine.failed += t.failed;
            for (c, n) in t.by_check {
                *mine.by_check.entry(c).or_default() += n;
            }
        }
        for f in other.failures {
            self.keep(f);
        }
        self.cases += other.cases;
        self.queries += other.queries;
        self.batch_rows += other.batch_rows;
    }

    fn keep(&mut self, f: Failure) {
        let same = self
            .failures
            .iter()
            .filter(|g| g.kind == f.kind && g.check == f.check)
            .count();
        if same < keep_limit() {
            self.failures.push(f);
        }
    }

    /// The counts as a table: one row per construction and scalar, one column per class
    /// (`queries` or `queries/failed`), and the failures per check.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = write!(s, "{:<34}", "construction");
        for c in Class::ALL {
            let _ = write!(s, " {:>10}", c.name());
        }
        let _ = writeln!(s, " {:>11} {:>7}", "total", "failed");
        let mut rows: BTreeMap<(Kind, Scalar), Vec<(Class, &Tally)>> = BTreeMap::new();
        for ((k, sc, c), t) in &self.tally {
            rows.entry((*k, *sc)).or_default().push((*c, t));
        }
        for ((k, sc), cells) in &rows {
            let label = format!("{k} {}", if *sc == Scalar::F64 { "f64" } else { "f32" });
            let _ = write!(s, "{label:<34}");
            let (mut total, mut failed) = (0, 0);
            for c in Class::ALL {
                match cells.iter().find(|(cc, _)| *cc == c) {
                    Some((_, t)) if t.failed > 0 => {
                        let _ = write!(s, " {:>10}", format!("{}/{}", t.queries, t.failed));
                    }
                    Some((_, t)) => {
                        let _ = write!(s, " {:>10}", t.queries);
                    }
                    None => {
                        let _ = write!(s, " {:>10}", "-");
                    }
                }
                if let Some((_, t)) = cells.iter().find(|(cc, _)| *cc == c) {
                    total += t.queries;
                    failed += t.failed;
                }
            }
            let _ = writeln!(s, " {total:>11} {failed:>7}");
        }
        let allowed: u64 = self.tally.values().map(|t| t.allowed).sum();
        let _ = writeln!(
            s,
            "{} cases, {} queries, {} batch rows compared; {} allowed poles (Floater–Hormann–Kós on an edge's line); {} failed",
            self.cases,
            self.queries,
            self.batch_rows,
            allowed,
            self.failed()
        );
        let mut by_check: BTreeMap<Check, u64> = BTreeMap::new();
        for t in self.tally.values() {
            for (c, n) in &t.by_check {
                *by_check.entry(*c).or_default() += n;
            }
        }
        if self.construct_failures() > 0 {
            by_check.insert(Check::Construct, self.construct_failures());
        }
        if !by_check.is_empty() {
            let _ = writeln!(s, "failures per check: {by_check:?}");
        }
        s
    }

    /// The kept failures, one per line.
    pub fn failure_lines(&self) -> String {
        let mut s = String::new();
        for f in &self.failures {
            let _ = writeln!(
                s,
                "[{} {:?}, case {}, {:?}, {:?}] {}",
                f.kind, f.scalar, f.case, f.class, f.check, f.detail
            );
        }
        s
    }
}

/// Runs the plan; `progress` is called with the number of queries done so far.
pub fn run(plan: &Plan, progress: &(dyn Fn(u64) + Sync)) -> Report {
    let done = AtomicU64::new(0);
    let threads = plan.threads.max(1);
    let per_thread = plan.queries.div_ceil(threads as u64);
    let mut reports: Vec<Report> = Vec::new();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let done = &done;
                scope.spawn(move || {
                    let mut report = Report::default();
                    let mut index = t as u64;
                    loop {
                        if let Some(only) = plan.only_case {
                            if t == 0 {
                                run_case(plan, only, &mut report);
                            }
                            break;
                        }
                        if report.queries >= per_thread {
                            break;
                        }
                        let before = report.queries;
                        run_case(plan, index, &mut report);
                        let now = done.fetch_add(report.queries - before, Ordering::Relaxed)
                            + (report.queries - before);
                        progress(now);
                        index += threads as u64;
                    }
                    report
                })
            })
            .collect();
        for h in handles {
            reports.push(h.join().expect("a sweep thread panicked outside a query"));
        }
    });
    let mut report = Report::default();
    for r in reports {
        report.merge(r);
    }
    report
}

/// The parameters of the family: beta and the weight function, by case.
const BETAS: [f64; 5] = [1.0, 1.5, 2.0, 3.0, 8.0];
/// `None` is c = 1, `Some(alpha)` is c = |X - ridge centre|^alpha.
const WEIGHTS: [Option<f64>; 3] = [None, Some(1.0), Some(2.0)];

/// What one case records into.
struct Context<'a> {
    report: &'a mut Report,
    classes: &'a [Class],
    kind: Kind,
    scalar: Scalar,
    case: u64,
    params: String,
}

impl Context<'_> {
    fn fail(&mut self, class: Class, check: Check, detail: String) {
        let detail = format!("{}; {detail}", self.params);
        self.report.keep(Failure {
            kind: self.kind,
            scalar: self.scalar,
            class,
            check,
            case: self.case,
            detail,
        });
    }
}

fn run_case(plan: &Plan, index: u64, report: &mut Report) {
    let nk = plan.kinds.len() as u64;
    let ns = plan.scalars.len().max(1) as u64;
    let kind = plan.kinds[(index % nk) as usize];
    let scalar = plan.scalars[((index / nk) % ns) as usize];
    // Each kind and scalar goes through every beta and weight in turn.
    let round = index / (nk * ns);
    let beta = BETAS[(round % 5) as usize];
    let weight = WEIGHTS[((round / 5) % 3) as usize];
    let mut rng = Rng(plan.seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut cx = Context {
        report,
        classes: &plan.classes,
        kind,
        scalar,
        case: index,
        params: String::new(),
    };
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match scalar {
        Scalar::F64 => run_kind::<f64>(kind, beta, weight, &mut rng, &mut cx),
        Scalar::F32 => run_kind::<f32>(kind, beta, weight, &mut rng, &mut cx),
    }));
    if outcome.is_err() {
        cx.fail(Class::Around, Check::Panic, "panicked".into());
        let t = cx
            .report
            .tally
            .entry((kind, scalar, Class::Around))
            .or_default();
        t.failed += 1;
        *t.by_check.entry(Check::Panic).or_default() += 1;
    }
    cx.report.cases += 1;
}

/// The scalars of the sweep, with their ranges.
pub trait Float: Real + Into<f64> + fmt::Debug + 'static {
    /// `f64` to this type (rounding).
    fn of(x: f64) -> Self;
    /// Machine epsilon, as `f64`.
    fn eps() -> f64;
    /// Scales are `10^u` with `u` uniform in `-SCALE..SCALE`.
    const SCALE: f64;
    /// Offsets of the near classes are down to `10^-NEAR` times the size.
    const NEAR: f64;
    /// Far points are up to `10^FAR` times the size away.
    const FAR: f64;
}

impl Float for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn eps() -> f64 {
        f64::EPSILON
    }
    const SCALE: f64 = 150.0;
    const NEAR: f64 = 300.0;
    const FAR: f64 = 140.0;
}

impl Float for f32 {
    fn of(x: f64) -> Self {
        x as f32
    }
    fn eps() -> f64 {
        f32::EPSILON as f64
    }
    const SCALE: f64 = 12.0;
    const NEAR: f64 = 30.0;
    const FAR: f64 = 12.0;
}

/// The smallest kappa-free dihedral sine over the shape's pairs (built in f64, unit size).
fn smallest_sine<const N: usize>(g: &Geometry<N>) -> f64 {
    let Ok(shape) = build_shape::<f64, N>(&g.vertices, &g.facets, &g.build) else {
        return 0.0;
    };
    let v = shape.vertices();
    shape
        .pairs()
        .iter()
        .filter(|p| p.facets[0] != p.facets[1])
        .map(|p| {
            let ridge: Vec<Point<f64, N>> = p.ridge().iter().map(|&i| v[i]).collect();
            gbc::simplex::kappa_free_sine(&v[p.first_apex], &ridge, &v[p.second_apex()])
                .map_or(0.0, f64::abs)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A shape from `make`, drawn again while a pair of facets is nearly flat (kappa-free sine
/// below 0.05): next to the ridge of such a pair the coordinates change like `1 / sin`, so the
/// tolerances of the checks (which assume a well-conditioned shape) would not apply; a walk's
/// turn-back corners (a facet paired with itself) are flat by design and left out.
fn conditioned<const N: usize>(
    rng: &mut Rng,
    make: impl Fn(&mut Rng) -> Geometry<N>,
) -> Geometry<N> {
    let mut g = make(rng);
    for _ in 0..100 {
        if smallest_sine(&g) >= 0.05 {
            break;
        }
        g = make(rng);
    }
    g
}

fn run_kind<T: Float>(
    kind: Kind,
    beta: f64,
    weight: Option<f64>,
    rng: &mut Rng,
    cx: &mut Context<'_>,
) {
    match kind {
        Kind::ConvexPolygon => {
            let g = conditioned(rng, convex_polygon);
            family::<T, 2>(&g, beta, weight, rng, cx)
        }
        Kind::StarPolygon => {
            let g = conditioned(rng, star_polygon);
            family::<T, 2>(&g, beta, weight, rng, cx)
        }
        Kind::Polyline => {
            let g = conditioned(rng, polyline);
            family::<T, 2>(&g, beta, weight, rng, cx)
        }
        Kind::Tree => {
            let g = conditioned(rng, |r| tree(r, false));
            family::<T, 2>(&g, beta, weight, rng, cx)
        }
        Kind::Walk => {
            let g = conditioned(rng, |r| tree(r, true));
            family::<T, 2>(&g, beta, weight, rng, cx)
        }
        Kind::Graph => {
            let g = conditioned(rng, graph);
            family::<T, 2>(&g, beta, weight, rng, cx)
        }
        Kind::ClosedMesh => {
            let g = conditioned(rng, |r| icosphere(r, false));
            family::<T, 3>(&g, beta, weight, rng, cx)
        }
        Kind::OpenMesh => {
            let g = conditioned(rng, |r| icosphere(r, true));
            family::<T, 3>(&g, beta, weight, rng, cx)
        }
        Kind::Fins => {
            let g = conditioned(rng, fins);
            family::<T, 3>(&g, beta, weight, rng, cx)
        }
        Kind::CrossPolytope4 => {
            let (v, f) = gbc::shapes::cross_polytope::<f64, 4>();
            let g = conditioned(rng, |r| Geometry::edges(perturb(&v, r, 0.1), f.clone()));
            family::<T, 4>(&g, beta, weight, rng, cx)
        }
        Kind::Simplex5 => {
            let (v, f) = gbc::shapes::simplex_boundary::<f64, 5>();
            let g = conditioned(rng, |r| Geometry::edges(perturb(&v, r, 0.05), f.clone()));
            family::<T, 5>(&g, beta, weight, rng, cx)
        }
        Kind::Wachspress | Kind::FhkMeanValue | Kind::DiscreteHarmonic => {
            let alpha = match kind {
                Kind::Wachspress => 0.0,
                Kind::FhkMeanValue => 1.0,
                _ => 2.0,
            };
            let g = conditioned(rng, convex_polygon);
            let placed = place::<T, 2>(&g, rng);
            cx.params = format!("alpha {alpha}, {}", placed.describe());
            match FloaterHormannKos::new(placed.vertices.clone(), T::of(alpha)) {
                Ok(c) => check::<T, 2, _>(&c, &placed, None, rng, cx),
                Err(e) => cx.fail(Class::Around, Check::Construct, format!("{e}")),
            }
        }
        Kind::MeanValue2d => {
            let g = if rng.next_u64().is_multiple_of(3) {
                conditioned(rng, convex_polygon)
            } else {
                conditioned(rng, star_polygon)
            };
            let placed = place::<T, 2>(&g, rng);
            cx.params = placed.describe();
            match MeanValue2d::new(placed.vertices.clone()) {
                Ok(c) => check::<T, 2, _>(&c, &placed, None, rng, cx),
                Err(e) => cx.fail(Class::Around, Check::Construct, format!("{e}")),
            }
        }
        Kind::MeanValue3d => {
            let g = conditioned(rng, |r| icosphere(r, false));
            let placed = place::<T, 3>(&g, rng);
            cx.params = placed.describe();
            match MeanValue3d::new(placed.vertices.clone(), placed.facets.clone()) {
                Ok(c) => check::<T, 3, _>(&c, &placed, None, rng, cx),
                Err(e) => cx.fail(Class::Around, Check::Construct, format!("{e}")),
            }
        }
    }
}

/// How the family's control shape is made from the geometry.
#[derive(Clone, Debug)]
enum Build {
    Polygon,
    Polyline,
    Edges,
    Walk(Vec<usize>),
}

/// A shape of unit size (before placement): vertices, facets and how to build it.
#[derive(Clone, Debug)]
struct Geometry<const N: usize> {
    vertices: Vec<Point<f64, N>>,
    facets: Vec<[usize; N]>,
    build: Build,
}

impl<const N: usize> Geometry<N> {
    fn edges(vertices: Vec<Point<f64, N>>, facets: Vec<[usize; N]>) -> Self {
        Geometry {
            vertices,
            facets,
            build: Build::Edges,
        }
    }
}

fn closed(n: usize) -> Vec<[usize; 2]> {
    (0..n).map(|i| [i, (i + 1) % n]).collect()
}

/// A strictly convex polygon: a regular n-gon (3 to 9) with its angles and radii jittered.
fn convex_polygon(rng: &mut Rng) -> Geometry<2> {
    let n = 3 + (rng.next_u64() % 7) as usize;
    let step = std::f64::consts::TAU / n as f64;
    let vertices = (0..n)
        .map(|k| {
            let t = step * (k as f64 + rng.uniform(-0.15, 0.15));
            let r = rng.uniform(0.95, 1.05);
            Point::<f64, 2>::new(r * t.cos(), r * t.sin())
        })
        .collect();
    Geometry {
        vertices,
        facets: closed(n),
        build: Build::Polygon,
    }
}

/// A star-shaped polygon (simple): sorted random angles, radii from 0.3 to 1.
fn star_polygon(rng: &mut Rng) -> Geometry<2> {
    let n = 5 + (rng.next_u64() % 10) as usize;
    let step = std::f64::consts::TAU / n as f64;
    let vertices = (0..n)
        .map(|k| {
            let t = step * (k as f64 + rng.uniform(-0.3, 0.3));
            let r = if k % 2 == 0 {
                rng.uniform(0.7, 1.0)
            } else {
                rng.uniform(0.3, 0.7)
            };
            Point::<f64, 2>::new(r * t.cos(), r * t.sin())
        })
        .collect();
    Geometry {
        vertices,
        facets: closed(n),
        build: Build::Polygon,
    }
}

fn direction(rng: &mut Rng, turn: f64, last: f64) -> f64 {
    last + rng.uniform(-turn, turn)
}

/// An open polyline: a random walk of 3 to 10 vertices that turns by up to 2 radians.
fn polyline(rng: &mut Rng) -> Geometry<2> {
    let n = 3 + (rng.next_u64() % 8) as usize;
    let mut p = Point::<f64, 2>::zeros();
    let mut t = rng.uniform(0.0, std::f64::consts::TAU);
    let mut vertices = vec![p];
    for _ in 1..n {
        t = direction(rng, 2.0, t);
        p += Point::<f64, 2>::new(t.cos(), t.sin()) * rng.uniform(0.3, 1.0);
        vertices.push(p);
    }
    let facets = (1..n).map(|i| [i - 1, i]).collect();
    Geometry {
        vertices,
        facets,
        build: Build::Polyline,
    }
}

/// A random tree of 3 to 9 vertices, by its edges or as the closed walk around it.
fn tree(rng: &mut Rng, walk: bool) -> Geometry<2> {
    let n = 3 + (rng.next_u64() % 7) as usize;
    let mut vertices = vec![Point::<f64, 2>::zeros()];
    let mut facets = Vec::new();
    let mut children: Vec<Vec<usize>> = vec![Vec::new()];
    for k in 1..n {
        let parent = (rng.next_u64() % k as u64) as usize;
        let t = rng.uniform(0.0, std::f64::consts::TAU);
        let p = vertices[parent] + Point::<f64, 2>::new(t.cos(), t.sin()) * rng.uniform(0.4, 1.0);
        vertices.push(p);
        facets.push([parent, k]);
        children[parent].push(k);
        children.push(Vec::new());
    }
    if !walk {
        return Geometry::edges(vertices, facets);
    }
    // The walk around the tree: depth first, children in order of angle.
    let angle = |a: usize, b: usize| {
        let d = vertices[b] - vertices[a];
        d[1].atan2(d[0])
    };
    for (k, c) in children.iter_mut().enumerate() {
        c.sort_by(|&a, &b| angle(k, a).total_cmp(&angle(k, b)));
    }
    let mut order = Vec::new();
    fn visit(v: usize, children: &[Vec<usize>], order: &mut Vec<usize>) {
        order.push(v);
        for &c in &children[v] {
            visit(c, children, order);
            order.push(v);
        }
    }
    visit(0, &children, &mut order);
    order.pop(); // the walk is closed: the last return to the root is the first position
    Geometry {
        vertices,
        facets,
        build: Build::Walk(order),
    }
}

/// A graph: a cycle of 3 to 6 vertices (star-shaped, so simple), a chord or a branch or
/// both, and a second component (a path of 2 or 3 segments) beside it.
fn graph(rng: &mut Rng) -> Geometry<2> {
    let m = 3 + (rng.next_u64() % 4) as usize;
    let step = std::f64::consts::TAU / m as f64;
    let mut vertices: Vec<Point<f64, 2>> = (0..m)
        .map(|k| {
            let t = step * (k as f64 + rng.uniform(-0.2, 0.2));
            let r = rng.uniform(0.5, 1.0);
            Point::<f64, 2>::new(r * t.cos(), r * t.sin())
        })
        .collect();
    let mut facets = closed(m);
    let extras = 1 + rng.next_u64() % 3;
    if extras & 1 != 0 && m > 3 {
        facets.push([0, 2]); // a chord
    }
    if extras & 2 != 0 || m == 3 {
        let from = (rng.next_u64() % m as u64) as usize;
        let t = rng.uniform(0.0, std::f64::consts::TAU);
        vertices.push(vertices[from] * 1.6 + Point::<f64, 2>::new(t.cos(), t.sin()) * 0.2);
        facets.push([from, vertices.len() - 1]);
    }
    let start = vertices.len();
    let mut p = Point::<f64, 2>::new(2.2, rng.uniform(-0.5, 0.5));
    vertices.push(p);
    let segments = 2 + (rng.next_u64() % 2) as usize;
    let mut t = rng.uniform(0.0, std::f64::consts::TAU);
    for k in 0..segments {
        t = direction(rng, 1.5, t);
        p += Point::<f64, 2>::new(t.cos(), t.sin()) * rng.uniform(0.3, 0.7);
        vertices.push(p);
        facets.push([start + k, start + k + 1]);
    }
    Geometry::edges(vertices, facets)
}

/// A perturbed icosphere (radially, so still star-shaped and embedded), with 0 or 1
/// subdivisions; `open` removes the triangles around one vertex.
fn icosphere(rng: &mut Rng, open: bool) -> Geometry<3> {
    let (v, mut f) = gbc::shapes::icosphere::<f64>((rng.next_u64() % 2) as usize);
    let mut v: Vec<Point<f64, 3>> = v.iter().map(|p| p * rng.uniform(0.8, 1.2)).collect();
    if open {
        let removed = (rng.next_u64() % v.len() as u64) as usize;
        f.retain(|t| !t.contains(&removed));
        v.remove(removed);
        for t in &mut f {
            for i in t.iter_mut() {
                if *i > removed {
                    *i -= 1;
                }
            }
        }
    }
    Geometry::edges(v, f)
}

/// Two to five triangles on one spine (non-manifold for three and more), at random angles
/// around it, sometimes with a tail triangle on the first fin's outer edge.
fn fins(rng: &mut Rng) -> Geometry<3> {
    let k = 2 + (rng.next_u64() % 4) as usize;
    let mut v = vec![
        Point::<f64, 3>::new(0.0, 0.0, -1.0) + rng.point::<3>(0.1),
        Point::<f64, 3>::new(0.0, 0.0, 1.0) + rng.point::<3>(0.1),
    ];
    let step = std::f64::consts::TAU / k as f64;
    let mut f = Vec::new();
    for j in 0..k {
        let t = step * (j as f64 + rng.uniform(-0.25, 0.25));
        let r = rng.uniform(0.6, 1.2);
        v.push(Point::<f64, 3>::new(
            r * t.cos(),
            r * t.sin(),
            rng.uniform(-0.6, 0.6),
        ));
        f.push([0, 1, 2 + j]);
    }
    if rng.next_u64().is_multiple_of(2) {
        // The tail leaves the first fin's edge (1, 2) at a dihedral angle of 40 to 60 degrees
        // (a nearly flat pair would make the coordinates next to its outer edges ill-conditioned).
        let normal = (v[1] - v[0]).cross(&(v[2] - v[0])).normalize();
        let edge = (v[2] - v[1]).normalize();
        let away = normal.cross(&edge); // in the fin's plane, orthogonal to the edge
        let away = if away.dot(&(v[0] - v[1])) > 0.0 {
            -away
        } else {
            away
        };
        let angle = rng.uniform(40.0, 60.0).to_radians();
        let out = (v[1] + v[2]) * 0.5 + (away * angle.cos() + normal * angle.sin()) * 0.8;
        v.push(out);
        f.push([1, 2, v.len() - 1]);
    }
    Geometry::edges(v, f)
}

/// A shape placed for a case: rotated so one facet lies in a coordinate hyperplane, scaled,
/// translated, rounded to `T`.
struct Placed<T: Float, const N: usize> {
    vertices: Vec<Point<T, N>>,
    /// The same vertices, exactly, in f64.
    exact: Vec<Point<f64, N>>,
    facets: Vec<[usize; N]>,
    /// The facet in the hyperplane `x_N = const`.
    aligned: usize,
    build: Build,
    /// The vertex placed exactly at the origin, if any.
    origin: Option<usize>,
    scale: f64,
    translation: Point<f64, N>,
    centre: Point<f64, N>,
    size: f64,
}

impl<T: Float, const N: usize> Placed<T, N> {
    /// The case's geometry for messages (with every vertex and facet if `GBC_SWEEP_VERBOSE` is
    /// set, to rebuild the shape).
    fn describe(&self) -> String {
        let full = if std::env::var("GBC_SWEEP_VERBOSE").is_ok() {
            let v: Vec<Vec<f64>> = self.exact.iter().map(|p| p.as_slice().to_vec()).collect();
            format!(" vertices {v:?} facets {:?}", self.facets)
        } else {
            String::new()
        };
        format!(
            "scale {:e}, translation {:?}{}, {} vertices, {} facets{full}",
            self.scale,
            self.translation.as_slice(),
            match self.origin {
                Some(v) => format!(" (vertex {v} at the origin)"),
                None => String::new(),
            },
            self.vertices.len(),
            self.facets.len()
        )
    }
}

/// The unit normal of the hyperplane through `N` points (generalized cross product).
fn normal<const N: usize>(p: &[Point<f64, N>]) -> Point<f64, N> {
    let mut n = Point::<f64, N>::zeros();
    for k in 0..N {
        let m = DMatrix::from_fn(N - 1, N - 1, |r, c| {
            let col = if c < k { c } else { c + 1 };
            p[r + 1][col] - p[0][col]
        });
        let det = if N == 2 { m[(0, 0)] } else { m.determinant() };
        n[k] = if k % 2 == 0 { det } else { -det };
    }
    n.normalize()
}

fn place<T: Float, const N: usize>(g: &Geometry<N>, rng: &mut Rng) -> Placed<T, N> {
    let aligned = (rng.next_u64() % g.facets.len() as u64) as usize;
    let fv: Vec<Point<f64, N>> = g.facets[aligned].iter().map(|&i| g.vertices[i]).collect();
    // A rotation taking the facet's normal to e_N: a reflection onto e_N, then the reflection
    // of the first axis (which fixes e_N), so that orientations are kept.
    let n = normal(&fv);
    let mut e = Point::<f64, N>::zeros();
    e[N - 1] = 1.0;
    let w = n - e;
    let rotate = |p: &Point<f64, N>| {
        let mut q = if w.norm() < 1e-12 {
            *p
        } else {
            p - w * (2.0 * w.dot(p) / w.dot(&w))
        };
        q[0] = -q[0];
        q
    };
    let mut unit: Vec<Point<f64, N>> = g.vertices.iter().map(rotate).collect();
    let level = unit[g.facets[aligned][0]][N - 1];
    for &i in &g.facets[aligned] {
        unit[i][N - 1] = level;
    }
    let scale = if rng.next_u64().is_multiple_of(8) {
        1.0
    } else {
        10f64.powf(rng.uniform(-T::SCALE, T::SCALE))
    };
    // A quarter of the shapes have a vertex of the aligned facet exactly at the origin, so that
    // points at any distance (down to 1e-300 of the size) from it and from the facet's
    // hyperplane (x_N = 0 then) are representable; a quarter are not translated.
    let origin = match rng.next_u64() % 4 {
        0 => Some(g.facets[aligned][(rng.next_u64() % N as u64) as usize]),
        _ => None,
    };
    let translation = match origin {
        Some(v) => -unit[v] * scale,
        None if rng.next_u64().is_multiple_of(3) => Point::<f64, N>::zeros(),
        None => rng.point::<N>(3.0) * scale,
    };
    let mut vertices: Vec<Point<T, N>> = unit
        .iter()
        .map(|p| (p * scale + translation).map(T::of))
        .collect();
    if let Some(v) = origin {
        vertices[v] = Point::<T, N>::zeros();
    }
    let level = vertices[g.facets[aligned][0]][N - 1];
    for &i in &g.facets[aligned] {
        vertices[i][N - 1] = level;
    }
    let exact: Vec<Point<f64, N>> = vertices.iter().map(|p| p.map(Into::into)).collect();
    let centre = exact.iter().sum::<Point<f64, N>>() / exact.len() as f64;
    let size = exact.iter().fold(0.0f64, |m, p| m.max((p - centre).norm()));
    Placed {
        vertices,
        exact,
        facets: g.facets.clone(),
        aligned,
        build: g.build.clone(),
        origin,
        scale,
        translation,
        centre,
        size,
    }
}

fn family<T: Float, const N: usize>(
    g: &Geometry<N>,
    beta: f64,
    weight: Option<f64>,
    rng: &mut Rng,
    cx: &mut Context<'_>,
) {
    let mut placed = place::<T, N>(g, rng);
    let c = match weight {
        None => "c = 1".to_string(),
        Some(a) => format!("c = r^{a}"),
    };
    cx.params = format!("beta {beta}, {c}, {}", placed.describe());
    let shape = build_shape(&placed.vertices, &placed.facets, &placed.build);
    if let Ok(shape) = &shape {
        // The walk's facets are numbered by the constructor: find the aligned one there.
        let mut aligned = placed.facets[placed.aligned];
        aligned.sort_unstable();
        placed.facets = shape.facets().to_vec();
        placed.aligned = placed
            .facets
            .iter()
            .position(|f| {
                let mut f = *f;
                f.sort_unstable();
                f == aligned
            })
            .expect("the aligned facet is a facet of the shape");
    }
    let shape = match shape {
        Ok(s) => s,
        Err(e) => return cx.fail(Class::Around, Check::Construct, format!("shape: {e}")),
    };
    let weighting = match weight {
        None => Weighting::Unit,
        Some(a) => Weighting::ridge_distance(T::of(a)),
    };
    match YanSchaefer::new(shape, T::of(beta), weighting) {
        Ok(coords) => check::<T, N, _>(&coords, &placed, Some(()), rng, cx),
        Err(e) => cx.fail(Class::Around, Check::Construct, format!("family: {e}")),
    }
}

/// The control shape: `ControlShape::new` for edge lists, the 2D constructors (which the
/// fast paths of polygons need) for the rest (only with `N = 2`).
fn build_shape<T: Float, const N: usize>(
    vertices: &[Point<T, N>],
    facets: &[[usize; N]],
    build: &Build,
) -> Result<ControlShape<T, N>, gbc::ShapeError> {
    let v2 = || -> Vec<Point<T, 2>> {
        vertices
            .iter()
            .map(|p| Point::<T, 2>::new(p[0], p[1]))
            .collect()
    };
    let shape2 = match build {
        Build::Edges => return ControlShape::new(vertices.to_vec(), facets.to_vec()),
        Build::Polygon => ControlShape::polygon(v2())?,
        Build::Polyline => ControlShape::polyline(v2())?,
        Build::Walk(w) => ControlShape::closed_walk(v2(), w)?,
    };
    let any: Box<dyn std::any::Any> = Box::new(shape2);
    Ok(*any
        .downcast::<ControlShape<T, N>>()
        .expect("the 2D constructors are only used with N = 2"))
}

/// What a query must give besides the properties.
#[derive(Clone, Debug)]
enum Expect {
    /// Nothing more.
    Properties,
    /// Exactly these values (sparse; zero elsewhere).
    Exact(Vec<(usize, f64)>),
    /// On the facet: exactly zero off it, these values to `1024 eps` on it.
    Facet(Vec<(usize, f64)>),
    /// Next to the boundary: these values (zero elsewhere) to `tol`.
    Near(Vec<(usize, f64)>, f64),
}

struct Query<T: Real, const N: usize> {
    x: Point<T, N>,
    class: Class,
    expect: Expect,
}

/// Barycentric coordinates of `x` in the aligned facet (its vertices share the last
/// coordinate), by solving in the first `N - 1` coordinates.
fn facet_bary<const N: usize>(p: &[Point<f64, N>], x: &Point<f64, N>) -> Vec<f64> {
    let a = DMatrix::from_fn(N - 1, N - 1, |r, c| p[c + 1][r] - p[0][r]);
    let b = nalgebra::DVector::from_fn(N - 1, |r, _| x[r] - p[0][r]);
    let w = a
        .lu()
        .solve(&b)
        .unwrap_or_else(|| nalgebra::DVector::zeros(N - 1));
    let mut out = vec![1.0 - w.sum()];
    out.extend(w.iter());
    out
}

fn random_weights(rng: &mut Rng, n: usize, lo: f64) -> Vec<f64> {
    let mut w: Vec<f64> = (0..n).map(|_| rng.uniform(lo, 1.0)).collect();
    let s: f64 = w.iter().sum();
    w.iter_mut().for_each(|x| *x /= s);
    w
}

fn unit<const N: usize>(rng: &mut Rng) -> Point<f64, N> {
    rng.unit::<N>()
}

fn queries<T: Float, const N: usize>(p: &Placed<T, N>, rng: &mut Rng) -> Vec<Query<T, N>> {
    let mut out = Vec::new();
    let size = p.size;
    let eps = T::eps();
    let near_tol = 450.0 * eps;
    let cont = eps * eps; // relative offsets below this are indistinguishable from the boundary
    let offset = |rng: &mut Rng| 10f64.powf(rng.uniform(-T::NEAR, -2.0));
    let vertices_in_facets: Vec<usize> = {
        let mut v: Vec<usize> = p.facets.iter().flatten().copied().collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let to_t = |x: &Point<f64, N>| x.map(T::of);
    let aligned = p.facets[p.aligned];
    let fv: Vec<Point<f64, N>> = aligned.iter().map(|&i| p.exact[i]).collect();
    let level = p.vertices[aligned[0]][N - 1];
    let on_hyperplane = |w: &[f64]| {
        let mut x: Point<f64, N> = w.iter().zip(&fv).map(|(wi, v)| v * *wi).sum();
        x[N - 1] = level.into();
        let mut xt = to_t(&x);
        xt[N - 1] = level;
        xt
    };
    for _ in 0..3 {
        // At a vertex, and next to one.
        let v = match p.origin {
            Some(o) if rng.next_u64().is_multiple_of(2) => o,
            _ => vertices_in_facets[(rng.next_u64() % vertices_in_facets.len() as u64) as usize],
        };
        out.push(Query {
            x: p.vertices[v],
            class: Class::Vertex,
            expect: Expect::Exact(vec![(v, 1.0)]),
        });
        let r = offset(rng);
        out.push(Query {
            x: to_t(&(p.exact[v] + unit::<N>(rng) * (r * size))),
            class: Class::NearVertex,
            expect: if r <= cont {
                Expect::Near(vec![(v, 1.0)], near_tol)
            } else {
                Expect::Properties
            },
        });
        // Exactly on the aligned facet, and next to it.
        let w = random_weights(rng, N, 0.1);
        let x = on_hyperplane(&w);
        let xf: Point<f64, N> = x.map(Into::into);
        let bary: Vec<(usize, f64)> = aligned.iter().copied().zip(facet_bary(&fv, &xf)).collect();
        out.push(Query {
            x,
            class: Class::OnFacet,
            expect: Expect::Facet(bary.clone()),
        });
        let r = offset(rng);
        out.push(Query {
            x: to_t(&(xf + unit::<N>(rng) * (r * size))),
            class: Class::NearFacet,
            expect: if r <= cont {
                Expect::Near(bary, near_tol)
            } else {
                Expect::Properties
            },
        });
        // On the facet's hyperplane, outside the facet.
        let mut w = random_weights(rng, N, 0.1);
        let k = (rng.next_u64() % N as u64) as usize;
        w[k] = -rng.uniform(0.05, 1.0);
        let s: f64 = w.iter().sum();
        w.iter_mut().for_each(|x| *x /= s);
        out.push(Query {
            x: on_hyperplane(&w),
            class: Class::Extension,
            expect: Expect::Properties,
        });
        // The rounded centre of a ridge (2D: of a facet), and next to it.
        let f = p.facets[(rng.next_u64() % p.facets.len() as u64) as usize];
        let skip = (rng.next_u64() % N as u64) as usize;
        let ridge: Vec<usize> = if N == 2 {
            f.to_vec()
        } else {
            (0..N).filter(|&i| i != skip).map(|i| f[i]).collect()
        };
        let centre: Point<f64, N> =
            ridge.iter().map(|&i| p.exact[i]).sum::<Point<f64, N>>() / ridge.len() as f64;
        let share: Vec<(usize, f64)> = ridge
            .iter()
            .map(|&i| (i, 1.0 / ridge.len() as f64))
            .collect();
        let translated = 1.0 + p.translation.norm() / size;
        out.push(Query {
            x: to_t(&centre),
            class: Class::Ridge,
            expect: Expect::Near(share.clone(), near_tol * translated),
        });
        let r = offset(rng);
        out.push(Query {
            x: to_t(&(centre + unit::<N>(rng) * (r * size))),
            class: Class::NearRidge,
            expect: if r <= cont {
                Expect::Near(share, near_tol * translated)
            } else {
                Expect::Properties
            },
        });
        // Far away, and anywhere around.
        let r = 10f64.powf(rng.uniform(1.0, T::FAR));
        out.push(Query {
            x: to_t(&(p.centre + unit::<N>(rng) * (r * size))),
            class: Class::Far,
            expect: Expect::Properties,
        });
        out.push(Query {
            x: to_t(&(p.centre + rng.point::<N>(1.5 * size))),
            class: Class::Around,
            expect: Expect::Properties,
        });
    }
    out
}

/// `a - b` exactly, as a pair (Knuth's two-sum).
fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let s = a - b;
    let bb = s - a;
    (s, (a - (s - bb)) - (b + bb))
}

/// `(b - a) x (x - a)` to about 1e-30 relative (differences exact, products with their
/// rounding errors), and the scale it is relative to.
fn cross_exact(a: &Point<f64, 2>, b: &Point<f64, 2>, x: &Point<f64, 2>) -> (f64, f64) {
    let (ux, ux_lo) = two_diff(b[0], a[0]);
    let (uy, uy_lo) = two_diff(b[1], a[1]);
    let (vx, vx_lo) = two_diff(x[0], a[0]);
    let (vy, vy_lo) = two_diff(x[1], a[1]);
    let p1 = ux * vy;
    let e1 = ux.mul_add(vy, -p1);
    let p2 = uy * vx;
    let e2 = uy.mul_add(vx, -p2);
    let cross = (p1 - p2) + (e1 - e2) + (ux * vy_lo + ux_lo * vy) - (uy * vx_lo + uy_lo * vx);
    (cross, (ux.abs() + uy.abs()) * (vx.abs() + vy.abs()))
}

/// The sign of `(b - a) x (x - a)` (zero when it is below the error of [`cross_exact`]).
fn orientation(a: &Point<f64, 2>, b: &Point<f64, 2>, x: &Point<f64, 2>) -> f64 {
    let (cross, scale) = cross_exact(a, b, x);
    if cross.abs() <= 1e-30 * scale {
        0.0
    } else {
        cross.signum()
    }
}

/// Whether `x` lies on the line through `a` and `b` to 1e-28 relative: beyond the precision
/// of `f64`, where Floater–Hormann–Kós has a pole when outside the polygon (next to a vertex,
/// from outside, it has poles on both edges' lines arbitrarily close).
fn on_line(a: &Point<f64, 2>, b: &Point<f64, 2>, x: &Point<f64, 2>) -> bool {
    let (cross, scale) = cross_exact(a, b, x);
    cross.abs() <= 1e-28 * scale
}

/// Evaluates every query, checks it, and compares `evaluate_rows` with the single points.
/// `family` is `Some` for the family (no error allowed anywhere); for the classic
/// constructions only Floater–Hormann–Kós may report a pole, on an edge's line.
fn check<T: Float, const N: usize, C: BarycentricCoordinates<T, N>>(
    coords: &C,
    p: &Placed<T, N>,
    _family: Option<()>,
    rng: &mut Rng,
    cx: &mut Context<'_>,
) {
    let mut qs = queries(p, rng);
    qs.retain(|q| cx.classes.contains(&q.class));
    let n = coords.vertex_count();
    let eps = T::eps();
    let mut ws = Workspace::new();
    let mut done: Vec<(usize, Vec<T>)> = Vec::new();
    let fhk = matches!(
        cx.kind,
        Kind::Wachspress | Kind::FhkMeanValue | Kind::DiscreteHarmonic
    );
    for (qi, q) in qs.iter().enumerate() {
        let mut l = vec![T::zero(); n];
        let result = coords.evaluate(&q.x, &mut ws, &mut l);
        let xf: Point<f64, N> = q.x.map(Into::into);
        let tally = cx
            .report
            .tally
            .entry((cx.kind, cx.scalar, q.class))
            .or_default();
        tally.queries += 1;
        cx.report.queries += 1;
        let mut failed: Vec<(Check, String)> = Vec::new();
        match result {
            Err(EvalError::Undefined) if fhk && N == 2 => {
                let two = |q: &Point<f64, N>| Point::<f64, 2>::new(q[0], q[1]);
                let x2 = two(&xf);
                let edge = |i: usize| (two(&p.exact[i]), two(&p.exact[(i + 1) % n]));
                // Outside the (convex) polygon: on the far side of some edge's line.
                let sides: Vec<f64> = (0..n)
                    .map(|i| {
                        let (a, b) = edge(i);
                        orientation(&a, &b, &x2)
                    })
                    .collect();
                let ccw =
                    orientation(&two(&p.exact[0]), &two(&p.exact[1]), &two(&p.exact[2])) > 0.0;
                let outside = sides.iter().any(|&o| if ccw { o < 0.0 } else { o > 0.0 });
                let pole = outside
                    && (0..n).any(|i| {
                        let (a, b) = edge(i);
                        on_line(&a, &b, &x2)
                    });
                if pole {
                    tally.allowed += 1;
                } else {
                    failed.push((Check::Error, "Undefined off the edges' lines".into()));
                }
            }
            Err(e) => failed.push((Check::Error, format!("{e:?}"))),
            Ok(()) => {
                done.push((qi, l.clone()));
                let lf: Vec<f64> = l.iter().map(|v| (*v).into()).collect();
                failed.extend(properties(&lf, p, &xf, eps));
                failed.extend(expectation(&lf, &q.expect, eps));
            }
        }
        if !failed.is_empty() {
            let tally = cx
                .report
                .tally
                .entry((cx.kind, cx.scalar, q.class))
                .or_default();
            tally.failed += 1;
            for (c, _) in &failed {
                *tally.by_check.entry(*c).or_default() += 1;
            }
            for (c, msg) in failed {
                let detail = format!("x = {:?}: {msg}", xf.as_slice());
                cx.fail(q.class, c, detail);
            }
        }
    }
    // Batches: the points that evaluated, shuffled, through evaluate_rows.
    let mut order: Vec<usize> = (0..done.len()).collect();
    for i in (1..order.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let points: Vec<Point<T, N>> = order.iter().map(|&k| qs[done[k].0].x).collect();
    let mut rows = vec![T::zero(); points.len() * n];
    match coords.evaluate_rows(&points, &mut ws, &mut rows) {
        Err(e) => cx.fail(Class::Around, Check::Batch, format!("evaluate_rows: {e:?}")),
        Ok(()) => {
            for (row, &k) in rows.chunks_exact(n).zip(&order) {
                cx.report.batch_rows += 1;
                let (qi, single) = &done[k];
                let same = row.iter().zip(single).all(|(a, b)| a.to_bits_eq(*b));
                if !same {
                    let class = qs[*qi].class;
                    let t = cx
                        .report
                        .tally
                        .entry((cx.kind, cx.scalar, class))
                        .or_default();
                    t.failed += 1;
                    *t.by_check.entry(Check::Batch).or_default() += 1;
                    let xf: Point<f64, N> = qs[*qi].x.map(Into::into);
                    cx.fail(
                        class,
                        Check::Batch,
                        format!("x = {:?}: row differs from evaluate", xf.as_slice()),
                    );
                }
            }
        }
    }
}

/// Bitwise equality of two scalars (via their `f64` value and sign, which is exact for `f32`
/// and `f64`).
trait BitsEq {
    fn to_bits_eq(self, other: Self) -> bool;
}
impl<T: Float> BitsEq for T {
    fn to_bits_eq(self, other: Self) -> bool {
        let (a, b): (f64, f64) = (self.into(), other.into());
        a.to_bits() == b.to_bits()
    }
}

/// Non-finite values, partition of unity, linear precision.
fn properties<T: Float, const N: usize>(
    l: &[f64],
    p: &Placed<T, N>,
    x: &Point<f64, N>,
    eps: f64,
) -> Vec<(Check, String)> {
    let mut out = Vec::new();
    if l.iter().any(|v| !v.is_finite()) {
        out.push((Check::NonFinite, format!("lambda = {}", brief(l))));
        return out;
    }
    let abs: f64 = l.iter().map(|v| v.abs()).sum();
    let sum: f64 = l.iter().sum();
    let pu = (sum - 1.0).abs() / abs;
    if pu > 450.0 * eps {
        out.push((
            Check::Partition,
            format!("|sum - 1| / sum|lambda| = {pu:e}, lambda = {}", brief(l)),
        ));
    }
    let mut y = Point::<f64, N>::zeros();
    for (li, v) in l.iter().zip(&p.exact) {
        y += (v - p.centre) / p.size * *li;
    }
    let xs = (x - p.centre) / p.size;
    let lp = robust_norm(&(y - xs)) / (robust_norm(&xs).max(1.0) * abs);
    if lp.is_nan() || lp > 4500.0 * eps {
        out.push((
            Check::Linear,
            format!(
                "|sum lambda P - x| / (max(size, distance) sum|lambda|) = {lp:e} (distance {:e} sizes), lambda = {}",
                robust_norm(&xs),
                brief(l)
            ),
        ));
    }
    out
}

/// The Euclidean norm without overflow (the residuals of points 1e300 away).
pub fn robust_norm<const N: usize>(v: &Point<f64, N>) -> f64 {
    let m = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if m == 0.0 || !m.is_finite() {
        m
    } else {
        (v / m).norm() * m
    }
}

fn expectation(l: &[f64], expect: &Expect, eps: f64) -> Vec<(Check, String)> {
    let value =
        |e: &[(usize, f64)], i: usize| e.iter().find(|(j, _)| *j == i).map_or(0.0, |(_, v)| *v);
    match expect {
        Expect::Properties => vec![],
        Expect::Exact(e) => {
            if (0..l.len()).all(|i| l[i] == value(e, i)) {
                vec![]
            } else {
                vec![(Check::Exact, format!("expected {e:?}, got {}", brief(l)))]
            }
        }
        Expect::Facet(e) => {
            let off = (0..l.len()).any(|i| e.iter().all(|(j, _)| *j != i) && l[i] != 0.0);
            let err = e.iter().fold(0.0f64, |m, (i, v)| m.max((l[*i] - v).abs()));
            if off || err.is_nan() || err > 1024.0 * eps {
                vec![(
                    Check::Exact,
                    format!(
                        "on the facet: expected {e:?} (zero elsewhere), got {} (error {err:e})",
                        brief(l)
                    ),
                )]
            } else {
                vec![]
            }
        }
        Expect::Near(e, tol) => {
            let err = (0..l.len()).fold(0.0f64, |m, i| m.max((l[i] - value(e, i)).abs()));
            if err <= *tol {
                vec![]
            } else {
                vec![(
                    Check::Continuity,
                    format!(
                        "next to the boundary: expected {e:?}, got {} (error {err:e})",
                        brief(l)
                    ),
                )]
            }
        }
    }
}

/// The first values of a coordinate vector, for messages.
fn brief(l: &[f64]) -> String {
    let shown: Vec<String> = l.iter().take(8).map(|v| format!("{v:e}")).collect();
    if l.len() > 8 {
        format!("[{}, ... ({} values)]", shown.join(", "), l.len())
    } else {
        format!("[{}]", shown.join(", "))
    }
}
