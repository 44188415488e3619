//! `specula` — the command-line front end: render, eval, bench, conformance, chart.
//! Thin by design: argument parsing and printing; the logic lives in the library crates.

mod cmd_bench;
mod cmd_chart;
mod cmd_conformance;
mod cmd_eval;
mod cmd_render;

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
    /// Evaluate BSDFs: JSON lines {"material", "wo", "wi"} on stdin → {"f", "pdf"} on stdout.
    Eval(cmd_eval::EvalArgs),
    /// Benchmarks (`specula bench brdf`).
    #[command(subcommand)]
    Bench(cmd_bench::BenchCommand),
    /// CPU–GPU conformance of every BSDF model.
    Conformance(cmd_conformance::ConformanceArgs),
    /// Speed against accuracy: measure and write every chart (SVG, PNG, CSV) to docs/charts/.
    Chart(cmd_chart::ChartArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Render(a) => cmd_render::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Bench(b) => cmd_bench::run(b),
        Command::Conformance(a) => cmd_conformance::run(a),
        Command::Chart(a) => cmd_chart::run(a),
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
