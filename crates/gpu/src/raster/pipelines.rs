//! The rasterizer's render pipelines: the main pass (scene and background, specialised by the
//! scene's [`KernelSpec`]), the shadow-map depth pass and the display pass.

use super::gpu_raster::{RasterVertex, VERTEX_ATTRIBUTES};
use super::surface::{SURFACE_ATTRIBUTES, SurfaceVertex};
use super::{DEPTH_FORMAT, HDR_FORMAT};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pathtrace::KernelSpec;
use crate::pipeline::pop_scope;
use crate::shader::{RASTER, RASTER_DISPLAY, RASTER_FXAA, RASTER_SHADOW};
use crate::textures::TextureUsage;

fn module(ctx: &GpuContext, label: &str, source: &'static str) -> wgpu::ShaderModule {
    ctx.device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        })
}

fn pipeline_layout(
    ctx: &GpuContext,
    label: &str,
    layouts: &[&wgpu::BindGroupLayout],
) -> wgpu::PipelineLayout {
    let layouts: Vec<Option<&wgpu::BindGroupLayout>> = layouts.iter().copied().map(Some).collect();
    ctx.device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &layouts,
            immediate_size: 0,
        })
}

fn depth_state(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

/// The main-pass pipelines of one specialisation.
pub struct Pipelines {
    pub spec: KernelSpec,
    /// Texture, UV-transform and vertex-colour code compiled in.
    pub usage: TextureUsage,
    /// Sample count the pipelines were compiled for.
    pub msaa: u32,
    /// The scene: `raster_vs` / `raster_fs`; depth test `Less` with writes, or with the depth
    /// pre-pass `LessEqual` without writes (only the nearest fragment of each sample passes,
    /// so each sample is shaded once).
    pub main: wgpu::RenderPipeline,
    /// The depth pre-pass: `raster_vs` (the same vertex code as [`Self::main`], `@invariant`
    /// position, so the depths agree exactly) and no fragment stage, depth `Less` with writes.
    pub prepass: Option<wgpu::RenderPipeline>,
    /// The environment behind the scene, drawn after it: a full-screen triangle at the far
    /// plane with depth test `LessEqual` and no writes, so it shades only the pixels no
    /// geometry covers (the depth buffer still holds its clear value 1 there).
    pub background: wgpu::RenderPipeline,
}

/// Compiles the main-pass pipelines for `spec` and `usage` at `msaa` samples, with the depth
/// pre-pass when `prepass`; `layouts` are those of groups 0 (main), 1 (material records) and
/// 2 (textures).
pub fn build_pipelines(
    ctx: &GpuContext,
    layouts: &[&wgpu::BindGroupLayout; 3],
    spec: KernelSpec,
    usage: TextureUsage,
    msaa: u32,
    prepass: bool,
) -> Result<Pipelines, GpuError> {
    let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let m = module(ctx, "raster", RASTER.text);
    let pl = pipeline_layout(ctx, "raster", layouts);
    let mut consts = spec.constants();
    consts.extend(usage.constants());
    let options = wgpu::PipelineCompilationOptions {
        constants: &consts,
        ..Default::default()
    };
    let multisample = wgpu::MultisampleState {
        count: msaa,
        mask: !0,
        alpha_to_coverage_enabled: false,
    };
    let target = [Some(wgpu::ColorTargetState {
        format: HDR_FORMAT,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })];
    let stride = std::mem::size_of::<RasterVertex>() as u64;
    let buffers = [
        Some(wgpu::VertexBufferLayout {
            array_stride: stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &VERTEX_ATTRIBUTES,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SurfaceVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &SURFACE_ATTRIBUTES,
        }),
    ];
    let vertex = wgpu::VertexState {
        module: &m,
        entry_point: Some("raster_vs"),
        compilation_options: options.clone(),
        buffers: &buffers,
    };
    let primitive = wgpu::PrimitiveState {
        topology: wgpu::PrimitiveTopology::TriangleList,
        front_face: wgpu::FrontFace::Ccw,
        cull_mode: None,
        ..Default::default()
    };
    let main_depth = if prepass {
        depth_state(false, wgpu::CompareFunction::LessEqual)
    } else {
        depth_state(true, wgpu::CompareFunction::Less)
    };
    let prepass = prepass.then(|| {
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("raster depth pre-pass"),
                layout: Some(&pl),
                vertex: vertex.clone(),
                primitive,
                depth_stencil: Some(depth_state(true, wgpu::CompareFunction::Less)),
                multisample,
                fragment: None,
                multiview_mask: None,
                cache: None,
            })
    });
    let main_for = |consts: &[(&str, f64)]| {
        let options = wgpu::PipelineCompilationOptions {
            constants: consts,
            ..Default::default()
        };
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("raster main"),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    compilation_options: options.clone(),
                    ..vertex.clone()
                },
                primitive,
                depth_stencil: Some(main_depth.clone()),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &m,
                    entry_point: Some("raster_fs"),
                    compilation_options: options,
                    targets: &target,
                }),
                multiview_mask: None,
                cache: None,
            })
    };
    let main = main_for(&consts);

    let background = ctx
        .device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("raster background"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &m,
                entry_point: Some("background_vs"),
                compilation_options: options.clone(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: Some(depth_state(false, wgpu::CompareFunction::LessEqual)),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &m,
                entry_point: Some("background_fs"),
                compilation_options: options,
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
    pop_scope(guard, "creating the raster pipelines")?;
    Ok(Pipelines {
        spec,
        usage,
        msaa,
        main,
        prepass,
        background,
    })
}

/// The depth-only shadow-map pipeline (positions only, slope-scaled depth bias).
pub fn shadow_pipeline(ctx: &GpuContext, layout: &wgpu::BindGroupLayout) -> wgpu::RenderPipeline {
    let m = module(ctx, "raster shadow", RASTER_SHADOW.text);
    let pl = pipeline_layout(ctx, "raster shadow", &[layout]);
    ctx.device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("raster shadow"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &m,
                entry_point: Some("shadow_vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<RasterVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &VERTEX_ATTRIBUTES[..1],
                })],
            },
            primitive: Default::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                bias: wgpu::DepthBiasState {
                    constant: 0,
                    slope_scale: 1.5,
                    clamp: 0.0,
                },
                ..depth_state(true, wgpu::CompareFunction::Less)
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        })
}

/// The display pipeline (exposure, tonemap, sRGB) into a target of `format`.
pub fn display_pipeline(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let entry = ("display_vs", "display_fs");
    fullscreen_pipeline(
        ctx,
        "raster display",
        RASTER_DISPLAY.text,
        entry,
        layout,
        format,
    )
}

/// The FXAA pass (`shaders/raster_fxaa.wgsl`): the aliased HDR image into the resolved one.
pub fn fxaa_pipeline(ctx: &GpuContext, layout: &wgpu::BindGroupLayout) -> wgpu::RenderPipeline {
    let entry = ("fxaa_vs", "fxaa_fs");
    fullscreen_pipeline(
        ctx,
        "raster fxaa",
        RASTER_FXAA.text,
        entry,
        layout,
        HDR_FORMAT,
    )
}

/// A full-screen-triangle pipeline of `source`'s (vertex, fragment) entry points into `format`
/// (no depth, no blending, one sample).
fn fullscreen_pipeline(
    ctx: &GpuContext,
    label: &str,
    source: &'static str,
    (vs, fs): (&str, &str),
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let m = module(ctx, label, source);
    let pl = pipeline_layout(ctx, label, &[layout]);
    ctx.device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &m,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &m,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
}
