//! The live raster viewport: `specula_gpu::raster::Rasterizer` on a wgpu device of its own
//! ([`crate::worker_device`]), driven from a worker thread so that neither a frame (hundreds of
//! ms on lavapipe at full size) nor a pipeline compile (on the first frame and when the
//! material's specialisation changes) ever blocks the UI thread or its queue.
//!
//! The worker keeps one rasterizer per preview scene and applies each job as the cheapest
//! update: `set_material` on the [`EDITED`](crate::viewport::EDITED) materials, `set_camera`,
//! `set_exposure`, `resize`; only a change of object, environment, tonemap or background
//! rebuilds it. It renders through the rasterizer's display pass (exposure, tonemap, sRGB)
//! into a texture it owns, reads it back (one copy into a staging buffer kept per size) and
//! sends the bytes; the UI uploads only the newest image of a frame (`WorkerViewport::poll`
//! drops older ones). Edits made during a frame coalesce into the next one. When the job asks
//! for the linear image (the raster-vs-path-traced error) it also reads the HDR target back.

use crate::viewport::{
    Msg, ToneChoice, ViewImage, ViewJob, WorkerLink, WorkerViewport, build_scene, edited_materials,
    next_job,
};
use specula_gpu::GpuContext;
use specula_gpu::raster::{RasterSettings, Rasterizer};
use std::sync::Arc;
use std::time::Instant;

/// Format of the texture the raster viewport hands to egui: egui 0.37 samples user textures
/// as sRGB-encoded values (its shader multiplies and blends in gamma space), so the texture
/// holds the encoded bytes in a plain `Unorm` format and the display pass encodes in the
/// shader (an `*Srgb` view would hand egui linear values: a too-dark image).
pub const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The raster viewport (see the module docs).
pub struct RasterViewport;

impl RasterViewport {
    /// Spawns the worker, rendering on a device of its own on `adapter` (eframe's). `repaint`
    /// is called when a frame is ready.
    #[expect(
        clippy::new_ret_no_self,
        reason = "a constructor of the worker viewport"
    )]
    pub fn new(adapter: wgpu::Adapter, repaint: impl Fn() + Send + 'static) -> WorkerViewport {
        WorkerViewport::spawn("Raster", "specula rasterizer", adapter, repaint, worker)
    }
}

/// What forces a new rasterizer (everything else is an update).
#[derive(Clone, PartialEq)]
struct SceneKey {
    object: crate::viewport::PreviewObject,
    env: crate::viewport::EnvChoice,
    tonemap: ToneChoice,
    background: bool,
}

impl SceneKey {
    fn of(job: &ViewJob) -> Self {
        Self {
            object: job.object.clone(),
            env: job.env.clone(),
            tonemap: job.tonemap,
            background: job.background,
        }
    }
}

struct State {
    key: SceneKey,
    raster: Rasterizer,
    edited: Vec<usize>,
    material: specula_brdf::MaterialDesc,
    texture: wgpu::Texture,
    /// Where the display image is copied for the readback (`padded_row` bytes per row).
    staging: wgpu::Buffer,
    padded_row: u32,
}

fn target(ctx: &GpuContext, w: u32, h: u32) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("specula raster viewport"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: VIEW_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// The staging buffer of a `w × h` readback and its row pitch (rows padded to
/// `COPY_BYTES_PER_ROW_ALIGNMENT`).
fn staging(ctx: &GpuContext, w: u32, h: u32) -> (wgpu::Buffer, u32) {
    let padded =
        (4 * w).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("specula raster viewport readback"),
        size: u64::from(padded) * u64::from(h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    (buffer, padded)
}

/// Copies `texture` into `buffer` and returns its RGBA8 bytes, rows unpadded.
fn read_rgba(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    padded_row: u32,
) -> Result<Vec<u8>, String> {
    let (w, h) = (texture.width(), texture.height());
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("specula raster viewport readback"),
        });
    enc.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(h),
            },
        },
        texture.size(),
    );
    ctx.queue.submit([enc.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| format!("viewport readback: {e}"))?;
    rx.recv()
        .map_err(|_| "viewport readback: the map callback never ran".to_string())?
        .map_err(|e| format!("viewport readback: {e}"))?;
    let mut out = Vec::with_capacity((4 * w * h) as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| format!("viewport readback: {e}"))?;
        for row in data.chunks_exact(padded_row as usize) {
            out.extend_from_slice(&row[..(4 * w) as usize]);
        }
    }
    buffer.unmap();
    Ok(out)
}

/// Applies `job` to the state (building it when the scene changed) and renders one frame.
fn frame(
    ctx: &GpuContext,
    state: &mut Option<State>,
    job: &ViewJob,
    received: u64,
) -> Result<ViewImage, String> {
    let start = Instant::now();
    let (w, h) = (job.width.max(8), job.height.max(8));
    let key = SceneKey::of(job);
    if state.as_ref().is_none_or(|s| s.key != key) {
        // Drop the old rasterizer first: its textures and buffers go before the new ones.
        *state = None;
        let scene = build_scene(job)?;
        let settings = RasterSettings {
            width: w,
            height: h,
            exposure: job.exposure,
            tonemap: job.tonemap.into(),
            background: job.background,
            ..RasterSettings::default()
        };
        let raster = Rasterizer::new(ctx, &scene, settings).map_err(|e| e.to_string())?;
        let (staging, padded_row) = staging(ctx, w, h);
        *state = Some(State {
            key,
            raster,
            edited: edited_materials(&scene),
            material: job.material.clone(),
            texture: target(ctx, w, h),
            staging,
            padded_row,
        });
    }
    let s = state.as_mut().expect("built above");
    if s.texture.width() != w || s.texture.height() != h {
        s.raster.resize(ctx, w, h).map_err(|e| e.to_string())?;
        s.texture = target(ctx, w, h);
        (s.staging, s.padded_row) = staging(ctx, w, h);
    }
    if s.material != job.material {
        for &i in &s.edited {
            s.raster
                .set_material(ctx, i, &job.material)
                .map_err(|e| e.to_string())?;
        }
        s.material = job.material.clone();
    }
    s.raster.set_camera(job.camera.camera());
    s.raster.set_exposure(job.exposure);
    let view = s.texture.create_view(&Default::default());
    let frame_time = s
        .raster
        .render_to(ctx, &view, VIEW_FORMAT)
        .map_err(|e| e.to_string())?;
    let pixels = read_rgba(ctx, &s.texture, &s.staging, s.padded_row)?;
    let linear = if job.linear {
        let hdr = s.raster.render_hdr(ctx).map_err(|e| e.to_string())?;
        Some(Arc::new(hdr.pixels))
    } else {
        None
    };
    if std::env::var_os("SPECULA_EDITOR_DEBUG").is_some() {
        eprintln!(
            "debug: raster {w}x{h} frame {frame_time:?}, job {:?}",
            start.elapsed()
        );
    }
    Ok(ViewImage {
        width: w,
        height: h,
        pixels,
        linear,
        spp: 1,
        elapsed: frame_time,
        msamples_per_s: f64::from(w) * f64::from(h) / frame_time.as_secs_f64().max(1e-9) / 1e6,
        slices: 1,
        job: received,
    })
}

fn worker(mut link: WorkerLink) {
    let mut state: Option<State> = None;
    let mut received = 0u64;
    let mut retry: Option<ViewJob> = None;
    // `next_job` skips to the newest queued job: edits made during a frame coalesce.
    while let Some(job) = retry.take().or_else(|| next_job(&link.rx, &mut received)) {
        let result = link
            .device
            .get()
            .and_then(|d| frame(&d.ctx, &mut state, &job, received));
        if link.recover() {
            // Lost: new device, new rasterizer, same job.
            state = None;
            retry = Some(job);
            continue;
        }
        let msg = match result {
            Ok(img) => Msg::Image(img),
            Err(e) => {
                state = None;
                Msg::Error(e)
            }
        };
        if !link.send(msg) {
            return;
        }
    }
}
