// Lambertian reflection f = ρ/π (Lambert 1760), cosine-weighted sampling, two-sided.
// Twin: crates/brdf/src/lambert.rs

#import common/math
#import brdf/sample
#import brdf/sampling

struct Lambert {
    reflectance: vec3<f32>,
}

// Upper-hemisphere forms; bsdf.wgsl makes them two-sided (Rust UpperBxdf).
fn lambert_eval_upper(b: Lambert, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    return b.reflectance * FRAC_1_PI;
}

fn lambert_sample_upper(b: Lambert, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    let wi = square_to_cosine_hemisphere(u);
    if wi.z == 0.0 {
        return sample_none();
    }
    let pdf = cosine_hemisphere_pdf(wi.z);
    // weight = (ρ/π)|cos|/(|cos|/π) = ρ exactly.
    return BsdfSample(wi, b.reflectance * FRAC_1_PI, pdf, b.reflectance, FLAG_REFLECTION, true);
}

fn lambert_pdf_upper(b: Lambert, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    return cosine_hemisphere_pdf(wi.z);
}
