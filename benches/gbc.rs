//! The fixed workloads of the speed issue, defined exactly so other libraries can run them:
//! - 2D: the regular n-gon of radius 1 at the origin, and the star polygon with vertex k at angle
//!   2 pi k / n and radius 1 (k even) or 0.5 (k odd), n = 8, 32, 128, 512; 100 000 query points
//!   uniform in [-1.2, 1.2]^2 (SplitMix64, seed 2019);
//! - 3D: icospheres with 42, 162, 642 vertices; 20 000 points in [-1.2, 1.2]^3;
//! - 4D and 5D cross-polytope boundaries; 10 000 points in [-1.2, 1.2]^N.
//!
//! Throughput is reported per point; divide by the vertex (2D) or pair (N-D) count for the
//! per-point-per-vertex figures of the README.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gbc::batch::{evaluate_batch, gradient_batch, par_evaluate_batch};
use gbc::shapes::SplitMix64;
use gbc::{
    shapes, BarycentricCoordinates, ControlShape, FloaterHormannKos, MeanValue2d, MeanValue3d,
    Point, Weighting, Workspace, YanSchaefer,
};
use std::f64::consts::PI;
use std::time::Duration;

fn points<const N: usize>(count: usize) -> Vec<Point<f64, N>> {
    SplitMix64(2019).points(count, -1.2, 1.2)
}

fn polygon(n: usize, star: bool) -> Vec<Point<f64, 2>> {
    if star {
        shapes::star_polygon(n, 1.0, 0.5)
    } else {
        shapes::regular_polygon(n, 1.0)
    }
}

/// An open non-manifold sheet: three fins of k x k squares (two triangles each) sharing the
/// spine along the x axis, at 120 degrees; k = 7 gives 176 vertices and 294 triangles.
fn three_fins(k: usize) -> (Vec<Point<f64, 3>>, Vec<[usize; 3]>) {
    let mut v: Vec<Point<f64, 3>> = (0..=k)
        .map(|i| Point::from([2.0 * i as f64 / k as f64 - 1.0, 0.0, 0.0]))
        .collect();
    let mut f = Vec::new();
    for fin in 0..3 {
        let t = 2.0 * PI * fin as f64 / 3.0 + 0.3;
        let (c, s) = (t.cos(), t.sin());
        let base = v.len();
        for j in 1..=k {
            for i in 0..=k {
                let h = j as f64 / k as f64;
                let x = 2.0 * i as f64 / k as f64 - 1.0;
                v.push(Point::from([x, h * c, h * s + 0.1 * x * h]));
            }
        }
        let id = |i: usize, j: usize| {
            if j == 0 {
                i
            } else {
                base + (j - 1) * (k + 1) + i
            }
        };
        for j in 0..k {
            for i in 0..k {
                f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    (v, f)
}

/// A random closed 4D complex: the cross-polytope boundary, stellar-subdivided twice (each
/// tetrahedron split at its centroid, pushed to the unit sphere), vertices perturbed by up to
/// 0.05 (SplitMix64, seed 4): 256 facets.
fn random_closed_4d() -> (Vec<Point<f64, 4>>, Vec<[usize; 4]>) {
    let (mut v, mut f) = shapes::cross_polytope::<f64, 4>();
    for _ in 0..2 {
        let mut g = Vec::new();
        for t in f {
            let m: Point<f64, 4> = t.iter().map(|&i| v[i]).sum::<Point<f64, 4>>().normalize();
            v.push(m);
            let mi = v.len() - 1;
            for k in 0..4 {
                let mut u = t;
                u[k] = mi;
                g.push(u);
            }
        }
        f = g;
    }
    let mut rng = SplitMix64(4);
    for p in v.iter_mut() {
        *p += Point::from_fn(|_, _| rng.uniform(-0.05, 0.05));
    }
    (v, f)
}

/// A benchmark group with the settings every workload shares, counting points.
fn group<'a>(
    c: &'a mut Criterion,
    name: &str,
    points: usize,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .throughput(Throughput::Elements(points as u64));
    g
}

fn run<const N: usize, C: BarycentricCoordinates<f64, N> + Sync>(
    c: &mut Criterion,
    name: &str,
    id: String,
    coords: &C,
    pts: &[Point<f64, N>],
) {
    let mut g = group(c, name, pts.len());
    let mut out = vec![0.0; pts.len() * coords.vertex_count()];
    g.bench_function(BenchmarkId::new("sequential", &id), |b| {
        b.iter(|| evaluate_batch(coords, pts, &mut out).unwrap())
    });
    g.bench_function(BenchmarkId::new("parallel", &id), |b| {
        b.iter(|| par_evaluate_batch(coords, pts, &mut out).unwrap())
    });
    g.finish();
}

/// The same work one point at a time through `evaluate` (what a loop without the batch
/// functions costs).
fn run_one_by_one<const N: usize, C: BarycentricCoordinates<f64, N>>(
    c: &mut Criterion,
    name: &str,
    id: String,
    coords: &C,
    pts: &[Point<f64, N>],
) {
    let mut g = group(c, name, pts.len());
    let n = coords.vertex_count();
    let mut out = vec![0.0; pts.len() * n];
    let mut ws = Workspace::new();
    g.bench_function(BenchmarkId::new("one_by_one", &id), |b| {
        b.iter(|| {
            for (x, row) in pts.iter().zip(out.chunks_exact_mut(n)) {
                coords.evaluate(x, &mut ws, row).unwrap();
            }
        })
    });
    g.finish();
}

fn bench_2d(c: &mut Criterion) {
    let pts = points::<2>(100_000);
    for n in [8usize, 32, 128, 512] {
        for star in [false, true] {
            let name = format!("{}{n}", if star { "star" } else { "regular" });
            let v = polygon(n, star);
            let shape = ControlShape::polygon(v.clone()).unwrap();
            let ys = YanSchaefer::standard(shape.clone()).unwrap();
            run(c, "2d/ys_c1_beta1", name.clone(), &ys, &pts);
            if n == 128 {
                run_one_by_one(c, "2d/ys_c1_beta1", name.clone(), &ys, &pts);
            }
            let ys = YanSchaefer::new(shape, 2.0, Weighting::ridge_distance(1.0)).unwrap();
            run(c, "2d/ys_cr_beta2", name.clone(), &ys, &pts);
            let mv = MeanValue2d::new(v.clone()).unwrap();
            run(c, "2d/mean_value", name.clone(), &mv, &pts);
            if !star && (n == 32 || n == 512) {
                // Beyond the fixed workloads: Wachspress coordinates (defined inside, with poles
                // outside the polygon; the points that hit a pole are left out).
                let inside: Vec<Point<f64, 2>> =
                    pts.iter().copied().filter(|p| p.norm() < 0.95).collect();
                let wp = FloaterHormannKos::wachspress(v).unwrap();
                run(c, "2d/wachspress_inside", name.clone(), &wp, &inside);
                run_one_by_one(c, "2d/wachspress_inside", name, &wp, &inside);
            }
        }
    }
}

/// Beyond the fixed workloads: the star polygons as open polylines (the 2D path for shapes that
/// are not closed polygons: polylines, skeletons, graphs).
fn bench_polyline(c: &mut Criterion) {
    let pts = points::<2>(100_000);
    for n in [32usize, 512] {
        let shape = ControlShape::polyline(polygon(n, true)).unwrap();
        let ys = YanSchaefer::standard(shape).unwrap();
        let name = format!("star{n}");
        run(c, "2d/ys_c1_beta1_polyline", name.clone(), &ys, &pts);
        run_one_by_one(c, "2d/ys_c1_beta1_polyline", name, &ys, &pts);
    }
}

fn bench_3d(c: &mut Criterion) {
    let pts = points::<3>(20_000);
    for levels in [1usize, 2, 3] {
        let (v, f) = shapes::icosphere(levels);
        let name = format!("icosphere{}", v.len());
        let ys = YanSchaefer::standard(ControlShape::new(v.clone(), f.clone()).unwrap()).unwrap();
        if levels == 2 {
            run_one_by_one(c, "3d/ys_c1_beta1", name.clone(), &ys, &pts);
        }
        run(c, "3d/ys_c1_beta1", name.clone(), &ys, &pts);
        // (2 000 of the points: a point costs 15 to 80 us here, against 0.6 to 11 above.)
        let mv = MeanValue3d::new(v, f).unwrap();
        run(c, "3d/mean_value", name, &mv, &pts[..2_000]);
    }
}

fn bench_sheet(c: &mut Criterion) {
    let pts = points::<3>(20_000);
    let (v, f) = three_fins(7);
    let ys = YanSchaefer::new(ControlShape::new(v, f).unwrap(), 2.0, Weighting::Unit).unwrap();
    run(c, "3d/ys_c1_beta2", "three_fins176".into(), &ys, &pts);
}

/// Cost is linear in facets (n x2 at fixed points) and in points (x2 at fixed n).
fn bench_scaling(c: &mut Criterion) {
    let pts = points::<2>(100_000);
    for n in [64usize, 128, 256, 512] {
        let ys = YanSchaefer::standard(ControlShape::polygon(polygon(n, true)).unwrap()).unwrap();
        run(c, "scaling/facets", format!("star{n}"), &ys, &pts[..25_000]);
    }
    let ys = YanSchaefer::standard(ControlShape::polygon(polygon(128, true)).unwrap()).unwrap();
    for m in [12_500usize, 25_000, 50_000, 100_000] {
        run(c, "scaling/points", format!("points{m}"), &ys, &pts[..m]);
    }
}

fn bench_nd(c: &mut Criterion) {
    let (v, f) = random_closed_4d();
    let ys = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    run(
        c,
        "nd/ys_c1_beta1",
        "random4d_256".into(),
        &ys,
        &points::<4>(10_000),
    );
    let (v, f) = shapes::cross_polytope::<f64, 4>();
    let ys = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    run(
        c,
        "nd/ys_c1_beta1",
        "cross4".into(),
        &ys,
        &points::<4>(10_000),
    );
    let (v, f) = shapes::cross_polytope::<f64, 5>();
    let ys = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    run(
        c,
        "nd/ys_c1_beta1",
        "cross5".into(),
        &ys,
        &points::<5>(10_000),
    );
}

/// Values alone against values with gradients, one workload per group (so the ratio comes from
/// one run): `evaluate_batch` and `gradient_batch` on the same points.
fn run_gradients<const N: usize, C: BarycentricCoordinates<f64, N>>(
    c: &mut Criterion,
    id: &str,
    coords: &C,
    pts: &[Point<f64, N>],
) {
    let mut g = group(c, &format!("gradients/{id}"), pts.len());
    // (Longer than the other groups: a with_gradients iteration of the icosphere takes
    // 0.2 s.)
    g.measurement_time(Duration::from_secs(5));
    let n = coords.vertex_count();
    let mut out = vec![0.0; pts.len() * n];
    let mut grads = vec![0.0; pts.len() * n * N];
    g.bench_function("values", |b| {
        b.iter(|| evaluate_batch(coords, pts, &mut out).unwrap())
    });
    g.bench_function("with_gradients", |b| {
        b.iter(|| gradient_batch(coords, pts, &mut out, &mut grads).unwrap())
    });
    g.finish();
}

/// The gradients' fixed workloads: the 128-gon (c = 1, beta = 1), the 162-vertex icosphere,
/// the 4D cross-polytope, with the values' points; and `MeanValue3d` on the icosphere (2 000
/// of the points).
fn bench_gradients(c: &mut Criterion) {
    let ys = YanSchaefer::standard(ControlShape::polygon(polygon(128, false)).unwrap()).unwrap();
    run_gradients(c, "regular128", &ys, &points::<2>(100_000));
    let (v, f) = shapes::icosphere(2);
    let ys = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    run_gradients(c, "icosphere162", &ys, &points::<3>(20_000));
    let (v, f) = shapes::icosphere(2);
    let mv = MeanValue3d::new(v, f).unwrap();
    run_gradients(c, "mean_value_icosphere162", &mv, &points::<3>(2_000));
    let (v, f) = shapes::cross_polytope::<f64, 4>();
    let ys = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    run_gradients(c, "cross4", &ys, &points::<4>(10_000));
}

criterion_group!(
    benches,
    bench_gradients,
    bench_2d,
    bench_polyline,
    bench_3d,
    bench_sheet,
    bench_nd,
    bench_scaling
);
criterion_main!(benches);
