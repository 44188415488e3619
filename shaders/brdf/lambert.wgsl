// Lambertian reflection f = ρ/π (Lambert 1760), cosine-weighted sampling, two-sided.
// Twin: crates/brdf/src/lambert.rs

#import common/math
#import brdf/sample
#import brdf/sampling

struct Lambert {
    reflectance: vec3<f32>,
}

fn lambert_eval(b: Lambert, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if to_upper(wo, wi).valid {
        return b.reflectance * FRAC_1_PI;
    }
    return vec3<f32>(0.0);
}

fn lambert_sample(b: Lambert, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    if wo.z == 0.0 {
        return sample_none();
    }
    var wi = square_to_cosine_hemisphere(u);
    if wo.z < 0.0 {
        wi = flip_z(wi);
    }
    if wi.z == 0.0 {
        return sample_none();
    }
    let pdf = cosine_hemisphere_pdf(wi.z);
    // weight = (ρ/π)|cos|/(|cos|/π) = ρ exactly.
    return BsdfSample(wi, b.reflectance * FRAC_1_PI, pdf, b.reflectance, FLAG_REFLECTION, true);
}

fn lambert_pdf(b: Lambert, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let up = to_upper(wo, wi);
    if up.valid {
        return cosine_hemisphere_pdf(up.wi.z);
    }
    return 0.0;
}
