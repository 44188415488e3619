//! The sample record and the closed set of BSDFs. Twin: `shaders/brdf/bsdf.wgsl`.

use crate::{
    conductor::Conductor, dielectric::Dielectric, lambert::Lambert, oren_nayar::OrenNayar,
    plastic::Plastic,
};
use glam::{Vec2, Vec3};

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

/// The interface every model implements (after pbrt-v4's `BxDF`).
pub trait Bxdf {
    /// BSDF value f(wo, wi) without the cosine; 0 for delta lobes.
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3;
    /// Draws wi given wo from `uc` (lobe choice) and `u` (direction).
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<Sample>;
    /// Solid-angle pdf of `sample` producing wi; 0 for delta lobes.
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32;
    /// `(eval(wo, wi), pdf(wo, wi))` in one call: a model that shares work between the two
    /// (the half vector, D, Λ(wo)) overrides it; both values are exactly those of `eval` and
    /// `pdf`.
    #[inline]
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        (self.eval(wo, wi), self.pdf(wo, wi))
    }
}

/// The closed set of BSDF models, dispatched by `match` (the WGSL twin switches on the same
/// tag).
#[derive(Clone, Debug, PartialEq)]
pub enum Bsdf {
    Diffuse(Lambert),
    OrenNayar(OrenNayar),
    Conductor(Conductor),
    Dielectric(Dielectric),
    Plastic(Plastic),
}

impl Bxdf for Bsdf {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            Bsdf::Diffuse(b) => b.eval(wo, wi),
            Bsdf::OrenNayar(b) => b.eval(wo, wi),
            Bsdf::Conductor(b) => b.eval(wo, wi),
            Bsdf::Dielectric(b) => b.eval(wo, wi),
            Bsdf::Plastic(b) => b.eval(wo, wi),
        }
    }

    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<Sample> {
        match self {
            Bsdf::Diffuse(b) => b.sample(wo, uc, u),
            Bsdf::OrenNayar(b) => b.sample(wo, uc, u),
            Bsdf::Conductor(b) => b.sample(wo, uc, u),
            Bsdf::Dielectric(b) => b.sample(wo, uc, u),
            Bsdf::Plastic(b) => b.sample(wo, uc, u),
        }
    }

    #[inline]
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        match self {
            Bsdf::Diffuse(b) => b.eval_pdf(wo, wi),
            Bsdf::OrenNayar(b) => b.eval_pdf(wo, wi),
            Bsdf::Conductor(b) => b.eval_pdf(wo, wi),
            Bsdf::Dielectric(b) => b.eval_pdf(wo, wi),
            Bsdf::Plastic(b) => b.eval_pdf(wo, wi),
        }
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Diffuse(b) => b.pdf(wo, wi),
            Bsdf::OrenNayar(b) => b.pdf(wo, wi),
            Bsdf::Conductor(b) => b.pdf(wo, wi),
            Bsdf::Dielectric(b) => b.pdf(wo, wi),
            Bsdf::Plastic(b) => b.pdf(wo, wi),
        }
    }
}

/// Reflection-only models are two-sided (pbrt-v4): both directions must be on one side, and a
/// configuration below the surface is mirrored to the upper hemisphere. Returns the mirrored
/// pair and the sign to mirror sampled directions back.
#[inline]
pub fn to_upper(wo: Vec3, wi: Vec3) -> Option<(Vec3, Vec3)> {
    if wo.z * wi.z <= 0.0 {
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
