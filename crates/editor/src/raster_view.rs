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
//!
//! While the view changes ([`ViewJob::interactive`]: a drag, a run of edits) the worker draws
//! with a second rasterizer at 1× MSAA and [`INTERACTIVE_SCALE`] of the resolution; when the
//! view holds still the next job is not interactive and the 4× rasterizer draws the full
//! frame. The second rasterizer is made, and its first frame drawn (lavapipe compiles
//! pipelines there), on a helper thread with a device of its own, started after the first
//! still frame: the worker never waits for that compile (until it is ready, interactive
//! frames are still frames). The
//! interactive frame's cost and error against the still one: docs/PERFORMANCE.md, the editor
//! section.

use crate::viewport::{
    Msg, Pipeline, ToneChoice, ViewImage, ViewJob, WorkerLink, WorkerViewport, build_scene,
    edited_materials, next_job,
};
use crate::worker_device::WorkerDevice;
use specula_gpu::GpuContext;
use specula_gpu::raster::{RasterSettings, Rasterizer};
use std::sync::Arc;
use std::thread::JoinHandle;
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
        let own = adapter.clone();
        WorkerViewport::spawn(
            "Raster",
            "specula rasterizer",
            adapter,
            repaint,
            move |link| worker(link, own),
        )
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

/// Resolution of the interactive frame relative to the job's (per axis).
pub const INTERACTIVE_SCALE: f32 = 0.5;

/// MSAA of the interactive frame (the still frame: `RasterSettings::default`'s 4×).
pub const INTERACTIVE_MSAA: u32 = 1;

/// One rasterizer with its target and readback buffer.
struct View {
    raster: Rasterizer,
    material: specula_brdf::MaterialDesc,
    texture: wgpu::Texture,
    /// Where the display image is copied for the readback (`padded_row` bytes per row).
    staging: wgpu::Buffer,
    padded_row: u32,
}

/// The interactive rasterizer, on its own device.
enum Moving {
    /// Not started (no still frame yet).
    None,
    /// Made on a helper thread.
    Building(JoinHandle<Result<(WorkerDevice, View), String>>),
    Ready(Box<(WorkerDevice, View)>),
    /// Making it, or a frame on it, failed: the still one draws every frame.
    Failed,
}

struct State {
    key: SceneKey,
    edited: Vec<usize>,
    /// The still frame (4× MSAA, the job's size).
    still: View,
    moving: Moving,
    /// The newest frame drawn by the still rasterizer and its job: when the job that ends an
    /// interactive run shows the same view ([`ViewJob::same_view`]: the interactive
    /// rasterizer was not ready, so that frame was already a still one) it is sent again
    /// instead of drawn again.
    last_still: Option<(ViewJob, Drawn)>,
}

/// The size of `job`'s frame, interactive or still.
fn frame_size(job: &ViewJob, interactive: bool) -> (u32, u32) {
    let (w, h) = (job.width.max(8), job.height.max(8));
    if interactive {
        let s = |v: u32| ((v as f32 * INTERACTIVE_SCALE) as u32).max(8);
        (s(w), s(h))
    } else {
        (w, h)
    }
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

/// Builds a rasterizer for `job`'s scene at `msaa` and `size`.
fn make_view(
    ctx: &GpuContext,
    scene: &specula_scene::Scene,
    job: &ViewJob,
    msaa: u32,
    (w, h): (u32, u32),
) -> Result<View, String> {
    let settings = RasterSettings {
        width: w,
        height: h,
        exposure: job.exposure,
        tonemap: job.tonemap.into(),
        background: job.background,
        msaa,
        ..RasterSettings::default()
    };
    let raster = Rasterizer::new(ctx, scene, settings).map_err(|e| e.to_string())?;
    let (staging, padded_row) = staging(ctx, w, h);
    Ok(View {
        raster,
        material: job.material.clone(),
        texture: target(ctx, w, h),
        staging,
        padded_row,
    })
}

/// Starts making the interactive rasterizer of `job` on a helper thread: a device of its own
/// on `adapter`, the rasterizer, one frame drawn (the pipelines compile there).
fn spawn_moving(
    adapter: &wgpu::Adapter,
    job: &ViewJob,
) -> Option<JoinHandle<Result<(WorkerDevice, View), String>>> {
    let (adapter, job) = (adapter.clone(), job.clone());
    std::thread::Builder::new()
        .name("specula raster interactive".into())
        .spawn(move || {
            let dev = WorkerDevice::new(&adapter)?;
            let scene = build_scene(&job)?;
            let mut v = make_view(
                &dev.ctx,
                &scene,
                &job,
                INTERACTIVE_MSAA,
                frame_size(&job, true),
            )?;
            draw(&dev.ctx, &mut v, &[], &job, true)?;
            Ok((dev, v))
        })
        .ok()
}

/// What [`draw`] returns: frame time, RGBA8 bytes, linear radiance when asked.
type Drawn = (std::time::Duration, Vec<u8>, Option<Vec<[f32; 3]>>);

/// Brings `v` to `job` (size, the edited materials `edited`, camera, exposure), draws and reads
/// the display image back: (frame time, RGBA8 bytes, linear radiance when asked).
fn draw(
    ctx: &GpuContext,
    v: &mut View,
    edited: &[usize],
    job: &ViewJob,
    interactive: bool,
) -> Result<Drawn, String> {
    let (w, h) = frame_size(job, interactive);
    if v.texture.width() != w || v.texture.height() != h {
        v.raster.resize(ctx, w, h).map_err(|e| e.to_string())?;
        v.texture = target(ctx, w, h);
        (v.staging, v.padded_row) = staging(ctx, w, h);
    }
    if v.material != job.material {
        for &i in edited {
            v.raster
                .set_material(ctx, i, &job.material)
                .map_err(|e| e.to_string())?;
        }
        v.material = job.material.clone();
    }
    v.raster.set_camera(job.camera.camera());
    v.raster.set_exposure(job.exposure);
    let view = v.texture.create_view(&Default::default());
    let frame_time = v
        .raster
        .render_to(ctx, &view, VIEW_FORMAT)
        .map_err(|e| e.to_string())?;
    let pixels = read_rgba(ctx, &v.texture, &v.staging, v.padded_row)?;
    let linear = if job.linear {
        Some(v.raster.render_hdr(ctx).map_err(|e| e.to_string())?.pixels)
    } else {
        None
    };
    Ok((frame_time, pixels, linear))
}

/// Draws `job` with the still rasterizer and keeps the frame as [`State::last_still`].
fn still_frame(ctx: &GpuContext, s: &mut State, job: &ViewJob) -> Result<Drawn, String> {
    s.last_still = None;
    let drawn = draw(ctx, &mut s.still, &s.edited, job, false)?;
    s.last_still = Some((job.clone(), drawn.clone()));
    Ok(drawn)
}

/// Applies `job` to the state (building it when the scene changed) and renders one frame,
/// interactive or still (module doc). Abandoned helper threads go to `orphans`.
fn frame(
    ctx: &GpuContext,
    adapter: &wgpu::Adapter,
    state: &mut Option<State>,
    orphans: &mut Vec<JoinHandle<Result<(WorkerDevice, View), String>>>,
    job: &ViewJob,
    received: u64,
) -> Result<ViewImage, String> {
    let start = Instant::now();
    let key = SceneKey::of(job);
    if state.as_ref().is_none_or(|s| s.key != key) {
        // Drop the old rasterizers first: their textures and buffers go before the new ones.
        if let Some(State {
            moving: Moving::Building(h),
            ..
        }) = state.take()
        {
            orphans.push(h);
        }
        let scene = build_scene(job)?;
        let still = make_view(
            ctx,
            &scene,
            job,
            RasterSettings::default().msaa,
            frame_size(job, false),
        )?;
        *state = Some(State {
            key,
            edited: edited_materials(&scene),
            still,
            moving: Moving::None,
            last_still: None,
        });
    }
    let s = state.as_mut().expect("built above");
    if let Moving::Building(h) = &s.moving
        && h.is_finished()
        && let Moving::Building(h) = std::mem::replace(&mut s.moving, Moving::Failed)
    {
        match h.join() {
            Ok(Ok(ready)) => s.moving = Moving::Ready(Box::new(ready)),
            Ok(Err(e)) => debug(&format!("interactive rasterizer: {e}")),
            Err(_) => debug("interactive rasterizer: the thread panicked"),
        }
    }
    // The error plot compares the still frame with the path tracer's, pixel for pixel.
    let interactive = job.interactive && !job.linear && matches!(s.moving, Moving::Ready(_));
    let reused = if job.interactive {
        None
    } else {
        s.last_still
            .as_ref()
            .filter(|(j, _)| j.same_view(job))
            .map(|(_, d)| d.clone())
    };
    let (frame_time, pixels, linear) = match (reused, &mut s.moving) {
        (Some(d), _) => d,
        (None, Moving::Ready(m)) if interactive => {
            let (dev, v) = m.as_mut();
            let drawn = draw(&dev.ctx, v, &s.edited, job, true);
            if let Some(e) = dev.lost().or_else(|| drawn.as_ref().err().cloned()) {
                debug(&format!("interactive rasterizer: {e}"));
                s.moving = Moving::Failed;
                still_frame(ctx, s, job)?
            } else {
                drawn?
            }
        }
        (None, _) => still_frame(ctx, s, job)?,
    };
    if matches!(s.moving, Moving::None) {
        // After the first still frame: start the interactive rasterizer's compile.
        s.moving = spawn_moving(adapter, job).map_or(Moving::Failed, Moving::Building);
    }
    let interactive = interactive && !matches!(s.moving, Moving::Failed);
    let (w, h) = frame_size(job, interactive);
    if std::env::var_os("SPECULA_EDITOR_DEBUG").is_some() {
        eprintln!(
            "debug: raster {w}x{h} interactive {interactive} frame {frame_time:?}, job {:?}",
            start.elapsed()
        );
    }
    Ok(ViewImage {
        width: w,
        height: h,
        pixels,
        linear: linear.map(Arc::new),
        spp: 1,
        elapsed: frame_time,
        msamples_per_s: f64::from(w) * f64::from(h) / frame_time.as_secs_f64().max(1e-9) / 1e6,
        slices: 1,
        job: received,
        pipeline: Pipeline::Final,
    })
}

/// A line on stderr under `SPECULA_EDITOR_DEBUG` (the interactive rasterizer is an
/// optimisation: without it every frame is a still frame, nothing the user must know).
fn debug(msg: &str) {
    if std::env::var_os("SPECULA_EDITOR_DEBUG").is_some() {
        eprintln!("debug: {msg}");
    }
}

fn worker(mut link: WorkerLink, adapter: wgpu::Adapter) {
    let mut state: Option<State> = None;
    let mut orphans = Vec::new();
    let mut received = 0u64;
    let mut retry: Option<ViewJob> = None;
    // `next_job` skips to the newest queued job: edits made during a frame coalesce.
    while let Some(job) = retry.take().or_else(|| next_job(&link.rx, &mut received)) {
        let result = link
            .device
            .get()
            .and_then(|d| frame(&d.ctx, &adapter, &mut state, &mut orphans, &job, received));
        orphans.retain(|h| !h.is_finished());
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
            break;
        }
    }
    // No helper thread may still hold a device when the worker ends (WorkerViewport::drop).
    if let Some(State {
        moving: Moving::Building(h),
        ..
    }) = state.take()
    {
        orphans.push(h);
    }
    for h in orphans {
        let _ = h.join();
    }
}
