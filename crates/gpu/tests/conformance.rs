//! CPU–GPU conformance on the available adapter (lavapipe here). Skips with a message when no
//! adapter exists, except under `CI=true`, where a missing adapter fails.

use specula_gpu::conformance::{Options, run_on};
use specula_gpu::{GpuContext, GpuError};

fn context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(ctx) => Some(ctx),
        Err(e @ GpuError::NoAdapter { .. }) => {
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!("CI=true but no GPU adapter: {e}");
            }
            eprintln!("skipping GPU conformance: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

fn cases() -> usize {
    std::env::var("SPECULA_CONFORMANCE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000)
}

/// Every model, enforced: each one must meet every tolerance (crates/gpu/README-stability.md
/// lists the formulation fixes that made them conform).
#[test]
fn conformance_all_models() {
    let Some(ctx) = context() else { return };
    let opts = Options {
        cases: cases(),
        ..Options::default()
    };
    let report = run_on(&ctx, &opts).expect("conformance run");
    println!("{}", report.table());
    assert_eq!(
        report.models.len(),
        specula_gpu::conformance::MODELS.len(),
        "every model runs"
    );
    assert!(report.passed(), "{}", report.table());
}
