//! Chart 4, renderers: error against a converged reference versus wall time, on the bundled
//! scenes, for the GPU path tracer with BSDF sampling only and with MIS (BSDF sampling + next
//! event estimation, power heuristic).
//!
//! Error: relative RMSE of the luminance (`RenderImage::relative_rmse`) against a render of
//! the same scene with MIS at `reference_spp` and another seed; the reference's own noise
//! (∝ 1/√reference_spp) is a floor the curves flatten toward. Time: the sampling wall time
//! of `PathTracer::render` (pipeline compile and upload excluded). The second panel is the
//! equal-time error ratio BSDF-only / MIS, the BSDF-only curve interpolated in log–log at
//! MIS's times.
//!
//! Light-only sampling has no switch in the path tracer (its kernel has NEE on/off only), and
//! the rasterizer is not in this tree yet: the chart says so in a line.

use crate::error::ChartError;
use crate::figure::{
    Csv, DrawResult, FONT, Field, Figure, de, frame, legend, log_log, series_colour, text_panel,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{Budget, GpuScene, PathTracer, RenderSettings};
use specula_scene::Scene;
use std::path::Path;

/// What to render.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    /// Sample counts of each curve's points.
    pub spps: Vec<u32>,
    pub reference_spp: u32,
}

/// One measured point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub spp: u32,
    pub seconds: f64,
    pub rel_rmse: f64,
}

/// One method on one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub scene: String,
    pub method: &'static str,
    pub points: Vec<Point>,
    /// Mean Msamples/s over the points.
    pub msamples_per_s: f64,
}

/// The bundled scenes (name, path), baked at compile time.
pub const SCENES: [(&str, &str); 2] = [
    (
        "showcase",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/showcase.gltf"),
    ),
    (
        "furnace",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/furnace.gltf"),
    ),
];

/// The methods: (label, NEE on).
pub const METHODS: [(&str, bool); 2] = [("BSDF sampling only", false), ("MIS (BSDF + NEE)", true)];

fn gpu_err(what: &'static str) -> impl Fn(specula_gpu::GpuError) -> ChartError {
    move |source| ChartError::Gpu { what, source }
}

/// Renders every scene and method.
pub fn measure(
    ctx: &GpuContext,
    s: &Settings,
    mut log: impl FnMut(&str),
) -> Result<Vec<Curve>, ChartError> {
    let mut out = Vec::new();
    for (name, path) in SCENES {
        let scene = Scene::load(path).map_err(|e| ChartError::Scene {
            path: Path::new(path).display().to_string(),
            message: e.to_string(),
        })?;
        let gpu = GpuScene::new(ctx, &scene).map_err(gpu_err("uploading a scene"))?;
        let tracer =
            PathTracer::new(ctx, gpu.spec).map_err(gpu_err("compiling the path tracer"))?;
        let base = RenderSettings {
            width: s.width,
            height: s.height,
            ..RenderSettings::default()
        };
        let (reference, _) = tracer
            .render(
                ctx,
                &gpu,
                &RenderSettings {
                    budget: Budget::Samples(s.reference_spp),
                    seed: 0x5eed,
                    nee: true,
                    ..base
                },
                |_| {},
            )
            .map_err(gpu_err("rendering the reference"))?;
        log(&format!("  {name}: reference at {} spp", s.reference_spp));
        for (method, nee) in METHODS {
            let mut points = Vec::new();
            let mut rate = 0.0;
            for &spp in &s.spps {
                let (img, stats) = tracer
                    .render(
                        ctx,
                        &gpu,
                        &RenderSettings {
                            budget: Budget::Samples(spp),
                            seed: 1,
                            nee,
                            ..base
                        },
                        |_| {},
                    )
                    .map_err(gpu_err("rendering"))?;
                rate += stats.msamples_per_second(&img);
                points.push(Point {
                    spp,
                    seconds: stats.elapsed.as_secs_f64(),
                    rel_rmse: img.relative_rmse(&reference),
                });
            }
            out.push(Curve {
                scene: name.to_string(),
                method,
                msamples_per_s: rate / s.spps.len().max(1) as f64,
                points,
            });
        }
    }
    Ok(out)
}

/// The CSV of [`measure`]'s result.
pub fn csv(curves: &[Curve]) -> Csv {
    let mut t = Csv::new(&[
        "scene",
        "method",
        "spp",
        "seconds",
        "rel_rmse",
        "msamples_per_s",
    ]);
    for c in curves {
        for p in &c.points {
            t.row(&[
                Field::S(c.scene.clone()),
                Field::S(c.method.into()),
                Field::U(u64::from(p.spp)),
                Field::F(p.seconds),
                Field::F(p.rel_rmse),
                Field::F(c.msamples_per_s),
            ]);
        }
    }
    t
}

/// Log–log interpolation of `curve`'s error at time `t` (None outside its range).
fn error_at(curve: &Curve, t: f64) -> Option<f64> {
    curve.points.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        if !(a.seconds <= t && t <= b.seconds) || a.seconds <= 0.0 || b.seconds <= a.seconds {
            return None;
        }
        let x = (t.ln() - a.seconds.ln()) / (b.seconds.ln() - a.seconds.ln());
        Some((a.rel_rmse.ln() + x * (b.rel_rmse.ln() - a.rel_rmse.ln())).exp())
    })
}

/// Error against time per scene (left), equal-time ratio (right).
pub struct RendererFigure<'a> {
    /// `Err`: why there is nothing to plot (one line of text instead).
    pub curves: Result<&'a [Curve], String>,
    pub foot: String,
    pub subtitle: String,
}

impl Figure for RendererFigure<'_> {
    fn size(&self) -> (u32, u32) {
        match self.curves {
            Ok(_) => (1500, 52 + 22 + 30 + 480),
            Err(_) => (1500, 52 + 22 + 40),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = frame(
            root,
            "Renderers: error against a converged reference versus wall time",
            &self.subtitle,
            &self.foot,
        )?;
        let curves = match &self.curves {
            Ok(c) => *c,
            Err(why) => return text_panel(&body, &format!("Renderer chart not measured: {why}")),
        };
        let (line, grid) = body.split_vertically(30);
        text_panel(
            &line,
            "Not shown: light-only sampling (the path tracer's kernel has NEE on/off only) and the rasterizer (not in this tree yet).",
        )?;
        let areas = grid.split_evenly((1, 3));
        for (i, (scene, _)) in SCENES.iter().enumerate() {
            let cs: Vec<&Curve> = curves.iter().filter(|c| c.scene == *scene).collect();
            draw_curves(&areas[i], scene, &cs)?;
        }
        draw_ratio(&areas[2], curves)
    }
}

fn draw_curves<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &str,
    cs: &[&Curve],
) -> DrawResult {
    let pts = || {
        cs.iter()
            .flat_map(|c| &c.points)
            .filter(|p| p.seconds > 0.0 && p.rel_rmse > 0.0)
    };
    if pts().next().is_none() {
        return text_panel(area, &format!("{scene}: no measurement"));
    }
    let (x0, x1) = (
        pts().map(|p| p.seconds).fold(f64::INFINITY, f64::min) / 1.5,
        pts().map(|p| p.seconds).fold(0.0, f64::max) * 1.5,
    );
    let (y0, y1) = (
        pts().map(|p| p.rel_rmse).fold(f64::INFINITY, f64::min) / 1.5,
        pts().map(|p| p.rel_rmse).fold(0.0, f64::max) * 1.5,
    );
    let mut chart = log_log(
        area,
        &format!("{scene}: relative RMSE vs time"),
        x0..x1,
        y0..y1,
        (
            "wall time of the sampling (s)",
            "relative RMSE of luminance",
        ),
        (&|v| format!("{v:.2}"), &|v| format!("{v:.3}")),
    )?;
    for (i, c) in cs.iter().enumerate() {
        let col = series_colour(i);
        let line: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter(|p| p.seconds > 0.0 && p.rel_rmse > 0.0)
            .map(|p| (p.seconds, p.rel_rmse))
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))
            .map_err(de)?
            .label(format!("{} ({:.1} Msamples/s)", c.method, c.msamples_per_s))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)));
        chart
            .draw_series(line.iter().map(|&p| Circle::new(p, 3, col.filled())))
            .map_err(de)?;
        if let (Some(first), Some(last)) = (c.points.first(), c.points.last()) {
            for p in [first, last] {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((p.seconds, p.rel_rmse))
                            + Text::new(
                                format!("{} spp", p.spp),
                                (6, -12),
                                (FONT, 10).into_font().color(&col),
                            ),
                    ))
                    .map_err(de)?;
            }
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

fn draw_ratio<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, curves: &[Curve]) -> DrawResult {
    let mut series = Vec::new();
    for (scene, _) in SCENES {
        let find = |nee: bool| {
            curves
                .iter()
                .find(|c| c.scene == scene && c.method == METHODS[usize::from(nee)].0)
        };
        if let (Some(bsdf), Some(mis)) = (find(false), find(true)) {
            let pts: Vec<(f64, f64)> = mis
                .points
                .iter()
                .filter_map(|p| error_at(bsdf, p.seconds).map(|e| (p.seconds, e / p.rel_rmse)))
                .filter(|(t, r)| *t > 0.0 && r.is_finite() && *r > 0.0)
                .collect();
            series.push((scene, pts));
        }
    }
    let all = || series.iter().flat_map(|(_, p)| p.iter());
    if all().next().is_none() {
        return text_panel(
            area,
            "Equal-time ratio: the two methods' time ranges do not overlap",
        );
    }
    let (x0, x1) = (
        all().map(|p| p.0).fold(f64::INFINITY, f64::min) / 1.5,
        all().map(|p| p.0).fold(0.0, f64::max) * 1.5,
    );
    let y0 = all().map(|p| p.1).fold(1.0, f64::min) / 1.3;
    let y1 = all().map(|p| p.1).fold(1.0, f64::max) * 1.3;
    let mut chart = log_log(
        area,
        "Equal-time error ratio (BSDF-only / MIS)",
        x0..x1,
        y0..y1,
        ("wall time (s)", "error ratio (> 1: MIS better)"),
        (&|v| format!("{v:.2}"), &|v| format!("{v:.2}")),
    )?;
    chart
        .draw_series(LineSeries::new(vec![(x0, 1.0), (x1, 1.0)], BLACK.mix(0.4)))
        .map_err(de)?;
    for (i, (scene, pts)) in series.iter().enumerate() {
        let col = series_colour(i + 2);
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
            .map_err(de)?
            .label(*scene)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
            .map_err(de)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
