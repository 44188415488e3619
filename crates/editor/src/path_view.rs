//! The progressive path-traced viewport: `specula_gpu::pathtrace::ProgressiveRender` on a
//! device of its own ([`crate::worker_device`]), on a worker thread.
//!
//! One accumulation per scene and size: the worker advances it by slices of about
//! `ProgressiveRender::slice_target` (each sweep adds one sample per pixel, in Sobol order, so
//! after n sweeps the image equals `PathTracer::render` with n samples), reads it back and
//! sends the tonemapped image after each [`ADVANCE`]. A job is applied as the cheapest update:
//! a camera move is `set_camera`, an edit `set_material` (both restart the accumulation from
//! sample 0); exposure, tonemap and background only change the display of the samples so far.
//! A change of object, environment or size — or a material the compiled pipeline cannot
//! render — rebuilds the scene, with the pipeline of `PathTracer::for_scene` (compiled once
//! per specialisation and kept). The UI thread never waits on a slice or a compile.
//!
//! Background off: a pixel whose centre ray misses the scene (CPU BVH, [`coverage`]) shows
//! black, as in the raster viewport.

use crate::viewport::{
    EnvChoice, Msg, OrbitCamera, PreviewObject, ViewImage, ViewJob, WorkerLink, WorkerViewport,
    build_scene, edited_materials, latest, next_job, tonemap,
};
use specula_brdf::MaterialDesc;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{GpuScene, KernelSpec, PathTracer, ProgressiveRender, RenderSettings};
use specula_scene::{Camera, Scene};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Sampling between two images sent to the UI (each image is a readback of the accumulator).
pub const ADVANCE: Duration = Duration::from_millis(80);

/// The progressive path tracer on a worker thread.
pub struct PathTracedViewport;

impl PathTracedViewport {
    /// Spawns the worker, rendering on a device of its own on `adapter` (eframe's). `repaint`
    /// is called when an image is ready.
    #[expect(
        clippy::new_ret_no_self,
        reason = "a constructor of the worker viewport"
    )]
    pub fn new(adapter: wgpu::Adapter, repaint: impl Fn() + Send + 'static) -> WorkerViewport {
        WorkerViewport::spawn(
            "Path traced",
            "specula path tracer",
            adapter,
            repaint,
            worker,
        )
    }
}

/// What forces a new scene and accumulation.
#[derive(Clone, PartialEq)]
struct SceneKey {
    object: PreviewObject,
    env: EnvChoice,
    width: u32,
    height: u32,
}

impl SceneKey {
    fn of(job: &ViewJob) -> Self {
        Self {
            object: job.object.clone(),
            env: job.env.clone(),
            width: job.width.max(8),
            height: job.height.max(8),
        }
    }
}

/// Pipelines by specialisation and texture support (`PathTracer::for_scene`'s choice).
type Tracers = HashMap<(KernelSpec, bool), PathTracer>;

struct State {
    key: SceneKey,
    /// The CPU scene (for the background mask).
    scene: Scene,
    gpu: GpuScene,
    tracer: (KernelSpec, bool),
    progressive: ProgressiveRender,
    edited: Vec<usize>,
    material: MaterialDesc,
    camera: OrbitCamera,
    /// Coverage of the pixel centres, computed when the background is off.
    mask: Option<Vec<bool>>,
    /// The accumulation generation the counters below belong to.
    generation: u64,
    started: Instant,
    sampling: Duration,
    images: u32,
}

fn build(ctx: &GpuContext, tracers: &mut Tracers, job: &ViewJob) -> Result<State, String> {
    let key = SceneKey::of(job);
    let scene = build_scene(job)?;
    let gpu = GpuScene::new(ctx, &scene).map_err(|e| e.to_string())?;
    let tk = (gpu.spec, gpu.uses_textures());
    let tracer = match tracers.entry(tk) {
        std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
        std::collections::hash_map::Entry::Vacant(v) => {
            let t = Instant::now();
            let pt = PathTracer::for_scene(ctx, &gpu).map_err(|e| e.to_string())?;
            if std::env::var_os("SPECULA_EDITOR_DEBUG").is_some() {
                eprintln!("debug: pipeline {tk:?} in {:?}", t.elapsed());
            }
            v.insert(pt)
        }
    };
    let settings = RenderSettings {
        width: key.width,
        height: key.height,
        ..RenderSettings::default()
    };
    let progressive =
        ProgressiveRender::new(ctx, tracer, &gpu, &settings).map_err(|e| e.to_string())?;
    Ok(State {
        key,
        edited: edited_materials(&scene),
        scene,
        gpu,
        tracer: tk,
        progressive,
        material: job.material.clone(),
        camera: job.camera,
        mask: None,
        generation: u64::MAX,
        started: Instant::now(),
        sampling: Duration::ZERO,
        images: 0,
    })
}

/// Brings `state` to `job` by the cheapest update (module doc).
fn apply(
    ctx: &GpuContext,
    tracers: &mut Tracers,
    state: &mut Option<State>,
    job: &ViewJob,
) -> Result<(), String> {
    if let Some(s) = state.as_mut().filter(|s| s.key == SceneKey::of(job)) {
        if s.material != job.material {
            let g = GpuMaterial::from_bsdf(&job.material.build());
            let tracer = &tracers[&s.tracer];
            let ok = s.edited.iter().try_for_each(|&i| {
                s.progressive
                    .set_material(ctx, tracer, &mut s.gpu, i as u32, &g)
            });
            if ok.is_err() {
                // The pipeline does not serve the new material: a new scene and pipeline.
                *state = None;
                return apply(ctx, tracers, state, job);
            }
            s.material = job.material.clone();
        }
        if s.camera != job.camera {
            s.progressive.set_camera(ctx, &job.camera.camera());
            s.camera = job.camera;
            s.mask = None;
        }
        return Ok(());
    }
    // Drop the old scene first: its buffers go before the new ones are allocated.
    *state = None;
    *state = Some(build(ctx, tracers, job)?);
    Ok(())
}

/// Which pixel centres of a `w × h` view through `camera` see the scene (the path tracer's
/// primary-ray mapping, `shaders/pathtrace.wgsl`, without the jitter).
pub fn coverage(scene: &Scene, camera: &Camera, w: u32, h: u32) -> Vec<bool> {
    let aspect = w as f32 / h as f32;
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let nx = 2.0 * (x as f32 + 0.5) / w as f32 - 1.0;
            let ny = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
            let d = camera.ray_dir(nx, ny, aspect);
            out.push(scene.intersect(camera.position, d, f32::INFINITY).is_some());
        }
    }
    out
}

/// The per-pixel mean of an accumulation read mid-sweep: rows above `rows_ahead` hold
/// `spp + 1` samples, the others `spp` (`ProgressiveRender::image`'s layout).
pub fn mean_rows(sum: &[[f32; 4]], width: u32, spp: u32, rows_ahead: u32) -> Vec<[f32; 3]> {
    sum.iter()
        .enumerate()
        .map(|(i, p)| {
            let row = i as u32 / width.max(1);
            let n = spp + u32::from(row < rows_ahead);
            let inv = 1.0 / n.max(1) as f32;
            [p[0] * inv, p[1] * inv, p[2] * inv]
        })
        .collect()
}

/// One step: sample for [`ADVANCE`] unless the job's samples are done, then read back and
/// build the image (`None` before the first completed sweep). Returns the image and whether
/// sampling is finished.
fn step(
    ctx: &GpuContext,
    tracers: &Tracers,
    s: &mut State,
    job: &ViewJob,
    received: u64,
) -> Result<(Option<ViewImage>, bool), String> {
    if s.generation != s.progressive.generation() {
        s.generation = s.progressive.generation();
        s.started = Instant::now();
        s.sampling = Duration::ZERO;
        s.images = 0;
    }
    let tracer = &tracers[&s.tracer];
    let done = s.progressive.spp() >= job.max_spp;
    let total = |s: &State| {
        f64::from(s.key.width)
            * (f64::from(s.key.height) * f64::from(s.progressive.spp())
                + f64::from(s.progressive.rows_ahead()))
    };
    if !done {
        let t = Instant::now();
        let before = total(s);
        let stats = s
            .progressive
            .advance(ctx, tracer, ADVANCE)
            .map_err(|e| e.to_string())?;
        // Sampling time = the slices' own time (paths / their rate), not the wall time of the
        // call (the first dispatch of a pipeline also waits for lavapipe's shader JIT).
        let paths = total(s) - before;
        if stats.msamples_per_second > 0.0 {
            s.sampling += Duration::from_secs_f64(paths / (stats.msamples_per_second * 1e6));
        }
        if std::env::var_os("SPECULA_EDITOR_DEBUG").is_some() {
            eprintln!(
                "debug: advance {}x{} spp {} rows {} {:?}",
                s.key.width,
                s.key.height,
                s.progressive.spp(),
                s.progressive.rows_ahead(),
                t.elapsed()
            );
        }
    }
    let (spp, rows) = (s.progressive.spp(), s.progressive.rows_ahead());
    if spp == 0 {
        return Ok((None, false));
    }
    let (w, h) = (s.key.width, s.key.height);
    let img = s.progressive.image(ctx).map_err(|e| e.to_string())?;
    let mut mean = mean_rows(&img.sum, w, spp, rows);
    if !job.background {
        let mask = s
            .mask
            .get_or_insert_with(|| coverage(&s.scene, &job.camera.camera(), w, h));
        for (p, hit) in mean.iter_mut().zip(mask.iter()) {
            if !hit {
                *p = [0.0; 3];
            }
        }
    }
    let mut rgba = Vec::new();
    tonemap(&mean, job.exposure, job.tonemap, &mut rgba);
    s.images += 1;
    let paths = total(s);
    Ok((
        Some(ViewImage {
            width: w,
            height: h,
            pixels: rgba,
            linear: job.linear.then(|| Arc::new(mean)),
            spp,
            elapsed: s.started.elapsed(),
            msamples_per_s: paths / s.sampling.as_secs_f64().max(1e-9) / 1e6,
            slices: s.images,
            job: received,
        }),
        done,
    ))
}

fn worker(mut link: WorkerLink) {
    let mut tracers = Tracers::new();
    let mut state: Option<State> = None;
    let mut pending: Option<ViewJob> = None;
    let mut received = 0u64;
    'jobs: loop {
        let job = match pending.take() {
            Some(j) => j,
            None => match next_job(&link.rx, &mut received) {
                Some(j) => j,
                None => return,
            },
        };
        loop {
            let result = link.device.get().and_then(|d| {
                apply(&d.ctx, &mut tracers, &mut state, &job)?;
                let s = state.as_mut().expect("applied above");
                step(&d.ctx, &tracers, s, &job, received)
            });
            if link.recover() {
                // Lost: the pipelines and buffers went with the device; same job, new device.
                state = None;
                tracers.clear();
                pending = Some(job);
                continue 'jobs;
            }
            let finished = match result {
                Ok((image, finished)) => {
                    if let Some(i) = image
                        && !link.send(Msg::Image(i))
                    {
                        return;
                    }
                    finished
                }
                Err(e) => {
                    state = None;
                    if !link.send(Msg::Error(e)) {
                        return;
                    }
                    continue 'jobs;
                }
            };
            match latest(&link.rx, &mut received) {
                // A new job updates the render; a stop abandons this one.
                Ok(Some(Some(next))) => {
                    pending = Some(next);
                    continue 'jobs;
                }
                Ok(Some(None)) => continue 'jobs,
                Ok(None) if finished => continue 'jobs,
                Ok(None) => {}
                Err(()) => return,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_rows_divides_rows_ahead_by_one_more_sample() {
        // 2 × 2 image, 3 completed sweeps, the top row already has its 4th sample.
        let sum = vec![
            [4.0, 8.0, 12.0, 0.0],
            [4.0; 4],
            [3.0; 4],
            [6.0, 3.0, 0.0, 0.0],
        ];
        let m = mean_rows(&sum, 2, 3, 1);
        assert_eq!(
            m,
            vec![[1.0, 2.0, 3.0], [1.0; 3], [1.0; 3], [2.0, 1.0, 0.0]]
        );
    }

    #[test]
    fn coverage_sees_the_sphere_in_the_middle_and_sky_at_the_top() {
        let job = ViewJob {
            env: EnvChoice::White,
            object: PreviewObject::Sphere,
            ..ViewJob::default()
        };
        let scene = build_scene(&job).unwrap();
        let cam = job.camera.camera();
        let m = coverage(&scene, &cam, 32, 32);
        // The default camera looks at the unit sphere from 4.8 units, 0.25 rad above the
        // horizon: the centre pixel hits the sphere, the top row is above the floor's far edge
        // (floor at y = −1, half-size 6: its far edge is 0.2 rad below the view axis at most).
        assert!(m[16 * 32 + 16]);
        assert!(m[..32].iter().all(|h| !h));
    }
}
