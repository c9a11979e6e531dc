//! Reproduces the figures of Yan & Schaefer (SGP 2019) with this crate, from inputs made in
//! code (a procedural picture, procedural meshes). Writes PNG (and OBJ) files and prints one
//! line per figure.
//!
//! ```sh
//! cargo run --release --example paper_figures                 # into target/paper_figures
//! cargo run --release --example paper_figures -- --out DIR    # elsewhere
//! cargo run --release --example paper_figures -- --quick      # small and fast (CI)
//! ```
//! `GBC_FIGURES_QUICK=1` in the environment is the same as `--quick`.

mod analysis;
mod construction;
mod font;
mod pairing_rules;
mod plot;
mod raster;
mod scenes;

use std::path::PathBuf;

/// Sizes of everything drawn.
pub struct Config {
    pub out: PathBuf,
    /// Pixels per panel side.
    pub panel: usize,
    /// Cells per side of the grid that carries a deformed picture.
    pub grid: usize,
    /// Subdivision level of the 3D meshes.
    pub mesh: usize,
    /// Points per side of the grids that measure (the negative region of the hexagon).
    pub measure: usize,
}

impl Config {
    /// Pixels per font cell for labels (2 at full size, 1 for the quick run).
    pub fn text(&self) -> f64 {
        (self.panel as f64 / 160.0).max(1.0)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut out = PathBuf::from("target/paper_figures");
    let mut quick = std::env::var("GBC_FIGURES_QUICK").is_ok_and(|v| v != "0");
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a folder")?),
            other => {
                return Err(format!("unknown argument {other} (use --out DIR, --quick)").into())
            }
        }
    }
    std::fs::create_dir_all(&out)?;
    let cfg = if quick {
        Config {
            out,
            panel: 96,
            grid: 20,
            mesh: 1,
            measure: 120,
        }
    } else {
        Config {
            out,
            panel: 320,
            grid: 90,
            mesh: 3,
            measure: 3000,
        }
    };
    println!("writing figures into {}", cfg.out.display());
    analysis::start_measurements(&cfg)?;
    scenes::figure_2(&cfg)?;
    scenes::figure_5(&cfg)?;
    scenes::figure_7(&cfg)?;
    scenes::figures_9_10(&cfg)?;
    scenes::figure_12(&cfg)?;
    scenes::figure_13(&cfg)?;
    scenes::figure_14(&cfg)?;
    scenes::figure_8(&cfg)?;
    scenes::figure_11(&cfg)?;
    construction::triangle_areas(&cfg)?;
    construction::pair_simplex(&cfg)?;
    construction::closed_walk(&cfg)?;
    construction::two_components(&cfg)?;
    construction::ridge_order(&cfg)?;
    analysis::beta_series(&cfg)?;
    analysis::interpolation_rate(&cfg)?;
    analysis::dominant_pairs(&cfg)?;
    analysis::negative_hexagon(&cfg)?;
    analysis::far_field(&cfg)?;
    pairing_rules::figure(&cfg)?;
    Ok(())
}
