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

// e[i] for i < 32, with constant indices only: WGSL indexes an array *value* by a runtime
// index only through a function-local copy, which lavapipe keeps in memory per lane (32 stores
// per call, then a gather); here the 32 values stay in registers and a select tree on the bits
// of i picks one (7 vec4 selects, then a dynamic vector component).
fn energy_node(e: array<f32, 32>, i: u32) -> f32 {
    let b0 = (i & 4u) != 0u;
    let b1 = (i & 8u) != 0u;
    let b2 = (i & 16u) != 0u;
    let q0 = select(vec4<f32>(e[0], e[1], e[2], e[3]), vec4<f32>(e[4], e[5], e[6], e[7]), b0);
    let q1 = select(vec4<f32>(e[8], e[9], e[10], e[11]), vec4<f32>(e[12], e[13], e[14], e[15]), b0);
    let q2 = select(vec4<f32>(e[16], e[17], e[18], e[19]), vec4<f32>(e[20], e[21], e[22], e[23]), b0);
    let q3 = select(vec4<f32>(e[24], e[25], e[26], e[27]), vec4<f32>(e[28], e[29], e[30], e[31]), b0);
    let v = select(select(q0, q1, b1), select(q2, q3, b1), b2);
    return v[i & 3u];
}

// E(μ) by linear interpolation in √μ between nodes (μ clamped to [0, 1]).
fn energy_curve_eval(curve: EnergyCurve, mu: f32) -> f32 {
    let x = sqrt(clamp(mu, 0.0, 1.0)) * f32(ENERGY_NODES - 1u);
    let i = min(u32(x), ENERGY_NODES - 2u);
    let t = x - f32(i);
    return energy_node(curve.e, i) * (1.0 - t) + energy_node(curve.e, i + 1u) * t;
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
