//! Cage deformation: the rest pose is the identity, an affine motion moves every point by it.

use super::common::*;
use gbc::{Binding, ControlShape, EvalError, MeanValue3d, Point, Weighting, YanSchaefer};
use nalgebra::SMatrix;

fn affine_check<const N: usize>(
    binding: &Binding<f64>,
    cage: &[Point<f64, N>],
    pts: &[Point<f64, N>],
) {
    let rest = binding.deform(cage).unwrap();
    for (a, b) in rest.iter().zip(pts) {
        assert!((a - b).norm() < 1e-12, "rest pose moved {b:?} to {a:?}");
    }
    let mut rng = Rng(3);
    let m = SMatrix::<f64, N, N>::from_fn(|_, _| rng.uniform(-1.0, 1.0)) + SMatrix::identity();
    let t = rng.point::<N>(2.0);
    let moved: Vec<Point<f64, N>> = cage.iter().map(|p| m * p + t).collect();
    let out = binding.deform(&moved).unwrap();
    for (a, b) in out.iter().zip(pts) {
        assert!((a - (m * b + t)).norm() < 1e-11, "affine motion");
    }
}

#[test]
fn deformation_2d() {
    let (v, e, _) = skeleton();
    let ys = YanSchaefer::new(
        ControlShape::new(v.clone(), e).unwrap(),
        1.5,
        Weighting::Unit,
    )
    .unwrap();
    let mut rng = Rng(1);
    let pts: Vec<Point<f64, 2>> = (0..300).map(|_| rng.point::<2>(2.0)).collect();
    let binding = Binding::new(&ys, &pts).unwrap();
    assert_eq!(binding.len(), 300);
    affine_check(&binding, &v, &pts);
    assert!(matches!(
        binding.deform(&v[..3]),
        Err(EvalError::BufferLength { .. })
    ));
}

#[test]
fn deformation_3d() {
    let (v, f) = dented_cube();
    let mut rng = Rng(2);
    let pts: Vec<Point<f64, 3>> = (0..200).map(|_| rng.point::<3>(1.5)).collect();
    let ys = YanSchaefer::standard(ControlShape::new(v.clone(), f.clone()).unwrap()).unwrap();
    affine_check(&Binding::new(&ys, &pts).unwrap(), &v, &pts);
    let mv = MeanValue3d::new(v.clone(), f).unwrap();
    let inside: Vec<Point<f64, 3>> = (0..100)
        .map(|_| rng.point::<3>(0.3) + Point::from([0.5, 0.5, 0.3]))
        .collect();
    affine_check(&Binding::new(&mv, &inside).unwrap(), &v, &inside);
}

#[test]
fn parallel_binding_and_deformation_equal_sequential() {
    let (v, f) = gbc::shapes::icosphere::<f64>(1);
    let ys = YanSchaefer::standard(ControlShape::new(v.clone(), f).unwrap()).unwrap();
    let mut rng = Rng(9);
    let pts: Vec<Point<f64, 3>> = (0..3001).map(|_| rng.point::<3>(0.9)).collect();
    let seq = Binding::new(&ys, &pts).unwrap();
    let par = Binding::par_new(&ys, &pts).unwrap();
    for i in 0..pts.len() {
        assert_eq!(seq.coordinates(i), par.coordinates(i));
    }
    let moved: Vec<Point<f64, 3>> = v
        .iter()
        .map(|p| p * 1.5 + Point::from([0.0, p[0], 0.0]))
        .collect();
    let want = seq.deform(&moved).unwrap();
    let mut got = vec![Point::zeros(); pts.len()];
    par.par_deform_into(&moved, &mut got).unwrap();
    assert_eq!(want, got);
    assert!(matches!(
        par.par_deform_into(&moved[1..], &mut got),
        Err(EvalError::BufferLength { .. })
    ));
}
