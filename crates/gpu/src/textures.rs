//! The scene's textures on the GPU: bind group 2 of `shaders/scene/texture_bindings.wgsl`
//! ([`TEXTURE_BINDINGS`]), the same buffers and the same sampling code
//! (`shaders/scene/textures.wgsl`) for the path tracer and the rasterizer.
//!
//! | binding | buffer        | layout                                                        |
//! |--------:|---------------|---------------------------------------------------------------|
//! | 0       | texture_info  | [`TextureInfo`] (16 B: texture count, 0 when nothing samples)  |
//! | 1       | textures      | [`TextureHeader`](crate::pathtrace::gpu_scene::TextureHeader) per texture (16 B), then the texels (u32s)   |
//! | 2       | texture_slots | [`MaterialTextureSlots`] per scene material (128 B)            |
//!
//! Each texture slot of a material (base colour, metallic-roughness, normal, emissive) carries
//! the UV set it samples and its KHR_texture_transform as a 2 × 3 affine matrix
//! ([`specula_scene::material::UvTransform::matrix`]).
//!
//! What a scene needs compiled in is a [`TextureUsage`]: texture code (`TEXTURES_COMPILED`),
//! per-slot UV sets and transforms (`UV_TRANSFORMS_COMPILED`) and vertex colours
//! (`VERTEX_COLORS_COMPILED`); a pipeline built without one of them costs the scenes that do
//! not use it nothing.

use crate::buffer::{storage_buffer, uniform_buffer};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pathtrace::gpu_scene::pack_textures;
use crate::pipeline::BindingDecl;
use bytemuck::{Pod, Zeroable};
use specula_scene::Scene;
use specula_scene::material::{SceneMaterial, UvTransform};

/// The texture bindings, group 2 (`shaders/scene/texture_bindings.wgsl`).
pub const TEXTURE_BINDINGS: [BindingDecl; 3] = [
    BindingDecl::uniform("texture_info", 2, 0),
    BindingDecl::storage("textures", 2, 1),
    BindingDecl::storage("texture_slots", 2, 2),
];

/// `struct TextureInfo` of `shaders/scene/texture_bindings.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureInfo {
    /// Entries of the header table; 0 when no texture is sampled (none, or no TEXCOORD_0).
    pub texture_count: u32,
    pub flags: u32,
    pub pad0: u32,
    pub pad1: u32,
}

/// One texture slot (`struct TextureSlot`, 32 B): u' = row0 · (u, v, 1), v' = row1 · (u, v, 1).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureSlot {
    pub row0: [f32; 3],
    /// 0 → TEXCOORD_0, 1 → TEXCOORD_1.
    pub tex_coord: u32,
    pub row1: [f32; 3],
    pub pad: u32,
}

impl TextureSlot {
    /// The slot of `t` (a set beyond TEXCOORD_1, which the loader warns about, reads set 0).
    pub fn new(t: &UvTransform) -> Self {
        let [row0, row1] = t.matrix();
        Self {
            row0,
            tex_coord: u32::from(t.tex_coord == 1),
            row1,
            pad: 0,
        }
    }
}

/// A material's four slots (`struct MaterialTextureSlots`, 128 B), in the order base colour,
/// metallic-roughness, normal, emissive (`SLOT_*` of the WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct MaterialTextureSlots {
    pub slots: [TextureSlot; 4],
}

impl MaterialTextureSlots {
    /// The slots of material `m`.
    pub fn new(m: &SceneMaterial) -> Self {
        Self {
            slots: [
                m.base_color_uv,
                m.metallic_roughness_uv,
                m.normal_uv,
                m.emissive_uv,
            ]
            .map(|t| TextureSlot::new(&t)),
        }
    }
}

/// The textures of material `m` with the UV transform of each (texture id, transform).
fn material_slots(m: &SceneMaterial) -> [(Option<u32>, UvTransform); 4] {
    [
        (m.base_color_texture, m.base_color_uv),
        (m.metallic_roughness_texture, m.metallic_roughness_uv),
        (m.normal_texture, m.normal_uv),
        (m.emissive_texture, m.emissive_uv),
    ]
}

/// What a scene needs compiled into a renderer's pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextureUsage {
    /// Some material samples a texture and the scene has TEXCOORD_0 for every vertex.
    pub textures: bool,
    /// A sampled slot reads TEXCOORD_1 or has a KHR_texture_transform.
    pub uv_transforms: bool,
    /// The scene has COLOR_0 for every vertex.
    pub vertex_colors: bool,
}

impl TextureUsage {
    /// Everything compiled in: serves every scene.
    pub const ALL: Self = Self {
        textures: true,
        uv_transforms: true,
        vertex_colors: true,
    };

    /// What `scene` needs.
    pub fn of(scene: &Scene) -> Self {
        let nv = scene.positions.len();
        let textures = !scene.textures.is_empty()
            && nv > 0
            && scene.uvs.len() == nv
            && scene
                .materials
                .iter()
                .any(|m| material_slots(m).iter().any(|(t, _)| t.is_some()));
        let uv_transforms = textures
            && scene.materials.iter().any(|m| {
                material_slots(m)
                    .iter()
                    .any(|(t, uv)| t.is_some() && (uv.tex_coord == 1 || !uv.is_identity()))
            });
        Self {
            textures,
            uv_transforms,
            vertex_colors: nv > 0 && scene.colors.len() == nv,
        }
    }

    /// True when a pipeline compiled with `self` renders a scene needing `need`.
    pub fn serves(&self, need: &Self) -> bool {
        (self.textures || !need.textures)
            && (self.uv_transforms || !need.uv_transforms)
            && (self.vertex_colors || !need.vertex_colors)
    }

    /// The pipeline-overridable constants of `shaders/scene/textures.wgsl` and
    /// `shaders/material/surface.wgsl`.
    pub fn constants(&self) -> [(&'static str, f64); 3] {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        [
            ("TEXTURES_COMPILED", b(self.textures)),
            ("UV_TRANSFORMS_COMPILED", b(self.uv_transforms)),
            ("VERTEX_COLORS_COMPILED", b(self.vertex_colors)),
        ]
    }
}

/// The group-2 buffers of a scene.
pub struct SceneTextures {
    pub(crate) info: wgpu::Buffer,
    pub(crate) textures: wgpu::Buffer,
    pub(crate) slots: wgpu::Buffer,
    /// What the scene needs compiled in.
    pub usage: TextureUsage,
    /// The uniform's contents.
    pub texture_info: TextureInfo,
    /// Textures skipped (over the binding budget), one line each.
    pub warnings: Vec<String>,
    /// Bytes of the three buffers.
    pub bytes: u64,
}

impl SceneTextures {
    /// Packs and uploads the textures of `scene` (nothing but one zero word when
    /// [`TextureUsage::textures`] is false).
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<Self, GpuError> {
        let usage = TextureUsage::of(scene);
        let limits = ctx.device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let (mut words, warnings) = if usage.textures {
            pack_textures(scene, limit)
        } else {
            (Vec::new(), Vec::new())
        };
        if words.is_empty() {
            words.push(0);
        }
        let info = TextureInfo {
            texture_count: if usage.textures {
                scene.textures.len() as u32
            } else {
                0
            },
            ..TextureInfo::default()
        };
        let mut slots: Vec<MaterialTextureSlots> = scene
            .materials
            .iter()
            .map(MaterialTextureSlots::new)
            .collect();
        if slots.is_empty() {
            slots.push(MaterialTextureSlots::default());
        }
        let bytes = 4 * words.len() as u64;
        if bytes > limit {
            return Err(GpuError::TooLarge {
                what: "textures",
                needed: bytes,
                limit,
            });
        }
        let s = Self {
            info: uniform_buffer(ctx, "texture info", &info),
            textures: storage_buffer(ctx, "textures", &words, false),
            slots: storage_buffer(ctx, "texture slots", &slots, false),
            usage,
            texture_info: info,
            warnings,
            bytes: 0,
        };
        let bytes = s.info.size() + s.textures.size() + s.slots.size();
        Ok(Self { bytes, ..s })
    }

    /// The (binding name, buffer) pairs of group 2.
    pub fn entries(&self) -> [(&'static str, &wgpu::Buffer); 3] {
        [
            ("texture_info", &self.info),
            ("textures", &self.textures),
            ("texture_slots", &self.slots),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pathtrace::gpu_scene::TextureHeader;
    use std::mem::{offset_of, size_of};

    #[test]
    fn record_sizes() {
        assert_eq!(size_of::<TextureInfo>(), 16);
        assert_eq!(size_of::<TextureSlot>(), 32);
        assert_eq!(offset_of!(TextureSlot, row1), 16);
        assert_eq!(size_of::<MaterialTextureSlots>(), 128);
        assert_eq!(size_of::<TextureHeader>(), 16);
    }

    /// The slot's rows are the transform's matrix: (u, v) through the rows equals
    /// `UvTransform::apply` (the same f32 products and sums, so exactly).
    #[test]
    fn slot_rows_apply_the_transform() {
        let t = UvTransform {
            tex_coord: 1,
            offset: [0.25, -0.5],
            rotation: 0.7,
            scale: [2.0, 0.5],
        };
        let s = TextureSlot::new(&t);
        assert_eq!(s.tex_coord, 1);
        let uv = [0.3f32, 0.9];
        let row = |r: [f32; 3]| r[0] * uv[0] + r[1] * uv[1] + r[2];
        assert_eq!([row(s.row0), row(s.row1)], t.apply(uv));
        let set2 = TextureSlot::new(&UvTransform {
            tex_coord: 2,
            ..UvTransform::default()
        });
        assert_eq!(set2.tex_coord, 0);
    }
}
