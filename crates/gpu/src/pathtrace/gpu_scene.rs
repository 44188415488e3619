//! GPU packing of a [`Scene`]: the group-0 buffers of `shaders/scene/bindings.wgsl`
//! ([`SCENE_BINDINGS`], shared by every renderer), the scene-wide [`SceneInfo`] uniform, and the
//! path tracer's per-dispatch [`Params`] uniform.
//!
//! | binding | buffer        | layout                                                        |
//! |--------:|---------------|---------------------------------------------------------------|
//! | 0       | scene_info    | [`SceneInfo`] (112 B: counts, environment tables, flags, BVH frame) |
//! | 1       | materials     | [`GpuMaterial`] per scene material (272 B)                     |
//! | 2       | material_ext  | [`GpuMaterialTextures`] per scene material (64 B: emission)    |
//! | 3       | vertices      | normals (3 f32 per vertex); positions are in `triangles`      |
//! | 4       | triangles     | per triangle 64 B, leaf order: its 3 corners (9 f32), 0, `[i0, i1, i2, material]`, 0, 0 |
//! | 5       | nodes         | [`super::bvh_pack::GpuBvhNode`] per interior BVH node (32 B: children's references and bounds, 16-bit) |
//! | 6       | lights        | [`LightRecord`] per emissive triangle (16 B)                   |
//! | 7       | env_data      | texels (3 f32), the `Distribution2D` tables, their guide tables |
//! | 8       | vertex_extra  | COLOR_0 (4 f32 per vertex), then TEXCOORD_1 (2 f32 per vertex) |
//!
//! The textures are bind group 2, shared with the rasterizer ([`crate::textures`]).
//!
//! Normals are tightly packed f32 (an `array<vec3<f32>>` would pad to 16 B). A triangle's
//! 64 bytes hold its nine corner coordinates first, then its indices and material id: the
//! traversal reads the corners with one 32-byte and one 8-byte load where the device has 64-bit
//! integers (`shaders/scene/fetch.wgsl`; three 16-byte loads otherwise, `fetch_narrow.wgsl`).
//! They are the only copy of the positions on the GPU. Empty arrays upload one zeroed element
//! (a binding cannot be empty) and the counts in [`SceneInfo`] keep the kernel from reading
//! them.
//!
//! ## Textures
//! When a material references a texture, the vertex buffer continues with TEXCOORD_0 (2 f32 per
//! vertex, from 3 · vertex_count) and, when the scene has tangents, the tangents (4 f32 per
//! vertex, from 5 · vertex_count); [`FLAG_TEXTURES`] / [`FLAG_TANGENTS`] in `SceneInfo::flags`
//! say so. `vertex_extra` holds COLOR_0 when the scene has it for every vertex ([`FLAG_COLORS`])
//! and TEXCOORD_1 when some texture slot reads it ([`FLAG_UV1`]). Every texture goes into one
//! `array<u32>`: a [`TextureHeader`] per texture, then its
//! texels row-major from the top row — one packed RGBA8 word (`unpack4x8unorm`) per 8-bit texel,
//! four f32 bit patterns per float texel. The kernel samples them with nearest filtering and the
//! glTF sampler's wrap modes (repeat, clamp, mirrored repeat), decoding sRGB per texel. Textures
//! that would push the buffer over the binding limit (the device's, at most
//! [`MAX_TEXTURE_BYTES`]) are skipped with a warning in [`GpuScene::warnings`] (width 0 in
//! the header): their materials then use their factors alone.

use crate::buffer::{storage_buffer, uniform_buffer};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pipeline::BindingDecl;
use crate::shader::Specialization;
use bytemuck::{Pod, Zeroable};
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::gpu_layout::GpuMaterialTextures;
use specula_scene::distribution::{guide_bits, guide_table};
use specula_scene::{EnvironmentKind, Scene};

/// Deepest BVH the kernel's traversal stack (64 entries, `PT_STACK`) can hold: the
/// traversal keeps the nearer child in a register and at most one pending sibling per level,
/// and writes slot sp (≤ depth) unconditionally, so depth + 1 ≤ 64 slots suffice; two spare.
pub const MAX_BVH_DEPTH: usize = 62;

/// `Params::flags` bit: no next-event estimation (BSDF sampling only). The `PT_FLAG_*` bits
/// are [`Params::flags`]'s, named as in `shaders/pathtrace.wgsl`; the `FLAG_*` / `SCENE_*`
/// bits below are [`SceneInfo::flags`]'s (another field: equal values do not collide).
pub const PT_FLAG_NO_NEE: u32 = 1;
/// `Params::flags` bit: independent samples (pcg4d) instead of Owen-scrambled Sobol.
pub const PT_FLAG_INDEPENDENT: u32 = 2;
/// `Params::flags` bit: light sampling only (with NEE): light samples weighted 1, emitters
/// reached by a non-delta BSDF sample weighted 0.
pub const PT_FLAG_LIGHT_ONLY: u32 = 4;
/// `SceneInfo::flags` bit: the vertex buffer carries UVs and the textures are bound.
pub const FLAG_TEXTURES: u32 = 2;
/// `SceneInfo::flags` bit: the vertex buffer carries tangents after the UVs.
pub const FLAG_TANGENTS: u32 = 4;
/// `SceneInfo::flags` bit: `vertex_extra` carries COLOR_0 (4 f32 per vertex, from 0).
pub const FLAG_COLORS: u32 = 8;
/// `SceneInfo::flags` bit: `vertex_extra` carries TEXCOORD_1 (2 f32 per vertex, after the colours).
pub const FLAG_UV1: u32 = 16;
/// `TextureHeader::flags` bit: texels are sRGB-encoded.
pub const TEXTURE_SRGB: u32 = 1;
/// `TextureHeader::flags` bit: texels are 4 f32 (else one packed RGBA8 word).
pub const TEXTURE_F32: u32 = 2;
/// Largest texture buffer uploaded (the storage-binding budget of the renderer).
pub const MAX_TEXTURE_BYTES: u64 = 128 << 20;
/// `SceneInfo::env_kind`: no environment light.
pub const ENV_NONE: u32 = 0;
/// `SceneInfo::env_kind`: constant radiance.
pub const ENV_CONSTANT: u32 = 1;
/// `SceneInfo::env_kind`: equirectangular map.
pub const ENV_MAP: u32 = 2;

/// The per-dispatch uniform of the path tracer (`struct Params` of `shaders/pathtrace.wgsl`;
/// the test `records_match_naga_layout` checks every offset).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Params {
    pub width: u32,
    pub height: u32,
    pub tile_y0: u32,
    pub tile_rows: u32,
    pub sample0: u32,
    pub samples: u32,
    pub seed: u32,
    pub max_depth: u32,
    pub cam_pos: [f32; 3],
    pub tan_half_fov: f32,
    pub cam_forward: [f32; 3],
    pub aspect: f32,
    pub cam_right: [f32; 3],
    /// [`PT_FLAG_NO_NEE`], [`PT_FLAG_INDEPENDENT`], [`PT_FLAG_LIGHT_ONLY`].
    pub flags: u32,
    pub cam_up: [f32; 3],
    pub rr_depth: u32,
    /// Workgroup order of the dispatch: workgroup (x, y) renders the tile
    /// ((x · s.x) mod groups x, (y · s.y) mod groups y), s coprime to each count (set by
    /// `PathTracer::dispatch`, [`group_stride`]).
    pub group_stride: [u32; 2],
    pub pad0: [u32; 2],
}

/// The stride of the Weyl permutation i ↦ (i · s) mod n of n workgroups: the integer nearest
/// n (√5 − 1)/2 that is coprime to n (0 for n = 1). Lavapipe hands each of its threads one
/// contiguous block of a dispatch's workgroups (Mesa `lp_cs_tpool_queue_task`: num_iters /
/// num_threads each); the permutation spreads every contiguous block evenly over the tile, so a
/// cheap region (sky) and an expensive one (geometry) no longer fall to different threads, one
/// idling while the other finishes. The pixels' samples are unchanged: the image is the same
/// bit for bit. n ≤ 65535 (wgpu's largest dispatch dimension) keeps i · s within u32.
pub fn group_stride(n: u32) -> u32 {
    if n <= 1 {
        return 0;
    }
    let gcd = |mut a: u32, mut b: u32| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    let golden = (f64::from(n) * 0.5 * (5f64.sqrt() - 1.0)).round() as u32;
    (golden.max(1)..n).find(|&s| gcd(s, n) == 1).unwrap_or(1)
}

/// The scene-wide uniform (`struct SceneInfo` of `shaders/scene/records.wgsl`), uploaded once
/// per scene; the test `records_match_naga_layout` checks every offset.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SceneInfo {
    pub env_const: [f32; 3],
    /// Probability that NEE samples the environment rather than a triangle.
    pub p_env: f32,
    pub env_kind: u32,
    pub env_width: u32,
    pub env_height: u32,
    pub emitter_count: u32,
    pub off_func: u32,
    pub off_cond: u32,
    pub off_row: u32,
    pub off_marg: u32,
    pub env_integral: f32,
    pub triangle_count: u32,
    pub vertex_count: u32,
    /// Entries of the texture header table (0 without textures).
    pub texture_count: u32,
    /// [`FLAG_TEXTURES`], [`FLAG_TANGENTS`].
    pub flags: u32,
    /// Offsets in `env_data` of the guide tables ([`specula_scene::distribution::guide_table`])
    /// of the marginal CDF and of the conditional CDFs (`env_height` tables, one per row).
    pub off_guide_marg: u32,
    pub off_guide_cond: u32,
    /// The guide tables' sizes: `bits_w | bits_h << 8` (2^bits + 1 entries each).
    pub env_guide_bits: u32,
    /// The BVH's quantisation frame ([`super::bvh_pack::BvhFrame`]): a node's child
    /// coordinate q decodes as `bvh_lo + q · bvh_step`; the root box is q = 0 … 65535.
    pub bvh_lo: [f32; 3],
    /// The BVH root's node reference (bvh_pack: an interior index or a leaf encoding).
    pub bvh_root: u32,
    pub bvh_step: [f32; 3],
    pub pad4: u32,
}

/// The scene's bindings, group 0 (`shaders/scene/bindings.wgsl`).
pub const SCENE_BINDINGS: [BindingDecl; 9] = [
    BindingDecl::uniform("scene_info", 0, 0),
    BindingDecl::storage("materials", 0, 1),
    BindingDecl::storage("material_ext", 0, 2),
    BindingDecl::storage("vertices", 0, 3),
    BindingDecl::storage("triangles", 0, 4),
    BindingDecl::storage("nodes", 0, 5),
    BindingDecl::storage("lights", 0, 6),
    BindingDecl::storage("env_data", 0, 7),
    BindingDecl::storage("vertex_extra", 0, 8),
];

/// One texture's place in the texture buffer (`struct TextureHeader` of
/// `shaders/scene/records.wgsl`, read as four words by `texture_sample`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureHeader {
    /// First texel word in the buffer.
    pub offset: u32,
    /// 0 when the texture was skipped.
    pub width: u32,
    pub height: u32,
    /// `TEXTURE_*` bits, then the wrap mode of s in bits 8–9 and of t in bits 10–11
    /// (0 repeat, 1 clamp to edge, 2 mirrored repeat).
    pub flags: u32,
}

/// One emissive triangle and its alias slot (`struct LightRecord` of
/// `shaders/scene/records.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LightRecord {
    pub triangle: u32,
    pub pmf: f32,
    pub alias_prob: f32,
    pub alias_index: u32,
}

/// The pipeline specialisation of a scene: [`Specialization`] (one typed struct for the path
/// tracer and the conformance kernel), under the name this module has always used.
pub type KernelSpec = Specialization;

/// The scene's buffers on the device (the group-0 bindings of every renderer).
pub struct GpuScene {
    pub(crate) materials: wgpu::Buffer,
    pub(crate) material_ext: wgpu::Buffer,
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) triangles: wgpu::Buffer,
    pub(crate) nodes: wgpu::Buffer,
    pub(crate) lights: wgpu::Buffer,
    pub(crate) env_data: wgpu::Buffer,
    pub(crate) vertex_extra: wgpu::Buffer,
    pub(crate) scene_info: wgpu::Buffer,
    /// The textures (bind group 2).
    pub textures: crate::textures::SceneTextures,
    /// The scene-wide uniform's contents.
    pub info: SceneInfo,
    /// The scene's camera.
    pub camera: specula_scene::Camera,
    /// The pipeline specialisation this scene needs.
    pub spec: KernelSpec,
    /// The packed materials as uploaded (kept to recompute `spec` on a material change).
    pub(crate) material_records: Vec<GpuMaterial>,
    /// Bytes of all buffers above.
    pub bytes: u64,
    /// Textures skipped (over the binding budget), one line each; also printed to stderr.
    pub warnings: Vec<String>,
}

fn checked<T: Pod>(
    ctx: &GpuContext,
    label: &'static str,
    data: &[T],
) -> Result<wgpu::Buffer, GpuError> {
    let limits = ctx.device.limits();
    let bytes = std::mem::size_of_val(data) as u64;
    let limit = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    if bytes > limit {
        return Err(GpuError::TooLarge {
            what: label,
            needed: bytes,
            limit,
        });
    }
    Ok(storage_buffer(ctx, label, data, false))
}

/// Packs a scene's materials (one [`GpuMaterial`] built from each material's `MaterialDesc`;
/// glTF base colour factors are already in the desc's reflectance) and their records.
pub fn pack_materials(scene: &Scene) -> (Vec<GpuMaterial>, Vec<GpuMaterialTextures>) {
    let mut mats: Vec<GpuMaterial> = scene
        .materials
        .iter()
        .map(|m| GpuMaterial::from_bsdf(&m.desc.build()))
        .collect();
    let mut ext: Vec<GpuMaterialTextures> =
        scene.materials.iter().map(|m| m.gpu_textures()).collect();
    if mats.is_empty() {
        mats.push(GpuMaterial::zeroed());
        ext.push(GpuMaterialTextures::zeroed());
    }
    (mats, ext)
}

/// The texture buffer (headers, then texels) within `limit` bytes, and a warning per skipped
/// texture.
pub fn pack_textures(scene: &Scene, limit: u64) -> (Vec<u32>, Vec<String>) {
    use specula_scene::{TextureData, Wrap};
    let n = scene.textures.len();
    let mut words: Vec<u32> = vec![0; 4 * n];
    let mut warnings = Vec::new();
    let limit_words = limit.min(MAX_TEXTURE_BYTES) / 4;
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 0u32,
        Wrap::ClampToEdge => 1,
        Wrap::MirroredRepeat => 2,
    };
    for (i, t) in scene.textures.iter().enumerate() {
        let texels = u64::from(t.width) * u64::from(t.height);
        let (len, f32_data) = match &t.data {
            TextureData::Rgba8(p) => (p.len() as u64, false),
            TextureData::RgbaF32(p) => (4 * p.len() as u64, true),
            #[allow(unreachable_patterns)]
            _ => (0, false),
        };
        let expected = if f32_data { 4 * texels } else { texels };
        if len == 0 || len != expected {
            warnings.push(format!(
                "texture {i} \"{}\": unsupported or inconsistent data; not sampled",
                t.name
            ));
            continue;
        }
        if words.len() as u64 + len > limit_words {
            warnings.push(format!(
                "texture {i} \"{}\" ({}×{}) skipped: the texture buffer would exceed {} MiB",
                t.name,
                t.width,
                t.height,
                (limit_words * 4) >> 20
            ));
            continue;
        }
        let offset = words.len() as u32;
        match &t.data {
            TextureData::Rgba8(p) => words.extend(p.iter().map(|&c| u32::from_le_bytes(c))),
            TextureData::RgbaF32(p) => words.extend(p.iter().flatten().map(|x| x.to_bits())),
            #[allow(unreachable_patterns)]
            _ => {}
        }
        let mut flags = (wrap(t.wrap[0]) << 8) | (wrap(t.wrap[1]) << 10);
        if t.srgb {
            flags |= TEXTURE_SRGB;
        }
        if f32_data {
            flags |= TEXTURE_F32;
        }
        words[4 * i..4 * i + 4].copy_from_slice(&[offset, t.width, t.height, flags]);
    }
    (words, warnings)
}

/// Probability that next-event estimation samples the environment rather than an emissive
/// triangle, by power (pbrt-v4's `PowerLightSampler`): Φ_env / (Φ_env + Φ_tri), with
/// Φ_tri = Σ π A L̄ (the scene's emitter table) and Φ_env = π R² ∫ L̄(ω) dω (pbrt-v4
/// `ImageInfiniteLight::Phi`; R the radius of the scene's bounding sphere, L̄ luminance;
/// ∫ L̄ dω = 2π² ∫∫ L̄ sin θ du dv for the equirectangular map, 4π L̄ for a constant).
/// Clamped to [0.05, 0.95] so that neither strategy is starved when the power estimate is
/// poor for the shading point (a bright sky over a room lit by a lamp); MIS keeps the
/// estimator unbiased for any value in (0, 1).
fn env_probability(scene: &Scene) -> f32 {
    use std::f64::consts::PI;
    let integral = match &scene.environment.kind {
        EnvironmentKind::Constant(c) => {
            4.0 * PI * f64::from(specula_scene::environment::luminance(*c))
        }
        EnvironmentKind::Map(m) => 2.0 * PI * PI * f64::from(m.distribution.integral),
        _ => 0.0,
    };
    let radius = scene.bvh.nodes.first().map_or(0.0, |n| {
        let d: f64 = (0..3).map(|k| f64::from(n.max[k] - n.min[k]).powi(2)).sum();
        0.5 * d.sqrt()
    });
    let phi_env = PI * radius * radius * integral;
    let phi_tri = f64::from(scene.emitters.total_power);
    let p = phi_env / (phi_env + phi_tri);
    if p.is_finite() {
        p.clamp(0.05, 0.95) as f32
    } else {
        0.5
    }
}

/// The environment's flat array and its part of [`SceneInfo`].
fn pack_environment(scene: &Scene, p: &mut SceneInfo) -> Result<Vec<f32>, GpuError> {
    let too_big = |n: usize| GpuError::InvalidInput(format!("environment table of {n} floats"));
    match &scene.environment.kind {
        EnvironmentKind::Constant(c) => {
            p.env_kind = if c.iter().any(|&x| x > 0.0) {
                ENV_CONSTANT
            } else {
                ENV_NONE
            };
            p.env_const = *c;
            Ok(c.to_vec())
        }
        EnvironmentKind::Map(m) => {
            let d = &m.distribution;
            let mut v: Vec<f32> = Vec::with_capacity(
                3 * m.texels.len()
                    + d.func.len()
                    + d.conditional_cdf.len()
                    + d.row_integral.len()
                    + d.marginal_cdf.len()
                    + (d.width + 2) * (d.height + 1),
            );
            v.extend(m.texels.iter().flatten());
            let off = |v: &Vec<f32>| u32::try_from(v.len()).map_err(|_| too_big(v.len()));
            p.off_func = off(&v)?;
            v.extend_from_slice(&d.func);
            p.off_cond = off(&v)?;
            v.extend_from_slice(&d.conditional_cdf);
            p.off_row = off(&v)?;
            v.extend_from_slice(&d.row_integral);
            p.off_marg = off(&v)?;
            v.extend_from_slice(&d.marginal_cdf);
            // Guide tables (u32 indices stored as f32 bits, i.e. subnormal patterns, which
            // loads and WGSL's bitcast carry unchanged): the environment's binary searches
            // become a few steps (docs/PERFORMANCE-render.md, session 13).
            p.off_guide_marg = off(&v)?;
            v.extend(
                guide_table(&d.marginal_cdf)
                    .1
                    .into_iter()
                    .map(f32::from_bits),
            );
            p.off_guide_cond = off(&v)?;
            for row in d.conditional_cdf.chunks_exact(d.width + 1) {
                v.extend(guide_table(row).1.into_iter().map(f32::from_bits));
            }
            p.env_guide_bits = guide_bits(d.width) | guide_bits(d.height) << 8;
            off(&v)?;
            p.env_kind = ENV_MAP;
            p.env_width = d.width as u32;
            p.env_height = d.height as u32;
            p.env_integral = d.integral;
            Ok(v)
        }
        _ => Err(GpuError::InvalidInput(
            "unsupported environment kind".into(),
        )),
    }
}

impl GpuScene {
    /// Uploads `scene`. Fails when an array exceeds the device's binding limit or the BVH is
    /// deeper than [`MAX_BVH_DEPTH`].
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<Self, GpuError> {
        Self::upload(ctx, scene, false)
    }

    /// Uploads `scene` for the preview pipeline: every material replaced by its Lambert
    /// stand-in ([`super::preview::preview_material`]) and no textures (vertex colours stay),
    /// so that its [`Self::spec`] is the diffuse-only kernel whatever the scene holds.
    /// The scene is copied once to drop its textures (host memory of one more scene while
    /// uploading).
    pub fn preview(ctx: &GpuContext, scene: &Scene) -> Result<Self, GpuError> {
        let bare = Scene {
            textures: Vec::new(),
            ..scene.clone()
        };
        Self::upload(ctx, &bare, true)
    }

    fn upload(ctx: &GpuContext, scene: &Scene, preview: bool) -> Result<Self, GpuError> {
        let depth = scene.bvh.stats.max_depth;
        if depth > MAX_BVH_DEPTH {
            return Err(GpuError::InvalidInput(format!(
                "BVH depth {depth} exceeds the traversal stack ({MAX_BVH_DEPTH})"
            )));
        }
        let mut base = SceneInfo {
            triangle_count: scene.indices.len() as u32,
            vertex_count: scene.positions.len() as u32,
            ..SceneInfo::default()
        };
        let (mut mats, ext) = pack_materials(scene);
        if preview {
            mats = mats.iter().map(super::preview::preview_material).collect();
        }
        // Normals first: the positions go into the triangle records below.
        let mut vertices: Vec<f32> = Vec::with_capacity(3 * scene.positions.len());
        vertices.extend(scene.normals.iter().flatten());
        let nv = scene.positions.len();
        let textures = crate::textures::SceneTextures::new(ctx, scene)?;
        let mut warnings = textures.warnings.clone();
        let mut extra: Vec<f32> = Vec::new();
        if textures.usage.vertex_colors {
            extra.extend(scene.colors.iter().flatten());
            base.flags |= FLAG_COLORS;
        }
        if textures.usage.uv_transforms && scene.uvs1.len() == nv {
            extra.extend(scene.uvs1.iter().flatten());
            base.flags |= FLAG_UV1;
        }
        if extra.is_empty() {
            extra.push(0.0);
        }
        if textures.usage.textures {
            let limits = ctx.device.limits();
            let limit = limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size);
            base.texture_count = textures.texture_info.texture_count;
            base.flags |= FLAG_TEXTURES;
            vertices.extend(scene.uvs.iter().flatten());
            if scene.tangents.len() == nv {
                if 4 * (vertices.len() + 4 * nv) as u64 <= limit {
                    vertices.extend(scene.tangents.iter().flatten());
                    base.flags |= FLAG_TANGENTS;
                } else {
                    warnings.push(
                        "tangents exceed the vertex-buffer limit: normal maps are not applied"
                            .into(),
                    );
                }
            }
            for w in &warnings {
                eprintln!("specula-gpu: warning: {w}");
            }
        }
        // Per triangle, 64 bytes (shaders/scene/fetch.wgsl): the nine corner coordinates
        // (f32 bits), a zero, (i0, i1, i2, material) and two zeros, so the traversal reads a
        // triangle's corners with one 32-byte and one 8-byte load where the device has 64-bit
        // words (three 16-byte loads otherwise).
        let triangles: Vec<[u32; 4]> = scene
            .indices
            .iter()
            .zip(&scene.material_ids)
            .flat_map(|(t, &m)| {
                let p = |k: usize| {
                    let v = scene
                        .positions
                        .get(t[k] as usize)
                        .copied()
                        .unwrap_or_default();
                    v.map(f32::to_bits)
                };
                let (p0, p1, p2) = (p(0), p(1), p(2));
                [
                    [p0[0], p0[1], p0[2], p1[0]],
                    [p1[1], p1[2], p2[0], p2[1]],
                    [p2[2], 0, t[0], t[1]],
                    [t[2], m, 0, 0],
                ]
            })
            .collect();
        let lights: Vec<LightRecord> = scene
            .emitters
            .emitters
            .iter()
            .zip(&scene.emitters.alias)
            .map(|(e, a)| LightRecord {
                triangle: e.triangle,
                pmf: e.pmf,
                alias_prob: a.prob,
                alias_index: a.alias,
            })
            .collect();
        base.emitter_count = lights.len() as u32;
        let env = pack_environment(scene, &mut base)?;
        base.p_env = match (base.env_kind != ENV_NONE, !lights.is_empty()) {
            (true, true) => env_probability(scene),
            (true, false) => 1.0,
            _ => 0.0,
        };
        let packed = super::bvh_pack::pack_bvh(&scene.bvh)?;
        let nodes = packed.nodes;
        base.bvh_lo = packed.frame.lo;
        base.bvh_root = packed.root;
        base.bvh_step = packed.frame.step;
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let s = Self {
            materials: checked(ctx, "materials", &mats)?,
            material_ext: checked(ctx, "material records", &ext)?,
            vertices: checked(ctx, "vertices", &vertices)?,
            triangles: checked(ctx, "triangles", &triangles)?,
            nodes: checked(ctx, "BVH nodes", &nodes)?,
            lights: checked(ctx, "emitters", &lights)?,
            env_data: checked(ctx, "environment", &env)?,
            vertex_extra: checked(ctx, "vertex attributes", &extra)?,
            scene_info: uniform_buffer(ctx, "scene info", &base),
            info: base,
            camera: scene.camera,
            spec: Specialization::for_materials(&mats),
            material_records: mats,
            bytes: 0,
            warnings,
            textures,
        };
        if let Some(e) = pollster::block_on(guard.pop()) {
            return Err(GpuError::Wgpu {
                operation: "uploading the scene",
                message: e.to_string(),
            });
        }
        let bytes = [
            &s.materials,
            &s.material_ext,
            &s.vertices,
            &s.triangles,
            &s.nodes,
            &s.lights,
            &s.env_data,
            &s.vertex_extra,
            &s.scene_info,
        ]
        .iter()
        .map(|b| b.size())
        .sum::<u64>()
            + s.textures.bytes;
        Ok(Self { bytes, ..s })
    }
}

impl GpuScene {
    /// The buffers of bind group 0 by binding name ([`SCENE_BINDINGS`]).
    pub(crate) fn bindings(&self) -> [(&'static str, &wgpu::Buffer); 9] {
        [
            ("scene_info", &self.scene_info),
            ("materials", &self.materials),
            ("material_ext", &self.material_ext),
            ("vertices", &self.vertices),
            ("triangles", &self.triangles),
            ("nodes", &self.nodes),
            ("lights", &self.lights),
            ("env_data", &self.env_data),
            ("vertex_extra", &self.vertex_extra),
        ]
    }

    /// True when the scene binds textures ([`FLAG_TEXTURES`]).
    pub fn uses_textures(&self) -> bool {
        self.info.flags & FLAG_TEXTURES != 0
    }

    /// Replaces material `index` on the device (one buffer write; nothing is recompiled).
    /// Fails, changing nothing, when `index` is out of range or `tracer` cannot render the
    /// scene with the new material ([`super::PathTracer::serves`]).
    pub fn set_material(
        &mut self,
        ctx: &GpuContext,
        tracer: &super::PathTracer,
        index: u32,
        material: &GpuMaterial,
    ) -> Result<(), GpuError> {
        let i = index as usize;
        if i >= self.material_records.len() {
            return Err(GpuError::InvalidInput(format!(
                "material {index} of {}",
                self.material_records.len()
            )));
        }
        let mut records = self.material_records.clone();
        records[i] = *material;
        let spec = KernelSpec::for_materials(&records);
        if !tracer.serves(&spec) {
            return Err(GpuError::InvalidInput(format!(
                "the pipeline cannot render material {index} after the change (needs {spec:?}); use KernelSpec::GENERIC"
            )));
        }
        let offset = (i * std::mem::size_of::<GpuMaterial>()) as u64;
        ctx.queue
            .write_buffer(&self.materials, offset, bytemuck::bytes_of(material));
        self.material_records = records;
        self.spec = spec;
        Ok(())
    }

    /// The packed materials as on the device.
    pub fn material_records(&self) -> &[GpuMaterial] {
        &self.material_records
    }

    /// Replaces every material on the device (one buffer write) whatever pipeline will render
    /// them; [`Self::spec`] becomes theirs. Fails, changing nothing, when the count differs.
    pub(crate) fn replace_materials(
        &mut self,
        ctx: &GpuContext,
        records: &[GpuMaterial],
    ) -> Result<(), GpuError> {
        if records.len() != self.material_records.len() {
            return Err(GpuError::InvalidInput(format!(
                "{} materials for a scene of {}",
                records.len(),
                self.material_records.len()
            )));
        }
        if records != self.material_records.as_slice() {
            ctx.queue
                .write_buffer(&self.materials, 0, bytemuck::cast_slice(records));
            self.material_records = records.to_vec();
            self.spec = KernelSpec::for_materials(records);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// A 2 × 2 emissive quad (L = 1, one-sided) at y = 0 under a constant environment of
    /// luminance Y: Φ_tri = π · 4 · 1, the bounds are 2 × 0 × 2 so R = √8 / 2 = √2 and
    /// Φ_env = π R² · 4π Y = 8π² Y; p_env = 8π²Y / (8π²Y + 4π), then the [0.05, 0.95] clamp.
    #[test]
    fn env_probability_follows_power() {
        use specula_brdf::MaterialDesc;
        use specula_scene::material::{MaterialSource, SceneMaterial};
        use specula_scene::{Environment, MeshInput, SceneBuilder};
        let scene = |y: f32| {
            let mut b = SceneBuilder::new("power");
            let desc = MaterialDesc::from_json_str(r#"{"bsdf":"diffuse"}"#).unwrap();
            let mut m = SceneMaterial::plain("light", desc, MaterialSource::Extras);
            m.emission = [1.0; 3];
            let m = b.add_material(m);
            b.add_mesh(MeshInput {
                positions: vec![
                    [-1.0, 0.0, 1.0],
                    [1.0, 0.0, 1.0],
                    [1.0, 0.0, -1.0],
                    [-1.0, 0.0, -1.0],
                ],
                indices: vec![[0, 1, 2], [0, 2, 3]],
                material: m,
                ..Default::default()
            })
            .unwrap();
            b.environment = Environment::constant([y; 3]);
            b.build()
        };
        let pi = std::f64::consts::PI;
        for y in [0.05f32, 0.1, 0.3] {
            let phi_env = 8.0 * pi * pi * f64::from(y);
            let want = (phi_env / (phi_env + 4.0 * pi)).clamp(0.05, 0.95);
            let got = f64::from(env_probability(&scene(y)));
            assert!((got - want).abs() < 1e-5, "Y {y}: {got} vs {want}");
        }
        assert_eq!(env_probability(&scene(100.0)), 0.95, "clamped");
        assert_eq!(env_probability(&scene(1e-6)), 0.05, "clamped");
    }

    /// The workgroup order is a permutation of every grid size wgpu allows (no tile rendered
    /// twice or skipped, no u32 overflow in i · s), and it spreads a contiguous half of the
    /// workgroups over the whole range: each quarter of the tiles gets 1/8 of them within
    /// 2/√n (loose: a golden-ratio Weyl sequence's discrepancy is O(log n / n); the identity
    /// order gives the first quarter all n/4 and the last none).
    #[test]
    fn group_stride_is_a_spreading_permutation() {
        for n in (1..=3000).chain([4095, 4096, 65534, 65535]) {
            let s = group_stride(n);
            assert!(s < n.max(1), "n {n}: stride {s}");
            assert!(u64::from(n - 1) * u64::from(s) <= u64::from(u32::MAX));
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let t = (u64::from(i) * u64::from(s) % u64::from(n)) as usize;
                assert!(!seen[t], "n {n}: tile {t} twice");
                seen[t] = true;
            }
            if n >= 64 {
                let mut quarters = [0u32; 4];
                for i in 0..n / 2 {
                    let t = u64::from(i) * u64::from(s) % u64::from(n);
                    quarters[(4 * t / u64::from(n)) as usize] += 1;
                }
                for q in quarters {
                    let share = f64::from(q) / f64::from(n);
                    assert!(
                        (share - 0.125).abs() <= 2.0 / f64::from(n).sqrt(),
                        "n {n}: {quarters:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn record_sizes() {
        assert_eq!(size_of::<Params>(), 112);
        assert_eq!(size_of::<SceneInfo>(), 112);
        assert_eq!(size_of::<super::super::bvh_pack::GpuBvhNode>(), 32);
        assert_eq!(offset_of!(SceneInfo, env_kind), 16);
        assert_eq!(size_of::<LightRecord>(), 16);
        assert_eq!(size_of::<GpuMaterialTextures>(), 64);
        assert_eq!(size_of::<TextureHeader>(), 16);
    }
}
