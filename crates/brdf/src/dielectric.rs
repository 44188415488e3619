//! Smooth and rough dielectrics. Twin: `shaders/brdf/dielectric.wgsl`.
//!
//! Rough: Walter, Marschner, Li & Torrance 2007, "Microfacet Models for Refraction through Rough
//! Surfaces": reflection eq. 20 and transmission eq. 21, in radiance mode,
//!
//! ```text
//! f_r = F D G / (4 |cos θo| |cos θi|),                       m = ±normalize(wo + wi)
//! f_t = |wi·m| |wo·m| (1 − F) D G / (|cos θi| |cos θo| (wi·m + wo·m/η')²) / η'²,
//!       m = ±normalize(η' wi + wo),  η' = η(wi side)/η(wo side)
//! ```
//!
//! (the 1/η'² is the radiance-transport factor of Veach 1997 §5.2, as in pbrt-v4 and Mitsuba 3),
//! half vectors flipped into the upper hemisphere and back-facing microfacets rejected
//! (wo·m and wi·m must lie on the sides of wo and wi). In f_t, 1 − F is computed from both facet
//! cosines (exact mode: the transmittance formula; Schlick: the cosine on the rarer side), not
//! through Snell's law, which lost 1% in f32 near the critical angle and broke reciprocity. The lobe is chosen with probability F
//! (reflection) or 1 − F (transmission) at the sampled facet; the pdfs carry the Jacobians
//! 1/(4|wo·m|) and |wi·m|/(wi·m + wo·m/η')² (Walter eqs. 14, 17). This is pbrt-v4's
//! `DielectricBxDF`, which the conventions follow exactly.
//!
//! Smooth (max α < `SMOOTH_ALPHA`) and index-matched (η = 1) interfaces are delta lobes; at η = 1
//! the interface is absent in every Fresnel mode: light passes straight through with weight 1.

use crate::bsdf::{Bxdf, FLAG_DELTA, FLAG_REFLECTION, FLAG_TRANSMISSION, Sample};
use crate::frame::{on_horizon, opposite_sides, refract, same_side};
use crate::fresnel::fresnel_dielectric;
use crate::fresnel::{
    FresnelMode, f0_from_ior, fresnel_dielectric_mode, fresnel_dielectric_transmittance,
    fresnel_schlick,
};
use crate::lane::{Lane, V3};
use crate::masking::{Masking, g2};
use crate::microfacet::{BeckmannNdf, GgxNdf, LaneNdf, Microfacet, NdfLanes};
use glam::{Vec2, Vec3};

/// A dielectric interface with relative IOR `eta = η_inside / η_outside` (inside = −z).
#[derive(Clone, Debug, PartialEq)]
pub struct Dielectric {
    pub mf: Microfacet,
    pub masking: Masking,
    pub fresnel: FresnelMode,
    pub eta: f32,
}

/// η' = η(wi side)/η(wo side) of the pair (cos θo, cos θi): 1 on the same side, η when wo is
/// outside (cos θo > 0), else 1/η (the radiance-mode transmission scales by 1/η'²). Twin:
/// `shaders/brdf/dielectric.wgsl` `dielectric_etap`, which the path integrator also calls.
pub fn etap(eta: f32, co: f32, ci: f32) -> f32 {
    if same_side(co, ci) {
        1.0
    } else if co > 0.0 {
        eta
    } else {
        1.0 / eta
    }
}

impl Dielectric {
    /// Delta behaviour: smooth or index-matched.
    #[inline]
    pub fn is_specular(&self) -> bool {
        self.eta == 1.0 || self.mf.effectively_smooth()
    }

    #[inline]
    fn fresnel(&self, cos_i: f32) -> f32 {
        if self.eta == 1.0 {
            return 0.0;
        }
        fresnel_dielectric_mode(self.fresnel, cos_i, self.eta)
    }

    /// The generalized half vector of (wo, wi), upper hemisphere, and η'; `None` when
    /// degenerate or the facet is back-facing for either direction.
    fn half_vector(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, f32, bool)> {
        let (co, ci) = (wo.z, wi.z);
        if on_horizon(co) || on_horizon(ci) {
            return None;
        }
        // Same side by the signs: the product co·ci underflows to 0 below |cos| ≈ 1e-19 and
        // would send a same-side pair down the transmission branch.
        let reflect = same_side(co, ci);
        let etap = etap(self.eta, co, ci);
        let h = wi * etap + wo;
        let len2 = h.length_squared();
        if len2 == 0.0 {
            return None;
        }
        let mut m = h / len2.sqrt();
        if m.z < 0.0 {
            m = -m;
        }
        if opposite_sides(m.dot(wi), ci) || opposite_sides(m.dot(wo), co) {
            return None;
        }
        Some((m, etap, reflect))
    }

    /// f (one channel) and pdf of the rough lobe: the lane kernel where there is one
    /// ([`DielectricLanes`]), else the general form below.
    pub fn eval_rough(&self, wo: Vec3, wi: Vec3) -> (f32, f32) {
        if let Some(k) = DielectricLanes::new(self) {
            return k.eval_pdf(wo, wi);
        }
        let Some((m, etap, reflect)) = self.half_vector(wo, wi) else {
            return (0.0, 0.0);
        };
        let (co, ci) = (wo.z, wi.z);
        // F at the facet decides the lobe in `sample`; the pdf uses exactly that probability.
        let f = self.fresnel(wo.dot(m));
        let d = self.mf.d(m);
        let g = g2(&self.mf, self.masking, wo, wi, m);
        let pdf_m = self.mf.pdf_wm(wo, m);
        let (r, t) = (f, 1.0 - f);
        if r + t <= 0.0 {
            return (0.0, 0.0);
        }
        if reflect {
            // Divided one cosine at a time: 4·co·ci underflows to 0 when both are below ≈ 1e-19.
            let v = d * f * (g / (4.0 * co).abs()) / ci.abs();
            let pdf = pdf_m / (4.0 * wo.dot(m).abs()) * r / (r + t);
            (v, pdf)
        } else {
            let im = wi.dot(m);
            let om = wo.dot(m);
            // (wi·m + wo·m/η')² = |η' wi + wo|²/η'² exactly (m = ±h/|h|, h = η' wi + wo):
            // the sum cancels when written out, the squared length does not.
            let denom = (wi * etap + wo).length_squared() / (etap * etap);
            if denom == 0.0 {
                return (0.0, 0.0);
            }
            // The value uses the transmittance from both facet cosines, which keeps full
            // precision near the critical angle and is exactly reciprocal (see fresnel.rs).
            let tv = match self.fresnel {
                FresnelMode::Exact => fresnel_dielectric_transmittance(om, im, etap),
                // Schlick's cosine is the one on the rarer side: take it from the geometry.
                FresnelMode::Schlick => {
                    let c = if etap >= 1.0 { om.abs() } else { im.abs() };
                    1.0 - fresnel_schlick(Vec3::splat(f0_from_ior(self.eta)), c).x
                }
                FresnelMode::None => t,
            };
            let v = d * tv * g * (im * om / (ci * co * denom)).abs() / (etap * etap);
            let pdf = pdf_m * im.abs() / denom * t / (r + t);
            (v, pdf)
        }
    }
}

/// The fused eval + pdf kernel of a rough dielectric with exact Fresnel, Smith height-correlated
/// masking and visible-normal sampling for a distribution `N` ([`GgxNdf`] or [`BeckmannNdf`]):
/// one definition for the scalar path (`f32`, [`Dielectric::eval_rough`]) and the batch path
/// (`F32s`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughDielectric<N> {
    pub ndf: N,
    /// η = η_inside/η_outside and 1/η.
    pub eta: f32,
    pub inv_eta: f32,
}

impl<N: LaneNdf> RoughDielectric<N> {
    /// f and pdf of the module's formulas, branch-free per lane: with η' = η(wi side)/η(wo side)
    /// (1 for reflection), h = η' wi + wo flipped to h_z ≥ 0, m = h/|h|, (Vd, Pd) of
    /// [`LaneNdf::vis_pdf_den`] (1/Vd = G2/(4 c_o c_i), 1/Pd = G1(wo)/(4 c_o)), F = F(wo·m):
    ///
    /// ```text
    /// reflection:    f = F D / Vd,                          pdf = F D / Pd
    /// transmission:  f = 4 D T |wi·m| |wo·m| / (Vd s η'²),  pdf = 4 (1 − F) D |wo·m| |wi·m| / (Pd s)
    ///                s = (wi·m + wo·m/η')² = |h|²/η'²,  T = the transmittance from both facet cosines
    /// ```
    ///
    /// (Walter et al. 2007 eqs. 14, 17, 20, 21: the visible-normal pdf G1 D |wo·m|/c_o times the
    /// Jacobians, times the lobe probability F or 1 − F). Both 0 when a direction is on the
    /// horizon, h = 0, the facet is back-facing for either direction, or s = 0.
    #[inline(always)]
    pub fn eval_pdf<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (L, L) {
        let zero = L::splat(0.0);
        let one = L::splat(1.0);
        // By the signs, not the product (which underflows for |cos| below ≈ 1e-19).
        let reflect = same_side(wo.z, wi.z);
        let from_out = wo.z.gt(zero);
        let etap = L::select(
            reflect,
            one,
            L::select(from_out, L::splat(self.eta), L::splat(self.inv_eta)),
        );
        let h = V3::new(wi.x * etap + wo.x, wi.y * etap + wo.y, wi.z * etap + wo.z);
        let len2 = h.dot(h);
        let h = V3::select(h.z.lt(zero), V3::new(-h.x, -h.y, -h.z), h);
        // m = h/|h| divided out per component, as the WGSL twin does: near the critical angle
        // F(wo·m) is ill-conditioned (1 − F in the transmission pdf amplifies an ulp of wo·m
        // ~10³ times), so both twins round wo·m identically.
        let len = len2.sqrt();
        let m = V3::new(h.x / len, h.y / len, h.z / len);
        let om = wo.dot(m);
        let im = wi.dot(m);
        // Off the horizon (frame::COS_HORIZON): reflection or transmission, never neither.
        let ok = (reflect | opposite_sides(wo.z, wi.z))
            & len2.gt(zero)
            & !opposite_sides(im, wi.z)
            & !opposite_sides(om, wo.z);
        let (co, ci) = (wo.z.abs(), wi.z.abs());
        let d = self.ndf.d(h, len2);
        let (vd, pd) = self
            .ndf
            .vis_pdf_den(V3::new(wo.x, wo.y, co), V3::new(wi.x, wi.y, ci));
        let fr = fresnel_dielectric(om, self.eta);
        // Reflection.
        let fd = fr * d;
        let f_r = fd / vd;
        let p_r = fd / pd;
        // Transmission.
        // s = (wi·m + wo·m/η')² = |h|²/η'² exactly: no cancellation (the WGSL twin's form).
        let s = len2 / (etap * etap);
        let (oma, ima) = (om.abs(), im.abs());
        let tv = fresnel_dielectric_transmittance(om, im, etap);
        let dm = L::splat(4.0) * d * oma * ima;
        let f_t = dm * tv / (vd * s * etap * etap);
        let p_t = dm * (one - fr) / (pd * s);
        let ok_t = ok & s.gt(zero);
        let f = L::select(
            reflect,
            L::select(ok, f_r, zero),
            L::select(ok_t, f_t, zero),
        );
        let p = L::select(
            reflect,
            L::select(ok, p_r, zero),
            L::select(ok_t, p_t, zero),
        );
        (f, p)
    }
}

/// The lane kernel of a dielectric, when it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DielectricLanes {
    Ggx(RoughDielectric<GgxNdf>),
    Beckmann(RoughDielectric<BeckmannNdf>),
}

impl DielectricLanes {
    /// The kernel of a rough (η ≠ 1) dielectric with exact Fresnel, Smith correlated masking
    /// and a distribution with a lane form ([`Microfacet::lanes`]).
    pub fn new(d: &Dielectric) -> Option<Self> {
        if d.is_specular()
            || d.masking != Masking::SmithCorrelated
            || d.fresnel != FresnelMode::Exact
        {
            return None;
        }
        let (eta, inv_eta) = (d.eta, 1.0 / d.eta);
        Some(match d.mf.lanes()? {
            NdfLanes::Ggx(ndf) => DielectricLanes::Ggx(RoughDielectric { ndf, eta, inv_eta }),
            NdfLanes::Beckmann(ndf) => {
                DielectricLanes::Beckmann(RoughDielectric { ndf, eta, inv_eta })
            }
        })
    }

    /// The kernel on one lane.
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (f32, f32) {
        let (wo, wi) = (V3::from_vec3(wo), V3::from_vec3(wi));
        match self {
            DielectricLanes::Ggx(k) => k.eval_pdf(wo, wi),
            DielectricLanes::Beckmann(k) => k.eval_pdf(wo, wi),
        }
    }
}

impl Bxdf for Dielectric {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.is_specular() {
            return Vec3::ZERO;
        }
        Vec3::splat(self.eval_rough(wo, wi).0)
    }

    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<Sample> {
        if on_horizon(wo.z) {
            return None;
        }
        if self.is_specular() {
            let r = self.fresnel(wo.z);
            let t = 1.0 - r;
            if r + t <= 0.0 {
                return None;
            }
            let pr = r / (r + t);
            if uc < pr {
                let wi = Vec3::new(-wo.x, -wo.y, wo.z);
                return Some(Sample {
                    wi,
                    f: Vec3::splat(r / wi.z.abs()),
                    pdf: pr,
                    weight: Vec3::splat(r + t),
                    flags: FLAG_REFLECTION | FLAG_DELTA,
                });
            }
            // Index-matched: straight through (Snell's law in f32 would report TIR at grazing).
            let (wi, etap) = if self.eta == 1.0 {
                (-wo, 1.0)
            } else {
                refract(wo, Vec3::Z, self.eta)?
            };
            if on_horizon(wi.z) {
                return None;
            }
            let ft = t / wi.z.abs() / (etap * etap);
            return Some(Sample {
                wi,
                f: Vec3::splat(ft),
                pdf: 1.0 - pr,
                weight: Vec3::splat((r + t) / (etap * etap)),
                flags: FLAG_TRANSMISSION | FLAG_DELTA,
            });
        }
        let m = self.mf.sample_wm(wo, u);
        let om = wo.dot(m);
        if om == 0.0 {
            return None;
        }
        let r = self.fresnel(om);
        let t = 1.0 - r;
        let wi = if uc < r / (r + t) {
            let wi = crate::frame::reflect(wo, m);
            if !same_side(wi.z, wo.z) {
                return None;
            }
            wi
        } else {
            let (wi, _) = refract(wo, m, self.eta)?;
            if !opposite_sides(wi.z, wo.z) {
                return None;
            }
            wi
        };
        let wi = wi.normalize();
        let (f, pdf) = self.eval_rough(wo, wi);
        let flags = if same_side(wi.z, wo.z) {
            FLAG_REFLECTION
        } else {
            FLAG_TRANSMISSION
        };
        Sample::new(wi, Vec3::splat(f), pdf, flags)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_specular() {
            return 0.0;
        }
        self.eval_rough(wo, wi).1
    }
}
