//! Chart 3, renderers: error against a converged reference versus wall time, on the bundled
//! scenes: the GPU path tracer with BSDF sampling only, with light sampling only (next event
//! estimation without MIS weights: emitters reached by BSDF sampling count 0), with MIS (BSDF
//! sampling + next event estimation, power heuristic), with MIS on the scene's materials
//! simplified at a tolerance
//! (`specula_scene::simplify`, its own kernel specialisation), and the rasterizer (direct +
//! split-sum IBL) as one point.
//!
//! Error: relative RMSE of the luminance (`RenderImage::relative_rmse`) against a render of
//! the full scene with MIS at `reference_spp` and another seed; the reference's own noise
//! (∝ 1/√reference_spp) is a floor the curves flatten toward, and the simplified and raster
//! renders flatten at their bias. Time: the sampling wall time of `PathTracer::render`
//! (pipeline compile and upload excluded); for the rasterizer the mean frame time over
//! `raster_frames` frames after a warm-up frame. The second panel is the equal-time error
//! ratio of each method to MIS, the method's curve interpolated in log–log at MIS's times.
//!
//! Memory: one device for everything, one scene, tracer and reference alive at a time, each
//! point's image dropped once its error is taken, and the device polled after each scene so
//! wgpu frees what was dropped (the previous attempt grew to 5.5 GB RSS; `specula chart` now
//! logs the RSS after each part).

use crate::error::ChartError;
use crate::figure::{
    Csv, DrawResult, FONT, Field, Figure, de, frame, legend, log_log, series_colour, text_panel,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{
    Budget, GpuScene, PathTracer, RenderImage, RenderSettings, luminance,
};
use specula_gpu::raster::{RasterSettings, Rasterizer};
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
    /// TOL of the simplified curve (`--simplify TOL`).
    pub simplify_tol: f64,
    /// Frames averaged for the rasterizer's time.
    pub raster_frames: u32,
}

/// One measured point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Samples per pixel (0 for the rasterizer).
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
    /// Mean Msamples/s over the points (0 for the rasterizer).
    pub msamples_per_s: f64,
}

/// The bundled scenes (name, path), baked at compile time.
pub const SCENES: [(&str, &str); 3] = [
    (
        "showcase",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/showcase.gltf"),
    ),
    (
        "cornell",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/cornell.gltf"),
    ),
    (
        "furnace",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/furnace.gltf"),
    ),
];

/// How the path tracer samples the emitters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// BSDF sampling only (no NEE).
    Bsdf,
    /// Light sampling only (NEE weighted 1, BSDF-sampled emitter hits 0).
    Light,
    /// Both, combined by the power heuristic.
    Mis,
}

impl Strategy {
    /// `base` with this strategy's switches.
    pub fn apply(self, base: RenderSettings) -> RenderSettings {
        RenderSettings {
            nee: self != Self::Bsdf,
            light_only: self == Self::Light,
            ..base
        }
    }
}

/// Path-tracer methods: (label, strategy, simplified materials).
pub const METHODS: [(&str, Strategy, bool); 4] = [
    ("BSDF sampling only", Strategy::Bsdf, false),
    ("light sampling only (NEE, no MIS)", Strategy::Light, false),
    ("MIS (BSDF + NEE)", Strategy::Mis, false),
    ("MIS, simplified materials", Strategy::Mis, true),
];
/// The label of the rasterizer's point.
pub const RASTER: &str = "rasterizer (direct + split-sum IBL)";
/// The label of the reference method of the ratio panel.
const MIS: &str = METHODS[2].0;

/// Maps a GPU error to a [`ChartError`] saying what was being done.
pub(crate) fn gpu_err(what: &'static str) -> impl Fn(specula_gpu::GpuError) -> ChartError {
    move |source| ChartError::Gpu { what, source }
}

/// Loads a bundled scene, lit by the studio environment when it has no light (as
/// `specula render` does).
pub fn load_scene(path: &str) -> Result<Scene, ChartError> {
    let scene_err = |e: String| ChartError::Scene {
        path: Path::new(path).display().to_string(),
        message: e,
    };
    let mut scene = Scene::load(path).map_err(|e| scene_err(e.to_string()))?;
    scene
        .apply_default_environment()
        .map_err(|e| scene_err(e.to_string()))?;
    Ok(scene)
}

/// The path tracer's curve of one method: one render per spp, only the error kept.
fn curve(
    ctx: &GpuContext,
    (tracer, gpu): (&PathTracer, &GpuScene),
    s: &Settings,
    strategy: Strategy,
    reference: &RenderImage,
) -> Result<(Vec<Point>, f64), ChartError> {
    let mut points = Vec::new();
    let mut rate = 0.0;
    for &spp in &s.spps {
        let (img, stats) = tracer
            .render(
                ctx,
                gpu,
                &strategy.apply(RenderSettings {
                    width: s.width,
                    height: s.height,
                    budget: Budget::Samples(spp),
                    seed: 1,
                    ..RenderSettings::default()
                }),
                |_| {},
            )
            .map_err(gpu_err("rendering"))?;
        rate += stats.msamples_per_second(&img);
        points.push(Point {
            spp,
            seconds: stats.elapsed.as_secs_f64(),
            rel_rmse: img.relative_rmse(reference),
        });
    }
    Ok((points, rate / s.spps.len().max(1) as f64))
}

/// The rasterizer of `scene` at `size` with the default settings, specialised to the scene or
/// `generic` (all features), as every chart builds it.
pub(crate) fn rasterizer(
    ctx: &GpuContext,
    scene: &Scene,
    (width, height): (u32, u32),
    generic: bool,
) -> Result<Rasterizer, ChartError> {
    Rasterizer::new(
        ctx,
        scene,
        RasterSettings {
            width,
            height,
            generic,
            ..RasterSettings::default()
        },
    )
    .map_err(gpu_err("preparing the rasterizer"))
}

/// The rasterizer's point: mean frame time after a warm-up frame, error of its HDR image.
fn raster_point(
    ctx: &GpuContext,
    scene: &Scene,
    s: &Settings,
    reference: &RenderImage,
) -> Result<Point, ChartError> {
    let mut r = rasterizer(ctx, scene, (s.width, s.height), false)?;
    let img = r.render_hdr(ctx).map_err(gpu_err("rasterizing"))?;
    let mut total = 0.0;
    for _ in 0..s.raster_frames.max(1) {
        total += r
            .render_frame(ctx)
            .map_err(gpu_err("rasterizing"))?
            .as_secs_f64();
    }
    // The raster image as a one-sample render, so the one error measure applies.
    let as_render = RenderImage {
        width: img.width,
        height: img.height,
        spp: 1,
        sum: img
            .pixels
            .iter()
            .map(|p| [p[0], p[1], p[2], luminance(*p).powi(2)])
            .collect(),
    };
    Ok(Point {
        spp: 0,
        seconds: total / f64::from(s.raster_frames.max(1)),
        rel_rmse: as_render.relative_rmse(reference),
    })
}

/// Renders every scene and method; `log` gets one line per scene.
pub fn measure(
    ctx: &GpuContext,
    s: &Settings,
    mut log: impl FnMut(&str),
) -> Result<Vec<Curve>, ChartError> {
    let mut out = Vec::new();
    for (name, path) in SCENES {
        let scene = load_scene(path)?;
        let mut simple = scene.clone();
        let changed = specula_scene::simplify::simplify_materials(&mut simple, s.simplify_tol)
            .materials
            .iter()
            .filter(|r| r.result.desc != r.full)
            .count();
        {
            let gpu = GpuScene::new(ctx, &scene).map_err(gpu_err("uploading a scene"))?;
            let tracer =
                PathTracer::new(ctx, gpu.spec).map_err(gpu_err("compiling the path tracer"))?;
            let (reference, _) = tracer
                .render(
                    ctx,
                    &gpu,
                    &RenderSettings {
                        width: s.width,
                        height: s.height,
                        budget: Budget::Samples(s.reference_spp),
                        seed: 0x5eed,
                        nee: true,
                        ..RenderSettings::default()
                    },
                    |_| {},
                )
                .map_err(gpu_err("rendering the reference"))?;
            for (method, strategy, simplified) in METHODS {
                let (points, msamples_per_s) = if simplified {
                    let sgpu = GpuScene::new(ctx, &simple).map_err(gpu_err("uploading a scene"))?;
                    // Its own specialisation when the substitutions changed it.
                    if tracer.serves(&sgpu.spec) && sgpu.spec == gpu.spec {
                        curve(ctx, (&tracer, &sgpu), s, strategy, &reference)?
                    } else {
                        let st = PathTracer::new(ctx, sgpu.spec)
                            .map_err(gpu_err("compiling the path tracer"))?;
                        curve(ctx, (&st, &sgpu), s, strategy, &reference)?
                    }
                } else {
                    curve(ctx, (&tracer, &gpu), s, strategy, &reference)?
                };
                out.push(Curve {
                    scene: name.to_string(),
                    method,
                    points,
                    msamples_per_s,
                });
            }
            out.push(Curve {
                scene: name.to_string(),
                method: RASTER,
                points: vec![raster_point(ctx, &scene, s, &reference)?],
                msamples_per_s: 0.0,
            });
        }
        // Let wgpu free the scene's buffers and pipelines before the next one.
        specula_gpu::buffer::wait(ctx).map_err(gpu_err("waiting for the device"))?;
        log(&format!(
            "  {name}: reference {} spp, {} curves, {changed} material(s) simplified at TOL {}",
            s.reference_spp,
            METHODS.len() + 1,
            s.simplify_tol
        ));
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
            Ok(_) => (1500, 52 + 22 + 30 + 2 * 470),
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
            "Rasterizer: one point (mean frame time). Simplified: error against the full scene's reference. Errors include the reference's noise (factor ≈ √(1 + spp/256)).",
        )?;
        let areas = grid.split_evenly((2, 2));
        for (i, (scene, _)) in SCENES.iter().enumerate() {
            let cs: Vec<&Curve> = curves.iter().filter(|c| c.scene == *scene).collect();
            draw_curves(&areas[i], scene, &cs)?;
        }
        draw_ratio(&areas[3], curves)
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
        if c.method == RASTER {
            chart
                .draw_series(line.iter().map(|&p| Cross::new(p, 6, col.stroke_width(2))))
                .map_err(de)?
                .label(c.method)
                .legend(move |(x, y)| Cross::new((x + 8, y), 5, col.stroke_width(2)));
            continue;
        }
        chart
            .draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))
            .map_err(de)?
            .label(format!("{} ({:.2} Msamples/s)", c.method, c.msamples_per_s))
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
        let find = |m: &str| curves.iter().find(|c| c.scene == scene && c.method == m);
        let Some(mis) = find(MIS) else { continue };
        for (method, _, _) in METHODS.iter().filter(|m| m.0 != MIS) {
            if let Some(other) = find(method) {
                let pts: Vec<(f64, f64)> = mis
                    .points
                    .iter()
                    .filter_map(|p| error_at(other, p.seconds).map(|e| (p.seconds, e / p.rel_rmse)))
                    .filter(|(t, r)| *t > 0.0 && r.is_finite() && *r > 0.0)
                    .collect();
                series.push((format!("{scene}: {method} / MIS"), pts));
            }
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
        "Equal-time error ratio to MIS",
        x0..x1,
        y0..y1,
        ("wall time (s)", "error ratio (> 1: MIS better)"),
        (&|v| format!("{v:.2}"), &|v| format!("{v:.2}")),
    )?;
    chart
        .draw_series(LineSeries::new(vec![(x0, 1.0), (x1, 1.0)], BLACK.mix(0.4)))
        .map_err(de)?;
    for (i, (label, pts)) in series.iter().enumerate() {
        let col = series_colour(i + 3);
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
            .map_err(de)?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
            .map_err(de)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
