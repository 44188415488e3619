//! The closed set of BSDFs and the one dispatch over it. Twin: `shaders/brdf/bsdf.wgsl`
//! (`bsdf_flags`, `bsdf_eval`, `bsdf_pdf`, `bsdf_eval_pdf`, `bsdf_sample`).

use crate::frame::on_horizon;
use crate::material::BsdfKind;
use crate::{
    conductor::Conductor, dielectric::Dielectric, lambert::Lambert, oren_nayar::OrenNayar,
    plastic::Plastic,
};
use glam::{Vec2, Vec3};

pub use crate::sample::{FLAG_DELTA, FLAG_REFLECTION, FLAG_TRANSMISSION, Sample, flip_z, to_upper};

/// [`Bsdf::flags`]: reflection only, the same on both sides (wo and wi are mirrored to the
/// upper hemisphere together). WGSL `BSDF_TWO_SIDED`.
pub const BSDF_TWO_SIDED: u32 = 1;
/// [`Bsdf::flags`]: the model transmits; `wo.z < 0` means `wo` is inside, so a renderer keeps
/// the normal's orientation. WGSL `BSDF_TRANSMISSION`.
pub const BSDF_TRANSMISSION: u32 = 2;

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

/// A reflection-only model written for the upper hemisphere only; the blanket [`Bxdf`] impl
/// below makes it two-sided (Mitsuba 3's `twosided`, pbrt-v4's reflection models): both
/// directions must be on one side, a configuration below the surface is mirrored up, and a
/// sampled direction is mirrored back. A direction on the horizon (`frame::COS_HORIZON`) is on
/// no side: f = pdf = 0 and no sample. Written once here and once in the WGSL dispatch
/// (`bsdf_eval` / `bsdf_sample` / `bsdf_pdf` of `shaders/brdf/bsdf.wgsl` mirror for every kind
/// whose `bsdf_flags` has `BSDF_TWO_SIDED`).
pub trait UpperBxdf {
    /// f for wo.z > 0 and wi.z > 0.
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3;
    /// A sample for wo.z > 0 (wi in the upper hemisphere).
    fn sample_upper(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<Sample>;
    /// The pdf for wo.z > 0 and wi.z > 0.
    fn pdf_upper(&self, wo: Vec3, wi: Vec3) -> f32;
    /// `(eval_upper, pdf_upper)` in one call; a model that shares work overrides it.
    #[inline]
    fn eval_pdf_upper(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        (self.eval_upper(wo, wi), self.pdf_upper(wo, wi))
    }
}

impl<T: UpperBxdf> Bxdf for T {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match to_upper(wo, wi) {
            Some((wo, wi)) => self.eval_upper(wo, wi),
            None => Vec3::ZERO,
        }
    }

    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<Sample> {
        if on_horizon(wo.z) {
            return None;
        }
        let below = wo.z < 0.0;
        let wo_up = if below { flip_z(wo) } else { wo };
        let mut s = self.sample_upper(wo_up, uc, u)?;
        // `eval` and `pdf` are 0 there (`to_upper`), so neither is a sample.
        if on_horizon(s.wi.z) {
            return None;
        }
        if below {
            s.wi = flip_z(s.wi);
        }
        Some(s)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match to_upper(wo, wi) {
            Some((wo, wi)) => self.pdf_upper(wo, wi),
            None => 0.0,
        }
    }

    #[inline]
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        match to_upper(wo, wi) {
            Some((wo, wi)) => self.eval_pdf_upper(wo, wi),
            None => (Vec3::ZERO, 0.0),
        }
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

impl BsdfKind {
    /// `BSDF_*` bits of the model (WGSL `bsdf_flags`).
    pub const fn flags(self) -> u32 {
        match self {
            BsdfKind::Dielectric => BSDF_TRANSMISSION,
            BsdfKind::Diffuse | BsdfKind::OrenNayar | BsdfKind::Conductor | BsdfKind::Plastic => {
                BSDF_TWO_SIDED
            }
        }
    }
}

impl Bsdf {
    /// The model's kind.
    pub fn kind(&self) -> BsdfKind {
        match self {
            Bsdf::Diffuse(_) => BsdfKind::Diffuse,
            Bsdf::OrenNayar(_) => BsdfKind::OrenNayar,
            Bsdf::Conductor(_) => BsdfKind::Conductor,
            Bsdf::Dielectric(_) => BsdfKind::Dielectric,
            Bsdf::Plastic(_) => BsdfKind::Plastic,
        }
    }

    /// `BSDF_*` bits: what a renderer may ask instead of testing a kind (WGSL `bsdf_flags`).
    pub fn flags(&self) -> u32 {
        self.kind().flags()
    }

    /// f(wo, wi) and the pdf of sampling wi together (WGSL `bsdf_eval_pdf`), as a renderer
    /// needs both at each next-event vertex (Mitsuba 3's `eval_pdf`).
    /// The models' fused `Bxdf::eval_pdf` (the same values as `eval` and `pdf`).
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        <Self as Bxdf>::eval_pdf(self, wo, wi)
    }
}
