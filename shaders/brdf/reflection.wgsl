// The Torrance–Sparrow reflection lobe without Fresnel, D(m) G(wo, wi) / (4 cos θo cos θi),
// m = (wo + wi)/|wo + wi| (Torrance & Sparrow 1967; Walter et al. 2007 eq. 20), its sampling
// (wi = reflect(wo, m)) and pdf p(m)/(4|wo·m|) (Walter et al. 2007 eqs. 13–14).
// Twin: crates/brdf/src/reflection.rs. Directions are already mirrored to the upper hemisphere.

#import brdf/frame
#import brdf/masking
#import brdf/microfacet

// D·G/(4 cos θo cos θi) and the half vector; Rust's Option<(f32, Vec3)>.
struct ReflectionDg {
    value: f32,
    m: vec3<f32>,
    valid: bool,
}

// A direction or nothing; Rust's Option<Vec3>.
struct MaybeDir {
    w: vec3<f32>,
    valid: bool,
}

fn reflection_dg(mf: Microfacet, masking: u32, wo: vec3<f32>, wi: vec3<f32>) -> ReflectionDg {
    let co = wo.z;
    let ci = wi.z;
    if co <= 0.0 || ci <= 0.0 {
        return ReflectionDg(0.0, vec3<f32>(0.0), false);
    }
    let h = wo + wi;
    let len2 = length_squared3(h);
    if len2 == 0.0 {
        return ReflectionDg(0.0, vec3<f32>(0.0), false);
    }
    let m = h / sqrt(len2);
    // Divided one cosine at a time: 4·co·ci underflows to 0 when both are below ~1e-19.
    let v = microfacet_d(mf, m) * (g2(mf, masking, wo, wi, m) / (4.0 * co)) / ci;
    return ReflectionDg(v, m, true);
}

// pdf of reflection_sample (solid angle on wi).
fn reflection_pdf(mf: Microfacet, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return 0.0;
    }
    let h = wo + wi;
    let len2 = length_squared3(h);
    if len2 == 0.0 {
        return 0.0;
    }
    let m = h / sqrt(len2);
    let om = dot3(wo, m);
    if om <= 0.0 {
        return 0.0;
    }
    return microfacet_pdf_wm(mf, wo, m) / (4.0 * om);
}

// Samples wi by reflecting wo about a sampled microfacet normal; invalid below the horizon.
fn reflection_sample(mf: Microfacet, wo: vec3<f32>, u: vec2<f32>) -> MaybeDir {
    if wo.z <= 0.0 {
        return MaybeDir(vec3<f32>(0.0), false);
    }
    let m = microfacet_sample_wm(mf, wo, u);
    if dot3(wo, m) <= 0.0 {
        return MaybeDir(vec3<f32>(0.0), false);
    }
    let wi = reflect(wo, m);
    if wi.z <= 0.0 {
        return MaybeDir(vec3<f32>(0.0), false);
    }
    return MaybeDir(normalize3(wi), true);
}
