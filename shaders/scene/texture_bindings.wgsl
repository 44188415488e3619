// The scene's textures on the GPU: bind group 2, the same in every renderer that samples them
// (the path tracer and the rasterizer; their group 0 differ). Rust:
// crates/gpu/src/textures.rs uploads the buffers and declares these bindings (TEXTURE_BINDINGS;
// the tests `bindings_match_naga_reflection` (path tracer) and
// `surface_and_texture_bindings_cover_the_shader` (raster) check them against this file, and
// `records_match_naga_layout` the records).

#import scene/records

// How many textures the header table holds (0: no texture is sampled), and the TEXTURE_INFO_*
// bits (Rust TextureInfo).
struct TextureInfo {
    texture_count: u32,
    flags: u32,
    pad0: u32,
    pad1: u32,
}

// One texture slot of a material (Rust TextureSlot): the UV set it reads (0 TEXCOORD_0,
// 1 TEXCOORD_1) and its KHR_texture_transform T · R · S as the two rows of a 2 × 3 affine
// matrix, u' = row0 · (u, v, 1), v' = row1 · (u, v, 1).
struct TextureSlot {
    row0: vec3<f32>,
    tex_coord: u32,
    row1: vec3<f32>,
    pad: u32,
}

// The four slots of a material, in the order SLOT_BASE_COLOR, SLOT_METALLIC_ROUGHNESS,
// SLOT_NORMAL, SLOT_EMISSIVE (Rust MaterialTextureSlots, 128 bytes).
struct MaterialTextureSlots {
    slots: array<TextureSlot, 4>,
}

const SLOT_BASE_COLOR: u32 = 0u;
const SLOT_METALLIC_ROUGHNESS: u32 = 1u;
const SLOT_NORMAL: u32 = 2u;
const SLOT_EMISSIVE: u32 = 3u;

@group(2) @binding(0) var<uniform> texture_info: TextureInfo;
// Per texture (offset, width, height, flags) then the texels: one packed RGBA8 word or four f32
// bit patterns each.
@group(2) @binding(1) var<storage, read> textures: array<u32>;
// Per scene material: its texture slots.
@group(2) @binding(2) var<storage, read> texture_slots: array<MaterialTextureSlots>;
