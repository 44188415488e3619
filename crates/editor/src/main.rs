//! `specula-editor`: the material editor. See the README section "The material editor".

use anyhow::{Context, bail};
use clap::Parser;
use eframe::{egui, egui_wgpu, wgpu};
use specula_editor::app::{EditBench, ScreenshotPlan};
use specula_editor::panes::{SplitMode, ViewMode};
use specula_editor::viewport::PreviewObject;
use specula_editor::{EditorApp, files};
use std::path::PathBuf;
use std::sync::Arc;

/// Specula's material editor: tweak a material and watch it live (raster or path traced).
#[derive(Parser, Debug)]
#[command(version)]
struct Args {
    /// Start with this material JSON (schema of `specula eval`).
    #[arg(long)]
    material: Option<PathBuf>,
    /// Show the material on this glTF scene instead of the preview sphere.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Light with this .exr/.hdr environment.
    #[arg(long)]
    env: Option<PathBuf>,
    /// Render `--frames` viewport images, save a PNG of the window here and quit. Starts from
    /// defaults (the saved state is neither read nor written).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Samples per pixel a path-traced pane reaches before the screenshot (a raster pane:
    /// its frame of the final state).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// With --screenshot: first run scripted edits (5 timed edit-to-pixel latencies, then N
    /// edits one per frame) and print frame times, latency and resident memory.
    #[arg(long, requires = "screenshot")]
    bench_edits: Option<u32>,
    /// Viewport renderer (default: the saved choice, raster for a fresh start).
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// Split view: none, materials A | B, or raster | path traced.
    #[arg(long, value_enum)]
    split: Option<SplitArg>,
    /// Preview object (`--scene` replaces it by a glTF).
    #[arg(long, value_enum)]
    object: Option<ObjectArg>,
    /// Show the raster-vs-path-traced error plot (runs both renderers on material A).
    #[arg(long)]
    error_plot: bool,
    /// Render resolution relative to the viewport's pixels, 0.125 to 1.
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<f32>,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800")]
    size: String,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ModeArg {
    Raster,
    PathTraced,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ObjectArg {
    Sphere,
    Ball,
    Plane,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum SplitArg {
    Off,
    Materials,
    Renderers,
}

fn parse_resolution(s: &str) -> Result<f32, String> {
    let v: f32 = s
        .parse()
        .map_err(|_| format!("`{s}` is not a number (allowed: 0.125 to 1)"))?;
    if (0.125..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is out of range (allowed: 0.125 to 1)"))
    }
}

fn parse_size(s: &str) -> anyhow::Result<[f32; 2]> {
    let (w, h) = s
        .split_once('x')
        .with_context(|| format!("--size {s}: expected WIDTHxHEIGHT, e.g. 1280x800"))?;
    let parse = |v: &str| -> anyhow::Result<f32> {
        let n: u32 = v
            .parse()
            .with_context(|| format!("--size {s}: `{v}` is not a whole number"))?;
        if !(200..=8192).contains(&n) {
            bail!("--size {s}: {n} is out of range (allowed: 200 to 8192)");
        }
        Ok(n as f32)
    };
    Ok([parse(w)?, parse(h)?])
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let size = parse_size(&args.size)?;
    // Check the inputs before a window opens, so a bad file is a clean non-zero exit.
    let material = args
        .material
        .as_deref()
        .map(files::load_material)
        .transpose()
        .context("--material")?;
    if let Some(p) = &args.scene {
        specula_scene::Scene::load(p).with_context(|| format!("--scene {}", p.display()))?;
    }
    if let Some(p) = &args.env {
        specula_scene::Environment::load(p).with_context(|| format!("--env {}", p.display()))?;
    }
    let shot = args.screenshot.clone();
    let frames = args.frames;
    let bench_edits = args.bench_edits;
    let (scene, env) = (args.scene.clone(), args.env.clone());
    let (mode, resolution, split) = (args.mode, args.resolution, args.split);
    let (error_plot, object) = (args.error_plot, args.object);

    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    // The path tracer binds 9 storage buffers (more than wgpu's default limit of 8): ask for
    // what the adapter offers.
    setup.device_descriptor = Arc::new(|adapter: &wgpu::Adapter| wgpu::DeviceDescriptor {
        label: Some("specula-editor"),
        required_limits: adapter.limits(),
        ..Default::default()
    });
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Specula material editor")
            .with_app_id("specula-editor")
            .with_inner_size(size)
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
            ..Default::default()
        },
        persist_window: shot.is_none(),
        ..Default::default()
    };
    eframe::run_native(
        "specula-editor",
        options,
        Box::new(move |cc| {
            let mut app = if shot.is_some() {
                let mut a = EditorApp::default();
                a.no_persist = true;
                if let Some(rs) = cc.wgpu_render_state.clone() {
                    a.attach_gpu(rs, cc.egui_ctx.clone());
                }
                a
            } else {
                EditorApp::new(cc)
            };
            if let Some(m) = material {
                app.material = m;
            }
            match mode {
                Some(ModeArg::Raster) => app.mode = ViewMode::Raster,
                Some(ModeArg::PathTraced) => app.mode = ViewMode::PathTraced,
                None => {}
            }
            match split {
                Some(SplitArg::Off) => app.split = SplitMode::Off,
                Some(SplitArg::Materials) => app.split = SplitMode::Materials,
                Some(SplitArg::Renderers) => app.split = SplitMode::Renderers,
                None => {}
            }
            if let Some(o) = object {
                app.object = match o {
                    ObjectArg::Sphere => PreviewObject::Sphere,
                    ObjectArg::Ball => PreviewObject::MaterialBall,
                    ObjectArg::Plane => PreviewObject::Plane,
                };
                app.frame_object();
            }
            if error_plot {
                app.plots.kind = specula_editor::plots::PlotKind::Error;
            }
            if let Some(r) = resolution {
                app.resolution_scale = r;
            }
            if let Some(p) = scene {
                app.open_path(&p);
            }
            if let Some(p) = env {
                app.open_path(&p);
            }
            if let Some(p) = shot {
                let mut plan = ScreenshotPlan::new(p, frames);
                plan.bench = bench_edits.map(EditBench::new);
                app.screenshot = Some(plan);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the editor window failed: {e}"))?;
    Ok(())
}
