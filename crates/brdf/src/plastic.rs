//! Plastic: a rough dielectric coating over a Lambertian base, the usual non-layered
//! approximation (Weidlich & Wilkie 2007 style coupling; Mitsuba 3 `roughplastic`). Twin:
//! `shaders/brdf/plastic.wgsl`.
//!
//! ```text
//! f = f_spec + f_diff
//! f_spec = F(wo·m) D G / (4 cos θo cos θi)                       (coating reflection)
//! f_diff = ρ (1 − E(μo)) (1 − E(μi)) / (π η² (1 − ρ (1 − T_int)))
//! T_int  = (1 − E_avg) / η²
//! ```
//!
//! Energy handling: E(μ) is the coating's own single-scattering reflection albedo (Fresnel
//! included), integrated per material at 32 μ nodes (μ = x², x uniform; see `multiscatter::lobe_albedo`),
//! and E_avg its cosine-weighted mean. Light enters with probability 1 − E(μi), bounces between
//! the base (albedo ρ) and the coating, escaping with the hemispherical transmittance T_int
//! each time (the geometric series ρT_int / (1 − ρ(1 − T_int))), and leaves distributed as
//! (1 − E(μo)) cos θo normalised by π(1 − E_avg). For a smooth coating E = F and
//! η²(1 − F̄_int) = 1 − F̄_ext turns this into Mitsuba's smooth plastic exactly. The albedo is
//! E(μo) + (1 − E(μo)) ρT_int/(1 − ρ(1 − T_int)) ≤ 1 for ρ ≤ 1, and the model is reciprocal.
//! A smooth coating (max α < `SMOOTH_ALPHA`) is a delta lobe plus the diffuse lobe.
//!
//! Sampling picks the coating with probability E(μo) / (E(μo) + (1 − E(μo)) ρ̄), ρ̄ the mean of
//! ρ, else the cosine-weighted hemisphere; the pdf is the mixture.

use crate::bsdf::{FLAG_DELTA, FLAG_REFLECTION, Sample, UpperBxdf};
use crate::fresnel::{FresnelMode, fresnel_dielectric_mode};
use crate::masking::Masking;
use crate::microfacet::Microfacet;
use crate::multiscatter::{ENERGY_NODES, EnergyCurve, lobe_albedo};
use crate::reflection::{reflection_dg, reflection_pdf, reflection_sample};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// A coated diffuse ("plastic") material. Two-sided.
#[derive(Clone, Debug, PartialEq)]
pub struct Plastic {
    pub mf: Microfacet,
    pub masking: Masking,
    pub fresnel: FresnelMode,
    /// Relative IOR of the coating, η_coating / η_outside.
    pub eta: f32,
    pub reflectance: Vec3,
    /// E(μ) of the coating reflection and its average.
    pub curve: EnergyCurve,
}

impl Plastic {
    /// Builds the material and integrates its coating's energy curve.
    pub fn new(
        mf: Microfacet,
        masking: Masking,
        fresnel: FresnelMode,
        eta: f32,
        reflectance: Vec3,
    ) -> Self {
        let mut p = Self {
            mf,
            masking,
            fresnel,
            eta,
            reflectance,
            curve: EnergyCurve::ONE,
        };
        let mut e = [0.0; ENERGY_NODES];
        for (j, ej) in e.iter_mut().enumerate() {
            let mu = EnergyCurve::node_mu(j);
            *ej = if mf.effectively_smooth() {
                p.fresnel_at(mu.max(1e-4))
            } else {
                lobe_albedo(&mf, masking, |c| p.fresnel_at(c), mu)
            }
            .clamp(0.0, 1.0);
        }
        p.curve = EnergyCurve::from_nodes(e);
        p
    }

    #[inline]
    fn fresnel_at(&self, c: f32) -> f32 {
        fresnel_dielectric_mode(self.fresnel, c, self.eta)
    }

    /// Coating reflection for upper-hemisphere directions.
    #[inline]
    fn spec(&self, wo: Vec3, wi: Vec3) -> f32 {
        reflection_dg(&self.mf, self.masking, wo, wi)
            .map_or(0.0, |(dg, m)| self.fresnel_at(wo.dot(m)) * dg)
    }

    /// Diffuse lobe for upper-hemisphere directions.
    #[inline]
    fn diffuse(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        let eta2 = self.eta * self.eta;
        let t_int = (1.0 - self.curve.e_avg) / eta2;
        let rho = self.reflectance;
        let k = (1.0 - self.curve.eval(wo.z)) * (1.0 - self.curve.eval(wi.z)) * FRAC_1_PI / eta2;
        rho * k / (Vec3::ONE - rho * (1.0 - t_int))
    }

    /// Probability of sampling the coating at μo.
    #[inline]
    fn spec_prob(&self, mu_o: f32) -> f32 {
        let e = self.curve.eval(mu_o);
        let d = (1.0 - e) * self.reflectance.element_sum() / 3.0;
        if e + d > 0.0 { e / (e + d) } else { 1.0 }
    }

    /// The mixture's pdf for upper-hemisphere directions.
    fn pdf_lobes(&self, wo: Vec3, wi: Vec3) -> f32 {
        let ps = self.spec_prob(wo.z);
        let spec = if self.mf.effectively_smooth() {
            0.0
        } else {
            ps * reflection_pdf(&self.mf, wo, wi)
        };
        spec + (1.0 - ps) * cosine_hemisphere_pdf(wi.z)
    }
}

impl UpperBxdf for Plastic {
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let spec = if self.mf.effectively_smooth() {
            0.0
        } else {
            self.spec(wo, wi)
        };
        Vec3::splat(spec) + self.diffuse(wo, wi)
    }

    fn sample_upper(&self, wo_up: Vec3, uc: f32, u: Vec2) -> Option<Sample> {
        let ps = self.spec_prob(wo_up.z);
        if uc < ps && self.mf.effectively_smooth() {
            let fr = self.fresnel_at(wo_up.z);
            let wi = Vec3::new(-wo_up.x, -wo_up.y, wo_up.z);
            return Some(Sample {
                wi,
                f: Vec3::splat(fr / wi.z),
                pdf: ps,
                weight: Vec3::splat(fr / ps),
                flags: FLAG_REFLECTION | FLAG_DELTA,
            });
        }
        let wi = if uc < ps {
            reflection_sample(&self.mf, wo_up, u)?
        } else {
            square_to_cosine_hemisphere(u)
        };
        if wi.z <= 0.0 {
            return None;
        }
        let spec = if self.mf.effectively_smooth() {
            0.0
        } else {
            self.spec(wo_up, wi)
        };
        let f = Vec3::splat(spec) + self.diffuse(wo_up, wi);
        Sample::new(wi, f, self.pdf_lobes(wo_up, wi), FLAG_REFLECTION)
    }

    fn pdf_upper(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.pdf_lobes(wo, wi)
    }
}
