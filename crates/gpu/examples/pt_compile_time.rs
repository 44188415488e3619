//! Pipeline compile time of the path tracer per specialisation (a measurement, not a test):
//! `MESA_SHADER_CACHE_DISABLE=true cargo run --release -p specula-gpu --example pt_compile_time`.
//! Prints wall and process CPU seconds of `PathTracer::new` + its first (empty) dispatch.

use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{GpuScene, KernelSpec, PathTracer, ProgressiveRender, RenderSettings};
use std::time::Instant;

mod common;
use common::cpu_seconds;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ctx = GpuContext::new()?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_path = args.first().map_or("assets/showcase.gltf", String::as_str);
    let scene = specula_scene::Scene::load(scene_path)?;
    let gpu = GpuScene::new(&ctx, &scene)?;
    let settings = RenderSettings {
        width: 64,
        height: 64,
        ..RenderSettings::default()
    };
    let generic = args.iter().any(|a| a == "--generic");
    let runs: &[(&str, KernelSpec)] = if generic {
        &[("scene", gpu.spec), ("generic", KernelSpec::GENERIC)]
    } else {
        &[("scene", gpu.spec)]
    };
    for &(name, spec) in runs {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let tracer = if name == "scene" {
            PathTracer::for_scene(&ctx, &gpu)?
        } else {
            PathTracer::new(&ctx, spec)?
        };
        let (t1, c1) = (Instant::now(), cpu_seconds());
        let _view = ProgressiveRender::new(&ctx, &tracer, &gpu, &settings)?;
        println!(
            "{scene_path} {name} {spec:?}: create {:.2} s ({:.2} s CPU), first dispatch {:.2} s ({:.2} s CPU)",
            (t1 - t0).as_secs_f64(),
            c1 - c0,
            t1.elapsed().as_secs_f64(),
            cpu_seconds() - c1
        );
    }
    Ok(())
}
