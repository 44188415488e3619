// The sample record of every model and the two-sided mirroring.
// Twin: crates/brdf/src/sample.rs

#import common/math
#import brdf/frame

// Sample flags (Rust FLAG_*).
const FLAG_REFLECTION: u32 = 1u;
const FLAG_TRANSMISSION: u32 = 2u;
const FLAG_DELTA: u32 = 4u;

// One BSDF sample (Rust's Sample; `valid` = false stands for None).
struct BsdfSample {
    wi: vec3<f32>,
    f: vec3<f32>,
    pdf: f32,
    weight: vec3<f32>,
    flags: u32,
    valid: bool,
}

// No sample (Rust's None).
fn sample_none() -> BsdfSample {
    return BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, vec3<f32>(0.0), 0u, false);
}

// A non-delta sample; the weight is f|cos|/pdf (Rust's Sample::new).
fn sample_new(wi: vec3<f32>, f: vec3<f32>, pdf: f32, flags: u32) -> BsdfSample {
    if !is_finite_f32(pdf) || pdf <= 0.0 {
        return sample_none();
    }
    let weight = f * (abs(wi.z) / pdf);
    if !is_finite_vec3(weight) {
        return sample_none();
    }
    return BsdfSample(wi, f, pdf, weight, flags, true);
}

// A direction pair mirrored to the upper hemisphere (Rust's Option<(Vec3, Vec3)>).
struct UpperPair {
    wo: vec3<f32>,
    wi: vec3<f32>,
    valid: bool,
}

// Reflection-only models are two-sided: both directions on one side (by the signs), mirrored up.
fn to_upper(wo: vec3<f32>, wi: vec3<f32>) -> UpperPair {
    if !same_side(wo.z, wi.z) {
        return UpperPair(wo, wi, false);
    }
    if wo.z < 0.0 {
        return UpperPair(flip_z(wo), flip_z(wi), true);
    }
    return UpperPair(wo, wi, true);
}

// Mirror a direction through the tangent plane.
fn flip_z(w: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(w.x, w.y, -w.z);
}

