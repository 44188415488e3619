// Warping functions from the unit square. Twin: crates/brdf/src/sampling.rs
//
// - Concentric square → disk: Shirley & Chiu 1997, "A Low Distortion Map Between Disk and
//   Square" (pbrt-v4 SampleUniformDiskConcentric form).
// - Cosine-weighted hemisphere by Malley's method, pdf cos θ / π.

#import common/math
#import brdf/frame

// Shirley–Chiu concentric mapping of [0,1)² onto the unit disk.
fn square_to_disk_concentric(u: vec2<f32>) -> vec2<f32> {
    let o = 2.0 * u - vec2<f32>(1.0);
    if o.x == 0.0 && o.y == 0.0 {
        return vec2<f32>(0.0);
    }
    var r: f32;
    var theta: f32;
    if abs(o.x) > abs(o.y) {
        r = o.x;
        theta = FRAC_PI_4 * (o.y / o.x);
    } else {
        r = o.y;
        theta = FRAC_PI_2 - FRAC_PI_4 * (o.x / o.y);
    }
    return r * vec2<f32>(cos(theta), sin(theta));
}

// Cosine-weighted direction in the upper hemisphere.
fn square_to_cosine_hemisphere(u: vec2<f32>) -> vec3<f32> {
    let d = square_to_disk_concentric(u);
    let z = sqrt(max(1.0 - (d.x * d.x + d.y * d.y), 0.0));
    return vec3<f32>(d.x, d.y, z);
}

// pdf of square_to_cosine_hemisphere (solid angle), |cos θ| / π.
fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    return abs(cos_theta) * FRAC_1_PI;
}
