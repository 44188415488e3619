//! Shared helpers of the statistical tests: a material catalogue, directions, a seeded RNG.
#![allow(
    dead_code,
    reason = "each test binary uses a different subset of the helpers"
)]

use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use specula_brdf::{Bsdf, MaterialDesc};

/// A seeded PCG generator (fixed seeds make every statistical test repeatable).
pub fn rng(seed: u64) -> rand_pcg::Pcg64 {
    rand_pcg::Pcg64::seed_from_u64(seed)
}

/// Uniform in [0, 1) as f32, never exactly 1.
pub fn u1(r: &mut impl Rng) -> f32 {
    r.r#gen::<f32>().min(0.999_999_94)
}

pub fn u2(r: &mut impl Rng) -> Vec2 {
    Vec2::new(u1(r), u1(r))
}

/// Builds a material from JSON text (panics on invalid JSON: test inputs are fixed).
pub fn material(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json)
        .unwrap_or_else(|e| panic!("{json}: {e}"))
        .build()
}

/// Direction with polar angle θ (degrees) and azimuth φ (degrees).
pub fn dir_deg(theta: f32, phi: f32) -> Vec3 {
    let (t, p) = (theta.to_radians(), phi.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

/// Uniformly distributed direction on the sphere.
pub fn uniform_sphere(r: &mut impl Rng) -> Vec3 {
    let z = 1.0 - 2.0 * u1(r);
    let s = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * u1(r);
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// The reflection-only catalogue used by the energy and reciprocity tests: every model,
/// distribution and masking term, with white (F = 1 or ρ = 1) parameters so the energy bound
/// is tight. `{a}` is replaced by α.
pub const REFLECTION_TEMPLATES: &[&str] = &[
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none"}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none","masking":"smith_separable"}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none","masking":"v_cavity"}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"fresnel":"none"}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"fresnel":"none","masking":"v_cavity"}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"fresnel":"none","lambda":"walter"}"#,
    r#"{"bsdf":"conductor","distribution":"blinn","alpha":{a},"fresnel":"none"}"#,
    r#"{"bsdf":"conductor","distribution":"blinn","alpha":{a},"fresnel":"none","masking":"smith_separable"}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none","sampling":"full"}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"metal":"Au"}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"metal":"Cu","fresnel":"schlick"}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none","multiscatter":true}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"fresnel":"none","multiscatter":true}"#,
    r#"{"bsdf":"conductor","distribution":"blinn","alpha":{a},"fresnel":"none","multiscatter":true}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"metal":"Au","multiscatter":true}"#,
    r#"{"bsdf":"plastic","distribution":"ggx","alpha":{a},"reflectance":1}"#,
    r#"{"bsdf":"plastic","distribution":"beckmann","alpha":{a},"reflectance":1,"masking":"v_cavity"}"#,
    r#"{"bsdf":"plastic","distribution":"blinn","alpha":{a},"reflectance":1,"int_ior":2.0}"#,
];

/// Anisotropic templates: `{a}` is replaced by [α, 3α].
pub const ANISO_TEMPLATES: &[&str] = &[
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none"}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"fresnel":"none"}"#,
    r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none","multiscatter":true}"#,
    r#"{"bsdf":"plastic","distribution":"ggx","alpha":{a},"reflectance":1}"#,
];

/// Dielectric templates (`{a}` = α): outside-in, inside-out (η < 1) and Schlick.
pub const DIELECTRIC_TEMPLATES: &[&str] = &[
    r#"{"bsdf":"dielectric","distribution":"ggx","alpha":{a},"int_ior":1.5}"#,
    r#"{"bsdf":"dielectric","distribution":"beckmann","alpha":{a},"int_ior":1.5}"#,
    r#"{"bsdf":"dielectric","distribution":"blinn","alpha":{a},"int_ior":1.33}"#,
    r#"{"bsdf":"dielectric","distribution":"ggx","alpha":{a},"int_ior":1.0,"ext_ior":1.5}"#,
    r#"{"bsdf":"dielectric","distribution":"ggx","alpha":{a},"int_ior":1.5,"fresnel":"schlick"}"#,
    r#"{"bsdf":"dielectric","distribution":"ggx","alpha":{a},"int_ior":1.5,"masking":"v_cavity"}"#,
];

/// Diffuse models (no α).
pub const DIFFUSE_MATERIALS: &[&str] = &[
    r#"{"bsdf":"diffuse","reflectance":1}"#,
    r#"{"bsdf":"oren_nayar","reflectance":1,"sigma":0.3}"#,
    r#"{"bsdf":"oren_nayar","reflectance":1,"sigma":1.0}"#,
    r#"{"bsdf":"oren_nayar","reflectance":[0.2,0.5,0.8],"sigma":1.5}"#,
];

/// Fills a template with an isotropic α.
pub fn with_alpha(t: &str, a: f32) -> String {
    t.replace("{a}", &format!("{a}"))
}

/// Fills a template with [α, 3α].
pub fn with_aniso(t: &str, a: f32) -> String {
    t.replace("{a}", &format!("[{a},{}]", 3.0 * a))
}
