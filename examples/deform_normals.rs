//! Deforms a triangle mesh with a cage and carries its normals with the deformation's Jacobian.
//!
//! The mesh (an ellipsoid made from an icosphere) sits inside a cage (an icosphere with 42
//! vertices). The cage is twisted about its axis and bent; the mesh follows through the
//! coordinates (`Binding::deform`), and its normals follow through the inverse transpose of the
//! deformation's Jacobian `J = sum_v P'_v (grad lambda_v)^T` (`Binding::jacobians`): a normal
//! `n` becomes `J^-T n`, normalized. The carried normals are compared with normals recomputed
//! from the deformed mesh: per triangle (the carried normal at the centroid against the
//! deformed triangle's normal) and per vertex (area-weighted vertex normals of the original
//! mesh, carried, against those of the deformed mesh). Both recomputed normals differ from the
//! exact normals of the deformed smooth surface by O(edge length), so the angles shrink as the
//! mesh is refined: the statistics are printed for three resolutions.
//!
//! `cargo run --release --example deform_normals`

use gbc::{shapes, Binding, ControlShape, Point, Weighting, YanSchaefer};
use nalgebra::Matrix3;

type P3 = Point<f64, 3>;

/// The cage's deformation: a twist about the z axis by 0.9 radians per unit height, then a
/// bend of the axis towards +x (quadratic in height) and a stretch along z.
fn deform(p: &P3) -> P3 {
    let (s, c) = (0.9 * p.z).sin_cos();
    let (x, y) = (c * p.x - s * p.y, s * p.x + c * p.y);
    P3::new(x + 0.35 * p.z * p.z, y, 1.2 * p.z)
}

/// The unit normal of the triangle `t` of `v` (counter-clockwise seen from outside), and twice
/// its area.
fn facet_normal(v: &[P3], t: [usize; 3]) -> (P3, f64) {
    let n = (v[t[1]] - v[t[0]]).cross(&(v[t[2]] - v[t[0]]));
    let a = n.norm();
    (n / a, a)
}

/// Area-weighted vertex normals.
fn vertex_normals(v: &[P3], f: &[[usize; 3]]) -> Vec<P3> {
    let mut n = vec![P3::zeros(); v.len()];
    for &t in f {
        let (u, a) = facet_normal(v, t);
        for i in t {
            n[i] += u * a;
        }
    }
    n.iter().map(|x| x.normalize()).collect()
}

/// `J^-T n`, normalized (`J` is invertible wherever the deformation does not fold).
fn carry(j: &Matrix3<f64>, n: &P3) -> P3 {
    let inv_t = j
        .try_inverse()
        .expect("the Jacobian is invertible")
        .transpose();
    (inv_t * n).normalize()
}

/// Angles in degrees between corresponding unit vectors.
fn angles(a: &[P3], b: &[P3]) -> Vec<f64> {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.cross(y).norm().atan2(x.dot(y)).to_degrees())
        .collect()
}

/// Mean, median, 99th percentile and largest of `x`.
fn statistics(mut x: Vec<f64>) -> [f64; 4] {
    x.sort_by(f64::total_cmp);
    let at = |q: f64| x[((x.len() - 1) as f64 * q).round() as usize];
    [
        x.iter().sum::<f64>() / x.len() as f64,
        at(0.5),
        at(0.99),
        at(1.0),
    ]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (cage, cage_facets) = shapes::icosphere::<f64>(1);
    let coords = YanSchaefer::new(
        ControlShape::new(cage.clone(), cage_facets)?,
        2.0,
        Weighting::Unit,
    )?;
    let moved: Vec<P3> = cage.iter().map(deform).collect();
    println!(
        "cage: icosphere, {} vertices, c = 1, beta = 2; twisted by 0.9 rad per unit height, bent \
         and stretched",
        cage.len()
    );
    println!("angles in degrees between carried and recomputed normals:");
    println!(
        "{:>9} {:>9} | {:>29} | {:>29} | {:>9}",
        "triangles",
        "edge",
        "per triangle: mean median 99% max",
        "per vertex: mean median 99% max",
        "min det J"
    );
    let mut fd_errors = Vec::new();
    for level in [2, 3, 4] {
        let (unit, f) = shapes::icosphere::<f64>(level);
        let v: Vec<P3> = unit
            .iter()
            .map(|p| P3::new(0.75 * p.x, 0.55 * p.y, 0.8 * p.z))
            .collect();
        let edge = (v[f[0][1]] - v[f[0][0]]).norm();
        let centroids: Vec<P3> = f
            .iter()
            .map(|t| (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0)
            .collect();

        // Bind once (with gradients); deform and take the Jacobians for the moved cage.
        let at_vertices = Binding::with_gradients(&coords, &v)?;
        let at_centroids = Binding::with_gradients(&coords, &centroids)?;
        let deformed = at_vertices.deform(&moved)?;
        let j_vertices = at_vertices.jacobians(&moved)?;
        let j_centroids = at_centroids.jacobians(&moved)?;

        // Per triangle: the original facet normal carried to the centroid, against the
        // deformed triangle's normal.
        let carried: Vec<P3> = f
            .iter()
            .zip(&j_centroids)
            .map(|(&t, j)| carry(j, &facet_normal(&v, t).0))
            .collect();
        let recomputed: Vec<P3> = f.iter().map(|&t| facet_normal(&deformed, t).0).collect();
        let per_triangle = statistics(angles(&carried, &recomputed));

        // Per vertex: vertex normals carried, against those of the deformed mesh.
        let carried: Vec<P3> = vertex_normals(&v, &f)
            .iter()
            .zip(&j_vertices)
            .map(|(n, j)| carry(j, n))
            .collect();
        let per_vertex = statistics(angles(&carried, &vertex_normals(&deformed, &f)));

        let min_det = j_vertices
            .iter()
            .chain(&j_centroids)
            .map(|j| j.determinant())
            .fold(f64::INFINITY, f64::min);
        // The Jacobians against central differences of the deformation itself (step 1e-5).
        let step = 1e-5;
        let sample = &v[..v.len().min(64)];
        let mut fd_error = 0.0f64;
        for k in 0..3 {
            let shifted = |s: f64| -> Result<Vec<P3>, gbc::EvalError> {
                let pts: Vec<P3> = sample
                    .iter()
                    .map(|p| {
                        let mut q = *p;
                        q[k] += s;
                        q
                    })
                    .collect();
                Binding::new(&coords, &pts)?.deform(&moved)
            };
            let (plus, minus) = (shifted(step)?, shifted(-step)?);
            for ((a, b), j) in plus.iter().zip(&minus).zip(&j_vertices) {
                let column = (a - b) / (2.0 * step);
                fd_error = fd_error.max((column - j.column(k)).norm() / j.norm());
            }
        }
        fd_errors.push(fd_error);
        let row = |s: [f64; 4]| format!("{:7.4} {:6.4} {:6.4} {:6.4}", s[0], s[1], s[2], s[3]);
        println!(
            "{:>9} {:>9.4} | {:>29} | {:>29} | {:>9.3}",
            f.len(),
            edge,
            row(per_triangle),
            row(per_vertex),
            min_det
        );
    }
    println!(
        "Jacobians against central differences of the deformed points (step 1e-5, 64 vertices), \
         largest relative difference per resolution: {}",
        fd_errors
            .iter()
            .map(|e| format!("{e:.1e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
