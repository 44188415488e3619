//! The CPU–GPU stability chart of `specula conformance --report`: per model, the worst
//! CPU–GPU value error (the tolerance metric of `specula_gpu::conformance`) over that suite's
//! sweep grid (α × |cos θo|), on a log colour scale with the tolerance marked; the non-finite
//! GPU outputs as one line when there are none (else as heatmaps too).
//!
//! The fine-grid version of this panel is the CPU–GPU heatmap of [`crate::failure`]
//! (`specula chart`).

use crate::error::ChartError;
use crate::figure::{DrawResult, Figure, Heatmap, Scale, draw_heatmap, frame, save, text_panel};
use plotters::coord::Shift;
use plotters::prelude::*;
use specula_gpu::conformance::{Report, SWEEP_ALPHAS, SWEEP_COS, TOLERANCE};
use std::path::{Path, PathBuf};

/// Errors below this are drawn with the bottom colour.
const ERROR_FLOOR: f64 = 1e-8;

struct StabilityFigure<'a> {
    report: &'a Report,
    foot: String,
}

impl StabilityFigure<'_> {
    fn heatmap(&self, m: usize, nonfinite: bool) -> Heatmap {
        let stats = &self.report.models[m];
        let values = stats
            .cells
            .iter()
            .map(|row| {
                row.iter()
                    .map(|c| {
                        if nonfinite {
                            f64::from(c.nonfinite)
                        } else {
                            c.worst
                        }
                    })
                    .collect()
            })
            .collect();
        let worst = stats
            .cells
            .iter()
            .flatten()
            .map(|c| c.worst)
            .fold(0.0, f64::max);
        let edges = |n: usize| (0..=n).map(|i| i as f64 - 0.5).collect();
        Heatmap {
            title: if nonfinite {
                format!("{}: non-finite GPU outputs", stats.name)
            } else {
                format!("{}: worst {worst:.1e}", stats.name)
            },
            x_desc: "|cos θo|".into(),
            y_desc: "α".into(),
            x_edges: edges(SWEEP_COS.len()),
            y_edges: edges(SWEEP_ALPHAS.len()),
            values,
            ticks: Some((
                SWEEP_COS.iter().map(|c| format!("{c:e}")).collect(),
                SWEEP_ALPHAS.iter().map(|a| format!("{a:e}")).collect(),
            )),
        }
    }

    fn nonfinite_models(&self) -> Vec<usize> {
        (0..self.report.models.len())
            .filter(|&m| {
                self.report.models[m]
                    .cells
                    .iter()
                    .flatten()
                    .any(|c| c.nonfinite > 0)
            })
            .collect()
    }
}

const COLS: usize = 4;

impl Figure for StabilityFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let panels = self.report.models.len() + self.nonfinite_models().len();
        let rows = panels.div_ceil(COLS).max(1) as u32;
        (1400, 52 + 22 + 30 + 250 * rows)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = frame(
            root,
            &format!("CPU–GPU conformance sweep on {}", self.report.adapter),
            &format!(
                "Worst relative value error per cell of the conformance sweep (f, pdf, sampled f/pdf/weight; metric of specula_gpu::conformance); magenta: above the tolerance {TOLERANCE:e}"
            ),
            &self.foot,
        )?;
        let (line, grid) = body.split_vertically(30);
        let bad = self.nonfinite_models();
        let records: u64 = self
            .report
            .models
            .iter()
            .flat_map(|m| m.cells.iter().flatten())
            .map(|c| u64::from(c.records))
            .sum();
        if bad.is_empty() {
            text_panel(
                &line,
                &format!(
                    "Non-finite GPU outputs: 0 in every model ({records} sweep records, plus {} random records per model).",
                    self.report.models.first().map_or(0, |m| m.cases)
                ),
            )?;
        } else {
            text_panel(
                &line,
                "Non-finite GPU outputs: see the count heatmaps after the error heatmaps.",
            )?;
        }
        let mut panels: Vec<(usize, bool)> =
            (0..self.report.models.len()).map(|m| (m, false)).collect();
        panels.extend(bad.iter().map(|&m| (m, true)));
        let rows = panels.len().div_ceil(COLS).max(1);
        let areas = grid.split_evenly((rows, COLS));
        let err_scale = Scale {
            lo: ERROR_FLOOR,
            hi: 1e-3,
            log: true,
            label: "rel. error".into(),
            over: Some(TOLERANCE),
            over_label: "> tol.".into(),
        };
        let count_scale = Scale {
            lo: 0.0,
            hi: 256.0,
            log: false,
            label: "count".into(),
            over: None,
            over_label: String::new(),
        };
        for (area, &(m, nonfinite)) in areas.iter().zip(&panels) {
            let scale = if nonfinite { &count_scale } else { &err_scale };
            draw_heatmap(area, &self.heatmap(m, nonfinite), scale)?;
        }
        Ok(())
    }
}

/// Writes the stability chart of `report` to `path` (SVG) and beside it as PNG; `foot` says
/// where and when it was measured.
pub fn write_stability(
    report: &Report,
    path: &Path,
    foot: &str,
) -> Result<Vec<PathBuf>, ChartError> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let stem = path.file_stem().map_or_else(
        || "stability".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    save(
        &StabilityFigure {
            report,
            foot: foot.to_string(),
        },
        dir,
        &stem,
    )
}
