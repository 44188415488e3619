//! `specula raster [SCENE]`: the GPU rasterizer (`specula_gpu::raster`) to an EXR or PNG, and
//! with `--frames N` a frame-time measurement (mean and p95 over N frames after one warm-up
//! frame, which lavapipe spends compiling the pipelines).
//!
//! The output follows `specula render`: EXR is linear float RGB, PNG the shared display
//! transform (exposure, `--tonemap`, sRGB), written to a temporary name and renamed.
//! Without `--frames` the image goes to `--out` (default `raster.png`); with `--frames` only
//! when `--out` is given. `--json` prints one line
//! `{"mean_ms": …, "p95_ms": …, "cpu_ms": …, "width": …, "height": …, "adapter": …}`
//! (`cpu_ms`: the process's CPU time per frame, summed over its threads — lavapipe's
//! rasteriser threads included — a figure that other load on the machine does not inflate;
//! null where `/proc` has no per-thread `schedstat`; with `--passes` also
//! `"passes": {"depth pre-pass": …, "main": …, …}`, each pass's mean GPU time from timestamp
//! queries).
//!
//! The NaN guard: when the first frame has pixels whose shaded value was not finite, a
//! `warning:` line names their count, the first pixel and its material (stderr).

use crate::cmd_render::{TonemapArg, load_scene, resolution, scene_path};
use anyhow::{Context, bail};
use specula_gpu::GpuContext;
use specula_gpu::output::{Display, check_output, write_pixels};
use specula_gpu::raster::{RasterSettings, Rasterizer};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RasterArgs {
    /// glTF scene (.gltf/.glb); default: the bundled assets/showcase.gltf.
    pub scene: Option<PathBuf>,
    /// Image width [default: height × the camera's aspect ratio, else 320].
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height [default: 240].
    #[arg(long)]
    pub height: Option<u32>,
    /// Environment: an .exr/.hdr equirectangular map or a constant `r,g,b` (overrides the
    /// scene's).
    #[arg(long, value_name = "FILE|r,g,b")]
    pub env: Option<String>,
    /// Exposure in stops for the PNG (the EXR stays linear and unscaled).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Output image: .exr (linear float RGB) or .png (display transform) [default: raster.png
    /// without --frames].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Render N frames and print the mean and p95 frame time.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: Option<u32>,
    /// Print the frame times as one JSON line.
    #[arg(long, requires = "frames")]
    pub json: bool,
    /// PNG display curve after the exposure.
    #[arg(long, value_enum, default_value_t = TonemapArg::Filmic)]
    pub tonemap: TonemapArg,
    /// Replace each material by the cheapest model within TOL (`specula simplify`).
    #[arg(long, value_name = "TOL", allow_negative_numbers = true)]
    pub simplify: Option<f64>,
    /// Multisampling: 1 or 4 samples per pixel.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=4))]
    pub msaa: u32,
    /// Shadow-map resolution (0 disables shadows).
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(0..=8192))]
    pub shadow_size: u32,
    /// FXAA post-process anti-aliasing (with `--msaa 1`, the cheap alternative to 4× MSAA).
    #[arg(long)]
    pub fxaa: bool,
    /// Turn off image-based lighting (for A/B frame-time measurements).
    #[arg(long)]
    pub no_ibl: bool,
    /// Turn off the depth pre-pass (for A/B frame-time measurements).
    #[arg(long)]
    pub no_prepass: bool,
    /// Draw in the index buffer's order instead of front to back (for A/B measurements).
    #[arg(long)]
    pub no_sort: bool,
    /// Shade at this fraction of the resolution and scale the image up (bilinear), in (0, 1].
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub render_scale: f32,
    /// The editor's interactive settings (`RasterSettings::interactive`: 1× MSAA, no FXAA,
    /// its render scale), overriding --msaa, --fxaa and --render-scale.
    #[arg(long)]
    pub interactive: bool,
    /// With --frames: per-pass GPU times (timestamp queries), mean over the frames; with
    /// --json a `"passes"` object of milliseconds.
    #[arg(long, requires = "frames")]
    pub passes: bool,
    /// Also render the reference still frame (4× MSAA, full resolution, no FXAA) and print
    /// the RMS difference of c/(1 + c) against it (`"rms_vs_msaa4"` with --json).
    #[arg(long)]
    pub reference_error: bool,
}

/// CPU time of this process so far, summed over its threads (`/proc/self/task/*/schedstat`,
/// first field: nanoseconds on a CPU), or `None` where that is not available.
fn process_cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

/// Mean and 95th percentile (nearest rank) of frame times in milliseconds.
pub fn frame_stats(ms: &[f64]) -> (f64, f64) {
    if ms.is_empty() {
        return (0.0, 0.0);
    }
    let mean = ms.iter().sum::<f64>() / ms.len() as f64;
    let mut sorted = ms.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((0.95 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    (mean, sorted[rank - 1])
}

/// `specula raster`.
pub fn run(args: &RasterArgs) -> anyhow::Result<bool> {
    let path = scene_path(args.scene.as_deref());
    let out = match (&args.out, args.frames) {
        (Some(o), _) => Some(o.clone()),
        (None, None) => Some(PathBuf::from("raster.png")),
        (None, Some(_)) => None,
    };
    let format = out.as_deref().map(check_output).transpose()?;
    if args.width == Some(0) || args.height == Some(0) {
        bail!("--width and --height must be at least 1");
    }
    if !matches!(args.msaa, 1 | 4) {
        bail!("--msaa {}: allowed values are 1 and 4", args.msaa);
    }
    crate::cmd_render::check_exposure(args.exposure)?;
    if !(args.render_scale > 0.0 && args.render_scale <= 1.0) {
        bail!(
            "--render-scale {}: allowed values are in (0, 1]",
            args.render_scale
        );
    }
    let mut scene = load_scene(&path, args.env.as_deref())?;
    crate::cmd_simplify::apply(&mut scene, args.simplify)?;
    let (width, height) = resolution(args.width, args.height, scene.camera.aspect);
    let settings = RasterSettings {
        width,
        height,
        exposure: args.exposure,
        tonemap: args.tonemap.into(),
        msaa: args.msaa,
        fxaa: args.fxaa,
        shadow_size: args.shadow_size,
        ibl: !args.no_ibl,
        depth_prepass: !args.no_prepass,
        front_to_back: !args.no_sort,
        render_scale: args.render_scale,
        ..RasterSettings::default()
    };
    let settings = if args.interactive {
        settings.interactive()
    } else {
        settings
    };
    let ctx = GpuContext::new().context("creating the GPU device")?;
    let mut raster = Rasterizer::new(&ctx, &scene, settings)
        .with_context(|| format!("{}: preparing the rasterizer", path.display()))?;
    drop(scene);
    let image = raster.render_hdr(&ctx).context("rendering")?;
    let bad = image.non_finite;
    if bad.count > 0 {
        let (x, y) = bad.first_pixel.unwrap_or_default();
        let material = bad
            .first_material
            .map_or_else(|| "unknown".to_string(), |m| m.to_string());
        eprintln!(
            "warning: {}: {} pixel(s) shaded to a non-finite value (drawn black); first at ({x}, {y}), material {material}",
            path.display(),
            bad.count
        );
    }
    let reference_rms = if args.reference_error {
        let s = *raster.settings();
        raster.set_quality(&ctx, 4, false, 1.0)?;
        let reference = raster.render_hdr(&ctx).context("rendering the reference")?;
        raster.set_quality(&ctx, s.msaa, s.fxaa, s.render_scale)?;
        let rms = image
            .display_rms(&reference)
            .context("the reference has another size")?;
        if !args.json {
            println!("RMS of c/(1 + c) against 4× MSAA at full resolution: {rms:.5}");
        }
        Some(rms)
    } else {
        None
    };
    if let (Some(out), Some(format)) = (&out, format) {
        let display = Display {
            exposure: args.exposure,
            tonemap: args.tonemap.into(),
        };
        write_pixels(
            &image.pixels,
            (image.width, image.height),
            out,
            format,
            display,
        )?;
        if !args.json {
            println!("wrote {}", out.display());
        }
    }
    match args.frames {
        Some(n) => {
            let mut ms = Vec::with_capacity(n as usize);
            let timing = args.passes && raster.set_pass_timing(&ctx, true);
            if args.passes && !timing {
                bail!("--passes: the device has no timestamp queries");
            }
            let mut passes: Vec<(&'static str, f64)> = Vec::new();
            let cpu0 = process_cpu_seconds();
            for _ in 0..n {
                ms.push(
                    raster
                        .render_frame(&ctx)
                        .context("rendering")?
                        .as_secs_f64()
                        * 1e3,
                );
                for &(label, d) in raster.pass_times() {
                    let ms = d.as_secs_f64() * 1e3 / f64::from(n);
                    match passes.iter_mut().find(|(l, _)| *l == label) {
                        Some((_, sum)) => *sum += ms,
                        None => passes.push((label, ms)),
                    }
                }
            }
            let (mean, p95) = frame_stats(&ms);
            let cpu_ms = cpu0
                .zip(process_cpu_seconds())
                .map(|(a, b)| (b - a) * 1e3 / f64::from(n));
            if args.json {
                let mut line = serde_json::json!({
                    "mean_ms": mean,
                    "p95_ms": p95,
                    "cpu_ms": cpu_ms,
                    "width": width,
                    "height": height,
                    "adapter": ctx.describe(),
                });
                if let Some(rms) = reference_rms {
                    line["rms_vs_msaa4"] = serde_json::json!(rms);
                }
                if timing {
                    let p: serde_json::Map<String, serde_json::Value> = passes
                        .iter()
                        .map(|(l, ms)| ((*l).to_string(), serde_json::json!(ms)))
                        .collect();
                    line["passes"] = serde_json::Value::Object(p);
                }
                println!("{line}");
            } else {
                let cpu = cpu_ms.map_or_else(String::new, |c| format!(", CPU {c:.1} ms/frame"));
                println!(
                    "{width}×{height}, {n} frames: mean {mean:.2} ms ({:.1} fps), p95 {p95:.2} ms{cpu}, adapter {}",
                    1e3 / mean.max(1e-9),
                    ctx.describe()
                );
                for (label, ms) in &passes {
                    println!("  {label}: {ms:.2} ms (GPU timestamps, mean)");
                }
            }
        }
        None => println!(
            "{width}×{height}, first frame {:.2} ms (pipeline compile included), adapter {}",
            raster.last_frame_time().as_secs_f64() * 1e3,
            ctx.describe()
        ),
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p95_is_nearest_rank() {
        let ms: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(frame_stats(&ms), (50.5, 95.0));
        assert_eq!(frame_stats(&[3.0]), (3.0, 3.0));
        assert_eq!(frame_stats(&[]), (0.0, 0.0));
    }
}
