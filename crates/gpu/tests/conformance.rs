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
    for m in &report.models {
        // Every record of the full run (the random cases plus the sweep) and every record sent
        // to a specialised pipeline came back once, and at least one specialisation ran.
        assert!(m.cases >= opts.cases, "{}: {} records", m.name, m.cases);
        assert_eq!(
            m.compared,
            m.cases + m.specialized_records,
            "{}: records compared",
            m.name
        );
        assert_eq!(m.missing, 0, "{}: results missing", m.name);
        assert!(m.specializations >= 2, "{}: specialisations", m.name);
        // The tails are compared at all (the old rule compared values below 1e-4 absolutely).
        assert!(
            m.tail_values > 0 || m.name == "diffuse",
            "{}: no tail values",
            m.name
        );
    }
    assert!(report.passed(), "{}", report.table());
}
