//! Times the classic coordinates with and without their gradients, in a batch (a quick
//! profiling aid): the 2D mean value and Floater–Hormann–Kós coordinates on a regular polygon,
//! the 3D mean value coordinates on an icosphere. Prints the time per point and the ratio.
//!
//! `cargo run --release --example profile_classic_gradients -- [polygon size] [points]`
use gbc::batch::{evaluate_batch, gradient_batch};
use gbc::{shapes, BarycentricCoordinates, FloaterHormannKos, MeanValue2d, MeanValue3d, Point};
use std::time::Instant;

/// The best of three runs of values alone and of values with gradients, in ns per point.
fn time<const N: usize>(
    c: &dyn BarycentricCoordinates<f64, N>,
    points: &[Point<f64, N>],
) -> (f64, f64) {
    let n = c.vertex_count();
    let (mut values, mut grads) = (vec![0.0; points.len() * n], vec![0.0; points.len() * n * N]);
    let per = |start: Instant| start.elapsed().as_nanos() as f64 / points.len() as f64;
    let (mut v, mut g) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let start = Instant::now();
        evaluate_batch(c, points, &mut values).unwrap();
        v = v.min(per(start));
        let start = Instant::now();
        gradient_batch(c, points, &mut values, &mut grads).unwrap();
        g = g.min(per(start));
    }
    (v, g)
}

fn main() {
    let mut args = std::env::args().skip(1).filter_map(|a| a.parse().ok());
    let n: usize = args.next().unwrap_or(128);
    let m: usize = args.next().unwrap_or(4000);
    let polygon = shapes::regular_polygon::<f64>(n, 1.0);
    let inside: Vec<Point<f64, 2>> = (0..m)
        .map(|i| {
            let t = i as f64 / m as f64;
            Point::from([1.2 * t - 0.6, 0.6 - 1.2 * ((t * 7919.0) % 1.0)])
        })
        .collect();
    let report = |name: &str, (v, g): (f64, f64)| {
        println!(
            "{name:<28} values {v:9.0} ns/point, with gradients {g:9.0} ns/point: {:.2}x",
            g / v
        )
    };
    report(
        "MeanValue2d",
        time(&MeanValue2d::new(polygon.clone()).unwrap(), &inside),
    );
    for alpha in [0.0, 1.0] {
        let c = FloaterHormannKos::new(polygon.clone(), alpha).unwrap();
        report(
            &format!("FloaterHormannKos alpha {alpha}"),
            time(&c, &inside),
        );
    }
    let (v, f) = shapes::icosphere::<f64>(2);
    let c = MeanValue3d::new(v, f).unwrap();
    let points: Vec<Point<f64, 3>> = inside
        .iter()
        .take(m / 8)
        .map(|p| Point::from([p[0], p[1], 0.3]))
        .collect();
    report("MeanValue3d (icosphere 162)", time(&c, &points));
}
