// The scene's GPU records. Rust: crates/gpu/src/pathtrace/gpu_scene.rs (SceneInfo,
// LightRecord), crates/scene/src/bvh.rs (BvhNode); the test `records_match_naga_layout` checks
// every offset against this file.

// Scene-wide constants, uploaded once per scene.
struct SceneInfo {
    env_const: vec3<f32>,
    p_env: f32,
    env_kind: u32,
    env_width: u32,
    env_height: u32,
    emitter_count: u32,
    off_func: u32,
    off_cond: u32,
    off_row: u32,
    off_marg: u32,
    env_integral: f32,
    triangle_count: u32,
    vertex_count: u32,
    texture_count: u32,
    flags: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// SceneInfo.flags: the vertex buffer carries UVs and the textures are bound.
const SCENE_TEXTURES: u32 = 2u;
// SceneInfo.flags: the vertex buffer carries tangents after the UVs.
const SCENE_TANGENTS: u32 = 4u;
// SceneInfo.flags: vertex_extra carries COLOR_0 (4 floats per vertex, from 0).
const SCENE_COLORS: u32 = 8u;
// SceneInfo.flags: vertex_extra carries TEXCOORD_1 (2 floats per vertex, after the colours).
const SCENE_UV1: u32 = 16u;

// crates/scene BvhNode (32 bytes): count == 0 marks an interior node whose children are
// left_or_first and left_or_first + 1; a leaf holds triangles left_or_first .. + count.
struct BvhNode {
    min: vec3<f32>,
    left_or_first: u32,
    max: vec3<f32>,
    count: u32,
}

// One emissive triangle with its alias slot (crates/scene Emitter + AliasSlot).
struct LightRecord {
    triangle: u32,
    pmf: f32,
    alias_prob: f32,
    alias_index: u32,
}

// One texture's place in the texture buffer (Rust TextureHeader): the first texel word, the
// size (width 0 = skipped), TEXTURE_* bits with the wrap modes of s (bits 8–9) and t (10–11).
struct TextureHeader {
    offset: u32,
    width: u32,
    height: u32,
    flags: u32,
}
