//! The [`Rasterizer`]: the scene on the device, the passes of a frame, and the API the editor
//! drives (render into a caller-owned texture, `set_material`, camera / environment /
//! exposure updates without rebuilding the scene, frame time readable).
//!
//! ## Passes of a frame
//! 1. Shadow maps ([`super::shadows`], when the scene has punctual lights and shadows are on):
//!    drawn once, on the first frame after [`Rasterizer::new`] (geometry and lights never change
//!    afterwards).
//! 2. Main pass, 4× MSAA into `Rgba16Float` (linear radiance) resolved to a single-sample
//!    texture: the scene, shaded by `raster_fs`, then the background (the environment,
//!    bilinear, at the level matching the pixel footprint) at the far plane, only where no
//!    geometry is ([`super::pipelines::Pipelines::background`]).
//! 3. Display (only [`Rasterizer::render_to`]): exposure, the filmic curve and sRGB into the
//!    caller's texture. [`Rasterizer::render_hdr`] instead reads the linear image back
//!    ([`super::readback`], with the NaN guard's count), and the CLI applies the same transform
//!    on the CPU (`specula_lighting::tonemap`).
//!
//! ## Specialisation
//! Pipelines are compiled with the scene's `DISTRIBUTION`, `MASKING` and `FRESNEL_MODE`
//! (the path tracer's [`KernelSpec`]); `set_material` recompiles only when that changes.

use super::bindings::{
    MainResources, bind_group, display_layout, fxaa_layout, main_bind_group, main_layout,
};
use super::gpu_raster::{
    self, AreaTriangle, FLAG_BACKGROUND, FLAG_EMISSION, FLAG_IBL, FLAG_IBL_TRANSMISSION,
    FLAG_SHADOWS, RasterFrame, RasterLight,
};
use super::pipelines::{Pipelines, build_pipelines, display_pipeline, fxaa_pipeline};
use super::readback::read_hdr;
use super::shadows::ShadowMaps;
use super::surface::RasterSurface;
use super::textures::LightingTextures;
use crate::pipeline::pop_scope;
// The paths these had before the module split (`raster::renderer::…`), kept for callers.
pub use super::readback::HdrImage;
pub use super::{DEPTH_FORMAT, HDR_FORMAT};
use crate::buffer::{storage_buffer, uniform_buffer, wait};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pathtrace::KernelSpec;
use glam::Vec3;
use glam::camera::rh::proj::directx;
use glam::camera::rh::view::look_to_mat4;
use specula_brdf::MaterialDesc;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::gpu_layout::{GpuMaterial, KIND_CONDUCTOR, KIND_DIELECTRIC};
use specula_brdf::multiscatter::EnergyCurve;
use specula_lighting::reflection_albedo::{
    conductor_reflection_albedo, dielectric_reflection_albedo,
};
use specula_lighting::tonemap::Tonemap;
use specula_scene::{Camera, Environment, Scene};
use std::time::{Duration, Instant};
use wgpu::util::DeviceExt;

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
    /// FXAA post-process anti-aliasing (`shaders/raster_fxaa.wgsl`) after the (resolved) main
    /// pass; with `msaa: 1` the cheap alternative to 4× MSAA (docs/PERFORMANCE.md).
    pub fxaa: bool,
    /// Shadow-map resolution (0: no shadows).
    pub shadow_size: u32,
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
            fxaa: false,
            shadow_size: 1024,
            ibl: true,
            ibl_transmission: true,
            background: true,
            emission: true,
            generic: false,
        }
    }
}

struct Targets {
    width: u32,
    height: u32,
    color_msaa: Option<wgpu::Texture>,
    resolved: wgpu::Texture,
    /// With FXAA: the (resolved) main pass's output, which the FXAA pass reads.
    aliased: Option<wgpu::Texture>,
    depth: wgpu::Texture,
}

/// The rasterizer over one uploaded scene.
pub struct Rasterizer {
    settings: RasterSettings,
    camera: Camera,
    /// Scene bounding sphere, for the near and far planes.
    bounds: (Vec3, f32),
    materials_cpu: Vec<GpuMaterial>,
    materials: wgpu::Buffer,
    /// Per material, the IBL reflection-albedo curve (binding 12).
    ibl_curves: wgpu::Buffer,
    /// The fitted LTC tables (binding 13, `specula_lighting::ltc::gpu_table`).
    ltc: wgpu::Buffer,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    lights: wgpu::Buffer,
    light_count: u32,
    area: wgpu::Buffer,
    area_count: u32,
    emission: wgpu::Buffer,
    shadows: ShadowMaps,
    /// The shadow maps hold this scene's depths (drawn by the first frame).
    shadows_drawn: bool,
    frame: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    bind: wgpu::BindGroup,
    lighting: LightingTextures,
    linear_sampler: wgpu::Sampler,
    shadow_sampler: wgpu::Sampler,
    pipelines: Pipelines,
    /// Textured surfaces: vertex buffer 1, groups 1 and 2.
    surface: RasterSurface,
    targets: Targets,
    display: Vec<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
    display_layout: wgpu::BindGroupLayout,
    display_uniform: wgpu::Buffer,
    /// The FXAA pass's layout and pipeline (built with the first FXAA frame).
    fxaa_layout: wgpu::BindGroupLayout,
    fxaa: Option<wgpu::RenderPipeline>,
    last_frame: Duration,
}

fn make_targets(ctx: &GpuContext, w: u32, h: u32, msaa: u32, fxaa: bool) -> Targets {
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
        aliased: fxaa.then(|| {
            tex(
                "raster colour (before FXAA)",
                HDR_FORMAT,
                1,
                attach | wgpu::TextureUsages::TEXTURE_BINDING,
            )
        }),
        depth: tex("raster depth", DEPTH_FORMAT, msaa, attach),
    }
}

fn at_least_one<T: bytemuck::Pod + bytemuck::Zeroable>(mut v: Vec<T>) -> Vec<T> {
    if v.is_empty() {
        v.push(T::zeroed());
    }
    v
}

/// The three IBL curve records of one material (`EnergyCurve` of
/// `shaders/brdf/multiscatter.wgsl`: 32 node values then E_avg; curve 3 m + c of binding 12):
/// a dielectric's reflection albedo in each, an exact-Fresnel conductor's per colour channel,
/// E ≡ 1 for the rest (unread).
type IblCurves = [[f32; 33]; 3];

fn ibl_curve(m: &GpuMaterial) -> IblCurves {
    let curves = if m.kind == KIND_DIELECTRIC {
        [dielectric_reflection_albedo(m); 3]
    } else if m.kind == KIND_CONDUCTOR && m.fresnel == FresnelMode::Exact as u32 {
        conductor_reflection_albedo(m)
    } else {
        [EnergyCurve::ONE; 3]
    };
    curves.map(|c| {
        let mut r = [0.0; 33];
        r[..32].copy_from_slice(&c.e);
        r[32] = c.e_avg;
        r
    })
}

/// Creates the buffer `what` of `bytes` bytes with `make` after checking it against the device
/// limit that applies (storage buffers: the binding size and the buffer size; vertex and index
/// buffers: the buffer size), under its own out-of-memory error scope, so that a scene too
/// large for the device is a typed error naming the buffer and the limit
/// ([`GpuError::TooLarge`]) or the allocation that failed ([`GpuError::Wgpu`]), never a panic
/// or a later device loss.
fn guarded_buffer(
    ctx: &GpuContext,
    what: &'static str,
    bytes: u64,
    storage: bool,
    make: impl FnOnce() -> wgpu::Buffer,
) -> Result<wgpu::Buffer, GpuError> {
    let limits = ctx.device.limits();
    let limit = if storage {
        limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
    } else {
        limits.max_buffer_size
    };
    if bytes > limit {
        return Err(GpuError::TooLarge {
            what,
            needed: bytes,
            limit,
        });
    }
    let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let buffer = make();
    pop_scope(guard, what)?;
    Ok(buffer)
}

/// One full-screen triangle of `pipeline` with group 0 `group` into `target` (cleared first).
fn fullscreen_pass(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
) {
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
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
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    pass.draw(0..3, 0..1);
}

/// Byte size of a slice as uploaded (at least one element, see [`at_least_one`]).
fn byte_len<T>(v: &[T]) -> u64 {
    (std::mem::size_of::<T>() * v.len().max(1)) as u64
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
        let (verts, idx, sources) = gpu_raster::pack_geometry(scene);
        let surface = RasterSurface::new(ctx, scene, &sources)?;
        let shadows = settings.shadow_size > 0;
        let (lights, mats_l) = gpu_raster::pack_lights(scene, shadows, settings.shadow_size);
        let area = gpu_raster::pack_area_lights(scene);
        let vertices = guarded_buffer(ctx, "raster vertices", byte_len(&verts), false, || {
            ctx.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("raster vertices"),
                    contents: bytemuck::cast_slice(&at_least_one(verts)),
                    usage: wgpu::BufferUsages::VERTEX,
                })
        })?;
        let index_count = idx.len() as u32;
        let indices = guarded_buffer(ctx, "raster indices", byte_len(&idx), false, || {
            ctx.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("raster indices"),
                    contents: bytemuck::cast_slice(&at_least_one(idx)),
                    usage: wgpu::BufferUsages::INDEX,
                })
        })?;
        let layout = main_layout(ctx);
        let spec = if settings.generic {
            KernelSpec::GENERIC
        } else {
            KernelSpec::for_materials(&mats)
        };
        let lighting = LightingTextures::new(ctx, &scene.environment, &mats);
        let curves: Vec<IblCurves> = at_least_one(mats.iter().map(ibl_curve).collect());
        let storage = |what: &'static str, bytes: u64, data: &[u8]| {
            guarded_buffer(ctx, what, bytes, true, || {
                storage_buffer(ctx, what, data, false)
            })
        };
        let mats1 = at_least_one(mats.clone());
        let materials = storage(
            "raster materials",
            byte_len(&mats1),
            bytemuck::cast_slice(&mats1),
        )?;
        let ibl_curves = storage(
            "raster IBL curves",
            byte_len(&curves),
            bytemuck::cast_slice(&curves),
        )?;
        let ltc_table = specula_lighting::ltc::gpu_table();
        let ltc = storage(
            "raster LTC tables",
            byte_len(&ltc_table),
            bytemuck::cast_slice(&ltc_table),
        )?;
        let lights1 = at_least_one::<RasterLight>(lights.clone());
        let lights_buf = storage(
            "raster lights",
            byte_len(&lights1),
            bytemuck::cast_slice(&lights1),
        )?;
        let area1 = at_least_one::<AreaTriangle>(area.clone());
        let area_buf = storage(
            "raster area lights",
            byte_len(&area1),
            bytemuck::cast_slice(&area1),
        )?;
        let emission_data = gpu_raster::pack_emission(scene);
        let emission = storage(
            "raster emission",
            byte_len(&emission_data),
            bytemuck::cast_slice(&emission_data),
        )?;
        let shadow_maps = ShadowMaps::new(ctx, &mats_l, settings.shadow_size);
        let frame = uniform_buffer(ctx, "raster frame", &RasterFrame::zeroed_frame());
        let linear_sampler = ctx.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("raster linear"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let shadow_sampler = ctx.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("raster shadow"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let bind = main_bind_group(
            ctx,
            &layout,
            MainResources {
                frame: &frame,
                materials: &materials,
                lights: &lights_buf,
                area: &area_buf,
                shadows: &shadow_maps,
                lighting: &lighting,
                linear_sampler: &linear_sampler,
                shadow_sampler: &shadow_sampler,
                emission: &emission,
                ibl_curves: &ibl_curves,
                ltc: &ltc,
            },
        );
        let r = Self {
            settings,
            camera: scene.camera,
            bounds: gpu_raster::bounding_sphere(scene),
            materials,
            materials_cpu: mats,
            ibl_curves,
            ltc,
            vertices,
            indices,
            index_count,
            light_count: lights.len() as u32,
            lights: lights_buf,
            area_count: area.len() as u32,
            area: area_buf,
            emission,
            shadows: shadow_maps,
            shadows_drawn: false,
            frame,
            bind,
            lighting,
            linear_sampler,
            shadow_sampler,
            pipelines: build_pipelines(
                ctx,
                &[&layout, &surface.layouts[0], &surface.layouts[1]],
                spec,
                surface.textures.usage,
                settings.msaa,
            )?,
            surface,
            layout,
            targets: make_targets(
                ctx,
                settings.width,
                settings.height,
                settings.msaa,
                settings.fxaa,
            ),
            display: Vec::new(),
            display_layout: display_layout(ctx),
            display_uniform: uniform_buffer(ctx, "raster display", &[0u32; 4]),
            fxaa_layout: fxaa_layout(ctx),
            fxaa: None,
            last_frame: Duration::ZERO,
        };
        pop_scope(guard, "uploading the raster scene")?;
        Ok(r)
    }

    fn rebind(&mut self, ctx: &GpuContext) {
        self.bind = main_bind_group(
            ctx,
            &self.layout,
            MainResources {
                frame: &self.frame,
                materials: &self.materials,
                lights: &self.lights,
                area: &self.area,
                shadows: &self.shadows,
                lighting: &self.lighting,
                linear_sampler: &self.linear_sampler,
                shadow_sampler: &self.shadow_sampler,
                emission: &self.emission,
                ibl_curves: &self.ibl_curves,
                ltc: &self.ltc,
            },
        );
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
        self.targets = make_targets(ctx, width, height, self.settings.msaa, self.settings.fxaa);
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
        ctx.queue.write_buffer(
            &self.ibl_curves,
            (index * std::mem::size_of::<IblCurves>()) as u64,
            bytemuck::cast_slice(&ibl_curve(&g)),
        );
        self.lighting.ensure(ctx, &self.materials_cpu);
        let spec = KernelSpec::for_materials(&self.materials_cpu);
        if !self.pipelines.spec.serves(&spec) {
            let s = &self.surface;
            self.pipelines = build_pipelines(
                ctx,
                &[&self.layout, &s.layouts[0], &s.layouts[1]],
                spec,
                s.textures.usage,
                self.settings.msaa,
            )?;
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
            pad_area: 0,
            prefilter_levels: self.lighting.prefilter_levels as f32,
            flags,
            background_lod: (pixel / texel).log2().max(0.0),
            pad: [0.0; 3],
            sh,
        }
    }

    fn encode_scene(&mut self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder) {
        ctx.queue
            .write_buffer(&self.frame, 0, bytemuck::bytes_of(&self.frame_uniform()));
        if self.settings.shadow_size > 0 && !self.shadows_drawn {
            self.shadows
                .encode(enc, &self.vertices, &self.indices, self.index_count);
            self.shadows_drawn = true;
        }
        let resolved = self
            .targets
            .aliased
            .as_ref()
            .unwrap_or(&self.targets.resolved)
            .create_view(&Default::default());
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
        pass.set_bind_group(0, &self.bind, &[]);
        pass.set_bind_group(1, &self.surface.groups[0], &[]);
        pass.set_bind_group(2, &self.surface.groups[1], &[]);
        if self.index_count > 0 {
            pass.set_pipeline(&self.pipelines.main);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.set_vertex_buffer(1, self.surface.vertices.slice(..));
            pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.index_count, 0, 0..1);
        }
        pass.set_pipeline(&self.pipelines.background);
        pass.draw(0..3, 0..1);
        drop(pass);
        if let Some(aliased) = &self.targets.aliased {
            let pipeline = self
                .fxaa
                .get_or_insert_with(|| fxaa_pipeline(ctx, &self.fxaa_layout));
            let input = aliased.create_view(&Default::default());
            let group = bind_group(
                ctx,
                "raster fxaa",
                &self.fxaa_layout,
                &[wgpu::BindingResource::TextureView(&input)],
            );
            let output = self.targets.resolved.create_view(&Default::default());
            fullscreen_pass(enc, "raster fxaa", &output, pipeline, &group);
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
        let p = display_pipeline(ctx, &self.display_layout, format);
        self.display.push((format, p.clone()));
        p
    }

    /// Submits `enc` with the frame, waits for the GPU and records the frame time from `start`.
    fn finish_frame(
        &mut self,
        ctx: &GpuContext,
        enc: wgpu::CommandEncoder,
        start: Instant,
        guard: wgpu::ErrorScopeGuard,
    ) -> Result<Duration, GpuError> {
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        self.last_frame = start.elapsed();
        pop_scope(guard, "rendering a raster frame")?;
        Ok(self.last_frame)
    }

    fn frame_encoder(ctx: &GpuContext) -> wgpu::CommandEncoder {
        ctx.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raster frame"),
            })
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
        let group = bind_group(
            ctx,
            "raster display",
            &self.display_layout,
            &[
                wgpu::BindingResource::TextureView(&hdr),
                self.display_uniform.as_entire_binding(),
            ],
        );
        let start = Instant::now();
        let mut enc = Self::frame_encoder(ctx);
        self.encode_scene(ctx, &mut enc);
        fullscreen_pass(&mut enc, "raster display", target, &pipeline, &group);
        self.finish_frame(ctx, enc, start, guard)
    }

    /// Renders one frame without reading it back (the frame time is recorded: GPU work from
    /// submit to completion, no readback).
    pub fn render_frame(&mut self, ctx: &GpuContext) -> Result<Duration, GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let start = Instant::now();
        let mut enc = Self::frame_encoder(ctx);
        self.encode_scene(ctx, &mut enc);
        self.finish_frame(ctx, enc, start, guard)
    }

    /// Renders one frame and reads back the linear radiance (no exposure, no tonemap) with
    /// the NaN guard's count of non-finite pixels ([`HdrImage::non_finite`]).
    pub fn render_hdr(&mut self, ctx: &GpuContext) -> Result<HdrImage, GpuError> {
        self.render_frame(ctx)?;
        read_hdr(
            ctx,
            &self.targets.resolved,
            self.targets.width,
            self.targets.height,
        )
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
