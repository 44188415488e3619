//! Prints the worst CPU–GPU probe of each failure-heatmap model at the full chart's grid
//! (48 × 48 cells, 12² samples, 6 probes per cell), without the f64 reference:
//! `cargo run --release -p specula-charts --example gpu_worst`.

fn main() {
    let ctx = match specula_gpu::GpuContext::new() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("gpu_worst: no GPU: {e}");
            std::process::exit(1);
        }
    };
    let s = specula_charts::failure::Settings {
        cells: 48,
        strata: 12,
        probes: 6,
        f64_reference: false,
    };
    for g in specula_charts::failure::measure(&s, Ok(&ctx)) {
        println!(
            "{}: {}",
            g.name,
            g.gpu_worst.as_deref().unwrap_or("(no difference)")
        );
    }
}
