//! Charts of the rasterizer's measured error against the path tracer, from the CSV tables the
//! agreement tests write:
//!
//! ```sh
//! SPECULA_RASTER_REPORT=docs CI=true cargo test --release -p specula-gpu --test raster_agreement -- --nocapture
//! target/release/examples/raster_charts docs   # built by the workspace build
//! ```
//!
//! writes `docs/raster-ibl.svg` (x: α, y: relative error of the sphere's mean radiance, one
//! curve per model and distribution) and `docs/raster-area.svg` (the same for the area light on
//! a plane and on a sphere). It lives in `specula-charts` for the charts' font ([`register_font`]:
//! the workspace builds plotters with `ab_glyph`, which measures text only with a registered font).

use plotters::prelude::*;
use specula_charts::figure::register_font;
use std::collections::BTreeMap;
use std::path::Path;

type Curves = BTreeMap<String, Vec<(f64, f64)>>;

fn read(path: &Path, key: &[usize], x: usize, y: usize) -> Result<Curves, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut curves = Curves::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| -> Result<f64, String> {
            f.get(i)
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("{}:{}: bad field {i}", path.display(), n + 1))
        };
        let name = key
            .iter()
            .filter_map(|&k| f.get(k))
            .copied()
            .collect::<Vec<_>>()
            .join(" ");
        curves.entry(name).or_default().push((num(x)?, num(y)?));
    }
    Ok(curves)
}

fn chart(curves: &Curves, out: &Path, title: &str) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Debug| format!("{}: {e:?}", out.display());
    let root = SVGBackend::new(out, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let ymax = curves
        .values()
        .flatten()
        .map(|p| p.1.abs())
        .fold(0.02f64, f64::max)
        * 1.1;
    let mut c = ChartBuilder::on(&root)
        .caption(title, (specula_charts::figure::FONT, 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .right_y_label_area_size(0)
        .build_cartesian_2d(0.0f64..1.05, -ymax..ymax)
        .map_err(|e| err(&e))?;
    c.configure_mesh()
        .x_desc("α")
        .y_desc("relative error (raster − path tracer) / path tracer")
        .draw()
        .map_err(|e| err(&e))?;
    for (i, (name, pts)) in curves.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let mut pts = pts.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        c.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
        c.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(|e| err(&e))?;
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((specula_charts::figure::FONT, 11))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

fn main() -> Result<(), String> {
    register_font();
    let dir = std::env::args().nth(1).unwrap_or_else(|| "docs".into());
    let dir = Path::new(&dir);
    let ibl = read(&dir.join("raster-ibl.csv"), &[0], 1, 2)?;
    chart(
        &ibl,
        &dir.join("raster-ibl.svg"),
        "Split-sum IBL: raster vs path tracer (sphere mean)",
    )?;
    let area = read(&dir.join("raster-area.csv"), &[0, 1], 2, 3)?;
    chart(
        &area,
        &dir.join("raster-area.svg"),
        "Area light (Lambert exact; LTC otherwise): raster vs path tracer",
    )?;
    println!(
        "wrote {}/raster-ibl.svg and {}/raster-area.svg",
        dir.display(),
        dir.display()
    );
    Ok(())
}
