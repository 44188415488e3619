// Multiple-scattering energy compensation (Kulla & Conty 2017, "Revisiting Physically Based
// Shading at Imageworks", §"Energy compensation"; Turquin 2019).
// Twin: crates/brdf/src/multiscatter.rs
//
// f_ms(wo, wi) = F_ms (1 − E(μo)) (1 − E(μi)) / (π (1 − E_avg)),
// F_ms = F_avg² E_avg / (1 − F_avg (1 − E_avg)).
// The tables, directional_albedo and fresnel_average run on the CPU only: a material's
// EnergyCurve and F_ms arrive packed in GpuMaterial (crates/brdf/src/gpu_layout.rs).

#import common/math

// Number of μ nodes of an energy curve (node j at μ = (j/(N−1))², quadratic spacing that
// resolves the grazing drop of E).
const ENERGY_NODES: u32 = 32u;

// E(μ) at the μ nodes, and E_avg.
struct EnergyCurve {
    e: array<f32, 32>,
    e_avg: f32,
}

// E(μ) by linear interpolation in √μ between nodes (μ clamped to [0, 1]).
fn energy_curve_eval(curve: EnergyCurve, mu: f32) -> f32 {
    var e = curve.e;
    let x = sqrt(clamp(mu, 0.0, 1.0)) * f32(ENERGY_NODES - 1u);
    let i = min(u32(x), ENERGY_NODES - 2u);
    let t = x - f32(i);
    return e[i] * (1.0 - t) + e[i + 1u] * t;
}

// Kulla–Conty Fresnel colour of the multiple-scattering lobe.
fn f_ms(f_avg: vec3<f32>, e_avg: f32) -> vec3<f32> {
    return f_avg * f_avg * e_avg / (vec3<f32>(1.0) - f_avg * (1.0 - e_avg));
}

// The compensation lobe value (cosine excluded) for μo, μi > 0.
fn multiscatter_eval(curve: EnergyCurve, fms: vec3<f32>, mu_o: f32, mu_i: f32) -> vec3<f32> {
    let denom = PI * (1.0 - curve.e_avg);
    if denom <= 0.0 {
        return vec3<f32>(0.0);
    }
    return fms * ((1.0 - energy_curve_eval(curve, mu_o)) * (1.0 - energy_curve_eval(curve, mu_i)) / denom);
}
