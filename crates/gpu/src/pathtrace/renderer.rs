//! The render loop: progressive accumulation in an f32 buffer, in dispatches sized to a time
//! target so that no single dispatch holds the device for long.
//!
//! ## Schedule
//! Samples are taken in *batches* of `k` samples per pixel. A batch sweeps the image in
//! horizontal tiles; one dispatch renders one tile × `k` samples, each invocation adding its
//! samples to its pixel's accumulator in sample order. `k` and the tile height are chosen from
//! the throughput measured on the previous dispatches so a dispatch takes about
//! [`RenderSettings::dispatch_target`] (the very first dispatch renders ≈ 16 K paths to measure).
//! Because every pixel receives its samples 0, 1, 2, … in order whatever the batching, and each
//! sample's random numbers depend only on (pixel, sample index, seed), the image is the same
//! bit for bit however the timing turned out.

use super::gpu_scene::{FLAG_NO_NEE, GpuScene, KernelSpec, Params};
use super::image::RenderImage;
use crate::buffer::{read_buffer, storage_buffer, uniform_buffer, wait};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::shader::{PATHTRACE_ENTRY, PATHTRACE_KERNEL, compose};
use std::time::{Duration, Instant};

/// Workgroup size of `pathtrace_main` (`@workgroup_size(8, 8)`).
pub const WORKGROUP: u32 = 8;

/// How many samples to take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Exactly this many samples per pixel.
    Samples(u32),
    /// Whole sample batches until this much time has passed (at least one sample).
    Time(Duration),
}

/// What to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub budget: Budget,
    /// Path segments (Mitsuba's max_depth): 1 = emitters seen directly, 2 = direct lighting.
    pub max_depth: u32,
    /// Segments before Russian roulette starts.
    pub rr_depth: u32,
    pub seed: u32,
    /// Next-event estimation with MIS (false: BSDF sampling only).
    pub nee: bool,
    /// Aimed duration of one dispatch.
    pub dispatch_target: Duration,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            budget: Budget::Samples(16),
            max_depth: 8,
            rr_depth: 5,
            seed: 0,
            nee: true,
            dispatch_target: Duration::from_millis(250),
        }
    }
}

/// Progress reported after each dispatch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Pixel samples done.
    pub done: u64,
    /// Pixel samples planned (`None` for a time budget).
    pub total: Option<u64>,
    /// Samples per pixel completed by every pixel.
    pub spp: u32,
    pub elapsed: Duration,
}

/// Figures of one render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderStats {
    /// Wall time of the sampling (pipeline and scene upload excluded).
    pub elapsed: Duration,
    pub dispatches: u32,
    /// Longest single dispatch (submit to completion).
    pub longest_dispatch: Duration,
    /// Bytes of every GPU buffer the render used (scene + accumulator + uniform).
    pub gpu_bytes: u64,
}

impl RenderStats {
    /// Millions of pixel samples (paths) per second.
    pub fn msamples_per_second(&self, image: &RenderImage) -> f64 {
        let n = f64::from(image.width) * f64::from(image.height) * f64::from(image.spp);
        n / self.elapsed.as_secs_f64().max(1e-9) / 1e6
    }
}

/// The compiled path-tracing pipeline (specialised to a [`KernelSpec`]).
pub struct PathTracer {
    pipeline: wgpu::ComputePipeline,
    spec: KernelSpec,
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

impl PathTracer {
    /// Compiles `shaders/pathtrace.wgsl` with the BSDF library, specialised to `spec` (use the
    /// scene's [`GpuScene::spec`]; [`KernelSpec::GENERIC`] serves every scene).
    pub fn new(ctx: &GpuContext, spec: KernelSpec) -> Result<Self, GpuError> {
        let source = compose(PATHTRACE_KERNEL);
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("pathtrace"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        let pipeline = ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("pathtrace"),
                layout: None,
                module: &module,
                entry_point: Some(PATHTRACE_ENTRY),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &spec.constants(),
                    ..Default::default()
                },
                cache: None,
            });
        scope(guard, "creating the path-tracing pipeline")?;
        Ok(Self { pipeline, spec })
    }

    /// Checks that this pipeline serves `scene` and that `settings` can be rendered, and builds
    /// the uniform for `camera` (dispatch fields zero).
    pub(crate) fn frame_params(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        settings: &RenderSettings,
        cam: &specula_scene::Camera,
    ) -> Result<Params, GpuError> {
        let (w, h) = (settings.width, settings.height);
        if !self.serves(&scene.spec) {
            return Err(GpuError::InvalidInput(format!(
                "pipeline specialised to {:?} cannot render a scene needing {:?}",
                self.spec, scene.spec
            )));
        }
        if w == 0 || h == 0 {
            return Err(GpuError::InvalidInput(format!("image size {w}×{h}")));
        }
        if settings.max_depth == 0 {
            return Err(GpuError::InvalidInput("max_depth must be ≥ 1".into()));
        }
        let pixels = u64::from(w) * u64::from(h);
        let accum_bytes = pixels * 16;
        let limits = ctx.device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        if accum_bytes > limit {
            return Err(GpuError::TooLarge {
                what: "the accumulation buffer",
                needed: accum_bytes,
                limit,
            });
        }
        let max_groups = limits.max_compute_workgroups_per_dimension;
        if w.div_ceil(WORKGROUP) > max_groups {
            return Err(GpuError::InvalidInput(format!(
                "image width {w} exceeds {} pixels",
                max_groups * WORKGROUP
            )));
        }
        Ok(Params {
            width: w,
            height: h,
            seed: settings.seed,
            max_depth: settings.max_depth,
            rr_depth: settings.rr_depth.max(1),
            cam_pos: cam.position.to_array(),
            tan_half_fov: (0.5 * cam.yfov).tan(),
            cam_forward: cam.forward.to_array(),
            aspect: w as f32 / h as f32,
            cam_right: cam.right().to_array(),
            cam_up: cam.up.to_array(),
            flags: scene.base.flags | if settings.nee { 0 } else { FLAG_NO_NEE },
            ..scene.base
        })
    }

    /// True when this pipeline's specialisation covers a scene needing `s`.
    pub fn serves(&self, s: &KernelSpec) -> bool {
        s.kinds & !self.spec.kinds == 0
            && [
                (s.distribution, self.spec.distribution),
                (s.masking, self.spec.masking),
                (s.fresnel, self.spec.fresnel),
            ]
            .iter()
            .all(|(need, have)| have.is_none() || have == need)
    }

    /// The zeroed accumulator, the uniform and the bind group of a render, and an empty
    /// dispatch: lavapipe compiles the pipeline at its first dispatch, so the compile is not
    /// counted as sampling time.
    pub(crate) fn bind(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        params: &Params,
    ) -> Result<(wgpu::Buffer, wgpu::Buffer, wgpu::BindGroup), GpuError> {
        let pixels = u64::from(params.width) * u64::from(params.height);
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let accum = storage_buffer(
            ctx,
            "accumulator",
            &vec![[0.0f32; 4]; pixels as usize],
            true,
        );
        let uniform = uniform_buffer(ctx, "pathtrace params", params);
        let layout = self.pipeline.get_bind_group_layout(0);
        let buffers = [
            &uniform,
            &scene.materials,
            &scene.material_ext,
            &scene.vertices,
            &scene.triangles,
            &scene.nodes,
            &scene.lights,
            &scene.env_data,
            &accum,
            &scene.textures,
        ];
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("pathtrace"),
            layout: &layout,
            entries: &entries,
        });
        scope(guard, "binding the path-tracing buffers")?;
        let warm = Params {
            samples: 0,
            tile_rows: 1,
            ..*params
        };
        self.dispatch(ctx, &bind, &uniform, &warm, 1)?;
        Ok((accum, uniform, bind))
    }

    /// Writes `params` and runs one dispatch of `rows` image rows; returns when it is done.
    pub(crate) fn dispatch(
        &self,
        ctx: &GpuContext,
        bind: &wgpu::BindGroup,
        uniform: &wgpu::Buffer,
        params: &Params,
        rows: u32,
    ) -> Result<(), GpuError> {
        ctx.queue.write_buffer(uniform, 0, bytemuck::bytes_of(params));
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pathtrace"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("pathtrace"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(
                params.width.div_ceil(WORKGROUP),
                rows.div_ceil(WORKGROUP),
                1,
            );
        }
        ctx.queue.submit([enc.finish()]);
        wait(ctx)
    }

    /// Renders `scene`; `progress` is called after every dispatch.
    pub fn render(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        settings: &RenderSettings,
        mut progress: impl FnMut(&Progress),
    ) -> Result<(RenderImage, RenderStats), GpuError> {
        let (w, h) = (settings.width, settings.height);
        let spp_target = match settings.budget {
            Budget::Samples(0) => {
                return Err(GpuError::InvalidInput("spp must be ≥ 1".into()));
            }
            Budget::Samples(n) => Some(n),
            Budget::Time(_) => None,
        };
        let mut params = self.frame_params(ctx, scene, settings, &scene.camera)?;
        let pixels = u64::from(w) * u64::from(h);
        let (accum, uniform, bind) = self.bind(ctx, scene, &params)?;
        let gpu_bytes = scene.bytes + accum.size() + uniform.size();

        let start = Instant::now();
        let target = settings.dispatch_target.as_secs_f64().max(1e-3);
        // Pixel samples per second, from the last dispatch (None before the first).
        let mut rate: Option<f64> = None;
        let budget = |rate: Option<f64>| rate.map_or(16_384.0, |r| (r * target).max(1.0));
        let mut spp_done = 0u32;
        let mut dispatches = 0u32;
        let mut longest = Duration::ZERO;
        loop {
            let remaining = match (spp_target, settings.budget) {
                (Some(n), _) => n - spp_done,
                (None, Budget::Time(t)) => {
                    let left = t.saturating_sub(start.elapsed());
                    if spp_done > 0 && left.is_zero() {
                        0
                    } else {
                        // Samples that fit the time left at the measured rate (≥ 1).
                        let fit = rate.map_or(1.0, |r| r * left.as_secs_f64() / pixels as f64);
                        (fit.floor() as u32).clamp(1, u32::MAX - spp_done)
                    }
                }
                (None, Budget::Samples(_)) => 0,
            };
            if remaining == 0 {
                break;
            }
            let k = ((budget(rate) / pixels as f64).floor() as u32).clamp(1, remaining.min(256));
            let mut y = 0u32;
            while y < h {
                let rows_f = (budget(rate) / (f64::from(w) * f64::from(k))).floor();
                let rows = (rows_f as u32).clamp(1, h - y);
                params.tile_y0 = y;
                params.tile_rows = rows;
                params.sample0 = spp_done;
                params.samples = k;
                let t0 = Instant::now();
                self.dispatch(ctx, &bind, &uniform, &params, rows)?;
                let dt = t0.elapsed();
                longest = longest.max(dt);
                dispatches += 1;
                let paths = f64::from(w) * f64::from(rows) * f64::from(k);
                rate = Some(paths / dt.as_secs_f64().max(1e-6));
                y += rows;
                let done =
                    u64::from(spp_done) * pixels + u64::from(y) * u64::from(w) * u64::from(k);
                progress(&Progress {
                    done,
                    total: spp_target.map(|n| u64::from(n) * pixels),
                    spp: spp_done,
                    elapsed: start.elapsed(),
                });
            }
            spp_done += k;
        }
        let elapsed = start.elapsed();
        let sum = read_buffer::<[f32; 4]>(ctx, &accum, pixels as usize)?;
        Ok((
            RenderImage {
                width: w,
                height: h,
                spp: spp_done,
                sum,
            },
            RenderStats {
                elapsed,
                dispatches,
                longest_dispatch: longest,
                gpu_bytes,
            },
        ))
    }
}
