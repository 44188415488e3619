//! Shared by the editor's GPU tests (`live_view.rs`, `device_loss.rs`).

/// The adapter for a GPU test: `None` (skipped, with a line saying why) unless `CI` is set, or
/// when no adapter opens and `SPECULA_REQUIRE_GPU` is unset; with it set, a missing adapter
/// fails the test.
pub fn gpu_adapter() -> Option<wgpu::Adapter> {
    if std::env::var_os("CI").is_none() {
        eprintln!("skipped: GPU test (set CI=true)");
        return None;
    }
    match specula_gpu::GpuContext::new() {
        Ok(c) => Some(c.adapter),
        Err(e) if std::env::var_os("SPECULA_REQUIRE_GPU").is_none() => {
            eprintln!("skipped: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}
