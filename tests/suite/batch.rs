//! Batch, streaming and parallel evaluation agree with point-by-point evaluation.

use super::common::*;
use gbc::batch::{coordinate_matrix, evaluate_batch, for_each_row, par_evaluate_batch};
use gbc::{BarycentricCoordinates, ControlShape, EvalError, MeanValue2d, Point, YanSchaefer};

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
