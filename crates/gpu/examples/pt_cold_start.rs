//! Cold start of the live viewport render (a measurement, not a test):
//! `MESA_SHADER_CACHE_DISABLE=true cargo run --release -p specula-gpu --example pt_cold_start -- [SCENE] [--width W --height H]`.
//! Prints wall and process CPU seconds from process start to the first displayed sample
//! (the preview pipeline's first slice completed), and to the first sample of the scene's
//! specialised pipeline (`LiveRender` swapping). `--preview-only` runs the preview's steps
//! alone (no background compile), for the preview's own CPU seconds.

use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{GpuScene, LiveRender, PathTracer, ProgressiveRender, RenderSettings};
use std::sync::Arc;
use std::time::{Duration, Instant};

mod common;
use common::cpu_seconds;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = Instant::now();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_path = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map_or("assets/showcase.gltf", String::as_str);
    let arg = |name: &str, default: u32| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let ctx = GpuContext::new()?;
    println!("driver: {}", ctx.driver());
    let scene = Arc::new(specula_scene::Scene::load(scene_path)?);
    let settings = RenderSettings {
        width: arg("--width", 320),
        height: arg("--height", 240),
        ..RenderSettings::default()
    };
    if args.iter().any(|a| a == "--preview-only") {
        let gpu = GpuScene::preview(&ctx, &scene)?;
        let tracer = PathTracer::for_scene(&ctx, &gpu)?;
        let mut view = ProgressiveRender::new(&ctx, &tracer, &gpu, &settings)?;
        view.advance(&ctx, &tracer, Duration::from_millis(30))?;
        println!(
            "{scene_path}: first displayed sample (preview only) at {:.2} s wall, {:.2} s CPU",
            t0.elapsed().as_secs_f64(),
            cpu_seconds()
        );
        return Ok(());
    }
    let mut live = LiveRender::new(ctx, scene, &settings)?;
    let mut first = true;
    loop {
        let f = live.advance(Duration::from_millis(30))?;
        if first {
            println!(
                "{scene_path}: first displayed sample (preview) at {:.2} s wall, {:.2} s CPU",
                t0.elapsed().as_secs_f64(),
                cpu_seconds()
            );
            first = false;
        }
        if !f.preview {
            println!(
                "{scene_path}: first sample of the specialised pipeline at {:.2} s wall, {:.2} s CPU ({:?})",
                t0.elapsed().as_secs_f64(),
                cpu_seconds(),
                live.spec()
            );
            break;
        }
        if let Some(e) = live.background_error() {
            return Err(e.into());
        }
        if t0.elapsed() > Duration::from_secs(300) {
            return Err("no swap within 300 s".into());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Ok(())
}
