//! Local shading frame helpers. Twin: `shaders/brdf/frame.wgsl`.
//!
//! z is the surface normal; `wo` points toward the viewer, `wi` toward the light, both away from
//! the surface (pbrt-v4 convention). Trigonometric quantities are computed from the vector
//! components directly — `sin²θ = x² + y²` rather than `1 − cos²θ` — so they keep full relative
//! precision near the pole, and `tan²θ = sin²θ / cos²θ` is guarded at the horizon.

use crate::lane::Lane;
use glam::Vec3;

/// cos θ of a unit vector in the local frame.
#[inline]
pub fn cos_theta(w: Vec3) -> f32 {
    w.z
}

/// |cos θ|.
#[inline]
pub fn abs_cos_theta(w: Vec3) -> f32 {
    w.z.abs()
}

/// sin²θ = x² + y² (exact for unit vectors, no cancellation near the pole).
#[inline]
pub fn sin2_theta(w: Vec3) -> f32 {
    w.x * w.x + w.y * w.y
}

/// tan²θ = sin²θ / cos²θ; +∞ on the horizon.
#[inline]
pub fn tan2_theta(w: Vec3) -> f32 {
    let c2 = w.z * w.z;
    if c2 > 0.0 {
        sin2_theta(w) / c2
    } else {
        f32::INFINITY
    }
}

/// True when both directions lie on the same side of the surface (strictly): [`same_side`] of
/// their cosines.
#[inline]
pub fn same_hemisphere(a: Vec3, b: Vec3) -> bool {
    same_side(a.z, b.z)
}

/// |cos θ| below which a direction lies on the horizon: on neither side of the surface, so every
/// model gives f = pdf = 0 for a pair with such a direction and no sample from or to it.
///
/// Why not exactly 0: below ≈ 1e-19 the products of two cosines underflow (below 1.2e-38 GPUs
/// flush to 0, the CPU goes subnormal), 1/cos² overflows against α² ≤ 10⁴, and the twins then
/// disagree or give 0/0 (issue 12's full-range test found NaN in every microfacet model there).
/// At 1e-9 a product of two cosines is ≥ 1e-18 and tan²θ·α² ≤ 1e22, far inside the normal f32
/// range. What is dropped is a band of half-width 1e-9 rad: a 1e-9 fraction of the hemisphere's
/// solid angle and ~1e-18 of its projected solid angle, far below any f32 integral's rounding.
/// Twin: `COS_HORIZON` in `shaders/brdf/frame.wgsl`.
pub const COS_HORIZON: f32 = 1e-9;

/// Is the cosine `c` on the horizon ([`COS_HORIZON`])? NaN counts as on the horizon.
#[inline]
pub fn on_horizon(c: f32) -> bool {
    c.is_nan() || c.abs() < COS_HORIZON
}

/// Per lane: `a` and `b` strictly on one side of the surface (both ≥ [`COS_HORIZON`] or both
/// ≤ −[`COS_HORIZON`]), i.e. a·b > 0 decided by the signs. The product itself underflows to 0
/// when |a·b| is below the smallest f32 (≈ 1e-45; 1.2e-38 on GPUs that flush subnormals) and
/// would call a same-side pair "not on one side". Twin: `same_side` in `shaders/brdf/frame.wgsl`.
#[inline(always)]
pub fn same_side<L: Lane>(a: L, b: L) -> L::Mask {
    let (lo, hi) = (L::splat(-COS_HORIZON), L::splat(COS_HORIZON));
    (a.ge(hi) & b.ge(hi)) | (a.le(lo) & b.le(lo))
}

/// Per lane: `a` and `b` strictly on opposite sides of the surface, off the horizon (see
/// [`same_side`]). Twin: `opposite_sides` in `shaders/brdf/frame.wgsl`.
#[inline(always)]
pub fn opposite_sides<L: Lane>(a: L, b: L) -> L::Mask {
    let (lo, hi) = (L::splat(-COS_HORIZON), L::splat(COS_HORIZON));
    (a.ge(hi) & b.le(lo)) | (a.le(lo) & b.ge(hi))
}

/// Mirror reflection of `w` about the unit normal `n`: 2(w·n)n − w.
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    2.0 * w.dot(n) * n - w
}

/// Refraction of `wi` through a surface with unit normal `n` and relative IOR
/// `eta = η(transmitted side) / η(incident side)` (pbrt-v4 `Refract`). `n` may face either way;
/// it is flipped to the side of `wi`. Returns `(wt, etap)` with `etap` the relative IOR actually
/// used, or `None` on total internal reflection.
#[inline]
pub fn refract(wi: Vec3, n: Vec3, eta: f32) -> Option<(Vec3, f32)> {
    let mut n = n;
    let mut eta = eta;
    let mut cos_i = n.dot(wi);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let wt = -wi / eta + (cos_i / eta - cos_t) * n;
    Some((wt, eta))
}

/// Orthonormal basis around a unit vector (Duff et al. 2017, "Building an Orthonormal Basis,
/// Revisited", JCGT 6(1), listing 3). Returns (t, b) so that (t, b, n) is right-handed.
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0_f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A shading frame (tangent, bitangent, normal) for going between world and local space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
}

impl Frame {
    /// Frame around a unit normal with an arbitrary tangent.
    pub fn from_normal(n: Vec3) -> Self {
        let (t, b) = orthonormal_basis(n);
        Self { t, b, n }
    }

    /// World → local.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }

    /// Local → world.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refract_obeys_snell_and_reverses() {
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let (wt, etap) = refract(wi, Vec3::Z, 1.5).unwrap();
        assert_eq!(etap, 1.5);
        let sin_i = 0.6_f32;
        let sin_t = sin2_theta(wt).sqrt();
        // f32 rounding: O(1) values through a few operations, ε = 6e-8 each (≲ 10 ulps ≈ 6e-7 for
        // Snell's law and the round trip); 1e-7 for η' = 1/1.5, one division (1 ulp ≈ 4e-8).
        assert!((sin_i - 1.5 * sin_t).abs() < 1e-6);
        assert!(wt.z < 0.0);
        let (back, etap2) = refract(wt, Vec3::Z, 1.5).unwrap();
        assert!((etap2 - 1.0 / 1.5).abs() < 1e-7);
        assert!((back - wi).length() < 1e-6);
    }

    #[test]
    fn refract_total_internal_reflection() {
        // From inside glass (η = 1.5) the critical angle is asin(1/1.5) ≈ 41.8°.
        let s = 0.7_f32; // sin θ > 1/1.5
        let wi = Vec3::new(s, 0.0, -(1.0 - s * s).sqrt());
        assert!(refract(wi, Vec3::Z, 1.5).is_none());
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(0.3, -0.4, 0.5).normalize(),
            Vec3::X,
        ] {
            let f = Frame::from_normal(n);
            // f32 rounding: O(1) values through a few operations, ε = 6e-8 each (dot products of
            // normalised f32 vectors ≲ 3e-7; the cross product of two, ≲ 1e-6, so 1e-5 there).
            assert!(f.t.dot(f.b).abs() < 1e-6 && f.t.dot(n).abs() < 1e-6);
            assert!((f.t.cross(f.b) - n).length() < 1e-5);
            let v = Vec3::new(0.1, 0.7, -0.2);
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-6);
        }
    }
}
