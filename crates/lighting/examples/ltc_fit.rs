//! Fits the LTC tables (`crates/lighting/src/ltc.rs`) and writes `crates/lighting/src/ltc_table.rs`
//! (or the path given), printing per distribution the worst and median L1 error of the cells.
//!
//! ```sh
//! cargo run --release -p specula-lighting --example ltc_fit [-- OUT.rs]
//! ```

use specula_lighting::ltc::{
    LTC_DISTRIBUTIONS, LTC_SIZE, fit_table, node_alpha, node_mu, table_source,
};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/src/ltc_table.rs")));
    let t0 = Instant::now();
    let mut tables = Vec::new();
    for kind in LTC_DISTRIBUTIONS {
        let cells = fit_table(kind);
        let mut l1: Vec<(f64, usize)> = cells.iter().enumerate().map(|(k, c)| (c.l1, k)).collect();
        l1.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (worst, wk) = l1[l1.len() - 1];
        let at = |k: usize| (node_alpha(k / LTC_SIZE), node_mu(k % LTC_SIZE));
        println!(
            "{kind:?}: L1 median {:.4}, 90th {:.4}, worst {:.4} at (α, μ) = {:?}; α ≥ 0.01: worst {:.4}",
            l1[l1.len() / 2].0,
            l1[l1.len() * 9 / 10].0,
            worst,
            at(wk),
            cells
                .iter()
                .enumerate()
                .filter(|(k, _)| at(*k).0 >= 0.01)
                .map(|(_, c)| c.l1)
                .fold(0.0, f64::max),
        );
        for i in (0..LTC_SIZE).step_by(5) {
            let row: Vec<String> = (0..LTC_SIZE)
                .step_by(5)
                .map(|j| format!("{:.3}", cells[i * LTC_SIZE + j].l1))
                .collect();
            println!("  α {:.4}: {}", node_alpha(i), row.join(" "));
        }
        tables.push(cells);
    }
    specula_scene::atomic::write_bytes_atomic(&out, table_source(&tables).as_bytes())
        .map_err(|e| format!("{}: {e}", out.display()))?;
    println!(
        "wrote {} in {:.1} s",
        out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
