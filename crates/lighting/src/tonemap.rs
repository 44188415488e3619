//! The display transform of both renderers' PNG output (and of the rasterizer's on-screen
//! target): exposure, a filmic curve, sRGB encoding. Twin: `shaders/common/tonemap.wgsl`.
//!
//! - Exposure: linear · 2^EV.
//! - [`Tonemap::Filmic`]: Stephen Hill's fit of the ACES reference rendering transform and
//!   output device transform (sRGB, 100 nits), "ACESFitted" of MJP's BakingLab (2016):
//!   c' = M_out · RRT_ODT(M_in · c), RRT_ODT(v) = (v (v + 0.0245786) − 0.000090537) /
//!   (v (0.983729 v + 0.4329510) + 0.238081), per channel, M_in the sRGB → ACES AP1 matrix
//!   with the RRT's saturation folded in, M_out its inverse back to sRGB; then clamped to [0, 1].
//!   It maps 0 → 0, is monotonic per channel and saturates smoothly (grey 0.18 → 0.106, 1.0 → 0.62,
//!   4.0 → 0.93), and desaturates bright colours toward white as film does.
//! - [`Tonemap::Clamp`]: clamp to [0, 1], no curve (the renderers' former PNG output; for
//!   comparisons of linear values).
//! - sRGB: IEC 61966-2-1 transfer function, 12.92 x below 0.0031308, then rounded to 8 bits.

/// Which curve maps exposed linear radiance to [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Tonemap {
    /// Hill's ACES fit (the default).
    #[default]
    Filmic,
    /// Clamp only.
    Clamp,
}

/// `Tonemap` tag as the WGSL constant `TONEMAP_*`.
impl Tonemap {
    pub fn tag(self) -> u32 {
        match self {
            Tonemap::Filmic => 0,
            Tonemap::Clamp => 1,
        }
    }
}

const ACES_IN: [[f32; 3]; 3] = [
    [0.59719, 0.35458, 0.04823],
    [0.07600, 0.90834, 0.01566],
    [0.02840, 0.13383, 0.83777],
];

const ACES_OUT: [[f32; 3]; 3] = [
    [1.60475, -0.53108, -0.07367],
    [-0.10208, 1.10813, -0.00605],
    [-0.00327, -0.07276, 1.07602],
];

fn mul(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn rrt_odt_fit(v: f32) -> f32 {
    let a = v * (v + 0.024_578_6) - 0.000_090_537;
    let b = v * (0.983_729 * v + 0.432_951) + 0.238_081;
    a / b
}

/// Hill's ACES fit of exposed linear sRGB-primaries radiance, clamped to [0, 1].
pub fn aces_fitted(c: [f32; 3]) -> [f32; 3] {
    let v = mul(
        &ACES_IN,
        c.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 }),
    );
    mul(&ACES_OUT, v.map(rrt_odt_fit)).map(|x| x.clamp(0.0, 1.0))
}

/// The curve applied to exposed linear radiance.
pub fn apply(tonemap: Tonemap, c: [f32; 3]) -> [f32; 3] {
    match tonemap {
        Tonemap::Filmic => aces_fitted(c),
        Tonemap::Clamp => c.map(|x| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        }),
    }
}

/// The sRGB transfer function on [0, 1].
pub fn srgb_encode(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Exposure, curve and sRGB encoding to 8 bits of one linear RGB pixel.
pub fn display_srgb8(c: [f32; 3], exposure_ev: f32, tonemap: Tonemap) -> [u8; 3] {
    let k = exposure_ev.exp2();
    apply(tonemap, c.map(|x| x * k)).map(|x| (srgb_encode(x) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
}

/// [`display_srgb8`] over an image (RGB8 row-major out).
pub fn display_image(pixels: &[[f32; 3]], exposure_ev: f32, tonemap: Tonemap) -> Vec<u8> {
    pixels
        .iter()
        .flat_map(|p| display_srgb8(*p, exposure_ev, tonemap))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filmic_is_monotonic_and_bounded() {
        assert_eq!(aces_fitted([0.0; 3]), [0.0; 3]);
        let mut prev = 0.0;
        for i in 1..2000 {
            let x = i as f32 * 0.01;
            let y = aces_fitted([x; 3])[1];
            assert!(y >= prev && y <= 1.0, "{x}: {y}");
            prev = y;
        }
        // ACES maps scene mid-grey 0.18 to ≈ 10% of display white (10 of 100 nits); the fit's
        // value is 0.106.
        let g = aces_fitted([0.18; 3]);
        assert!(g.iter().all(|&c| (c - 0.10).abs() < 0.01), "{g:?}");
        assert!(
            aces_fitted([f32::NAN, f32::INFINITY, -1.0])
                .iter()
                .all(|c| c.is_finite())
        );
    }

    #[test]
    fn srgb_known_values() {
        assert_eq!(display_srgb8([0.0; 3], 0.0, Tonemap::Clamp), [0; 3]);
        assert_eq!(display_srgb8([1.0; 3], 0.0, Tonemap::Clamp), [255; 3]);
        // sRGB 128/255 is linear 0.21586.
        assert_eq!(display_srgb8([0.2159; 3], 0.0, Tonemap::Clamp), [128; 3]);
        // One stop of exposure doubles the linear value.
        assert_eq!(display_srgb8([0.10795; 3], 1.0, Tonemap::Clamp), [128; 3]);
    }
}
