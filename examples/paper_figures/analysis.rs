//! Figures that measure: one basis function as beta varies, the rate of interpolation, which
//! pairs dominate where, the negative region of an irregular convex hexagon, and the far field.
//! The numbers they measure are printed and written to `measurements.txt` beside the figures.

use crate::font::{self, Align};
use crate::plot::{caption, field_image, row, stack, titled, Axis, Plot, Scale, INK, PALETTE};
use crate::raster::{mix, Image, Rgb, BLACK, WHITE};
use crate::scenes::{
    basis, basis_scale, concave_polygon_1, convex_polygon, cycle, draw_edges, field, p2, save,
    skeleton, with_bar, Res, View, P2,
};
use crate::Config;
use gbc::simplex::{facet_d, signed_volume, simplex_coordinates, unsigned_volume};
use gbc::{
    BarycentricCoordinates, ControlShape, MeanValue2d, Point, Weighting, Workspace, YanSchaefer,
};
use std::f64::consts::PI;
use std::io::Write;

/// Appends lines to `measurements.txt` in the output folder (and prints them).
fn record(cfg: &Config, lines: &[String]) -> Res {
    let path = cfg.out.join("measurements.txt");
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)?;
    for l in lines {
        println!("  {l}");
        writeln!(f, "{l}")?;
    }
    Ok(())
}

/// Starts a fresh `measurements.txt`.
pub fn start_measurements(cfg: &Config) -> Res {
    let quick = if cfg.panel < 200 {
        " (quick run: coarse grids)"
    } else {
        ""
    };
    std::fs::write(
        cfg.out.join("measurements.txt"),
        format!("Numbers measured by the paper_figures example{quick}.\n"),
    )?;
    Ok(())
}

/// One basis function (the reflex vertex of the notched square) for beta = 1, 1.5, 2, 3.
pub fn beta_series(cfg: &Config) -> Res {
    let ts = cfg.text();
    let v = concave_polygon_1();
    let e = cycle(v.len());
    let k = 4;
    let view = View::new(0.0, 0.0, 1.4, cfg.panel);
    let (scale, ticks) = basis_scale();
    let mut panels = Vec::new();
    for beta in [1.0, 1.5, 2.0, 3.0] {
        let c = YanSchaefer::new(ControlShape::polygon(v.clone())?, beta, Weighting::Unit)?;
        let mut img = field(view, &scale, ts, &basis(&c, k));
        draw_edges(&mut img, view, &v, &e, Some(k));
        panels.push(titled(&img, &format!("β = {beta}"), ts));
    }
    let fig = with_bar(cfg, &row(&panels), &scale, &ticks, "λ");
    save(
        cfg,
        "beta_series.png",
        &fig,
        "one basis function (reflex vertex of the notched square, c = 1) for beta = 1, 1.5, 2, 3",
    )
}

/// The error of interpolation at distance `h` from a target point of the boundary, for points
/// `target + h * dir`, against the limit `expected`.
fn rate_series<const N: usize>(
    coords: &YanSchaefer<f64, N>,
    target: Point<f64, N>,
    dir: Point<f64, N>,
    expected: &[f64],
    hs: &[f64],
) -> Result<Vec<(f64, f64)>, Box<dyn std::error::Error>> {
    let mut out = Vec::new();
    for &h in hs {
        let l = coords.coordinates(&(target + dir * h))?;
        let err = l
            .iter()
            .zip(expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        out.push((h, err));
    }
    Ok(out)
}

/// Least-squares slope of log10(err) against log10(h).
fn slope(pts: &[(f64, f64)]) -> f64 {
    let xy: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|p| (p.0.log10(), p.1.log10()))
        .collect();
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// The three approaches (facet interior, ridge, vertex) on the first facet of a shape, each
/// moving towards the centroid of the shape's vertices.
#[allow(clippy::type_complexity)]
fn approaches<const N: usize>(
    shape: ControlShape<f64, N>,
    hs: &[f64],
) -> Result<Vec<(&'static str, Vec<(f64, f64)>)>, Box<dyn std::error::Error>> {
    let v = shape.vertices().to_vec();
    let f = shape.facets()[0];
    let n = v.len();
    let centre = v.iter().fold(Point::<f64, N>::zeros(), |a, p| a + p) / n as f64;
    let coords = YanSchaefer::standard(shape)?;
    let mut out = Vec::new();
    let mut cases: Vec<(&'static str, Vec<usize>)> = vec![("facet", f.to_vec())];
    if N > 2 {
        cases.push(("ridge", f[..N - 1].to_vec()));
    }
    cases.push(("vertex", vec![f[0]]));
    for (name, on) in cases {
        let target = on.iter().fold(Point::<f64, N>::zeros(), |a, &i| a + v[i]) / on.len() as f64;
        let mut expected = vec![0.0; n];
        for &i in &on {
            expected[i] = 1.0 / on.len() as f64;
        }
        let d = centre - target;
        out.push((
            name,
            rate_series(&coords, target, d / d.norm(), &expected, hs)?,
        ));
    }
    Ok(out)
}

fn perturbed<const N: usize>(v: Vec<Point<f64, N>>) -> Vec<Point<f64, N>> {
    v.into_iter()
        .enumerate()
        .map(|(k, p)| {
            Point::from(std::array::from_fn::<f64, N, _>(|i| {
                p[i] + 0.12 * ((k * (i + 2)) as f64 * 1.7 + i as f64).sin()
            }))
        })
        .collect()
}

/// Interpolation error against the distance h to the boundary, log-log, in 2D, 3D and 4D.
pub fn interpolation_rate(cfg: &Config) -> Res {
    let ts = cfg.text();
    let hs: Vec<f64> = (2..=14).map(|k| 10f64.powf(-(k as f64) / 2.0)).collect();
    let poly = ControlShape::polygon(concave_polygon_1())?;
    let (v3, f3) = gbc::shapes::cross_polytope::<f64, 3>();
    let (v4, f4) = gbc::shapes::cross_polytope::<f64, 4>();
    let sets = [
        ("2D: notched square", approaches(poly, &hs)?),
        (
            "3D: octahedron",
            approaches(ControlShape::new(perturbed(v3), f3)?, &hs)?,
        ),
        (
            "4D: cross-polytope",
            approaches(ControlShape::new(perturbed(v4), f4)?, &hs)?,
        ),
    ];
    let (w, h) = (
        (cfg.panel as f64 * 1.05) as usize,
        (cfg.panel as f64 * 1.0) as usize,
    );
    let mut panels = Vec::new();
    let mut lines = vec!["interpolation error max_j |λ_j(x) - λ_j(limit)| at distance h (c = 1, β = 1), fitted log-log slopes:".to_string()];
    for (title, series) in &sets {
        let mut plot = Plot::new(
            w,
            h,
            Axis {
                lo: -7.2,
                hi: -0.8,
                log: true,
                step: 0.0,
            },
            Axis {
                lo: -12.5,
                hi: 0.3,
                log: true,
                step: 0.0,
            },
            "distance h",
            "",
            title,
            ts,
        );
        // A reference line of slope 1.
        plot.series(&[(1e-7, 1e-7 * 0.5), (1e-1, 1e-1 * 0.5)], INK, true);
        let mut legend = Vec::new();
        for (k, (name, pts)) in series.iter().enumerate() {
            let c = PALETTE[k];
            plot.series(pts, c, false);
            plot.markers(pts, c, k);
            let s = slope(pts);
            legend.push((format!("{name}: slope {s:.2}"), c, k, false));
            lines.push(format!("  {title}, approaching a {name}: slope {s:.3}"));
        }
        legend.push(("slope 1".to_string(), INK, 0, true));
        plot.legend(&legend, false);
        panels.push(plot.img);
    }
    record(cfg, &lines)?;
    let fig = row(&panels);
    let cap = caption(
        fig.w,
        &[
            "error max_j |λ_j(x) - λ_j(limit)| at points x at distance h from a facet's centroid, a ridge's midpoint"
                .to_string(),
            "and a vertex (moving towards the shape's centre; c = 1, β = 1); the legend gives the fitted slopes"
                .to_string(),
        ],
        ts * 0.85,
    );
    save(
        cfg,
        "interpolation_rate.png",
        &stack(&[fig, cap]),
        "interpolation error against the distance h to a facet, a ridge and a vertex (log-log)",
    )
}

/// The blend weight `mu_p` of every pair at `x` (Chapter 4), with the pair's multiplicity,
/// computed from the public simplex functions; and the barycentric coordinates of `x` in each
/// pair's simplex (None for flat pairs).
#[allow(clippy::type_complexity)]
fn blend_weights(
    shape: &ControlShape<f64, 2>,
    beta: f64,
    x: &P2,
) -> (Vec<f64>, Vec<Option<[f64; 3]>>) {
    let v = shape.vertices();
    let mut mu = Vec::new();
    let mut b = Vec::new();
    for p in shape.pairs() {
        let (a, r, c) = (v[p.first_apex], v[p.ridge()[0]], v[p.second_apex()]);
        let vol = signed_volume(&a, &[r, c]);
        let f1 = shape.facets()[p.facets[0]];
        let f2 = shape.facets()[p.facets[1]];
        let len = |f: [usize; 2]| unsigned_volume(&[v[f[0]], v[f[1]]]).unwrap_or(0.0);
        let d1 = facet_d(&[v[f1[0]], v[f1[1]]], x);
        let d2 = facet_d(&[v[f2[0]], v[f2[1]]], x);
        let m = p.multiplicity as f64 * vol * vol / (len(f1) * len(f2) * (d1 * d2).powf(beta));
        mu.push(m);
        let mut l = [0.0; 3];
        b.push(simplex_coordinates(&a, &[r, c], x, &mut l).map(|_| l));
    }
    (mu, b)
}

/// Which pair dominates where: each point coloured by the pair with the largest blend weight
/// mu_p, paler where that pair carries a smaller share of W = sum mu_p.
pub fn dominant_pairs(cfg: &Config) -> Res {
    let ts = cfg.text();
    let (sv, se) = skeleton();
    let cases = [
        (
            "notched square",
            ControlShape::polygon(concave_polygon_1())?,
        ),
        ("skeleton", ControlShape::new(sv, se)?),
    ];
    let view = View::new(0.0, 0.0, 1.4, cfg.panel);
    let n = view.px;
    let mut panels = Vec::new();
    let mut lines = Vec::new();
    for (name, shape) in &cases {
        let coords = YanSchaefer::standard(shape.clone())?;
        let np = shape.pairs().len();
        let mut best = vec![usize::MAX; n * n];
        let mut img = Image::new(n, n, WHITE);
        let mut worst: f64 = 0.0;
        let mut ws = Workspace::new();
        let mut lam = vec![0.0; shape.vertices().len()];
        for j in 0..n {
            for i in 0..n {
                let x = view.at(i, j);
                let (mu, b) = blend_weights(shape, 1.0, &x);
                let total: f64 = mu.iter().sum();
                if !(total.is_finite() && total > 0.0) {
                    continue;
                }
                let (k, m) = mu
                    .iter()
                    .enumerate()
                    .fold(
                        (0, f64::NEG_INFINITY),
                        |acc, (k, &m)| if m > acc.1 { (k, m) } else { acc },
                    );
                best[j * n + i] = k;
                let share = m / total;
                let t = ((share - 1.0 / np as f64) / (1.0 - 1.0 / np as f64)).clamp(0.0, 1.0);
                img.px[j * n + i] = mix(Rgb(238, 238, 238), PALETTE[k % 10], 0.2 + 0.8 * t);
                // The blend identity: lambda = sum mu_p b_p / sum mu_p (checked on a sparse
                // subgrid against the crate).
                if (i % 7 == 0) && (j % 7 == 0) && coords.evaluate(&x, &mut ws, &mut lam).is_ok() {
                    let mut blend = vec![0.0; lam.len()];
                    for (p, (m, bp)) in shape.pairs().iter().zip(mu.iter().zip(&b)) {
                        if let Some(bp) = bp {
                            for (slot, vtx) in p.simplex().enumerate() {
                                blend[vtx] += m * bp[slot] / total;
                            }
                        }
                    }
                    let scale = lam.iter().fold(1.0f64, |a, l| a.max(l.abs()));
                    for (a, c) in blend.iter().zip(&lam) {
                        worst = worst.max((a - c).abs() / scale);
                    }
                }
            }
        }
        // Region borders.
        for j in 0..n {
            for i in 0..n {
                let k = best[j * n + i];
                if (i + 1 < n && best[j * n + i + 1] != k)
                    || (j + 1 < n && best[(j + 1) * n + i] != k)
                {
                    img.px[j * n + i] = mix(img.px[j * n + i], BLACK, 0.6);
                }
            }
        }
        let v = shape.vertices().to_vec();
        let e: Vec<[usize; 2]> = shape.facets().to_vec();
        draw_edges(&mut img, view, &v, &e, None);
        // Each pair's corner: an arc of its colour at its ridge vertex, in the angular gap the
        // pair spans (at a vertex of degree 2, the corner triangle's own angle, and both
        // sides when the pair is counted twice).
        let w = (cfg.panel as f64 / 160.0).max(1.0);
        let degree = |i: usize| e.iter().filter(|f| f.contains(&i)).count();
        for (k, p) in shape.pairs().iter().enumerate() {
            let c = v[p.ridge()[0]];
            let ang = |q: P2| (q - c)[1].atan2((q - c)[0]);
            let t0 = ang(v[p.first_apex]);
            let mut t1 = ang(v[p.second_apex()]);
            while t1 <= t0 {
                t1 += 2.0 * PI;
            }
            let (t0, t1) = if degree(p.ridge()[0]) == 2 && t1 - t0 > PI {
                (t1, t0 + 2.0 * PI)
            } else {
                (t0, t1)
            };
            let r = cfg.panel as f64 * 0.04;
            let colour = PALETTE[k % 10];
            let mut gaps = vec![(t0, t1)];
            if p.multiplicity == 2 {
                gaps.push((t1, t0 + 2.0 * PI));
            }
            for (a, b) in gaps {
                img.arc(view.pixel(&c), r, a + 0.12, b - 0.12, 4.0 * w, WHITE);
                img.arc(view.pixel(&c), r, a + 0.12, b - 0.12, 2.5 * w, colour);
            }
        }
        lines.push(format!(
            "dominant pairs, {name}: {np} pairs; blend identity lambda = sum mu_p b_p / sum mu_p against the crate: largest scaled difference {worst:.1e}"
        ));
        panels.push(titled(&img, &format!("{name} ({np} pairs)"), ts));
    }
    record(cfg, &lines)?;
    let fig = row(&panels);
    let cap = caption(
        fig.w,
        &[
            "colour: the pair with the largest μ_p (its arc at its corner);".to_string(),
            "paler where it carries less of W = Σ μ_p".to_string(),
        ],
        ts * 0.85,
    );
    save(
        cfg,
        "dominant_pairs.png",
        &stack(&[fig, cap]),
        "which pair dominates where: the pair with the largest blend weight mu_p (c = 1, beta = 1)",
    )
}

fn hexagon() -> Vec<P2> {
    vec![
        p2(0.0, 0.0),
        p2(2.0, -0.3),
        p2(3.2, 1.0),
        p2(2.6, 2.4),
        p2(0.9, 2.8),
        p2(-0.6, 1.4),
    ]
}

/// Strictly inside a counter-clockwise convex polygon.
fn inside_convex(v: &[P2], x: &P2) -> bool {
    (0..v.len()).all(|i| {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        let (e, d) = (b - a, x - a);
        e[0] * d[1] - e[1] * d[0] > 0.0
    })
}

/// The smallest coordinate over a grid of `m x m` points of the hexagon's bounding box that lie
/// strictly inside it: (minimum, where, which vertex).
fn grid_minimum(
    coords: &YanSchaefer<f64, 2>,
    v: &[P2],
    m: usize,
) -> Result<(f64, P2, usize), Box<dyn std::error::Error>> {
    let (x0, x1, y0, y1) = (-0.6, 3.2, -0.3, 2.8);
    let mut best = (f64::INFINITY, p2(0.0, 0.0), 0);
    let mut pts = Vec::with_capacity(m);
    let mut out = Vec::new();
    for j in 0..m {
        pts.clear();
        let y = y0 + (y1 - y0) * (j as f64 + 0.5) / m as f64;
        for i in 0..m {
            let x = p2(x0 + (x1 - x0) * (i as f64 + 0.5) / m as f64, y);
            if inside_convex(v, &x) {
                pts.push(x);
            }
        }
        out.resize(pts.len() * v.len(), 0.0);
        gbc::batch::par_evaluate_batch(coords, &pts, &mut out)?;
        for (x, l) in pts.iter().zip(out.chunks_exact(v.len())) {
            for (k, &c) in l.iter().enumerate() {
                if c < best.0 {
                    best = (c, *x, k);
                }
            }
        }
    }
    Ok(best)
}

/// Refines a grid minimum by a shrinking pattern search (inside the hexagon).
fn refine(
    coords: &YanSchaefer<f64, 2>,
    v: &[P2],
    start: (f64, P2, usize),
    step: f64,
) -> (f64, P2, usize) {
    let f = |x: &P2| -> Option<(f64, usize)> {
        if !inside_convex(v, x) {
            return None;
        }
        let l = coords.coordinates(x).ok()?;
        l.iter()
            .enumerate()
            .map(|(k, c)| (*c, k))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    };
    let (mut best, mut x, mut k) = start;
    let mut h = step;
    while h > 1e-9 {
        let mut moved = false;
        for d in [p2(h, 0.0), p2(-h, 0.0), p2(0.0, h), p2(0.0, -h)] {
            if let Some((c, kk)) = f(&(x + d)) {
                if c < best {
                    best = c;
                    x += d;
                    k = kk;
                    moved = true;
                }
            }
        }
        if !moved {
            h /= 2.0;
        }
    }
    (best, x, k)
}

/// Where the coordinates of the irregular convex hexagon are negative inside, for beta = 1, 2,
/// 3 (c = 1): the smallest coordinate at each point, on a log scale where it is negative.
pub fn negative_hexagon(cfg: &Config) -> Res {
    let ts = cfg.text();
    let v = hexagon();
    let e = cycle(v.len());
    let view = View::new(1.3, 1.25, 1.95, cfg.panel);
    let m = cfg.measure;
    let mut panels = Vec::new();
    let mut lines = vec![format!(
        "negative coordinates inside the hexagon (0,0), (2,-0.3), (3.2,1), (2.6,2.4), (0.9,2.8), (-0.6,1.4), c = 1: \
         grid of {m} x {m} points over [-0.6, 3.2] x [-0.3, 2.8] (those strictly inside), then a pattern search from the grid minimum"
    )];
    // Negative values: blues by log10 of the magnitude, from 1e-7 (lightest) to 1 (darkest).
    let neg = |c: f64| {
        let t = ((-c).log10() + 7.0) / 7.0;
        let blues = colorous::BLUES.eval_continuous(0.3 + 0.7 * t.clamp(0.0, 1.0));
        Rgb(blues.r, blues.g, blues.b)
    };
    for beta in [1.0, 2.0, 3.0] {
        let coords = YanSchaefer::new(ControlShape::polygon(v.clone())?, beta, Weighting::Unit)?;
        let grid = grid_minimum(&coords, &v, m)?;
        let (best, at, k) = refine(&coords, &v, grid, 3.8 / m as f64);
        lines.push(format!(
            "  beta = {beta}: grid minimum {:.3e} at ({:.4}, {:.4}) (vertex {}), refined {:.4e} at ({:.5}, {:.5}) (vertex {k})",
            grid.0, grid.1[0], grid.1[1], grid.2, best, at[0], at[1]
        ));
        let n = view.px;
        let mut img = Image::new(n, n, WHITE);
        let mut vals = vec![None; n * n];
        for j in 0..n {
            for i in 0..n {
                let x = view.at(i, j);
                if !inside_convex(&v, &x) {
                    continue;
                }
                let l = coords.coordinates(&x)?;
                let c = l.iter().copied().fold(f64::INFINITY, f64::min);
                vals[j * n + i] = Some(c);
            }
        }
        let pos = Scale::new(-1.0, 0.5, 0.05);
        let base = field_image(n, &vals, &pos, ts);
        for (k, c) in vals.iter().enumerate() {
            if let Some(c) = c {
                img.px[k] = if *c < 0.0 { neg(*c) } else { base.px[k] };
            }
        }
        // The zero line.
        for j in 0..n {
            for i in 0..n {
                let s = |a: usize, b: usize| vals[b * n + a].map(|c| c < 0.0);
                let here = s(i, j);
                if here.is_some()
                    && ((i + 1 < n && s(i + 1, j).is_some() && s(i + 1, j) != here)
                        || (j + 1 < n && s(i, j + 1).is_some() && s(i, j + 1) != here))
                {
                    img.px[j * n + i] = BLACK;
                }
            }
        }
        draw_edges(&mut img, view, &v, &e, None);
        let note = if best < 0.0 {
            let p = view.pixel(&at);
            let r = 4.0 * ts;
            img.line((p.0 - r, p.1 - r), (p.0 + r, p.1 + r), ts, Rgb(220, 20, 60));
            img.line((p.0 - r, p.1 + r), (p.0 + r, p.1 - r), ts, Rgb(220, 20, 60));
            format!("min {best:.2e} (λ_{k})")
        } else {
            "no negative value".to_string()
        };
        font::label_halo(
            &mut img,
            n as f64 / 2.0,
            n as f64 - 9.0 * ts,
            &note,
            ts,
            Align::Centre,
            INK,
            WHITE,
        );
        panels.push(titled(&img, &format!("β = {beta}"), ts));
    }
    record(cfg, &lines)?;
    // A bar for the negative shades (log scale).
    let fig = row(&panels);
    let bh = (fig.h as f64 * 0.6) as usize;
    let mut bar = Image::new((60.0 * ts) as usize, fig.h, WHITE);
    let (bx, by) = ((4.0 * ts) as i64, (fig.h - bh) as i64 / 2);
    for y in 0..bh {
        let t = y as f64 / (bh - 1) as f64;
        let c = -(10f64.powf(-7.0 * t));
        bar.fill_rect(
            bx,
            by + y as i64,
            bx + (7.0 * ts) as i64,
            by + y as i64 + 1,
            neg(c),
        );
    }
    bar.rect(bx, by, bx + (7.0 * ts) as i64, by + bh as i64, INK);
    for e10 in [0, -2, -4, -6] {
        let y = by as f64 + (-e10 as f64 / 7.0) * (bh - 1) as f64;
        font::label(
            &mut bar,
            bx as f64 + 9.0 * ts,
            y,
            &if e10 == 0 {
                "-1".to_string()
            } else {
                format!("-10^{{{e10}}}")
            },
            ts,
            Align::Left,
            INK,
        );
    }
    font::label(
        &mut bar,
        bx as f64,
        by as f64 - 14.0 * ts,
        "min_j λ_j",
        ts,
        Align::Left,
        INK,
    );
    let mut out = Image::new(fig.w + bar.w, fig.h, WHITE);
    out.blit(&fig, 0, 0);
    out.blit(&bar, fig.w, 0);
    let cap = caption(
        out.w,
        &[
            "blue: the smallest coordinate is negative (darker: more negative, log scale);".to_string(),
            "yellow: all coordinates are positive (level lines every 0.05); black: zero line; red cross: the minimum".to_string(),
        ],
        ts * 0.85,
    );
    save(
        cfg,
        "negative_hexagon.png",
        &stack(&[out, cap]),
        "where the coordinates are negative inside an irregular convex hexagon, beta = 1, 2, 3",
    )
}

/// The far field: lambda_k(t u) / t for a unit direction u at angle theta, for t = 10^4 (the
/// limit L_k(u)), for ours (c = 1 and c = r) and mean value coordinates.
pub fn far_field(cfg: &Config) -> Res {
    let ts = cfg.text();
    let cases = [
        ("convex hexagon", convex_polygon(), 0usize),
        ("notched square", concave_polygon_1(), 4),
    ];
    let steps = if cfg.panel < 200 { 90 } else { 720 };
    let mut panels = Vec::new();
    let mut lines = vec![
        "far field: lambda_k(t u)/t against the direction u = (cos theta, sin theta); L = its value at t = 1e4".to_string(),
    ];
    for (name, v, k) in cases {
        let shape = ControlShape::polygon(v.clone())?;
        let constructions: Vec<(&str, Box<dyn BarycentricCoordinates<f64, 2>>)> = vec![
            (
                "ours, c = 1",
                Box::new(YanSchaefer::standard(shape.clone())?),
            ),
            (
                "ours, c = r",
                Box::new(YanSchaefer::new(
                    shape,
                    1.0,
                    Weighting::ridge_distance(1.0),
                )?),
            ),
            ("mean value", Box::new(MeanValue2d::new(v.clone())?)),
        ];
        // The derived limit for ours in 2D: d_f(t u) / t -> 2 for every edge, so the blend
        // weights tend to constants mu_p^inf = m_p c_p Vol(S_p)^2 / (|f1| |f2|) (up to a common
        // factor; c = r^alpha adds the common factor t^alpha), and lambda tends to the fixed
        // affine blend l = sum mu^inf b_p / sum mu^inf: L_k(u) = grad l_k . u, a sinusoid in theta.
        let blend = |x: &P2, shape: &ControlShape<f64, 2>| -> Vec<f64> {
            let vv = shape.vertices();
            let mut out = vec![0.0; vv.len()];
            let mut total = 0.0;
            for p in shape.pairs() {
                let (a, r, b) = (vv[p.first_apex], vv[p.ridge()[0]], vv[p.second_apex()]);
                let vol = signed_volume(&a, &[r, b]);
                let mu = p.multiplicity as f64 * vol * vol / ((r - a).norm() * (b - r).norm());
                let mut l = [0.0; 3];
                if simplex_coordinates(&a, &[r, b], x, &mut l).is_some() {
                    for (slot, vtx) in p.simplex().enumerate() {
                        out[vtx] += mu * l[slot];
                    }
                    total += mu;
                }
            }
            out.iter().map(|w| w / total).collect()
        };
        let poly = ControlShape::polygon(v.clone())?;
        let predicted = |u: P2| blend(&u, &poly)[k] - blend(&p2(0.0, 0.0), &poly)[k];
        let mut series = Vec::new();
        let mut dev_pred = 0.0f64;
        for (ci, (cname, c)) in constructions.iter().enumerate() {
            let mut pts = Vec::new();
            let (mut conv, mut pu, mut lp, mut lo, mut hi) =
                (0.0f64, 0.0f64, 0.0f64, f64::INFINITY, f64::NEG_INFINITY);
            for s in 0..=steps {
                let th = 2.0 * PI * s as f64 / steps as f64;
                let u = p2(th.cos(), th.sin());
                let at = |t: f64| {
                    c.coordinates(&(u * t))
                        .map(|l| l.iter().map(|x| x / t).collect::<Vec<f64>>())
                };
                let (l4, l5) = (at(1e4)?, at(1e5)?);
                conv = conv.max((l4[k] - l5[k]).abs());
                // Partition of unity and linear precision of the limit: sum L = 0, sum L P = u.
                pu = pu.max(l5.iter().sum::<f64>().abs());
                let rep = v.iter().zip(&l5).fold(p2(0.0, 0.0), |a, (p, l)| a + p * *l);
                lp = lp.max((rep - u).norm());
                lo = lo.min(l4[k]);
                hi = hi.max(l4[k]);
                pts.push((th.to_degrees(), l4[k]));
                if ci == 0 {
                    dev_pred = dev_pred.max((predicted(u) - l5[k]).abs());
                }
            }
            // How far from a sinusoid a cos(theta) + b sin(theta) (least squares) the limit is.
            let (mut ca, mut cb) = (0.0, 0.0);
            for &(deg, l) in &pts[..steps] {
                let th = deg.to_radians();
                ca += l * th.cos() * 2.0 / steps as f64;
                cb += l * th.sin() * 2.0 / steps as f64;
            }
            let sinus = pts
                .iter()
                .map(|&(deg, l)| {
                    let th = deg.to_radians();
                    (l - ca * th.cos() - cb * th.sin()).abs()
                })
                .fold(0.0, f64::max);
            lines.push(format!(
                "  {name}, vertex {k}, {cname}: L_k ranges over [{lo:.3}, {hi:.3}]; |L(1e4) - L(1e5)| <= {conv:.1e}; |sum L| <= {pu:.1e}, |sum L P - u| <= {lp:.1e} (at t = 1e5); largest distance from the best sinusoid {sinus:.1e}"
            ));
            series.push((cname.to_string(), pts));
        }
        lines.push(format!(
            "  {name}, vertex {k}: derived limit grad l_k . u against ours (c = 1) at t = 1e5: largest difference {dev_pred:.1e}"
        ));
        let ymax = series
            .iter()
            .flat_map(|s| s.1.iter().map(|p| p.1.abs()))
            .fold(0.0, f64::max);
        let ymax = (ymax * 1.15 * 10.0).ceil() / 10.0;
        let mut plot = Plot::new(
            (cfg.panel as f64 * 1.2) as usize,
            cfg.panel,
            Axis {
                lo: 0.0,
                hi: 360.0,
                log: false,
                step: 90.0,
            },
            Axis {
                lo: -ymax,
                hi: ymax,
                log: false,
                step: 0.0,
            },
            "direction θ (degrees)",
            "λ_k(t u)/t",
            name,
            ts,
        );
        for (i, (_, pts)) in series.iter().enumerate() {
            plot.series(pts, PALETTE[i], i == 1);
        }
        panels.push(plot.img);
    }
    record(cfg, &lines)?;
    let fig = row(&panels);
    let cap = caption(
        fig.w,
        &[
            "blue: ours, c = 1; orange, dashed: ours, c = r; green: mean value".to_string(),
            "all grow linearly: λ_k(t u) ≈ t (grad l_k · u), a sinusoid in θ".to_string(),
        ],
        ts * 0.85,
    );
    save(
        cfg,
        "far_field.png",
        &stack(&[fig, cap]),
        "far field: lambda_k(t u)/t at t = 1e4 against the direction, ours and mean value",
    )
}

/// The gradient of one basis function (the reflex vertex of the notched square, c = 1,
/// beta = 1): the function with its level lines, and the magnitude of its gradient as a colour
/// map with the gradient's direction as arrows. Measures the differentiated identities over
/// the picture, the gradient on both sides of an edge, and around the vertex.
pub fn gradient_field(cfg: &Config) -> Res {
    let ts = cfg.text();
    let v = concave_polygon_1();
    let k = 4;
    let e = cycle(v.len());
    let n = v.len();
    let coords = YanSchaefer::standard(ControlShape::polygon(v.clone())?)?;
    let view = View::new(0.0, 0.0, 1.4, cfg.panel);
    let px = view.px;
    let mut ws = Workspace::new();
    let (mut l, mut g) = (vec![0.0; n], vec![0.0; 2 * n]);
    let mut gradient = |x: &P2| -> Option<(f64, [f64; 2], f64)> {
        coords
            .evaluate_with_gradients(x, &mut ws, &mut l, &mut g)
            .ok()?;
        // The residual of both differentiated identities, relative to max(1, |gradient|).
        let scale = g.iter().fold(1.0f64, |m, a| m.max(a.abs()));
        let mut res = 0.0f64;
        for a in 0..2 {
            let s: f64 = (0..n).map(|i| g[2 * i + a]).sum();
            res = res.max(s.abs());
            for b in 0..2 {
                let lin: f64 = v.iter().enumerate().map(|(i, p)| p[b] * g[2 * i + a]).sum();
                res = res.max((lin - if a == b { 1.0 } else { 0.0 }).abs());
            }
        }
        Some((l[k], [g[2 * k], g[2 * k + 1]], res / scale))
    };
    let mut values = vec![None; px * px];
    let mut magnitude = vec![None; px * px];
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for j in 0..px {
        for i in 0..px {
            if let Some((lk, gk, res)) = gradient(&view.at(i, j)) {
                let m = gk[0].hypot(gk[1]);
                values[j * px + i] = Some(lk);
                magnitude[j * px + i] = Some(m);
                worst = worst.max(res);
                largest = largest.max(m);
            }
        }
    }
    // Across the middle of edge (4, 5), and around vertex 4 at 1e-9.
    let (a, b) = (v[4], v[5]);
    let mid = (a + b) * 0.5;
    let normal = p2(-(b - a)[1], (b - a)[0]).normalize();
    let mut side = |s: f64| {
        gradient(&(mid + normal * s))
            .map(|r| r.1)
            .ok_or("no gradient next to the edge")
    };
    let (inside, outside) = (side(1e-9)?, side(-1e-9)?);
    let mut around = Vec::new();
    for s in 0..8 {
        let t = 2.0 * PI * s as f64 / 8.0;
        if let Some((_, gk, _)) = gradient(&(a + p2(t.cos(), t.sin()) * 1e-9)) {
            around.push(gk);
        }
    }
    let spread = around
        .iter()
        .flat_map(|p| around.iter().map(move |q| (p[0] - q[0]).hypot(p[1] - q[1])))
        .fold(0.0f64, f64::max);
    record(
        cfg,
        &[
            format!(
                "gradient of lambda_{k} (notched square, c = 1, beta = 1) on a {px} x {px} grid: largest |grad| {largest:.3}; \
                 worst residual of sum grad = 0 and sum P grad^T = I: {worst:.1e} (relative to max(1, |grad|))"
            ),
            format!(
                "  across the middle of edge (4, 5) at +-1e-9: grad lambda_{k} = ({:.9}, {:.9}) inside, ({:.9}, {:.9}) outside: \
                 difference {:.1e} (continuous across the edge)",
                inside[0], inside[1], outside[0], outside[1],
                (inside[0] - outside[0]).hypot(inside[1] - outside[1])
            ),
            format!(
                "  around vertex {k} at 1e-9 in 8 directions: |grad| from {:.6} to {:.6}, largest difference between directions {spread:.1e}",
                around.iter().map(|p| p[0].hypot(p[1])).fold(f64::INFINITY, f64::min),
                around.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max),
            ),
        ],
    )?;

    // Left: the function with its level lines. Right: |grad| with arrows of the direction.
    let (bscale, bticks) = crate::scenes::basis_scale();
    let mut left = field_image(px, &values, &bscale, ts);
    draw_edges(&mut left, view, &v, &e, Some(k));
    let mscale = Scale::new(0.0, 4.0, 0.25);
    let mut right = field_image(px, &magnitude, &mscale, ts);
    let cells = 13;
    let cell = px as f64 / cells as f64;
    for cj in 0..cells {
        for ci in 0..cells {
            let (i, j) = (
                ((ci as f64 + 0.5) * cell) as usize,
                ((cj as f64 + 0.5) * cell) as usize,
            );
            let Some((_, gk, _)) = gradient(&view.at(i, j)) else {
                continue;
            };
            let m = gk[0].hypot(gk[1]);
            if m < 1e-3 {
                continue;
            }
            // Pixel y points down.
            let (dx, dy) = (gk[0] / m, -gk[1] / m);
            let half = 0.38 * cell;
            let (c0, c1) = (i as f64 + 0.5, j as f64 + 0.5);
            let (p, q) = (
                (c0 - dx * half, c1 - dy * half),
                (c0 + dx * half, c1 + dy * half),
            );
            let head = (0.3 * cell).max(3.0);
            right.arrow(p, q, 0.9 * ts + 1.0, head + 1.0, WHITE);
            right.arrow(p, q, 0.9 * ts, head, INK);
        }
    }
    draw_edges(&mut right, view, &v, &e, Some(k));
    let fig = row(&[
        with_bar(
            cfg,
            &titled(&left, &format!("λ_{k} (level lines every 0.05)"), ts),
            &bscale,
            &bticks,
            "λ",
        ),
        with_bar(
            cfg,
            &titled(&right, &format!("|∇λ_{k}| and its direction"), ts),
            &mscale,
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            "|∇λ|",
        ),
    ]);
    let cap = caption(
        fig.w,
        &[
            "the basis function of the reflex vertex (red), notched square, c = 1, β = 1;"
                .to_string(),
            "right: the magnitude of its gradient (level lines every 0.25, hatched above 4)"
                .to_string(),
            format!("and arrows along ∇λ_{k} (all of one length: the direction only)"),
        ],
        ts * 0.85,
    );
    save(
        cfg,
        "gradient_basis.png",
        &stack(&[fig, cap]),
        "the gradient of one basis function: magnitude (colour) and direction (arrows)",
    )
}
