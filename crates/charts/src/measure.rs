//! Measurement helpers shared by the charts: directions from μ = cos θ, stratified unit
//! squares, uniform hemisphere sampling and per-call timing.

use glam::{Vec2, Vec3};
use std::time::Instant;

/// The direction in the xz-plane with cos θ = `mu` (μ ∈ [0, 1]).
pub fn dir_from_mu(mu: f64) -> Vec3 {
    let s = (1.0 - mu * mu).max(0.0).sqrt();
    Vec3::new(s as f32, 0.0, mu as f32)
}

/// `n × n` jittered-stratified points of the unit square, with a lobe-choice number per point
/// (a third stratified coordinate, permuted), from a fixed seed. Points stay inside [0, 1).
pub fn stratified(n: usize, seed: u64) -> Vec<(f32, Vec2)> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut next = move || {
        // xorshift64*: enough for jitter (the strata carry the structure).
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
    };
    let total = n * n;
    let mut out = Vec::with_capacity(total);
    for i in 0..n {
        for j in 0..n {
            let u = Vec2::new(
                ((i as f32 + next()) / n as f32).min(1.0 - f32::EPSILON),
                ((j as f32 + next()) / n as f32).min(1.0 - f32::EPSILON),
            );
            out.push((0.0, u));
        }
    }
    // uc: a stratified third coordinate, assigned through a multiplicative permutation.
    let step = (total as f64 * 0.618_033_988_75) as usize | 1;
    for (k, point) in out.iter_mut().enumerate() {
        let slot = (k * step) % total;
        point.0 = ((slot as f32 + next()) / total as f32).min(1.0 - f32::EPSILON);
    }
    out
}

/// Uniform hemisphere sampling, pdf 1/(2π): z = u.x, φ = 2π u.y. (Measurement only: the
/// renderers never sample uniformly.)
pub fn square_to_uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = (2.0 * std::f32::consts::PI * u.y).sin_cos();
    Vec3::new(r * c, r * s, z)
}

/// Nanoseconds per call of `f` over `inputs`, the minimum of `reps` passes (the minimum is
/// the least disturbed by other load on the machine).
pub fn ns_per_call<T, R>(inputs: &[T], reps: usize, mut f: impl FnMut(&T) -> R) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        for x in inputs {
            std::hint::black_box(f(std::hint::black_box(x)));
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    best * 1e9 / inputs.len().max(1) as f64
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

/// Mean of the three channels.
pub fn avg(v: Vec3) -> f64 {
    (f64::from(v.x) + f64::from(v.y) + f64::from(v.z)) / 3.0
}
