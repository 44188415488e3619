// Texture fetch from the packed texture buffer (crates/gpu/src/pathtrace/gpu_scene.rs
// pack_textures, uploaded by crates/gpu/src/textures.rs SceneTextures): nearest texel, the
// glTF sampler's wrap mode, sRGB decoded per texel; each material slot reads its own UV set
// through its KHR_texture_transform. One definition for both renderers: it reads only bind
// group 2 (scene/texture_bindings.wgsl), so the path tracer and the rasterizer keep their own
// group 0.

#import common/color
#import scene/records
#import scene/texture_bindings

// TextureHeader.flags (Rust TEXTURE_SRGB, TEXTURE_F32).
const TEXTURE_SRGB: u32 = 1u;
const TEXTURE_F32: u32 = 2u;

// False compiles every texture path out (a pipeline for scenes without textures: the path
// tracer's `PathTracer::for_scene`, ≈ 2 s less LLVM compile on lavapipe).
override TEXTURES_COMPILED: bool = true;
// False compiles the per-slot UV set and KHR_texture_transform out (every slot then reads
// TEXCOORD_0 untransformed): for textured scenes whose slots are all TEXCOORD_0 and identity.
override UV_TRANSFORMS_COMPILED: bool = true;

// Does the scene bind textures and carry UVs (and is texture code compiled in)? The host sets
// texture_count to 0 when the renderer has no UVs to sample with.
fn textures_on() -> bool {
    return TEXTURES_COMPILED && texture_info.texture_count > 0u;
}

// The UV sets at a surface point (uv1 = 0 where the mesh has no TEXCOORD_1).
struct TexCoords {
    uv0: vec2<f32>,
    uv1: vec2<f32>,
}

// The UV that slot `slot` of material m samples: its set, through its transform
// (KHR_texture_transform, uv' = T · R · S · (u, v, 1); matrix in Rust TextureSlot::new).
fn slot_uv(m: u32, slot: u32, tc: TexCoords) -> vec2<f32> {
    if !UV_TRANSFORMS_COMPILED {
        return tc.uv0;
    }
    let s = texture_slots[m].slots[slot];
    let uv = vec3<f32>(select(tc.uv0, tc.uv1, s.tex_coord == 1u), 1.0);
    return vec2<f32>(dot(s.row0, uv), dot(s.row1, uv));
}

// Linear RGBA of texture `id` in slot `slot` of material m at the point's UV sets; 1 when
// absent, skipped or texture code is off.
fn material_texel(m: u32, slot: u32, id: u32, tc: TexCoords) -> vec4<f32> {
    if !textures_on() || id >= texture_info.texture_count {
        return vec4<f32>(1.0);
    }
    return texture_sample(id, slot_uv(m, slot, tc));
}

// Texel index along one axis of n texels (mode 0 repeat, 1 clamp to edge, 2 mirrored repeat).
fn wrap_texel(x: f32, n: u32, mode: u32) -> u32 {
    var f = x - floor(x);
    if mode == 1u {
        f = clamp(x, 0.0, 1.0);
    } else if mode == 2u {
        let t = x - 2.0 * floor(0.5 * x);
        f = select(t, 2.0 - t, t >= 1.0);
    }
    let i = i32(floor(f * f32(n)));
    return u32(clamp(i, 0, i32(n) - 1));
}

// Linear RGBA of texture id at uv (nearest texel); 1 when absent or skipped.
fn texture_sample(id: u32, uv: vec2<f32>) -> vec4<f32> {
    if id >= texture_info.texture_count {
        return vec4<f32>(1.0);
    }
    let header = TextureHeader(textures[4u * id], textures[4u * id + 1u], textures[4u * id + 2u], textures[4u * id + 3u]);
    let off = header.offset;
    let w = header.width;
    let h = header.height;
    let flags = header.flags;
    if w == 0u || h == 0u {
        return vec4<f32>(1.0);
    }
    let k = wrap_texel(uv.y, h, (flags >> 10u) & 3u) * w + wrap_texel(uv.x, w, (flags >> 8u) & 3u);
    var c: vec4<f32>;
    if (flags & TEXTURE_F32) != 0u {
        let b = off + 4u * k;
        c = bitcast<vec4<f32>>(vec4<u32>(textures[b], textures[b + 1u], textures[b + 2u], textures[b + 3u]));
    } else {
        c = unpack4x8unorm(textures[off + k]);
    }
    if (flags & TEXTURE_SRGB) != 0u {
        c = vec4<f32>(srgb_decode(c.rgb), c.a);
    }
    return c;
}
