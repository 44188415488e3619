//! The live raster viewport: `specula_gpu::raster::Rasterizer` on eframe's own wgpu device,
//! driven from a worker thread so that neither a frame (hundreds of ms on lavapipe at full
//! size) nor a pipeline compile (on the first frame and when the material's specialisation
//! changes) ever blocks the UI thread.
//!
//! The worker keeps one rasterizer per preview scene and applies each job as the cheapest
//! update: `set_material` on the [`EDITED`](crate::viewport::EDITED) materials, `set_camera`,
//! `set_exposure`, `resize`; only a change of object, environment, tonemap or background
//! rebuilds it. It renders through the rasterizer's display pass (exposure, tonemap, sRGB)
//! into a texture it owns and hands that texture to the UI, which samples it directly (no
//! readback; later frames overwrite it in queue order, so the UI always shows a whole frame).
//! When the job asks for the linear image (the raster-vs-path-traced error) it also reads the
//! HDR target back.

use crate::viewport::{
    Command, Msg, ToneChoice, ViewImage, ViewJob, ViewPixels, WorkerViewport, build_scene,
    edited_materials, next_job,
};
use specula_gpu::GpuContext;
use specula_gpu::raster::{RasterSettings, Rasterizer};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender};
use std::time::Instant;

/// Format of the texture the raster viewport hands to egui: egui 0.37 samples user textures
/// as sRGB-encoded values (its shader multiplies and blends in gamma space), so the texture
/// holds the encoded bytes in a plain `Unorm` format and the display pass encodes in the
/// shader (an `*Srgb` view would hand egui linear values: a too-dark image).
pub const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The raster viewport (see the module docs).
pub struct RasterViewport;

impl RasterViewport {
    /// Spawns the worker on `ctx` (clones of eframe's device and queue). `repaint` is called
    /// when a frame is ready.
    #[expect(
        clippy::new_ret_no_self,
        reason = "a constructor of the worker viewport"
    )]
    pub fn new(ctx: GpuContext, repaint: impl Fn() + Send + 'static) -> WorkerViewport {
        WorkerViewport::spawn("Raster", "specula rasterizer", move |rx, tx| {
            worker(ctx, rx, tx, repaint)
        })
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
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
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
        *state = Some(State {
            key,
            raster,
            edited: edited_materials(&scene),
            material: job.material.clone(),
            texture: target(ctx, w, h),
        });
    }
    let s = state.as_mut().expect("built above");
    if s.texture.width() != w || s.texture.height() != h {
        s.raster.resize(ctx, w, h).map_err(|e| e.to_string())?;
        s.texture = target(ctx, w, h);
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
        pixels: ViewPixels::Texture(s.texture.clone()),
        linear,
        spp: 1,
        elapsed: frame_time,
        msamples_per_s: f64::from(w) * f64::from(h) / frame_time.as_secs_f64().max(1e-9) / 1e6,
        slices: 1,
        job: received,
    })
}

fn worker(ctx: GpuContext, rx: Receiver<Command>, tx: Sender<Msg>, repaint: impl Fn()) {
    let mut state: Option<State> = None;
    let mut received = 0u64;
    // `next_job` skips to the newest queued job: edits made during a frame coalesce.
    while let Some(job) = next_job(&rx, &mut received) {
        let msg = match frame(&ctx, &mut state, &job, received) {
            Ok(img) => Msg::Image(img),
            Err(e) => {
                state = None;
                Msg::Error(e)
            }
        };
        if tx.send(msg).is_err() {
            return;
        }
        repaint();
    }
}
