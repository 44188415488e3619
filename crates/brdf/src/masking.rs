//! Masking–shadowing G(wo, wi, m). Twin: `shaders/brdf/masking.wgsl`.
//!
//! - Smith height-correlated: G2 = 1 / (1 + Λ(wo) + Λ(wi)) (Heitz 2014, eq. 99).
//! - Smith separable: G2 = G1(wo) G1(wi) (Heitz 2014, eq. 98).
//! - Cook–Torrance V-cavity: G = min(1, 2|n·m||n·wo|/|wo·m|, 2|n·m||n·wi|/|wi·m|)
//!   (Cook & Torrance 1982, after Torrance & Sparrow 1967; for reflection wo·m = wi·m and this
//!   is the paper's form; for transmission each term uses its own direction, as Walter et al.
//!   2007 §5.1 note for the V-groove model).
//!
//! All three are even in the sign of each direction's z, so they serve reflection from either
//! side and transmission. Back-facing microfacets (the χ⁺ terms) are rejected by the callers,
//! which test `wo·m` and `wi·m` against the side of each direction.

use crate::microfacet::Microfacet;
use glam::Vec3;

/// Which masking–shadowing term a microfacet lobe uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Masking {
    SmithCorrelated = 0,
    SmithSeparable = 1,
    VCavity = 2,
}

/// G(wo, wi) for microfacet normal `m` (m in the upper hemisphere).
#[inline]
pub fn g2(mf: &Microfacet, masking: Masking, wo: Vec3, wi: Vec3, m: Vec3) -> f32 {
    match masking {
        Masking::SmithCorrelated => 1.0 / (1.0 + mf.lambda(wo) + mf.lambda(wi)),
        Masking::SmithSeparable => mf.g1(wo) * mf.g1(wi),
        Masking::VCavity => v_cavity(wo, wi, m),
    }
}

/// Cook–Torrance V-cavity masking–shadowing.
#[inline]
pub fn v_cavity(wo: Vec3, wi: Vec3, m: Vec3) -> f32 {
    let nm = m.z.abs();
    let om = wo.dot(m).abs();
    let im = wi.dot(m).abs();
    if om == 0.0 || im == 0.0 {
        return 0.0;
    }
    let go = 2.0 * nm * wo.z.abs() / om;
    let gi = 2.0 * nm * wi.z.abs() / im;
    go.min(gi).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::microfacet::DistributionKind;

    #[test]
    fn correlated_at_least_separable_and_at_most_one() {
        let mf = Microfacet::new(DistributionKind::Ggx, 0.5, 0.5);
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let wi = Vec3::new(-0.3, 0.5, 0.81).normalize();
        let m = (wo + wi).normalize();
        let c = g2(&mf, Masking::SmithCorrelated, wo, wi, m);
        let s = g2(&mf, Masking::SmithSeparable, wo, wi, m);
        assert!(c >= s && c <= 1.0 && s > 0.0);
        let v = g2(&mf, Masking::VCavity, wo, wi, m);
        assert!((0.0..=1.0).contains(&v));
    }

    #[test]
    fn v_cavity_is_one_at_normal_incidence() {
        assert_eq!(v_cavity(Vec3::Z, Vec3::Z, Vec3::Z), 1.0);
    }
}
