//! The crate's side of the CGAL comparison of issue 13 (`benches/cgal/`): the same functions on
//! the same polygons and query points as `benches/cgal/bench_cgal2d.cpp`, one thread, best of
//! several repeats, one line per case in its format
//! (`method polygon n points seconds ns_per_point ns_per_point_per_vertex checksum`):
//! mean value coordinates (`MeanValue2d`) and the family with `c = 1`, `beta = 1` on all points
//! of both polygons; Wachspress and discrete harmonic coordinates (`FloaterHormannKos`, alpha 0
//! and 2) on the points strictly inside the convex polygon. `benches/cgal/compare.py` runs it
//! and CGAL's program in alternation and prints the table of ratios.
//!
//! ```sh
//! cargo run --release --example speed_table -- [--points N] [--repeats R] [--only-n N] [--offset K]
//! ```
//!
//! `--only-n N` (repeatable) runs polygons of `N` vertices instead of the fixed 8, 32, 128, 512.
//! `--offset K` writes into the output buffer shifted by `K` doubles (`vec![0.0; len + K]`
//! from `K` on): where the output starts relative to a page decides how fast the rows stream
//! out at some sizes (see the README's performance section). CGAL's program takes neither
//! `--offset` nor sizes other than the fixed ones, so run them with this program alone, not
//! through `compare.py`.

use gbc::batch::evaluate_batch;
use gbc::shapes::{self, SplitMix64};
use gbc::{
    BarycentricCoordinates, ControlShape, FloaterHormannKos, MeanValue2d, Point, YanSchaefer,
};
use std::time::Instant;

/// Best wall time of `repeats` runs (more while under half a second in all, at most 100),
/// and the checksum of CGAL's program (`sum_k out[k] (k % 7 + 1)`).
fn time<C: BarycentricCoordinates<f64, 2>>(
    c: &C,
    pts: &[Point<f64, 2>],
    repeats: usize,
    offset: usize,
) -> (f64, f64) {
    let n = c.vertex_count();
    let mut buffer = vec![0.0; pts.len() * n + offset];
    let out = &mut buffer[offset..];
    // (On stderr, which compare.py does not read: where the rows start in a page.)
    eprintln!(
        "# output starts {} bytes into a page",
        out.as_ptr() as usize % 4096
    );
    let (mut best, mut spent, mut rep) = (f64::INFINITY, 0.0, 0);
    while rep < repeats || (spent < 0.5 && rep < 100) {
        let t = Instant::now();
        evaluate_batch(c, pts, out).expect("the workloads evaluate");
        let s = t.elapsed().as_secs_f64();
        best = best.min(s);
        spent += s;
        rep += 1;
    }
    let sum = out
        .iter()
        .enumerate()
        .map(|(k, v)| v * (k % 7 + 1) as f64)
        .sum();
    (best, sum)
}

fn line(method: &str, set: &str, n: usize, count: usize, (best, sum): (f64, f64)) {
    let ns = best * 1e9 / count as f64;
    println!(
        "{method} {set} {n} {count} {best:.6} {ns:.2} {:.4} {sum:.10e}",
        ns / n as f64
    );
}

/// Strictly inside the convex counter-clockwise polygon `v`.
fn inside(v: &[Point<f64, 2>], x: &Point<f64, 2>) -> bool {
    (0..v.len()).all(|k| {
        let (a, b) = (v[k], v[(k + 1) % v.len()]);
        (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0]) > 0.0
    })
}

fn main() {
    let (mut count, mut repeats, mut only, mut offset) = (100_000usize, 5usize, Vec::new(), 0);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || -> usize {
            args.next().and_then(|v| v.parse().ok()).unwrap_or_else(|| {
                eprintln!("{a} needs a number");
                std::process::exit(2)
            })
        };
        match a.as_str() {
            "--points" => count = value(),
            "--repeats" => repeats = value(),
            "--only-n" => only.push(value()),
            "--offset" => offset = value(),
            _ => {
                eprintln!(
                    "usage: speed_table [--points N] [--repeats R] [--only-n N]... [--offset K]"
                );
                std::process::exit(2)
            }
        }
    }
    let pts: Vec<Point<f64, 2>> = SplitMix64(2019).points(count, -1.2, 1.2);
    println!(
        "# speed_table: gbc, seed 2019, points {count}, repeats {repeats}, 1 thread, offset {offset}"
    );
    // The fixed sizes, or the ones asked for (any n >= 3).
    let sizes = if only.is_empty() {
        vec![8usize, 32, 128, 512]
    } else {
        only
    };
    for n in sizes {
        for kind in ["convex", "star"] {
            let v = if kind == "star" {
                shapes::star_polygon(n, 1.0, 0.5)
            } else {
                shapes::regular_polygon(n, 1.0)
            };
            let mv = MeanValue2d::new(v.clone()).expect("a simple polygon");
            line(
                "mvc/gbc",
                kind,
                n,
                pts.len(),
                time(&mv, &pts, repeats, offset),
            );
            let shape = ControlShape::polygon(v.clone()).expect("a polygon");
            let ys = YanSchaefer::standard(shape).expect("a polygon");
            line(
                "ys_c1_b1/gbc",
                kind,
                n,
                pts.len(),
                time(&ys, &pts, repeats, offset),
            );
            if kind == "convex" {
                let ins: Vec<Point<f64, 2>> =
                    pts.iter().copied().filter(|x| inside(&v, x)).collect();
                let set = "convex_inside";
                let wp = FloaterHormannKos::wachspress(v.clone()).expect("convex");
                line(
                    "wp/gbc",
                    set,
                    n,
                    ins.len(),
                    time(&wp, &ins, repeats, offset),
                );
                let dh = FloaterHormannKos::discrete_harmonic(v.clone()).expect("convex");
                line(
                    "dh/gbc",
                    set,
                    n,
                    ins.len(),
                    time(&dh, &ins, repeats, offset),
                );
            }
        }
    }
}
