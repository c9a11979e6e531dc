use gbc::batch::evaluate_batch;
use gbc::{
    shapes, BarycentricCoordinates, ControlShape, FloaterHormannKos, MeanValue2d, Point, Workspace,
    YanSchaefer,
};
fn time<const N: usize>(
    c: &dyn BarycentricCoordinates<f64, N>,
    points: &[Point<f64, N>],
    one: bool,
    reps: usize,
) -> f64 {
    let n = c.vertex_count();
    let mut out = vec![0.0; points.len() * n];
    let mut el = f64::INFINITY;
    for _ in 0..reps {
        let t = std::time::Instant::now();
        if one {
            let mut ws = Workspace::new();
            for (x, row) in points.iter().zip(out.chunks_exact_mut(n)) {
                c.evaluate(x, &mut ws, row).unwrap();
            }
        } else {
            evaluate_batch(c, points, &mut out).unwrap();
        }
        el = el.min(t.elapsed().as_nanos() as f64 / points.len() as f64);
    }
    std::hint::black_box(&out);
    el
}
fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or("mvc".into());
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(32);
    let m: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(1);
    let one = what.contains("one");
    let el = if what.starts_with("ico") {
        let (v, f) = shapes::icosphere::<f64>(n);
        let c = YanSchaefer::standard(ControlShape::new(v, f).unwrap()).unwrap();
        let points = gbc::shapes::SplitMix64(2019).points::<3>(m, -1.2, 1.2);
        time(&c, &points, one, reps) / c.active_pair_count() as f64
    } else {
        let star = what.contains("star");
        let v = if star {
            shapes::star_polygon(n, 1.0, 0.5)
        } else {
            shapes::regular_polygon(n, 1.0)
        };
        let mut points = gbc::shapes::SplitMix64(2019).points::<2>(m, -1.2, 1.2);
        if what.starts_with("wp") {
            points.retain(|p| p.norm() < 0.95);
        }
        let c: Box<dyn BarycentricCoordinates<f64, 2>> = if what.starts_with("mvc") {
            Box::new(MeanValue2d::new(v).unwrap())
        } else if what.starts_with("wp") {
            Box::new(FloaterHormannKos::wachspress(v).unwrap())
        } else if what.starts_with("poly") {
            Box::new(YanSchaefer::standard(ControlShape::polyline(v).unwrap()).unwrap())
        } else {
            Box::new(YanSchaefer::standard(ControlShape::polygon(v).unwrap()).unwrap())
        };
        time(&*c, &points, one, reps) / n as f64
    };
    println!("{what} n={n}: {el:.3} ns");
}
