//! The two pairing rules on a sheet that mixes manifold and non-manifold edges (Figure 11's
//! kind): the sheet, one basis function on a plane across it under each rule, and their
//! difference.

use crate::plot::{caption, field_image, row, stack, titled, Scale};
use crate::raster::{render_mesh, Image, Rgb, BLACK, WHITE};
use crate::scenes::{save, with_bar};
use crate::Config;
use gbc::batch::coordinate_matrix;
use gbc::{BarycentricCoordinates, ControlShape, PairingRule, Point, Weighting, YanSchaefer};
use std::collections::HashMap;
use std::error::Error;
use std::f64::consts::PI;

type P3 = Point<f64, 3>;

/// Three fins on a spine along the z axis, each two triangle strips wide and bent (so that
/// the pairs inside a fin are not flat): the spine edges lie in three triangles
/// (non-manifold), the edges inside a fin in two (manifold), the fins' outer and end edges in
/// one (boundary).
fn sheet(levels: usize) -> (Vec<P3>, Vec<[usize; 3]>) {
    let z = |i: usize| -1.2 + 2.4 * i as f64 / levels as f64;
    let mut v: Vec<P3> = (0..=levels).map(|i| P3::from([0.0, 0.0, z(i)])).collect();
    let mut f = Vec::new();
    for fin in 0..3 {
        let t = 2.0 * PI * fin as f64 / 3.0 + 0.3;
        let mut inner: Vec<usize> = (0..=levels).collect();
        for col in 1..=2 {
            let r = 0.3 * col as f64;
            let base = v.len();
            for i in 0..=levels {
                // The outer strip turns by 0.5 rad, and both bulge along z.
                let a = t + 0.5 * (col - 1) as f64;
                let r = r * (1.0 + 0.15 * (z(i) * 1.5).cos());
                v.push(P3::from([r * a.cos(), r * a.sin(), z(i)]));
            }
            for i in 0..levels {
                f.push([inner[i], inner[i + 1], base + i + 1]);
                f.push([inner[i], base + i + 1, base + i]);
            }
            inner = (base..=base + levels).collect();
        }
    }
    (v, f)
}

/// Facets per edge: 1 (boundary), 2 (manifold), 3 or more (non-manifold).
fn edge_counts(f: &[[usize; 3]]) -> HashMap<[usize; 2], usize> {
    let mut m = HashMap::new();
    for t in f {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *m.entry([a.min(b), a.max(b)]).or_insert(0) += 1;
        }
    }
    m
}

/// The sheet in 3D: triangles shaded, edges coloured by how many triangles share them, the
/// slicing plane's trace in magenta.
fn sheet_view(v: &[P3], f: &[[usize; 3]], z0: f64, px: usize) -> Image {
    let (yaw, pitch, half) = (0.5f64, 0.35f64, 1.25);
    let view = |p: &P3| {
        let (cy, sy, cp, sp) = (yaw.cos(), yaw.sin(), pitch.cos(), pitch.sin());
        let x = cy * p[0] + sy * p[1];
        let y0 = -sy * p[0] + cy * p[1];
        [x, sp * y0 + cp * p[2], cp * y0 - sp * p[2]]
    };
    let s = px as f64 / (2.0 * half);
    let project = |p: &P3| {
        let q = view(p);
        [(q[0] + half) * s, (half - q[1]) * s, q[2]]
    };
    let mut img = Image::new(px, px, WHITE);
    let projected: Vec<[f64; 3]> = v.iter().map(project).collect();
    let normals: Vec<[f64; 3]> = f
        .iter()
        .map(|t| {
            let q: Vec<[f64; 3]> = t.iter().map(|&i| view(&v[i])).collect();
            let a = P3::from([q[1][0] - q[0][0], q[1][1] - q[0][1], q[1][2] - q[0][2]]);
            let b = P3::from([q[2][0] - q[0][0], q[2][1] - q[0][1], q[2][2] - q[0][2]]);
            let n = a.cross(&b).normalize();
            [n[0], n[1], n[2]]
        })
        .collect();
    render_mesh(&mut img, &projected, &normals, f, Rgb(200, 200, 190));
    let w = (px as f64 / 150.0).max(1.0);
    for (e, k) in edge_counts(f) {
        let c = match k {
            1 => Rgb(120, 120, 120),
            2 => Rgb(30, 110, 220),
            _ => Rgb(220, 40, 30),
        };
        let (a, b) = (projected[e[0]], projected[e[1]]);
        img.line(
            (a[0], a[1]),
            (b[0], b[1]),
            if k >= 3 { 2.0 * w } else { w },
            c,
        );
    }
    // Where the plane z = z0 cuts the sheet: one segment per fin, from the spine.
    for (a, b, c) in trace(v, f, z0) {
        let (a, b) = (project(&a), project(&b));
        img.line((a[0], a[1]), (b[0], b[1]), 2.0 * w + 1.0, c);
    }
    img
}

/// The segments where the plane z = `z0` cuts the triangles (coloured like the
/// fin they belong to would be in the field panels: magenta), in 3D.
fn trace(v: &[P3], f: &[[usize; 3]], z0: f64) -> Vec<(P3, P3, Rgb)> {
    let mut out = Vec::new();
    for t in f {
        let mut cut = Vec::new();
        for k in 0..3 {
            let (p, q) = (v[t[k]], v[t[(k + 1) % 3]]);
            if (p[2] - z0) * (q[2] - z0) < 0.0 {
                let s = (z0 - p[2]) / (q[2] - p[2]);
                cut.push(p + (q - p) * s);
            }
        }
        if cut.len() == 2 {
            out.push((cut[0], cut[1], Rgb(230, 0, 200)));
        }
    }
    out
}

/// The trace of the sheet on the plane, drawn into a field panel (window [-h, h]^2).
fn draw_trace(img: &mut Image, v: &[P3], f: &[[usize; 3]], z0: f64, half: f64, px: usize) {
    let s = px as f64 / (2.0 * half);
    let pixel = |p: &P3| ((p[0] + half) * s, (half - p[1]) * s);
    let w = (px as f64 / 160.0).max(1.0);
    for (a, b, _) in trace(v, f, z0) {
        img.line(pixel(&a), pixel(&b), w + 2.0, WHITE);
        img.line(pixel(&a), pixel(&b), w, BLACK);
    }
}

/// `figures/pairing_rules_sheet.png`.
pub fn figure(cfg: &Config) -> Result<(), Box<dyn Error>> {
    let levels = 6;
    let (v, f) = sheet(levels);
    let z0 = 0.1;
    let px = cfg.panel;
    let half = 0.8;
    let points: Vec<P3> = (0..px * px)
        .map(|k| {
            let (i, j) = (k % px, k / px);
            let s = 2.0 * half / px as f64;
            P3::from([
                -half + (i as f64 + 0.5) * s,
                half - (j as f64 + 0.5) * s,
                z0,
            ])
        })
        .collect();
    // The spine vertex just below the plane (z = 0).
    let vertex = levels / 2;
    let mut basis = Vec::new();
    for rule in [
        PairingRule::ConsecutiveBothSides,
        PairingRule::EveryPairOnce,
    ] {
        let shape = ControlShape::with_rule(v.clone(), f.clone(), rule)?;
        let c = YanSchaefer::new(shape, 2.0, Weighting::Unit)?;
        let n = c.vertex_count();
        let m = coordinate_matrix(&c, &points)?;
        basis.push(
            (0..points.len())
                .map(|k| m[k * n + vertex])
                .collect::<Vec<f64>>(),
        );
    }
    let diff: Vec<f64> = basis[0].iter().zip(&basis[1]).map(|(a, b)| b - a).collect();
    let largest = diff.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let (lo, hi) = basis
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let ts = cfg.text();
    let (scale, ticks) = (
        Scale::new(-0.5, 1.0, 0.05),
        [-0.5, -0.25, 0.0, 0.25, 0.5, 1.0],
    );
    let (dscale, dticks) = (Scale::new(-0.15, 0.15, 0.02), [-0.15, -0.1, 0.0, 0.1, 0.15]);
    let panel = |values: &[f64], scale: &Scale, title: &str| {
        let vals: Vec<Option<f64>> = values.iter().map(|v| Some(*v)).collect();
        let mut img = field_image(px, &vals, scale, ts);
        draw_trace(&mut img, &v, &f, z0, half, px);
        titled(&img, title, ts)
    };
    let sheet = titled(&sheet_view(&v, &f, z0, px), "the sheet", ts);
    let rules = with_bar(
        cfg,
        &row(&[
            sheet,
            panel(&basis[0], &scale, "consecutive, both sides"),
            panel(&basis[1], &scale, "every pair once"),
        ]),
        &scale,
        &ticks,
        "λ",
    );
    let difference = with_bar(
        cfg,
        &row(&[panel(&diff, &dscale, "every pair once - default")]),
        &dscale,
        &dticks,
        "diff.",
    );
    let top = row(&[rules, difference]);
    let text = caption(
        top.w,
        &[
            "red: spine edges (3 triangles); blue: 2 triangles; grey: 1 (border); magenta: the plane z = 0.1".into(),
            format!("on the plane: λ of the spine vertex at z = 0 (c = 1, β = 2); black: the sheet's trace; largest difference {largest:.3}"),
        ],
        ts,
    );
    save(
        cfg,
        "pairing_rules_sheet.png",
        &stack(&[top, text]),
        &format!("the two pairing rules on a sheet with manifold and non-manifold edges (largest difference of the basis function on the plane: {largest:.3}; its range {lo:.3} to {hi:.3})"),
    )?;
    Ok(())
}
