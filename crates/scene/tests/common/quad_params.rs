//! The parameters of the `quad_*.gltf` good-corpus files, shared by their generator
//! (`examples/make_good_corpus.rs`) and the GPU tests that check what both renderers draw
//! (`crates/gpu/tests/gltf_features.rs`). Plain data: no dependency beyond `std`.

#![allow(dead_code, reason = "each includer uses a subset")]

/// Camera distance of the quad scenes; yfov = 2 atan(1 / QUAD_DISTANCE) so the quad fills it.
pub const QUAD_DISTANCE: f64 = 4.0;
/// `baseColorFactor` of the COLOR_0 quads.
pub const QUAD_COLOR_FACTOR: [f32; 3] = [0.9, 0.8, 1.0];
/// COLOR_0 (normalized u8 RGBA) at the corners (−1, −1), (1, −1), (1, 1), (−1, 1): linear in x
/// and y, so barycentric interpolation in either triangle gives the same plane.
pub const QUAD_COLORS_U8: [[u8; 4]; 4] = [
    [0, 255, 153, 255],
    [255, 255, 153, 255],
    [255, 51, 153, 255],
    [0, 51, 153, 255],
];
/// COLOR_0 (float RGB) at the same corners, linear in x and y.
pub const QUAD_COLORS_F32: [[f32; 3]; 4] = [
    [0.25, 0.875, 0.5],
    [0.75, 0.875, 0.5],
    [0.75, 0.375, 0.5],
    [0.25, 0.375, 0.5],
];
/// The 2 × 2 sRGB texels (row-major from the top) of the TEXCOORD_1 quad.
pub const QUAD_TEXELS_2X2: [[u8; 3]; 4] =
    [[230, 40, 40], [40, 200, 60], [50, 60, 220], [240, 220, 30]];
/// TEXCOORD_0 of every vertex of the textured quads: one texel everywhere, what a renderer
/// ignoring the slot's set would show.
pub const QUAD_UV0: [f32; 2] = [0.8, 0.8];
/// KHR_texture_transform of the transform quad (offset, rotation, scale); texCoord 1
/// overrides the textureInfo's 0.
pub const QUAD_TRANSFORM: ([f32; 2], f32, [f32; 2]) = ([0.25, 0.5], 0.4, [1.5, 0.75]);

/// The 4 × 4 sRGB texels (row-major from the top) of the transform quad: all distinct.
pub fn quad_texels_4x4() -> Vec<[u8; 3]> {
    (0..16u8)
        .map(|k| [20 + 70 * (k % 4), 30 + 60 * (k / 4), 230 - 25 * k])
        .collect()
}
