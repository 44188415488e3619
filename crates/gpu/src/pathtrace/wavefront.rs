//! The wavefront variant of the path tracer (`shaders/pathtrace_wavefront.wgsl`; Laine, Karras
//! & Aila 2013): the megakernel's integrator split into kernels over a pool of path states and
//! three queues (extension rays, vertices to shade, shadow rays), each kernel dispatched
//! indirectly over its queue's length so every lane runs the same job.
//!
//! ## Schedule
//! A pool of at most [`POOL_PATHS`] path slots. A *pass* takes `k` samples of every pixel of a
//! tile of whole rows, one slot each: the whole image with `k` = pool / pixels when it fits (a
//! small image still fills the pool), else `k` = 1 and tiles of pool / width rows. A pass is
//! `wf_begin`, `max_depth` rounds of (extend, shade, shadow), and `wf_finish`, which adds each
//! pixel's samples to its accumulator in sample order; passes run in sample order over every
//! tile. So each pixel receives samples 0, 1, 2, … in order with the megakernel's random
//! numbers: the image equals the megakernel's bit for bit (test `wavefront_matches_megakernel`),
//! which makes the two directly comparable in speed.
//!
//! Which of the two is faster per device is measured by `specula render --kernel wavefront` and
//! recorded in docs/PERFORMANCE-render.md.

use super::gpu_scene::{GpuScene, KernelSpec, SCENE_BINDINGS, group_stride};
use super::image::RenderImage;
use super::renderer::{
    Budget, Progress, RecordFetch, RenderSettings, RenderStats, SamplingClock, frame_params,
    read_render,
};
use crate::buffer::{
    storage_buffer, uniform_buffer, wait, zeroed_buffer_with, zeroed_storage_buffer,
};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pipeline::{BindingDecl, ComputeKernel, KernelEntry, pop_scope};
use crate::shader::{PATHTRACE_WAVEFRONT, PATHTRACE_WAVEFRONT_NARROW};
use crate::textures::{TEXTURE_BINDINGS, TextureUsage};
use std::time::Instant;

/// The wavefront kernels' own bindings, group 1 (`shaders/pathtrace_wavefront.wgsl`; 0–2 are
/// the megakernel's, from `shaders/integrator/path.wgsl`).
pub const WAVEFRONT_BINDINGS: [BindingDecl; 8] = [
    BindingDecl::uniform("params", 1, 0),
    BindingDecl::storage_rw("accum", 1, 1),
    BindingDecl::storage_rw("nonfinite", 1, 2),
    BindingDecl::storage_rw("paths", 1, 3),
    BindingDecl::storage_rw("shadow_rays", 1, 4),
    BindingDecl::storage_rw("hits", 1, 5),
    BindingDecl::storage_rw("queues", 1, 6),
    BindingDecl::storage_rw("counters", 1, 7),
];

/// The indirect dispatch arguments, group 3: bound only by the `wf_args_*` kernels that write
/// them, as a buffer cannot be a dispatch's storage and its indirect arguments at once.
pub const WAVEFRONT_ARGS: [BindingDecl; 1] = [BindingDecl::storage_rw("args", 3, 0)];

/// The wavefront kernels' bind groups: the megakernel's (scene, own, textures), then the
/// dispatch arguments.
pub const WAVEFRONT_GROUPS: [&[BindingDecl]; 4] = [
    &SCENE_BINDINGS,
    &WAVEFRONT_BINDINGS,
    &TEXTURE_BINDINGS,
    &WAVEFRONT_ARGS,
];

/// The entry points with the bind groups each binds: one pipeline each in this order, except
/// the last, `wf_shade`, compiled once per shade queue (pipelines 7, 8, …; see
/// [`WavefrontTracer::for_scene`]).
pub const WAVEFRONT_ENTRIES: [(&str, usize); 8] = [
    ("wf_begin", 3),
    ("wf_args_ext", 4),
    ("wf_extend", 3),
    ("wf_args_shade", 4),
    ("wf_args_shadow", 4),
    ("wf_shadow", 3),
    ("wf_finish", 3),
    ("wf_shade", 3),
];
const BEGIN: usize = 0;
const ARGS_EXT: usize = 1;
const EXTEND: usize = 2;
const ARGS_SHADE: usize = 3;
const ARGS_SHADOW: usize = 4;
const SHADOW: usize = 5;
const FINISH: usize = 6;
/// The first `wf_shade` pipeline.
const SHADE0: usize = 7;

/// Queue numbers (`WF_EXT`, `WF_SHADOW`, `WF_SHADE_KIND0` + kind, `WF_SHADE_MISS`).
const Q_EXT: u64 = 0;
const Q_SHADOW: u64 = 1;
const Q_SHADE_KIND0: u32 = 2;
const Q_SHADE_MISS: u32 = 7;
/// Queues, and bytes of one indirect dispatch's arguments.
const QUEUES: u64 = 8;
const ARGS_BYTES: u64 = 12;

/// Invocations per workgroup (`WF_GROUP`).
pub const WF_GROUP: u32 = 64;

/// Most path slots of the pool: 2^18 paths (42 MiB of state, queues and hits).
pub const POOL_PATHS: u64 = 1 << 18;

/// Bytes per slot: `StoredPath` 96, `ShadowRay` 48, a hit 16, one entry in every queue.
const PATH_BYTES: u64 = 96;
const SHADOW_BYTES: u64 = 48;
const HIT_BYTES: u64 = 16;
const QUEUE_BYTES: u64 = 4 * QUEUES;

/// The compiled wavefront kernels (specialised like [`super::PathTracer`]).
pub struct WavefrontTracer {
    kernel: ComputeKernel,
    spec: KernelSpec,
    usage: TextureUsage,
    /// The queue of each `wf_shade` pipeline, from [`SHADE0`] on.
    shade_queues: Vec<u32>,
}

impl WavefrontTracer {
    /// The kernels for `scene` (its [`GpuScene::spec`] and texture usage, the device's
    /// [`RecordFetch`]).
    pub fn for_scene(ctx: &GpuContext, scene: &GpuScene) -> Result<Self, GpuError> {
        let shader = match RecordFetch::for_device(ctx) {
            RecordFetch::Wide => &PATHTRACE_WAVEFRONT,
            RecordFetch::Narrow => &PATHTRACE_WAVEFRONT_NARROW,
        };
        let with_usage = |spec: KernelSpec| {
            let mut c = spec.constants();
            c.extend(scene.textures.usage.constants());
            c
        };
        let constants = with_usage(scene.spec);
        // One shade pipeline per kind the scene has, compiled with that kind alone, and one
        // for the misses with none.
        let mut shade_queues: Vec<u32> = (0..Q_SHADE_MISS - Q_SHADE_KIND0)
            .filter(|k| scene.spec.kinds & (1 << k) != 0)
            .map(|k| Q_SHADE_KIND0 + k)
            .collect();
        shade_queues.push(Q_SHADE_MISS);
        let shade_constants: Vec<Vec<(&str, f64)>> = shade_queues
            .iter()
            .map(|&q| {
                let kinds = if q == Q_SHADE_MISS {
                    0
                } else {
                    1 << (q - Q_SHADE_KIND0)
                };
                let mut c = with_usage(KernelSpec {
                    kinds,
                    ..scene.spec
                });
                c.push(("WF_SHADE_QUEUE", f64::from(q)));
                c
            })
            .collect();
        let mut entries: Vec<KernelEntry<'_>> = WAVEFRONT_ENTRIES[..SHADE0]
            .iter()
            .map(|&(e, n)| (e, n, constants.as_slice()))
            .collect();
        let (shade, groups) = WAVEFRONT_ENTRIES[SHADE0];
        entries.extend(
            shade_constants
                .iter()
                .map(|c| (shade, groups, c.as_slice())),
        );
        let kernel = ComputeKernel::with_entries(
            ctx,
            "pathtrace wavefront",
            shader,
            &entries,
            &WAVEFRONT_GROUPS,
        )?;
        Ok(Self {
            kernel,
            spec: scene.spec,
            usage: scene.textures.usage,
            shade_queues,
        })
    }

    /// Renders `scene` as [`super::PathTracer::render`] does (the same image); `progress` is
    /// called after every sample pass of every tile.
    pub fn render(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        settings: &RenderSettings,
        progress: impl FnMut(&Progress),
    ) -> Result<(RenderImage, RenderStats), GpuError> {
        self.render_pooled(ctx, scene, settings, POOL_PATHS, progress)
    }

    /// [`Self::render`] with a pool of at most `pool_paths` slots (whole rows, at least one):
    /// smaller pools render in more tiles (the tests use it to cover the tiling).
    pub fn render_pooled(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        settings: &RenderSettings,
        pool_paths: u64,
        mut progress: impl FnMut(&Progress),
    ) -> Result<(RenderImage, RenderStats), GpuError> {
        let spp_target = match settings.budget {
            Budget::Samples(0) => return Err(GpuError::InvalidInput("spp must be ≥ 1".into())),
            Budget::Samples(n) => Some(n),
            Budget::Time(_) => None,
        };
        let mut params = frame_params(self.spec, self.usage, ctx, scene, settings, &scene.camera)?;
        let (w, h) = (settings.width, settings.height);
        let pixels = u64::from(w) * u64::from(h);
        let rows = (pool_paths / u64::from(w)).clamp(1, u64::from(h)) as u32;
        // Samples per pass: as many as the pool holds for the whole image, else one per tile.
        let per_pass = if rows == h {
            (pool_paths / pixels).clamp(1, 1 << 16) as u32
        } else {
            1
        };
        // Whole workgroups: the first extension queue is padded to them (`wf_begin`).
        let pool = (u64::from(w) * u64::from(rows) * u64::from(per_pass))
            .next_multiple_of(u64::from(WF_GROUP));
        let limits = ctx.device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        if pool * PATH_BYTES > limit {
            return Err(GpuError::TooLarge {
                what: "the wavefront path pool",
                needed: pool * PATH_BYTES,
                limit,
            });
        }
        if pool.div_ceil(u64::from(WF_GROUP))
            > u64::from(limits.max_compute_workgroups_per_dimension)
        {
            return Err(GpuError::InvalidInput(format!(
                "image width {w} exceeds the wavefront pool"
            )));
        }
        let zeroed =
            |label, bytes| zeroed_storage_buffer(ctx, label, "allocating the wavefront", bytes);
        let accum = zeroed("accumulator", pixels * 16)?;
        let paths = zeroed("wavefront paths", pool * PATH_BYTES)?;
        let shadow_rays = zeroed("wavefront shadow rays", pool * SHADOW_BYTES)?;
        let hits = zeroed("wavefront hits", pool * HIT_BYTES)?;
        let queues = zeroed("wavefront queues", pool * QUEUE_BYTES)?;
        let counters = zeroed("wavefront counters", 8 * QUEUES)?;
        let args = zeroed_buffer_with(
            ctx,
            "wavefront dispatch arguments",
            "allocating the wavefront",
            ARGS_BYTES * QUEUES,
            wgpu::BufferUsages::INDIRECT,
        )?;
        let uniform = uniform_buffer(ctx, "pathtrace params", &params);
        let nonfinite = storage_buffer(ctx, "non-finite samples", &[0u32; 4], true);
        let groups = [
            self.kernel.bind_group(ctx, 0, &scene.bindings())?,
            self.kernel.bind_group(
                ctx,
                1,
                &[
                    ("params", &uniform),
                    ("accum", &accum),
                    ("nonfinite", &nonfinite),
                    ("paths", &paths),
                    ("shadow_rays", &shadow_rays),
                    ("hits", &hits),
                    ("queues", &queues),
                    ("counters", &counters),
                ],
            )?,
            self.kernel.bind_group(ctx, 2, &scene.textures.entries())?,
            self.kernel.bind_group(ctx, 3, &[("args", &args)])?,
        ];
        let gpu_bytes = scene.bytes
            + [
                &accum,
                &paths,
                &shadow_rays,
                &hits,
                &queues,
                &counters,
                &args,
                &uniform,
                &nonfinite,
            ]
            .iter()
            .map(|b| b.size())
            .sum::<u64>();
        let groups = [&groups[0], &groups[1], &groups[2], &groups[3]];

        // Every pipeline once over an empty tile (lavapipe compiles at the first dispatch),
        // so the compile is not counted as sampling time.
        params.tile_rows = 0;
        ctx.queue
            .write_buffer(&uniform, 0, bytemuck::bytes_of(&params));
        self.submit(ctx, &groups, &args, None, params.max_depth)?;
        wait(ctx)?;

        let mut clock = SamplingClock::start();
        let mut spp_done = 0u32;
        loop {
            let k = match settings.budget {
                Budget::Samples(n) => per_pass.min(n - spp_done),
                Budget::Time(t) if spp_done == 0 || clock.start.elapsed() < t => {
                    per_pass.min(u32::MAX - spp_done)
                }
                Budget::Time(_) => 0,
            };
            if k == 0 {
                break;
            }
            let mut y = 0u32;
            while y < h {
                params.tile_y0 = y;
                params.tile_rows = rows.min(h - y);
                params.sample0 = spp_done;
                params.samples = k;
                let slots = params.tile_rows * w * k;
                params.group_stride = [group_stride(slots.div_ceil(WF_GROUP)), 0];
                ctx.queue
                    .write_buffer(&uniform, 0, bytemuck::bytes_of(&params));
                let t0 = Instant::now();
                self.submit(ctx, &groups, &args, Some(slots), params.max_depth)?;
                wait(ctx)?;
                clock.record(t0.elapsed());
                y += params.tile_rows;
                progress(&clock.progress(spp_done, y, w, k, pixels, spp_target));
            }
            spp_done += k;
        }
        read_render(
            ctx,
            &accum,
            &nonfinite,
            w,
            h,
            spp_done,
            clock.stats(gpu_bytes),
        )
    }

    /// Encodes and submits one sample pass of the tile in the uniform: `slots` paths (`None`:
    /// one workgroup of every kernel, the warm-up over an empty tile).
    fn submit(
        &self,
        ctx: &GpuContext,
        groups: &[&wgpu::BindGroup],
        args: &wgpu::Buffer,
        slots: Option<u32>,
        max_depth: u32,
    ) -> Result<(), GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(self.kernel.label()),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(self.kernel.label()),
                timestamp_writes: None,
            });
            let direct = slots.map_or(1, |n| n.div_ceil(WF_GROUP));
            self.kernel.encode(&mut pass, BEGIN, groups);
            pass.dispatch_workgroups(direct, 1, 1);
            let rounds = if slots.is_some() { max_depth } else { 1 };
            // A consumer: indirect over its queue, or one workgroup for the warm-up.
            let consume = |pass: &mut wgpu::ComputePass<'_>, entry: usize, queue: u64| {
                self.kernel.encode(pass, entry, groups);
                if slots.is_some() {
                    pass.dispatch_workgroups_indirect(args, ARGS_BYTES * queue);
                } else {
                    pass.dispatch_workgroups(1, 1, 1);
                }
            };
            for _ in 0..rounds {
                self.kernel.encode(&mut pass, ARGS_EXT, groups);
                pass.dispatch_workgroups(1, 1, 1);
                consume(&mut pass, EXTEND, Q_EXT);
                self.kernel.encode(&mut pass, ARGS_SHADE, groups);
                pass.dispatch_workgroups(1, 1, 1);
                for (i, &q) in self.shade_queues.iter().enumerate() {
                    consume(&mut pass, SHADE0 + i, u64::from(q));
                }
                self.kernel.encode(&mut pass, ARGS_SHADOW, groups);
                pass.dispatch_workgroups(1, 1, 1);
                consume(&mut pass, SHADOW, Q_SHADOW);
            }
            self.kernel.encode(&mut pass, FINISH, groups);
            pass.dispatch_workgroups(direct, 1, 1);
        }
        pop_scope(guard, "encoding the wavefront")?;
        ctx.queue.submit([enc.finish()]);
        Ok(())
    }
}
