//! Kernel specialisation, measured: each renderer's pipeline specialised to the scene
//! (`specula_gpu::shader::Specialization::for_materials`: only the BSDF kinds present, and the
//! distribution, masking and Fresnel mode when every microfacet material agrees) against the
//! generic all-features pipeline (`Specialization::GENERIC`, `RasterSettings::generic`), same
//! run, same device, on the bundled scenes. No kernel code is touched: the generic kernel is
//! the one a pipeline gets from the override constants' "every kind, read the mode from the
//! material" values.
//!
//! - Compile time: wall time to the first image, which is when lavapipe compiles (it compiles
//!   a pipeline at its first use, not at creation: `PathTracer::new` alone took 1.4 s of the
//!   showcase's generic compile): `PathTracer::new` + a 1-spp render at 8×8, and
//!   `Rasterizer::new` + the first frame. Run with `MESA_SHADER_CACHE_DISABLE=true` for cold
//!   compiles (`specula bench kernels` prints whether the variable is set).
//! - Speed: path tracer Msamples/s at the given size and spp (depth 8, MIS), raster mean frame
//!   time over `frames` frames; the two variants alternate `rounds` times and each figure is
//!   the best round (the least disturbed by other load).

use crate::error::ChartError;
use crate::figure::{Csv, Field};
use crate::renderers::{gpu_err, load_scene, rasterizer};
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{Budget, GpuScene, KernelSpec, PathTracer, RenderSettings};
use specula_gpu::raster::Rasterizer;
use specula_scene::Scene;
use std::time::Instant;

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    /// Path tracer samples per pixel per round.
    pub spp: u32,
    /// Raster frames per round.
    pub frames: u32,
    /// A/B rounds.
    pub rounds: u32,
}

/// One (scene, renderer) pair measured both ways.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub scene: String,
    pub renderer: &'static str,
    /// The scene's specialisation (Debug form).
    pub spec: String,
    pub compile_specialised_s: f64,
    pub compile_generic_s: f64,
    /// Path tracer: Msamples/s; raster: frames/s.
    pub rate_specialised: f64,
    pub rate_generic: f64,
    /// "Msamples/s" or "frames/s".
    pub unit: &'static str,
}

impl Row {
    /// Speed of the specialised kernel over the generic one.
    pub fn speedup(&self) -> f64 {
        self.rate_specialised / self.rate_generic.max(f64::MIN_POSITIVE)
    }
}

fn path_tracer_row(
    ctx: &GpuContext,
    name: &str,
    scene: &Scene,
    s: &Settings,
) -> Result<Row, ChartError> {
    let gpu = GpuScene::new(ctx, scene).map_err(gpu_err("uploading a scene"))?;
    let compile = |spec: KernelSpec| -> Result<(PathTracer, f64), ChartError> {
        let t = Instant::now();
        let p = PathTracer::new(ctx, spec).map_err(gpu_err("compiling the path tracer"))?;
        let first = RenderSettings {
            width: 8,
            height: 8,
            budget: Budget::Samples(1),
            ..RenderSettings::default()
        };
        p.render(ctx, &gpu, &first, |_| {})
            .map_err(gpu_err("rendering"))?;
        Ok((p, t.elapsed().as_secs_f64()))
    };
    let (special, cs) = compile(gpu.spec)?;
    let (generic, cg) = compile(KernelSpec::GENERIC)?;
    let settings = RenderSettings {
        width: s.width,
        height: s.height,
        budget: Budget::Samples(s.spp.max(1)),
        ..RenderSettings::default()
    };
    let (mut rs, mut rg) = (0.0_f64, 0.0_f64);
    for _ in 0..s.rounds.max(1) {
        for (tracer, best) in [(&special, &mut rs), (&generic, &mut rg)] {
            let (img, stats) = tracer
                .render(ctx, &gpu, &settings, |_| {})
                .map_err(gpu_err("rendering"))?;
            *best = best.max(stats.msamples_per_second(&img));
        }
    }
    Ok(Row {
        scene: name.to_string(),
        renderer: "path tracer",
        spec: format!("{:?}", gpu.spec),
        compile_specialised_s: cs,
        compile_generic_s: cg,
        rate_specialised: rs,
        rate_generic: rg,
        unit: "Msamples/s",
    })
}

/// `spec`: the scene's specialisation as the path tracer's row prints it (the rasterizer
/// specialises from the same packed materials).
fn raster_row(
    ctx: &GpuContext,
    name: &str,
    scene: &Scene,
    s: &Settings,
    spec: String,
) -> Result<Row, ChartError> {
    let make = |generic: bool| -> Result<(Rasterizer, f64), ChartError> {
        let t = Instant::now();
        let mut r = rasterizer(ctx, scene, (s.width, s.height), generic)?;
        r.render_frame(ctx)
            .map_err(gpu_err("rendering a raster frame"))?;
        Ok((r, t.elapsed().as_secs_f64()))
    };
    let (mut special, cs) = make(false)?;
    let (mut generic, cg) = make(true)?;
    let (mut rs, mut rg) = (0.0_f64, 0.0_f64);
    for _ in 0..s.rounds.max(1) {
        for (r, best) in [(&mut special, &mut rs), (&mut generic, &mut rg)] {
            let mut total = 0.0;
            for _ in 0..s.frames.max(1) {
                total += r
                    .render_frame(ctx)
                    .map_err(gpu_err("rendering a raster frame"))?
                    .as_secs_f64();
            }
            *best = best.max(f64::from(s.frames.max(1)) / total.max(f64::MIN_POSITIVE));
        }
    }
    Ok(Row {
        scene: name.to_string(),
        renderer: "rasterizer",
        spec,
        compile_specialised_s: cs,
        compile_generic_s: cg,
        rate_specialised: rs,
        rate_generic: rg,
        unit: "frames/s",
    })
}

/// Measures both renderers on each `(name, path)` scene; `log` gets one line per row.
pub fn measure(
    ctx: &GpuContext,
    scenes: &[(&str, &str)],
    s: &Settings,
    mut log: impl FnMut(&Row),
) -> Result<Vec<Row>, ChartError> {
    let mut rows = Vec::new();
    for (name, path) in scenes {
        let scene = load_scene(path)?;
        let pt = path_tracer_row(ctx, name, &scene, s)?;
        log(&pt);
        let spec = pt.spec.clone();
        rows.push(pt);
        let r = raster_row(ctx, name, &scene, s, spec)?;
        log(&r);
        rows.push(r);
    }
    Ok(rows)
}

/// The CSV of [`measure`]'s rows.
pub fn csv(rows: &[Row]) -> Csv {
    let mut t = Csv::new(&[
        "scene",
        "renderer",
        "specialisation",
        "compile_specialised_s",
        "compile_generic_s",
        "rate_specialised",
        "rate_generic",
        "unit",
        "speedup",
    ]);
    for r in rows {
        t.row(&[
            Field::S(r.scene.clone()),
            Field::S(r.renderer.into()),
            Field::S(r.spec.replace(',', ";")),
            Field::F(r.compile_specialised_s),
            Field::F(r.compile_generic_s),
            Field::F(r.rate_specialised),
            Field::F(r.rate_generic),
            Field::S(r.unit.into()),
            Field::F(r.speedup()),
        ]);
    }
    t
}
