//! Lambertian reflection f = ρ/π (Lambert 1760), cosine-weighted sampling.
//! Twin: `shaders/brdf/lambert.wgsl`.

use crate::bsdf::{FLAG_REFLECTION, Sample, UpperBxdf};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Lambertian diffuse reflector with albedo ρ ∈ [0, 1]³ (two-sided).
#[derive(Clone, Debug, PartialEq)]
pub struct Lambert {
    pub reflectance: Vec3,
}

impl UpperBxdf for Lambert {
    fn eval_upper(&self, _wo: Vec3, _wi: Vec3) -> Vec3 {
        self.reflectance * FRAC_1_PI
    }

    fn sample_upper(&self, _wo: Vec3, _uc: f32, u: Vec2) -> Option<Sample> {
        let wi = square_to_cosine_hemisphere(u);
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

    fn pdf_upper(&self, _wo: Vec3, wi: Vec3) -> f32 {
        cosine_hemisphere_pdf(wi.z)
    }
}
