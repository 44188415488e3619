//! The [`Rasterizer`]: pipelines, the shadow / main / display passes, and the API the editor
//! drives (render into a caller-owned texture, `set_material`, camera / environment /
//! exposure updates without rebuilding the scene, frame time readable).
//!
//! ## Passes of a frame
//! 1. Shadow maps (when the scene has punctual lights and shadows are on): one depth-only draw
//!    of the scene per layer into a `Depth32Float` 2D array (six layers per point light).
//! 2. Main pass, 4× MSAA into `Rgba16Float` (linear radiance) resolved to a single-sample
//!    texture: the background (the environment, bilinear, at the level matching the pixel
//!    footprint) at the far plane, then the scene, shaded by `raster_fs`.
//! 3. Display (only [`Rasterizer::render_to`]): exposure, the filmic curve and sRGB into the
//!    caller's texture. [`Rasterizer::render_hdr`] instead reads the linear image back, and
//!    the CLI applies the same transform on the CPU (`specula_lighting::tonemap`).
//!
//! ## Specialisation
//! Pipelines are compiled with the scene's `DISTRIBUTION`, `MASKING` and `FRESNEL_MODE`
//! (the path tracer's [`KernelSpec`]); `set_material` recompiles only when that changes.

use super::gpu_raster::{
    self, AreaTriangle, FLAG_BACKGROUND, FLAG_EMISSION, FLAG_IBL, FLAG_IBL_TRANSMISSION,
    FLAG_SHADOWS, RasterFrame, RasterLight, RasterVertex, VERTEX_ATTRIBUTES,
};
use super::textures::LightingTextures;
use crate::buffer::{storage_buffer, uniform_buffer, wait};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pathtrace::KernelSpec;
use crate::shader::{RASTER, RASTER_DISPLAY, RASTER_SHADOW};
use glam::Vec3;
use glam::camera::rh::proj::directx;
use glam::camera::rh::view::look_to_mat4;
use specula_brdf::MaterialDesc;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_lighting::tonemap::Tonemap;
use specula_scene::{Camera, Environment, Scene};
use std::time::{Duration, Instant};
use wgpu::util::DeviceExt;

/// Colour format of the main pass (linear radiance).
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth format of the main pass and the shadow maps.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What the rasterizer draws and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterSettings {
    pub width: u32,
    pub height: u32,
    /// Exposure in stops (display pass only; `render_hdr` is unscaled).
    pub exposure: f32,
    pub tonemap: Tonemap,
    /// 1 or 4.
    pub msaa: u32,
    /// Shadow-map resolution (0: no shadows).
    pub shadow_size: u32,
    /// Sub-triangles per edge of the area-light quadrature (n² points per emissive triangle).
    pub area_subdiv: u32,
    /// Image-based lighting from the environment.
    pub ibl: bool,
    /// The dielectric's thin-slab IBL transmission (off for comparisons with a depth-2 path
    /// tracer, which sees no light through a closed object).
    pub ibl_transmission: bool,
    /// Draw the environment behind the scene.
    pub background: bool,
    /// Emissive surfaces show their emission.
    pub emission: bool,
    /// Compile the generic pipeline (every kind and mode) instead of one specialised to the
    /// scene, so `set_material` never recompiles (tests that sweep materials; an editor that
    /// prefers no compile stalls).
    pub generic: bool,
}

impl Default for RasterSettings {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            exposure: 0.0,
            tonemap: Tonemap::Filmic,
            msaa: 4,
            shadow_size: 1024,
            area_subdiv: 3,
            ibl: true,
            ibl_transmission: true,
            background: true,
            emission: true,
            generic: false,
        }
    }
}

/// A linear RGB image read back from the main pass, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct HdrImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
}

struct Targets {
    width: u32,
    height: u32,
    color_msaa: Option<wgpu::Texture>,
    resolved: wgpu::Texture,
    depth: wgpu::Texture,
}

struct Pipelines {
    spec: KernelSpec,
    main: wgpu::RenderPipeline,
    background: wgpu::RenderPipeline,
}

/// The rasterizer over one uploaded scene.
pub struct Rasterizer {
    settings: RasterSettings,
    camera: Camera,
    /// Scene bounding sphere, for the near and far planes.
    bounds: (Vec3, f32),
    materials_cpu: Vec<GpuMaterial>,
    materials: wgpu::Buffer,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    lights: wgpu::Buffer,
    light_count: u32,
    area: wgpu::Buffer,
    area_count: u32,
    emission: wgpu::Buffer,
    shadow_mats: wgpu::Buffer,
    shadow_layers: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    shadow_maps: wgpu::Texture,
    shadow_pipeline: wgpu::RenderPipeline,
    frame: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    bind: Option<wgpu::BindGroup>,
    lighting: LightingTextures,
    linear_sampler: wgpu::Sampler,
    shadow_sampler: wgpu::Sampler,
    pipelines: Pipelines,
    targets: Targets,
    display: Vec<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
    display_layout: wgpu::BindGroupLayout,
    display_uniform: wgpu::Buffer,
    last_frame: Duration,
}

fn scope(guard: wgpu::ErrorScopeGuard, operation: &'static str) -> Result<(), GpuError> {
    match pollster::block_on(guard.pop()) {
        Some(e) => Err(GpuError::Wgpu {
            operation,
            message: e.to_string(),
        }),
        None => Ok(()),
    }
}

fn module(ctx: &GpuContext, label: &str, source: &'static str) -> wgpu::ShaderModule {
    ctx.device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        })
}

/// The bind-group layout of `shaders/raster.wgsl` group 0 (one declaration; the pipelines use
/// it explicitly).
fn main_layout(ctx: &GpuContext) -> wgpu::BindGroupLayout {
    use wgpu::{BindingType as B, ShaderStages as S};
    let storage = B::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only: true },
        has_dynamic_offset: false,
        min_binding_size: None,
    };
    let float_tex = |dim| B::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable: true },
        view_dimension: dim,
        multisampled: false,
    };
    let types = [
        (
            S::VERTEX | S::FRAGMENT,
            B::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        ),
        (S::FRAGMENT, storage),
        (S::FRAGMENT, storage),
        (S::FRAGMENT, storage),
        (S::FRAGMENT, storage),
        (S::FRAGMENT, float_tex(wgpu::TextureViewDimension::D2Array)),
        (S::FRAGMENT, float_tex(wgpu::TextureViewDimension::D2Array)),
        (S::FRAGMENT, float_tex(wgpu::TextureViewDimension::D2)),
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
        (S::FRAGMENT, storage),
    ];
    let entries: Vec<wgpu::BindGroupLayoutEntry> = types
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
            label: Some("raster"),
            entries: &entries,
        })
}

fn build_pipelines(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    spec: KernelSpec,
    msaa: u32,
) -> Result<Pipelines, GpuError> {
    let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let m = module(ctx, "raster", RASTER.text);
    let pl = ctx
        .device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("raster"),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
    let consts = spec.constants();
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
    let main = ctx
        .device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("raster main"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &m,
                entry_point: Some("raster_vs"),
                compilation_options: options.clone(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: stride,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &VERTEX_ATTRIBUTES,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &m,
                entry_point: Some("raster_fs"),
                compilation_options: options.clone(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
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
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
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
    scope(guard, "creating the raster pipelines")?;
    Ok(Pipelines {
        spec,
        main,
        background,
    })
}

fn shadow_pipeline(ctx: &GpuContext, layout: &wgpu::BindGroupLayout) -> wgpu::RenderPipeline {
    let m = module(ctx, "raster shadow", RASTER_SHADOW.text);
    let pl = ctx
        .device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("raster shadow"),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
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
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: wgpu::DepthBiasState {
                    constant: 0,
                    slope_scale: 1.5,
                    clamp: 0.0,
                },
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        })
}

fn make_targets(ctx: &GpuContext, w: u32, h: u32, msaa: u32) -> Targets {
    let tex = |label, format, samples, usage| {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
    Targets {
        width: w,
        height: h,
        color_msaa: (msaa > 1).then(|| tex("raster colour (msaa)", HDR_FORMAT, msaa, attach)),
        resolved: tex(
            "raster colour",
            HDR_FORMAT,
            1,
            attach | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        ),
        depth: tex("raster depth", DEPTH_FORMAT, msaa, attach),
    }
}

fn uniform_layout(ctx: &GpuContext, label: &str) -> wgpu::BindGroupLayout {
    ctx.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        })
}

fn at_least_one<T: bytemuck::Pod + bytemuck::Zeroable>(mut v: Vec<T>) -> Vec<T> {
    if v.is_empty() {
        v.push(T::zeroed());
    }
    v
}

impl Rasterizer {
    /// Uploads `scene`, integrates the lighting tables its materials need and compiles the
    /// pipelines specialised to it.
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        settings: RasterSettings,
    ) -> Result<Self, GpuError> {
        if settings.width == 0 || settings.height == 0 {
            return Err(GpuError::InvalidInput(format!(
                "image size {}×{}",
                settings.width, settings.height
            )));
        }
        let max = ctx.device.limits().max_texture_dimension_2d;
        if settings.width > max || settings.height > max {
            return Err(GpuError::InvalidInput(format!(
                "image size {}×{} exceeds the device's {max}",
                settings.width, settings.height
            )));
        }
        if !matches!(settings.msaa, 1 | 4) {
            return Err(GpuError::InvalidInput(format!(
                "msaa {} (allowed: 1, 4)",
                settings.msaa
            )));
        }
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let (mats, _) = crate::pathtrace::gpu_scene::pack_materials(scene);
        let (verts, idx) = gpu_raster::pack_geometry(scene);
        let shadows = settings.shadow_size > 0;
        let (lights, mats_l) = gpu_raster::pack_lights(scene, shadows, settings.shadow_size);
        let area = gpu_raster::pack_area_lights(scene);
        let vertices = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("raster vertices"),
                contents: bytemuck::cast_slice(&at_least_one(verts)),
                usage: wgpu::BufferUsages::VERTEX,
            });
        let index_count = idx.len() as u32;
        let indices = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("raster indices"),
                contents: bytemuck::cast_slice(&at_least_one(idx)),
                usage: wgpu::BufferUsages::INDEX,
            });
        let layers = (mats_l.len() as u32).max(1);
        let shadow_size = settings.shadow_size.max(1);
        let shadow_maps = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow maps"),
            size: wgpu::Extent3d {
                width: shadow_size,
                height: shadow_size,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_uniform_layout = uniform_layout(ctx, "raster shadow");
        let shadow_layers = mats_l
            .iter()
            .map(|m| {
                let b = uniform_buffer(ctx, "shadow view-projection", &m.to_cols_array_2d());
                let g = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("raster shadow"),
                    layout: &shadow_uniform_layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: b.as_entire_binding(),
                    }],
                });
                (b, g)
            })
            .collect();
        let shadow_mat_data: Vec<[[f32; 4]; 4]> =
            at_least_one(mats_l.iter().map(|m| m.to_cols_array_2d()).collect());
        let layout = main_layout(ctx);
        let display_layout =
            ctx.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("raster display"),
                    entries: &[
                        wgpu::BindGroupLayoutEntry {
                            binding: 0,
                            visibility: wgpu::ShaderStages::FRAGMENT,
                            ty: wgpu::BindingType::Texture {
                                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                                view_dimension: wgpu::TextureViewDimension::D2,
                                multisampled: false,
                            },
                            count: None,
                        },
                        wgpu::BindGroupLayoutEntry {
                            binding: 1,
                            visibility: wgpu::ShaderStages::FRAGMENT,
                            ty: wgpu::BindingType::Buffer {
                                ty: wgpu::BufferBindingType::Uniform,
                                has_dynamic_offset: false,
                                min_binding_size: None,
                            },
                            count: None,
                        },
                    ],
                });
        let spec = if settings.generic {
            KernelSpec::GENERIC
        } else {
            KernelSpec::for_materials(&mats)
        };
        let lighting = LightingTextures::new(ctx, &scene.environment, &mats);
        let mut r = Self {
            settings,
            camera: scene.camera,
            bounds: gpu_raster::bounding_sphere(scene),
            materials: storage_buffer(ctx, "raster materials", &mats, false),
            materials_cpu: mats,
            vertices,
            indices,
            index_count,
            light_count: lights.len() as u32,
            lights: storage_buffer(
                ctx,
                "raster lights",
                &at_least_one::<RasterLight>(lights),
                false,
            ),
            area_count: area.len() as u32,
            area: storage_buffer(
                ctx,
                "raster area lights",
                &at_least_one::<AreaTriangle>(area),
                false,
            ),
            emission: storage_buffer(
                ctx,
                "raster emission",
                &gpu_raster::pack_emission(scene),
                false,
            ),
            shadow_mats: storage_buffer(ctx, "shadow matrices", &shadow_mat_data, false),
            shadow_layers,
            shadow_maps,
            shadow_pipeline: shadow_pipeline(ctx, &shadow_uniform_layout),
            frame: uniform_buffer(ctx, "raster frame", &RasterFrame::zeroed_frame()),
            bind: None,
            lighting,
            linear_sampler: ctx.device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("raster linear"),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                address_mode_w: wgpu::AddressMode::ClampToEdge,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            }),
            shadow_sampler: ctx.device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("raster shadow"),
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                compare: Some(wgpu::CompareFunction::LessEqual),
                ..Default::default()
            }),
            pipelines: build_pipelines(ctx, &layout, spec, settings.msaa)?,
            layout,
            targets: make_targets(ctx, settings.width, settings.height, settings.msaa),
            display: Vec::new(),
            display_layout,
            display_uniform: uniform_buffer(ctx, "raster display", &[0u32; 4]),
            last_frame: Duration::ZERO,
        };
        r.rebind(ctx);
        scope(guard, "uploading the raster scene")?;
        Ok(r)
    }

    fn rebind(&mut self, ctx: &GpuContext) {
        let arr = |t: &wgpu::Texture| {
            t.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        };
        let pre = arr(&self.lighting.prefiltered);
        let dfg = arr(&self.lighting.dfg);
        let bg = self.lighting.background.create_view(&Default::default());
        let sm = arr(&self.shadow_maps);
        let entries = [
            wgpu::BindGroupEntry {
                binding: 0,
                resource: self.frame.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: self.materials.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: self.lights.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: self.area.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: self.shadow_mats.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: wgpu::BindingResource::TextureView(&pre),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: wgpu::BindingResource::TextureView(&dfg),
            },
            wgpu::BindGroupEntry {
                binding: 7,
                resource: wgpu::BindingResource::TextureView(&bg),
            },
            wgpu::BindGroupEntry {
                binding: 8,
                resource: wgpu::BindingResource::Sampler(&self.linear_sampler),
            },
            wgpu::BindGroupEntry {
                binding: 9,
                resource: wgpu::BindingResource::TextureView(&sm),
            },
            wgpu::BindGroupEntry {
                binding: 10,
                resource: wgpu::BindingResource::Sampler(&self.shadow_sampler),
            },
            wgpu::BindGroupEntry {
                binding: 11,
                resource: self.emission.as_entire_binding(),
            },
        ];
        self.bind = Some(ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("raster"),
            layout: &self.layout,
            entries: &entries,
        }));
    }

    /// The settings in use.
    pub fn settings(&self) -> &RasterSettings {
        &self.settings
    }

    /// Wall time of the last frame (submit to completion, CPU clock).
    pub fn last_frame_time(&self) -> Duration {
        self.last_frame
    }

    /// Replaces the camera (no rebuild).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Sets the exposure in stops (display pass).
    pub fn set_exposure(&mut self, ev: f32) {
        self.settings.exposure = if ev.is_finite() { ev } else { 0.0 };
    }

    /// Changes the image size (new targets; no rebuild of the scene).
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) -> Result<(), GpuError> {
        if width == 0 || height == 0 {
            return Err(GpuError::InvalidInput(format!(
                "image size {width}×{height}"
            )));
        }
        self.settings.width = width;
        self.settings.height = height;
        self.targets = make_targets(ctx, width, height, self.settings.msaa);
        Ok(())
    }

    /// Replaces the environment: new background, SH and prefiltered tables (no rebuild of the
    /// geometry or the pipelines).
    pub fn set_environment(&mut self, ctx: &GpuContext, env: &Environment) {
        self.lighting = LightingTextures::new(ctx, env, &self.materials_cpu);
        self.rebind(ctx);
    }

    /// Replaces material `index`; recompiles the pipelines only when the scene's
    /// specialisation changes, and integrates any lighting table the new material needs.
    pub fn set_material(
        &mut self,
        ctx: &GpuContext,
        index: usize,
        desc: &MaterialDesc,
    ) -> Result<(), GpuError> {
        if index >= self.materials_cpu.len() {
            return Err(GpuError::InvalidInput(format!(
                "material {index} out of range ({} materials)",
                self.materials_cpu.len()
            )));
        }
        let g = GpuMaterial::from_bsdf(&desc.build());
        self.materials_cpu[index] = g;
        ctx.queue.write_buffer(
            &self.materials,
            (index * std::mem::size_of::<GpuMaterial>()) as u64,
            bytemuck::bytes_of(&g),
        );
        self.lighting.ensure(ctx, &self.materials_cpu);
        let spec = KernelSpec::for_materials(&self.materials_cpu);
        if !self.pipelines.spec.serves(&spec) {
            self.pipelines = build_pipelines(ctx, &self.layout, spec, self.settings.msaa)?;
        }
        Ok(())
    }

    fn frame_uniform(&self) -> RasterFrame {
        let (w, h) = (self.targets.width, self.targets.height);
        let cam = &self.camera;
        let aspect = w as f32 / h as f32;
        let (near, far) = near_far(self.bounds, cam);
        let view = look_to_mat4(cam.position, cam.forward, cam.up);
        let proj = directx::perspective(cam.yfov, aspect, near, far);
        let vp = proj * view;
        let s = &self.settings;
        let mut flags = FLAG_EMISSION * u32::from(s.emission);
        if s.ibl {
            flags |= FLAG_IBL;
        }
        if s.ibl_transmission {
            flags |= FLAG_IBL_TRANSMISSION;
        }
        if s.shadow_size > 0 {
            flags |= FLAG_SHADOWS;
        }
        if s.background {
            flags |= FLAG_BACKGROUND;
        }
        // Background level: one environment texel per pixel (2π/w_env rad against the
        // pixel's 2 tan(fov/2)/h).
        let pixel = 2.0 * (0.5 * cam.yfov).tan() / h as f32;
        let texel = 2.0 * std::f32::consts::PI / self.lighting.background_width as f32;
        let sh = self.lighting.sh.map(|c| [c.x, c.y, c.z, 0.0]);
        RasterFrame {
            view_proj: vp.to_cols_array_2d(),
            inv_view_proj: vp.inverse().to_cols_array_2d(),
            cam_pos: cam.position.to_array(),
            light_count: self.light_count,
            area_count: self.area_count,
            area_subdiv: s.area_subdiv.max(1),
            prefilter_levels: self.lighting.prefilter_levels as f32,
            flags,
            background_lod: (pixel / texel).log2().max(0.0),
            pad: [0.0; 3],
            sh,
        }
    }

    fn encode_scene(&self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder) {
        ctx.queue
            .write_buffer(&self.frame, 0, bytemuck::bytes_of(&self.frame_uniform()));
        if self.settings.shadow_size > 0 {
            for (layer, (_, group)) in self.shadow_layers.iter().enumerate() {
                let view = self.shadow_maps.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer as u32,
                    array_layer_count: Some(1),
                    ..Default::default()
                });
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("raster shadow"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.shadow_pipeline);
                pass.set_bind_group(0, group, &[]);
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.index_count, 0, 0..1);
            }
        }
        let resolved = self.targets.resolved.create_view(&Default::default());
        let msaa = self
            .targets
            .color_msaa
            .as_ref()
            .map(|t| t.create_view(&Default::default()));
        let depth = self.targets.depth.create_view(&Default::default());
        let (view, resolve) = match &msaa {
            Some(m) => (m, Some(&resolved)),
            None => (&resolved, None),
        };
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("raster main"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some(bind) = &self.bind {
            pass.set_bind_group(0, bind, &[]);
        }
        pass.set_pipeline(&self.pipelines.background);
        pass.draw(0..3, 0..1);
        if self.index_count > 0 {
            pass.set_pipeline(&self.pipelines.main);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.index_count, 0, 0..1);
        }
    }

    fn display_pipeline(
        &mut self,
        ctx: &GpuContext,
        format: wgpu::TextureFormat,
    ) -> wgpu::RenderPipeline {
        if let Some((_, p)) = self.display.iter().find(|(f, _)| *f == format) {
            return p.clone();
        }
        let m = module(ctx, "raster display", RASTER_DISPLAY.text);
        let pl = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("raster display"),
                bind_group_layouts: &[Some(&self.display_layout)],
                immediate_size: 0,
            });
        let p = ctx
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("raster display"),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: &m,
                    entry_point: Some("display_vs"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &m,
                    entry_point: Some("display_fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
        self.display.push((format, p.clone()));
        p
    }

    /// Renders a frame into `target` (a view of a texture the caller owns, of `format` and of
    /// the rasterizer's size; resize first when it changes): exposure, the filmic curve and
    /// sRGB encoding (by the hardware for `*Srgb` formats). Blocks until the GPU is done and
    /// records the frame time.
    pub fn render_to(
        &mut self,
        ctx: &GpuContext,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
    ) -> Result<Duration, GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = self.display_pipeline(ctx, format);
        let s = &self.settings;
        let uniform = [
            s.exposure.exp2().to_bits(),
            s.tonemap.tag(),
            u32::from(!format.is_srgb()),
            0,
        ];
        ctx.queue
            .write_buffer(&self.display_uniform, 0, bytemuck::cast_slice(&uniform));
        let hdr = self.targets.resolved.create_view(&Default::default());
        let group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("raster display"),
            layout: &self.display_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&hdr),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.display_uniform.as_entire_binding(),
                },
            ],
        });
        let start = Instant::now();
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raster frame"),
            });
        self.encode_scene(ctx, &mut enc);
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("raster display"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.draw(0..3, 0..1);
        }
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        self.last_frame = start.elapsed();
        scope(guard, "rendering a raster frame")?;
        Ok(self.last_frame)
    }

    /// Renders one frame without reading it back (the frame time is recorded).
    pub fn render_frame(&mut self, ctx: &GpuContext) -> Result<Duration, GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let start = Instant::now();
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raster frame"),
            });
        self.encode_scene(ctx, &mut enc);
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        self.last_frame = start.elapsed();
        scope(guard, "rendering a raster frame")?;
        Ok(self.last_frame)
    }

    /// Renders one frame and reads back the linear radiance (no exposure, no tonemap).
    pub fn render_hdr(&mut self, ctx: &GpuContext) -> Result<HdrImage, GpuError> {
        self.render_frame(ctx)?;
        let (w, h) = (self.targets.width, self.targets.height);
        let row = (8 * w).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("raster readback"),
            size: u64::from(row) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raster readback"),
            });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.targets.resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([enc.finish()]);
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        wait(ctx)?;
        rx.recv()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let data = buffer
            .get_mapped_range(..)
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h as usize {
            let r = &data[y * row as usize..y * row as usize + 8 * w as usize];
            for px in r.chunks_exact(8) {
                let c = |k: usize| half::f16::from_le_bytes([px[2 * k], px[2 * k + 1]]).to_f32();
                pixels.push([c(0), c(1), c(2)]);
            }
        }
        drop(data);
        buffer.unmap();
        Ok(HdrImage {
            width: w,
            height: h,
            pixels,
        })
    }
}

/// Near and far planes for a camera and the scene's bounding sphere (far just past the
/// sphere; near the camera's znear, at most 10⁵ times closer than far for depth precision).
fn near_far((c, r): (Vec3, f32), cam: &Camera) -> (f32, f32) {
    let far = ((c - cam.position).length() + r) * 1.01;
    let near = cam.znear.max(far * 1e-5);
    (near, far.max(near * 2.0))
}

impl RasterFrame {
    fn zeroed_frame() -> Self {
        bytemuck::Zeroable::zeroed()
    }
}
