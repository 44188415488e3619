//! `specula render [SCENE]`: the GPU path tracer (`specula_gpu::pathtrace`) to an EXR or PNG,
//! and `specula bench render [SCENE]`: Msamples/s and time to 1% relative RMSE.
//!
//! - EXR: linear float RGB (the pixel estimates as rendered, 32-bit float).
//! - PNG: 8-bit sRGB of the shared display transform (`specula_gpu::output`: 2^EV exposure,
//!   `--tonemap filmic` — Hill's ACES fit, the default — or `clamp`, then sRGB), the same as
//!   `specula raster`'s.
//!
//! Writing (temporary name renamed into place, destination checked before the render) is
//! `specula_gpu::output`; the time-to-error estimate is `specula_gpu::estimate`. The last stdout line gives resolution, spp, seconds, Msamples/s, the peak host
//! RSS (VmHWM) and the GPU buffer bytes.

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use specula_gpu::GpuContext;
use specula_gpu::estimate::{Level, time_to_error};
use specula_gpu::output::{Display, Tonemap, check_output, write_image};
use specula_gpu::pathtrace::{
    Budget, GpuScene, NonFinite, PathTracer, Progress, RenderImage, RenderSettings, RenderStats,
    WavefrontTracer,
};
use specula_scene::{Environment, Scene};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The bundled default scene, relative to the current directory.
const DEFAULT_SCENE: &str = "assets/showcase.gltf";
/// The bundled default scene, baked at compile time (works from anywhere in the repo).
const BAKED_SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/showcase.gltf");

/// Default samples per pixel (the quick-start render; README "Quick start").
const DEFAULT_SPP: u32 = 64;

/// Default image height; the width follows the camera's aspect ratio when the file gives one
/// (else 4:3, i.e. 320×240).
const DEFAULT_HEIGHT: u32 = 240;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// glTF scene (.gltf/.glb); default: the bundled assets/showcase.gltf.
    pub scene: Option<PathBuf>,
    /// Samples per pixel [default: 64: the showcase renders clean enough to look at in
    /// 4–11 s of sampling on 2 cores with lavapipe (docs/PERFORMANCE-render.md)].
    #[arg(long, conflicts_with = "time")]
    pub spp: Option<u32>,
    /// Render for this many seconds instead of a fixed spp (whole sample passes).
    #[arg(long, value_name = "SECONDS")]
    pub time: Option<f64>,
    /// Image width [default: height × the camera's aspect ratio, else 320].
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height [default: 240].
    #[arg(long)]
    pub height: Option<u32>,
    /// Path segments, as Mitsuba's max_depth: 1 = emitters seen directly, 2 = direct lighting.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub max_depth: u32,
    /// Path segments before Russian roulette starts, as Mitsuba's rr_depth (survival
    /// probability min(max component of β · Π η², 0.95)); ≥ --max-depth disables it.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    pub rr_depth: u32,
    /// Environment: an .exr/.hdr equirectangular map, a constant `r,g,b`, `studio` (the
    /// bundled neutral studio, the default for a scene with no light) or `black` (overrides the
    /// scene's).
    #[arg(long, value_name = "FILE|r,g,b|studio|black")]
    pub env: Option<String>,
    /// Random seed (same seed, spp and adapter → the same image, bit for bit).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Output image: .exr (linear float RGB) or .png (display transform).
    #[arg(long, default_value = "render.png")]
    pub out: PathBuf,
    /// Exposure in stops for the PNG (the EXR stays linear and unscaled).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Disable next-event estimation (BSDF sampling only; for comparisons).
    #[arg(long)]
    pub no_nee: bool,
    /// Independent random numbers (plain Monte Carlo) instead of the Owen-scrambled Sobol
    /// points, as Mitsuba's `independent` sampler (for comparisons).
    #[arg(long)]
    pub independent: bool,
    /// PNG display curve after the exposure.
    #[arg(long, value_enum, default_value_t = TonemapArg::Filmic)]
    pub tonemap: TonemapArg,
    /// Replace each material by the cheapest model within TOL (`specula simplify`).
    #[arg(long, value_name = "TOL", allow_negative_numbers = true)]
    pub simplify: Option<f64>,
    /// Path-tracer variant: the megakernel, or the wavefront kernels (the same image bit for
    /// bit; their speeds are compared in docs/PERFORMANCE-render.md).
    #[arg(long, value_enum, default_value_t = KernelArg::Mega)]
    pub kernel: KernelArg,
}

/// The `--kernel` values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum KernelArg {
    /// One kernel per pixel tile, paths regenerated in place (`shaders/pathtrace.wgsl`).
    #[default]
    Mega,
    /// Kernels over queues of paths (`shaders/pathtrace_wavefront.wgsl`).
    Wavefront,
}

/// The `--tonemap` values (`specula_gpu::output::Tonemap`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum TonemapArg {
    /// Hill's ACES fit (filmic).
    #[default]
    Filmic,
    /// Clamp to [0, 1] (no curve).
    Clamp,
}

impl From<TonemapArg> for Tonemap {
    fn from(t: TonemapArg) -> Self {
        match t {
            TonemapArg::Filmic => Tonemap::Filmic,
            TonemapArg::Clamp => Tonemap::Clamp,
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct BenchRenderArgs {
    /// glTF scene; default: the bundled assets/showcase.gltf.
    pub scene: Option<PathBuf>,
    /// Replace the scene by `Scene::synthetic_grid(N)` (memory figures for large meshes).
    #[arg(long, value_name = "TRIANGLES")]
    pub grid: Option<usize>,
    #[arg(long, default_value_t = 320)]
    pub width: u32,
    #[arg(long, default_value_t = 240)]
    pub height: u32,
    #[arg(long, default_value_t = 8)]
    pub max_depth: u32,
    /// Samples per pixel of the reference (rendered first, with a different seed).
    #[arg(long, default_value_t = 512)]
    pub ref_spp: u32,
    /// Sample counts at which the RMSE is measured.
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8,16")]
    pub levels: Vec<u32>,
    /// Samples per pixel of the throughput run.
    #[arg(long, default_value_t = 32)]
    pub spp: u32,
    /// Skip the reference and RMSE measurement (throughput and memory only).
    #[arg(long)]
    pub no_rmse: bool,
}

/// Resolves the scene argument (or the bundled default).
pub fn scene_path(arg: Option<&Path>) -> PathBuf {
    match arg {
        Some(p) => p.to_path_buf(),
        None => {
            let local = PathBuf::from(DEFAULT_SCENE);
            if local.exists() {
                local
            } else {
                PathBuf::from(BAKED_SCENE)
            }
        }
    }
}

/// Peak resident set size of this process (VmHWM), bytes.
pub fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// Loads the scene, then applies the `--env` override (parsed first, so a bad value fails
/// before the scene is read); a scene with no light and no environment, without `--env`, is
/// lit by the bundled studio environment, with one line on stderr saying so. Errors keep their one-line message, which names the file (the
/// scene errors already carry their I/O cause in it).
pub fn load_scene(path: &Path, env: Option<&str>) -> anyhow::Result<Scene> {
    let env = env
        .map(Environment::parse_arg)
        .transpose()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut scene = Scene::load(path).map_err(|e| anyhow::anyhow!("{e}"))?;
    for w in &scene.report.warnings {
        eprintln!("specula: warning: {}: {w}", path.display());
    }
    match env {
        Some(env) => scene.environment = env,
        None => {
            if scene
                .apply_default_environment()
                .map_err(|e| anyhow::anyhow!("{e}"))?
            {
                eprintln!(
                    "specula: {}: no light and no environment; lit by the bundled studio environment (--env FILE|r,g,b to choose, --env black for none)",
                    path.display()
                );
            }
        }
    }
    Ok(scene)
}

fn progress_bar(settings: &RenderSettings) -> ProgressBar {
    let pixels = u64::from(settings.width) * u64::from(settings.height);
    match settings.budget {
        Budget::Samples(n) => {
            let bar = ProgressBar::new(u64::from(n) * pixels);
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} rendering [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        }
        Budget::Time(t) => {
            let bar = ProgressBar::new(t.as_millis() as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} rendering [{bar:40}] {elapsed_precise} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        }
    }
}

/// The summary line. `first_sample` is the time from the command's start (scene load, upload
/// and pipeline compile included: lavapipe compiles at the first dispatch) to the end of the
/// first dispatch, the cold-start figure of issue 8.
fn summary(
    image: &RenderImage,
    stats: &RenderStats,
    driver: &str,
    first_sample: Option<Duration>,
) -> String {
    let rss = peak_rss().map_or_else(|| "n/a".to_string(), |b| format!("{:.1} MiB", mib(b)));
    let first = first_sample.map_or_else(String::new, |t| {
        format!(" (first sample after {:.2} s)", t.as_secs_f64())
    });
    format!(
        "{}×{}, {} spp, {:.2} s{first}, {:.2} Msamples/s, peak RSS {rss}, GPU buffers {:.2} MiB, driver {driver}",
        image.width,
        image.height,
        image.spp,
        stats.elapsed.as_secs_f64(),
        stats.msamples_per_second(image),
        mib(stats.gpu_bytes),
    )
}

/// The one warning line for dropped non-finite samples (`None` when there were none), naming
/// the first pixel and material recorded; `names` are the scene's material names by index.
pub fn nonfinite_warning(nf: &NonFinite, names: &[String], samples: u64) -> Option<String> {
    if nf.count == 0 {
        return None;
    }
    let pixel = nf
        .first_pixel
        .map_or_else(String::new, |(x, y)| format!(", first at pixel ({x}, {y})"));
    let material = match nf.first_material {
        Some(m) => match names.get(m as usize) {
            Some(n) if !n.is_empty() => format!(", material {m} \"{n}\""),
            _ => format!(", material {m}"),
        },
        None => ", before any surface (camera ray or environment)".to_string(),
    };
    Some(format!(
        "specula: warning: {} of {samples} samples were non-finite (NaN or infinite) and were dropped{pixel}{material}",
        nf.count
    ))
}

/// `--exposure` of `render` and `raster`: a finite number of stops (NaN or ±∞ would make every
/// PNG pixel NaN before the tonemap).
pub fn check_exposure(ev: f32) -> anyhow::Result<()> {
    if !ev.is_finite() {
        bail!("--exposure {ev}: allowed values are finite numbers of stops");
    }
    Ok(())
}

/// Width and height from the arguments and the camera's aspect ratio.
pub fn resolution(width: Option<u32>, height: Option<u32>, aspect: Option<f32>) -> (u32, u32) {
    let aspect = aspect.filter(|a| a.is_finite() && *a > 0.0);
    match (width, height) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => {
            let a = aspect.unwrap_or(4.0 / 3.0);
            (w, ((w as f32 / a).round() as u32).max(1))
        }
        (None, h) => {
            let h = h.unwrap_or(DEFAULT_HEIGHT);
            let a = aspect.unwrap_or(4.0 / 3.0);
            (((h as f32 * a).round() as u32).max(1), h)
        }
    }
}

/// `specula render`.
pub fn run(args: &RenderArgs) -> anyhow::Result<bool> {
    let started = Instant::now();
    let path = scene_path(args.scene.as_deref());
    let format = check_output(&args.out)?;
    check_exposure(args.exposure)?;
    let display = Display {
        exposure: args.exposure,
        tonemap: args.tonemap.into(),
    };
    let budget = match (args.spp, args.time) {
        (_, Some(t)) if !(t.is_finite() && t > 0.0) => {
            bail!("--time must be a positive number of seconds")
        }
        (_, Some(t)) => Budget::Time(Duration::from_secs_f64(t)),
        (Some(0), _) => bail!("--spp must be at least 1"),
        (Some(n), None) => Budget::Samples(n),
        (None, None) => Budget::Samples(DEFAULT_SPP),
    };
    if args.width == Some(0) || args.height == Some(0) {
        bail!("--width and --height must be at least 1");
    }
    let mut scene = load_scene(&path, args.env.as_deref())?;
    crate::cmd_simplify::apply(&mut scene, args.simplify)?;
    let names: Vec<String> = scene.materials.iter().map(|m| m.name.clone()).collect();
    let (width, height) = resolution(args.width, args.height, scene.camera.aspect);
    let settings = RenderSettings {
        width,
        height,
        budget,
        max_depth: args.max_depth,
        rr_depth: args.rr_depth,
        seed: args.seed,
        nee: !args.no_nee,
        independent: args.independent,
        ..RenderSettings::default()
    };
    let ctx = GpuContext::new().context("creating the GPU device")?;
    let gpu = GpuScene::new(&ctx, &scene)
        .with_context(|| format!("{}: uploading the scene to the GPU", path.display()))?;
    drop(scene);
    let bar = progress_bar(&settings);
    let mut first_sample = None;
    let on_progress = |p: &Progress| {
        first_sample.get_or_insert_with(|| started.elapsed());
        match settings.budget {
            Budget::Samples(_) => bar.set_position(p.done),
            Budget::Time(_) => {
                bar.set_position(p.elapsed.as_millis() as u64);
                bar.set_message(format!("{} spp", p.spp));
            }
        }
    };
    let (image, stats) = match args.kernel {
        KernelArg::Mega => PathTracer::for_scene(&ctx, &gpu)
            .context("compiling the path tracer")?
            .render(&ctx, &gpu, &settings, on_progress),
        KernelArg::Wavefront => WavefrontTracer::for_scene(&ctx, &gpu)
            .context("compiling the wavefront path tracer")?
            .render(&ctx, &gpu, &settings, on_progress),
    }
    .context("rendering")?;
    bar.finish_and_clear();
    write_image(&image, &args.out, format, display)?;
    println!("wrote {}", args.out.display());
    println!("{}", summary(&image, &stats, &ctx.driver(), first_sample));
    let samples = u64::from(image.width) * u64::from(image.height) * u64::from(image.spp);
    if let Some(w) = nonfinite_warning(&stats.nonfinite, &names, samples) {
        eprintln!("{w}");
    }
    Ok(true)
}

/// `specula bench render`: throughput, then time to 1% relative RMSE.
///
/// Time to 1%: the reference is rendered first at `--ref-spp` with another seed, the relative
/// luminance RMSE is measured at each `--levels` spp, and `specula_gpu::estimate` extrapolates
/// (its module doc derives the estimate).
pub fn run_bench(args: &BenchRenderArgs) -> anyhow::Result<bool> {
    let (name, scene) = match args.grid {
        Some(n) => (
            format!("synthetic grid ({n} triangles)"),
            Scene::synthetic_grid(n).map_err(anyhow::Error::msg)?,
        ),
        None => {
            let path = scene_path(args.scene.as_deref());
            (path.display().to_string(), load_scene(&path, None)?)
        }
    };
    let triangles = scene.triangle_count();
    let rss_scene = peak_rss();
    let ctx = GpuContext::new().context("creating the GPU device")?;
    let gpu = GpuScene::new(&ctx, &scene).context("uploading the scene to the GPU")?;
    drop(scene);
    let tracer = PathTracer::for_scene(&ctx, &gpu).context("compiling the path tracer")?;
    let base = RenderSettings {
        width: args.width,
        height: args.height,
        max_depth: args.max_depth,
        ..RenderSettings::default()
    };
    println!(
        "scene {name}: {triangles} triangles, {}×{}, max depth {}, adapter {}",
        args.width,
        args.height,
        args.max_depth,
        ctx.describe()
    );
    let (img, stats) = tracer.render(
        &ctx,
        &gpu,
        &RenderSettings {
            budget: Budget::Samples(args.spp.max(1)),
            ..base
        },
        |_| {},
    )?;
    let mps = stats.msamples_per_second(&img);
    let sec_per_spp = stats.elapsed.as_secs_f64() / f64::from(img.spp);
    println!(
        "throughput: {} spp in {:.2} s: {mps:.3} Msamples/s ({} dispatches, longest {:.0} ms)",
        img.spp,
        stats.elapsed.as_secs_f64(),
        stats.dispatches,
        stats.longest_dispatch.as_secs_f64() * 1e3
    );
    if !args.no_rmse {
        let (reference, rstats) = tracer.render(
            &ctx,
            &gpu,
            &RenderSettings {
                budget: Budget::Samples(args.ref_spp.max(1)),
                seed: 0x5eed_0001,
                ..base
            },
            |_| {},
        )?;
        println!(
            "reference: {} spp in {:.1} s (seed 0x5eed0001)",
            reference.spp,
            rstats.elapsed.as_secs_f64()
        );
        let mut levels = Vec::with_capacity(args.levels.len());
        for &n in &args.levels {
            let (img, _) = tracer.render(
                &ctx,
                &gpu,
                &RenderSettings {
                    budget: Budget::Samples(n.max(1)),
                    ..base
                },
                |_| {},
            )?;
            let rel = img.relative_rmse(&reference);
            println!("  {n:>5} spp: relative RMSE {:.4}", rel);
            levels.push(Level {
                spp: n.max(1),
                relative_rmse: rel,
            });
        }
        let t = time_to_error(&levels, reference.spp, sec_per_spp, 0.01);
        let slope = if t.model.measured {
            format!(
                "the measured MSE ∝ spp^-{:.2} (levels against the reference)",
                t.model.exponent
            )
        } else {
            "MSE ∝ 1/spp (one level: slope assumed)".to_string()
        };
        println!(
            "time to 1% relative RMSE: {:.1} s ({:.0} spp extrapolated along {slope})",
            t.seconds, t.spp
        );
    }
    let rss = peak_rss().unwrap_or(0);
    println!(
        "memory: peak RSS {:.1} MiB (after load {:.1} MiB), GPU buffers {:.2} MiB ({:.1} B/triangle)",
        mib(rss),
        mib(rss_scene.unwrap_or(0)),
        mib(stats.gpu_bytes),
        stats.gpu_bytes as f64 / triangles.max(1) as f64
    );
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution_follows_aspect() {
        assert_eq!(resolution(None, None, None), (320, 240));
        assert_eq!(resolution(None, None, Some(1.5)), (360, 240));
        assert_eq!(resolution(Some(100), None, Some(2.0)), (100, 50));
        assert_eq!(resolution(Some(7), Some(9), Some(2.0)), (7, 9));
    }

    #[test]
    fn nonfinite_warning_names_pixel_and_material() {
        let names = vec!["floor".to_string(), String::new()];
        assert_eq!(nonfinite_warning(&NonFinite::default(), &names, 10), None);
        let nf = NonFinite {
            count: 3,
            first_pixel: Some((4, 5)),
            first_material: Some(0),
        };
        assert_eq!(
            nonfinite_warning(&nf, &names, 100).as_deref(),
            Some(
                "specula: warning: 3 of 100 samples were non-finite (NaN or infinite) and were dropped, first at pixel (4, 5), material 0 \"floor\""
            )
        );
        let nf = NonFinite {
            first_material: Some(1),
            ..nf
        };
        assert!(
            nonfinite_warning(&nf, &names, 100)
                .unwrap()
                .ends_with("material 1")
        );
        let nf = NonFinite {
            first_material: None,
            ..nf
        };
        assert!(
            nonfinite_warning(&nf, &names, 100)
                .unwrap()
                .contains("before any surface")
        );
    }
}
