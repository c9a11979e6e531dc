//! A tiny software rasterizer: RGB images, lines, filled and textured triangles, a z-buffered
//! shaded mesh renderer, and PNG output (through the `png` crate).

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
/// pixel x, y and depth z, smaller z nearer) with per-triangle normals in view space.
pub fn render_mesh(
    img: &mut Image,
    projected: &[[f64; 3]],
    normals: &[[f64; 3]],
    triangles: &[[usize; 3]],
    colour: Rgb,
) {
    let mut zbuf = vec![f64::INFINITY; img.w * img.h];
    let light = {
        let l: [f64; 3] = [-0.4, -0.6, -0.7];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    for (t, nrm) in triangles.iter().zip(normals) {
        let p: Vec<(f64, f64)> = t
            .iter()
            .map(|&i| (projected[i][0], projected[i][1]))
            .collect();
        let z: Vec<f64> = t.iter().map(|&i| projected[i][2]).collect();
        let lambert = (nrm[0] * light[0] + nrm[1] * light[1] + nrm[2] * light[2]).abs();
        let shade = 0.25 + 0.75 * lambert;
        let c = Rgb(
            (colour.0 as f64 * shade) as u8,
            (colour.1 as f64 * shade) as u8,
            (colour.2 as f64 * shade) as u8,
        );
        let (w, h) = (img.w, img.h);
        fill_triangle(w, h, [p[0], p[1], p[2]], |x, y, b| {
            let depth = b[0] * z[0] + b[1] * z[1] + b[2] * z[2];
            if depth < zbuf[y * w + x] {
                zbuf[y * w + x] = depth;
                img.px[y * w + x] = c;
            }
        });
    }
}
