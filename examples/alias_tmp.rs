use gbc::batch::{evaluate_batch, par_evaluate_batch};
use gbc::{shapes, ControlShape, Point, YanSchaefer};
use std::time::Instant;
struct SplitMix(u64);
impl SplitMix {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }
}
fn main() {
    let mut a = std::env::args()
        .skip(1)
        .map(|s| s.parse::<usize>().unwrap());
    let n = a.next().unwrap();
    let m = a.next().unwrap();
    let star = a.next().unwrap_or(0) == 1;
    let v = if star {
        shapes::star_polygon(n, 1.0, 0.5)
    } else {
        shapes::regular_polygon(n, 1.0)
    };
    let c = YanSchaefer::standard(ControlShape::polygon(v).unwrap()).unwrap();
    let mut rng = SplitMix(2019);
    let points: Vec<Point<f64, 2>> = (0..m)
        .map(|_| Point::from_fn(|_, _| rng.uniform(-1.2, 1.2)))
        .collect();
    let mut buf = vec![1.0; m * n];
    let (mut best, mut bestp) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..30 {
        let s = Instant::now();
        evaluate_batch(&c, &points, &mut buf).unwrap();
        best = best.min(s.elapsed().as_nanos() as f64 / m as f64);
        let s = Instant::now();
        par_evaluate_batch(&c, &points, &mut buf).unwrap();
        bestp = bestp.min(s.elapsed().as_nanos() as f64 / m as f64);
    }
    println!(
        "n = {n} m = {m} star {star}: {best:.2} ns/pt sequential, {bestp:.2} parallel, {:.2}x",
        best / bestp
    );
}
