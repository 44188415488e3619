//! `specula conformance`: CPU–GPU conformance of every BSDF model (logic in
//! `specula_gpu::conformance`).

use anyhow::Context;
use std::path::PathBuf;

/// Arguments of `specula conformance`.
#[derive(Debug, clap::Args)]
pub struct ConformanceArgs {
    /// Random records per model (the stability sweep is added on top).
    #[arg(long, default_value_t = 100_000)]
    pub cases: usize,
    /// Write the stability heatmaps to this path (SVG, and PNG beside it), e.g.
    /// docs/charts/stability.svg.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Seed of the random records and materials.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Runs the suite, prints the table; `Ok(true)` when every tolerance holds.
pub fn run(args: &ConformanceArgs) -> anyhow::Result<bool> {
    let opts = specula_gpu::conformance::Options {
        cases: args.cases,
        seed: args.seed,
        ..Default::default()
    };
    let report =
        specula_gpu::conformance::run(&opts).context("running the CPU–GPU conformance suite")?;
    print!("{}", report.table());
    if let Some(path) = &args.report {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let foot = format!(
            "Measured {} · regenerate: specula conformance --cases {} --report {}",
            specula_charts::figure::utc_now(),
            args.cases,
            path.display()
        );
        let files = specula_charts::stability::write_stability(&report, path, &foot)
            .with_context(|| format!("writing the stability chart {}", path.display()))?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(report.passed())
}
