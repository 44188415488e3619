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

use super::gpu_scene::{
    GpuScene, KernelSpec, PT_FLAG_INDEPENDENT, PT_FLAG_LIGHT_ONLY, PT_FLAG_NO_NEE, Params,
    SCENE_BINDINGS, group_stride,
};
use super::image::RenderImage;
use crate::buffer::{read_buffer, storage_buffer, uniform_buffer, zeroed_storage_buffer};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pipeline::{BindingDecl, ComputeKernel};
use crate::shader::{ComposedShader, PATHTRACE, PATHTRACE_ENTRY, PATHTRACE_NARROW};
use crate::textures::{TEXTURE_BINDINGS, TextureUsage};
use std::time::{Duration, Instant};

/// The path tracer's own bindings, group 1 (`shaders/pathtrace.wgsl`).
pub const PATHTRACE_BINDINGS: [BindingDecl; 3] = [
    BindingDecl::uniform("params", 1, 0),
    BindingDecl::storage_rw("accum", 1, 1),
    BindingDecl::storage_rw("nonfinite", 1, 2),
];

/// The path tracer's bind groups: the scene (group 0), its own (group 1), the textures
/// (group 2, shared with the rasterizer).
pub const PATHTRACE_GROUPS: [&[BindingDecl]; 3] =
    [&SCENE_BINDINGS, &PATHTRACE_BINDINGS, &TEXTURE_BINDINGS];

/// Workgroup size of `pathtrace_main` (`@workgroup_size(8, 8)`).
pub const WORKGROUP: u32 = 8;

/// Fewest samples per pixel one dispatch takes (unless fewer are left): the kernel regenerates
/// paths (`shaders/pathtrace.wgsl`), so an invocation's SIMD group runs for the sum of its
/// lanes' path lengths over these samples rather than for its longest path once per sample.
pub const MIN_BATCH: u32 = 8;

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
    /// With `nee`: light sampling only, no MIS (emitters reached by a non-delta BSDF sample
    /// count 0, light samples weight 1; BSDF sampling still continues the path).
    pub light_only: bool,
    /// Independent uniform samples (the pcg4d hash alone) instead of the default
    /// Owen-scrambled Sobol points: plain Monte Carlo, for tests whose premise is the 1/√n
    /// error of independent samples.
    pub independent: bool,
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
            light_only: false,
            independent: false,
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

/// Samples that went non-finite (NaN or ±∞) and were dropped (added as zero): the kernel's
/// `nonfinite` counter (`shaders/pathtrace.wgsl`, "Non-finite samples"). A correct render has
/// `count == 0`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NonFinite {
    /// Non-finite samples dropped.
    pub count: u32,
    /// (x, y) of the first one recorded (`None` when `count == 0`).
    pub first_pixel: Option<(u32, u32)>,
    /// Scene material index at the vertex where that sample went non-finite (`None` when
    /// `count == 0` or when it failed before any surface: camera ray or environment).
    pub first_material: Option<u32>,
}

impl NonFinite {
    /// The shader's value of `first_material` for a failure before any surface.
    const NO_MATERIAL: u32 = 0xffff_fffe;

    /// Decodes the counter buffer's four words for an image `width` pixels wide.
    pub(crate) fn from_words(words: [u32; 4], width: u32) -> Self {
        if words[0] == 0 {
            return Self::default();
        }
        let w = width.max(1);
        Self {
            count: words[0],
            first_pixel: Some((words[1] % w, words[1] / w)),
            first_material: (words[2] != Self::NO_MATERIAL).then_some(words[2]),
        }
    }

    /// Reads the counter of a render (`buffer` is [`Bound::nonfinite`]).
    pub(crate) fn read(
        ctx: &GpuContext,
        buffer: &wgpu::Buffer,
        width: u32,
    ) -> Result<Self, GpuError> {
        let words = read_buffer::<u32>(ctx, buffer, 4)?;
        Ok(Self::from_words(
            [words[0], words[1], words[2], words[3]],
            width,
        ))
    }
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
    /// Non-finite samples dropped (zero for a correct render).
    pub nonfinite: NonFinite,
}

impl RenderStats {
    /// Millions of pixel samples (paths) per second.
    pub fn msamples_per_second(&self, image: &RenderImage) -> f64 {
        let n = f64::from(image.width) * f64::from(image.height) * f64::from(image.spp);
        n / self.elapsed.as_secs_f64().max(1e-9) / 1e6
    }
}

/// The sampling loop's clock, shared by both hosts ([`PathTracer::render_pooled`] and the
/// wavefront's): its start, the dispatches counted and the longest, the progress report of a
/// finished tile and the final [`RenderStats`].
pub(crate) struct SamplingClock {
    pub start: Instant,
    dispatches: u32,
    longest: Duration,
}

impl SamplingClock {
    pub fn start() -> Self {
        Self {
            start: Instant::now(),
            dispatches: 0,
            longest: Duration::ZERO,
        }
    }

    /// Counts one dispatch that took `dt`.
    pub fn record(&mut self, dt: Duration) {
        self.longest = self.longest.max(dt);
        self.dispatches += 1;
    }

    /// Progress once rows `0..y` of pass `spp_done .. spp_done + k` are done (`w` pixels a row,
    /// `pixels` in the image, `spp_target` planned samples per pixel).
    pub fn progress(
        &self,
        spp_done: u32,
        y: u32,
        w: u32,
        k: u32,
        pixels: u64,
        spp_target: Option<u32>,
    ) -> Progress {
        Progress {
            done: u64::from(spp_done) * pixels + u64::from(y) * u64::from(w) * u64::from(k),
            total: spp_target.map(|n| u64::from(n) * pixels),
            spp: spp_done,
            elapsed: self.start.elapsed(),
        }
    }

    /// The render's figures (the non-finite count is read in by [`read_render`]).
    pub fn stats(&self, gpu_bytes: u64) -> RenderStats {
        RenderStats {
            elapsed: self.start.elapsed(),
            dispatches: self.dispatches,
            longest_dispatch: self.longest,
            gpu_bytes,
            nonfinite: NonFinite::default(),
        }
    }
}

/// The buffers and bind groups of one accumulation.
pub(crate) struct Bound {
    pub(crate) accum: wgpu::Buffer,
    pub(crate) uniform: wgpu::Buffer,
    /// The kernel's `nonfinite` counter (4 u32, zeroed; see [`NonFinite`]).
    pub(crate) nonfinite: wgpu::Buffer,
    pub(crate) groups: [wgpu::BindGroup; 3],
}

/// How the kernel reads its triangle and BVH records (`shaders/scene/fetch.wgsl`): the same
/// bytes either way, so the images are bit-identical.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordFetch {
    /// 64-bit words (needs [`wgpu::Features::SHADER_INT64`]): on lavapipe a divergent storage
    /// load costs per component, and this halves the components (docs/PERFORMANCE-render.md,
    /// session 9).
    Wide,
    /// 32-bit words (`scene/fetch_narrow.wgsl`, [`PATHTRACE_NARROW`]): every device.
    Narrow,
}

impl RecordFetch {
    /// [`Self::Wide`] when the device has 64-bit integers ([`GpuContext::new`] asks for them
    /// wherever the adapter offers them), else [`Self::Narrow`].
    pub fn for_device(ctx: &GpuContext) -> Self {
        if ctx.device.features().contains(wgpu::Features::SHADER_INT64) {
            Self::Wide
        } else {
            Self::Narrow
        }
    }

    fn shader(self) -> &'static ComposedShader {
        match self {
            Self::Wide => &PATHTRACE,
            Self::Narrow => &PATHTRACE_NARROW,
        }
    }
}

/// The compiled path-tracing pipeline (specialised to a [`KernelSpec`]).
pub struct PathTracer {
    kernel: ComputeKernel,
    spec: KernelSpec,
    /// Texture, UV-transform and vertex-colour paths compiled in ([`TextureUsage::constants`]).
    usage: TextureUsage,
}

impl PathTracer {
    /// Compiles `shaders/pathtrace.wgsl` specialised to `spec` (use the scene's
    /// [`GpuScene::spec`]; [`KernelSpec::GENERIC`] serves every scene).
    /// Texture, UV-transform and vertex-colour code is compiled in (it serves every scene);
    /// [`Self::for_scene`] leaves out what the scene does not use.
    pub fn new(ctx: &GpuContext, spec: KernelSpec) -> Result<Self, GpuError> {
        Self::compile(ctx, spec, TextureUsage::ALL)
    }

    /// The pipeline for `scene`: its [`GpuScene::spec`], and texture, UV-transform and
    /// vertex-colour code only when the scene uses them (textures: ≈ 2 s less driver compile
    /// on lavapipe; docs/PERFORMANCE-render.md).
    pub fn for_scene(ctx: &GpuContext, scene: &GpuScene) -> Result<Self, GpuError> {
        Self::compile(ctx, scene.spec, scene.textures.usage)
    }

    /// Compiles `spec` with the texture, UV-transform and vertex-colour paths of `usage`.
    pub(crate) fn compile(
        ctx: &GpuContext,
        spec: KernelSpec,
        usage: TextureUsage,
    ) -> Result<Self, GpuError> {
        Self::compile_with(ctx, spec, usage, RecordFetch::for_device(ctx))
    }

    /// [`Self::for_scene`] with the record fetch chosen by the caller (to compare the two
    /// forms; [`RecordFetch::Wide`] fails on a device without 64-bit integers).
    pub fn for_scene_with(
        ctx: &GpuContext,
        scene: &GpuScene,
        fetch: RecordFetch,
    ) -> Result<Self, GpuError> {
        Self::compile_with(ctx, scene.spec, scene.textures.usage, fetch)
    }

    fn compile_with(
        ctx: &GpuContext,
        spec: KernelSpec,
        usage: TextureUsage,
        fetch: RecordFetch,
    ) -> Result<Self, GpuError> {
        let mut constants = spec.constants();
        constants.extend(usage.constants());
        let kernel = ComputeKernel::new(
            ctx,
            "pathtrace",
            fetch.shader(),
            PATHTRACE_ENTRY,
            &PATHTRACE_GROUPS,
            &constants,
        )?;
        Ok(Self {
            kernel,
            spec,
            usage,
        })
    }

    /// The specialisation this pipeline was compiled with.
    pub fn spec(&self) -> KernelSpec {
        self.spec
    }

    /// True when this pipeline's specialisation covers a scene needing `s`.
    pub fn serves(&self, s: &KernelSpec) -> bool {
        self.spec.serves(s)
    }

    /// True when this pipeline can render `scene` (its materials, and its textures, UV
    /// transforms and vertex colours if any).
    pub fn serves_scene(&self, scene: &GpuScene) -> bool {
        self.spec.serves(&scene.spec) && self.usage.serves(&scene.textures.usage)
    }

    /// Checks that this pipeline serves `scene` and that `settings` can be rendered, and
    /// builds the uniform for `cam` (dispatch fields zero).
    pub(crate) fn frame_params(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        settings: &RenderSettings,
        cam: &specula_scene::Camera,
    ) -> Result<Params, GpuError> {
        frame_params(self.spec, self.usage, ctx, scene, settings, cam)
    }

    /// The zeroed accumulator, the uniform and both bind groups of a render, after an empty
    /// dispatch: lavapipe compiles the pipeline at its first dispatch, so the compile is not
    /// counted as sampling time.
    pub(crate) fn bind(
        &self,
        ctx: &GpuContext,
        scene: &GpuScene,
        params: &Params,
    ) -> Result<Bound, GpuError> {
        let pixels = u64::from(params.width) * u64::from(params.height);
        // Zeroed on the device, not uploaded from a host vector of zeros; an allocation the
        // device cannot make is an error.
        let accum = zeroed_storage_buffer(
            ctx,
            "accumulator",
            "allocating the accumulator",
            pixels * 16,
        )?;
        let uniform = uniform_buffer(ctx, "pathtrace params", params);
        let nonfinite = storage_buffer(ctx, "non-finite samples", &[0u32; 4], true);
        let scene_group = self.kernel.bind_group(ctx, 0, &scene.bindings())?;
        let texture_group = self.kernel.bind_group(ctx, 2, &scene.textures.entries())?;
        let own_group = self.kernel.bind_group(
            ctx,
            1,
            &[
                ("params", &uniform),
                ("accum", &accum),
                ("nonfinite", &nonfinite),
            ],
        )?;
        let bound = Bound {
            accum,
            uniform,
            nonfinite,
            groups: [scene_group, own_group, texture_group],
        };
        let warm = Params {
            samples: 0,
            tile_rows: 1,
            ..*params
        };
        self.dispatch(ctx, &bound, &warm, 1)?;
        Ok(bound)
    }

    /// Writes `params` and runs one dispatch of `rows` image rows; returns its duration
    /// (submit to completion).
    pub(crate) fn dispatch(
        &self,
        ctx: &GpuContext,
        bound: &Bound,
        params: &Params,
        rows: u32,
    ) -> Result<Duration, GpuError> {
        let grid = [params.width.div_ceil(WORKGROUP), rows.div_ceil(WORKGROUP)];
        let params = Params {
            group_stride: grid.map(group_stride),
            ..*params
        };
        ctx.queue
            .write_buffer(&bound.uniform, 0, bytemuck::bytes_of(&params));
        let groups = [&bound.groups[0], &bound.groups[1], &bound.groups[2]];
        let (dt, _) = self
            .kernel
            .dispatch(ctx, &groups, [grid[0], grid[1], 1], false)?;
        Ok(dt)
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
        let bound = self.bind(ctx, scene, &params)?;
        let gpu_bytes =
            scene.bytes + bound.accum.size() + bound.uniform.size() + bound.nonfinite.size();

        let mut clock = SamplingClock::start();
        let target = settings.dispatch_target.as_secs_f64().max(1e-3);
        // Pixel samples per second, from the last dispatch (None before the first).
        let mut rate: Option<f64> = None;
        let budget = |rate: Option<f64>| rate.map_or(16_384.0, |r| (r * target).max(1.0));
        let mut spp_done = 0u32;
        loop {
            let remaining = match (spp_target, settings.budget) {
                (Some(n), _) => n - spp_done,
                (None, Budget::Time(t)) => {
                    let left = t.saturating_sub(clock.start.elapsed());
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
            // At least MIN_BATCH samples per invocation (fewer rows per dispatch instead), so
            // path regeneration has paths to start when a lane's path ends early.
            let k = ((budget(rate) / pixels as f64).floor() as u32)
                .clamp(MIN_BATCH.min(remaining), remaining.min(256));
            let mut y = 0u32;
            while y < h {
                let rows_f = (budget(rate) / (f64::from(w) * f64::from(k))).floor();
                let rows = (rows_f as u32).clamp(1, h - y);
                params.tile_y0 = y;
                params.tile_rows = rows;
                params.sample0 = spp_done;
                params.samples = k;
                let dt = self.dispatch(ctx, &bound, &params, rows)?;
                clock.record(dt);
                let paths = f64::from(w) * f64::from(rows) * f64::from(k);
                rate = Some(paths / dt.as_secs_f64().max(1e-6));
                y += rows;
                progress(&clock.progress(spp_done, y, w, k, pixels, spp_target));
            }
            spp_done += k;
        }
        read_render(
            ctx,
            &bound.accum,
            &bound.nonfinite,
            w,
            h,
            spp_done,
            clock.stats(gpu_bytes),
        )
    }
}

/// The image of a finished render (`accum`, w × h pixels, `spp` samples each) and `stats` with
/// the kernel's non-finite counter read in.
pub(crate) fn read_render(
    ctx: &GpuContext,
    accum: &wgpu::Buffer,
    nonfinite: &wgpu::Buffer,
    w: u32,
    h: u32,
    spp: u32,
    stats: RenderStats,
) -> Result<(RenderImage, RenderStats), GpuError> {
    let pixels = u64::from(w) * u64::from(h);
    let sum = read_buffer::<[f32; 4]>(ctx, accum, pixels as usize)?;
    let nonfinite = NonFinite::read(ctx, nonfinite, w)?;
    Ok((
        RenderImage {
            width: w,
            height: h,
            spp,
            sum,
        },
        RenderStats { nonfinite, ..stats },
    ))
}

/// Checks that a pipeline compiled for `spec` and `usage` serves `scene` and that `settings`
/// can be rendered, and builds the uniform for `cam` (dispatch fields zero).
pub(crate) fn frame_params(
    spec: KernelSpec,
    usage: TextureUsage,
    ctx: &GpuContext,
    scene: &GpuScene,
    settings: &RenderSettings,
    cam: &specula_scene::Camera,
) -> Result<Params, GpuError> {
    let (w, h) = (settings.width, settings.height);
    if !spec.serves(&scene.spec) {
        return Err(GpuError::InvalidInput(format!(
            "pipeline specialised to {:?} cannot render a scene needing {:?}",
            spec, scene.spec
        )));
    }
    if !usage.serves(&scene.textures.usage) {
        return Err(GpuError::InvalidInput(format!(
            "pipeline compiled with {:?} cannot render a scene needing {:?}",
            usage, scene.textures.usage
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
        flags: if settings.nee { 0 } else { PT_FLAG_NO_NEE }
            | if settings.independent {
                PT_FLAG_INDEPENDENT
            } else {
                0
            }
            | if settings.light_only {
                PT_FLAG_LIGHT_ONLY
            } else {
                0
            },
        ..Params::default()
    })
}

#[cfg(test)]
mod tests {
    use super::NonFinite;

    #[test]
    fn nonfinite_words_decode() {
        assert_eq!(
            NonFinite::from_words([0, 7, 3, 0], 10),
            NonFinite::default()
        );
        assert_eq!(
            NonFinite::from_words([5, 23, 3, 0], 10),
            NonFinite {
                count: 5,
                first_pixel: Some((3, 2)),
                first_material: Some(3),
            }
        );
        let before_surface = NonFinite::from_words([1, 0, NonFinite::NO_MATERIAL, 0], 10);
        assert_eq!(before_surface.first_material, None);
        assert_eq!(before_surface.first_pixel, Some((0, 0)));
    }
}
