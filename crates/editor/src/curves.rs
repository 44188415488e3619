//! The curves the plot panel draws, computed on the CPU with `specula-brdf` (no formula is
//! re-implemented here: every value comes from the crate's `eval`, `sample`, `d`, `g1`, `g2`
//! and Fresnel functions).
//!
//! - BRDF slice in the plane of incidence: light fixed at θi in the xz plane, the viewer swept
//!   over the plane; the radius is the luminance of f(wo, wi)·cos θi (the reflected radiance for
//!   unit irradiance from wi), optionally on a log scale.
//! - Directional albedo E(θo) = ∫ f(wo, wi) |cos θi| dωi, estimated with the BSDF's own
//!   importance sampling on a fixed stratified grid (deterministic, so a redraw never flickers).
//!   Its standard error is ≤ ~1 % at [`ALBEDO_STRATA`]² samples for the smooth lobes.
//! - D(θm), G1(θ) and the Fresnel term F(cos θ) of the material.

use glam::{Vec2, Vec3};
use specula_brdf::fresnel::fresnel_dielectric_mode;
use specula_brdf::masking::g2;
use specula_brdf::{BsdfKind, Bxdf, MaterialDesc};

/// Points per curve.
pub const CURVE_POINTS: usize = 181;
/// θo values of the albedo curve.
pub const ALBEDO_POINTS: usize = 46;
/// Stratified samples per axis per θo for the albedo estimate.
pub const ALBEDO_STRATA: usize = 24;

/// Rec. 709 luminance of a linear RGB value.
pub fn luminance(c: Vec3) -> f64 {
    f64::from(0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z)
}

/// A curve as (x, y) points.
pub type Curve = Vec<[f64; 2]>;

/// Every curve of one material.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curves {
    /// Polar slice: (x, y) = r·(sin t, cos t), t the viewer's angle from the normal.
    pub slice: Curve,
    /// (θo in degrees, E) with the material as given.
    pub albedo: Curve,
    /// (θo in degrees, E) with multiscatter on (conductors only; empty otherwise).
    pub albedo_ms: Curve,
    /// (θm in degrees, D) — empty for models without a microfacet lobe.
    pub d: Curve,
    /// (θ in degrees, G1).
    pub g1: Curve,
    /// (θ in degrees, G2(wo, wi) at the mirror configuration, m = n).
    pub g2: Curve,
    /// (θ in degrees, F) per RGB channel (a dielectric has three equal curves).
    pub f: [Curve; 3],
}

fn dir(theta: f64) -> Vec3 {
    Vec3::new(theta.sin() as f32, 0.0, theta.cos() as f32)
}

/// Polar BRDF slice. `theta_i_deg`: light elevation from the normal; `log`: radius log10(1 + v).
pub fn slice(desc: &MaterialDesc, theta_i_deg: f64, log: bool) -> Curve {
    let bsdf = desc.build();
    let ti = theta_i_deg.to_radians();
    let wi = Vec3::new(-(ti.sin() as f32), 0.0, ti.cos() as f32);
    let cos_i = f64::from(wi.z).max(0.0);
    // A dielectric transmits: sweep the whole circle; the others only the upper half.
    let span = if desc.bsdf == BsdfKind::Dielectric {
        std::f64::consts::PI
    } else {
        std::f64::consts::FRAC_PI_2
    };
    (0..CURVE_POINTS)
        .map(|i| {
            let t = -span + 2.0 * span * i as f64 / (CURVE_POINTS - 1) as f64;
            let wo = dir(t);
            let v = luminance(bsdf.eval(wo, wi)) * cos_i;
            let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
            let r = if log { (1.0 + v).log10() } else { v };
            [r * t.sin(), r * t.cos()]
        })
        .collect()
}

/// Directional albedo E(θo) of `desc` by stratified importance sampling of its own BSDF.
pub fn albedo(desc: &MaterialDesc) -> Curve {
    let bsdf = desc.build();
    let n = ALBEDO_STRATA;
    (0..ALBEDO_POINTS)
        .map(|i| {
            // Up to 89°: at exactly 90° the estimate is 0/0.
            let deg = 89.0 * i as f64 / (ALBEDO_POINTS - 1) as f64;
            let wo = dir(deg.to_radians());
            let mut sum = 0.0f64;
            for a in 0..n {
                for b in 0..n {
                    let u = Vec2::new((a as f32 + 0.5) / n as f32, (b as f32 + 0.5) / n as f32);
                    // The lobe choice is stratified along a third, interleaved axis.
                    let uc = ((a * n + b) as f32 * 0.618_034).fract();
                    if let Some(s) = bsdf.sample(wo, uc, u) {
                        let w = luminance(s.weight);
                        if w.is_finite() {
                            sum += w;
                        }
                    }
                }
            }
            [deg, sum / (n * n) as f64]
        })
        .collect()
}

/// D, G1, G2 and F curves.
fn microfacet_curves(desc: &MaterialDesc) -> (Curve, Curve, Curve, [Curve; 3]) {
    let mut d = Curve::new();
    let mut g1 = Curve::new();
    let mut g2c = Curve::new();
    let mut f: [Curve; 3] = Default::default();
    let mf = desc.microfacet();
    let micro = desc.uses_microfacet();
    let conductor = desc.conductor_fresnel();
    let eta = desc.int_ior / desc.ext_ior;
    for i in 0..CURVE_POINTS {
        // θ ∈ [0°, 89.5°]: D and G1 are even in θ; the grazing end is left out (G1 → 0).
        let deg = 89.5 * i as f64 / (CURVE_POINTS - 1) as f64;
        let w = dir(deg.to_radians());
        if micro {
            let dv = f64::from(mf.d(w));
            d.push([deg, if dv.is_finite() { dv } else { 0.0 }]);
            g1.push([deg, f64::from(mf.g1(w))]);
            let wi = Vec3::new(-w.x, -w.y, w.z);
            g2c.push([deg, f64::from(g2(&mf, desc.masking, w, wi, Vec3::Z))]);
        }
        let c = w.z;
        let fv = match desc.bsdf {
            BsdfKind::Conductor => Some(conductor.eval(c)),
            BsdfKind::Dielectric | BsdfKind::Plastic => {
                Some(Vec3::splat(fresnel_dielectric_mode(desc.fresnel, c, eta)))
            }
            BsdfKind::Diffuse | BsdfKind::OrenNayar => None,
        };
        if let Some(fv) = fv {
            for (ch, curve) in f.iter_mut().enumerate() {
                curve.push([deg, f64::from(fv[ch])]);
            }
        }
    }
    (d, g1, g2c, f)
}

/// Every curve of `desc` (slice at `theta_i_deg`).
pub fn compute(desc: &MaterialDesc, theta_i_deg: f64, log: bool) -> Curves {
    let (d, g1, g2, f) = microfacet_curves(desc);
    let albedo_ms = if desc.bsdf == BsdfKind::Conductor {
        let mut other = desc.clone();
        other.multiscatter = !desc.multiscatter;
        albedo(&other)
    } else {
        Curve::new()
    };
    let a = albedo(desc);
    let (albedo, albedo_ms) = if desc.multiscatter {
        (albedo_ms, a)
    } else {
        (a, albedo_ms)
    };
    Curves {
        slice: slice(desc, theta_i_deg, log),
        albedo,
        albedo_ms,
        d,
        g1,
        g2,
        f,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_albedo_is_its_reflectance() {
        // Cosine sampling of a Lambertian lobe has weight ρ exactly: E = ρ at every θo (f32
        // rounding only).
        let d = MaterialDesc::from_json_str(r#"{"bsdf":"diffuse","reflectance":0.6}"#).unwrap();
        for [_, e] in albedo(&d) {
            assert!((e - 0.6).abs() < 1e-5, "{e}");
        }
    }

    #[test]
    fn multiscatter_restores_the_energy_of_a_white_rough_conductor() {
        // F ≡ 1 conductor at α = 1: single scattering loses ≈ 69 % at normal incidence (E =
        // 0.307 by the f64 quadrature of crates/gpu/tests/render_texture_material.rs: with
        // α = 1, D = 1/π and half the facet normals reflect below the horizon, so E < 1/2);
        // with compensation E ≈ 1. The stratified estimate's error
        // is well under the 3 % margin (24² samples of a weight in [0, 1]).
        let d = MaterialDesc::from_json_str(r#"{"bsdf":"conductor","alpha":1.0}"#).unwrap();
        let c = compute(&d, 30.0, false);
        let e0 = c.albedo[0][1];
        let e0_ms = c.albedo_ms[0][1];
        assert!(e0 < 0.9, "single scattering {e0}");
        assert!((e0_ms - 1.0).abs() < 0.03, "with multiscatter {e0_ms}");
    }

    #[test]
    fn curves_are_finite_and_non_negative_for_every_preset() {
        for p in crate::presets::PRESETS {
            let d = p.desc().unwrap();
            let c = compute(&d, 45.0, false);
            let all = c
                .slice
                .iter()
                .map(|p| p[0].hypot(p[1]))
                .chain(c.albedo.iter().map(|p| p[1]))
                .chain(c.d.iter().chain(&c.g1).chain(&c.f[0]).map(|p| p[1]));
            for v in all {
                assert!(v.is_finite() && v >= 0.0, "{}: {v}", p.name);
            }
        }
    }
}
