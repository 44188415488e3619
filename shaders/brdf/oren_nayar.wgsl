// The full Oren–Nayar model (Oren & Nayar 1994, "Generalization of Lambert's Reflectance
// Model", eqs. 27–30: all three C terms and the interreflection term L2). Two-sided.
// Twin: crates/brdf/src/oren_nayar.rs
//
// α = max(θi, θo), β = min(θi, θo); tan β and tan((α+β)/2) = (sin α + sin β)/(cos α + cos β)
// are sin/cos ratios with the cosine floored at COS_FLOOR; cos Δφ = (wo·wi)_xy/(sin θo sin θi),
// 0 when either sine is 0. For cos Δφ < 0, C2's sin α − (2β/π)³ is formed without
// cancellation at grazing as (1 − b)(1 + b + b²) − cos²α/(1 + sin α), b = 2β/π; and
// 1 − |cos Δφ| as sin²Δφ/(1 + |cos Δφ|).

#import common/math
#import brdf/frame
#import brdf/sample
#import brdf/sampling
#import brdf/special

// `scale` is the per-channel energy scale of OrenNayar::new (1 / max(1, max albedo)), computed
// on the CPU by quadrature and packed into GpuMaterial.
struct OrenNayar {
    reflectance: vec3<f32>,
    sigma: f32,
    scale: vec3<f32>,
}

// Cosine floor that keeps tan β and tan((α+β)/2) finite at grazing.
const COS_FLOOR: f32 = 1e-7;

// f for both directions in the upper hemisphere.
fn oren_nayar_eval_lobes(b: OrenNayar, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let s2 = b.sigma * b.sigma;
    let c1 = 1.0 - 0.5 * s2 / (s2 + 0.33);
    let k2 = 0.45 * s2 / (s2 + 0.09);
    let k3 = 0.125 * s2 / (s2 + 0.09);
    let k_l2 = 0.17 * s2 / (s2 + 0.13);

    let sin_o = sqrt(sin2_theta(wo));
    let sin_i = sqrt(sin2_theta(wi));
    let cos_o = max(wo.z, 0.0);
    let cos_i = max(wi.z, 0.0);
    let theta_o = atan2_accurate(sin_o, cos_o);
    let theta_i = atan2_accurate(sin_i, cos_i);
    var cos_dphi = 0.0;
    if sin_o > 0.0 && sin_i > 0.0 {
        cos_dphi = clamp((wo.x * wi.x + wo.y * wi.y) / (sin_o * sin_i), -1.0, 1.0);
    }
    // 1 − |cos Δφ| = sin²Δφ/(1 + |cos Δφ|), sin Δφ = (wo × wi)_z/(sin θo sin θi) (see the twin).
    var one_minus_abs_cos = 1.0;
    if sin_o > 0.0 && sin_i > 0.0 {
        let sin_dphi = (wo.x * wi.y - wo.y * wi.x) / (sin_o * sin_i);
        one_minus_abs_cos = min(sin_dphi * sin_dphi / (1.0 + abs(cos_dphi)), 1.0);
    }
    var alpha = theta_o;
    var beta = theta_i;
    var sin_a = sin_o;
    var sin_b = sin_i;
    var cos_a = cos_o;
    var cos_b = cos_i;
    // α/β decided on the exact cosines, not the rounded angles (see the twin).
    if cos_i < cos_o {
        alpha = theta_i;
        beta = theta_o;
        sin_a = sin_i;
        sin_b = sin_o;
        cos_a = cos_i;
        cos_b = cos_o;
    }
    let tan_beta = sin_b / max(cos_b, COS_FLOOR);
    let tan_half = (sin_a + sin_b) / max(cos_a + cos_b, COS_FLOOR);
    let two_beta_pi = FRAC_2_PI * beta;
    var c2: f32;
    if cos_dphi >= 0.0 {
        c2 = k2 * sin_a;
    } else {
        // sin α − b³ (b = 2β/π) without cancellation at grazing (see the twin):
        // (1 − b)(1 + b + b²) − cos²α/(1 + sin α), 1 − b = (2/π)·atan2(cos β, sin β).
        let one_minus_b = FRAC_2_PI * atan2_accurate(cos_b, sin_b);
        c2 = k2 * (one_minus_b * (1.0 + two_beta_pi + two_beta_pi * two_beta_pi)
            - cos_a * cos_a / (1.0 + sin_a));
    }
    let ab = 4.0 * alpha * beta * FRAC_1_PI * FRAC_1_PI;
    let c3 = k3 * ab * ab;
    let l1 = c1 + cos_dphi * c2 * tan_beta + one_minus_abs_cos * c3 * tan_half;
    let l2 = k_l2 * (1.0 - cos_dphi * two_beta_pi * two_beta_pi);
    let rho = b.reflectance;
    return (rho * max(l1, 0.0) + rho * rho * max(l2, 0.0)) * b.scale * FRAC_1_PI;
}

// Upper-hemisphere forms; bsdf.wgsl makes them two-sided (Rust UpperBxdf).
fn oren_nayar_eval_upper(b: OrenNayar, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    return oren_nayar_eval_lobes(b, wo, wi);
}

fn oren_nayar_sample_upper(b: OrenNayar, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    let wi = square_to_cosine_hemisphere(u);
    if wi.z == 0.0 {
        return sample_none();
    }
    let f = oren_nayar_eval_lobes(b, wo, wi);
    let pdf = cosine_hemisphere_pdf(wi.z);
    // weight = f |cos| / (|cos|/π) = π f.
    return BsdfSample(wi, f, pdf, f * PI, FLAG_REFLECTION, true);
}

fn oren_nayar_pdf_upper(b: OrenNayar, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    return cosine_hemisphere_pdf(wi.z);
}
