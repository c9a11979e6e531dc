//! Times the 2D Yan–Schaefer evaluation on a regular polygon (a quick profiling aid; the
//! reference numbers come from `cargo bench`).
use gbc::{BarycentricCoordinates, ControlShape, Point, Workspace, YanSchaefer};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(128);
    let v: Vec<Point<f64, 2>> = (0..n)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            Point::from([t.cos(), t.sin()])
        })
        .collect();
    let c = YanSchaefer::standard(ControlShape::polygon(v).unwrap()).unwrap();
    let mut ws = Workspace::new();
    let mut out = vec![0.0; n];
    let m = 20_000;
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..m {
        let t = i as f64 / m as f64;
        let x = Point::from([2.4 * t - 1.2, 1.2 - 2.4 * ((t * 7919.0) % 1.0)]);
        c.evaluate(&x, &mut ws, &mut out).unwrap();
        acc += out[0];
    }
    let ns = start.elapsed().as_nanos() as f64 / (m * n) as f64;
    println!("{ns:.2} ns per point per vertex (n = {n}, checksum {acc:.6})");
}
