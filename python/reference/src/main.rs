//! Reference values and timings straight from the `gbc` crate, for the Python package.
//!
//! - `gbc-reference write DIR`: evaluates every construction of the crate (2D to 5D, f64 and
//!   f32, every shape constructor) with the crate's batch functions and writes the inputs and
//!   the results to `DIR` as raw little-endian arrays, listed in `DIR/manifest.json`: the
//!   coordinates, the homogeneous weights, a deformation and, where the crate has them, the
//!   gradients and the deformation's Jacobians. The Python tests rebuild each case from the
//!   same inputs and compare the results bit for bit.
//! - `gbc-reference time DIR ROUNDS`: the crate's fixed 2D workload (the regular 128-gon of
//!   radius 1, 100 000 points uniform in [-1.2, 1.2]^2 from SplitMix64 seed 2019, c = 1,
//!   beta = 1) timed through `batch::evaluate_batch` on one thread, best of `ROUNDS`; writes
//!   the vertices and points to `DIR` so that the Python side times the very same work, and
//!   prints one JSON line.

use gbc::batch::{evaluate_batch, gradient_batch, par_evaluate_batch, par_gradient_batch};
use gbc::{
    shapes, BarycentricCoordinates, Binding, ControlShape, FloaterHormannKos, MeanValue2d,
    MeanValue3d, Point, Real, Weighting, Workspace, YanSchaefer,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `count` points uniform in `[lo, hi]^N`.
fn uniform_points<const N: usize>(seed: u64, count: usize, lo: f64, hi: f64) -> Vec<Point<f64, N>> {
    gbc::shapes::SplitMix64(seed).points(count, lo, hi)
}

/// A scalar type written as raw little-endian bytes.
trait Raw: Real {
    const DTYPE: &'static str;
    fn cast(x: f64) -> Self;
    fn put(self, out: &mut Vec<u8>);
    fn bits(self) -> u64;
}
impl Raw for f64 {
    const DTYPE: &'static str = "<f8";
    fn cast(x: f64) -> Self {
        x
    }
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn bits(self) -> u64 {
        self.to_bits()
    }
}
impl Raw for f32 {
    const DTYPE: &'static str = "<f4";
    fn cast(x: f64) -> Self {
        x as f32
    }
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn bits(self) -> u64 {
        u64::from(self.to_bits())
    }
}

fn cast_points<T: Raw, const N: usize>(p: &[Point<f64, N>]) -> Vec<Point<T, N>> {
    p.iter().map(|x| x.map(<T as Raw>::cast)).collect()
}

fn write_file(path: &Path, bytes: &[u8]) {
    if let Err(e) = std::fs::write(path, bytes) {
        eprintln!("cannot write {}: {e}", path.display());
        std::process::exit(1);
    }
}

/// One case of the manifest: its metadata and arrays, as JSON fields.
struct Case {
    name: String,
    fields: Vec<String>,
    arrays: Vec<String>,
}

/// Writes the arrays of the cases and the manifest.
struct Writer {
    dir: PathBuf,
    cases: Vec<String>,
}

impl Writer {
    fn case(&self, name: &str, class: &str, ctor: &str, beta: f64, alpha: Option<f64>) -> Case {
        let alpha = alpha.map_or("null".to_string(), |a| format!("{a:?}"));
        Case {
            name: name.to_string(),
            fields: vec![
                format!("\"name\": \"{name}\""),
                format!("\"class\": \"{class}\""),
                format!("\"ctor\": \"{ctor}\""),
                format!("\"beta\": {beta:?}"),
                format!("\"alpha\": {alpha}"),
            ],
            arrays: Vec::new(),
        }
    }

    fn raw(&self, case: &mut Case, key: &str, dtype: &str, shape: &[usize], bytes: &[u8]) {
        let file = format!("{}_{key}.bin", case.name);
        write_file(&self.dir.join(&file), bytes);
        let shape: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
        case.arrays.push(format!(
            "\"{key}\": {{\"file\": \"{file}\", \"dtype\": \"{dtype}\", \"shape\": [{}]}}",
            shape.join(", ")
        ));
    }

    fn reals<T: Raw>(&self, case: &mut Case, key: &str, shape: &[usize], values: &[T]) {
        let mut bytes = Vec::with_capacity(values.len() * 8);
        for &v in values {
            v.put(&mut bytes);
        }
        self.raw(case, key, T::DTYPE, shape, &bytes);
    }

    fn points<T: Raw, const N: usize>(&self, case: &mut Case, key: &str, p: &[Point<T, N>]) {
        let flat: Vec<T> = p.iter().flat_map(|x| x.iter().copied()).collect();
        self.reals(case, key, &[p.len(), N], &flat);
    }

    fn indices(&self, case: &mut Case, key: &str, shape: &[usize], values: &[usize]) {
        let mut bytes = Vec::with_capacity(values.len() * 8);
        for &v in values {
            bytes.extend_from_slice(&(v as i64).to_le_bytes());
        }
        self.raw(case, key, "<i8", shape, &bytes);
    }

    fn facets<const N: usize>(&self, case: &mut Case, key: &str, f: &[[usize; N]]) {
        let flat: Vec<usize> = f.iter().flatten().copied().collect();
        self.indices(case, key, &[f.len(), N], &flat);
    }

    /// Evaluates `c` at `x` (coordinates with the crate's batch functions, checking that the
    /// sequential and parallel ones agree), at `wx` (homogeneous weights, one point at a time)
    /// and deforms `x` to the cage `v_new`; writes all of it to the case.
    #[allow(clippy::too_many_arguments)]
    fn finish<T: Raw, const N: usize, C: BarycentricCoordinates<T, N> + Sync>(
        &mut self,
        mut case: Case,
        c: &C,
        v: &[Point<T, N>],
        x: &[Point<T, N>],
        wx: &[Point<T, N>],
        v_new: Option<&[Point<T, N>]>,
    ) {
        let n = c.vertex_count();
        case.fields.push(format!("\"dtype\": \"{}\"", T::DTYPE));
        case.fields.push(format!("\"dim\": {N}"));
        self.points(&mut case, "V", v);
        self.points(&mut case, "X", x);
        let mut lambda = vec![T::zero(); x.len() * n];
        let mut par = vec![T::zero(); x.len() * n];
        let case_name = case.name.clone();
        let fail = |e: gbc::EvalError| -> ! {
            eprintln!("case {case_name}: {e}");
            std::process::exit(1)
        };
        evaluate_batch(c, x, &mut lambda).unwrap_or_else(|e| fail(e));
        par_evaluate_batch(c, x, &mut par).unwrap_or_else(|e| fail(e));
        if lambda.iter().zip(&par).any(|(a, b)| a.bits() != b.bits()) {
            eprintln!("case {}: parallel and sequential batches differ", case.name);
            std::process::exit(1);
        }
        self.reals(&mut case, "coordinates", &[x.len(), n], &lambda);
        if !wx.is_empty() {
            let mut ws = Workspace::new();
            let mut w = vec![T::zero(); wx.len() * n];
            let mut sums = Vec::with_capacity(wx.len());
            for (p, row) in wx.iter().zip(w.chunks_exact_mut(n)) {
                sums.push(c.weights(p, &mut ws, row).unwrap_or_else(|e| fail(e)));
            }
            self.points(&mut case, "X_weights", wx);
            self.reals(&mut case, "w", &[wx.len(), n], &w);
            self.reals(&mut case, "W", &[wx.len()], &sums);
            self.gradients(&mut case, c, wx, v_new);
        }
        if let Some(v_new) = v_new {
            let binding = Binding::new(c, x).unwrap_or_else(|e| fail(e));
            let moved = binding.deform(v_new).unwrap_or_else(|e| fail(e));
            self.points(&mut case, "V_new", v_new);
            self.points(&mut case, "deformed", &moved);
        }
        let mut fields = case.fields;
        fields.push(format!("\"arrays\": {{{}}}", case.arrays.join(", ")));
        self.cases.push(format!("{{{}}}", fields.join(", ")));
    }

    /// The coordinates and their gradients at `wx` (off the boundary: the weights are finite
    /// there) with the crate's batch functions (checking that the sequential, parallel and
    /// one-point results agree bit for bit) and, with `v_new`, the Jacobians of the deformation
    /// of a binding of `wx` (row-major: `J[i, j, k] = d y_j / d x_k`). A construction without
    /// gradients records the crate's message as `gradient_error` instead.
    fn gradients<T: Raw, const N: usize, C: BarycentricCoordinates<T, N> + Sync>(
        &self,
        case: &mut Case,
        c: &C,
        wx: &[Point<T, N>],
        v_new: Option<&[Point<T, N>]>,
    ) {
        let n = c.vertex_count();
        let name = case.name.clone();
        let fail = |e: gbc::EvalError| -> ! {
            eprintln!("case {name} (gradients): {e}");
            std::process::exit(1)
        };
        let mut values = vec![T::zero(); wx.len() * n];
        let mut grads = vec![T::zero(); wx.len() * n * N];
        match gradient_batch(c, wx, &mut values, &mut grads) {
            Ok(()) => {}
            Err(e @ gbc::EvalError::NoGradients) => {
                case.fields.push(format!("\"gradient_error\": \"{e}\""));
                return;
            }
            Err(e) => fail(e),
        }
        let mut par_values = vec![T::zero(); values.len()];
        let mut par_grads = vec![T::zero(); grads.len()];
        par_gradient_batch(c, wx, &mut par_values, &mut par_grads).unwrap_or_else(|e| fail(e));
        let mut one_values = vec![T::zero(); values.len()];
        let mut one_grads = vec![T::zero(); grads.len()];
        let mut ws = Workspace::new();
        for ((x, row), grad) in wx
            .iter()
            .zip(one_values.chunks_exact_mut(n))
            .zip(one_grads.chunks_exact_mut(n * N))
        {
            c.evaluate_with_gradients(x, &mut ws, row, grad)
                .unwrap_or_else(|e| fail(e));
        }
        let same = |a: &[T], b: &[T]| a.iter().zip(b).all(|(x, y)| x.bits() == y.bits());
        if !same(&values, &par_values)
            || !same(&grads, &par_grads)
            || !same(&values, &one_values)
            || !same(&grads, &one_grads)
        {
            eprintln!(
                "case {}: sequential, parallel and one-point gradients differ",
                case.name
            );
            std::process::exit(1);
        }
        self.reals(case, "gradient_values", &[wx.len(), n], &values);
        self.reals(case, "gradients", &[wx.len(), n, N], &grads);
        if let Some(v_new) = v_new {
            let binding = Binding::with_gradients(c, wx).unwrap_or_else(|e| fail(e));
            let jacobians = binding.jacobians(v_new).unwrap_or_else(|e| fail(e));
            let flat: Vec<T> = jacobians
                .iter()
                .flat_map(|j| j.transpose().iter().copied().collect::<Vec<T>>())
                .collect();
            self.reals(case, "jacobians", &[wx.len(), N, N], &flat);
        }
    }

    fn manifest(&self) {
        let mut s = String::from("{\"cases\": [\n");
        let _ = write!(s, "{}", self.cases.join(",\n"));
        s.push_str("\n]}\n");
        write_file(&self.dir.join("manifest.json"), s.as_bytes());
    }
}

fn shape_or_exit<T>(name: &str, r: Result<T, gbc::ShapeError>) -> T {
    r.unwrap_or_else(|e| {
        eprintln!("case {name}: {e}");
        std::process::exit(1)
    })
}

/// Query points for a shape: random ones in a box, the vertices, and the facet centroids (on
/// the boundary).
fn queries<const N: usize>(
    seed: u64,
    count: usize,
    lo: f64,
    hi: f64,
    v: &[Point<f64, N>],
    f: &[[usize; N]],
) -> Vec<Point<f64, N>> {
    let mut x = uniform_points::<N>(seed, count, lo, hi);
    x.extend_from_slice(v);
    for facet in f {
        let sum: Point<f64, N> = facet.iter().map(|&i| v[i]).sum();
        x.push(sum / N as f64);
    }
    x
}

fn segments(n: usize, closed: bool) -> Vec<[usize; 2]> {
    let m = if closed { n } else { n - 1 };
    (0..m).map(|i| [i, (i + 1) % n]).collect()
}

/// A new cage: the old one sheared, stretched and moved, plus a bump that is not affine.
fn moved<const N: usize>(v: &[Point<f64, N>]) -> Vec<Point<f64, N>> {
    v.iter()
        .enumerate()
        .map(|(i, p)| {
            let mut q = *p * 1.25;
            q[0] += 0.5 * p[1] + 3.0;
            q[1] += 0.1 * (i as f64).sin();
            q
        })
        .collect()
}

/// How a Yan–Schaefer case's control shape is made from its vertices (in either precision),
/// and the index arrays the Python side needs to make the same one.
trait Topology<const N: usize> {
    /// The Python constructor: `polygon`, `polyline`, `closed_walk`, `facets`, `with_pairs`.
    fn ctor(&self) -> &'static str;
    fn shape<T: Real>(&self, v: Vec<Point<T, N>>) -> Result<ControlShape<T, N>, gbc::ShapeError>;
    fn write(&self, w: &Writer, case: &mut Case);
}

/// The 2D constructors.
enum Planar {
    Polygon,
    Polyline,
    Walk(Vec<usize>),
}

impl Topology<2> for Planar {
    fn ctor(&self) -> &'static str {
        match self {
            Planar::Polygon => "polygon",
            Planar::Polyline => "polyline",
            Planar::Walk(_) => "closed_walk",
        }
    }
    fn shape<T: Real>(&self, v: Vec<Point<T, 2>>) -> Result<ControlShape<T, 2>, gbc::ShapeError> {
        match self {
            Planar::Polygon => ControlShape::polygon(v),
            Planar::Polyline => ControlShape::polyline(v),
            Planar::Walk(walk) => ControlShape::closed_walk(v, walk),
        }
    }
    fn write(&self, w: &Writer, case: &mut Case) {
        if let Planar::Walk(walk) = self {
            w.indices(case, "walk", &[walk.len()], walk);
        }
    }
}

/// Facets in any dimension, paired by the cyclic rule or explicitly.
struct Facets<const N: usize> {
    facets: Vec<[usize; N]>,
    pairs: Option<Vec<[usize; 2]>>,
}

impl<const N: usize> Topology<N> for Facets<N> {
    fn ctor(&self) -> &'static str {
        if self.pairs.is_some() {
            "with_pairs"
        } else {
            "facets"
        }
    }
    fn shape<T: Real>(&self, v: Vec<Point<T, N>>) -> Result<ControlShape<T, N>, gbc::ShapeError> {
        match &self.pairs {
            None => ControlShape::new(v, self.facets.clone()),
            Some(pairs) => ControlShape::with_pairs(v, self.facets.clone(), pairs),
        }
    }
    fn write(&self, w: &Writer, case: &mut Case) {
        w.facets(case, "F", &self.facets);
        if let Some(pairs) = &self.pairs {
            w.facets(case, "pairs", pairs);
        }
    }
}

/// Where a case is evaluated: coordinates at `x`, weights at `wx`, and whether the points are
/// bound and deformed.
struct Queries<const N: usize> {
    x: Vec<Point<f64, N>>,
    wx: Vec<Point<f64, N>>,
    deform: bool,
}

/// A Yan–Schaefer case in one precision.
fn yan_schaefer_in<T: Raw, const N: usize>(
    w: &mut Writer,
    name: &str,
    v: &[Point<f64, N>],
    topology: &impl Topology<N>,
    (beta, alpha): (f64, Option<f64>),
    q: &Queries<N>,
) {
    let weighting = alpha.map_or(Weighting::Unit, |a| Weighting::ridge_distance(T::cast(a)));
    let shape = shape_or_exit(name, topology.shape(cast_points::<T, N>(v)));
    let c = shape_or_exit(name, YanSchaefer::new(shape, T::cast(beta), weighting));
    let mut case = w.case(name, "YanSchaefer", topology.ctor(), beta, alpha);
    topology.write(w, &mut case);
    let v_new = cast_points::<T, N>(&moved(v));
    w.finish(
        case,
        &c,
        &cast_points::<T, N>(v),
        &cast_points::<T, N>(&q.x),
        &cast_points::<T, N>(&q.wx),
        q.deform.then_some(&v_new[..]),
    );
}

/// A Yan–Schaefer case in f64 and, if `f32_too`, in f32 (named `..._f32`).
fn yan_schaefer<const N: usize>(
    w: &mut Writer,
    name: &str,
    v: &[Point<f64, N>],
    topology: &impl Topology<N>,
    params: (f64, Option<f64>),
    q: &Queries<N>,
    f32_too: bool,
) {
    yan_schaefer_in::<f64, N>(w, name, v, topology, params, q);
    if f32_too {
        yan_schaefer_in::<f32, N>(w, &format!("{name}_f32"), v, topology, params, q);
    }
}

/// Which classic construction a case is.
#[derive(Clone, Copy)]
enum Classic {
    MeanValue2d,
    Wachspress,
    DiscreteHarmonic,
}

/// A classic 2D case in one precision.
fn classic_in<T: Raw>(
    w: &mut Writer,
    name: &str,
    which: Classic,
    v: &[Point<f64, 2>],
    q: &Queries<2>,
) {
    let class = match which {
        Classic::MeanValue2d => "MeanValue2d",
        Classic::Wachspress => "Wachspress",
        Classic::DiscreteHarmonic => "DiscreteHarmonic",
    };
    let case = w.case(name, class, "vertices", 1.0, None);
    let vt = cast_points::<T, 2>(v);
    let (x, wx) = (cast_points::<T, 2>(&q.x), cast_points::<T, 2>(&q.wx));
    let v_new = cast_points::<T, 2>(&moved(v));
    let v_new = q.deform.then_some(&v_new[..]);
    match which {
        Classic::MeanValue2d => {
            let c = shape_or_exit(name, MeanValue2d::new(vt.clone()));
            w.finish(case, &c, &vt, &x, &wx, v_new);
        }
        Classic::Wachspress => {
            let c = shape_or_exit(name, FloaterHormannKos::wachspress(vt.clone()));
            w.finish(case, &c, &vt, &x, &wx, v_new);
        }
        Classic::DiscreteHarmonic => {
            let c = shape_or_exit(name, FloaterHormannKos::discrete_harmonic(vt.clone()));
            w.finish(case, &c, &vt, &x, &wx, v_new);
        }
    }
}

/// 3D mean value coordinates in one precision.
fn mean_value_3d_in<T: Raw>(
    w: &mut Writer,
    name: &str,
    v: &[Point<f64, 3>],
    f: &[[usize; 3]],
    q: &Queries<3>,
) {
    let mut case = w.case(name, "MeanValue3d", "facets", 1.0, None);
    w.facets(&mut case, "F", f);
    let vt = cast_points::<T, 3>(v);
    let c = shape_or_exit(name, MeanValue3d::new(vt.clone(), f.to_vec()));
    let v_new = cast_points::<T, 3>(&moved(v));
    w.finish(
        case,
        &c,
        &vt,
        &cast_points::<T, 3>(&q.x),
        &cast_points::<T, 3>(&q.wx),
        q.deform.then_some(&v_new[..]),
    );
}

fn points_from(p: &[[f64; 2]]) -> Vec<Point<f64, 2>> {
    p.iter().map(|&q| Point::from(q)).collect()
}

fn write_cases(dir: &Path) {
    if let Err(e) = std::fs::create_dir_all(dir) {
        eprintln!("cannot create {}: {e}", dir.display());
        std::process::exit(1);
    }
    let mut w = Writer {
        dir: dir.to_path_buf(),
        cases: Vec::new(),
    };

    // 2D: a concave polygon (the README's cage) with three members of the family.
    let cage = points_from(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]]);
    let q = Queries {
        x: queries::<2>(1, 600, -0.5, 2.5, &cage, &segments(5, true)),
        wx: uniform_points::<2>(2, 200, -0.5, 2.5),
        deform: true,
    };
    for (name, params) in [
        ("ys_concave", (1.0, None)),
        ("ys_concave_beta2_alpha1", (2.0, Some(1.0))),
        ("ys_concave_beta3_alpha05", (3.0, Some(0.5))),
    ] {
        yan_schaefer(&mut w, name, &cage, &Planar::Polygon, params, &q, true);
    }
    classic_in::<f64>(&mut w, "mean_value_2d", Classic::MeanValue2d, &cage, &q);
    classic_in::<f32>(&mut w, "mean_value_2d_f32", Classic::MeanValue2d, &cage, &q);

    // The fixed workload's shape (the 128-gon), where f32 and f64 take different paths.
    let gon = shapes::regular_polygon::<f64>(128, 1.0);
    let q = Queries {
        x: queries::<2>(2019, 3000, -1.2, 1.2, &gon, &segments(128, true)),
        wx: uniform_points::<2>(3, 100, -1.2, 1.2),
        deform: false,
    };
    yan_schaefer(
        &mut w,
        "ys_regular128",
        &gon,
        &Planar::Polygon,
        (1.0, None),
        &q,
        true,
    );

    // A star polyline; a skeleton as a closed walk and as an edge graph; explicit pairs.
    let star = shapes::star_polygon::<f64>(12, 1.0, 0.5);
    let q = Queries {
        x: queries::<2>(4, 600, -1.3, 1.3, &star, &segments(12, false)),
        wx: uniform_points::<2>(5, 100, -1.3, 1.3),
        deform: false,
    };
    yan_schaefer(
        &mut w,
        "ys_polyline",
        &star,
        &Planar::Polyline,
        (1.0, None),
        &q,
        true,
    );
    let skeleton = points_from(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.5], [2.0, -0.5], [1.0, 1.0]]);
    let edges = vec![[0, 1], [1, 2], [1, 3], [1, 4]];
    let q = Queries {
        x: queries::<2>(6, 600, -0.5, 2.5, &skeleton, &edges),
        wx: uniform_points::<2>(7, 100, -0.5, 2.5),
        deform: true,
    };
    let walk = Planar::Walk(vec![0, 1, 3, 1, 2, 1, 4, 1]);
    yan_schaefer(
        &mut w,
        "ys_walk",
        &skeleton,
        &walk,
        (2.0, Some(1.0)),
        &q,
        false,
    );
    let graph = Facets {
        facets: edges,
        pairs: None,
    };
    yan_schaefer(&mut w, "ys_graph", &skeleton, &graph, (1.0, None), &q, true);
    let square = points_from(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    let paired = Facets {
        facets: segments(4, true),
        pairs: Some(vec![[0, 1], [1, 2], [2, 3]]),
    };
    let q = Queries {
        x: queries::<2>(8, 400, -0.5, 1.5, &square, &paired.facets),
        wx: uniform_points::<2>(9, 100, -0.5, 1.5),
        deform: false,
    };
    yan_schaefer(
        &mut w,
        "ys_pairs_2d",
        &square,
        &paired,
        (1.0, Some(2.0)),
        &q,
        false,
    );

    // The Floater–Hormann–Kós family inside a convex polygon (outside it has poles).
    let nonagon = shapes::regular_polygon::<f64>(9, 1.0);
    let mut inside: Vec<Point<f64, 2>> = uniform_points::<2>(20, 800, -1.0, 1.0)
        .into_iter()
        .filter(|p| p.norm() < 0.9)
        .collect();
    inside.extend_from_slice(&nonagon);
    for s in segments(9, true) {
        inside.push((nonagon[s[0]] + nonagon[s[1]]) / 2.0);
    }
    let q = Queries {
        x: inside,
        wx: uniform_points::<2>(21, 200, -0.6, 0.6),
        deform: true,
    };
    for (name, which) in [
        ("wachspress", Classic::Wachspress),
        ("discrete_harmonic", Classic::DiscreteHarmonic),
    ] {
        classic_in::<f64>(&mut w, name, which, &nonagon, &q);
        classic_in::<f32>(&mut w, &format!("{name}_f32"), which, &nonagon, &q);
    }

    // 3D: an icosphere (closed) with two members of the family and mean value coordinates;
    // explicit pairs on a tetrahedron.
    let (ico, ico_f) = shapes::icosphere::<f64>(1);
    let q = Queries {
        x: queries::<3>(10, 800, -1.2, 1.2, &ico, &ico_f),
        wx: uniform_points::<3>(11, 100, -1.2, 1.2),
        deform: true,
    };
    let sphere = Facets {
        facets: ico_f.clone(),
        pairs: None,
    };
    yan_schaefer(&mut w, "ys_icosphere", &ico, &sphere, (1.0, None), &q, true);
    yan_schaefer(
        &mut w,
        "ys_icosphere_beta2_alpha1",
        &ico,
        &sphere,
        (2.0, Some(1.0)),
        &q,
        true,
    );
    mean_value_3d_in::<f64>(&mut w, "mean_value_3d", &ico, &ico_f, &q);
    mean_value_3d_in::<f32>(&mut w, "mean_value_3d_f32", &ico, &ico_f, &q);
    let (tet, tet_f) = shapes::simplex_boundary::<f64, 3>();
    let q = Queries {
        x: queries::<3>(12, 400, -0.5, 1.5, &tet, &tet_f),
        wx: uniform_points::<3>(13, 50, -0.5, 1.5),
        deform: false,
    };
    let tet = (
        tet,
        Facets {
            facets: tet_f,
            pairs: Some(vec![[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]),
        },
    );
    yan_schaefer(
        &mut w,
        "ys_pairs_3d",
        &tet.0,
        &tet.1,
        (1.0, None),
        &q,
        false,
    );

    // 4D and 5D: cross-polytope boundaries.
    fn cross<const N: usize>(w: &mut Writer, name: &str, seed: u64) {
        let (v, f) = shapes::cross_polytope::<f64, N>();
        let q = Queries {
            x: queries::<N>(seed, 400, -1.2, 1.2, &v, &f),
            wx: uniform_points::<N>(seed + 1, 50, -1.2, 1.2),
            deform: true,
        };
        let shape = Facets {
            facets: f,
            pairs: None,
        };
        yan_schaefer(w, name, &v, &shape, (1.0, None), &q, true);
    }
    cross::<4>(&mut w, "ys_cross4", 14);
    cross::<5>(&mut w, "ys_cross5", 16);

    w.manifest();
    println!("wrote {} cases to {}", w.cases.len(), dir.display());
}

/// Times the fixed 2D workload; see the module documentation.
fn time(dir: &Path, rounds: usize) {
    if let Err(e) = std::fs::create_dir_all(dir) {
        eprintln!("cannot create {}: {e}", dir.display());
        std::process::exit(1);
    }
    let v = shapes::regular_polygon::<f64>(128, 1.0);
    let x = uniform_points::<2>(2019, 100_000, -1.2, 1.2);
    let flat = |p: &[Point<f64, 2>]| -> Vec<u8> {
        p.iter()
            .flat_map(|q| q.iter().flat_map(|c| c.to_le_bytes()).collect::<Vec<u8>>())
            .collect()
    };
    write_file(&dir.join("bench_V.bin"), &flat(&v));
    write_file(&dir.join("bench_X.bin"), &flat(&x));
    let c = shape_or_exit(
        "bench",
        ControlShape::polygon(v).and_then(YanSchaefer::standard),
    );
    let n = c.vertex_count();
    let run = |out: &mut [f64]| {
        if let Err(e) = evaluate_batch(&c, &x, out) {
            eprintln!("bench: {e}");
            std::process::exit(1);
        }
    };
    // The benchmark's way: one output buffer, reused (its pages are mapped after the first run).
    let mut out = vec![0.0; x.len() * n];
    run(&mut out);
    let mut reused = f64::INFINITY;
    for _ in 0..rounds {
        let t = Instant::now();
        run(&mut out);
        reused = reused.min(t.elapsed().as_secs_f64());
    }
    // A fresh buffer each time (what a function returning a new matrix pays).
    let mut fresh = f64::INFINITY;
    for _ in 0..rounds {
        let t = Instant::now();
        let mut out = vec![0.0; x.len() * n];
        run(&mut out);
        fresh = fresh.min(t.elapsed().as_secs_f64());
        std::hint::black_box(&out);
    }
    let checksum = out.iter().fold(0u64, |s, v| s.wrapping_add(v.to_bits()));
    println!("{{\"reused\": {reused:?}, \"fresh\": {fresh:?}, \"checksum\": {checksum}}}");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [cmd, dir] if cmd == "write" => write_cases(Path::new(dir)),
        [cmd, dir, rounds] if cmd == "time" => match rounds.parse() {
            Ok(r) if r > 0 => time(Path::new(dir), r),
            _ => {
                eprintln!("ROUNDS must be a positive integer, got {rounds}");
                std::process::exit(2);
            }
        },
        _ => {
            eprintln!("usage: gbc-reference write DIR | gbc-reference time DIR ROUNDS");
            std::process::exit(2);
        }
    }
}
