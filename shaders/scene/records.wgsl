// The scene's GPU records. Rust: crates/gpu/src/pathtrace/gpu_scene.rs (SceneInfo,
// LightRecord), crates/gpu/src/pathtrace/bvh_pack.rs (GpuBvhNode); the test
// `records_match_naga_layout` checks every offset against this file.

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
    // The environment's guide tables in env_data (scene/environment.wgsl find_interval) and
    // their sizes, bits_w | bits_h << 8.
    off_guide_marg: u32,
    off_guide_cond: u32,
    env_guide_bits: u32,
    // The BVH's quantisation frame: a child coordinate q of GpuBvhNode decodes as
    // bvh_lo + f32(q) * bvh_step; the root box is q = 0 … 65535.
    bvh_lo: vec3<f32>,
    // The root's node reference (see GpuBvhNode).
    bvh_root: u32,
    bvh_step: vec3<f32>,
    pad4: u32,
}

// SceneInfo.flags: the vertex buffer carries UVs and the textures are bound.
const SCENE_TEXTURES: u32 = 2u;
// SceneInfo.flags: the vertex buffer carries tangents after the UVs.
const SCENE_TANGENTS: u32 = 4u;
// SceneInfo.flags: vertex_extra carries COLOR_0 (4 floats per vertex, from 0).
const SCENE_COLORS: u32 = 8u;
// SceneInfo.flags: vertex_extra carries TEXCOORD_1 (2 floats per vertex, after the colours).
const SCENE_UV1: u32 = 16u;

// crates/gpu bvh_pack GpuBvhNode (32 bytes per interior node, depth-first order):
// head = (left ref, right ref, A0, A1), tail = (A2, B0, B1, B2), the children's boxes A and B in
// three words each: (min.x | min.y << 16, min.z | max.x << 16, max.y | max.z << 16), 16-bit
// coordinates in the frame of SceneInfo (bvh_lo, bvh_step). A reference is an interior node's
// index, or a leaf's triangles: PT_LEAF_REF | (count − 1) << PT_LEAF_FIRST_BITS | first
// (count 1 … 8).
const PT_LEAF_REF: u32 = 0x80000000u;
const PT_LEAF_FIRST_BITS: u32 = 28u;
// The count − 1 field of a leaf reference, after the shift by PT_LEAF_FIRST_BITS.
const PT_LEAF_COUNT_MASK: u32 = 7u;

struct GpuBvhNode {
    head: vec4<u32>,
    tail: vec4<u32>,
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

// A triangle's corner positions (scene/fetch.wgsl triangle_corners).
struct Corners {
    p0: vec3<f32>,
    p1: vec3<f32>,
    p2: vec3<f32>,
}
