//! The preview stand-in of a material: a Lambert BRDF of about the same hemispherical albedo,
//! so that every scene renders with the diffuse-only pipeline (one BSDF kind, no textures:
//! the cheapest kernel to compile, ≈ 2 s CPU on lavapipe against 4–6 s for a scene's
//! specialised one; docs/PERFORMANCE-render.md "Cold start") while the scene's own pipeline
//! compiles in the background ([`super::live::LiveRender`]).
//!
//! | model | preview albedo ρ |
//! |---|---|
//! | diffuse, Oren–Nayar | its reflectance ρ |
//! | conductor, exact Fresnel | normal-incidence reflectance ((η−1)² + k²) / ((η+1)² + k²) per channel (Born & Wolf; pbrt-v4 `FrComplex` at cos θ = 1) |
//! | conductor, Schlick | F0 |
//! | conductor without Fresnel | 1 |
//! | plastic | F0 + (1 − F0) ρ with F0 = ((η−1)/(η+1))² (a coating reflecting F0 over the base) |
//! | dielectric | [`DIELECTRIC_PREVIEW_ALBEDO`] (a clear object drawn as pale clay) |
//!
//! Emission is kept (it lives in the material's texture record, which the preview uploads
//! unchanged); textures are not sampled in the preview (their factors alone apply).
//! The preview is an approximation to look at, not an estimate of the scene: no test compares
//! it with the specialised image.

use specula_brdf::fresnel::FresnelMode;
use specula_brdf::gpu_layout::{
    GpuMaterial, KIND_CONDUCTOR, KIND_DIELECTRIC, KIND_DIFFUSE, KIND_OREN_NAYAR, KIND_PLASTIC,
};

/// The preview albedo of a dielectric (it transmits ≈ 96% at normal incidence; a Lambert
/// surface cannot, so it is drawn as a pale grey).
pub const DIELECTRIC_PREVIEW_ALBEDO: f32 = 0.8;

/// Normal-incidence Fresnel reflectance of a dielectric interface of relative IOR `eta`.
fn f0_dielectric(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    if r.is_finite() { r * r } else { 0.0 }
}

/// The preview albedo of `m` (see the module table), each channel in [0, 1].
pub fn preview_albedo(m: &GpuMaterial) -> [f32; 3] {
    let per = |f: &dyn Fn(usize) -> f32| std::array::from_fn(f);
    let rho: [f32; 3] = match m.kind {
        KIND_DIFFUSE | KIND_OREN_NAYAR => m.reflectance,
        KIND_CONDUCTOR => match FresnelMode::from_tag(m.fresnel) {
            Some(FresnelMode::Exact) => per(&|c| {
                let (n, k) = (m.cond_eta[c], m.cond_k[c]);
                let k2 = k * k;
                ((n - 1.0) * (n - 1.0) + k2) / ((n + 1.0) * (n + 1.0) + k2)
            }),
            Some(FresnelMode::Schlick) => m.f0,
            _ => [1.0; 3],
        },
        KIND_PLASTIC => {
            let f0 = f0_dielectric(m.eta);
            per(&|c| f0 + (1.0 - f0) * m.reflectance[c])
        }
        KIND_DIELECTRIC => [DIELECTRIC_PREVIEW_ALBEDO; 3],
        _ => [0.0; 3],
    };
    rho.map(|x| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.0
        }
    })
}

/// The Lambert stand-in of `m`: kind diffuse, reflectance [`preview_albedo`], every other
/// field as packed for a diffuse material.
pub fn preview_material(m: &GpuMaterial) -> GpuMaterial {
    let lambert = specula_brdf::lambert::Lambert {
        reflectance: glam::Vec3::from_array(preview_albedo(m)),
    };
    GpuMaterial::from_bsdf(&specula_brdf::Bsdf::Diffuse(lambert))
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_brdf::MaterialDesc;

    fn packed(json: &str) -> GpuMaterial {
        GpuMaterial::from_bsdf(&MaterialDesc::from_json_str(json).expect(json).build())
    }

    #[test]
    fn every_kind_becomes_lambert_of_its_albedo() {
        let d = preview_material(&packed(r#"{"bsdf":"diffuse","reflectance":[0.2,0.4,0.6]}"#));
        assert_eq!(d.kind, KIND_DIFFUSE);
        assert_eq!(d.reflectance, [0.2, 0.4, 0.6]);
        // Plastic: F0 = (0.5/2.5)² = 0.04 at η = 1.5, albedo 0.04 + 0.96 ρ. Tolerance: a few
        // f32 roundings of values ≤ 1 (ulp 6e-8), so 1e-6 is ≈ 16 ulps.
        let p = preview_material(&packed(
            r#"{"bsdf":"plastic","alpha":0.1,"int_ior":1.5,"reflectance":[0.5,0.0,1.0]}"#,
        ));
        assert_eq!(p.kind, KIND_DIFFUSE);
        for (got, want) in p.reflectance.iter().zip([0.52f32, 0.04, 1.0]) {
            assert!((got - want).abs() < 1e-6, "{:?}", p.reflectance);
        }
        let g = preview_material(&packed(r#"{"bsdf":"dielectric","alpha":0.0}"#));
        assert_eq!(g.reflectance, [DIELECTRIC_PREVIEW_ALBEDO; 3]);
    }

    #[test]
    fn conductor_albedo_is_normal_incidence_fresnel() {
        let au = packed(r#"{"bsdf":"conductor","metal":"Au","alpha":0.3}"#);
        let rho = preview_albedo(&au);
        // The same formula in f32 (powi against a product: ≤ a few ulps of values ≤ 1).
        for ((&got, &n), &k) in rho.iter().zip(&au.cond_eta).zip(&au.cond_k) {
            let want = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
            assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        }
        // Gold: red reflects more than blue.
        assert!(rho[0] > 0.8 && rho[2] < 0.5, "{rho:?}");
    }
}
