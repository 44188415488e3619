//! The directional albedo of a material's own microfacet reflection lobe, with its own Fresnel,
//! for the split-sum IBL of models whose Fresnel is not Schlick's.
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

use specula_brdf::fresnel::{FresnelMode, fresnel_dielectric_mode};
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::masking::Masking;
use specula_brdf::microfacet::{DistributionKind, LambdaMode, Microfacet, SMOOTH_ALPHA};
use specula_brdf::multiscatter::{ENERGY_NODES, EnergyCurve, lobe_albedo};

/// E_R(μ) on the energy-curve nodes of a dielectric record's reflection lobe (its outside,
/// η = η_int / η_ext). Records whose tags are unknown get [`EnergyCurve::ONE`].
pub fn dielectric_reflection_albedo(mat: &GpuMaterial) -> EnergyCurve {
    let (Some(kind), Some(masking), Some(mode)) = (
        DistributionKind::from_tag(mat.distribution),
        Masking::from_tag(mat.masking),
        FresnelMode::from_tag(mat.fresnel),
    ) else {
        return EnergyCurve::ONE;
    };
    let eta = mat.eta;
    let fresnel = |c: f32| fresnel_dielectric_mode(mode, c, eta);
    let smooth = mat.alpha_x.max(mat.alpha_y) < SMOOTH_ALPHA;
    let lambda = LambdaMode::from_tag(mat.lambda_mode).unwrap_or(LambdaMode::Exact);
    let mf = Microfacet::new(kind, mat.alpha_x, mat.alpha_y).with_lambda(lambda);
    let mut e = [0.0; ENERGY_NODES];
    for (j, v) in e.iter_mut().enumerate() {
        let mu = EnergyCurve::node_mu(j);
        *v = if smooth {
            fresnel(mu)
        } else {
            lobe_albedo(&mf, masking, fresnel, mu)
        }
        .clamp(0.0, 1.0);
    }
    EnergyCurve::from_nodes(e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_brdf::MaterialDesc;

    fn glass(json: &str) -> GpuMaterial {
        let d = MaterialDesc::from_json_str(json).expect("material");
        GpuMaterial::from_bsdf(&d.build())
    }

    /// A smooth dielectric's albedo is its Fresnel: F(1) = ((η − 1)/(η + 1))² = 0.04 at η 1.5
    /// and F(0) = 1 (exact to f32 rounding at the nodes).
    #[test]
    fn smooth_glass_is_its_fresnel() {
        let c = dielectric_reflection_albedo(&glass(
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
        let c = dielectric_reflection_albedo(&glass(
            r#"{"bsdf":"dielectric","int_ior":1.5,"alpha":0.1}"#,
        ));
        assert!(c.e.iter().all(|&x| (0.0..=1.0).contains(&x)));
        assert!((c.e[ENERGY_NODES - 1] - 0.04).abs() < 0.004, "{}", c.e[31]);
    }
}
