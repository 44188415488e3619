//! The directional albedo of a material's own microfacet reflection lobe, with its own Fresnel,
//! for the split-sum IBL and the LTC area lights of models whose Fresnel is not Schlick's: the
//! dielectric's reflection and (per colour channel) the conductor's lobe.
//!
//! The DFG table ([`crate::dfg`]) factors Fresnel as Schlick's F0 (1 − (1 − c)⁵) + (1 − c)⁵,
//! so `F0 · A + B` is exact only for a Schlick Fresnel. A dielectric evaluates the exact
//! unpolarised Fresnel of its η, which for η = 1.5 lies above Schlick's curve by up to ≈ 25 %
//! between 50° and 75° (F = 0.089 against 0.070 at 60°): applied to a glass sphere, F0·A + B
//! made the split-sum 8–11 % too dark at every α (docs/raster-accuracy.md). Instead the
//! rasterizer reads the lobe's own albedo
//!
//! ```text
//! E_R(μo) = ∫ F(wo·m) D G / (4 cos θo cos θi) cos θi dωi
//! ```
//!
//! integrated by [`specula_brdf::multiscatter::lobe_albedo`] (Smith visible normals, or the
//! V-cavity visible normals; 32 × 32 strata) with the material's distribution, α, masking,
//! Λ mode and Fresnel mode at its η, on the energy-curve nodes μ = (j/31)². A smooth lobe
//! (max α below [`SMOOTH_ALPHA`]) is a mirror: E_R(μ) = F(μ).

use glam::Vec3;
use specula_brdf::conductor::ConductorFresnel;
use specula_brdf::fresnel::{FresnelMode, fresnel_dielectric_mode};
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::masking::Masking;
use specula_brdf::microfacet::{DistributionKind, LambdaMode, Microfacet, SMOOTH_ALPHA};
use specula_brdf::multiscatter::{ENERGY_NODES, EnergyCurve, lobe_albedo};

/// E(μ) on the energy-curve nodes of a record's microfacet reflection lobe (its distribution,
/// α, masking and Λ mode) with the Fresnel `fresnel(wo·m)`; a smooth lobe (max α below
/// [`SMOOTH_ALPHA`]) is a mirror, E(μ) = F(μ). `None` when a tag is unknown.
fn lobe_curve(mat: &GpuMaterial, fresnel: impl Fn(f32) -> f32) -> Option<EnergyCurve> {
    let kind = DistributionKind::from_tag(mat.distribution)?;
    let masking = Masking::from_tag(mat.masking)?;
    let smooth = mat.alpha_x.max(mat.alpha_y) < SMOOTH_ALPHA;
    let lambda = LambdaMode::from_tag(mat.lambda_mode).unwrap_or(LambdaMode::Exact);
    let mf = Microfacet::new(kind, mat.alpha_x, mat.alpha_y).with_lambda(lambda);
    let mut e = [0.0; ENERGY_NODES];
    for (j, v) in e.iter_mut().enumerate() {
        let mu = EnergyCurve::node_mu(j);
        *v = if smooth {
            fresnel(mu)
        } else {
            lobe_albedo(&mf, masking, &fresnel, mu)
        }
        .clamp(0.0, 1.0);
    }
    Some(EnergyCurve::from_nodes(e))
}

/// E_R(μ) on the energy-curve nodes of a dielectric record's reflection lobe (its outside,
/// η = η_int / η_ext). Records whose tags are unknown get [`EnergyCurve::ONE`].
pub fn dielectric_reflection_albedo(mat: &GpuMaterial) -> EnergyCurve {
    let Some(mode) = FresnelMode::from_tag(mat.fresnel) else {
        return EnergyCurve::ONE;
    };
    let eta = mat.eta;
    lobe_curve(mat, |c| fresnel_dielectric_mode(mode, c, eta)).unwrap_or(EnergyCurve::ONE)
}

/// A conductor record's Fresnel term (exact complex IOR, Schlick's F0, or none).
pub fn conductor_fresnel(mat: &GpuMaterial) -> Option<ConductorFresnel> {
    Some(match FresnelMode::from_tag(mat.fresnel)? {
        FresnelMode::Exact => ConductorFresnel::Exact {
            eta: Vec3::from_array(mat.cond_eta),
            k: Vec3::from_array(mat.cond_k),
        },
        FresnelMode::Schlick => ConductorFresnel::Schlick {
            f0: Vec3::from_array(mat.f0),
        },
        FresnelMode::None => ConductorFresnel::None,
    })
}

/// E_R(μ) per colour channel of a conductor record's single-scattering lobe with its own
/// Fresnel ([`ConductorFresnel::eval`], the path tracer's): the exact albedo the split-sum's
/// F0·A + B approximates with Schlick's curve (the multiple-scattering compensation's
/// F_ms (1 − E(μo)) is added separately). Unknown tags: [`EnergyCurve::ONE`].
pub fn conductor_reflection_albedo(mat: &GpuMaterial) -> [EnergyCurve; 3] {
    let Some(f) = conductor_fresnel(mat) else {
        return [EnergyCurve::ONE; 3];
    };
    [0, 1, 2].map(|ch| lobe_curve(mat, |c| f.eval(c)[ch]).unwrap_or(EnergyCurve::ONE))
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_brdf::MaterialDesc;

    fn record(json: &str) -> GpuMaterial {
        let d = MaterialDesc::from_json_str(json).expect("material");
        GpuMaterial::from_bsdf(&d.build())
    }

    /// A smooth dielectric's albedo is its Fresnel: F(1) = ((η − 1)/(η + 1))² = 0.04 at η 1.5
    /// and F(0) = 1 (exact to f32 rounding at the nodes).
    #[test]
    fn smooth_glass_is_its_fresnel() {
        let c = dielectric_reflection_albedo(&record(
            r#"{"bsdf":"dielectric","int_ior":1.5,"alpha":0.0}"#,
        ));
        assert!((c.e[ENERGY_NODES - 1] - 0.04).abs() < 1e-5, "{}", c.e[31]);
        assert!((c.e[0] - 1.0).abs() < 1e-4, "{}", c.e[0]);
    }

    /// A rough lobe loses energy to masking, never gains: E_R(μ) ≤ F-weighted albedo ≤ the
    /// smooth Fresnel's maximum 1, and at normal incidence it stays near F(1) = 0.04 (within
    /// the spread of wo·m over the lobe: F grows by < 10 % of itself for wo·m ≥ 0.9).
    #[test]
    fn rough_glass_is_bounded_and_near_f0_at_normal_incidence() {
        let c = dielectric_reflection_albedo(&record(
            r#"{"bsdf":"dielectric","int_ior":1.5,"alpha":0.1}"#,
        ));
        assert!(c.e.iter().all(|&x| (0.0..=1.0).contains(&x)));
        assert!((c.e[ENERGY_NODES - 1] - 0.04).abs() < 0.004, "{}", c.e[31]);
    }

    /// A smooth gold mirror's albedo is its exact Fresnel per channel (f32 rounding at the
    /// nodes): F(1) = F0 of its complex IOR, and F(0) = 1.
    #[test]
    fn smooth_conductor_is_its_fresnel() {
        let m = record(r#"{"bsdf":"conductor","metal":"Au","alpha":0.0}"#);
        let f = conductor_fresnel(&m).expect("fresnel");
        let c = conductor_reflection_albedo(&m);
        for (ch, curve) in c.iter().enumerate() {
            assert!((curve.e[ENERGY_NODES - 1] - f.f0()[ch]).abs() < 1e-5);
            assert!((curve.e[0] - 1.0).abs() < 1e-3, "{}", curve.e[0]);
        }
    }

    /// With F = 1 the curve is the lobe's own single-scattering albedo E(μ), which the DFG
    /// table's A + B holds at its nodes (the same estimator and strata): equal to f32 rounding
    /// of the sums (1e-5) at the α node 16 of the table.
    #[test]
    fn unit_fresnel_is_the_dfg_energy() {
        let alpha = crate::dfg::node_alpha(16);
        let m = record(&format!(
            r#"{{"bsdf":"conductor","fresnel":"none","alpha":{alpha:?}}}"#
        ));
        let c = conductor_reflection_albedo(&m);
        let t = crate::dfg::dfg_table(DistributionKind::Ggx, Masking::SmithCorrelated);
        for j in [4, 16, 31] {
            let mu = EnergyCurve::node_mu(j);
            let e = t.energy(mu, alpha);
            assert!((c[0].e[j] - e).abs() < 1e-5, "μ {mu}: {} vs {e}", c[0].e[j]);
        }
    }
}
