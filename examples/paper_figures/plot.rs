//! Colour maps, scalar fields with level lines, colour bars, titled panels and plot axes: the
//! conventions every figure shares.
//!
//! The conventions (the captions in the book repeat them):
//! - a scalar field uses a **diverging** map around zero: blues for negative values, yellow to
//!   dark red for positive ones, the zero level drawn as a thick black line, thin darker lines
//!   at every level step;
//! - values beyond the colour bar's range are drawn in the bar's end colour **hatched** with
//!   grey stripes (the bar shows the two hatched ends);
//! - **white** means only one thing: no value (the construction is undefined there, or nothing
//!   is drawn: the background).

use crate::font::{self, Align};
use crate::raster::{mix, Image, Rgb, BLACK, WHITE};

/// Mid-grey stripes over clipped values.
pub const HATCH: Rgb = Rgb(170, 170, 170);
/// Dark grey for axes and text.
pub const INK: Rgb = Rgb(40, 40, 40);
/// Light grey for grid lines.
pub const GRID: Rgb = Rgb(225, 225, 225);

/// A categorical palette (Tableau 10), for series, pairs and facets.
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

fn rgb(c: colorous::Color) -> Rgb {
    Rgb(c.r, c.g, c.b)
}

/// The value range of a field and how it is drawn.
#[derive(Clone, Copy, Debug)]
pub struct Scale {
    /// Lowest value with a colour of its own (`<= 0`).
    pub lo: f64,
    /// Highest value with a colour of its own (`> 0`).
    pub hi: f64,
    /// Spacing of the level lines.
    pub step: f64,
}

impl Scale {
    pub fn new(lo: f64, hi: f64, step: f64) -> Self {
        Self { lo, hi, step }
    }
    /// The colour of a value inside `[lo, hi]`: blues below zero, yellow to red above.
    pub fn colour(&self, v: f64) -> Rgb {
        if v >= 0.0 {
            let t = (v / self.hi).clamp(0.0, 1.0);
            rgb(colorous::YELLOW_ORANGE_RED.eval_continuous(0.08 + 0.92 * t))
        } else {
            let t = (v / self.lo).clamp(0.0, 1.0);
            rgb(colorous::BLUES.eval_continuous(0.22 + 0.78 * t))
        }
    }
}

/// True on the grey stripes of the hatch pattern at pixel (i, j).
pub fn hatched(i: usize, j: usize, size: f64) -> bool {
    let period = (4.0 * size).round().max(4.0) as usize;
    (i + j) % period < (period / 3).max(1)
}

/// A scalar field on a grid of `n x n` pixels, `vals[j * n + i]` (None or non-finite: no value,
/// white), drawn with `scale`: colours, hatching beyond the range, level lines.
pub fn field_image(n: usize, vals: &[Option<f64>], scale: &Scale, size: f64) -> Image {
    let mut img = Image::new(n, n, WHITE);
    let ok = |k: usize| vals[k].filter(|v| v.is_finite());
    let level = |v: f64| (v / scale.step).floor() as i64;
    for j in 0..n {
        for i in 0..n {
            let Some(v) = ok(j * n + i) else { continue };
            if v > scale.hi || v < scale.lo {
                let end = scale.colour(if v > scale.hi { scale.hi } else { scale.lo });
                img.px[j * n + i] = if hatched(i, j, size) { HATCH } else { end };
                continue;
            }
            let mut c = scale.colour(v);
            // Level lines one pixel wide (right and lower neighbours), the zero line two
            // pixels wide (all four).
            let near = |a: usize, b: usize| {
                (a < n && b < n)
                    .then(|| ok(b * n + a))
                    .flatten()
                    .filter(|w| *w <= scale.hi && *w >= scale.lo)
            };
            let mut zero = false;
            for (k, (a, b)) in [
                (i + 1, j),
                (i, j + 1),
                (i.wrapping_sub(1), j),
                (i, j.wrapping_sub(1)),
            ]
            .into_iter()
            .enumerate()
            {
                let Some(w) = near(a, b) else { continue };
                if (w < 0.0) != (v < 0.0) {
                    zero = true;
                } else if k < 2 && level(w) != level(v) {
                    c = mix(c, BLACK, 0.55);
                }
            }
            if zero {
                c = BLACK;
            }
            img.px[j * n + i] = c;
        }
    }
    img
}

/// A vertical colour bar for `scale`, `height` pixels tall (the coloured part), with tick
/// labels at `ticks`, a title above and the hatched ends that stand for clipped values.
pub fn colour_bar(scale: &Scale, height: usize, ticks: &[f64], title: &str, size: f64) -> Image {
    let bar_w = (7.0 * size).round() as i64;
    let end_h = (6.0 * size).round() as i64;
    let label_w = ticks
        .iter()
        .map(|t| font::width(&tick_label(*t), size))
        .fold(0.0, f64::max);
    let title_h = (font::LINE * size * 1.3).round() as i64;
    let margin = (3.0 * size).round() as i64;
    let w = (margin + bar_w + margin + label_w.ceil() as i64 + margin)
        .max(font::width(title, size).ceil() as i64 + 2 * margin) as usize;
    let h = height + (title_h + 2 * end_h + 4 * margin) as usize;
    let mut img = Image::new(w, h, WHITE);
    font::label(
        &mut img,
        margin as f64,
        (title_h / 2 + margin) as f64,
        title,
        size,
        Align::Left,
        INK,
    );
    let top = title_h + margin + end_h + margin / 2;
    let x0 = margin;
    let x1 = margin + bar_w;
    let y_of = |v: f64| top as f64 + (scale.hi - v) / (scale.hi - scale.lo) * (height as f64 - 1.0);
    for y in 0..height as i64 {
        let v = scale.hi - (y as f64 + 0.5) / height as f64 * (scale.hi - scale.lo);
        img.fill_rect(x0, top + y, x1, top + y + 1, scale.colour(v));
    }
    // The hatched ends: above the top and below the bottom.
    for (y0, v) in [
        (top - end_h - margin / 2, scale.hi),
        (top + height as i64 + margin / 2, scale.lo),
    ] {
        for y in y0..y0 + end_h {
            for x in x0..x1 {
                let c = if hatched(x as usize, y as usize, size) {
                    HATCH
                } else {
                    scale.colour(v)
                };
                img.set(x, y, c);
            }
        }
        img.rect(x0, y0, x1, y0 + end_h, INK);
    }
    img.rect(x0, top, x1, top + height as i64, INK);
    let zero = y_of(0.0);
    img.line((x0 as f64, zero), (x1 as f64, zero), size.max(1.0), BLACK);
    for &t in ticks {
        let y = y_of(t);
        img.line(
            (x1 as f64, y),
            (x1 as f64 + 2.0 * size, y),
            size.max(1.0) * 0.6,
            INK,
        );
        font::label(
            &mut img,
            x1 as f64 + 3.0 * size,
            y,
            &tick_label(t),
            size,
            Align::Left,
            INK,
        );
    }
    img
}

/// A short label for a tick value: "0", "0.5", "-1", "1e-3".
pub fn tick_label(t: f64) -> String {
    if t == 0.0 {
        return "0".into();
    }
    let a = t.abs();
    if !(1e-3..1e4).contains(&a) {
        let e = a.log10().floor() as i32;
        let m = t / 10f64.powi(e);
        if (m.abs() - 1.0).abs() < 1e-9 {
            return format!("{}10^{{{e}}}", if t < 0.0 { "-" } else { "" });
        }
        return format!("{m:.1}·10^{{{e}}}");
    }
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// `img` with `title` centred above it.
pub fn titled(img: &Image, title: &str, size: f64) -> Image {
    let band = (font::LINE * size * 1.4).round() as usize;
    let mut out = Image::new(img.w, img.h + band, WHITE);
    out.blit(img, 0, band);
    font::label(
        &mut out,
        img.w as f64 / 2.0,
        band as f64 / 2.0,
        title,
        size,
        Align::Centre,
        INK,
    );
    out
}

/// `img` with a row title (lines of text, right-aligned) in a band on its left, as wide as the
/// widest line of `all` (the titles of every row, so that the rows line up).
pub fn row_title(img: &Image, lines: &[&str], all: &[&str], size: f64) -> Image {
    let w = all
        .iter()
        .chain(lines)
        .map(|l| font::width(l, size))
        .fold(0.0, f64::max)
        .ceil() as usize
        + (8.0 * size) as usize;
    let mut out = Image::new(img.w + w, img.h, WHITE);
    out.blit(img, w, 0);
    let lh = font::LINE * size * 1.2;
    let y0 = img.h as f64 / 2.0 - lh * (lines.len() as f64 - 1.0) / 2.0;
    for (k, l) in lines.iter().enumerate() {
        font::label(
            &mut out,
            w as f64 - 4.0 * size,
            y0 + lh * k as f64,
            l,
            size,
            Align::Right,
            INK,
        );
    }
    out
}

/// Panels side by side, with a white gutter, top-aligned.
pub fn row(panels: &[Image]) -> Image {
    let gap = 6;
    let w = panels.iter().map(|p| p.w).sum::<usize>() + gap * (panels.len() + 1);
    let h = panels.iter().map(|p| p.h).max().unwrap_or(0) + 2 * gap;
    let mut img = Image::new(w, h, WHITE);
    let mut x = gap;
    for p in panels {
        img.blit(p, x, gap);
        x += p.w + gap;
    }
    img
}

/// Rows one above the other, left-aligned.
pub fn stack(rows: &[Image]) -> Image {
    let w = rows.iter().map(|r| r.w).max().unwrap_or(0);
    let h = rows.iter().map(|r| r.h).sum();
    let mut img = Image::new(w, h, WHITE);
    let mut y = 0;
    for r in rows {
        img.blit(r, 0, y);
        y += r.h;
    }
    img
}

/// A caption band of lines of text under (or over) a figure, left-aligned.
pub fn caption(width: usize, lines: &[String], size: f64) -> Image {
    let lh = (font::LINE * size * 1.25).ceil() as usize;
    let mut img = Image::new(width, lh * lines.len() + lh / 2, WHITE);
    for (k, l) in lines.iter().enumerate() {
        font::label(
            &mut img,
            6.0 + 2.0 * size,
            (lh * k + lh / 2) as f64 + lh as f64 / 4.0,
            l,
            size,
            Align::Left,
            INK,
        );
    }
    img
}

/// One axis: linear or logarithmic (base 10) over `[lo, hi]` (the logarithm's for log axes).
#[derive(Clone, Copy)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// Tick spacing of a linear axis (0: chosen automatically).
    pub step: f64,
}

impl Axis {
    fn t(&self, v: f64) -> f64 {
        let u = if self.log { v.log10() } else { v };
        (u - self.lo) / (self.hi - self.lo)
    }
}

/// A plot: a frame of pixels with two axes, ticks, labels and series.
pub struct Plot {
    pub img: Image,
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    pub x: Axis,
    pub y: Axis,
    size: f64,
}

impl Plot {
    /// A plot of `w x h` pixels, with room for tick labels, axis labels and a title.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        w: usize,
        h: usize,
        x: Axis,
        y: Axis,
        xlabel: &str,
        ylabel: &str,
        title: &str,
        size: f64,
    ) -> Self {
        let mut img = Image::new(w, h, WHITE);
        let (x0, y0) = (34.0 * size, 16.0 * size);
        let (x1, y1) = (w as f64 - 12.0 * size, h as f64 - 24.0 * size);
        let mut p = Self {
            img: Image::new(1, 1, WHITE),
            x0,
            y0,
            x1,
            y1,
            x,
            y,
            size,
        };
        // Grid lines and ticks.
        let ticks = |a: &Axis| -> Vec<f64> {
            if a.log {
                (a.lo.ceil() as i64..=a.hi.floor() as i64)
                    .map(|e| 10f64.powi(e as i32))
                    .collect()
            } else {
                let span = a.hi - a.lo;
                let raw = span / 5.0;
                let mag = 10f64.powf(raw.log10().floor());
                let step = if a.step > 0.0 {
                    a.step
                } else {
                    [1.0, 2.0, 2.5, 5.0, 10.0]
                        .iter()
                        .map(|m| m * mag)
                        .find(|s| *s >= raw)
                        .unwrap_or(raw)
                };
                let first = (a.lo / step).ceil() as i64;
                let last = (a.hi / step).floor() as i64;
                (first..=last).map(|k| k as f64 * step).collect()
            }
        };
        let xt = ticks(&x);
        let every = if x.log && xt.len() > 5 { 2 } else { 1 };
        for t in xt {
            let px = p.px(t);
            img.line((px, y0), (px, y1), 1.0, GRID);
            img.line((px, y1), (px, y1 + 2.0 * size), size.max(1.0) * 0.6, INK);
            if x.log && (t.log10().round() as i64).rem_euclid(every) != 0 {
                continue;
            }
            let lab = if x.log {
                format!("10^{{{}}}", t.log10().round() as i64)
            } else {
                tick_label(t)
            };
            font::label(
                &mut img,
                px,
                y1 + 7.0 * size,
                &lab,
                size,
                Align::Centre,
                INK,
            );
        }
        let yt = ticks(&y);
        let every = if y.log && yt.len() > 6 { 2 } else { 1 };
        for t in yt {
            let py = p.py(t);
            img.line((x0, py), (x1, py), 1.0, GRID);
            img.line((x0 - 2.0 * size, py), (x0, py), size.max(1.0) * 0.6, INK);
            if y.log && (t.log10().round() as i64).rem_euclid(every) != 0 {
                continue;
            }
            let lab = if y.log {
                format!("10^{{{}}}", t.log10().round() as i64)
            } else {
                tick_label(t)
            };
            font::label(&mut img, x0 - 3.0 * size, py, &lab, size, Align::Right, INK);
        }
        img.rect(x0 as i64, y0 as i64, x1 as i64 + 1, y1 as i64 + 1, INK);
        font::label(
            &mut img,
            (x0 + x1) / 2.0,
            y1 + 17.0 * size,
            xlabel,
            size,
            Align::Centre,
            INK,
        );
        font::label(
            &mut img,
            x0 + 3.0 * size,
            y0 - 8.0 * size,
            ylabel,
            size,
            Align::Left,
            INK,
        );
        font::label(
            &mut img,
            if ylabel.is_empty() {
                (x0 + x1) / 2.0
            } else {
                x1
            },
            y0 - 8.0 * size,
            title,
            size,
            if ylabel.is_empty() {
                Align::Centre
            } else {
                Align::Right
            },
            INK,
        );
        p.img = img;
        p
    }
    pub fn px(&self, v: f64) -> f64 {
        self.x0 + self.x.t(v) * (self.x1 - self.x0)
    }
    pub fn py(&self, v: f64) -> f64 {
        self.y1 - self.y.t(v) * (self.y1 - self.y0)
    }
    fn inside(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 - 0.5 && p.0 <= self.x1 + 0.5 && p.1 >= self.y0 - 0.5 && p.1 <= self.y1 + 0.5
    }
    /// A polyline through the data points (clipped to the frame), solid or dashed.
    pub fn series(&mut self, pts: &[(f64, f64)], colour: Rgb, dashed: bool) {
        let w = self.size.max(1.0) * 1.2;
        let dash = 5.0 * self.size.max(1.0);
        // The dash pattern runs along the whole polyline (its arc length), so that dense data
        // points still give dashes.
        let mut run = 0.0;
        for s in pts.windows(2) {
            let (a, b) = (
                (self.px(s[0].0), self.py(s[0].1)),
                (self.px(s[1].0), self.py(s[1].1)),
            );
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let on = (run / dash) as i64 % 2 == 0;
            run += len;
            if !(self.inside(a) && self.inside(b)) || (dashed && !on) {
                continue;
            }
            if dashed && len > dash {
                self.img.dashed(a, b, w, dash, colour);
            } else {
                self.img.line(a, b, w, colour);
            }
        }
    }
    /// Markers at the data points: `shape` 0 disc, 1 square, 2 diamond.
    pub fn markers(&mut self, pts: &[(f64, f64)], colour: Rgb, shape: usize) {
        let r = 2.2 * self.size.max(1.0);
        for &(x, y) in pts {
            let p = (self.px(x), self.py(y));
            if !self.inside(p) {
                continue;
            }
            match shape % 3 {
                0 => self.img.disc(p, r, colour),
                1 => self.img.fill_rect(
                    (p.0 - r) as i64,
                    (p.1 - r) as i64,
                    (p.0 + r) as i64 + 1,
                    (p.1 + r) as i64 + 1,
                    colour,
                ),
                _ => {
                    let d = r * 1.35;
                    self.img.fill_polygon(
                        &[
                            (p.0, p.1 - d),
                            (p.0 + d, p.1),
                            (p.0, p.1 + d),
                            (p.0 - d, p.1),
                        ],
                        colour,
                        1.0,
                    );
                }
            }
        }
    }
    /// A legend in the frame's corner (`top`: upper left, else lower right): a sample of each
    /// series' colour and marker and its text.
    pub fn legend(&mut self, entries: &[(String, Rgb, usize, bool)], top: bool) {
        let s = self.size * 0.8;
        let lh = font::LINE * s * 1.25;
        let w = entries
            .iter()
            .map(|e| font::width(&e.0, s))
            .fold(0.0, f64::max)
            + 22.0 * s;
        let h = lh * entries.len() as f64 + 4.0 * s;
        let (bx, by) = if top {
            (self.x0 + 5.0 * s, self.y0 + 5.0 * s)
        } else {
            (self.x1 - w - 5.0 * s, self.y1 - h - 5.0 * s)
        };
        self.img.fill_rect(
            bx as i64,
            by as i64,
            (bx + w) as i64,
            (by + h) as i64,
            WHITE,
        );
        self.img
            .rect(bx as i64, by as i64, (bx + w) as i64, (by + h) as i64, GRID);
        for (k, (text, c, shape, dashed)) in entries.iter().enumerate() {
            let y = by + 2.0 * s + lh * (k as f64 + 0.5);
            let (a, b) = ((bx + 3.0 * s, y), (bx + 15.0 * s, y));
            if *dashed {
                self.img.dashed(a, b, s.max(1.0) * 1.2, 3.0 * s, *c);
            } else {
                self.img.line(a, b, s.max(1.0) * 1.2, *c);
                let r = 2.2 * s.max(1.0);
                let m = (bx + 9.0 * s, y);
                match shape % 3 {
                    0 => self.img.disc(m, r, *c),
                    1 => self.img.fill_rect(
                        (m.0 - r) as i64,
                        (m.1 - r) as i64,
                        (m.0 + r) as i64 + 1,
                        (m.1 + r) as i64 + 1,
                        *c,
                    ),
                    _ => {
                        let d = r * 1.35;
                        self.img.fill_polygon(
                            &[
                                (m.0, m.1 - d),
                                (m.0 + d, m.1),
                                (m.0, m.1 + d),
                                (m.0 - d, m.1),
                            ],
                            *c,
                            1.0,
                        );
                    }
                }
            }
            font::label(&mut self.img, bx + 19.0 * s, y, text, s, Align::Left, INK);
        }
    }
}
