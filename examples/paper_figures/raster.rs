//! A tiny software rasterizer: RGB images, lines, arrows, filled polygons and textured
//! triangles, a z-buffered shaded mesh renderer, and PNG output (through the `png` crate). Text
//! is in `font.rs`, colour maps, colour bars and plot axes in `plot.rs`.

use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub u8, pub u8, pub u8);

pub const WHITE: Rgb = Rgb(255, 255, 255);
pub const BLACK: Rgb = Rgb(0, 0, 0);

#[derive(Clone)]
pub struct Image {
    pub w: usize,
    pub h: usize,
    pub px: Vec<Rgb>,
}

impl Image {
    pub fn new(w: usize, h: usize, fill: Rgb) -> Self {
        Self {
            w,
            h,
            px: vec![fill; w * h],
        }
    }
    pub fn get(&self, x: usize, y: usize) -> Rgb {
        self.px[y * self.w + x]
    }
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }
    /// Mixes `c` into the pixel with weight `alpha` (0: unchanged, 1: `c`).
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, alpha: f64) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let k = y as usize * self.w + x as usize;
            self.px[k] = mix(self.px[k], c, alpha);
        }
    }
    /// Fills the rectangle of pixels `[x0, x1) x [y0, y1)`.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.set(x, y, c);
            }
        }
    }
    /// The outline of the rectangle `[x0, x1) x [y0, y1)`, one pixel wide.
    pub fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for x in x0..x1 {
            self.set(x, y0, c);
            self.set(x, y1 - 1, c);
        }
        for y in y0..y1 {
            self.set(x0, y, c);
            self.set(x1 - 1, y, c);
        }
    }
    /// A dashed thick line: dashes of `dash` pixels separated by gaps of the same length.
    pub fn dashed(&mut self, a: (f64, f64), b: (f64, f64), width: f64, dash: f64, c: Rgb) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let n = (len / dash).ceil().max(1.0) as usize;
        for k in (0..n).step_by(2) {
            let (t0, t1) = (k as f64 / n as f64, ((k + 1) as f64 / n as f64).min(1.0));
            let p = |t: f64| (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            self.line(p(t0), p(t1), width, c);
        }
    }
    /// A line from `a` to `b` with a filled arrow head of length `head` at `b`.
    pub fn arrow(&mut self, a: (f64, f64), b: (f64, f64), width: f64, head: f64, c: Rgb) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (ux, uy) = (dx / len, dy / len);
        let base = (b.0 - ux * head, b.1 - uy * head);
        self.line(a, base, width, c);
        let side = (-uy * head * 0.45, ux * head * 0.45);
        let tri = [
            b,
            (base.0 + side.0, base.1 + side.1),
            (base.0 - side.0, base.1 - side.1),
        ];
        let (w, h) = (self.w, self.h);
        fill_triangle(w, h, tri, |x, y, _| self.px[y * w + x] = c);
    }
    /// Fills a polygon (pixel coordinates, any simple or self-intersecting outline, even-odd
    /// rule), mixing `c` in with weight `alpha`.
    pub fn fill_polygon(&mut self, poly: &[(f64, f64)], c: Rgb, alpha: f64) {
        if poly.len() < 3 {
            return;
        }
        let ymin = poly
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as usize;
        let ymax = poly
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(self.h as f64) as usize;
        for y in ymin..ymax {
            let yc = y as f64 + 0.5;
            let mut xs: Vec<f64> = Vec::new();
            for i in 0..poly.len() {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                if (a.1 <= yc) != (b.1 <= yc) {
                    xs.push(a.0 + (yc - a.1) / (b.1 - a.1) * (b.0 - a.0));
                }
            }
            xs.sort_by(|p, q| p.total_cmp(q));
            for span in xs.chunks_exact(2) {
                let x0 = (span[0] - 0.5).ceil().max(0.0) as i64;
                let x1 = (span[1] - 0.5).floor() as i64;
                for x in x0..=x1 {
                    self.blend(x, y as i64, c, alpha);
                }
            }
        }
    }
    /// A circular arc around `centre` of radius `r`, from angle `t0` to `t1` (radians, measured
    /// counter-clockwise on the screen, i.e. with y up).
    pub fn arc(&mut self, centre: (f64, f64), r: f64, t0: f64, t1: f64, width: f64, c: Rgb) {
        let n = ((t1 - t0).abs() * r / 2.0).ceil().max(2.0) as usize;
        let p = |t: f64| (centre.0 + r * t.cos(), centre.1 - r * t.sin());
        for k in 0..n {
            let (a, b) = (
                t0 + (t1 - t0) * k as f64 / n as f64,
                t0 + (t1 - t0) * (k + 1) as f64 / n as f64,
            );
            self.line(p(a), p(b), width, c);
        }
    }
    /// A thick line between pixel positions.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, c: Rgb) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let steps = (len * 2.0).ceil().max(1.0) as usize;
        let r = (width / 2.0).max(0.5);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            self.disc((x, y), r, c);
        }
    }
    pub fn disc(&mut self, p: (f64, f64), r: f64, c: Rgb) {
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if (dx * dx + dy * dy) as f64 <= r * r + 0.25 {
                    self.set(p.0.round() as i64 + dx, p.1.round() as i64 + dy, c);
                }
            }
        }
    }
    /// Pastes `other` at pixel offset (x, y).
    pub fn blit(&mut self, other: &Image, x: usize, y: usize) {
        for j in 0..other.h {
            for i in 0..other.w {
                self.set((x + i) as i64, (y + j) as i64, other.get(i, j));
            }
        }
    }
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let file = std::fs::File::create(path)?;
        let mut enc =
            png::Encoder::new(std::io::BufWriter::new(file), self.w as u32, self.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        let data: Vec<u8> = self.px.iter().flat_map(|c| [c.0, c.1, c.2]).collect();
        writer
            .write_image_data(&data)
            .map_err(std::io::Error::other)?;
        Ok(())
    }
}

/// `a` mixed with `b` in the proportion `1 - t : t`.
pub fn mix(a: Rgb, b: Rgb, t: f64) -> Rgb {
    let t = t.clamp(0.0, 1.0);
    let m = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
    Rgb(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// Barycentric coordinates of p in the pixel triangle (a, b, c), or None if degenerate.
fn tri_bary(a: (f64, f64), b: (f64, f64), c: (f64, f64), p: (f64, f64)) -> Option<[f64; 3]> {
    let det = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    if det.abs() < 1e-12 {
        return None;
    }
    let l1 = ((b.0 - p.0) * (c.1 - p.1) - (b.1 - p.1) * (c.0 - p.0)) / det;
    let l2 = ((c.0 - p.0) * (a.1 - p.1) - (c.1 - p.1) * (a.0 - p.0)) / det;
    Some([l1, l2, 1.0 - l1 - l2])
}

/// Calls `f(x, y, bary)` for every pixel centre inside the triangle.
pub fn fill_triangle(
    w: usize,
    h: usize,
    t: [(f64, f64); 3],
    mut f: impl FnMut(usize, usize, [f64; 3]),
) {
    let xmin = t
        .iter()
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let xmax = t
        .iter()
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .min(w as f64 - 1.0);
    let ymin = t
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let ymax = t
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .min(h as f64 - 1.0);
    if xmax < 0.0 || ymax < 0.0 {
        return;
    }
    for y in ymin..=ymax as usize {
        for x in xmin..=xmax as usize {
            let p = (x as f64 + 0.5, y as f64 + 0.5);
            if let Some(b) = tri_bary(t[0], t[1], t[2], p) {
                if b.iter().all(|v| *v >= -1e-9) {
                    f(x, y, b);
                }
            }
        }
    }
}

/// A z-buffered, Lambert-shaded rendering of a triangle mesh (positions already projected to
/// pixel x, y and depth z, smaller z nearer) with per-triangle normals in view space. (The
/// scenes use `render_layer`; this one-colour form is kept for any new scene.)
#[allow(dead_code)]
pub fn render_mesh(
    img: &mut Image,
    projected: &[[f64; 3]],
    normals: &[[f64; 3]],
    triangles: &[[usize; 3]],
    colour: Rgb,
) {
    let colours = vec![colour; triangles.len()];
    let layer = render_layer(img.w, img.h, projected, normals, triangles, &colours);
    for (p, c) in img.px.iter_mut().zip(&layer.colour) {
        if let Some(c) = c {
            *p = *c;
        }
    }
}

/// A rendered mesh before compositing: a colour (or nothing) and a depth per pixel.
pub struct Layer {
    pub colour: Vec<Option<Rgb>>,
    pub depth: Vec<f64>,
}

/// [`render_mesh`] into a separate layer, one colour per triangle.
pub fn render_layer(
    w: usize,
    h: usize,
    projected: &[[f64; 3]],
    normals: &[[f64; 3]],
    triangles: &[[usize; 3]],
    colours: &[Rgb],
) -> Layer {
    let mut layer = Layer {
        colour: vec![None; w * h],
        depth: vec![f64::INFINITY; w * h],
    };
    let light = {
        let l: [f64; 3] = [-0.4, -0.6, -0.7];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    for ((t, nrm), colour) in triangles.iter().zip(normals).zip(colours) {
        let p: Vec<(f64, f64)> = t
            .iter()
            .map(|&i| (projected[i][0], projected[i][1]))
            .collect();
        let z: Vec<f64> = t.iter().map(|&i| projected[i][2]).collect();
        let lambert = (nrm[0] * light[0] + nrm[1] * light[1] + nrm[2] * light[2]).abs();
        let shade = 0.4 + 0.6 * lambert;
        let c = Rgb(
            (colour.0 as f64 * shade) as u8,
            (colour.1 as f64 * shade) as u8,
            (colour.2 as f64 * shade) as u8,
        );
        fill_triangle(w, h, [p[0], p[1], p[2]], |x, y, b| {
            let depth = b[0] * z[0] + b[1] * z[1] + b[2] * z[2];
            if depth < layer.depth[y * w + x] {
                layer.depth[y * w + x] = depth;
                layer.colour[y * w + x] = Some(c);
            }
        });
    }
    layer
}
