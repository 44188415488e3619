//! Lambertian reflection f = ρ/π (Lambert 1760), cosine-weighted sampling.
//! Twin: `shaders/brdf/lambert.wgsl`.

use crate::bsdf::{Bxdf, FLAG_REFLECTION, Sample, flip_z, to_upper};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Lambertian diffuse reflector with albedo ρ ∈ [0, 1]³ (two-sided).
#[derive(Clone, Debug, PartialEq)]
pub struct Lambert {
    pub reflectance: Vec3,
}

impl Bxdf for Lambert {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match to_upper(wo, wi) {
            Some(_) => self.reflectance * FRAC_1_PI,
            None => Vec3::ZERO,
        }
    }

    fn sample(&self, wo: Vec3, _uc: f32, u: Vec2) -> Option<Sample> {
        if wo.z == 0.0 {
            return None;
        }
        let mut wi = square_to_cosine_hemisphere(u);
        if wo.z < 0.0 {
            wi = flip_z(wi);
        }
        if wi.z == 0.0 {
            return None;
        }
        let pdf = cosine_hemisphere_pdf(wi.z);
        // weight = (ρ/π)|cos|/(|cos|/π) = ρ exactly.
        Some(Sample {
            wi,
            f: self.reflectance * FRAC_1_PI,
            pdf,
            weight: self.reflectance,
            flags: FLAG_REFLECTION,
        })
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match to_upper(wo, wi) {
            Some((_, wi)) => cosine_hemisphere_pdf(wi.z),
            None => 0.0,
        }
    }
}
