//! Diffuse irradiance from 9 spherical-harmonic coefficients (Ramamoorthi & Hanrahan 2001, "An
//! Efficient Representation for Irradiance Environment Maps", eqs. 3, 8–13).
//!
//! The environment's radiance is projected on the real SH basis up to band 2,
//! L_lm = ∫ L(ω) Y_lm(ω) dω, and the irradiance E(n) = ∫ L(ω) max(n·ω, 0) dω is
//! Σ Â_l L_lm Y_lm(n) with Â₀ = π, Â₁ = 2π/3, Â₂ = π/4 (their eq. 8: the clamped cosine's SH
//! coefficients). Band 2 captures E to within ~1% for natural lighting (their §3; the cosine
//! kernel's energy beyond band 2 is < 1%, bounded at 9% of E pointwise for a point light).
//!
//! [`Sh9::irradiance_coefficients`] folds Â_l and the basis constants into nine RGB
//! coefficients cₖ of the polynomial
//! E(n) = c₀ + c₁ y + c₂ z + c₃ x + c₄ xy + c₅ yz + c₆ (3z² − 1) + c₇ xz + c₈ (x² − y²),
//! which `shaders/raster/ibl.wgsl` evaluates in world coordinates.
//!
//! Projection: a midpoint sum over level 0 (each texel read as a constant, the path tracer's
//! nearest lookup), split into sub-cells so the basis is sampled on ≥ 128 × 64 cells, each
//! with its exact solid angle (2π/w)(cos θ_top − cos θ_bottom): a constant map integrates 4π
//! exactly and band 0–2 functions to O(h²).

use crate::envsource::EnvPyramid;
use glam::Vec3;
use std::f32::consts::PI;

/// Real SH basis constants, band 0–2.
const Y0: f32 = 0.282_094_8;
const Y1: f32 = 0.488_602_5;
const Y2: f32 = 1.092_548_4;
const Y20: f32 = 0.315_391_57;
const Y22: f32 = 0.546_274_2;

/// The nine basis functions at unit direction d, in the order (0,0), (1,−1), (1,0), (1,1),
/// (2,−2), (2,−1), (2,0), (2,1), (2,2) with (x, y, z) = d.
pub fn basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        Y0,
        Y1 * y,
        Y1 * z,
        Y1 * x,
        Y2 * x * y,
        Y2 * y * z,
        Y20 * (3.0 * z * z - 1.0),
        Y2 * x * z,
        Y22 * (x * x - y * y),
    ]
}

/// Radiance projected on the 9 basis functions (RGB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sh9 {
    pub l: [Vec3; 9],
}

impl Sh9 {
    /// Projects level 0 of the pyramid.
    pub fn project(env: &EnvPyramid) -> Self {
        let lvl = &env.levels[0];
        let (w, h) = (lvl.width, lvl.height);
        // Sub-cells per texel side so that the basis is sampled on at least a 128 × 64 grid.
        let sub = 64usize.div_ceil(h).max(128usize.div_ceil(w)).max(1);
        let (sw, sh) = (w * sub, h * sub);
        let mut acc = [[0.0f64; 3]; 9];
        for y in 0..sh {
            let t0 = PI * y as f32 / sh as f32;
            let t1 = PI * (y + 1) as f32 / sh as f32;
            let d_omega = 2.0 * PI / sw as f32 * (t0.cos() - t1.cos());
            for x in 0..sw {
                let uv =
                    glam::Vec2::new((x as f32 + 0.5) / sw as f32, (y as f32 + 0.5) / sh as f32);
                let d = specula_scene::environment::uv_to_dir(uv);
                // Nearest texel, as the path tracer reads the map.
                let l = lvl.texels[(y / sub) * w + x / sub] * d_omega;
                for (k, b) in basis(d).iter().enumerate() {
                    for c in 0..3 {
                        acc[k][c] += f64::from(l[c] * b);
                    }
                }
            }
        }
        Self {
            l: acc.map(|a| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)),
        }
    }

    /// The coefficients cₖ of the irradiance polynomial (module docs).
    pub fn irradiance_coefficients(&self) -> [Vec3; 9] {
        let a0 = PI;
        let a1 = 2.0 * PI / 3.0;
        let a2 = PI / 4.0;
        let l = &self.l;
        [
            l[0] * (a0 * Y0),
            l[1] * (a1 * Y1),
            l[2] * (a1 * Y1),
            l[3] * (a1 * Y1),
            l[4] * (a2 * Y2),
            l[5] * (a2 * Y2),
            l[6] * (a2 * Y20),
            l[7] * (a2 * Y2),
            l[8] * (a2 * Y22),
        ]
    }

    /// Irradiance E(n) at unit normal n (clamped at 0: band-limited ringing can dip below).
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        eval_irradiance(&self.irradiance_coefficients(), n)
    }
}

/// The irradiance polynomial of the module docs (twin of `sh_irradiance` in WGSL).
pub fn eval_irradiance(c: &[Vec3; 9], n: Vec3) -> Vec3 {
    let (x, y, z) = (n.x, n.y, n.z);
    let e = c[0]
        + c[1] * y
        + c[2] * z
        + c[3] * x
        + c[4] * (x * y)
        + c[5] * (y * z)
        + c[6] * (3.0 * z * z - 1.0)
        + c[7] * (x * z)
        + c[8] * (x * x - y * y);
    e.max(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_scene::Environment;

    /// A constant environment L gives E = π L for every normal. Band 0 is exact (exact solid
    /// angles); bands 1–2 of a constant vanish only up to the midpoint rule's O(h²) error,
    /// (π/64)² / 24 · |Y''| ≈ 10⁻⁴ relative on the 64-row grid: bound 5·10⁻⁴.
    #[test]
    fn constant_environment_gives_pi_l() {
        let sh = Sh9::project(&EnvPyramid::new(&Environment::constant([0.25, 1.0, 3.0])));
        for n in [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::new(0.48, -0.6, 0.64)] {
            let e = sh.irradiance(n);
            let want = Vec3::new(0.25, 1.0, 3.0) * PI;
            assert!(
                ((e - want) / want).abs().max_element() < 5e-4,
                "{n}: {e} vs {want}"
            );
        }
    }

    /// L(ω) = 2 + ω_y + (ω_x² − ω_z²) (positive, so no clamp) lies in bands 0–2, where the projection is exact up to
    /// quadrature: E(n) = 2π + (2π/3) n_y + (π/4)(n_x² − n_z²). The midpoint rule on a 128 × 64
    /// map errs by O(h²) ≈ (π/64)²/24 relative per axis; 2·10⁻³ covers it.
    #[test]
    fn band_limited_environment_is_exact() {
        let (w, h) = (128, 64);
        let mut texels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let uv = glam::Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let d = specula_scene::environment::uv_to_dir(uv);
                let l = 2.0 + d.y + (d.x * d.x - d.z * d.z);
                texels.push([l; 3]);
            }
        }
        let env = Environment::from_texels("band-limited", w, h, texels).unwrap();
        let sh = Sh9::project(&EnvPyramid::new(&env));
        for n in [
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::X,
            Vec3::Z,
            Vec3::new(0.48, -0.6, 0.64),
        ] {
            let want = 2.0 * PI + 2.0 * PI / 3.0 * n.y + PI / 4.0 * (n.x * n.x - n.z * n.z);
            let e = sh.irradiance(n).x;
            assert!(
                (e - want).abs() < 2e-3 * want.abs().max(1.0),
                "{n}: {e} vs {want}"
            );
        }
    }
}
