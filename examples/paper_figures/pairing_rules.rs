//! The two pairing rules on a sheet that mixes manifold and non-manifold edges (Figure 11's
//! kind): the sheet, one basis function on a plane across it under each rule, and their
//! difference.

use crate::raster::{render_mesh, Image, Rgb, BLACK, WHITE};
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

/// A colour for `t` in [0, 1] from a gradient.
fn colour(map: colorous::Gradient, t: f64) -> Rgb {
    let c = map.eval_continuous(t.clamp(0.0, 1.0));
    Rgb(c.r, c.g, c.b)
}

/// A field panel over the plane z = `z0` (window [-h, h]^2) with level lines every `step`,
/// the zero level in magenta, and a colour bar below (the range `lo..hi`, ticks at the ends
/// and at zero).
fn field_panel(
    values: &[f64],
    px: usize,
    lo: f64,
    hi: f64,
    step: f64,
    map: colorous::Gradient,
) -> Image {
    let bar = (px / 14).max(6);
    let mut img = Image::new(px, px + 2 * bar, WHITE);
    let level = |v: f64| (v / step).floor() as i64;
    for j in 0..px {
        for i in 0..px {
            let v = values[j * px + i];
            let mut c = colour(map, (v - lo) / (hi - lo));
            let nb = [(i + 1, j), (i, j + 1)];
            let crosses = |w: f64| level(w) != level(v);
            let zero = |w: f64| (w < 0.0) != (v < 0.0);
            if nb
                .iter()
                .filter(|(a, b)| *a < px && *b < px)
                .any(|&(a, b)| zero(values[b * px + a]))
            {
                c = Rgb(230, 0, 200);
            } else if nb
                .iter()
                .filter(|(a, b)| *a < px && *b < px)
                .any(|&(a, b)| crosses(values[b * px + a]))
            {
                c = Rgb(c.0 / 2, c.1 / 2, c.2 / 2);
            }
            img.set(i as i64, j as i64, c);
        }
    }
    // The colour bar: lo at the left, hi at the right; black ticks at the ends and at 0.
    let y0 = px + bar / 2;
    for i in 0..px {
        let c = colour(map, i as f64 / (px - 1) as f64);
        for y in y0..y0 + bar {
            img.set(i as i64, y as i64, c);
        }
    }
    let zero_at = ((0.0 - lo) / (hi - lo) * (px - 1) as f64).round() as i64;
    for x in [0, zero_at, px as i64 - 1] {
        for y in y0 as i64 - 2..(y0 + bar) as i64 + 2 {
            img.set(x, y, BLACK);
        }
    }
    img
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
    println!("basis function range on the plane: {lo:.3} to {hi:.3}");
    let mut panels = vec![sheet_view(&v, &f, z0, px)];
    for (values, lo, hi, step, map) in [
        (&basis[0], -0.4, 0.8, 0.05, colorous::VIRIDIS),
        (&basis[1], -0.4, 0.8, 0.05, colorous::VIRIDIS),
        (&diff, -0.15, 0.15, 0.02, colorous::RED_BLUE),
    ] {
        let mut p = field_panel(values, px, lo, hi, step, map);
        draw_trace(&mut p, &v, &f, z0, half, px);
        panels.push(p);
    }
    let gap = 6;
    let w = panels.iter().map(|p| p.w).sum::<usize>() + gap * (panels.len() + 1);
    let h = panels.iter().map(|p| p.h).max().unwrap_or(0) + 2 * gap;
    let mut img = Image::new(w, h, WHITE);
    let mut x = gap;
    for p in &panels {
        img.blit(p, x, gap);
        x += p.w + gap;
    }
    let path = cfg.out.join("pairing_rules_sheet.png");
    img.save(&path)?;
    println!(
        "{}: the two pairing rules on a sheet with manifold and non-manifold edges (largest difference of the basis function on the plane: {largest:.3})",
        path.display()
    );
    Ok(())
}
