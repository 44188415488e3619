//! CPU–GPU conformance on the available adapter (lavapipe here). Without an adapter the test
//! fails when a GPU is expected (`SPECULA_REQUIRE_GPU` or `CI` set; see `adapter/mod.rs`),
//! else it prints a `SKIPPED` line and returns.

mod adapter;

use specula_gpu::conformance::{Options, run_on};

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
    let Some(ctx) = adapter::context_for("conformance_all_models") else {
        return;
    };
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
