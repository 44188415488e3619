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
//! included): exactly F(μ) for a smooth coat, else integrated per material at 32 μ nodes (μ = x², x uniform; see `multiscatter::lobe_albedo`),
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
use crate::fresnel::{FresnelMode, fresnel_dielectric, fresnel_dielectric_mode};
use crate::lane::{Lane, V3};
use crate::masking::Masking;
use crate::microfacet::{BeckmannNdf, GgxNdf, LaneNdf, Microfacet, NdfLanes, reflection_lanes};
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
    /// The fused lane kernel (rough GGX or Beckmann coat, exact Fresnel, Smith correlated
    /// masking, visible-normal sampling), derived from the fields above by [`Plastic::new`].
    pub lanes: Option<PlasticLanes>,
}

/// Probability of sampling the coating at coat albedo `e` = E(μo) for the mean base albedo
/// `rho_mean`: e / (e + (1 − e) ρ̄), 1 where both vanish (lanes; scalar and batch paths).
#[inline(always)]
fn spec_prob_lanes<L: Lane>(e: L, rho_mean: f32) -> L {
    let d = (L::splat(1.0) - e) * L::splat(rho_mean);
    let s = e + d;
    L::select(s.gt(L::splat(0.0)), e / s, L::splat(1.0))
}

/// The diffuse lobe's per-material factor q = ρ / (π η² (1 − ρ (1 − T_int))) per channel, in
/// the form q = ρ / (π (η² (1 − ρ) + ρ (1 − E_avg))) (T_int = (1 − E_avg)/η² multiplied out):
/// no cancellation when ρ = 1 and T_int is below an ulp of 1 (η ≫ 1, or E_avg → 1), where
/// the first form divided 0 by 0. The denominator is ≥ 0 for ρ ≤ 1 and E_avg ≤ 1; where it is
/// 0 (ρ = 1 and a coat that reflects everything) no light enters and q = 0. Twin:
/// `plastic_diffuse_factor` in `shaders/brdf/plastic.wgsl`.
#[inline]
pub fn diffuse_factor(rho: Vec3, eta: f32, e_avg: f32) -> Vec3 {
    let d = (Vec3::ONE - rho) * (eta * eta) + rho * (1.0 - e_avg);
    let q = rho / (std::f32::consts::PI * d);
    Vec3::select(d.cmpgt(Vec3::ZERO), q, Vec3::ZERO)
}

/// The fused eval + pdf kernel of a rough plastic (the module's formulas) for a coat
/// distribution `N` ([`GgxNdf`] or [`BeckmannNdf`]) with exact Fresnel: one definition for the
/// scalar path (`f32`) and the batch path (`F32s`). Per-material constants: the diffuse
/// factor q = ρ / (π η² (1 − ρ (1 − T_int))) per channel and the mean ρ̄.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughPlastic<N> {
    pub ndf: N,
    pub eta: f32,
    pub curve: EnergyCurve,
    pub diffuse: [f32; 3],
    pub rho_mean: f32,
}

impl<N: LaneNdf> RoughPlastic<N> {
    /// Fused f and pdf, two-sided (each pair mirrored to the upper hemisphere):
    ///
    /// ```text
    /// f   = F(wo·m) D/Vd + q (1 − E(c_o)) (1 − E(c_i))
    /// pdf = P D/Pd + (1 − P) c_i/π,   P = E(c_o) / (E(c_o) + (1 − E(c_o)) ρ̄)
    /// ```
    ///
    /// with D/Vd, D/Pd and m = h/|h| from [`reflection_lanes`]; both 0 for pairs on opposite
    /// sides or on the horizon, the coat's pdf term also where wo·h ≤ 0.
    #[inline(always)]
    pub fn eval_pdf<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (V3<L>, L) {
        let zero = L::splat(0.0);
        let one = L::splat(1.0);
        let (valid, dv, pdf_spec, cos) = reflection_lanes(&self.ndf, wo, wi);
        let spec = fresnel_dielectric(cos.cos(), self.eta) * dv;
        let (co, ci) = (wo.z.abs(), wi.z.abs());
        let eo = self.curve.eval_lanes(co);
        let k = (one - eo) * (one - self.curve.eval_lanes(ci));
        let q = self.diffuse;
        let f = V3::new(
            spec + L::splat(q[0]) * k,
            spec + L::splat(q[1]) * k,
            spec + L::splat(q[2]) * k,
        );
        let ps = spec_prob_lanes(eo, self.rho_mean);
        let pdf = ps * pdf_spec + (one - ps) * (ci * L::splat(FRAC_1_PI));
        (
            V3::select(valid, f, V3::splat([0.0; 3])),
            L::select(valid, pdf, zero),
        )
    }
}

/// The lane kernel of a plastic, when it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlasticLanes {
    Ggx(RoughPlastic<GgxNdf>),
    Beckmann(RoughPlastic<BeckmannNdf>),
}

impl PlasticLanes {
    /// The kernel of a rough plastic with exact Fresnel, Smith correlated masking and a coat
    /// distribution with a lane form ([`Microfacet::lanes`]).
    fn new(p: &Plastic) -> Option<Self> {
        if p.masking != Masking::SmithCorrelated || p.fresnel != FresnelMode::Exact {
            return None;
        }
        let q = diffuse_factor(p.reflectance, p.eta, p.curve.e_avg);
        let (eta, curve, diffuse, rho_mean) = (p.eta, p.curve, q.to_array(), p.rho_mean());
        Some(match p.mf.lanes()? {
            NdfLanes::Ggx(ndf) => PlasticLanes::Ggx(RoughPlastic {
                ndf,
                eta,
                curve,
                diffuse,
                rho_mean,
            }),
            NdfLanes::Beckmann(ndf) => PlasticLanes::Beckmann(RoughPlastic {
                ndf,
                eta,
                curve,
                diffuse,
                rho_mean,
            }),
        })
    }

    /// The kernel on one lane.
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let (wo, wi) = (V3::from_vec3(wo), V3::from_vec3(wi));
        let (f, p) = match self {
            PlasticLanes::Ggx(k) => k.eval_pdf(wo, wi),
            PlasticLanes::Beckmann(k) => k.eval_pdf(wo, wi),
        };
        (f.to_vec3(), p)
    }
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
            lanes: None,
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
        if mf.effectively_smooth() {
            // A smooth coat's E_avg is F̄ = 2∫₀¹ F(μ) μ dμ, by the same quadrature as the
            // conductor's F_avg (the interpolant of 32 nodes of F is ~1e-4 off).
            p.curve.e_avg =
                crate::multiscatter::fresnel_average(|c| Vec3::splat(p.fresnel_at(c))).x;
        }
        p.lanes = PlasticLanes::new(&p);
        p
    }

    /// The mean base albedo ρ̄ (the lobe choice weighs the diffuse lobe by it).
    #[inline]
    fn rho_mean(&self) -> f32 {
        self.reflectance.element_sum() / 3.0
    }

    /// E(μ), the coating's reflection albedo: exactly F(μ) for a smooth coat (the 32-node
    /// interpolant of F was 12–25% off for μ < 0.01), else the integrated curve.
    #[inline]
    fn coat_albedo(&self, mu: f32) -> f32 {
        if self.mf.effectively_smooth() {
            self.fresnel_at(mu)
        } else {
            self.curve.eval(mu)
        }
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
        let k = (1.0 - self.coat_albedo(wo.z)) * (1.0 - self.coat_albedo(wi.z));
        diffuse_factor(self.reflectance, self.eta, self.curve.e_avg) * k
    }

    /// Probability of sampling the coating at μo.
    #[inline]
    fn spec_prob(&self, mu_o: f32) -> f32 {
        spec_prob_lanes(self.coat_albedo(mu_o), self.rho_mean())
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
        if let Some(k) = &self.lanes {
            return k.eval_pdf(wo, wi).0;
        }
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
        if let Some(k) = &self.lanes {
            let (f, pdf) = k.eval_pdf(wo_up, wi);
            return Sample::new(wi, f, pdf, FLAG_REFLECTION);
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
        match &self.lanes {
            Some(k) => k.eval_pdf(wo, wi).1,
            None => self.pdf_lobes(wo, wi),
        }
    }

    #[inline]
    fn eval_pdf_upper(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        match &self.lanes {
            Some(k) => k.eval_pdf(wo, wi),
            None => (self.eval_upper(wo, wi), self.pdf_lobes(wo, wi)),
        }
    }
}

#[cfg(test)]
mod tests {
    //! The smooth coat against its closed form in f64, written here from the physics rather
    //! than from the code above (Fresnel from Born & Wolf; F̄ by direct quadrature).
    use super::*;
    use crate::bsdf::Bxdf;
    use crate::microfacet::DistributionKind;

    /// Unpolarised dielectric Fresnel reflectance at cosine `c` for relative IOR `eta`
    /// (transmitted-side / incident-side), 1 under total internal reflection.
    fn fresnel_f64(c: f64, eta: f64) -> f64 {
        let st2 = (1.0 - c * c) / (eta * eta);
        if st2 >= 1.0 {
            return 1.0;
        }
        let ct = (1.0 - st2).sqrt();
        let rs = (c - eta * ct) / (c + eta * ct);
        let rp = (eta * c - ct) / (eta * c + ct);
        0.5 * (rs * rs + rp * rp)
    }

    /// F̄_dr,int = 2∫₀¹ F(μ, 1/η) μ dμ seen from inside the coat: μc² from the TIR range
    /// [0, μc], μc = √(1 − 1/η²), plus Simpson (4000 panels) on [μc, 1] in μ = μc + (1 − μc)t²,
    /// which removes the √(μ − μc) edge of F at the critical angle (error ≪ 1e-10).
    fn fdr_internal(eta: f64) -> f64 {
        let mu_c = (1.0 - 1.0 / (eta * eta)).max(0.0).sqrt();
        let n = 4000;
        let h = 1.0 / n as f64;
        let g = |t: f64| {
            let mu = mu_c + (1.0 - mu_c) * t * t;
            2.0 * fresnel_f64(mu, 1.0 / eta) * mu * 2.0 * (1.0 - mu_c) * t
        };
        let mut s = g(0.0) + g(1.0);
        for i in 1..n {
            s += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        mu_c * mu_c + s * h / 3.0
    }

    fn dir(mu: f64, phi: f64) -> Vec3 {
        let s = (1.0 - mu * mu).sqrt();
        Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, mu as f32)
    }

    /// Smooth-coat plastic diffuse lobe = ρ(1 − F(μo))(1 − F(μi)) / (π η² (1 − ρ F̄_dr,int))
    /// (the classic smooth plastic; Mitsuba 3 `plastic`), both sides, every cosine down to 1e-3.
    ///
    /// Tolerance: relative 1e-4 (the crate's f32 target) plus the f32 cancellation in each
    /// 1 − F: F is ~20 f32 operations of ½ ulp each, so |δF| ≤ 20·2⁻²⁴ ≈ 1.2e-6 absolute,
    /// i.e. a relative 1.2e-6/(1 − F) per factor (≈ 2.5e-4 at μ = 1e-3, η = 1.5 where
    /// 1 − F ≈ 5e-3). The 32-node table this replaced was 12–25% off at μ < 0.01.
    #[test]
    fn smooth_coat_matches_the_closed_form() {
        let mut worst = 0.0_f64;
        for eta in [1.33_f64, 1.5, 2.0] {
            let fdr = fdr_internal(eta);
            for rho in [0.2_f64, 0.8, 1.0] {
                let p = Plastic::new(
                    Microfacet::new(DistributionKind::Ggx, 0.0, 0.0),
                    Masking::SmithCorrelated,
                    FresnelMode::Exact,
                    eta as f32,
                    Vec3::splat(rho as f32),
                );
                for mo in [1e-3_f64, 3e-3, 0.01, 0.05, 0.1, 0.3, 0.7, 1.0] {
                    for mi in [1e-3_f64, 4e-3, 0.02, 0.2, 0.5, 0.9, 1.0] {
                        let (wo, wi) = (dir(mo, 0.3), dir(mi, 2.0));
                        let (mo, mi) = (f64::from(wo.z), f64::from(wi.z));
                        let (fo, fi) = (fresnel_f64(mo, eta), fresnel_f64(mi, eta));
                        let exact = rho * (1.0 - fo) * (1.0 - fi)
                            / (std::f64::consts::PI * eta * eta * (1.0 - rho * fdr));
                        let tol = 1e-4 + 1.2e-6 / (1.0 - fo) + 1.2e-6 / (1.0 - fi);
                        for (a, b) in [(wo, wi), (-wo, -wi)] {
                            let got = f64::from(p.eval(a, b).x);
                            let rel = (got - exact).abs() / exact;
                            worst = worst.max(rel);
                            assert!(
                                rel <= tol,
                                "η {eta} ρ {rho} μo {mo} μi {mi} wo.z {}: {got} vs {exact} (rel {rel:.2e}, tol {tol:.2e})",
                                a.z
                            );
                        }
                    }
                }
            }
        }
        println!("smooth plastic: worst relative error {worst:.2e}");
    }
}
