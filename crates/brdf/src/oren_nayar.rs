//! The full Oren–Nayar model. Twin: `shaders/brdf/oren_nayar.wgsl`.
//!
//! Oren & Nayar 1994, "Generalization of Lambert's Reflectance Model", SIGGRAPH, eqs. 27–30:
//! the functional approximation with all three C terms and the interreflection term, not only
//! the "qualitative" model. With α = max(θi, θo), β = min(θi, θo), Δφ = φi − φo, σ in radians:
//!
//! ```text
//! L1/(E0 cos θi) = ρ/π [C1 + cos Δφ · C2 · tan β + (1 − |cos Δφ|) C3 tan((α + β)/2)]
//! C1 = 1 − 0.5 σ²/(σ² + 0.33)
//! C2 = 0.45 σ²/(σ² + 0.09) · (sin α               if cos Δφ ≥ 0
//!                            sin α − (2β/π)³      otherwise)
//! C3 = 0.125 σ²/(σ² + 0.09) · (4αβ/π²)²
//! L2/(E0 cos θi) = 0.17 ρ²/π · σ²/(σ² + 0.13) · (1 − cos Δφ (2β/π)²)
//! ```
//!
//! For cos Δφ < 0, C2's factor sin α − (2β/π)³ is evaluated as
//! (1 − b)(1 + b + b²) − cos²α/(1 + sin α), b = 2β/π, 1 − b = (2/π)·atan2(cos β, sin β): the
//! same value, but at grazing both sin α and b³ → 1 while tan β → ∞, and the direct difference
//! lost all its digits there (1.8% error of f on one side against the other).
//!
//! Likewise 1 − |cos Δφ| is evaluated as sin²Δφ/(1 + |cos Δφ|) with sin Δφ from the cross
//! product, since tan((α+β)/2) (up to 10⁷ at grazing) multiplies it.
//!
//! f = (L1 + L2)/(E0 cos θi) is symmetric in (θi, θo) and in Δφ, so reciprocal. tan β and
//! tan((α+β)/2) are written as sin/cos ratios ((sin α + sin β)/(cos α + cos β) for the half
//! angle) with the cosine floored at 1e-7, so the grazing limit is large but finite (the
//! physical integrand f·cos θi stays bounded). cos Δφ = (wo·wi)_xy / (sin θo sin θi), taken as 0
//! when either sine is 0 (every term it multiplies then vanishes).
//!
//! Energy: the 1994 functional approximation is not energy conserving for near-white ρ: its
//! directional albedo rises above 1 toward grazing (measured here: 1.05 at θo → 90° for ρ = 1,
//! σ = 0.3). So that the model never creates energy, [`OrenNayar::new`] integrates the albedo
//! per channel on 16 θo nodes ([`OrenNayar::albedo`]) and scales the lobe by
//! 1 / max(1, max albedo) — a constant, so reciprocity is kept, and exactly 1 (the published
//! model) whenever the model conserves energy, which is every case with ρ ≲ 0.95.

use crate::bsdf::{FLAG_REFLECTION, Sample, UpperBxdf};
use crate::frame::sin2_theta;
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_2_PI};

/// Oren–Nayar rough diffuse reflector (two-sided).
#[derive(Clone, Debug, PartialEq)]
pub struct OrenNayar {
    pub reflectance: Vec3,
    /// Standard deviation of facet slope angles, radians.
    pub sigma: f32,
    /// Per-channel energy scale (1 unless the published model would exceed albedo 1).
    pub scale: Vec3,
}

/// Cosine floor that keeps tan β and tan((α+β)/2) finite at grazing.
const COS_FLOOR: f32 = 1e-7;

impl OrenNayar {
    /// The model with its energy scale (see the module doc).
    pub fn new(reflectance: Vec3, sigma: f32) -> Self {
        let mut on = Self {
            reflectance,
            sigma,
            scale: Vec3::ONE,
        };
        let mut max_albedo = Vec3::ZERO;
        for j in 0..16 {
            let x = j as f32 / 15.0;
            max_albedo = max_albedo.max(on.albedo(x * x));
        }
        on.scale = Vec3::ONE / max_albedo.max(Vec3::ONE);
        on
    }

    /// Directional albedo at cos θo = μ by quadrature in (θi, φi): 4 Gauss–Legendre panels of 16
    /// nodes in θi (the integrand f cos θi sin θi stays bounded at the horizon, where f itself
    /// grows like 1/cos θi — cosine-weighted sampling converges slowly there) times 32 midpoint
    /// nodes in φi over [0, π], doubled by symmetry.
    pub fn albedo(&self, mu: f32) -> Vec3 {
        use crate::special::{GL16_W, GL16_X};
        use std::f32::consts::{FRAC_PI_8, PI};
        let wo = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
        const PHI: usize = 32;
        let mut sum = glam::DVec3::ZERO;
        for panel in 0..4 {
            for (x, w) in GL16_X.iter().zip(GL16_W.iter()) {
                let theta = FRAC_PI_8 * (panel as f32 + x);
                let (st, ct) = theta.sin_cos();
                let mut ring = glam::DVec3::ZERO;
                for k in 0..PHI {
                    let phi = PI * (k as f32 + 0.5) / PHI as f32;
                    let wi = Vec3::new(st * phi.cos(), st * phi.sin(), ct);
                    ring += self.eval_lobes(wo, wi).as_dvec3();
                }
                let jac = (w * FRAC_PI_8 * ct * st) as f64 * 2.0 * (PI as f64) / PHI as f64;
                sum += ring * jac;
            }
        }
        sum.as_vec3()
    }

    /// f for both directions in the upper hemisphere (the 1994 model's lobes).
    fn eval_lobes(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let s2 = self.sigma * self.sigma;
        let c1 = 1.0 - 0.5 * s2 / (s2 + 0.33);
        let k2 = 0.45 * s2 / (s2 + 0.09);
        let k3 = 0.125 * s2 / (s2 + 0.09);
        let k_l2 = 0.17 * s2 / (s2 + 0.13);

        let sin_o = sin2_theta(wo).sqrt();
        let sin_i = sin2_theta(wi).sqrt();
        let (cos_o, cos_i) = (wo.z.max(0.0), wi.z.max(0.0));
        let theta_o = sin_o.atan2(cos_o);
        let theta_i = sin_i.atan2(cos_i);
        let cos_dphi = if sin_o > 0.0 && sin_i > 0.0 {
            ((wo.x * wi.x + wo.y * wi.y) / (sin_o * sin_i)).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        // 1 − |cos Δφ| = sin²Δφ / (1 + |cos Δφ|), sin Δφ = (wo × wi)_z / (sin θo sin θi) (the
        // same value by Lagrange's identity): near cos Δφ = ±1 the direct difference is only the
        // rounding of cos Δφ, which tan((α + β)/2) (up to 1/COS_FLOOR at grazing) amplifies.
        let one_minus_abs_cos = if sin_o > 0.0 && sin_i > 0.0 {
            let sin_dphi = (wo.x * wi.y - wo.y * wi.x) / (sin_o * sin_i);
            (sin_dphi * sin_dphi / (1.0 + cos_dphi.abs())).min(1.0)
        } else {
            1.0
        };
        // α = larger polar angle, β = smaller, decided on the exact cosines rather than on the
        // rounded angles (two grazing angles round to the same f32 and the twins' atan2 may
        // order them differently, which swaps the floored tan β).
        let (alpha, beta, sin_a, sin_b, cos_a, cos_b) = if cos_i < cos_o {
            (theta_i, theta_o, sin_i, sin_o, cos_i, cos_o)
        } else {
            (theta_o, theta_i, sin_o, sin_i, cos_o, cos_i)
        };
        let tan_beta = sin_b / cos_b.max(COS_FLOOR);
        let tan_half = (sin_a + sin_b) / (cos_a + cos_b).max(COS_FLOOR);
        let two_beta_pi = FRAC_2_PI * beta;
        let c2 = if cos_dphi >= 0.0 {
            k2 * sin_a
        } else {
            // sin α − b³ (b = 2β/π) without cancellation at grazing, where both → 1 and tan β
            // → ∞ multiplies their difference: (1 − b)(1 + b + b²) − cos²α/(1 + sin α), with
            // 1 − b = (2/π)(π/2 − β) and π/2 − β = atan2(cos β, sin β).
            let one_minus_b = FRAC_2_PI * cos_b.atan2(sin_b);
            k2 * (one_minus_b * (1.0 + two_beta_pi + two_beta_pi * two_beta_pi)
                - cos_a * cos_a / (1.0 + sin_a))
        };
        let ab = 4.0 * alpha * beta * FRAC_1_PI * FRAC_1_PI;
        let c3 = k3 * ab * ab;
        let l1 = c1 + cos_dphi * c2 * tan_beta + one_minus_abs_cos * c3 * tan_half;
        let l2 = k_l2 * (1.0 - cos_dphi * two_beta_pi * two_beta_pi);
        let rho = self.reflectance;
        (rho * l1.max(0.0) + rho * rho * l2.max(0.0)) * self.scale * FRAC_1_PI
    }
}

impl UpperBxdf for OrenNayar {
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_lobes(wo, wi)
    }

    fn sample_upper(&self, wo: Vec3, _uc: f32, u: Vec2) -> Option<Sample> {
        let wi = square_to_cosine_hemisphere(u);
        if wi.z == 0.0 {
            return None;
        }
        let f = self.eval_lobes(wo, wi);
        let pdf = cosine_hemisphere_pdf(wi.z);
        // weight = f |cos| / (|cos|/π) = π f.
        Some(Sample {
            wi,
            f,
            pdf,
            weight: f * std::f32::consts::PI,
            flags: FLAG_REFLECTION,
        })
    }

    fn pdf_upper(&self, _wo: Vec3, wi: Vec3) -> f32 {
        cosine_hemisphere_pdf(wi.z)
    }
}
