//! Accuracy far from the shape, beyond the 1e3 of the accuracy tests: against the literal
//! formulas in double-double (`gbc::verify::literal_formulas`), out to 1e8 times the shape's
//! size, in 2D and 3D.

use super::common::*;
use gbc::verify;
use gbc::{ControlShape, Point, Weighting, YanSchaefer};

fn far<const N: usize>(name: &str, shape: ControlShape<f64, N>) {
    for (beta, w) in [
        (1.0, Weighting::Unit),
        (2.0, Weighting::ridge_distance(1.0)),
    ] {
        let c = YanSchaefer::new(shape.clone(), beta, w).unwrap();
        let mut rng = Rng(31);
        let points: Vec<Point<f64, N>> = (0..20)
            .flat_map(|_| {
                let u = rng.unit::<N>();
                [1e4, 1e5, 1e6, 1e7, 1e8].map(|r| u * r)
            })
            .collect();
        let report = verify::literal_formulas(&c, &points).unwrap();
        eprintln!("{name}, beta {beta}: {report}");
        assert!(report.passes(1e-13), "{report}");
    }
}

#[test]
fn accurate_out_to_1e8() {
    far("star", ControlShape::polygon(star_polygon(9)).unwrap());
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    far(
        "icosphere",
        ControlShape::new(perturb(&v, &mut Rng(8), 0.1), f).unwrap(),
    );
    let (v, f) = nonmanifold_sheet();
    far("sheet", ControlShape::new(v, f).unwrap());
}
