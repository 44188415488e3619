//! Runs the conformance suite and prints its table:
//! `cargo run -p specula-gpu --release --example conformance -- [cases] [filter]`
//! (`filter` keeps the models whose name contains it). The stability chart is drawn by
//! `specula conformance --report docs/charts/stability.svg` (crate `specula-charts`).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let cases = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(100_000);
    let filter = args.next();
    let opts = specula_gpu::conformance::Options {
        cases,
        filter,
        ..Default::default()
    };
    let report = specula_gpu::conformance::run(&opts)?;
    print!("{}", report.table());
    if !report.passed() {
        std::process::exit(1);
    }
    Ok(())
}
