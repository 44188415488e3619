//! Progressive rendering for an interactive viewport (the editor): an accumulation that
//! grows by short dispatch *slices* every frame and restarts when the camera or a material
//! changes.
//!
//! ## Schedule
//! A slice is one dispatch of `rows` image rows × 1 sample per pixel, sized from the rate
//! measured on the previous slices so it takes about [`ProgressiveRender::slice_target`]
//! (≤ 30 ms by default; the first slice of a render is a single row, to measure). Slices sweep
//! the image top to bottom; a completed sweep adds one sample to every pixel, and
//! [`ProgressiveRender::spp`] counts completed sweeps. Each pixel still receives its samples
//! 0, 1, 2, … in order and each sample's random numbers depend only on (pixel, sample index,
//! seed), so after n sweeps the accumulator equals, bit for bit, `PathTracer::render` with
//! `Budget::Samples(n)` and the same settings and camera.
//!
//! ```no_run
//! use specula_gpu::GpuContext;
//! use specula_gpu::pathtrace::{GpuScene, PathTracer, ProgressiveRender, RenderSettings};
//! use std::time::Duration;
//! let ctx = GpuContext::new()?;
//! let scene = specula_scene::Scene::load("assets/cornell.gltf").expect("scene");
//! let gpu = GpuScene::new(&ctx, &scene)?;
//! let tracer = PathTracer::new(&ctx, gpu.spec)?;
//! let settings = RenderSettings { width: 1280, height: 720, ..RenderSettings::default() };
//! let mut view = ProgressiveRender::new(&ctx, &tracer, &gpu, &settings)?;
//! for _frame in 0..3 {
//!     let frame = view.advance(&ctx, &tracer, Duration::from_millis(30))?;
//!     println!("{} spp, {:.2} Msamples/s", frame.spp, frame.msamples_per_second);
//! }
//! let image = view.image(&ctx)?;
//! # Ok::<(), specula_gpu::GpuError>(())
//! ```

use super::gpu_scene::{GpuScene, Params};
use super::image::RenderImage;
use super::renderer::{Bound, NonFinite, PathTracer, RenderSettings};
use crate::buffer::read_buffer;
use crate::device::GpuContext;
use crate::error::GpuError;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_scene::Camera;
use std::time::{Duration, Instant};

/// Default longest slice: a 60 Hz UI keeps half of each frame.
pub const DEFAULT_SLICE: Duration = Duration::from_millis(30);

/// What one [`ProgressiveRender::advance`] did, for the viewport's status line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameStats {
    /// Samples per pixel completed by every pixel.
    pub spp: u32,
    /// Rows of the sweep in progress that already have `spp + 1` samples.
    pub rows_ahead: u32,
    /// Slices dispatched in this call.
    pub slices: u32,
    /// Longest slice of this call (submit to completion).
    pub longest_slice: Duration,
    /// Pixel samples per second over this call's slices (0 when none ran).
    pub msamples_per_second: f64,
    /// Accumulation generation: incremented by every restart.
    pub generation: u64,
}

/// A progressive accumulation bound to one scene, pipeline and image size.
pub struct ProgressiveRender {
    bound: Bound,
    params: Params,
    /// Longest slice aimed at.
    pub slice_target: Duration,
    spp: u32,
    row: u32,
    /// Measured pixel samples per second (None until the first slice of a generation).
    rate: Option<f64>,
    generation: u64,
}

impl ProgressiveRender {
    /// Allocates the accumulator for `settings.width × settings.height` (the budget field is
    /// ignored: the caller decides how long to go on) and compiles nothing: `tracer` must
    /// serve `scene` ([`PathTracer::serves`]).
    pub fn new(
        ctx: &GpuContext,
        tracer: &PathTracer,
        scene: &GpuScene,
        settings: &RenderSettings,
    ) -> Result<Self, GpuError> {
        let params = tracer.frame_params(ctx, scene, settings, &scene.camera)?;
        let bound = tracer.bind(ctx, scene, &params)?;
        Ok(Self {
            bound,
            params,
            slice_target: DEFAULT_SLICE,
            spp: 0,
            row: 0,
            rate: None,
            generation: 0,
        })
    }

    /// Runs slices until `budget` is used (at least one slice, each aimed at
    /// [`Self::slice_target`] and never past the end of `budget` at the measured rate).
    pub fn advance(
        &mut self,
        ctx: &GpuContext,
        tracer: &PathTracer,
        budget: Duration,
    ) -> Result<FrameStats, GpuError> {
        let start = Instant::now();
        let (w, h) = (self.params.width, self.params.height);
        let mut slices = 0u32;
        let mut longest = Duration::ZERO;
        let mut paths = 0.0f64;
        let mut busy = Duration::ZERO;
        loop {
            let left = budget.saturating_sub(start.elapsed());
            if slices > 0 && left.is_zero() {
                break;
            }
            let aim = self.slice_target.min(left.max(Duration::from_millis(1)));
            let rows = self.rate.map_or(1, |r| {
                ((r * aim.as_secs_f64() / f64::from(w)).floor() as u32).max(1)
            });
            let rows = rows.min(h - self.row);
            let p = Params {
                tile_y0: self.row,
                tile_rows: rows,
                sample0: self.spp,
                samples: 1,
                ..self.params
            };
            let dt = tracer.dispatch(ctx, &self.bound, &p, rows)?;
            slices += 1;
            longest = longest.max(dt);
            busy += dt;
            let n = f64::from(w) * f64::from(rows);
            paths += n;
            self.rate = Some(n / dt.as_secs_f64().max(1e-6));
            self.row += rows;
            if self.row == h {
                self.row = 0;
                self.spp += 1;
            }
            // Stop when another slice like this one would end past the budget.
            if start.elapsed() + dt > budget {
                break;
            }
        }
        Ok(FrameStats {
            spp: self.spp,
            rows_ahead: self.row,
            slices,
            longest_slice: longest,
            msamples_per_second: paths / busy.as_secs_f64().max(1e-9) / 1e6,
            generation: self.generation,
        })
    }

    /// Samples per pixel completed by every pixel.
    pub fn spp(&self) -> u32 {
        self.spp
    }

    /// Rows (from the top) of the sweep in progress that already hold `spp + 1` samples.
    pub fn rows_ahead(&self) -> u32 {
        self.row
    }

    /// Accumulation generation (incremented by every restart).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The accumulator (`(Σr, Σg, Σb, ΣY²)` per pixel, row-major, [`Self::spp`] samples in
    /// rows at or below the sweep, one more above it), for a viewport that displays it
    /// without a readback.
    pub fn accumulator(&self) -> &wgpu::Buffer {
        &self.bound.accum
    }

    /// Non-finite samples dropped since the last restart (a readback: call it when the
    /// viewport wants to report, not every frame).
    pub fn nonfinite(&self, ctx: &GpuContext) -> Result<NonFinite, GpuError> {
        NonFinite::read(ctx, &self.bound.nonfinite, self.params.width)
    }

    /// Drops every sample (the next slice starts sample 0 at the top row).
    pub fn restart(&mut self, ctx: &GpuContext) {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pathtrace restart"),
            });
        enc.clear_buffer(&self.bound.accum, 0, None);
        enc.clear_buffer(&self.bound.nonfinite, 0, None);
        ctx.queue.submit([enc.finish()]);
        self.spp = 0;
        self.row = 0;
        self.generation += 1;
    }

    /// Moves the camera and restarts the accumulation.
    pub fn set_camera(&mut self, ctx: &GpuContext, cam: &Camera) {
        self.params.cam_pos = cam.position.to_array();
        self.params.tan_half_fov = (0.5 * cam.yfov).tan();
        self.params.cam_forward = cam.forward.to_array();
        self.params.cam_right = cam.right().to_array();
        self.params.cam_up = cam.up.to_array();
        self.restart(ctx);
    }

    /// Replaces material `index` on the device and restarts the accumulation. Never
    /// recompiles: fails (and changes nothing) when `tracer`'s specialisation cannot render
    /// the new material; an editor that lets the user change a material's model renders with
    /// a [`super::KernelSpec::GENERIC`] pipeline.
    pub fn set_material(
        &mut self,
        ctx: &GpuContext,
        tracer: &PathTracer,
        scene: &mut GpuScene,
        index: u32,
        material: &GpuMaterial,
    ) -> Result<(), GpuError> {
        scene.set_material(ctx, tracer, index, material)?;
        self.restart(ctx);
        Ok(())
    }

    /// Reads the accumulation back: the completed sweeps only (rows ahead of the sweep have
    /// one sample more and are reported with [`Self::spp`] like the others; call after a
    /// completed sweep for an exact image).
    pub fn image(&self, ctx: &GpuContext) -> Result<RenderImage, GpuError> {
        let n = self.params.width as usize * self.params.height as usize;
        Ok(RenderImage {
            width: self.params.width,
            height: self.params.height,
            spp: self.spp,
            sum: read_buffer::<[f32; 4]>(ctx, &self.bound.accum, n)?,
        })
    }
}
