//! Lambertian reflection f = ρ/π (Lambert 1760), cosine-weighted sampling.
//! Twin: `shaders/brdf/lambert.wgsl`.

use crate::bsdf::{FLAG_REFLECTION, Sample, UpperBxdf};
use crate::frame::same_side;
use crate::lane::{Lane, V3};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Lambertian diffuse reflector with albedo ρ ∈ [0, 1]³ (two-sided).
#[derive(Clone, Debug, PartialEq)]
pub struct Lambert {
    pub reflectance: Vec3,
}

impl Lambert {
    /// Fused f = ρ/π and pdf = |cos θi|/π for pairs on one side (by the signs of the cosines,
    /// [`same_side`]: at cosines of 1e-30 the product would underflow), else 0 (lanes; the one
    /// definition behind `eval`, `pdf` and the batch path).
    #[inline(always)]
    pub fn eval_pdf_lanes<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (V3<L>, L) {
        let valid = same_side(wo.z, wi.z);
        let f = (self.reflectance * FRAC_1_PI).to_array();
        let pdf = wi.z.abs() * L::splat(FRAC_1_PI);
        (
            V3::select(valid, V3::splat(f), V3::splat([0.0; 3])),
            L::select(valid, pdf, L::splat(0.0)),
        )
    }
}

impl UpperBxdf for Lambert {
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_pdf_upper(wo, wi).0
    }

    #[inline]
    fn eval_pdf_upper(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let (f, p) = self.eval_pdf_lanes(V3::from_vec3(wo), V3::from_vec3(wi));
        (f.to_vec3(), p)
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

    fn pdf_upper(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_pdf_upper(wo, wi).1
    }
}
