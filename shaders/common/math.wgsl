// Constants and small helpers that stand in for Rust's std (π, f32 limits, is_finite) so both
// twins round alike. Shared by every module. Rust: `std::f32::consts`, `f32::is_finite`.

const PI: f32 = 3.14159265358979323846;
const FRAC_1_PI: f32 = 0.318309886183790671538;
const FRAC_2_PI: f32 = 0.636619772367581343076;
const FRAC_PI_2: f32 = 1.57079632679489661923;
const FRAC_PI_4: f32 = 0.785398163397448309616;
// Smallest positive normal f32 (Rust's f32::MIN_POSITIVE).
const F32_MIN_POSITIVE: f32 = 1.17549435e-38;
// Machine epsilon 2⁻²³ (Rust's f32::EPSILON).
const F32_EPSILON: f32 = 1.1920929e-7;

// +∞ (Rust's f32::INFINITY), built at run time from its bit pattern.
fn f32_infinity() -> f32 {
    return bitcast<f32>(0x7f800000u);
}

// Rust's f32::is_finite by the exponent bits, immune to any fast-math assumption.
fn is_finite_f32(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn is_finite_vec3(v: vec3<f32>) -> bool {
    return is_finite_f32(v.x) && is_finite_f32(v.y) && is_finite_f32(v.z);
}

// Largest component (glam's Vec3::max_element).
fn max3(v: vec3<f32>) -> f32 {
    return max(max(v.x, v.y), v.z);
}
