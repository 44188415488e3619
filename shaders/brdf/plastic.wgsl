// Plastic: a rough dielectric coating over a Lambertian base (Weidlich & Wilkie 2007 style
// coupling; Mitsuba 3 roughplastic). Twin: crates/brdf/src/plastic.rs
//
//   f = f_spec + f_diff
//   f_spec = F(wo·m) D G / (4 cos θo cos θi)
//   f_diff = ρ (1 − E(μo)) (1 − E(μi)) / (π η² (1 − ρ (1 − T_int))),  T_int = (1 − E_avg) / η²
// E(μ) is the coating's single-scattering albedo: F(μ) for a smooth coat, else integrated per
// material on the CPU (Plastic::new) and packed into GpuMaterial (E_avg too). Sampling picks the coating with probability
// E(μo) / (E(μo) + (1 − E(μo)) ρ̄), else the cosine-weighted hemisphere. Two-sided.

#import common/math
#import brdf/frame
#import brdf/fresnel
#import brdf/masking
#import brdf/microfacet
#import brdf/multiscatter
#import brdf/reflection
#import brdf/sample
#import brdf/sampling

struct Plastic {
    mf: Microfacet,
    masking: u32,
    fresnel: u32,
    eta: f32,
    reflectance: vec3<f32>,
    curve: EnergyCurve,
}

fn plastic_fresnel_at(b: Plastic, c: f32) -> f32 {
    return fresnel_dielectric_mode(b.fresnel, c, b.eta);
}

// E(μ), the coating's reflection albedo: exactly F(μ) for a smooth coat, else the curve.
fn plastic_coat_albedo(b: Plastic, mu: f32) -> f32 {
    if microfacet_effectively_smooth(b.mf) {
        return plastic_fresnel_at(b, mu);
    }
    return energy_curve_eval(b.curve, mu);
}

// Coating reflection for upper-hemisphere directions.
fn plastic_spec(b: Plastic, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let r = reflection_dg(b.mf, b.masking, wo, wi);
    if !r.valid {
        return 0.0;
    }
    return plastic_fresnel_at(b, dot3(wo, r.m)) * r.value;
}

// Diffuse lobe for upper-hemisphere directions.
fn plastic_diffuse(b: Plastic, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return vec3<f32>(0.0);
    }
    return plastic_diffuse_at(b, plastic_coat_albedo(b, wo.z), plastic_coat_albedo(b, wi.z));
}

// The diffuse lobe's factor q = ρ / (π (η² (1 − ρ) + ρ (1 − E_avg))) per channel, 0 where the
// denominator is 0 (no cancellation at ρ = 1, η ≫ 1). Twin: Rust plastic::diffuse_factor.
fn plastic_diffuse_factor(rho: vec3<f32>, eta: f32, e_avg: f32) -> vec3<f32> {
    let d = (vec3<f32>(1.0) - rho) * (eta * eta) + rho * (1.0 - e_avg);
    let q = rho / (PI * d);
    return select(vec3<f32>(0.0), q, d > vec3<f32>(0.0));
}

// The diffuse lobe from the coat albedos eo = E(μo), ei = E(μi).
fn plastic_diffuse_at(b: Plastic, eo: f32, ei: f32) -> vec3<f32> {
    return plastic_diffuse_factor(b.reflectance, b.eta, b.curve.e_avg) * ((1.0 - eo) * (1.0 - ei));
}

// Probability of sampling the coating at μo.
fn plastic_spec_prob(b: Plastic, mu_o: f32) -> f32 {
    return plastic_spec_prob_at(b, plastic_coat_albedo(b, mu_o));
}

// Probability of sampling the coating at coat albedo e = E(μo): e / (e + (1 − e) ρ̄), 1 where
// both vanish (Rust `spec_prob_lanes`).
fn plastic_spec_prob_at(b: Plastic, e: f32) -> f32 {
    let d = (1.0 - e) * (b.reflectance.x + b.reflectance.y + b.reflectance.z) / 3.0;
    if e + d > 0.0 {
        return e / (e + d);
    }
    return 1.0;
}

// The mixture's pdf for upper-hemisphere directions.
fn plastic_pdf_lobes(b: Plastic, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let ps = plastic_spec_prob(b, wo.z);
    var spec = 0.0;
    if !microfacet_effectively_smooth(b.mf) {
        spec = ps * reflection_pdf(b.mf, wo, wi);
    }
    return spec + (1.0 - ps) * cosine_hemisphere_pdf(wi.z);
}

// Upper-hemisphere forms; bsdf.wgsl makes them two-sided (Rust UpperBxdf).
fn plastic_eval_upper(b: Plastic, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    var spec = 0.0;
    if !microfacet_effectively_smooth(b.mf) {
        spec = plastic_spec(b, wo, wi);
    }
    return vec3<f32>(spec) + plastic_diffuse(b, wo, wi);
}

fn plastic_sample_upper(b: Plastic, wo_up: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    let ps = plastic_spec_prob(b, wo_up.z);
    let is_smooth = microfacet_effectively_smooth(b.mf);
    if uc < ps && is_smooth {
        let fr = plastic_fresnel_at(b, wo_up.z);
        let wi = vec3<f32>(-wo_up.x, -wo_up.y, wo_up.z);
        let f = vec3<f32>(fr / wi.z);
        return BsdfSample(wi, f, ps, vec3<f32>(fr / ps), FLAG_REFLECTION | FLAG_DELTA, true);
    }
    var wi: vec3<f32>;
    if uc < ps {
        let s = reflection_sample(b.mf, wo_up, u);
        if !s.valid {
            return sample_none();
        }
        wi = s.w;
    } else {
        wi = square_to_cosine_hemisphere(u);
    }
    if wi.z <= 0.0 {
        return sample_none();
    }
    var spec = 0.0;
    if !is_smooth {
        spec = plastic_spec(b, wo_up, wi);
    }
    let f = vec3<f32>(spec) + plastic_diffuse(b, wo_up, wi);
    let pdf = plastic_pdf_lobes(b, wo_up, wi);
    return sample_new(wi, f, pdf, FLAG_REFLECTION);
}

fn plastic_pdf_upper(b: Plastic, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    return plastic_pdf_lobes(b, wo, wi);
}

// Does the plastic run the fused kernel (Rust `PlasticLanes::new` is Some): a rough coat with
// exact Fresnel, Smith correlated masking and a distribution with the fused form.
fn plastic_has_fused(b: Plastic) -> bool {
    return b.masking == MASKING_SMITH_CORRELATED && b.fresnel == FRESNEL_EXACT
        && microfacet_has_fused(b.mf);
}

// f (xyz) and pdf (w) for upper-hemisphere directions, together (twin of Rust
// `RoughPlastic::eval_pdf`):
//   f   = F(wo·m) D/Vd + f_diff,   pdf = P D/Pd + (1 − P) cos θi/π,   P = plastic_spec_prob
// with D/Vd, D/Pd and wo·m from reflection_fused (one D, one Λ(wo) for both), E(μo) looked up
// once for f_diff and P. Where the kernel does not apply: eval and pdf separately.
fn plastic_eval_pdf_upper(b: Plastic, wo: vec3<f32>, wi: vec3<f32>) -> vec4<f32> {
    if !plastic_has_fused(b) {
        return vec4<f32>(plastic_eval_upper(b, wo, wi), plastic_pdf_upper(b, wo, wi));
    }
    let r = reflection_fused(b.mf, wo, wi);
    if !r.valid {
        return vec4<f32>(0.0);
    }
    let spec = fresnel_dielectric(reflection_cos(r), b.eta) * r.dv;
    let eo = energy_curve_eval(b.curve, wo.z);
    let f = vec3<f32>(spec) + plastic_diffuse_at(b, eo, energy_curve_eval(b.curve, wi.z));
    let ps = plastic_spec_prob_at(b, eo);
    return vec4<f32>(f, ps * r.pdf + (1.0 - ps) * cosine_hemisphere_pdf(wi.z));
}
