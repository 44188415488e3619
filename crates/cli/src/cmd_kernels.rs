//! `specula bench kernels [--width W] [--height H] [--spp N] [--frames N] [--rounds N]
//! [--csv FILE]`: each renderer's pipeline specialised to the scene against the generic
//! all-features pipeline on the bundled scenes, same run (`specula_charts::kernels` says what
//! is timed). One table row per (scene, renderer); `--csv` also writes the rows.

use anyhow::Context;
use specula_gpu::GpuContext;

#[derive(Debug, clap::Args)]
pub struct KernelsArgs {
    #[arg(long, default_value_t = 160)]
    pub width: u32,
    #[arg(long, default_value_t = 120)]
    pub height: u32,
    /// Path tracer samples per pixel per round.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub spp: u32,
    /// Raster frames per round.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub frames: u32,
    /// Alternating A/B rounds (each figure is the best round).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub rounds: u32,
    /// Also write the rows as CSV.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
}

/// `specula bench kernels`.
pub fn run(args: &KernelsArgs) -> anyhow::Result<bool> {
    if args.width == 0 || args.height == 0 {
        anyhow::bail!("--width and --height must be at least 1");
    }
    let ctx = GpuContext::new().context("creating the GPU device")?;
    println!(
        "{}×{}, path tracer {} spp (depth 8, MIS), raster {} frames, best of {} A/B rounds; adapter {}; MESA_SHADER_CACHE_DISABLE={}",
        args.width,
        args.height,
        args.spp,
        args.frames,
        args.rounds,
        ctx.describe(),
        std::env::var("MESA_SHADER_CACHE_DISABLE").unwrap_or_else(|_| "(unset)".into())
    );
    println!(
        "{:<9} {:<11} {:>12} {:>12} {:>11} {:>11} {:>8}",
        "scene", "renderer", "compile spec", "compile gen", "spec", "generic", "speed-up"
    );
    let rows = specula_charts::kernels::measure(
        &ctx,
        &specula_charts::renderers::SCENES,
        &specula_charts::kernels::Settings {
            width: args.width,
            height: args.height,
            spp: args.spp,
            frames: args.frames,
            rounds: args.rounds,
        },
        |r| {
            println!(
                "{:<9} {:<11} {:>10.2} s {:>10.2} s {:>11.3} {:>11.3} {:>7.2}×  ({}; {})",
                r.scene,
                r.renderer,
                r.compile_specialised_s,
                r.compile_generic_s,
                r.rate_specialised,
                r.rate_generic,
                r.speedup(),
                r.unit,
                r.spec
            );
        },
    )?;
    if let Some(path) = &args.csv {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .context("--csv needs a file name")?;
        specula_charts::kernels::csv(&rows)
            .save(dir.unwrap_or(std::path::Path::new(".")), stem)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(true)
}
