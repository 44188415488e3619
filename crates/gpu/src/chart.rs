//! The stability chart: for each model, two heatmaps over the sweep grid (α × θo) — the worst
//! CPU–GPU value error (log₁₀ of the tolerance metric of [`crate::conformance`]) and the count of
//! non-finite GPU outputs — written as SVG with plotters.
//!
//! Reproduce with `specula conformance --report docs/stability.svg`.

use crate::conformance::{Report, SWEEP_ALPHAS, SWEEP_COS, TOLERANCE};
use crate::error::GpuError;
use plotters::prelude::*;
use std::path::Path;

/// Colour of a log₁₀ error: blue (≤ 1e-8) through green to yellow at the tolerance, red above.
fn error_colour(e: f64) -> RGBColor {
    if !e.is_finite() || e > TOLERANCE {
        return RGBColor(200, 30, 30);
    }
    let l = e.max(1e-9).log10();
    let t = ((l + 8.0) / (TOLERANCE.log10() + 8.0)).clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t) as u8;
    RGBColor(lerp(40.0, 250.0), lerp(60.0, 220.0), lerp(160.0, 40.0))
}

fn nonfinite_colour(n: u32) -> RGBColor {
    if n == 0 {
        RGBColor(230, 240, 230)
    } else {
        RGBColor(200, 30, 30)
    }
}

fn draw_err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> GpuError + '_ {
    move |e| GpuError::Report {
        path: path.display().to_string(),
        message: format!("{e:?}"),
    }
}

/// Writes the stability heatmaps of `report` to `path` (SVG).
pub fn write_stability_svg(report: &Report, path: &Path) -> Result<(), GpuError> {
    let rows = report.models.len().max(1);
    let height = 40 + 230 * rows as u32;
    let root = SVGBackend::new(path, (900, height)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err(path))?;
    let title = format!(
        "CPU–GPU conformance sweep on {} — left: worst value error (log10; red > {TOLERANCE:e}), right: non-finite GPU outputs",
        report.adapter
    );
    let (top, body) = root.split_vertically(40);
    top.titled(&title, ("sans-serif", 14))
        .map_err(draw_err(path))?;
    let areas = body.split_evenly((rows, 2));
    let cos_labels: Vec<String> = SWEEP_COS.iter().map(|c| format!("{c:e}")).collect();
    let alpha_labels: Vec<String> = SWEEP_ALPHAS.iter().map(|a| format!("{a:e}")).collect();
    for (i, m) in report.models.iter().enumerate() {
        for side in 0..2 {
            let area = &areas[2 * i + side];
            let caption = if side == 0 {
                let worst = m
                    .cells
                    .iter()
                    .flatten()
                    .map(|c| c.worst)
                    .fold(0.0, f64::max);
                format!("{}: worst error {worst:.1e}", m.name)
            } else {
                let n: u32 = m.cells.iter().flatten().map(|c| c.nonfinite).sum();
                format!("{}: {n} non-finite", m.name)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 13))
                .margin(6)
                .x_label_area_size(28)
                .y_label_area_size(52)
                .build_cartesian_2d(0..SWEEP_COS.len() as i32, 0..SWEEP_ALPHAS.len() as i32)
                .map_err(draw_err(path))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(SWEEP_COS.len())
                .y_labels(SWEEP_ALPHAS.len())
                .x_desc("|cos θo|")
                .y_desc("α")
                .x_label_formatter(&|x| cos_labels.get(*x as usize).cloned().unwrap_or_default())
                .y_label_formatter(&|y| alpha_labels.get(*y as usize).cloned().unwrap_or_default())
                .label_style(("sans-serif", 9))
                .draw()
                .map_err(draw_err(path))?;
            let cells = m.cells.iter().enumerate().flat_map(|(a, row)| {
                row.iter().enumerate().map(move |(c, cell)| {
                    let colour = if side == 0 {
                        error_colour(cell.worst)
                    } else {
                        nonfinite_colour(cell.nonfinite)
                    };
                    Rectangle::new(
                        [(c as i32, a as i32), (c as i32 + 1, a as i32 + 1)],
                        colour.filled(),
                    )
                })
            });
            chart.draw_series(cells).map_err(draw_err(path))?;
        }
    }
    root.present().map_err(draw_err(path))?;
    Ok(())
}
