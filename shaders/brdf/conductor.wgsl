// Smooth and rough conductors. Twin: crates/brdf/src/conductor.rs
//
// Rough: f = F(wo·m) D(m) G(wo, wi) / (4 cos θo cos θi) (Torrance & Sparrow 1967; Cook &
// Torrance 1982; Walter et al. 2007 eq. 20), sampled through the distribution's sampler.
// Smooth (max α < SMOOTH_ALPHA): a delta mirror with weight F(cos θo). Optional Kulla–Conty
// compensation: a mixture sampled with probability 1 − E(μo) from the cosine-weighted
// hemisphere. Two-sided. The metal presets stay on the CPU (they arrive as η, k).

#import brdf/frame
#import brdf/fresnel
#import brdf/masking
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

// F at the squared cosine c2 = max(cos θ, 0)² in the fused kernel's form (Rust
// `FresnelConsts::eval_cos2`): the exact F in real arithmetic from c²
// (fresnel_conductor_real_c2), Schlick (from √c2), or 1.
fn conductor_fresnel_fused(cf: ConductorFresnel, c2: f32) -> vec3<f32> {
    switch cf.mode {
        case FRESNEL_EXACT: {
            let r = conductor_fresnel_consts(cf.eta.x, cf.k.x);
            let g = conductor_fresnel_consts(cf.eta.y, cf.k.y);
            let b = conductor_fresnel_consts(cf.eta.z, cf.k.z);
            return vec3<f32>(
                fresnel_conductor_real_c2(c2, r.x, r.y),
                fresnel_conductor_real_c2(c2, g.x, g.y),
                fresnel_conductor_real_c2(c2, b.x, b.y),
            );
        }
        case FRESNEL_SCHLICK: {
            let m = clamp(1.0 - sqrt(clamp(c2, 0.0, 1.0)), 0.0, 1.0);
            let m2 = m * m;
            let w = m2 * m2 * m;
            return cf.f0 + (vec3<f32>(1.0) - cf.f0) * w;
        }
        default: {
            return vec3<f32>(1.0);
        }
    }
}

// Does the conductor's specular lobe run the fused kernel (Rust `ConductorLanes::new` is Some)?
fn conductor_has_fused(b: Conductor) -> bool {
    return b.masking == MASKING_SMITH_CORRELATED && microfacet_has_fused(b.mf);
}

// f (xyz) and pdf (w) of the specular lobe, fused where the conductor has the kernel (twin of
// Rust `RoughConductor::eval_pdf`: f = F(wo·m) D/Vd, pdf = D/Pd, see reflection_fused), else
// reflection_dg with the exact complex F and reflection_pdf.
fn conductor_spec_eval_pdf(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> vec4<f32> {
    if conductor_has_fused(b) {
        let r = reflection_fused(b.mf, wo, wi);
        if !r.valid {
            return vec4<f32>(0.0);
        }
        return vec4<f32>(conductor_fresnel_fused(b.fresnel, reflection_cos2_front(r)) * r.dv, r.pdf);
    }
    let r = reflection_dg(b.mf, b.masking, wo, wi);
    if !r.valid {
        return vec4<f32>(0.0);
    }
    let f = conductor_fresnel_eval(b.fresnel, dot3(wo, r.m)) * r.value;
    return vec4<f32>(f, reflection_pdf(b.mf, wo, wi));
}

// f (xyz) and pdf (w) of the rough lobes (specular + compensation) for upper-hemisphere
// directions, computed together (Rust `Conductor::lobes_eval_pdf`).
fn conductor_lobes_eval_pdf(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> vec4<f32> {
    let s = conductor_spec_eval_pdf(b, wo, wi);
    if !b.ms.enabled {
        return s;
    }
    let f = s.xyz + multiscatter_eval(b.ms.curve, b.ms.fms, wo.z, wi.z);
    let p = conductor_ms_prob(b, wo.z);
    var pdf = s.w;
    if p > 0.0 {
        pdf = (1.0 - p) * s.w + p * cosine_hemisphere_pdf(wi.z);
    }
    return vec4<f32>(f, pdf);
}

// Upper-hemisphere forms; bsdf.wgsl makes them two-sided (Rust UpperBxdf). f (xyz), pdf (w).
fn conductor_eval_pdf_upper(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> vec4<f32> {
    if microfacet_effectively_smooth(b.mf) {
        return vec4<f32>(0.0);
    }
    return conductor_lobes_eval_pdf(b, wo, wi);
}

fn conductor_eval_upper(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    return conductor_eval_pdf_upper(b, wo, wi).xyz;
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
    let e = conductor_lobes_eval_pdf(b, wo_up, wi);
    return sample_new(wi, e.xyz, e.w, FLAG_REFLECTION);
}

fn conductor_pdf_upper(b: Conductor, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    return conductor_eval_pdf_upper(b, wo, wi).w;
}
