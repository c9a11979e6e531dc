//! Times the generic (3D) evaluation on an icosphere, one point at a time and in a batch (a
//! profiling aid; the reference numbers come from `cargo bench`).
//!
//! `cargo run --release --example profile_3d -- [subdivision levels] [points]`
use gbc::batch::evaluate_batch;
use gbc::{shapes, BarycentricCoordinates, ControlShape, Point, Workspace, YanSchaefer};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1).filter_map(|a| a.parse().ok());
    let levels: usize = args.next().unwrap_or(3);
    let m: usize = args.next().unwrap_or(2000);
    let (v, f) = shapes::icosphere::<f64>(levels);
    let c = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    let (n, pairs) = (c.vertex_count(), c.active_pair_count());
    let points: Vec<Point<f64, 3>> = (0..m)
        .map(|i| {
            let t = i as f64 / m as f64;
            Point::from([2.4 * t - 1.2, 1.2 - 2.4 * ((t * 7919.0) % 1.0), 0.3])
        })
        .collect();
    let per = |start: Instant| start.elapsed().as_nanos() as f64 / (m * pairs) as f64;
    // The best of three runs of each.
    let (mut single, mut batch) = (f64::INFINITY, f64::INFINITY);
    let mut ws = Workspace::new();
    let mut row = vec![0.0; n];
    let mut out = vec![1.0; m * n];
    let mut acc = 0.0;
    for _ in 0..3 {
        acc = 0.0;
        let start = Instant::now();
        for x in &points {
            c.evaluate(x, &mut ws, &mut row).unwrap();
            acc += row[0];
        }
        single = single.min(per(start));
        let start = Instant::now();
        evaluate_batch(&c, &points, &mut out).unwrap();
        batch = batch.min(per(start));
    }
    let check: f64 = out.iter().step_by(n).sum();
    println!(
        "{pairs} pairs: {single:.2} ns per point per pair one by one, {batch:.2} in a batch \
         (checksums {acc:.6} {check:.6})"
    );
}
