//! Fresnel reflectance. Twin: `shaders/brdf/fresnel.wgsl`.
//!
//! - Exact unpolarized dielectric reflectance from either side, with total internal reflection
//!   (Fresnel equations; Born & Wolf, *Principles of Optics*, §1.5.2; the form of pbrt-v4
//!   `FrDielectric`, Pharr et al. 2023, §9.3.1).
//! - Exact unpolarized conductor reflectance for a complex relative IOR η + ik
//!   (pbrt-v4 `FrComplex`, §9.3.6), evaluated per RGB channel.
//! - Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering", eq. 15:
//!   F ≈ F0 + (1 − F0)(1 − cos θ)⁵. For a dielectric seen from the denser side the cosine of the
//!   transmitted angle is used and TIR returns 1, so the approximation is usable from both sides.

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
/// `eta = η_inside / η_outside`. Returns (1, 1) under total internal reflection.
#[inline]
pub fn fresnel_dielectric_polarized(cos_i: f32, eta: f32) -> (f32, f32) {
    let mut cos_i = cos_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return (1.0, 1.0);
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (r_perp * r_perp, r_parl * r_parl)
}

/// Unpolarized dielectric Fresnel reflectance, (|r_s|² + |r_p|²) / 2.
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let (rs, rp) = fresnel_dielectric_polarized(cos_i, eta);
    0.5 * (rs + rp)
}

/// Exact unpolarized transmittance 1 − F of a dielectric interface from both cosines
/// (Born & Wolf §1.5.3: t_s = 4 ηi ci ηt ct / (ηi ci + ηt ct)², t_p = 4 ηi ci ηt ct / (ηt ci + ηi ct)²,
/// T = (t_s + t_p)/2). `cos_i`, `cos_t` are |cosines| on the incident and transmitted sides and
/// `eta = ηt / ηi`. Unlike 1 − F with cos θt rederived by Snell's law, it has no cancellation
/// near the critical angle, and it is symmetric under swapping the two sides (reciprocity).
#[inline]
pub fn fresnel_dielectric_transmittance(cos_i: f32, cos_t: f32, eta: f32) -> f32 {
    let (ci, ct) = (cos_i.abs(), cos_t.abs());
    let a = ci + eta * ct;
    let b = eta * ci + ct;
    if a <= 0.0 || b <= 0.0 {
        return 0.0;
    }
    let num = 4.0 * eta * ci * ct;
    (0.5 * (num / (a * a) + num / (b * b))).clamp(0.0, 1.0)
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

/// A complex number, only as much as the conductor Fresnel equations need. Written by hand
/// (rather than taking `num-complex`) so that it reads line for line like its WGSL twin.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Complex {
    re: f32,
    im: f32,
}

impl Complex {
    const fn new(re: f32, im: f32) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn scale(self, s: f32) -> Self {
        Self::new(self.re * s, self.im * s)
    }
    fn norm(self) -> f32 {
        self.re * self.re + self.im * self.im
    }
    fn div(self, o: Self) -> Self {
        let s = 1.0 / o.norm();
        Self::new(
            (self.re * o.re + self.im * o.im) * s,
            (self.im * o.re - self.re * o.im) * s,
        )
    }
    /// Principal square root (pbrt-v4 `pstd::sqrt(complex)`).
    fn sqrt(self) -> Self {
        let n = self.norm().sqrt();
        if n == 0.0 {
            return Self::new(0.0, 0.0);
        }
        let t1 = (0.5 * (n + self.re.abs())).sqrt();
        let t2 = 0.5 * self.im / t1;
        if self.re >= 0.0 {
            Self::new(t1, t2)
        } else {
            Self::new(t2.abs(), t1.copysign(self.im))
        }
    }
}

/// Exact conductor reflectance for one channel: relative complex IOR `eta + i k`, incidence
/// cosine clamped to [0, 1] (pbrt-v4 `FrComplex`). An IOR of exactly 0 + 0i is the ideal
/// reflector and returns 1.
#[inline]
pub fn fresnel_complex(cos_i: f32, eta: f32, k: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let e = Complex::new(eta, k);
    if e.norm() == 0.0 {
        return 1.0;
    }
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = Complex::new(sin2_i, 0.0).div(e.mul(e));
    let cos_t = Complex::new(1.0, 0.0).sub(sin2_t).sqrt();
    let ci = Complex::new(cos_i, 0.0);
    let r_parl = e.scale(cos_i).sub(cos_t).div(e.scale(cos_i).add(cos_t));
    let r_perp = ci.sub(e.mul(cos_t)).div(ci.add(e.mul(cos_t)));
    (0.5 * (r_parl.norm() + r_perp.norm())).clamp(0.0, 1.0)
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
                assert!((a - b).abs() < 2e-6, "eta {eta} cos {c}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn conductor_normal_incidence_and_grazing() {
        let (eta, k) = (Vec3::new(0.2, 0.9, 1.1), Vec3::new(3.9, 2.4, 2.1));
        let f = fresnel_conductor(1.0, eta, k);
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
