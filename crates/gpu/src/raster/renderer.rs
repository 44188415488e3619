//! The [`Rasterizer`]: the scene on the device, the passes of a frame, and the API the editor
//! drives (render into a caller-owned texture, `set_material`, camera / environment /
//! exposure updates without rebuilding the scene, frame time readable).
//!
//! ## Passes of a frame
//! 1. Shadow maps ([`super::shadows`], when the scene has punctual lights and shadows are on):
//!    drawn once, on the first frame after [`Rasterizer::new`] (geometry and lights never change
//!    afterwards, so an orbiting camera never redraws them).
//! 2. Depth pre-pass ([`RasterSettings::depth_prepass`]): the scene's depth only, no fragment
//!    shader, so that the main pass shades each sample once (its depth test `LessEqual`
//!    without writes passes only the nearest fragment).
//! 3. Main pass, 4× MSAA (or 1×, [`RasterSettings::msaa`]) into `Rgba16Float` (linear
//!    radiance) resolved to a single-sample texture at the internal size
//!    ([`RasterSettings::render_scale`]): the scene, one draw per run of one material
//!    ([`super::gpu_raster::draw_runs`], nearest first when [`RasterSettings::front_to_back`]),
//!    shaded by `raster_fs`, then the background (the environment, bilinear, at the level
//!    matching the pixel footprint) at the far plane, only where no geometry is
//!    ([`super::pipelines::Pipelines::background`]). With FXAA its output is filtered into the
//!    resolved texture.
//! 4. Display (only [`Rasterizer::render_to`]): exposure, the filmic curve and sRGB into the
//!    caller's texture, scaled up bilinearly when the internal size is smaller.
//!    [`Rasterizer::render_hdr`] instead reads the linear image back ([`super::readback`],
//!    with the NaN guard's count; scaled up by the same pass in its linear mode), and the CLI
//!    applies the same transform on the CPU (`specula_lighting::tonemap`).
//!
//! Views and the display and FXAA bind groups are made once per target set, not per frame;
//! per-pass GPU times are readable with [`Rasterizer::set_pass_timing`].
//!
//! ## Interactive quality
//! [`Rasterizer::set_interactive`] (the editor's switch while the camera or a material is
//! changing) and [`Rasterizer::set_quality`] change the sample count, FXAA and render scale
//! without rebuilding the scene; the pipelines of each sample count are compiled once and kept.
//!
//! ## Specialisation
//! Pipelines are compiled with the scene's `DISTRIBUTION`, `MASKING` and `FRESNEL_MODE`
//! (the path tracer's [`KernelSpec`]); `set_material` recompiles only when that changes.

use super::area_lights::{self, AreaPolygon};
use super::bindings::{
    MainResources, bind_group, display_layout, fxaa_layout, main_bind_group, main_layout,
};
use super::gpu_raster::{
    self, DrawRun, FLAG_BACKGROUND, FLAG_EMISSION, FLAG_IBL, FLAG_IBL_TRANSMISSION, FLAG_SHADOWS,
    RasterFrame, RasterLight,
};
use super::pipelines::{Pipelines, build_pipelines, display_pipeline, fxaa_pipeline};
use super::readback::read_hdr;
use super::shadows::ShadowMaps;
use super::surface::RasterSurface;
use super::textures::LightingTextures;
use super::timing::PassTimer;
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
    /// Depth pre-pass: the geometry's depth first (no fragment shader), then the shading
    /// pass with depth test `LessEqual` and no writes, so each sample is shaded once however
    /// much the geometry overlaps. The image is the same as without it (only exact depth ties
    /// between two surfaces may resolve differently).
    pub depth_prepass: bool,
    /// Draw the scene's runs of one material nearest first (by bounding-sphere centre), so
    /// early depth rejection skips more of what lies behind (without the pre-pass) or the
    /// pre-pass writes less depth.
    pub front_to_back: bool,
    /// Internal resolution as a fraction of `width` × `height`, in (0, 1]: the scene is shaded
    /// at ⌈s·width⌉ × ⌈s·height⌉ and the display pass scales it up (bilinear) to the output
    /// size ([`Rasterizer::render_to`], [`Rasterizer::render_hdr`]).
    pub render_scale: f32,
}

impl RasterSettings {
    /// The settings of an interactive frame (camera or material changing in the editor):
    /// these settings with 1× MSAA, no FXAA and the internal resolution at
    /// [`Self::INTERACTIVE_SCALE`]. Its speed and its error against the 4× still frame are in
    /// docs/PERFORMANCE.md ("Issue 9, fourth pass").
    pub fn interactive(self) -> Self {
        Self {
            msaa: 1,
            fxaa: false,
            render_scale: Self::INTERACTIVE_SCALE,
            ..self
        }
    }

    /// The internal resolution scale of [`Self::interactive`].
    pub const INTERACTIVE_SCALE: f32 = 0.5;

    /// The internal (shaded) size for these settings: ⌈s·width⌉ × ⌈s·height⌉, at least 1.
    pub fn internal_size(&self) -> (u32, u32) {
        let s = self.render_scale;
        let scaled = |n: u32| ((n as f32 * s).ceil() as u32).clamp(1, n.max(1));
        (scaled(self.width), scaled(self.height))
    }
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
            depth_prepass: true,
            front_to_back: true,
            render_scale: 1.0,
        }
    }
}

struct Targets {
    width: u32,
    height: u32,
    resolved: wgpu::Texture,
    /// With FXAA: the (resolved) main pass's output, which the FXAA pass reads.
    aliased: Option<wgpu::Texture>,
    /// At a render scale below 1: the linear image scaled up to the output size
    /// ([`Rasterizer::render_hdr`]).
    upscaled: Option<wgpu::Texture>,
    /// Views of the textures above (and of the MSAA colour and the depth texture, which the
    /// views keep alive), made once per target set.
    views: TargetViews,
    /// The display pass's bind group over `resolved` (made at the first `render_to`).
    display_group: Option<wgpu::BindGroup>,
    /// The FXAA pass's bind group over `aliased` (made at the first FXAA frame).
    fxaa_group: Option<wgpu::BindGroup>,
}

/// The views a frame renders through (not re-made per frame).
struct TargetViews {
    /// What the main pass draws into: the MSAA texture, or the single-sample one.
    color: wgpu::TextureView,
    /// Where the main pass resolves to (MSAA only).
    resolve: Option<wgpu::TextureView>,
    /// The single-sample result of the main pass (`aliased` with FXAA, else `resolved`).
    main_out: wgpu::TextureView,
    /// `resolved`: the FXAA output and the display input.
    resolved: wgpu::TextureView,
    depth: wgpu::TextureView,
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
    /// The draws of the main pass (runs of one material, index-buffer order).
    runs: Vec<DrawRun>,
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
    /// Pipelines of the same specialisation compiled for other sample counts (kept so that
    /// switching between the interactive and the still settings compiles each once).
    spare_pipelines: Vec<Pipelines>,
    /// The settings `new` was given: what [`Rasterizer::set_interactive`]`(false)` restores.
    still: RasterSettings,
    /// Per-pass GPU timestamps, when on ([`Rasterizer::set_pass_timing`]).
    timer: Option<PassTimer>,
    pass_times: Vec<(&'static str, Duration)>,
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

/// The targets of `s` at its internal size ([`RasterSettings::internal_size`]).
fn make_targets(ctx: &GpuContext, s: &RasterSettings) -> Targets {
    let (w, h) = s.internal_size();
    let (msaa, fxaa) = (s.msaa, s.fxaa);
    let sized = |label, format, samples, usage, (width, height): (u32, u32)| {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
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
    let tex = |label, format, samples, usage| sized(label, format, samples, usage, (w, h));
    let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
    let color_msaa = (msaa > 1).then(|| tex("raster colour (msaa)", HDR_FORMAT, msaa, attach));
    let resolved = tex(
        "raster colour",
        HDR_FORMAT,
        1,
        attach | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
    );
    let aliased = fxaa.then(|| {
        tex(
            "raster colour (before FXAA)",
            HDR_FORMAT,
            1,
            attach | wgpu::TextureUsages::TEXTURE_BINDING,
        )
    });
    let depth = tex("raster depth", DEPTH_FORMAT, msaa, attach);
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let main_out = view(aliased.as_ref().unwrap_or(&resolved));
    let views = TargetViews {
        color: color_msaa.as_ref().map_or_else(|| main_out.clone(), view),
        resolve: color_msaa.as_ref().map(|_| main_out.clone()),
        main_out,
        resolved: view(&resolved),
        depth: view(&depth),
    };
    Targets {
        width: w,
        height: h,
        resolved,
        aliased,
        upscaled: ((w, h) != (s.width, s.height)).then(|| {
            sized(
                "raster colour (scaled up)",
                HDR_FORMAT,
                1,
                attach | wgpu::TextureUsages::COPY_SRC,
                (s.width, s.height),
            )
        }),
        views,
        display_group: None,
        fxaa_group: None,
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

/// One full-screen triangle of `pipeline` with group 0 `group` into `target` (cleared first),
/// with `timestamps` around the pass when given.
fn fullscreen_pass(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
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
        timestamp_writes: timestamps,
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
        check_quality(settings.msaa, settings.render_scale)?;
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let (mats, _) = crate::pathtrace::gpu_scene::pack_materials(scene);
        let (verts, idx, sources) = gpu_raster::pack_geometry(scene);
        let runs = gpu_raster::draw_runs(&verts, &idx);
        let surface = RasterSurface::new(ctx, scene, &sources)?;
        let shadows = settings.shadow_size > 0;
        let (lights, mats_l) = gpu_raster::pack_lights(scene, shadows, settings.shadow_size);
        let area = area_lights::pack_area_lights(scene);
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
        let area1 = at_least_one::<AreaPolygon>(area.clone());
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
            runs,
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
                settings.depth_prepass,
            )?,
            spare_pipelines: Vec::new(),
            still: settings,
            timer: None,
            pass_times: Vec::new(),
            surface,
            layout,
            targets: make_targets(ctx, &settings),
            display: Vec::new(),
            display_layout: display_layout(ctx),
            display_uniform: uniform_buffer(ctx, "raster display", &[0u32; 8]),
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
        self.still.width = width;
        self.still.height = height;
        self.targets = make_targets(ctx, &self.settings);
        Ok(())
    }

    /// Switches the sample count (1 or 4), FXAA and the internal resolution scale without
    /// rebuilding the scene: new targets, and the pipelines of that sample count (compiled on
    /// the first switch to it, then kept; lavapipe compiles a pipeline at its first draw).
    pub fn set_quality(
        &mut self,
        ctx: &GpuContext,
        msaa: u32,
        fxaa: bool,
        render_scale: f32,
    ) -> Result<(), GpuError> {
        check_quality(msaa, render_scale)?;
        let s = &self.settings;
        if (s.msaa, s.fxaa, s.render_scale) == (msaa, fxaa, render_scale) {
            return Ok(());
        }
        if msaa != self.pipelines.msaa {
            let spare = self.spare_pipelines.iter().position(|p| p.msaa == msaa);
            let next = match spare {
                Some(i) => self.spare_pipelines.swap_remove(i),
                None => {
                    let su = &self.surface;
                    build_pipelines(
                        ctx,
                        &[&self.layout, &su.layouts[0], &su.layouts[1]],
                        self.pipelines.spec,
                        su.textures.usage,
                        msaa,
                        self.settings.depth_prepass,
                    )?
                }
            };
            let old = std::mem::replace(&mut self.pipelines, next);
            self.spare_pipelines.push(old);
        }
        self.settings.msaa = msaa;
        self.settings.fxaa = fxaa;
        self.settings.render_scale = render_scale;
        self.targets = make_targets(ctx, &self.settings);
        Ok(())
    }

    /// The editor's switch: `true` while the camera or a material is changing
    /// ([`RasterSettings::interactive`]: 1× MSAA, no FXAA, [`RasterSettings::INTERACTIVE_SCALE`]),
    /// `false` for the still frame (the MSAA, FXAA and scale `new` was given). Each setting's
    /// pipelines compile once, at its first frame.
    pub fn set_interactive(&mut self, ctx: &GpuContext, interactive: bool) -> Result<(), GpuError> {
        let q = if interactive {
            self.still.interactive()
        } else {
            self.still
        };
        self.set_quality(ctx, q.msaa, q.fxaa, q.render_scale)
    }

    /// Turns per-pass GPU timestamps on or off ([`Self::pass_times`]); returns whether they
    /// are on (the device needs `TIMESTAMP_QUERY`, which lavapipe offers). While on, each
    /// frame reads its timestamps back after the frame time was taken.
    pub fn set_pass_timing(&mut self, ctx: &GpuContext, on: bool) -> bool {
        self.timer = if on { PassTimer::new(ctx) } else { None };
        self.pass_times.clear();
        self.timer.is_some()
    }

    /// The GPU time of each pass of the last frame (empty unless [`Self::set_pass_timing`] is
    /// on): `"shadow maps"` (first frame only), `"depth pre-pass"`, `"main"` (the scene and
    /// the background), `"fxaa"`, `"display"` (only `render_to`).
    pub fn pass_times(&self) -> &[(&'static str, Duration)] {
        &self.pass_times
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
                self.settings.depth_prepass,
            )?;
            self.spare_pipelines.clear();
        }
        Ok(())
    }

    fn frame_uniform(&self) -> RasterFrame {
        // The internal height sets the background's level; the aspect is the output's (the
        // internal size rounds each side up separately).
        let h = self.targets.height;
        let cam = &self.camera;
        let aspect = self.settings.width as f32 / self.settings.height as f32;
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

    /// The draws of this frame in order (front to back when that is on).
    fn draw_order(&self) -> Vec<DrawRun> {
        let mut runs = self.runs.clone();
        if self.settings.front_to_back {
            gpu_raster::sort_front_to_back(&mut runs, self.camera.position);
        }
        runs
    }

    fn encode_scene(&mut self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder) {
        ctx.queue
            .write_buffer(&self.frame, 0, bytemuck::bytes_of(&self.frame_uniform()));
        if let Some(t) = &mut self.timer {
            t.begin_frame();
        }
        if self.settings.shadow_size > 0 && !self.shadows_drawn {
            let timer = self.timer.as_mut();
            self.shadows
                .encode(enc, &self.vertices, &self.indices, self.index_count, timer);
            self.shadows_drawn = true;
        }
        let views = &self.targets.views;
        let (view, resolve, depth) = (&views.color, views.resolve.as_ref(), &views.depth);
        let order = self.draw_order();
        let draw = |pass: &mut wgpu::RenderPass<'_>| {
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.set_vertex_buffer(1, self.surface.vertices.slice(..));
            pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            for r in &order {
                pass.draw_indexed(r.first..r.first + r.count, 0, 0..1);
            }
        };
        let groups = [&self.bind, &self.surface.groups[0], &self.surface.groups[1]];
        let prepass = self
            .pipelines
            .prepass
            .as_ref()
            .filter(|_| !order.is_empty());
        if let Some(pipeline) = prepass {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("raster depth pre-pass"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: self.timer.as_mut().and_then(|t| t.pass("depth pre-pass")),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            for (i, g) in groups.iter().enumerate() {
                pass.set_bind_group(i as u32, *g, &[]);
            }
            pass.set_pipeline(pipeline);
            draw(&mut pass);
        }
        let depth_load = if prepass.is_some() {
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(1.0)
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
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: depth_load,
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.as_mut().and_then(|t| t.pass("main")),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        for (i, g) in groups.iter().enumerate() {
            pass.set_bind_group(i as u32, *g, &[]);
        }
        if !order.is_empty() {
            pass.set_pipeline(&self.pipelines.main);
            draw(&mut pass);
        }
        pass.set_pipeline(&self.pipelines.background);
        pass.draw(0..3, 0..1);
        drop(pass);
        if self.targets.aliased.is_some() {
            let pipeline = self
                .fxaa
                .get_or_insert_with(|| fxaa_pipeline(ctx, &self.fxaa_layout));
            let t = &mut self.targets;
            let group = t.fxaa_group.get_or_insert_with(|| {
                bind_group(
                    ctx,
                    "raster fxaa",
                    &self.fxaa_layout,
                    &[wgpu::BindingResource::TextureView(&t.views.main_out)],
                )
            });
            let timer = self.timer.as_mut().and_then(|t| t.pass("fxaa"));
            fullscreen_pass(
                enc,
                "raster fxaa",
                &t.views.resolved,
                pipeline,
                group,
                timer,
            );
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
        let mut enc = enc;
        if let Some(t) = &self.timer {
            t.resolve(&mut enc);
        }
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        self.last_frame = start.elapsed();
        pop_scope(guard, "rendering a raster frame")?;
        if let Some(t) = &self.timer {
            self.pass_times = t.read(ctx)?;
        }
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
    /// sRGB encoding (by the hardware for `*Srgb` formats), scaled up from the internal size
    /// when [`RasterSettings::render_scale`] is below 1. Blocks until the GPU is done and
    /// records the frame time.
    pub fn render_to(
        &mut self,
        ctx: &GpuContext,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
    ) -> Result<Duration, GpuError> {
        self.render_display(ctx, target, format, false)
    }

    /// A frame and the display pass into `target`: the display transform, or with `linear`
    /// only the scaling to the output size (radiance and the NaN guard's alpha unchanged).
    fn render_display(
        &mut self,
        ctx: &GpuContext,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
        linear: bool,
    ) -> Result<Duration, GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = self.display_pipeline(ctx, format);
        let s = &self.settings;
        // `struct Display` of shaders/raster_display.wgsl.
        let uniform = [
            s.exposure.exp2().to_bits(),
            s.tonemap.tag(),
            u32::from(!format.is_srgb() && !linear),
            u32::from(linear),
            s.width,
            s.height,
            0,
            0,
        ];
        ctx.queue
            .write_buffer(&self.display_uniform, 0, bytemuck::cast_slice(&uniform));
        let start = Instant::now();
        let mut enc = Self::frame_encoder(ctx);
        self.encode_scene(ctx, &mut enc);
        let t = &mut self.targets;
        let group = t.display_group.get_or_insert_with(|| {
            bind_group(
                ctx,
                "raster display",
                &self.display_layout,
                &[
                    wgpu::BindingResource::TextureView(&t.views.resolved),
                    self.display_uniform.as_entire_binding(),
                ],
            )
        });
        let timer = self.timer.as_mut().and_then(|t| t.pass("display"));
        fullscreen_pass(&mut enc, "raster display", target, &pipeline, group, timer);
        self.finish_frame(ctx, enc, start, guard)
    }

    /// Renders one frame without reading it back (the frame time is recorded: GPU work from
    /// submit to completion, no readback; at a render scale below 1 the internal image only).
    pub fn render_frame(&mut self, ctx: &GpuContext) -> Result<Duration, GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let start = Instant::now();
        let mut enc = Self::frame_encoder(ctx);
        self.encode_scene(ctx, &mut enc);
        self.finish_frame(ctx, enc, start, guard)
    }

    /// Renders one frame and reads back the linear radiance (no exposure, no tonemap) with
    /// the NaN guard's count of non-finite pixels ([`HdrImage::non_finite`]), at the output
    /// size (at a render scale below 1, scaled up by the display pass's bilinear filter, as
    /// [`Self::render_to`] shows it).
    pub fn render_hdr(&mut self, ctx: &GpuContext) -> Result<HdrImage, GpuError> {
        let Some(up) = self.targets.upscaled.as_ref() else {
            self.render_frame(ctx)?;
            return read_hdr(
                ctx,
                &self.targets.resolved,
                self.targets.width,
                self.targets.height,
            );
        };
        let view = up.create_view(&Default::default());
        self.render_display(ctx, &view, HDR_FORMAT, true)?;
        let up = self
            .targets
            .upscaled
            .as_ref()
            .unwrap_or(&self.targets.resolved);
        read_hdr(ctx, up, up.width(), up.height())
    }
}

/// Checks a sample count (1 or 4: what lavapipe offers) and an internal resolution scale in
/// (0, 1].
fn check_quality(msaa: u32, render_scale: f32) -> Result<(), GpuError> {
    if !matches!(msaa, 1 | 4) {
        return Err(GpuError::InvalidInput(format!(
            "msaa {msaa} (allowed: 1, 4)"
        )));
    }
    if !(render_scale > 0.0 && render_scale <= 1.0) {
        return Err(GpuError::InvalidInput(format!(
            "render scale {render_scale} (allowed: (0, 1])"
        )));
    }
    Ok(())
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
