//! Fresnel reflectance. Twin: `shaders/brdf/fresnel.wgsl`.
//!
//! - Exact unpolarized dielectric reflectance from either side, with total internal reflection
//!   (Fresnel equations; Born & Wolf, *Principles of Optics*, §1.5.2; the form of pbrt-v4
//!   `FrDielectric`, Pharr et al. 2023, §9.3.1).
//! - Exact unpolarized conductor reflectance for a complex relative IOR η + ik (the Fresnel
//!   equations of pbrt-v4 `FrComplex`, §9.3.6), evaluated per RGB channel in Mitsuba 3's real
//!   form (`fresnel_conductor_real`).
//! - Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering", eq. 15:
//!   F ≈ F0 + (1 − F0)(1 − cos θ)⁵. For a dielectric seen from the denser side the cosine of the
//!   transmitted angle is used and TIR returns 1, so the approximation is usable from both sides.

use crate::lane::Lane;
use glam::Vec3;

/// Which Fresnel term a material uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum FresnelMode {
    /// The exact Fresnel equations.
    Exact = 0,
    /// Schlick's approximation.
    Schlick = 1,
    /// F = 1: every interface is a perfect mirror (white-furnace tests).
    None = 2,
}

/// Perpendicular (s) and parallel (p) reflectances |r_s|², |r_p|² of a dielectric interface.
/// `cos_i` is the cosine of the incident angle (negative when arriving from inside) and
/// `eta = η_inside / η_outside`. Returns (1, 1) under total internal reflection. On lanes
/// (branch-free: both sides and TIR are selected per lane).
#[inline(always)]
pub fn fresnel_dielectric_polarized<L: Lane>(cos_i: L, eta: f32) -> (L, L) {
    let one = L::splat(1.0);
    let zero = L::splat(0.0);
    let c = cos_i.clamp(-1.0, 1.0);
    let eta = L::select(c.lt(zero), L::splat(1.0 / eta), L::splat(eta));
    let c = c.abs();
    let sin2_i = (one - c * c).max(zero);
    let sin2_t = sin2_i / (eta * eta);
    let tir = sin2_t.ge(one);
    let cos_t = (one - sin2_t).max(zero).sqrt();
    let r_parl = (eta * c - cos_t) / (eta * c + cos_t);
    let r_perp = (c - eta * cos_t) / (c + eta * cos_t);
    (
        L::select(tir, one, r_perp * r_perp),
        L::select(tir, one, r_parl * r_parl),
    )
}

/// Unpolarized dielectric Fresnel reflectance, (|r_s|² + |r_p|²) / 2.
#[inline(always)]
pub fn fresnel_dielectric<L: Lane>(cos_i: L, eta: f32) -> L {
    let (rs, rp) = fresnel_dielectric_polarized(cos_i, eta);
    L::splat(0.5) * (rs + rp)
}

/// Exact unpolarized transmittance 1 − F of a dielectric interface from both cosines
/// (Born & Wolf §1.5.3: t_s = 4 ηi ci ηt ct / (ηi ci + ηt ct)², t_p = 4 ηi ci ηt ct / (ηt ci + ηi ct)²,
/// T = (t_s + t_p)/2). `cos_i`, `cos_t` are |cosines| on the incident and transmitted sides and
/// `eta = ηt / ηi`. Unlike 1 − F with cos θt rederived by Snell's law, it has no cancellation
/// near the critical angle, and it is symmetric under swapping the two sides (reciprocity).
/// On lanes.
#[inline(always)]
pub fn fresnel_dielectric_transmittance<L: Lane>(cos_i: L, cos_t: L, eta: L) -> L {
    let zero = L::splat(0.0);
    let (ci, ct) = (cos_i.abs(), cos_t.abs());
    let a = ci + eta * ct;
    let b = eta * ci + ct;
    let num = L::splat(4.0) * eta * ci * ct;
    let t = (L::splat(0.5) * (num / (a * a) + num / (b * b))).clamp(0.0, 1.0);
    L::select(a.gt(zero) & b.gt(zero), t, zero)
}

/// Normal-incidence reflectance of a dielectric interface, ((η − 1)/(η + 1))².
#[inline]
pub fn f0_from_ior(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    r * r
}

/// Schlick's approximation for a given normal-incidence reflectance.
#[inline]
pub fn fresnel_schlick(f0: Vec3, cos_i: f32) -> Vec3 {
    let m = (1.0 - cos_i.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    f0 + (Vec3::ONE - f0) * (m2 * m2 * m)
}

/// Schlick's approximation for a dielectric from either side (`eta = η_inside / η_outside`):
/// from the denser side the transmitted cosine replaces the incident one, and TIR gives 1.
#[inline]
pub fn fresnel_schlick_dielectric(cos_i: f32, eta: f32) -> f32 {
    let f0 = f0_from_ior(eta);
    let mut c = cos_i.clamp(-1.0, 1.0);
    let mut e = eta;
    if c < 0.0 {
        e = 1.0 / e;
        c = -c;
    }
    if e < 1.0 {
        let sin2_t = (1.0 - c * c).max(0.0) / (e * e);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        c = (1.0 - sin2_t).sqrt();
    }
    fresnel_schlick(Vec3::splat(f0), c).x
}

/// Dielectric Fresnel in the requested mode.
#[inline]
pub fn fresnel_dielectric_mode(mode: FresnelMode, cos_i: f32, eta: f32) -> f32 {
    match mode {
        FresnelMode::Exact => fresnel_dielectric(cos_i, eta),
        FresnelMode::Schlick => fresnel_schlick_dielectric(cos_i, eta),
        FresnelMode::None => 1.0,
    }
}

/// Per-channel constants of [`fresnel_conductor_real`] for the relative IOR η + ik:
/// (η² − k², 4η²k²), computed once per material.
#[inline]
pub fn conductor_fresnel_consts(eta: f32, k: f32) -> (f32, f32) {
    let (e2, k2) = (eta * eta, k * k);
    (e2 - k2, 4.0 * e2 * k2)
}

/// Exact unpolarized conductor reflectance in real arithmetic (Mitsuba 3
/// `fresnel_conductor`, after the derivation of P. Lucas / S. Lagarde, "Memo on Fresnel
/// equations", 2013): with `a_re` = η² − k², `b4` = 4η²k² (see [`conductor_fresnel_consts`]),
/// c = cos θi, s² = 1 − c²,
///
/// ```text
/// t  = η² − k² − s²,   a²+b² = √(t² + 4η²k²),   a = √((a²+b² + t)/2)
/// Rs = (a²+b² + c² − 2ac) / (a²+b² + c² + 2ac)
/// Rp = Rs (c²(a²+b²) + s⁴ − 2ac s²) / (c²(a²+b²) + s⁴ + 2ac s²),   F = (Rs + Rp)/2
/// F  = Rs (c²(a²+b²) + s⁴) / (c²(a²+b²) + s⁴ + 2ac s²)   (the same, summed)
/// ```
///
/// 2 square roots and 1 division per channel, the cosine entering only as c² (the complex form needed 3 complex divisions
/// and a complex square root; Mitsuba's form 2 divisions). A ratio whose denominator is 0 (the ideal reflector 0 + 0i at
/// normal incidence, η = 1 + 0i at grazing) is the reflectance 1 of its limit. The cosine is
/// clamped to [0, 1] and F to [0, 1].
#[inline(always)]
pub fn fresnel_conductor_real<L: Lane>(cos_i: L, a_re: f32, b4: f32) -> L {
    let c = cos_i.clamp(0.0, 1.0);
    fresnel_conductor_real_c2(c * c, a_re, b4)
}

/// [`fresnel_conductor_real`] from c² = cos²θi (clamped to [0, 1]): the form needs c only in
/// 2ac = √(2c²(a²+b² + t)), one square root for both c and a, so a caller holding
/// c² = (wo·h)²/|h|² takes none for the cosine.
#[inline(always)]
pub fn fresnel_conductor_real_c2<L: Lane>(c2: L, a_re: f32, b4: f32) -> L {
    let one = L::splat(1.0);
    let zero = L::splat(0.0);
    let c2 = c2.clamp(0.0, 1.0);
    let s2 = one - c2;
    let t = L::splat(a_re) - s2;
    let a2b2 = (t * t + L::splat(b4)).sqrt();
    let t1 = a2b2 + c2;
    let t2 = (L::splat(2.0) * c2 * (a2b2 + t).max(zero)).sqrt();
    let den_s = t1 + t2;
    let t3 = a2b2 * c2 + s2 * s2;
    let den_p = t3 + t2 * s2;
    // Rs = (t1 − t2)/ds and Rp = Rs (t3 − t4)/dp with dp = t3 + t4, so
    // F = (Rs + Rp)/2 = Rs t3/dp = (t1 − t2) t3/(ds dp): one division instead of two, and
    // no t3 − t4. Every term of ds and dp is ≥ 0, so ds = 0 needs c = 0 (grazing, where
    // s² = 1 and Rp/Rs = 1) and dp = 0 needs c = 1 and a²+b² = 0 (the ideal reflector at
    // normal incidence, where Rs = 1): in both the limit is F = 1, so one guard on the product
    // covers them (and its underflow, an IOR within 1e-19 of 0 + 0i).
    let den = den_s * den_p;
    let f = L::select(den.gt(zero), (t1 - t2) * t3 / den, one);
    f.clamp(0.0, 1.0)
}

/// Exact conductor reflectance for one channel: relative complex IOR `eta + i k`, incidence
/// cosine clamped to [0, 1] ([`fresnel_conductor_real`]). An IOR of exactly 0 + 0i is the
/// ideal reflector and returns 1.
#[inline]
pub fn fresnel_complex(cos_i: f32, eta: f32, k: f32) -> f32 {
    let (a_re, b4) = conductor_fresnel_consts(eta, k);
    fresnel_conductor_real(cos_i, a_re, b4)
}

/// Exact conductor reflectance per RGB channel.
#[inline]
pub fn fresnel_conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    Vec3::new(
        fresnel_complex(cos_i, eta.x, k.x),
        fresnel_complex(cos_i, eta.y, k.y),
        fresnel_complex(cos_i, eta.z, k.z),
    )
}

/// Normal-incidence conductor reflectance ((η − 1)² + k²) / ((η + 1)² + k²), per channel.
#[inline]
pub fn f0_conductor(eta: Vec3, k: Vec3) -> Vec3 {
    let k2 = k * k;
    let num = (eta - Vec3::ONE) * (eta - Vec3::ONE) + k2;
    let den = (eta + Vec3::ONE) * (eta + Vec3::ONE) + k2;
    num / den
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_matches_closed_form() {
        for eta in [1.0001_f32, 1.33, 1.5, 2.4] {
            let f = fresnel_dielectric(1.0, eta);
            // f32 rounding: O(1) values through a few operations, ε = 6e-8 each: two forms of
            // ((η−1)/(η+1))² agree to ≲ 10 ulps of 1 (6e-7).
            assert!((f - f0_from_ior(eta)).abs() < 1e-6, "eta {eta}: {f}");
            // and from inside: same reflectance at normal incidence
            assert!((fresnel_dielectric(-1.0, eta) - f).abs() < 1e-6);
        }
    }

    #[test]
    fn brewster_angle_zeroes_parallel_term() {
        for eta in [1.33_f32, 1.5, 2.0] {
            let theta_b = eta.atan();
            let (rs, rp) = fresnel_dielectric_polarized(theta_b.cos(), eta);
            // rp = ((η cos θi − cos θt)/(…))² vanishes at Brewster; f32 rounding of θ_B leaves a
            // numerator ~1e-7, so rp ~1e-14 ≪ 1e-10, while rs there is ≥ 0.04 (η ≥ 1.33) > 0.01.
            assert!(rp < 1e-10, "rp at Brewster = {rp}");
            assert!(rs > 0.01);
            // and from inside, Brewster's angle is atan(1/η)
            let (_, rp_in) = fresnel_dielectric_polarized(-(1.0 / eta).atan().cos(), eta);
            assert!(rp_in < 1e-10);
        }
    }

    #[test]
    fn total_internal_reflection_past_critical_angle() {
        let eta = 1.5_f32;
        let crit = (1.0 / eta).asin();
        for d in [1e-4_f32, 1e-2, 0.3] {
            let c = (crit + d).cos();
            assert_eq!(fresnel_dielectric(-c, eta), 1.0);
            assert_eq!(fresnel_schlick_dielectric(-c, eta), 1.0);
        }
        let c = (crit - 1e-3).cos();
        assert!(fresnel_dielectric(-c, eta) < 1.0);
    }

    #[test]
    fn conductor_with_zero_k_equals_dielectric() {
        for eta in [1.2_f32, 1.5, 3.0] {
            for i in 0..=20 {
                let c = i as f32 / 20.0;
                let a = fresnel_complex(c, eta, 0.0);
                let b = fresnel_dielectric(c, eta);
                // The complex and the real form round differently: ≲ 30 ulps of 1 (2e-6), since the
                // complex form squares intermediate magnitudes.
                assert!((a - b).abs() < 2e-6, "eta {eta} cos {c}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn conductor_normal_incidence_and_grazing() {
        let (eta, k) = (Vec3::new(0.2, 0.9, 1.1), Vec3::new(3.9, 2.4, 2.1));
        let f = fresnel_conductor(1.0, eta, k);
        // f32: the complex Fresnel at cos = 1 vs the closed form ((η−1)² + k²)/((η+1)² + k²), with
        // k² ≈ 15 magnifying the ulps of the sums by ~16: ≲ 1e-5.
        assert!((f - f0_conductor(eta, k)).abs().max_element() < 1e-5);
        assert!(
            (fresnel_conductor(0.0, eta, k) - Vec3::ONE)
                .abs()
                .max_element()
                < 1e-6
        );
        // the ideal reflector
        assert_eq!(fresnel_complex(0.3, 0.0, 0.0), 1.0);
        assert!((fresnel_complex(0.3, 0.0, 1.0) - 1.0).abs() < 1e-6);
    }

    /// The real form (F = Rs t3/dp from c²) against the textbook complex form in f64:
    /// rs = (c − u)/(c + u), rp = (n² c − u)/(n² c + u), u = √(n² − s²), n = η + ik
    /// (Born & Wolf §14.2), on a grid of cosines and IORs from a weak to a strong conductor and
    /// a near-dielectric. Tolerance: F ∈ [0, 1] is built from ~25 f32 operations (2 square
    /// roots, 1 division), each ≤ ½ ulp, with cancellation only in t1 − t2 = |c − u|²-like terms
    /// (≤ ~8 ulp of F where F ≪ 1), so 4e-6 absolute plus 1e-5 relative.
    #[test]
    fn real_form_matches_complex_form_in_f64() {
        fn f64_ref(c: f64, eta: f64, k: f64) -> f64 {
            let (s2, n2) = (1.0 - c * c, (eta * eta - k * k, 2.0 * eta * k));
            let d = (n2.0 - s2, n2.1);
            // principal complex square root of d
            let m = (d.0 * d.0 + d.1 * d.1).sqrt();
            let u = (
                ((m + d.0) / 2.0).sqrt(),
                d.1.signum() * ((m - d.0) / 2.0).max(0.0).sqrt(),
            );
            let abs2 = |x: (f64, f64)| x.0 * x.0 + x.1 * x.1;
            let rs = abs2((c - u.0, -u.1)) / abs2((c + u.0, u.1));
            let n2c = (n2.0 * c, n2.1 * c);
            let rp = abs2((n2c.0 - u.0, n2c.1 - u.1)) / abs2((n2c.0 + u.0, n2c.1 + u.1));
            (rs + rp) / 2.0
        }
        for (eta, k) in [(0.2, 3.9), (1.1, 2.1), (1.5, 0.01), (2.5, 0.5), (0.05, 0.5)] {
            let (a_re, b4) = conductor_fresnel_consts(eta as f32, k as f32);
            for i in 0..=200 {
                let c = i as f64 / 200.0;
                let want = f64_ref(c, f64::from(eta as f32), f64::from(k as f32));
                let got = f64::from(fresnel_conductor_real(c as f32, a_re, b4));
                let tol = 4e-6 + 1e-5 * want;
                assert!(
                    (got - want).abs() < tol,
                    "eta {eta} k {k} c {c}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn transmittance_equals_one_minus_reflectance() {
        for eta in [1.33_f32, 1.5, 1.0 / 1.5] {
            for i in 1..20 {
                let ci = i as f32 / 20.0;
                let s2t = (1.0 - ci * ci) / (eta * eta);
                if s2t >= 1.0 {
                    continue;
                }
                let ct = (1.0 - s2t).sqrt();
                let t = fresnel_dielectric_transmittance(ci, ct, eta);
                assert!(
                    (t - (1.0 - fresnel_dielectric(ci, eta))).abs() < 1e-5,
                    "eta {eta} ci {ci}"
                );
                // the same from the other side
                assert!((t - fresnel_dielectric_transmittance(ct, ci, 1.0 / eta)).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn schlick_endpoints() {
        let f0 = Vec3::splat(0.04);
        assert_eq!(fresnel_schlick(f0, 1.0), f0);
        assert_eq!(fresnel_schlick(f0, 0.0), Vec3::ONE);
    }
}
