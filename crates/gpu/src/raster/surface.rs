//! The rasterizer's textured-surface plumbing: the per-vertex attributes textures and vertex
//! colours need (a second vertex buffer of [`SurfaceVertex`]), the per-material
//! [`specula_brdf::gpu_layout::GpuMaterialTextures`] records (group 1 of `shaders/raster.wgsl`) and the scene's textures
//! (group 2, the same [`SceneTextures`] and the same WGSL sampling code as the path tracer,
//! `shaders/scene/textures.wgsl`).

use crate::buffer::storage_buffer;
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pipeline::BindingDecl;
use crate::textures::{SceneTextures, TEXTURE_BINDINGS};
use bytemuck::{Pod, Zeroable};
use specula_scene::Scene;

/// The raster's material records, group 1 (`shaders/raster.wgsl`).
pub const SURFACE_BINDINGS: [BindingDecl; 1] = [BindingDecl::storage("material_ext", 1, 0)];

/// The attributes of one vertex that textured materials read (48 bytes; locations 3–6 of
/// `raster_vs`): TEXCOORD_0, TEXCOORD_1, COLOR_0 (1 when absent), TANGENT.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SurfaceVertex {
    pub uv0: [f32; 2],
    pub uv1: [f32; 2],
    pub color: [f32; 4],
    pub tangent: [f32; 4],
}

/// The vertex attributes of [`SurfaceVertex`] (vertex buffer 1).
pub const SURFACE_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![3 => Float32x2, 4 => Float32x2, 5 => Float32x4, 6 => Float32x4];

/// The [`SurfaceVertex`] of every packed vertex (`sources[k]` is the scene vertex packed
/// vertex k copies); attributes the scene lacks for some vertex are 0 (colour 1).
pub fn pack_surface_vertices(scene: &Scene, sources: &[u32]) -> Vec<SurfaceVertex> {
    let get = |v: &[[f32; 2]], i: usize| v.get(i).copied().unwrap_or([0.0; 2]);
    sources
        .iter()
        .map(|&i| {
            let i = i as usize;
            SurfaceVertex {
                uv0: get(&scene.uvs, i),
                uv1: get(&scene.uvs1, i),
                color: scene.colors.get(i).copied().unwrap_or([1.0; 4]),
                tangent: scene.tangents.get(i).copied().unwrap_or([0.0; 4]),
            }
        })
        .collect()
}

fn layout(ctx: &GpuContext, label: &str, decls: &[BindingDecl]) -> wgpu::BindGroupLayout {
    let entries: Vec<_> = decls
        .iter()
        .map(|d| d.layout_entry_for(wgpu::ShaderStages::FRAGMENT))
        .collect();
    ctx.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        })
}

fn group(
    ctx: &GpuContext,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    decls: &[BindingDecl],
    buffers: &[(&str, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = decls
        .iter()
        .filter_map(|d| {
            let (_, b) = buffers.iter().find(|(n, _)| *n == d.name)?;
            Some(wgpu::BindGroupEntry {
                binding: d.binding,
                resource: b.as_entire_binding(),
            })
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// Groups 1 and 2 of the raster and the second vertex buffer.
pub struct RasterSurface {
    /// Layouts of groups 1 and 2.
    pub layouts: [wgpu::BindGroupLayout; 2],
    /// Bind groups 1 and 2.
    pub groups: [wgpu::BindGroup; 2],
    /// Vertex buffer 1 ([`SurfaceVertex`] per packed vertex).
    pub vertices: wgpu::Buffer,
    /// The textures (what the pipeline must compile in: `textures.usage`).
    pub textures: SceneTextures,
    _material_ext: wgpu::Buffer,
}

impl RasterSurface {
    /// Uploads the surface attributes of the packed vertices (`sources` from
    /// [`super::gpu_raster::pack_geometry`]), the material records and the textures.
    pub fn new(ctx: &GpuContext, scene: &Scene, sources: &[u32]) -> Result<Self, GpuError> {
        let textures = SceneTextures::new(ctx, scene)?;
        for w in &textures.warnings {
            eprintln!("specula-gpu: warning: {w}");
        }
        let (_, ext) = crate::pathtrace::gpu_scene::pack_materials(scene);
        let material_ext = storage_buffer(ctx, "raster material records", &ext, false);
        let mut verts = pack_surface_vertices(scene, sources);
        if verts.is_empty() {
            verts.push(SurfaceVertex::default());
        }
        let vertices = wgpu::util::DeviceExt::create_buffer_init(
            &ctx.device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("raster surface vertices"),
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::VERTEX,
            },
        );
        let layouts = [
            layout(ctx, "raster materials", &SURFACE_BINDINGS),
            layout(ctx, "raster textures", &TEXTURE_BINDINGS),
        ];
        let groups = [
            group(
                ctx,
                "raster materials",
                &layouts[0],
                &SURFACE_BINDINGS,
                &[("material_ext", &material_ext)],
            ),
            group(
                ctx,
                "raster textures",
                &layouts[1],
                &TEXTURE_BINDINGS,
                &textures.entries(),
            ),
        ];
        Ok(Self {
            layouts,
            groups,
            vertices,
            textures,
            _material_ext: material_ext,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::RASTER;

    #[test]
    fn surface_vertex_is_48_bytes() {
        assert_eq!(std::mem::size_of::<SurfaceVertex>(), 48);
    }

    /// Groups 1 and 2 of `shaders/raster.wgsl` are exactly SURFACE_BINDINGS and
    /// TEXTURE_BINDINGS (name, binding).
    #[test]
    fn surface_and_texture_bindings_cover_the_shader() {
        let module = naga::front::wgsl::parse_str(RASTER.text).expect("raster.wgsl parses");
        let mut got: Vec<(u32, u32, String)> = module
            .global_variables
            .iter()
            .filter_map(|(_, g)| {
                let b = g.binding.as_ref()?;
                (b.group >= 1).then(|| (b.group, b.binding, g.name.clone().unwrap_or_default()))
            })
            .collect();
        got.sort();
        let mut want: Vec<(u32, u32, String)> = SURFACE_BINDINGS
            .iter()
            .chain(&TEXTURE_BINDINGS)
            .map(|d| (d.group, d.binding, d.name.to_string()))
            .collect();
        want.sort();
        assert_eq!(got, want);
    }
}
