//! Bind-group layouts of the rasterizer's shaders (one declaration each; the pipelines use them
//! explicitly) and the main bind group.
//!
//! `shaders/raster.wgsl` group 0, binding i = entry i of `MAIN_BINDINGS`: 0 the frame
//! uniform, 1 materials, 2 punctual lights, 3 area triangles, 4 shadow matrices, 5 the
//! prefiltered environment, 6 the DFG table, 7 the background, 8 the linear sampler, 9 the
//! shadow maps, 10 the comparison sampler, 11 per-material emission, 12 per-material IBL
//! reflection-albedo curves, 13 the fitted LTC tables (area lights).

use super::shadows::ShadowMaps;
use super::textures::LightingTextures;
use crate::device::GpuContext;
use wgpu::{BindingType as B, ShaderStages as S};

const STORAGE: B = B::Buffer {
    ty: wgpu::BufferBindingType::Storage { read_only: true },
    has_dynamic_offset: false,
    min_binding_size: None,
};
const UNIFORM: B = B::Buffer {
    ty: wgpu::BufferBindingType::Uniform,
    has_dynamic_offset: false,
    min_binding_size: None,
};

const fn float_texture(view_dimension: wgpu::TextureViewDimension, filterable: bool) -> B {
    B::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable },
        view_dimension,
        multisampled: false,
    }
}

/// Visibility and type of every binding of `shaders/raster.wgsl` group 0, in binding order.
const MAIN_BINDINGS: [(S, B); 14] = [
    (S::VERTEX_FRAGMENT, UNIFORM),
    (S::FRAGMENT, STORAGE),
    (S::FRAGMENT, STORAGE),
    (S::FRAGMENT, STORAGE),
    (S::FRAGMENT, STORAGE),
    (
        S::FRAGMENT,
        float_texture(wgpu::TextureViewDimension::D2Array, true),
    ),
    (
        S::FRAGMENT,
        float_texture(wgpu::TextureViewDimension::D2Array, true),
    ),
    (
        S::FRAGMENT,
        float_texture(wgpu::TextureViewDimension::D2, true),
    ),
    (S::FRAGMENT, B::Sampler(wgpu::SamplerBindingType::Filtering)),
    (
        S::FRAGMENT,
        B::Texture {
            sample_type: wgpu::TextureSampleType::Depth,
            view_dimension: wgpu::TextureViewDimension::D2Array,
            multisampled: false,
        },
    ),
    (
        S::FRAGMENT,
        B::Sampler(wgpu::SamplerBindingType::Comparison),
    ),
    (S::FRAGMENT, STORAGE),
    (S::FRAGMENT, STORAGE),
    (S::FRAGMENT, STORAGE),
];

/// `shaders/raster_display.wgsl` group 0: the resolved HDR image and the display uniform.
const DISPLAY_BINDINGS: [(S, B); 2] = [
    (
        S::FRAGMENT,
        float_texture(wgpu::TextureViewDimension::D2, false),
    ),
    (S::FRAGMENT, UNIFORM),
];

/// `shaders/raster_fxaa.wgsl` group 0: the aliased HDR image.
const FXAA_BINDINGS: [(S, B); 1] = [(
    S::FRAGMENT,
    float_texture(wgpu::TextureViewDimension::D2, false),
)];

/// `shaders/raster_shadow.wgsl` group 0: the layer's view-projection.
const SHADOW_BINDINGS: [(S, B); 1] = [(S::VERTEX, UNIFORM)];

fn layout(ctx: &GpuContext, label: &str, bindings: &[(S, B)]) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .enumerate()
        .map(|(i, (visibility, ty))| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: *visibility,
            ty: *ty,
            count: None,
        })
        .collect();
    ctx.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        })
}

/// The layout of `shaders/raster.wgsl` group 0.
pub fn main_layout(ctx: &GpuContext) -> wgpu::BindGroupLayout {
    layout(ctx, "raster", &MAIN_BINDINGS)
}

/// The layout of `shaders/raster_display.wgsl` group 0.
pub fn display_layout(ctx: &GpuContext) -> wgpu::BindGroupLayout {
    layout(ctx, "raster display", &DISPLAY_BINDINGS)
}

/// The layout of `shaders/raster_fxaa.wgsl` group 0.
pub fn fxaa_layout(ctx: &GpuContext) -> wgpu::BindGroupLayout {
    layout(ctx, "raster fxaa", &FXAA_BINDINGS)
}

/// The layout of `shaders/raster_shadow.wgsl` group 0.
pub fn shadow_layout(ctx: &GpuContext) -> wgpu::BindGroupLayout {
    layout(ctx, "raster shadow", &SHADOW_BINDINGS)
}

/// A bind group whose binding i is `resources[i]`.
pub fn bind_group(
    ctx: &GpuContext,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: &[wgpu::BindingResource<'_>],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .iter()
        .enumerate()
        .map(|(i, resource)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: resource.clone(),
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// What the main bind group binds.
pub struct MainResources<'a> {
    pub frame: &'a wgpu::Buffer,
    pub materials: &'a wgpu::Buffer,
    pub lights: &'a wgpu::Buffer,
    pub area: &'a wgpu::Buffer,
    pub shadows: &'a ShadowMaps,
    pub lighting: &'a LightingTextures,
    pub linear_sampler: &'a wgpu::Sampler,
    pub shadow_sampler: &'a wgpu::Sampler,
    pub emission: &'a wgpu::Buffer,
    pub ibl_curves: &'a wgpu::Buffer,
    pub ltc: &'a wgpu::Buffer,
}

/// The bind group of `shaders/raster.wgsl` group 0 (binding order at the top of this file).
pub fn main_bind_group(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    r: MainResources<'_>,
) -> wgpu::BindGroup {
    let array = |t: &wgpu::Texture| {
        t.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
    };
    let prefiltered = array(&r.lighting.prefiltered);
    let dfg = array(&r.lighting.dfg);
    let background = r.lighting.background.create_view(&Default::default());
    let shadow_maps = array(&r.shadows.texture);
    use wgpu::BindingResource::{Sampler, TextureView};
    bind_group(
        ctx,
        "raster",
        layout,
        &[
            r.frame.as_entire_binding(),
            r.materials.as_entire_binding(),
            r.lights.as_entire_binding(),
            r.area.as_entire_binding(),
            r.shadows.matrices.as_entire_binding(),
            TextureView(&prefiltered),
            TextureView(&dfg),
            TextureView(&background),
            Sampler(r.linear_sampler),
            TextureView(&shadow_maps),
            Sampler(r.shadow_sampler),
            r.emission.as_entire_binding(),
            r.ibl_curves.as_entire_binding(),
            r.ltc.as_entire_binding(),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::RASTER;

    /// Every `@binding(i)` of `shaders/raster.wgsl` group 0 has an entry here (and no more).
    #[test]
    fn main_bindings_cover_the_shader() {
        let module = naga::front::wgsl::parse_str(RASTER.text).expect("raster.wgsl parses");
        let mut bindings: Vec<u32> = module
            .global_variables
            .iter()
            .filter_map(|(_, g)| g.binding.as_ref())
            .filter(|b| b.group == 0)
            .map(|b| b.binding)
            .collect();
        bindings.sort_unstable();
        let expected: Vec<u32> = (0..MAIN_BINDINGS.len() as u32).collect();
        assert_eq!(bindings, expected);
    }
}
