//! Measurement helpers shared by the charts: directions from μ = cos θ, stratified unit
//! squares and per-call timing (re-exported from `specula_brdf::simplify`), uniform hemisphere
//! sampling and log spacing.

use glam::{Vec2, Vec3};

/// The quadrature and timing helpers live with the one error metric in the BRDF crate.
pub use specula_brdf::simplify::{avg, dir_from_mu, ns_per_call, stratified};

/// Uniform hemisphere sampling, pdf 1/(2π): z = u.x, φ = 2π u.y. (Measurement only: the
/// renderers never sample uniformly.)
pub fn square_to_uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = (2.0 * std::f32::consts::PI * u.y).sin_cos();
    Vec3::new(r * c, r * s, z)
}

/// `n` values from `lo` to `hi`, evenly spaced in log₁₀.
pub fn log_space(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}
