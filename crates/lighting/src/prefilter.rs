//! The environment prefiltered per distribution into a roughness mip chain (Karis 2013, "Real
//! Shading in Unreal Engine 4", eq. 6 and its "n = v = r" assumption), importance-sampled with
//! `specula-brdf`'s own NDF sampler and filtered importance sampling (Colbert & Křivánek 2007,
//! GPU Gems 3 ch. 20, eqs. 20-4–20-5).
//!
//! Level k of the chain (width W / 2ᵏ) holds, for each direction r,
//!
//! ```text
//! P_k(r) = Σᵢ L(lᵢ) (n·lᵢ) / Σᵢ (n·lᵢ),   lᵢ = reflect(r, mᵢ), mᵢ ~ D(m) cos θm about n = r,
//! ```
//!
//! at α_k = (k / (K − 1))² (perceptual roughness linear in the level, as glTF's r). The
//! rasterizer reads level √α · (K − 1) trilinearly and multiplies by the DFG term. Each sample
//! reads the source pyramid at lod = ½ log₂(Ω_s / Ω_p) + 1 with Ω_s = 1/(N p(l)),
//! p(l) = D(m)/4 (n = v), Ω_p the mean level-0 texel solid angle, which removes most of the
//! noise a fixed N leaves. Level 0 (α = 0) is the source resampled to W × H.
//! Samples are a Hammersley set (radical inverse in base 2), the same for every texel, so the
//! result is deterministic.

use crate::envsource::EnvPyramid;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use specula_brdf::frame::Frame;
use specula_brdf::microfacet::{DistributionKind, Microfacet};
use specula_scene::environment::uv_to_dir;

/// Samples per texel of levels ≥ 1.
pub const PREFILTER_SAMPLES: u32 = 96;

/// Width of level 0 (height W/2), at most.
pub const MAX_BASE_WIDTH: usize = 256;

/// Smallest level width.
pub const MIN_LEVEL_WIDTH: usize = 4;

/// One distribution's chain: `levels[k]` is RGBA (alpha 1) at (W >> k) × (H >> k).
#[derive(Clone, Debug, PartialEq)]
pub struct PrefilteredEnv {
    pub kind: DistributionKind,
    pub width: usize,
    pub height: usize,
    pub levels: Vec<Vec<[f32; 4]>>,
}

/// Level count for a base width (down to [`MIN_LEVEL_WIDTH`]).
pub fn level_count(width: usize) -> usize {
    (width / MIN_LEVEL_WIDTH).max(1).ilog2() as usize + 1
}

/// α of level k of a K-level chain.
pub fn level_alpha(k: usize, levels: usize) -> f32 {
    let r = k as f32 / (levels.max(2) - 1) as f32;
    r * r
}

/// Base width for a source of width `w`: the largest power of two ≤ w within
/// [`MIN_LEVEL_WIDTH`]·8 … [`MAX_BASE_WIDTH`].
pub fn base_width(source_width: usize) -> usize {
    let p = 1usize << source_width.max(1).ilog2();
    p.clamp(MIN_LEVEL_WIDTH * 8, MAX_BASE_WIDTH)
}

fn radical_inverse(mut i: u32) -> f32 {
    i = i.reverse_bits();
    (i >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Filtered importance sampling of the lobe about direction r.
fn filter(env: &EnvPyramid, mf: &Microfacet, r: Vec3, n_samples: u32, texel_omega: f32) -> Vec3 {
    let frame = Frame::from_normal(r);
    let mut sum = Vec3::ZERO;
    let mut wsum = 0.0f32;
    for i in 0..n_samples {
        let u = Vec2::new((i as f32 + 0.5) / n_samples as f32, radical_inverse(i));
        let m = mf.sample_full(u);
        let l = 2.0 * m.z * m - Vec3::Z;
        if l.z <= 0.0 {
            continue;
        }
        let pdf = mf.d(m) * 0.25;
        let omega_s = 1.0 / (n_samples as f32 * pdf.max(1e-12));
        let lod = 0.5 * (omega_s / texel_omega).log2() + 1.0;
        sum += env.lookup(frame.to_world(l), lod) * l.z;
        wsum += l.z;
    }
    if wsum > 0.0 {
        sum / wsum
    } else {
        env.lookup(r, 0.0)
    }
}

impl PrefilteredEnv {
    /// Prefilters `env` for one distribution (rayon over rows).
    pub fn compute(env: &EnvPyramid, kind: DistributionKind) -> Self {
        let (sw, _) = env.size();
        let width = base_width(sw);
        let height = width / 2;
        let count = level_count(width);
        let (src_w, src_h) = env.size();
        let texel_omega = 4.0 * std::f32::consts::PI / (src_w * src_h) as f32;
        let base_lod = (src_w as f32 / width as f32).log2().max(0.0);
        let levels = (0..count)
            .map(|k| {
                let (w, h) = ((width >> k).max(1), (height >> k).max(1));
                let alpha = level_alpha(k, count);
                let mf = Microfacet::new(kind, alpha, alpha);
                (0..h)
                    .into_par_iter()
                    .flat_map_iter(|y| {
                        let mf = &mf;
                        (0..w).map(move |x| {
                            let uv =
                                Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                            let r = uv_to_dir(uv);
                            let c = if k == 0 || mf.effectively_smooth() {
                                env.lookup(r, base_lod + k as f32)
                            } else {
                                filter(env, mf, r, PREFILTER_SAMPLES, texel_omega)
                            };
                            [c.x, c.y, c.z, 1.0]
                        })
                    })
                    .collect()
            })
            .collect();
        Self {
            kind,
            width,
            height,
            levels,
        }
    }

    /// Trilinear lookup at direction r for width α (the shader's rule, for tests).
    pub fn lookup(&self, r: Vec3, alpha: f32) -> Vec3 {
        let count = self.levels.len();
        let lod = (alpha.max(0.0).sqrt() * (count - 1) as f32).clamp(0.0, (count - 1) as f32);
        let k = (lod.floor() as usize).min(count - 1);
        let t = lod - k as f32;
        let level = |k: usize| crate::envsource::EnvLevel {
            width: (self.width >> k).max(1),
            height: (self.height >> k).max(1),
            texels: self.levels[k]
                .iter()
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect(),
        };
        let uv = specula_scene::environment::dir_to_uv(r);
        let a = level(k).bilinear(uv);
        if k + 1 >= count || t <= 0.0 {
            return a;
        }
        a * (1.0 - t) + level(k + 1).bilinear(uv) * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_scene::Environment;

    /// The weights are normalised, so a constant environment stays constant on every level.
    #[test]
    fn constant_environment_is_unchanged() {
        let env = EnvPyramid::new(&Environment::constant([0.5, 1.0, 2.0]));
        for kind in crate::DISTRIBUTIONS {
            let p = PrefilteredEnv::compute(&env, kind);
            assert_eq!(p.levels.len(), level_count(p.width));
            for lvl in &p.levels {
                // Normalised weights: each texel is the constant times Σw/Σw, off by f32
                // rounding of a 96-term sum: ≤ 96 · 2⁻²⁴ ≈ 5.7e-6 relative in the worst case
                // (1.1e-5 absolute on the 2.0 channel, so 1e-5 also relies on the roundings not
                // all aligning; it holds on every level of every distribution).
                for c in lvl {
                    assert!(
                        (c[0] - 0.5).abs() < 1e-5
                            && (c[1] - 1.0).abs() < 1e-5
                            && (c[2] - 2.0).abs() < 1e-5
                    );
                }
            }
        }
    }

    /// Prefiltering preserves the lobe-weighted mean: for L = 1 + ω_y the filtered value at r
    /// is 1 + r_y · ⟨l·r⟩ where ⟨l·r⟩ → 1 as α → 0 and decreases with α; the zenith must
    /// stay brighter than the horizon and the nadir darker, monotonically over the levels.
    #[test]
    fn linear_gradient_blurs_monotonically() {
        let (w, h) = (128, 64);
        let mut texels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let d = uv_to_dir(Vec2::new(
                    (x as f32 + 0.5) / w as f32,
                    (y as f32 + 0.5) / h as f32,
                ));
                texels.push([1.0 + d.y; 3]);
            }
        }
        let env = EnvPyramid::new(&Environment::from_texels("gradient", w, h, texels).unwrap());
        let p = PrefilteredEnv::compute(&env, DistributionKind::Ggx);
        let mut prev = f32::INFINITY;
        for k in 0..p.levels.len() {
            let alpha = level_alpha(k, p.levels.len());
            let top = p.lookup(Vec3::Y, alpha).x;
            let horizon = p.lookup(Vec3::X, alpha).x;
            // Strictly darker than the level before: the exact value 1 + ⟨l·r⟩ falls by ≥ 0.026
            // per level here (measured drops 0.0267–0.206, GGX), far above the f32 and
            // Hammersley error of a linear integrand, so no slack is needed.
            assert!(top < prev && top > 1.0, "level {k}: {top} after {prev}");
            // The horizon: the lobe about r = x is symmetric under y → −y and the equirect rows
            // are symmetric about the equator (even H), so the exact value is 1; what remains is
            // f32 rounding of the normalised sum of 96 samples, ≤ 96 · 2⁻²⁴ ≈ 5.7e-6 (measured
            // ≤ 2.4e-7).
            assert!((horizon - 1.0).abs() < 1e-5, "level {k}: horizon {horizon}");
            prev = top;
        }
        // Level 0 is the source resampled: bilinear between rows whose centres are at
        // θ = π/(2H) from the pole gives at most 1 + cos(π/128) = 1.999699 at the zenith.
        let zenith = p.lookup(Vec3::Y, 0.0).x;
        assert!(zenith > 1.9996 && zenith < 1.99971, "zenith {zenith}");
    }
}
