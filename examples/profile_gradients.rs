//! Times values alone against values with gradients in a batch on the gradients' fixed
//! workloads (a quick profiling aid; the reference numbers come from `cargo bench`, group
//! `gradients/`).
//!
//! `cargo run --release --example profile_gradients -- [2|3|4] [repeats] [values|gradients|both|single] [2D vertices] [points]`
//!
//! (`single`: values and gradients one point at a time, `evaluate` against
//! `evaluate_with_gradients`.)
use gbc::batch::{evaluate_batch, gradient_batch};
use gbc::shapes::SplitMix64;
use gbc::{shapes, BarycentricCoordinates, ControlShape, Point, Workspace, YanSchaefer};
use std::time::Instant;

fn time<const N: usize>(coords: &YanSchaefer<f64, N>, count: usize, repeats: usize, what: &str) {
    let pts: Vec<Point<f64, N>> = SplitMix64(2019).points(count, -1.2, 1.2);
    let n = coords.vertex_count();
    let mut out = vec![0.0; count * n];
    let mut grads = vec![0.0; count * n * N];
    let (mut values, mut with) = (f64::INFINITY, f64::INFINITY);
    let mut ws = Workspace::new();
    for _ in 0..repeats {
        if what == "single" {
            let start = Instant::now();
            for (p, row) in pts.iter().zip(out.chunks_exact_mut(n)) {
                coords.evaluate(p, &mut ws, row).unwrap();
            }
            values = values.min(start.elapsed().as_nanos() as f64 / count as f64);
            let start = Instant::now();
            let rows = out.chunks_exact_mut(n).zip(grads.chunks_exact_mut(n * N));
            for (p, (row, grad)) in pts.iter().zip(rows) {
                coords
                    .evaluate_with_gradients(p, &mut ws, row, grad)
                    .unwrap();
            }
            with = with.min(start.elapsed().as_nanos() as f64 / count as f64);
            continue;
        }
        if what != "gradients" {
            let start = Instant::now();
            evaluate_batch(coords, &pts, &mut out).unwrap();
            values = values.min(start.elapsed().as_nanos() as f64 / count as f64);
        }
        if what != "values" {
            let start = Instant::now();
            gradient_batch(coords, &pts, &mut out, &mut grads).unwrap();
            with = with.min(start.elapsed().as_nanos() as f64 / count as f64);
        }
    }
    println!(
        "N = {N}, n = {n}: values {values:.1} ns per point, with gradients {with:.1} (x{:.2}); \
         checksum {:.6}",
        with / values,
        grads.iter().step_by(7).sum::<f64>()
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dim: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(2);
    let repeats: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(5);
    let what = args.next().unwrap_or_else(|| "both".into());
    let polygon: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(128);
    let count: Option<usize> = args.next().and_then(|a| a.parse().ok());
    match dim {
        2 => {
            let shape = ControlShape::polygon(shapes::regular_polygon(polygon, 1.0)).unwrap();
            time(
                &YanSchaefer::standard(shape).unwrap(),
                count.unwrap_or(100_000),
                repeats,
                &what,
            );
        }
        3 => {
            let (v, f) = shapes::icosphere(2);
            let shape = ControlShape::new(v, f).unwrap();
            time(
                &YanSchaefer::standard(shape).unwrap(),
                count.unwrap_or(20_000),
                repeats,
                &what,
            );
        }
        _ => {
            let (v, f) = shapes::cross_polytope::<f64, 4>();
            let shape = ControlShape::new(v, f).unwrap();
            time(
                &YanSchaefer::standard(shape).unwrap(),
                count.unwrap_or(10_000),
                repeats,
                &what,
            );
        }
    }
}
