//! Runs the conformance suite and writes the stability chart, like
//! `specula conformance --report docs/stability.svg`:
//! `cargo run -p specula-gpu --release --example conformance -- [cases] [svg path] [filter]`
//! (`filter` keeps the models whose name contains it).

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let cases = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(100_000);
    let path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "docs/stability.svg".to_string()),
    );
    let filter = args.next();
    let opts = specula_gpu::conformance::Options {
        cases,
        filter,
        ..Default::default()
    };
    let report = specula_gpu::conformance::run(&opts)?;
    print!("{}", report.table());
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    specula_gpu::chart::write_stability_svg(&report, &path)?;
    eprintln!("wrote {}", path.display());
    if !report.passed() {
        std::process::exit(1);
    }
    Ok(())
}
