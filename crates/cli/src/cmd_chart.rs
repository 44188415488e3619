//! `specula chart [--out DIR] [--quick] [--only PART,…]`: measures and writes every chart of
//! `specula_charts` (SVG, PNG and CSV) into DIR.

use anyhow::Context;
use std::path::PathBuf;

/// Arguments of `specula chart`.
#[derive(Debug, clap::Args)]
pub struct ChartArgs {
    /// Output directory.
    #[arg(long, default_value = "docs/charts")]
    pub out: PathBuf,
    /// Smoke run: coarse grids, few samples, no GPU parts (for CI).
    #[arg(long)]
    pub quick: bool,
    /// Only these parts (comma-separated): approx, samplers, failure, renderers, stability.
    #[arg(long, value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(specula_charts::PARTS))]
    pub only: Vec<String>,
}

/// Runs every measurement; prints one line per written file on stdout and progress on stderr.
pub fn run(args: &ChartArgs) -> anyhow::Result<bool> {
    let command = format!(
        "specula chart --out {}{}{}",
        args.out.display(),
        if args.quick { " --quick" } else { "" },
        if args.only.is_empty() {
            String::new()
        } else {
            format!(" --only {}", args.only.join(","))
        }
    );
    let opts = specula_charts::Options {
        out: args.out.clone(),
        quick: args.quick,
        command,
        only: args.only.clone(),
    };
    let summary = specula_charts::run(&opts, |line| eprintln!("{line}"))
        .with_context(|| format!("writing the charts to {}", args.out.display()))?;
    for f in &summary.files {
        println!("{}", f.display());
    }
    for s in &summary.skipped {
        eprintln!("skipped: {s}");
    }
    Ok(true)
}
