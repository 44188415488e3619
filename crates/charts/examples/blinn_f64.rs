//! The Blinn–Phong CPU–GPU outlier of the failure chart against f64: prints the CPU's f32
//! Smith Λ(wo) of the worst probe (α = 0.0104, cos θo = 6.49·10⁻⁵) and the inputs for the f64
//! check (`python3` with mpmath, README "Charts"):
//! `cargo run --release -p specula-charts --example blinn_f64`.

use glam::Vec3;
use specula_brdf::microfacet::{DistributionKind, Microfacet};

fn main() {
    let alphas: Vec<f64> = (0..48)
        .map(|i| {
            let (a, b) = (1e-4f64.log10(), 2f64.log10());
            10f64.powf(a + (b - a) * (i as f64 + 0.5) / 48.0)
        })
        .collect();
    let alpha = alphas
        .iter()
        .copied()
        .min_by(|x, y| (x - 0.0104).abs().total_cmp(&(y - 0.0104).abs()))
        .unwrap_or(0.0104) as f32;
    let wo = Vec3::new(1.0, 0.0, 6.493816e-5);
    let wi = Vec3::new(-0.99885255, 0.00033084847, 0.047892343);
    let mf = Microfacet::new(DistributionKind::Blinn, alpha, alpha);
    println!(
        "alpha {alpha:e} wo {wo:?} wi {wi:?} lambda_o {:e} lambda_i {:e}",
        mf.lambda(wo),
        mf.lambda(wi)
    );
    if let Some((eta, k)) = specula_brdf::conductor::metal("Au") {
        println!("Au eta {eta:?} k {k:?}");
    }
}
