//! The sample record of every model and the two-sided mirroring. Twin:
//! `shaders/brdf/sample.wgsl`.

use crate::frame::same_side;
use glam::Vec3;

/// Sample flag: the sampled direction is on the side of `wo` (reflection).
pub const FLAG_REFLECTION: u32 = 1;
/// Sample flag: the sampled direction crossed the surface (transmission).
pub const FLAG_TRANSMISSION: u32 = 2;
/// Sample flag: the sample came from a delta lobe (`pdf` is a discrete probability).
pub const FLAG_DELTA: u32 = 4;

/// One BSDF sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Sampled direction toward the light, unit length.
    pub wi: Vec3,
    /// BSDF value (cosine excluded). For a delta lobe: the lobe's weight / |cos θi|.
    pub f: Vec3,
    /// Solid-angle pdf; for a delta lobe the probability of having picked it.
    pub pdf: f32,
    /// f·|cos θi| / pdf, computed so that it stays finite (the cosine and the pdf cancel
    /// analytically where they can).
    pub weight: Vec3,
    /// `FLAG_*` bits.
    pub flags: u32,
}

impl Sample {
    /// A non-delta sample; the weight is f|cos|/pdf.
    pub fn new(wi: Vec3, f: Vec3, pdf: f32, flags: u32) -> Option<Self> {
        // NaN is not finite, so this also rejects a NaN pdf.
        if !pdf.is_finite() || pdf <= 0.0 {
            return None;
        }
        let weight = f * (wi.z.abs() / pdf);
        if !weight.is_finite() {
            return None;
        }
        Some(Self {
            wi,
            f,
            pdf,
            weight,
            flags,
        })
    }

    /// Is the sample from a delta lobe?
    pub fn is_delta(&self) -> bool {
        self.flags & FLAG_DELTA != 0
    }

    /// Is the sample a transmission?
    pub fn is_transmission(&self) -> bool {
        self.flags & FLAG_TRANSMISSION != 0
    }
}

/// Reflection-only models are two-sided (pbrt-v4): both directions must be on one side (by the
/// signs, [`same_side`]), and a configuration below the surface is mirrored to the upper
/// hemisphere. Returns the mirrored
/// pair and the sign to mirror sampled directions back.
#[inline]
pub fn to_upper(wo: Vec3, wi: Vec3) -> Option<(Vec3, Vec3)> {
    if !same_side(wo.z, wi.z) {
        return None;
    }
    if wo.z < 0.0 {
        Some((flip_z(wo), flip_z(wi)))
    } else {
        Some((wo, wi))
    }
}

/// Mirror a direction through the tangent plane.
#[inline]
pub fn flip_z(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}
