//! `specula` — the command-line front end: eval, bench, conformance (and, as they land, render).
//! Thin by design: argument parsing and printing; the logic lives in the library crates.

mod cmd_bench;
mod cmd_conformance;
mod cmd_eval;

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
    /// Evaluate BSDFs: JSON lines {"material", "wo", "wi"} on stdin → {"f", "pdf"} on stdout.
    Eval(cmd_eval::EvalArgs),
    /// Benchmarks (`specula bench brdf`).
    #[command(subcommand)]
    Bench(cmd_bench::BenchCommand),
    /// CPU–GPU conformance of every BSDF model.
    Conformance(cmd_conformance::ConformanceArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Eval(a) => cmd_eval::run(a),
        Command::Bench(b) => cmd_bench::run(b).map(|()| true),
        Command::Conformance(a) => cmd_conformance::run(a),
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
