//! Batch, streaming and parallel evaluation agree with point-by-point evaluation.

use super::common::*;
use gbc::batch::{coordinate_matrix, evaluate_batch, for_each_row, par_evaluate_batch};
use gbc::{
    BarycentricCoordinates, ControlShape, EvalError, MeanValue2d, Point, Real, Weighting,
    Workspace, YanSchaefer,
};

#[test]
fn batch_parallel_and_streaming_agree() {
    let v = star_polygon(24);
    let ys = YanSchaefer::standard(ControlShape::polygon(v.clone()).unwrap()).unwrap();
    let mv = MeanValue2d::new(v).unwrap();
    let mut rng = Rng(42);
    let pts: Vec<Point<f64, 2>> = (0..3000).map(|_| rng.point::<2>(1.2)).collect();
    for c in [&ys as &(dyn BarycentricCoordinates<f64, 2> + Sync), &mv] {
        let n = c.vertex_count();
        let seq = coordinate_matrix(c, &pts).unwrap();
        let mut par = vec![0.0; seq.len()];
        par_evaluate_batch(c, &pts, &mut par).unwrap();
        assert_eq!(seq, par, "parallel differs from sequential");
        for (i, x) in pts.iter().enumerate().step_by(97) {
            assert_eq!(&seq[i * n..(i + 1) * n], &eval(c, *x)[..]);
        }
        let mut count = 0;
        for_each_row(c, pts.iter().copied(), |i, row| {
            assert_eq!(row, &seq[i * n..(i + 1) * n]);
            count += 1;
        })
        .unwrap();
        assert_eq!(count, pts.len());
        let mut short = vec![0.0; seq.len() - 1];
        assert!(matches!(
            evaluate_batch(c, &pts, &mut short),
            Err(EvalError::BufferLength { .. })
        ));
    }
}

/// Points that exercise every branch of the closed-polygon kernels: random points inside and
/// around, points at and next to vertices and segments (where single points snap to the
/// boundary), far points, and points far enough out to leave the fast range.
fn probing_points(v: &[Point<f64, 2>], rng: &mut Rng) -> Vec<Point<f64, 2>> {
    let n = v.len();
    let mut pts: Vec<Point<f64, 2>> = (0..203).map(|_| rng.point::<2>(1.5)).collect();
    for k in 0..n {
        let (a, b) = (v[k], v[(k + 1) % n]);
        let t = rng.uniform(0.0, 1.0);
        let on = a + (b - a) * t;
        let normal = Point::from([a[1] - b[1], b[0] - a[0]]);
        pts.push(a);
        pts.push(on);
        for h in [1e-300, 1e-17, 1e-9, 1e-3] {
            pts.push(on + normal * h);
            pts.push(on - normal * h);
            pts.push(a + normal * h);
        }
    }
    for s in [1e3, 1e8, 1e15, 1e40, 1e150, 1e200, 1e300] {
        pts.push(Point::from([s, -0.5 * s]));
        pts.push(Point::from([-s, 1.0]));
    }
    // Shuffle, so special points share blocks with ordinary ones.
    for i in (1..pts.len()).rev() {
        pts.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    pts
}

#[test]
fn block_kernel_rows_equal_single_points_bit_for_bit() {
    let mut rng = Rng(7);
    for n in [3, 4, 5, 6, 7, 8, 9, 13, 32, 61] {
        let mut shapes = vec![
            regular_polygon(n, 1.0),
            perturb(&regular_polygon(n, 1.0), &mut rng, 0.1),
        ];
        if n >= 6 && n % 2 == 0 {
            shapes.push(star_polygon(n));
        }
        for v in shapes {
            let pts = probing_points(&v, &mut rng);
            for alpha in [0.0, 1.0, 2.0] {
                for beta in [1.0, 2.0] {
                    let c = YanSchaefer::new(
                        ControlShape::polygon(v.clone()).unwrap(),
                        beta,
                        Weighting::RidgeDistance { alpha },
                    )
                    .unwrap();
                    let rows = coordinate_matrix(&c, &pts).unwrap();
                    let mut ws = Workspace::new();
                    let mut row = vec![0.0; n];
                    for (i, x) in pts.iter().enumerate() {
                        c.evaluate(x, &mut ws, &mut row).unwrap();
                        let got = &rows[i * n..(i + 1) * n];
                        assert!(
                            got.iter()
                                .zip(&row)
                                .all(|(a, b)| a.to_bits() == b.to_bits()),
                            "n = {n}, alpha = {alpha}, beta = {beta}, x = {x:?}:\n{got:?}\n{row:?}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn block_kernel_in_f32_and_with_failing_points() {
    let v: Vec<Point<f32, 2>> = gbc::shapes::star_polygon(10, 1.0f32, 0.5);
    let c = YanSchaefer::standard(ControlShape::polygon(v).unwrap()).unwrap();
    let mut rng = Rng(3);
    let pts: Vec<Point<f32, 2>> = (0..101)
        .map(|_| rng.point::<2>(1.3).cast::<f32>())
        .collect();
    let rows = coordinate_matrix(&c, &pts).unwrap();
    for (i, x) in pts.iter().enumerate() {
        let single = c.coordinates(x).unwrap();
        assert_eq!(&rows[i * 10..(i + 1) * 10], &single[..]);
    }
    // A NaN in the middle of a block: the rows before it are filled, the error names it.
    let mut bad = pts.clone();
    bad[6][1] = f32::NAN;
    let mut out = vec![-1.0f32; bad.len() * 10];
    assert!(matches!(
        evaluate_batch(&c, &bad, &mut out),
        Err(EvalError::NonFinitePoint { axis: 1 })
    ));
    assert_eq!(&out[..60], &rows[..60]);
}

/// Points around an N-D shape: random ones, the vertices, points on and just off facets (at
/// heights down to 1e-300), and far points up to the edge of the fast range.
fn probing_points_nd<const N: usize>(
    v: &[Point<f64, N>],
    f: &[[usize; N]],
    rng: &mut Rng,
) -> Vec<Point<f64, N>> {
    let mut pts: Vec<Point<f64, N>> = (0..97).map(|_| rng.point::<N>(1.6)).collect();
    pts.extend(v.iter().copied());
    for facet in f.iter().step_by(3) {
        let centre = facet.iter().map(|&i| v[i]).sum::<Point<f64, N>>() / N as f64;
        let off = rng.unit::<N>();
        pts.push(centre);
        for h in [1e-300, 1e-17, 1e-9, 1e-3] {
            pts.push(centre + off * h);
        }
    }
    for s in [1e3, 1e8, 1e15, 1e40, 1e150, 1e300] {
        pts.push(rng.unit::<N>() * s);
    }
    for i in (1..pts.len()).rev() {
        pts.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    pts
}

/// Equal, including the sign of zero (outputs are never NaN).
fn same_bits<T: Real>(a: T, b: T) -> bool {
    a == b && a.is_sign_negative() == b.is_sign_negative()
}

/// The batch rows equal one-point evaluations bit for bit, at every point where evaluation
/// succeeds; with failing points in the batch, it fails with the first one's error.
fn assert_rows_equal_single<T: Real, const N: usize>(
    c: &dyn BarycentricCoordinates<T, N>,
    pts: &[Point<T, N>],
    what: &str,
) {
    let n = c.vertex_count();
    let mut ws = Workspace::new();
    let mut row = vec![T::zero(); n];
    let (mut good, mut expected, mut first_error) = (Vec::new(), Vec::new(), None);
    for x in pts {
        match c.evaluate(x, &mut ws, &mut row) {
            Ok(()) => {
                good.push(*x);
                expected.extend_from_slice(&row);
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    assert!(
        good.len() * 4 > pts.len() * 3,
        "{what}: too few points evaluate"
    );
    let rows = coordinate_matrix(c, &good).unwrap();
    for (i, x) in good.iter().enumerate() {
        let (got, want) = (&rows[i * n..(i + 1) * n], &expected[i * n..(i + 1) * n]);
        assert!(
            got.iter().zip(want).all(|(a, b)| same_bits(*a, *b)),
            "{what}, x = {x:?}:\n{got:?}\n{want:?}"
        );
    }
    let mut all = vec![T::zero(); pts.len() * n];
    assert_eq!(
        evaluate_batch(c, pts, &mut all).err(),
        first_error,
        "{what}"
    );
}

#[test]
fn block_kernels_in_f32_equal_single_points() {
    let mut rng = Rng(41);
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    let pts = to_f32(&probing_points_nd(&v, &f, &mut rng));
    let (v32, f32s) = (to_f32(&v), f.clone());
    for beta in [1.0f32, 2.0, 2.5] {
        let c = YanSchaefer::new(
            ControlShape::new(v32.clone(), f32s.clone()).unwrap(),
            beta,
            Weighting::RidgeDistance { alpha: 1.0 },
        )
        .unwrap();
        assert_rows_equal_single(&c, &pts, &format!("f32 icosphere, beta = {beta}"));
    }
    let star = star_polygon(12);
    let pts = to_f32(&probing_points(&star, &mut rng));
    let mv = MeanValue2d::new(to_f32(&star)).unwrap();
    assert_rows_equal_single(&mv, &pts, "f32 mean value");
    let line = YanSchaefer::standard(ControlShape::polyline(to_f32(&star)).unwrap()).unwrap();
    assert_rows_equal_single(&line, &pts, "f32 polyline");
}

#[test]
fn generic_block_kernel_rows_equal_single_points_bit_for_bit() {
    let mut rng = Rng(11);
    let weightings = |rng_seed: u64| {
        vec![
            ("c = 1", Weighting::Unit),
            ("c = r", Weighting::RidgeDistance { alpha: 1.0 }),
            ("c = r^2", Weighting::RidgeDistance { alpha: 2.0 }),
            ("c = r^-0.5", Weighting::RidgeDistance { alpha: -0.5 }),
            (
                "custom c",
                Weighting::custom(move |p, _x: &Point<f64, 3>| {
                    1.0 + ((p as u64 * rng_seed) % 7) as f64
                }),
            ),
        ]
    };
    let shapes3 = [
        ("icosphere", gbc::shapes::icosphere(1)),
        ("dented cube", dented_cube()),
        ("open sheet", open_sheet()),
        ("non-manifold sheet", nonmanifold_sheet()),
    ];
    for (name, (v, f)) in shapes3 {
        let pts = probing_points_nd(&v, &f, &mut rng);
        for (wname, weighting) in weightings(5) {
            for beta in [1.0, 1.5, 2.0, 3.0] {
                let shape = ControlShape::new(v.clone(), f.clone()).unwrap();
                let c = YanSchaefer::new(shape, beta, weighting.clone()).unwrap();
                assert_rows_equal_single(&c, &pts, &format!("{name}, {wname}, beta = {beta}"));
            }
        }
    }
    for beta in [1.0, 2.0] {
        let (v, f) = cross_polytope::<4>();
        let pts = probing_points_nd(&v, &f, &mut rng);
        let c = YanSchaefer::new(
            ControlShape::new(v, f).unwrap(),
            beta,
            Weighting::RidgeDistance { alpha: 1.0 },
        )
        .unwrap();
        assert_rows_equal_single(&c, &pts, &format!("4D cross-polytope, beta = {beta}"));
        let (v, f) = open_cross_polytope::<5>();
        let pts = probing_points_nd(&v, &f, &mut rng);
        let c = YanSchaefer::new(ControlShape::new(v, f).unwrap(), beta, Weighting::Unit).unwrap();
        assert_rows_equal_single(&c, &pts, &format!("open 5D cross-polytope, beta = {beta}"));
    }
    let (v, f) = cross_polytope::<7>();
    let pts = probing_points_nd(&v, &f, &mut rng);
    let c = YanSchaefer::new(ControlShape::new(v, f).unwrap(), 2.0, Weighting::Unit).unwrap();
    assert_rows_equal_single(&c, &pts, "7D cross-polytope, beta = 2");
    // 2D shapes outside the 2D fast path (a custom c, or beta = 3) take the generic kernel.
    let (v, f) = graph();
    let pts = probing_points_nd(&v, &f, &mut rng);
    for (wname, weighting) in [
        (
            "custom c",
            Weighting::custom(|p, x: &Point<f64, 2>| 1.0 + p as f64 + x.norm()),
        ),
        ("c = 1", Weighting::Unit),
    ] {
        let c = YanSchaefer::new(
            ControlShape::new(v.clone(), f.clone()).unwrap(),
            3.0,
            weighting,
        )
        .unwrap();
        assert_rows_equal_single(&c, &pts, &format!("graph, {wname}, beta = 3"));
    }
}

#[test]
fn generic_block_kernel_reports_a_failing_custom_weight() {
    let (v, f) = octahedron();
    let c = YanSchaefer::new(
        ControlShape::new(v, f).unwrap(),
        1.0,
        Weighting::custom(|p, x: &Point<f64, 3>| if p == 3 && x[0] > 0.5 { -1.0 } else { 1.0 }),
    )
    .unwrap();
    let pts: Vec<Point<f64, 3>> = (0..9)
        .map(|i| Point::from([0.1 * i as f64, 0.1, 0.0]))
        .collect();
    let mut out = vec![-1.0; pts.len() * 6];
    assert_eq!(
        evaluate_batch(&c, &pts, &mut out),
        Err(EvalError::InvalidWeight { pair: 3 })
    );
    // Points 0..=5 (x <= 0.5) come before the failing one, and are filled.
    for (i, x) in pts.iter().take(6).enumerate() {
        assert_eq!(&out[i * 6..(i + 1) * 6], &c.coordinates(x).unwrap()[..]);
    }
}

#[test]
fn mean_value_block_kernel_rows_equal_single_points_bit_for_bit() {
    let mut rng = Rng(23);
    for n in [3, 4, 5, 8, 13, 32] {
        let mut shapes = vec![
            regular_polygon(n, 1.0),
            perturb(&regular_polygon(n, 1.0), &mut rng, 0.1),
        ];
        if n % 2 == 0 {
            shapes.push(star_polygon(n));
        }
        for v in shapes {
            let pts = probing_points(&v, &mut rng);
            let c = MeanValue2d::new(v.clone()).unwrap();
            assert_rows_equal_single(&c, &pts, &format!("mean value, n = {n}"));
        }
    }
}

#[test]
fn planar_block_kernel_rows_equal_single_points_bit_for_bit() {
    let mut rng = Rng(31);
    let (sv, edges, walk) = skeleton();
    let (gv, gedges) = graph();
    let line = vec![
        Point::from([0.0, 0.0]),
        Point::from([1.0, 0.2]),
        Point::from([1.5, 1.0]),
        Point::from([0.7, 1.6]),
    ];
    let line_edges = vec![[0, 1], [1, 2], [2, 3]];
    let shapes = [
        (
            "skeleton walk",
            ControlShape::closed_walk(sv.clone(), &walk).unwrap(),
            &sv,
            &edges,
        ),
        (
            "skeleton tree",
            ControlShape::new(sv.clone(), edges.clone()).unwrap(),
            &sv,
            &edges,
        ),
        (
            "graph",
            ControlShape::new(gv.clone(), gedges.clone()).unwrap(),
            &gv,
            &gedges,
        ),
        (
            "polyline",
            ControlShape::polyline(line.clone()).unwrap(),
            &line,
            &line_edges,
        ),
    ];
    for (name, shape, v, f) in shapes {
        let pts = probing_points_nd(v, f, &mut rng);
        for alpha in [0.0, 1.0, 2.0] {
            for beta in [1.0, 2.0] {
                let c = YanSchaefer::new(shape.clone(), beta, Weighting::RidgeDistance { alpha })
                    .unwrap();
                let what = format!("{name}, alpha = {alpha}, beta = {beta}");
                assert_rows_equal_single(&c, &pts, &what);
            }
        }
    }
}

#[test]
fn floater_hormann_kos_block_kernel_rows_equal_single_points_bit_for_bit() {
    let mut rng = Rng(53);
    for n in [3, 4, 7, 16] {
        let v = regular_polygon(n, 1.0);
        let pts = probing_points(&v, &mut rng);
        for alpha in [0.0, 1.0, 2.0, 0.7] {
            let c = gbc::FloaterHormannKos::new(v.clone(), alpha).unwrap();
            assert_rows_equal_single(&c, &pts, &format!("FHK, n = {n}, alpha = {alpha}"));
        }
    }
}

#[test]
fn streaming_stops_at_the_first_failing_point_after_sinking_the_rows_before_it() {
    let c = YanSchaefer::standard(ControlShape::polygon(star_polygon(8)).unwrap()).unwrap();
    let mut rng = Rng(61);
    let mut pts: Vec<Point<f64, 2>> = (0..40).map(|_| rng.point::<2>(1.2)).collect();
    pts[21][0] = f64::INFINITY;
    let mut seen = Vec::new();
    let result = for_each_row(&c, pts.iter().copied(), |i, row| {
        assert_eq!(row, &eval(&c, pts[i])[..]);
        seen.push(i);
    });
    assert_eq!(result, Err(EvalError::NonFinitePoint { axis: 0 }));
    assert_eq!(seen, (0..21).collect::<Vec<_>>());
}
