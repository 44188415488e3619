// The display transform: exposure, filmic curve, sRGB encoding.
// Twin: crates/lighting/src/tonemap.rs (Hill's ACES fit; same matrices, same constants).

const TONEMAP_FILMIC: u32 = 0u;
const TONEMAP_CLAMP: u32 = 1u;

// Rust ACES_IN (sRGB -> AP1 with the RRT saturation), as columns for WGSL's column-major mat3.
const ACES_IN = mat3x3<f32>(
    vec3<f32>(0.59719, 0.07600, 0.02840),
    vec3<f32>(0.35458, 0.90834, 0.13383),
    vec3<f32>(0.04823, 0.01566, 0.83777),
);

// Rust ACES_OUT (AP1 -> sRGB), as columns.
const ACES_OUT = mat3x3<f32>(
    vec3<f32>(1.60475, -0.10208, -0.00327),
    vec3<f32>(-0.53108, 1.10813, -0.07276),
    vec3<f32>(-0.07367, -0.00605, 1.07602),
);

fn rrt_odt_fit(v: vec3<f32>) -> vec3<f32> {
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return a / b;
}

fn finite_or_zero(c: vec3<f32>) -> vec3<f32> {
    // NaN fails every comparison; +inf is not < 3.4e38.
    return select(vec3<f32>(0.0), c, abs(c) < vec3<f32>(3.0e38));
}

fn aces_fitted(c: vec3<f32>) -> vec3<f32> {
    let v = ACES_IN * max(finite_or_zero(c), vec3<f32>(0.0));
    return clamp(ACES_OUT * rrt_odt_fit(v), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn tonemap_apply(mode: u32, c: vec3<f32>) -> vec3<f32> {
    if mode == TONEMAP_CLAMP {
        return clamp(finite_or_zero(c), vec3<f32>(0.0), vec3<f32>(1.0));
    }
    return aces_fitted(c);
}

fn srgb_encode(x: vec3<f32>) -> vec3<f32> {
    return select(1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3<f32>(0.0031308));
}
