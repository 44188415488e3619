//! Warping functions from the unit square. Twin: `shaders/brdf/sampling.wgsl`.
//!
//! - Concentric square → disk mapping: Shirley & Chiu 1997, "A Low Distortion Map Between Disk
//!   and Square" (the pbrt-v4 `SampleUniformDiskConcentric` form).
//! - Cosine-weighted hemisphere by Malley's method (project the disk up), pdf cos θ / π.

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4};

/// Shirley–Chiu concentric mapping of [0,1)² onto the unit disk.
#[inline]
pub fn square_to_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, FRAC_PI_2 - FRAC_PI_4 * (o.x / o.y))
    };
    let (s, c) = theta.sin_cos();
    r * Vec2::new(c, s)
}

/// Cosine-weighted direction in the upper hemisphere.
#[inline]
pub fn square_to_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = square_to_disk_concentric(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// pdf of [`square_to_cosine_hemisphere`] (solid angle), |cos θ| / π.
#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.abs() * FRAC_1_PI
}
