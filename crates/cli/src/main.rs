//! `specula` — the command-line front end: render, raster, eval, bench, conformance, chart,
//! simplify.
//! Thin by design: argument parsing and printing; the logic lives in the library crates.

mod cmd_bench;
mod cmd_chart;
mod cmd_conformance;
mod cmd_eval;
mod cmd_kernels;
mod cmd_raster;
mod cmd_render;
mod cmd_simplify;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "specula",
    version,
    about = "Specula: a physically based material lab"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Path-trace a glTF scene headless (default: the bundled material showcase).
    Render(cmd_render::RenderArgs),
    /// Rasterize a glTF scene headless (same scene, materials and defaults as `render`).
    Raster(cmd_raster::RasterArgs),
    /// Evaluate BSDFs: JSON lines {"material", "wo", "wi"} on stdin → {"f", "pdf"} on stdout.
    Eval(cmd_eval::EvalArgs),
    /// Benchmarks (`specula bench brdf`).
    #[command(subcommand)]
    Bench(cmd_bench::BenchCommand),
    /// CPU–GPU conformance of every BSDF model.
    Conformance(cmd_conformance::ConformanceArgs),
    /// Speed against accuracy: measure and write every chart (SVG, PNG, CSV) to docs/charts/.
    Chart(cmd_chart::ChartArgs),
    /// Replace each material by the cheapest model within TOL; print each decision, its error
    /// and the CPU speed gained.
    Simplify(cmd_simplify::SimplifyArgs),
}

fn main() -> ExitCode {
    let (key, value) = specula_gpu::device::HEADLESS_ENV;
    if specula_gpu::device::headless_env_wanted() {
        // SAFETY: the first statement of `main`: no other thread exists yet, so nothing can
        // read the environment concurrently (the only hazard of `set_var`).
        #[expect(
            unsafe_code,
            reason = "keeps Mesa's device-select layer (Wayland/X connection) out of a headless process"
        )]
        unsafe {
            std::env::set_var(key, value);
        }
    }
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Render(a) => cmd_render::run(a),
        Command::Raster(a) => cmd_raster::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Bench(b) => cmd_bench::run(b),
        Command::Conformance(a) => cmd_conformance::run(a),
        Command::Chart(a) => cmd_chart::run(a),
        Command::Simplify(a) => cmd_simplify::run(a),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("specula: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
