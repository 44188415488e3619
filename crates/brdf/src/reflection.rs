//! The Torrance–Sparrow microfacet reflection lobe without its Fresnel factor,
//! D(m) G(wo, wi) / (4 cos θo cos θi) with m = (wo + wi)/|wo + wi| (Torrance & Sparrow 1967;
//! Walter et al. 2007, eq. 20), its sampling (wi = reflect(wo, m), m from the distribution's
//! sampler) and pdf p(m)/(4 |wo·m|) (Walter et al. 2007, eqs. 13–14). Shared by the conductor and
//! the plastic coating. Twin: `shaders/brdf/reflection.wgsl`.
//!
//! Every function takes directions already mirrored to the upper hemisphere.

use crate::frame::reflect;
use crate::masking::{Masking, g2};
use crate::microfacet::Microfacet;
use glam::{Vec2, Vec3};

/// D·G/(4 cos θo cos θi) and the half vector, or `None` when the pair is degenerate.
#[inline]
pub fn reflection_dg(mf: &Microfacet, masking: Masking, wo: Vec3, wi: Vec3) -> Option<(f32, Vec3)> {
    let (co, ci) = (wo.z, wi.z);
    if co <= 0.0 || ci <= 0.0 {
        return None;
    }
    let h = wo + wi;
    let len2 = h.length_squared();
    if len2 == 0.0 {
        return None;
    }
    let m = h / len2.sqrt();
    // Divided one cosine at a time: 4·co·ci underflows to 0 when both are below ≈ 1e-19.
    let v = mf.d(m) * (g2(mf, masking, wo, wi, m) / (4.0 * co)) / ci;
    Some((v, m))
}

/// pdf of [`reflection_sample`] for the pair (solid angle on wi).
#[inline]
pub fn reflection_pdf(mf: &Microfacet, wo: Vec3, wi: Vec3) -> f32 {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return 0.0;
    }
    let h = wo + wi;
    let len2 = h.length_squared();
    if len2 == 0.0 {
        return 0.0;
    }
    reflection_pdf_m(mf, wo, h / len2.sqrt())
}

/// [`reflection_pdf`] from the half vector `m` (unit, upper hemisphere) of the pair, for a
/// caller that computed it already.
#[inline]
pub fn reflection_pdf_m(mf: &Microfacet, wo: Vec3, m: Vec3) -> f32 {
    let om = wo.dot(m);
    if om <= 0.0 {
        return 0.0;
    }
    mf.pdf_wm(wo, m) / (4.0 * om)
}

/// Samples wi by reflecting wo about a sampled microfacet normal; `None` below the horizon.
#[inline]
pub fn reflection_sample(mf: &Microfacet, wo: Vec3, u: Vec2) -> Option<Vec3> {
    if wo.z <= 0.0 {
        return None;
    }
    let m = mf.sample_wm(wo, u);
    if wo.dot(m) <= 0.0 {
        return None;
    }
    let wi = reflect(wo, m);
    if wi.z <= 0.0 {
        return None;
    }
    Some(wi.normalize())
}
