//! The figures: shapes, fields, pictures and meshes, all generated here.

use crate::font::{self, Align};
use crate::plot::{colour_bar, field_image, row, row_title, stack, titled, Scale, INK, PALETTE};
use crate::raster::{fill_triangle, mix, render_layer, Image, Rgb, BLACK, WHITE};
use crate::Config;
use gbc::{
    BarycentricCoordinates, ControlShape, MeanValue2d, Point, Weighting, Workspace, YanSchaefer,
};
use std::error::Error;
use std::f64::consts::PI;
use std::io::Write;

pub(crate) type P2 = Point<f64, 2>;
pub(crate) type P3 = Point<f64, 3>;
pub(crate) type Res = Result<(), Box<dyn Error>>;
/// A scalar field of the plane (None where it has no value).
pub(crate) type Field<'a> = dyn Fn(P2) -> Option<f64> + 'a;

pub(crate) fn p2(x: f64, y: f64) -> P2 {
    Point::from([x, y])
}

/// A square window of the plane, mapped to a square of pixels (y up).
#[derive(Clone, Copy)]
pub(crate) struct View {
    pub cx: f64,
    pub cy: f64,
    pub half: f64,
    pub px: usize,
}

impl View {
    pub fn new(cx: f64, cy: f64, half: f64, px: usize) -> Self {
        Self { cx, cy, half, px }
    }
    pub fn pixel(&self, p: &P2) -> (f64, f64) {
        let s = self.px as f64 / (2.0 * self.half);
        (
            (p[0] - self.cx + self.half) * s,
            (self.cy + self.half - p[1]) * s,
        )
    }
    pub fn at(&self, i: usize, j: usize) -> P2 {
        let s = 2.0 * self.half / self.px as f64;
        p2(
            self.cx - self.half + (i as f64 + 0.5) * s,
            self.cy + self.half - (j as f64 + 0.5) * s,
        )
    }
}

/// A scalar field sampled at the pixel centres of `view` and drawn with the shared conventions
/// of `plot`: a diverging colour map around zero, hatching beyond the range, white where the
/// field has no value.
pub(crate) fn field(view: View, scale: &Scale, size: f64, f: &dyn Fn(P2) -> Option<f64>) -> Image {
    let n = view.px;
    let vals: Vec<Option<f64>> = (0..n * n).map(|k| f(view.at(k % n, k / n))).collect();
    field_image(n, &vals, scale, size)
}

pub(crate) fn draw_edges(
    img: &mut Image,
    view: View,
    vertices: &[P2],
    edges: &[[usize; 2]],
    mark: Option<usize>,
) {
    let w = (view.px as f64 / 160.0).max(1.0);
    for e in edges {
        img.line(
            view.pixel(&vertices[e[0]]),
            view.pixel(&vertices[e[1]]),
            w + 1.0,
            WHITE,
        );
        img.line(
            view.pixel(&vertices[e[0]]),
            view.pixel(&vertices[e[1]]),
            w,
            BLACK,
        );
    }
    for (k, v) in vertices.iter().enumerate() {
        let r = if Some(k) == mark {
            2.5 * w + 1.0
        } else {
            1.2 * w + 0.5
        };
        img.disc(view.pixel(v), r + 1.0, WHITE);
        img.disc(
            view.pixel(v),
            r,
            if Some(k) == mark {
                Rgb(220, 20, 60)
            } else {
                BLACK
            },
        );
    }
}

pub(crate) fn cycle(n: usize) -> Vec<[usize; 2]> {
    (0..n).map(|i| [i, (i + 1) % n]).collect()
}

pub(crate) fn save(cfg: &Config, name: &str, img: &Image, what: &str) -> Res {
    let path = cfg.out.join(name);
    img.save(&path)?;
    println!("{}: {what}", path.display());
    Ok(())
}

/// One basis function of any construction, as a field (None where it is undefined).
pub(crate) fn basis<'a, C: BarycentricCoordinates<f64, 2> + ?Sized>(
    c: &'a C,
    vertex: usize,
) -> impl Fn(P2) -> Option<f64> + 'a {
    move |x| c.coordinates(&x).ok().map(|l| l[vertex])
}

/// Wachspress coordinates by their rational formula w_i = C_i / (A_{i-1} A_i), evaluated also
/// where they are not coordinates (concave polygons, outside): poles show as white.
pub(crate) fn wachspress_rational(v: &[P2], vertex: usize, x: P2) -> Option<f64> {
    let n = v.len();
    let cr = |a: P2, b: P2| a[0] * b[1] - a[1] * b[0];
    let w: Vec<f64> = (0..n)
        .map(|i| {
            let (p, q) = ((i + n - 1) % n, (i + 1) % n);
            cr(v[i] - v[p], v[q] - v[i]) / (cr(v[p] - x, v[i] - x) * cr(v[i] - x, v[q] - x))
        })
        .collect();
    let s: f64 = w.iter().sum();
    let l = w[vertex] / s;
    l.is_finite().then_some(l)
}

/// `panels` (one image, a row or a grid) with a colour bar for `scale` on the right.
pub(crate) fn with_bar(
    cfg: &Config,
    panels: &Image,
    scale: &Scale,
    ticks: &[f64],
    title: &str,
) -> Image {
    let height = (panels.h as f64 * 0.7)
        .min(cfg.panel as f64 * 1.2)
        .max(40.0) as usize;
    let bar = colour_bar(scale, height, ticks, title, cfg.text());
    let mut out = Image::new(panels.w + bar.w + 6, panels.h.max(bar.h), WHITE);
    out.blit(panels, 0, 0);
    out.blit(&bar, panels.w + 2, (out.h - bar.h) / 2);
    out
}

/// Figure 2: the signed area A_i of Floater–Hormann–Kós against d_i around a segment.
pub fn figure_2(cfg: &Config) -> Res {
    let view = View::new(0.0, 0.0, 1.5, cfg.panel);
    let ts = cfg.text();
    let (a, b) = (p2(-0.6, -0.2), p2(0.6, 0.2));
    let area = move |x: P2| Some(0.5 * ((a - x)[0] * (b - x)[1] - (a - x)[1] * (b - x)[0]));
    let d = move |x: P2| Some(gbc::simplex::facet_d(&[a, b], &x));
    let scale = Scale::new(-1.5, 3.0, 0.25);
    let mut left = field(view, &scale, ts, &area);
    let mut right = field(view, &scale, ts, &d);
    for img in [&mut left, &mut right] {
        draw_edges(img, view, &[a, b], &[[0, 1]], None);
    }
    let panels = row(&[
        titled(&left, "A_i (signed area)", ts),
        titled(&right, "d_i (Equation 4)", ts),
    ]);
    let fig = with_bar(
        cfg,
        &panels,
        &scale,
        &[-1.5, -1.0, -0.5, 0.0, 1.0, 2.0, 3.0],
        "value",
    );
    save(cfg, "figure02_area_vs_d.png", &fig, "Figure 2: A_i (left, changes sign along the segment's line) and d_i (right, zero only on the segment)")
}

/// The skeleton of Figure 4 (a stick figure), as vertices and edges.
pub(crate) fn skeleton() -> (Vec<P2>, Vec<[usize; 2]>) {
    let v = vec![
        p2(-0.9, 0.55), // 0 left hand
        p2(0.0, 0.45),  // 1 shoulders
        p2(0.0, -0.15), // 2 waist
        p2(0.0, -0.4),  // 3 hips
        p2(0.5, -1.0),  // 4 right foot
        p2(-0.5, -1.0), // 5 left foot
        p2(0.9, 0.55),  // 6 right hand
        p2(0.0, 0.9),   // 7 head
    ];
    let e = vec![[0, 1], [1, 6], [1, 2], [2, 3], [3, 5], [3, 4], [1, 7]];
    (v, e)
}

/// The colour scale of the basis-function figures, and its ticks.
pub(crate) fn basis_scale() -> (Scale, [f64; 6]) {
    (
        Scale::new(-0.5, 1.0, 0.05),
        [-0.5, -0.25, 0.0, 0.25, 0.5, 1.0],
    )
}

/// Figure 5: basis functions of a skeleton control shape (c = 1, beta = 1).
pub fn figure_5(cfg: &Config) -> Res {
    let (v, e) = skeleton();
    let ts = cfg.text();
    let c = YanSchaefer::standard(ControlShape::new(v.clone(), e.clone())?)?;
    let view = View::new(0.0, -0.05, 1.3, cfg.panel);
    let (scale, ticks) = basis_scale();
    let panels: Vec<Image> = [(1usize, "shoulder"), (3, "hip"), (0, "hand")]
        .iter()
        .map(|&(k, name)| {
            let mut img = field(view, &scale, ts, &basis(&c, k));
            draw_edges(&mut img, view, &v, &e, Some(k));
            titled(&img, &format!("{name} (vertex {k})"), ts)
        })
        .collect();
    let fig = with_bar(cfg, &row(&panels), &scale, &ticks, "λ");
    save(cfg, "figure05_skeleton_basis.png", &fig, "Figure 5: basis functions of the shoulder, hip and hand vertices of a skeleton (c = 1, beta = 1)")
}

pub(crate) fn convex_polygon() -> Vec<P2> {
    (0..6)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 6.0 + 0.2;
            p2((1.0 + 0.15 * (3.0 * t).sin()) * t.cos(), 0.85 * t.sin())
        })
        .collect()
}

pub(crate) fn concave_polygon_1() -> Vec<P2> {
    vec![
        p2(-0.9, -0.8),
        p2(0.9, -0.8),
        p2(0.9, 0.8),
        p2(0.2, 0.8),
        p2(0.1, -0.1),
        p2(-0.9, 0.1),
    ]
}

pub(crate) fn concave_polygon_2() -> Vec<P2> {
    (0..10)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 10.0 + PI / 2.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.45 };
            p2(r * t.cos(), r * t.sin())
        })
        .collect()
}

/// Figure 7: one basis function, for a convex and two concave polygons, with Wachspress, mean
/// value, and ours with c = 1 and c = |P_i - X| (beta = 1).
pub fn figure_7(cfg: &Config) -> Res {
    let view = View::new(0.0, 0.0, 1.4, cfg.panel);
    let ts = cfg.text();
    let (scale, ticks) = basis_scale();
    let mut rows = Vec::new();
    let names = [
        ["convex", "hexagon"],
        ["notched", "square"],
        ["star", "(10 vertices)"],
    ];
    for (r, (v, k)) in [
        (convex_polygon(), 0usize),
        (concave_polygon_1(), 4),
        (concave_polygon_2(), 0),
    ]
    .into_iter()
    .enumerate()
    {
        let e = cycle(v.len());
        let shape = ControlShape::polygon(v.clone())?;
        let ours1 = YanSchaefer::standard(shape.clone())?;
        let oursr = YanSchaefer::new(shape, 1.0, Weighting::ridge_distance(1.0))?;
        let mv = MeanValue2d::new(v.clone())?;
        let vw = v.clone();
        let fields: [&dyn Fn(P2) -> Option<f64>; 4] = [
            &move |x| wachspress_rational(&vw, k, x),
            &basis(&mv, k),
            &basis(&ours1, k),
            &basis(&oursr, k),
        ];
        let titles = [
            "Wachspress (c = 1)",
            "mean value (c = r_i)",
            "ours, c = 1",
            "ours, c = r_i",
        ];
        let panels: Vec<Image> = fields
            .iter()
            .zip(titles)
            .map(|(f, t)| {
                let mut img = field(view, &scale, ts, *f);
                draw_edges(&mut img, view, &v, &e, Some(k));
                if r == 0 {
                    titled(&img, t, ts)
                } else {
                    img
                }
            })
            .collect();
        let all: Vec<&str> = names.iter().flatten().copied().collect();
        rows.push(row_title(&row(&panels), &names[r], &all, ts));
    }
    let fig = with_bar(cfg, &stack(&rows), &scale, &ticks, "λ");
    save(cfg, "figure07_basis_comparison.png", &fig, "Figure 7: rows convex / concave / concave; columns Wachspress, mean value, ours c = 1, ours c = |P_i - X| (beta = 1)")
}

/// The picture that the 2D deformations carry: a checkerboard with a figure drawn over the
/// skeleton, so any motion of space is visible.
pub(crate) fn picture(view: View, body: &[(P2, P2)], head: Option<(P2, f64)>) -> Image {
    let n = view.px;
    let mut img = Image::new(n, n, WHITE);
    for j in 0..n {
        for i in 0..n {
            let x = view.at(i, j);
            let check = ((x[0] * 5.0).floor() + (x[1] * 5.0).floor()) as i64 % 2 == 0;
            let mut c = if check {
                Rgb(200, 215, 235)
            } else {
                Rgb(240, 244, 250)
            };
            let ring = ((x.norm() * 8.0).floor() as i64) % 2 == 0;
            if ring && x.norm() > 1.05 {
                c = Rgb(225, 225, 200);
            }
            let dist = body
                .iter()
                .map(|(a, b)| {
                    let e = b - a;
                    let t = ((x - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                    (x - (a + e * t)).norm()
                })
                .fold(f64::INFINITY, f64::min);
            if dist < 0.12 {
                c = if dist < 0.09 {
                    Rgb(240, 140, 40)
                } else {
                    Rgb(120, 60, 20)
                };
            }
            if let Some((h, r)) = head {
                let dh = (x - h).norm();
                if dh < r {
                    c = if dh < r - 0.03 {
                        Rgb(250, 200, 80)
                    } else {
                        Rgb(120, 60, 20)
                    };
                    if (x - h - p2(0.07, 0.04)).norm() < 0.025
                        || (x - h - p2(-0.07, 0.04)).norm() < 0.025
                    {
                        c = BLACK;
                    }
                }
            }
            img.px[j * n + i] = c;
        }
    }
    img
}

/// Warps `src` (drawn in `view`) by moving the control vertices from `rest` to `moved`:
/// a grid of points is bound to the coordinates once and re-positioned; each grid triangle is
/// drawn with the picture's texture. Points where the construction is undefined are dropped.
pub(crate) fn warp(
    coords: &dyn BarycentricCoordinates<f64, 2>,
    moved: &[P2],
    src: &Image,
    view: View,
    grid: usize,
) -> Image {
    let g = grid;
    let mut ws = Workspace::new();
    let mut l = vec![0.0; coords.vertex_count()];
    let margin = 1.15;
    let node = |i: usize, j: usize| {
        p2(
            view.cx + view.half * margin * (2.0 * i as f64 / g as f64 - 1.0),
            view.cy + view.half * margin * (2.0 * j as f64 / g as f64 - 1.0),
        )
    };
    let mut rest_nodes = Vec::new();
    let mut new_nodes = Vec::new();
    for j in 0..=g {
        for i in 0..=g {
            let x = node(i, j);
            rest_nodes.push(x);
            new_nodes.push(match coords.evaluate(&x, &mut ws, &mut l) {
                Ok(()) => Some(moved.iter().zip(&l).map(|(p, c)| p * *c).sum::<P2>()),
                Err(_) => None,
            });
        }
    }
    let mut img = Image::new(view.px, view.px, WHITE);
    let id = |i: usize, j: usize| j * (g + 1) + i;
    for j in 0..g {
        for i in 0..g {
            for tri in [
                [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
            ] {
                let Some(q) = tri
                    .iter()
                    .map(|&k| new_nodes[k])
                    .collect::<Option<Vec<P2>>>()
                else {
                    continue;
                };
                let uv: Vec<(f64, f64)> = tri.iter().map(|&k| view.pixel(&rest_nodes[k])).collect();
                let t = [view.pixel(&q[0]), view.pixel(&q[1]), view.pixel(&q[2])];
                let (w, h) = (img.w, img.h);
                fill_triangle(w, h, t, |x, y, b| {
                    let u = b[0] * uv[0].0 + b[1] * uv[1].0 + b[2] * uv[2].0;
                    let v = b[0] * uv[0].1 + b[1] * uv[1].1 + b[2] * uv[2].1;
                    if u >= 0.0 && v >= 0.0 && (u as usize) < src.w && (v as usize) < src.h {
                        img.px[y * w + x] = src.get(u as usize, v as usize);
                    }
                });
            }
        }
    }
    img
}

pub(crate) fn segments(v: &[P2], e: &[[usize; 2]]) -> Vec<(P2, P2)> {
    e.iter().map(|x| (v[x[0]], v[x[1]])).collect()
}

/// Figures 9 and 10: a picture deformed by moving a skeleton. Mean value coordinates on the
/// skeleton's closed walk (with a triangle for the head, as in the paper) beside ours.
pub fn figures_9_10(cfg: &Config) -> Res {
    let view = View::new(0.0, -0.05, 1.3, cfg.panel);
    let v = vec![
        p2(-0.9, 0.55),
        p2(0.0, 0.45),
        p2(0.0, -0.15),
        p2(0.0, -0.4),
        p2(0.5, -1.0),
        p2(-0.5, -1.0),
        p2(0.9, 0.55),
        p2(-0.2, 0.75),
        p2(0.2, 0.75),
        p2(0.0, 1.05),
    ];
    let e = vec![
        [0, 1],
        [1, 6],
        [1, 2],
        [2, 3],
        [3, 5],
        [3, 4],
        [1, 7],
        [1, 8],
        [7, 8],
        [7, 9],
        [8, 9],
    ];
    let src = picture(view, &segments(&v, &e[..6]), Some((p2(0.0, 0.82), 0.2)));
    let ours = YanSchaefer::standard(ControlShape::new(v.clone(), e.clone())?)?;
    // The closed walk around the skeleton, for mean value coordinates (a degenerate polygon).
    let walk = [0usize, 1, 7, 9, 8, 1, 6, 1, 2, 3, 4, 3, 5, 3, 2, 1];
    let walk_pts: Vec<P2> = walk.iter().map(|&i| v[i]).collect();
    let mv = MeanValue2d::new(walk_pts)?;
    let mut poses = Vec::new();
    for (arms, legs) in [(0.5f64, 0.3), (-0.6, -0.25)] {
        let mut m = v.clone();
        m[0] = p2(-0.9 * arms.cos(), 0.45 + 0.9 * arms.sin() + 0.1);
        m[6] = p2(0.9 * arms.cos(), 0.45 + 0.9 * arms.sin() + 0.1);
        m[4] += p2(legs, 0.1 * legs.abs());
        m[5] += p2(legs * 0.6, -0.1 * legs.abs());
        poses.push(m);
    }
    let draw = |img: &mut Image, pts: &[P2]| draw_edges(img, view, pts, &e, None);
    let mut rest = src.clone();
    draw(&mut rest, &v);
    let ts = cfg.text();
    let mut fig9 = vec![titled(&rest, "rest", ts)];
    for m in &poses {
        let mut img = warp(&ours, m, &src, view, cfg.grid);
        draw(&mut img, m);
        fig9.push(titled(&img, &format!("pose {}", fig9.len()), ts));
    }
    save(
        cfg,
        "figure09_skeleton_deformation.png",
        &row(&fig9),
        "Figure 9: a picture deformed by moving a skeleton (ours, c = 1, beta = 1)",
    )?;
    let walk_moved: Vec<P2> = walk.iter().map(|&i| poses[0][i]).collect();
    let mut mvimg = warp(&mv, &walk_moved, &src, view, cfg.grid);
    draw(&mut mvimg, &poses[0]);
    let mut ourimg = warp(&ours, &poses[0], &src, view, cfg.grid);
    draw(&mut ourimg, &poses[0]);
    save(cfg, "figure10_mean_value_vs_ours.png", &row(&[
        titled(&rest, "rest", ts),
        titled(&mvimg, "mean value (closed walk)", ts),
        titled(&ourimg, "ours", ts),
    ]), "Figure 10: rest pose; mean value coordinates on the skeleton's walk (only the head triangle acts); ours")
}

/// Figure 12: one deformation of an open control polyline with beta = 1, 1.5, 2.
pub fn figure_12(cfg: &Config) -> Res {
    let view = View::new(0.0, 0.0, 1.3, cfg.panel);
    // An open U around the figure.
    let v = vec![
        p2(-0.9, 0.95),
        p2(-0.9, 0.0),
        p2(-0.9, -0.95),
        p2(0.0, -1.05),
        p2(0.9, -0.95),
        p2(0.9, 0.0),
        p2(0.9, 0.95),
    ];
    let e: Vec<[usize; 2]> = (0..6).map(|i| [i, i + 1]).collect();
    let (sv, se) = skeleton();
    let src = picture(view, &segments(&sv, &se[..6]), Some((p2(0.0, 0.82), 0.2)));
    // Expand the bottom, shrink the top; the middle of the sides stays.
    let mut moved = v.clone();
    moved[2] = p2(-1.25, -1.05);
    moved[4] = p2(1.25, -1.05);
    moved[3] = p2(0.0, -1.15);
    moved[0] = p2(-0.45, 0.85);
    moved[6] = p2(0.45, 0.85);
    let mut panels = Vec::new();
    let mut rest = src.clone();
    draw_edges(&mut rest, view, &v, &e, None);
    let ts = cfg.text();
    panels.push(titled(&rest, "rest", ts));
    for beta in [1.0, 1.5, 2.0] {
        let c = YanSchaefer::new(ControlShape::polyline(v.clone())?, beta, Weighting::Unit)?;
        let mut img = warp(&c, &moved, &src, view, cfg.grid);
        draw_edges(&mut img, view, &moved, &e, None);
        panels.push(titled(&img, &format!("β = {beta}"), ts));
    }
    save(
        cfg,
        "figure12_beta.png",
        &row(&panels),
        "Figure 12: rest pose, then the same polyline motion with beta = 1, 1.5, 2",
    )
}

pub(crate) fn dart() -> Vec<P2> {
    vec![p2(0.0, 0.9), p2(-1.0, -0.7), p2(0.0, 0.55), p2(1.0, -0.7)]
}

/// Figure 13: the basis function of the inner (reflex) vertex of a nearly degenerate concave
/// polygon: Wachspress, mean value, ours (c = 1, beta = 1).
pub fn figure_13(cfg: &Config) -> Res {
    let view = View::new(0.0, 0.0, 1.6, cfg.panel);
    let ts = cfg.text();
    let v = dart();
    let e = cycle(v.len());
    let k = 2;
    let mv = MeanValue2d::new(v.clone())?;
    let ours = YanSchaefer::standard(ControlShape::polygon(v.clone())?)?;
    let vw = v.clone();
    let fields: [(&Field, &str); 3] = [
        (&move |x| wachspress_rational(&vw, k, x), "Wachspress"),
        (&basis(&mv, k), "mean value"),
        (&basis(&ours, k), "ours (c = 1, β = 1)"),
    ];
    let scale = Scale::new(-2.0, 2.0, 0.1);
    let panels: Vec<Image> = fields
        .iter()
        .map(|(f, t)| {
            let mut img = field(view, &scale, ts, *f);
            draw_edges(&mut img, view, &v, &e, Some(k));
            titled(&img, t, ts)
        })
        .collect();
    let fig = with_bar(
        cfg,
        &row(&panels),
        &scale,
        &[-2.0, -1.0, 0.0, 1.0, 2.0],
        "λ",
    );
    save(cfg, "figure13_degenerate_concave.png", &fig, "Figure 13: inner vertex of a nearly degenerate concave polygon: Wachspress, mean value, ours")
}

/// Figure 14: three control polygons deformed, mean value beside ours (c = 1, beta = 1).
pub fn figure_14(cfg: &Config) -> Res {
    let view = View::new(0.0, 0.0, 1.5, cfg.panel);
    let src = picture(view, &[], Some((p2(0.0, 0.0), 0.45)));
    let square = vec![p2(-0.8, -0.8), p2(0.8, -0.8), p2(0.8, 0.8), p2(-0.8, 0.8)];
    let square_moved = vec![p2(-0.8, -0.8), p2(0.9, -0.6), p2(1.1, 1.0), p2(-0.6, 0.7)];
    let l = concave_polygon_1();
    let mut l_moved = l.clone();
    l_moved[3] += p2(-0.3, 0.3);
    l_moved[4] += p2(0.25, 0.35);
    let d = dart();
    let mut d_moved = d.clone();
    d_moved[2] = p2(0.0, 0.2); // pull the inner vertex outward (down)
    let mut rows = Vec::new();
    for (v, m) in [(square, square_moved), (l, l_moved), (d, d_moved)] {
        let e = cycle(v.len());
        let mv = MeanValue2d::new(v.clone())?;
        let ours = YanSchaefer::standard(ControlShape::polygon(v.clone())?)?;
        let mut rest = src.clone();
        draw_edges(&mut rest, view, &v, &e, None);
        let mut a = warp(&mv, &m, &src, view, cfg.grid);
        draw_edges(&mut a, view, &m, &e, None);
        let mut b = warp(&ours, &m, &src, view, cfg.grid);
        draw_edges(&mut b, view, &m, &e, None);
        let ts = cfg.text();
        let panels = [rest, a, b];
        rows.push(if rows.is_empty() {
            row(&[
                titled(&panels[0], "rest", ts),
                titled(&panels[1], "mean value", ts),
                titled(&panels[2], "ours", ts),
            ])
        } else {
            row(&panels)
        });
    }
    save(cfg, "figure14_polygon_deformations.png", &stack(&rows), "Figure 14: rest, mean value, ours, for a convex, a concave and the nearly degenerate polygon")
}

// ---------------------------------------------------------------------------------------
// 3D

/// A camera: yaw and pitch, orthographic, fitted to a box of half-size `half`.
pub(crate) struct Camera {
    pub yaw: f64,
    pub pitch: f64,
    pub half: f64,
    pub px: usize,
}

impl Camera {
    pub fn view(&self, p: &P3) -> [f64; 3] {
        let (cy, sy) = (self.yaw.cos(), self.yaw.sin());
        let (cp, sp) = (self.pitch.cos(), self.pitch.sin());
        let x = cy * p[0] + sy * p[1];
        let y0 = -sy * p[0] + cy * p[1];
        let z = p[2];
        let y = cp * y0 - sp * z;
        let up = sp * y0 + cp * z;
        [x, up, y]
    }
    pub fn project(&self, p: &P3) -> [f64; 3] {
        let v = self.view(p);
        let s = self.px as f64 / (2.0 * self.half);
        [(v[0] + self.half) * s, (self.half - v[1]) * s, v[2]]
    }
}

/// A triangle mesh to draw: positions, triangles and one colour per triangle.
pub(crate) struct Mesh<'a> {
    pub pts: &'a [P3],
    pub tris: &'a [[usize; 3]],
    pub colours: Vec<Rgb>,
}

impl Camera {
    fn layer(&self, m: &Mesh) -> crate::raster::Layer {
        let projected: Vec<[f64; 3]> = m.pts.iter().map(|p| self.project(p)).collect();
        let normals: Vec<[f64; 3]> = m
            .tris
            .iter()
            .map(|t| {
                let v: Vec<[f64; 3]> = t.iter().map(|&i| self.view(&m.pts[i])).collect();
                let a = P3::from([v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]]);
                let b = P3::from([v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]]);
                let n = a.cross(&b).normalize();
                [n[0], n[1], n[2]]
            })
            .collect();
        render_layer(self.px, self.px, &projected, &normals, m.tris, &m.colours)
    }
}

/// Renders an opaque mesh, optionally seen through a glass mesh (its nearest surface mixed in
/// at 40%), then lines on top: `(a, b, colour, width in pixels)`.
pub(crate) fn render(
    cam: &Camera,
    opaque: &Mesh,
    glass: Option<&Mesh>,
    lines: &[(P3, P3, Rgb, f64)],
) -> Image {
    let mut img = Image::new(cam.px, cam.px, WHITE);
    let solid = cam.layer(opaque);
    let clear = glass.map(|g| cam.layer(g));
    for k in 0..img.px.len() {
        let s = solid.colour[k];
        let g = clear
            .as_ref()
            .and_then(|c| c.colour[k].map(|col| (col, c.depth[k])));
        img.px[k] = match (s, g) {
            (Some(s), Some((g, gd))) if gd < solid.depth[k] => mix(s, g, 0.4),
            (Some(s), _) => s,
            (None, Some((g, _))) => mix(WHITE, g, 0.75),
            (None, None) => WHITE,
        };
    }
    for (a, b, c, w) in lines {
        let (a, b) = (cam.project(a), cam.project(b));
        img.line((a[0], a[1]), (b[0], b[1]), *w, *c);
    }
    img
}

fn edges_of(tris: &[[usize; 3]]) -> Vec<[usize; 2]> {
    let mut e: Vec<[usize; 2]> = tris
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    e.sort_unstable();
    e.dedup();
    e
}

fn write_obj(cfg: &Config, name: &str, v: &[P3], f: &[[usize; 3]]) -> Res {
    let path = cfg.out.join(name);
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path)?);
    for p in v {
        writeln!(out, "v {} {} {}", p[0], p[1], p[2])?;
    }
    for t in f {
        writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    println!("{}: deformed mesh ({} vertices)", path.display(), v.len());
    Ok(())
}

/// A 3D figure: a mesh before and after, with its control shape drawn as a wireframe.
struct Scene3<'a> {
    cam: Camera,
    mesh: &'a [P3],
    deformed: &'a [P3],
    tris: &'a [[usize; 3]],
    control: &'a [P3],
    moved: &'a [P3],
    control_tris: &'a [[usize; 3]],
    colour: Rgb,
}

impl Scene3<'_> {
    /// Writes `png` (before and after side by side) and `obj` (the deformed mesh).
    fn save(&self, cfg: &Config, png: &str, obj: &str, what: &str) -> Res {
        let edges = edges_of(self.control_tris);
        let w = (self.cam.px as f64 / 300.0).max(1.0);
        let draw = |mesh: &[P3], control: &[P3]| {
            let lines: Vec<(P3, P3, Rgb, f64)> = edges
                .iter()
                .map(|e| (control[e[0]], control[e[1]], Rgb(30, 30, 90), w))
                .collect();
            let m = Mesh {
                pts: mesh,
                tris: self.tris,
                colours: vec![self.colour; self.tris.len()],
            };
            render(&self.cam, &m, None, &lines)
        };
        let ts = (self.cam.px as f64 / 160.0).max(1.0);
        let a = titled(&draw(self.mesh, self.control), "rest", ts);
        let b = titled(&draw(self.deformed, self.moved), "deformed", ts);
        save(cfg, png, &row(&[a, b]), what)?;
        write_obj(cfg, obj, self.deformed, self.tris)
    }
}

/// Binds `mesh` to `coords` and deforms it for the cage positions `moved`.
fn deform3(
    coords: &dyn BarycentricCoordinates<f64, 3>,
    mesh: &[P3],
    moved: &[P3],
) -> Result<Vec<P3>, Box<dyn Error>> {
    let binding = gbc::Binding::new(coords, mesh)?;
    Ok(binding.deform(moved)?)
}

/// Figure 8: a mesh deformed by a closed triangle cage (ours, c = 1, beta = 1).
pub fn figure_8(cfg: &Config) -> Res {
    // The mesh: a bumpy, elongated sphere.
    let (s, tris) = gbc::shapes::icosphere::<f64>(cfg.mesh + 1);
    let mesh: Vec<P3> = s
        .iter()
        .map(|p| {
            let bump = 1.0 + 0.08 * (6.0 * p[0]).sin() * (5.0 * p[1]).sin() * (4.0 * p[2]).cos();
            P3::from([0.55 * p[0], 0.55 * p[1], 1.0 * p[2]]) * bump
        })
        .collect();
    // The cage: a box in three layers (bottom, middle, top rings of 4), 20 triangles.
    let ring = |z: f64, r: f64| {
        (0..4).map(move |k| {
            let t = PI / 4.0 + PI / 2.0 * k as f64;
            P3::from([r * t.cos(), r * t.sin(), z])
        })
    };
    let cage: Vec<P3> = ring(-1.25, 1.0)
        .chain(ring(0.0, 1.0))
        .chain(ring(1.25, 1.0))
        .collect();
    let mut ctris = vec![[0, 2, 1], [0, 3, 2], [8, 9, 10], [8, 10, 11]];
    for layer in 0..2 {
        for k in 0..4 {
            let (a, b) = (layer * 4 + k, layer * 4 + (k + 1) % 4);
            ctris.push([a, b, b + 4]);
            ctris.push([a, b + 4, a + 4]);
        }
    }
    let ys = YanSchaefer::standard(ControlShape::new(cage.clone(), ctris.clone())?)?;
    // Twist the top ring, push the middle ring sideways.
    let mut moved = cage.clone();
    for (k, p) in moved.iter_mut().enumerate() {
        if k >= 8 {
            let t: f64 = 0.7;
            *p = P3::from([
                p[0] * t.cos() - p[1] * t.sin(),
                p[0] * t.sin() + p[1] * t.cos(),
                p[2] + 0.3,
            ]);
        } else if k >= 4 {
            *p += P3::from([0.45, 0.0, 0.0]);
        }
    }
    let deformed = deform3(&ys, &mesh, &moved)?;
    let cam = Camera {
        yaw: 0.5,
        pitch: 0.35,
        half: 1.9,
        px: cfg.panel,
    };
    let scene = Scene3 {
        cam,
        mesh: &mesh,
        deformed: &deformed,
        tris: &tris,
        control: &cage,
        moved: &moved,
        control_tris: &ctris,
        colour: Rgb(230, 190, 120),
    };
    scene.save(cfg, "figure08_cage_deformation.png", "figure08_deformed.obj", "Figure 8: a mesh in a closed triangle cage, and deformed by twisting and bending the cage (ours, c = 1, beta = 1)")
}

/// Figure 11: a tube deformed by a non-manifold triangle sheet inside it (ours, c = 1, beta = 2).
pub fn figure_11(cfg: &Config) -> Res {
    // The tube: rings around the z axis.
    let (rings, around) = (12 * (cfg.mesh + 1), 8 * (cfg.mesh + 1));
    let mut mesh = Vec::new();
    for j in 0..=rings {
        let z = -1.5 + 3.0 * j as f64 / rings as f64;
        let r = 0.42 + 0.06 * (z * 4.0).sin();
        for i in 0..around {
            let t = 2.0 * PI * i as f64 / around as f64;
            mesh.push(P3::from([r * t.cos(), r * t.sin(), z]));
        }
    }
    let mut tris = Vec::new();
    for j in 0..rings {
        for i in 0..around {
            let (a, b) = (j * around + i, j * around + (i + 1) % around);
            tris.push([a, b, b + around]);
            tris.push([a, b + around, a + around]);
        }
    }
    // The sheet: three fins on a spine along the axis; every spine edge has three triangles.
    let k = 6;
    let mut sheet: Vec<P3> = (0..=k)
        .map(|i| P3::from([0.0, 0.0, -1.3 + 2.6 * i as f64 / k as f64]))
        .collect();
    let mut stris = Vec::new();
    for fin in 0..3 {
        let t = 2.0 * PI * fin as f64 / 3.0 + 0.4;
        let base = sheet.len();
        for i in 0..=k {
            sheet.push(P3::from([
                0.25 * t.cos(),
                0.25 * t.sin(),
                -1.3 + 2.6 * i as f64 / k as f64,
            ]));
        }
        for i in 0..k {
            stris.push([i, i + 1, base + i + 1]);
            stris.push([i, base + i + 1, base + i]);
        }
    }
    let ys = YanSchaefer::new(
        ControlShape::new(sheet.clone(), stris.clone())?,
        2.0,
        Weighting::Unit,
    )?;
    // Bend the upper half of the sheet about the y axis, progressively.
    let moved: Vec<P3> = sheet
        .iter()
        .map(|p| {
            let a = 0.9 * (p[2].max(0.0) / 1.3);
            let (c, s) = (a.cos(), a.sin());
            if p[2] > 0.0 {
                P3::from([p[0] * c + p[2] * s, p[1], -p[0] * s + p[2] * c])
            } else {
                *p
            }
        })
        .collect();
    let deformed = deform3(&ys, &mesh, &moved)?;
    let ts = cfg.text();
    let fin_colours: Vec<Rgb> = (0..stris.len())
        .map(|t| mix(PALETTE[t / (2 * k)], WHITE, 0.25))
        .collect();
    let w = (cfg.panel as f64 / 200.0).max(1.0);
    // The spine (every edge in three triangles) thick and dark; the fins' outer edges thin.
    let lines = |pts: &[P3]| -> Vec<(P3, P3, Rgb, f64)> {
        let mut l: Vec<(P3, P3, Rgb, f64)> = (0..k)
            .map(|i| (pts[i], pts[i + 1], BLACK, 2.5 * w))
            .collect();
        for t in &stris {
            for e in [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]] {
                if e[0] > k || e[1] > k {
                    l.push((pts[e[0]], pts[e[1]], Rgb(60, 60, 60), 0.6 * w));
                }
            }
        }
        l
    };
    let cam = Camera {
        yaw: 0.3,
        pitch: 0.25,
        half: 1.8,
        px: cfg.panel,
    };
    let tube = |pts| Mesh {
        pts,
        tris: &tris,
        colours: vec![Rgb(170, 200, 140); tris.len()],
    };
    let fins = |pts| Mesh {
        pts,
        tris: &stris,
        colours: fin_colours.clone(),
    };
    let rest = render(
        &cam,
        &fins(&sheet[..]),
        Some(&tube(&mesh[..])),
        &lines(&sheet),
    );
    let bent = render(
        &cam,
        &fins(&moved[..]),
        Some(&tube(&deformed[..])),
        &lines(&moved),
    );
    let top = Camera {
        yaw: -0.35,
        pitch: 1.05,
        half: 1.1,
        px: cfg.panel,
    };
    let mut sheet_only = render(&top, &fins(&sheet[..]), None, &lines(&sheet));
    font::label(
        &mut sheet_only,
        cfg.panel as f64 / 2.0,
        cfg.panel as f64 - 8.0 * ts,
        "spine: 3 triangles per edge",
        ts,
        Align::Centre,
        INK,
    );
    let fig = row(&[
        titled(&sheet_only, "the sheet alone", ts),
        titled(&rest, "rest (tube as glass)", ts),
        titled(&bent, "the sheet bent", ts),
    ]);
    save(cfg, "figure11_sheet_deformation.png", &fig, "Figure 11: a tube around a non-manifold sheet (three fins on one spine), bent by bending the sheet (ours, beta = 2)")?;
    write_obj(cfg, "figure11_deformed.obj", &deformed, &tris)
}
