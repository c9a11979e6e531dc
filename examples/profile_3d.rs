//! Times the generic (3D) evaluation on an icosphere (a profiling aid; the reference numbers
//! come from `cargo bench`).
use gbc::{shapes, BarycentricCoordinates, ControlShape, Point, Workspace, YanSchaefer};
fn main() {
    let levels: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let (v, f) = shapes::icosphere::<f64>(levels);
    let c = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
    let pairs = c.active_pair_count();
    let mut ws = Workspace::new();
    let mut out = vec![0.0; c.vertex_count()];
    let m = 2000;
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..m {
        let t = i as f64 / m as f64;
        let x = Point::from([2.4 * t - 1.2, 1.2 - 2.4 * ((t * 7919.0) % 1.0), 0.3]);
        c.evaluate(&x, &mut ws, &mut out).unwrap();
        acc += out[0];
    }
    let ns = start.elapsed().as_nanos() as f64 / (m * pairs) as f64;
    println!("{ns:.2} ns per point per pair ({pairs} pairs, checksum {acc:.6})");
}
