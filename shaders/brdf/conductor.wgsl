// Smooth and rough conductors. Twin: crates/brdf/src/conductor.rs
//
// Rough: f = F(wo·m) D(m) G(wo, wi) / (4 cos θo cos θi) (Torrance & Sparrow 1967; Cook &
// Torrance 1982; Walter et al. 2007 eq. 20), sampled through the distribution's sampler.
// Smooth (max α < SMOOTH_ALPHA): a delta mirror with weight F(cos θo). Optional Kulla–Conty
// compensation: a mixture sampled with probability 1 − E(μo) from the cosine-weighted
// hemisphere. Two-sided. The metal presets stay on the CPU (they arrive as η, k).

#import brdf/frame
#import brdf/fresnel
#import brdf/microfacet
#import brdf/multiscatter
#import brdf/reflection
#import brdf/sample
#import brdf/sampling

// How a conductor computes F: `mode` is a FRESNEL_* tag (Exact uses eta/k, Schlick uses f0).
struct ConductorFresnel {
    mode: u32,
    eta: vec3<f32>,
    k: vec3<f32>,
    f0: vec3<f32>,
}

// F at incidence cosine c.
fn conductor_fresnel_eval(cf: ConductorFresnel, c: f32) -> vec3<f32> {
    switch cf.mode {
        case FRESNEL_EXACT: {
            return fresnel_conductor(c, cf.eta, cf.k);
        }
        case FRESNEL_SCHLICK: {
            return fresnel_schlick(cf.f0, c);
        }
        default: {
            return vec3<f32>(1.0);
        }
    }
}

// Energy compensation data (Rust's Compensation); `enabled` stands for Option::Some.
struct Compensation {
    enabled: bool,
    curve: EnergyCurve,
    fms: vec3<f32>,
}

struct Conductor {
    mf: Microfacet,
    masking: u32,
    fresnel: ConductorFresnel,
    ms: Compensation,
}

// Probability of sampling the compensation lobe at μo.
fn conductor_ms_prob(b: Conductor, mu_o: f32) -> f32 {
    if b.ms.enabled {
        return clamp(1.0 - energy_curve_eval(b.ms.curve, mu_o), 0.0, 1.0);
    }
    return 0.0;
}

// The rough lobes (specular + compensation) for upper-hemisphere directions.
fn conductor_eval_lobes(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let r = reflection_dg(b.mf, b.masking, wo, wi);
    if !r.valid {
        return vec3<f32>(0.0);
    }
    var f = conductor_fresnel_eval(b.fresnel, dot3(wo, r.m)) * r.value;
    if b.ms.enabled {
        f += multiscatter_eval(b.ms.curve, b.ms.fms, wo.z, wi.z);
    }
    return f;
}

// The rough lobes' pdf for upper-hemisphere directions.
fn conductor_pdf_lobes(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let p = conductor_ms_prob(b, wo.z);
    let spec = reflection_pdf(b.mf, wo, wi);
    if p > 0.0 {
        return (1.0 - p) * spec + p * cosine_hemisphere_pdf(wi.z);
    }
    return spec;
}

// Upper-hemisphere forms; bsdf.wgsl makes them two-sided (Rust UpperBxdf).
fn conductor_eval_upper(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if microfacet_effectively_smooth(b.mf) {
        return vec3<f32>(0.0);
    }
    return conductor_eval_lobes(b, wo, wi);
}

fn conductor_sample_upper(b: Conductor, wo_up: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    if microfacet_effectively_smooth(b.mf) {
        let wi = vec3<f32>(-wo_up.x, -wo_up.y, wo_up.z);
        let fr = conductor_fresnel_eval(b.fresnel, wo_up.z);
        return BsdfSample(wi, fr / wo_up.z, 1.0, fr, FLAG_REFLECTION | FLAG_DELTA, true);
    }
    let p = conductor_ms_prob(b, wo_up.z);
    var wi: vec3<f32>;
    if uc < p {
        wi = square_to_cosine_hemisphere(u);
    } else {
        let s = reflection_sample(b.mf, wo_up, u);
        if !s.valid {
            return sample_none();
        }
        wi = s.w;
    }
    if wi.z <= 0.0 {
        return sample_none();
    }
    let f = conductor_eval_lobes(b, wo_up, wi);
    let pdf = conductor_pdf_lobes(b, wo_up, wi);
    return sample_new(wi, f, pdf, FLAG_REFLECTION);
}

fn conductor_pdf_upper(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    if microfacet_effectively_smooth(b.mf) {
        return 0.0;
    }
    return conductor_pdf_lobes(b, wo, wi);
}
