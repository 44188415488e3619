//! The GPU device of the GPU test binaries, and when a missing adapter is a failure.
//!
//! A GPU is *expected* when `SPECULA_REQUIRE_GPU` is set to anything but `""`/`0`, or when `CI`
//! is set at all (to any value but `""`, `0` or `false`: GitHub and GitLab set `true`, others
//! `1`). `.ci/run` sets `SPECULA_REQUIRE_GPU=1`. Then a missing adapter panics, so the test
//! fails instead of reporting "ok" having run nothing. Otherwise (a developer machine without
//! lavapipe) the test returns early and says so on stderr with a `SKIPPED` line that names it;
//! `cargo test -- --nocapture` shows the line.

use specula_gpu::{GpuContext, GpuError};

/// True when an env var is set to a value that does not mean "off".
fn flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| !matches!(v.trim(), "" | "0" | "false" | "FALSE"))
}

/// True when the environment says a GPU adapter must exist (see the module doc).
pub fn gpu_expected() -> bool {
    flag("SPECULA_REQUIRE_GPU") || flag("CI")
}

/// The device, or `None` (after a `SKIPPED` line) when no adapter exists and none is expected.
/// `what` names the test in the skip line.
pub fn context_for(what: &str) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(ctx) => Some(ctx),
        Err(e @ GpuError::NoAdapter { .. }) => {
            assert!(
                !gpu_expected(),
                "a GPU adapter is required (SPECULA_REQUIRE_GPU or CI is set) but none was found: {e}"
            );
            eprintln!(
                "SKIPPED {what}: no GPU adapter ({e}); set SPECULA_REQUIRE_GPU=1 to fail instead"
            );
            None
        }
        Err(e) => panic!("{e}"),
    }
}
