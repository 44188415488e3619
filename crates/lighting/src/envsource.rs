//! The environment as a filtered equirectangular pyramid: the input of the prefilter and of
//! the SH projection, and (level 0) the rasterizer's background.
//!
//! Level 0 is the map itself (a constant environment becomes a 4 × 2 map); level k + 1 is the
//! 2 × 2 box average of level k (odd sizes keep their last row/column), down to 1 × 1.
//! [`EnvPyramid::lookup`] is bilinear within a level (wrapping in u, clamped in v) and linear
//! between levels, the filtering a GPU sampler applies to a mip-mapped texture.
//! Directions map to (u, v) as in `specula_scene::environment::dir_to_uv`.

use glam::{Vec2, Vec3};
use specula_scene::environment::dir_to_uv;
use specula_scene::{Environment, EnvironmentKind};

/// One level: row-major linear RGB, row 0 at the zenith.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvLevel {
    pub width: usize,
    pub height: usize,
    pub texels: Vec<Vec3>,
}

impl EnvLevel {
    fn texel(&self, x: i64, y: i64) -> Vec3 {
        let w = self.width as i64;
        let x = x.rem_euclid(w) as usize;
        let y = y.clamp(0, self.height as i64 - 1) as usize;
        self.texels[y * self.width + x]
    }

    /// Bilinear lookup at (u, v) ∈ [0, 1]² (texel centres at (i + ½)/w).
    pub fn bilinear(&self, uv: Vec2) -> Vec3 {
        let fx = uv.x * self.width as f32 - 0.5;
        let fy = uv.y * self.height as f32 - 0.5;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = self.texel(x0, y0) * (1.0 - tx) + self.texel(x0 + 1, y0) * tx;
        let bot = self.texel(x0, y0 + 1) * (1.0 - tx) + self.texel(x0 + 1, y0 + 1) * tx;
        top * (1.0 - ty) + bot * ty
    }

    fn downsample(&self) -> Self {
        let (w, h) = (
            self.width.div_ceil(2).max(1),
            self.height.div_ceil(2).max(1),
        );
        let mut texels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let xs = [2 * x, (2 * x + 1).min(self.width - 1)];
                let ys = [2 * y, (2 * y + 1).min(self.height - 1)];
                let mut s = Vec3::ZERO;
                for &yy in &ys {
                    for &xx in &xs {
                        s += self.texels[yy * self.width + xx];
                    }
                }
                texels.push(s * 0.25);
            }
        }
        Self {
            width: w,
            height: h,
            texels,
        }
    }
}

/// The pyramid.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvPyramid {
    pub levels: Vec<EnvLevel>,
}

impl EnvPyramid {
    /// Builds the pyramid of an environment.
    pub fn new(env: &Environment) -> Self {
        let base = match &env.kind {
            EnvironmentKind::Map(m) => EnvLevel {
                width: m.width,
                height: m.height,
                texels: m.texels.iter().map(|t| Vec3::from_array(*t)).collect(),
            },
            EnvironmentKind::Constant(c) => EnvLevel {
                width: 4,
                height: 2,
                texels: vec![Vec3::from_array(*c); 8],
            },
            #[allow(unreachable_patterns)]
            _ => EnvLevel {
                width: 4,
                height: 2,
                texels: vec![Vec3::ZERO; 8],
            },
        };
        let mut levels = vec![base];
        while levels.last().is_some_and(|l| l.width > 1 || l.height > 1) {
            let next = levels[levels.len() - 1].downsample();
            levels.push(next);
        }
        Self { levels }
    }

    /// Width × height of level 0.
    pub fn size(&self) -> (usize, usize) {
        (self.levels[0].width, self.levels[0].height)
    }

    /// Trilinear lookup in direction `d` at fractional level `lod` (clamped to the pyramid).
    pub fn lookup(&self, d: Vec3, lod: f32) -> Vec3 {
        let uv = dir_to_uv(d);
        let top = (self.levels.len() - 1) as f32;
        let lod = if lod.is_finite() {
            lod.clamp(0.0, top)
        } else {
            0.0
        };
        let l0 = (lod.floor() as usize).min(self.levels.len() - 1);
        let t = lod - l0 as f32;
        let a = self.levels[l0].bilinear(uv);
        if t <= 0.0 || l0 + 1 >= self.levels.len() {
            return a;
        }
        a * (1.0 - t) + self.levels[l0 + 1].bilinear(uv) * t
    }

    /// Solid angle of a level-0 texel at polar angle θ (equirectangular: (2π/w)(π/h) sin θ).
    pub fn texel_solid_angle(&self, sin_theta: f32) -> f32 {
        let (w, h) = self.size();
        2.0 * std::f32::consts::PI * std::f32::consts::PI * sin_theta.max(1e-4) / (w * h) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_environment_is_constant_everywhere() {
        let p = EnvPyramid::new(&Environment::constant([0.5, 1.0, 2.0]));
        for lod in [0.0, 0.5, 1.7, 9.0] {
            for d in [Vec3::Y, Vec3::NEG_Y, Vec3::new(0.6, 0.0, 0.8)] {
                assert!(
                    (p.lookup(d, lod) - Vec3::new(0.5, 1.0, 2.0))
                        .abs()
                        .max_element()
                        < 1e-6
                );
            }
        }
        assert_eq!(p.levels.last().map(|l| (l.width, l.height)), Some((1, 1)));
    }

    /// A 2 × 2 box keeps the mean: every level of a map has the same texel average (equal
    /// weights, even sizes).
    #[test]
    fn box_pyramid_keeps_the_mean() {
        let (w, h) = (16, 8);
        let texels: Vec<[f32; 3]> = (0..w * h)
            .map(|i| [(i % 7) as f32, (i % 3) as f32, 1.0])
            .collect();
        let env = Environment::from_texels("test", w, h, texels).unwrap();
        let p = EnvPyramid::new(&env);
        let mean = |l: &EnvLevel| l.texels.iter().copied().sum::<Vec3>() / l.texels.len() as f32;
        let m0 = mean(&p.levels[0]);
        for l in &p.levels {
            // The texels are small integers and every average divides by 4 or by a power of two,
            // so each mean is exact in f32 (dyadic values, sums far below 2²⁴); 1e-5 only allows
            // for a future non-dyadic input.
            assert!((mean(l) - m0).abs().max_element() < 1e-5);
        }
    }
}
