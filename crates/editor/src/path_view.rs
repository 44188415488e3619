//! The progressive path-traced viewport: `specula_gpu::pathtrace::LiveRender` on a worker
//! thread, its preview device the worker's own ([`crate::worker_device`]), its full device made
//! on `LiveRender`'s compile thread on the same adapter.
//!
//! First pixels come at once from the preview pipeline (every material as its Lambert
//! stand-in, one kernel for every scene, always compiled) when the viewport starts and when an
//! edit changes the material's model (a new specialisation); the kernel specialised to the
//! scene takes over when it is compiled (or at once when it was compiled before), and the
//! accumulation restarts. Each sweep adds one sample per pixel in Sobol order, so once the
//! specialised kernel shows, after n sweeps the image equals `PathTracer::render` with n
//! samples. A job is applied as the cheapest update: `set_material` (an edit), `set_camera`,
//! `resize`, `set_scene` (another object or environment; the pipelines are kept); exposure,
//! tonemap and background only change the display of the samples so far. The worker reads
//! the accumulation back and sends a tonemapped image after each [`ADVANCE`] at first, then
//! less and less often ([`image_interval`]): each image costs a readback, a tonemap and a UI
//! frame, CPU the samples need on a CPU driver. The UI thread never waits on a slice or a
//! compile.
//!
//! Background off: a pixel whose centre ray misses the scene (CPU BVH, [`coverage`]) shows
//! black, as in the raster viewport.

use crate::viewport::{
    EnvChoice, Msg, OrbitCamera, Pipeline, PreviewObject, ViewImage, ViewJob, WorkerLink,
    WorkerViewport, build_scene, edited_materials, latest, latest_within, next_job, tonemap,
};
use crate::worker_device::{LossSlot, WorkerDevice, share};
use specula_brdf::MaterialDesc;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_gpu::pathtrace::{DeviceFactory, LiveRender, RenderSettings};
use specula_gpu::{GpuContext, GpuError};
use specula_scene::{Camera, Scene};
use std::sync::{Arc, PoisonError};
use std::time::{Duration, Instant};

/// Sampling between two images sent to the UI at the start of an accumulation.
pub const ADVANCE: Duration = Duration::from_millis(80);

/// Longest time between two images of one accumulation.
pub const MAX_IMAGE_INTERVAL: Duration = Duration::from_secs(1);

/// How long the worker waits between two looks at a compile when the preview's samples are
/// done.
const SWAP_POLL: Duration = Duration::from_millis(50);

/// Time between two images, `elapsed` into an accumulation: [`ADVANCE`] for the first
/// second (the image changes fast), then `elapsed / 8` up to [`MAX_IMAGE_INTERVAL`] (the
/// noise falls as 1/√spp: later images change less).
pub fn image_interval(elapsed: Duration) -> Duration {
    (elapsed / 8).clamp(ADVANCE, MAX_IMAGE_INTERVAL)
}

/// Called on the compile thread before the full device is made (tests hold it there to see
/// the preview; [`PathTracedViewport::with_compile_gate`]).
pub type CompileGate = Arc<dyn Fn() + Send + Sync>;

/// The progressive path tracer on a worker thread.
pub struct PathTracedViewport;

impl PathTracedViewport {
    /// Spawns the worker, rendering on devices of its own on `adapter` (eframe's). `repaint`
    /// is called when an image is ready.
    #[expect(
        clippy::new_ret_no_self,
        reason = "a constructor of the worker viewport"
    )]
    pub fn new(adapter: wgpu::Adapter, repaint: impl Fn() + Send + 'static) -> WorkerViewport {
        Self::with_compile_gate(adapter, repaint, Arc::new(|| {}))
    }

    /// As [`Self::new`], `gate` called on the compile thread before the full device is made
    /// (it returns when the specialised kernel may be compiled).
    pub fn with_compile_gate(
        adapter: wgpu::Adapter,
        repaint: impl Fn() + Send + 'static,
        gate: CompileGate,
    ) -> WorkerViewport {
        let full_adapter = adapter.clone();
        WorkerViewport::spawn(
            "Path traced",
            "specula path tracer",
            adapter,
            repaint,
            move |link| worker(link, full_adapter, gate),
        )
    }
}

/// What forces a new scene (everything else is an update of the same `LiveRender`).
#[derive(Clone, PartialEq)]
struct SceneKey {
    object: PreviewObject,
    env: EnvChoice,
}

impl SceneKey {
    fn of(job: &ViewJob) -> Self {
        Self {
            object: job.object.clone(),
            env: job.env.clone(),
        }
    }
}

fn size_of(job: &ViewJob) -> (u32, u32) {
    (job.width.max(8), job.height.max(8))
}

struct State {
    key: SceneKey,
    size: (u32, u32),
    /// The CPU scene (for the background mask).
    scene: Arc<Scene>,
    live: LiveRender,
    /// Where the full device (made on the compile thread) records its loss.
    full_lost: LossSlot,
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
    /// The last image sent of this accumulation.
    last_image: Option<Shown>,
    /// The background compile's failure was reported.
    failure_told: bool,
}

/// When an image was sent, the job it showed and its samples.
#[derive(Clone, Copy)]
struct Shown {
    at: Instant,
    job: u64,
    spp: u32,
    rows: u32,
}

fn settings(size: (u32, u32)) -> RenderSettings {
    RenderSettings {
        width: size.0,
        height: size.1,
        ..RenderSettings::default()
    }
}

fn build(
    ctx: &GpuContext,
    adapter: &wgpu::Adapter,
    gate: &CompileGate,
    job: &ViewJob,
) -> Result<State, String> {
    let scene = Arc::new(build_scene(job)?);
    let full_lost = LossSlot::default();
    let factory: DeviceFactory = {
        let (adapter, lost, gate) = (adapter.clone(), full_lost.clone(), gate.clone());
        Arc::new(move || {
            gate();
            WorkerDevice::with_loss_slot(&adapter, lost.clone())
                .map(|d| d.ctx)
                .map_err(GpuError::Background)
        })
    };
    let size = size_of(job);
    let live =
        LiveRender::with_device_factory(share(ctx), Arc::clone(&scene), &settings(size), factory)
            .map_err(|e| e.to_string())?;
    Ok(State {
        key: SceneKey::of(job),
        size,
        edited: edited_materials(&scene),
        scene,
        live,
        full_lost,
        material: job.material.clone(),
        camera: job.camera,
        mask: None,
        generation: u64::MAX,
        started: Instant::now(),
        sampling: Duration::ZERO,
        images: 0,
        last_image: None,
        failure_told: false,
    })
}

/// Brings `state` to `job` by the cheapest update (module doc).
fn apply(
    ctx: &GpuContext,
    adapter: &wgpu::Adapter,
    gate: &CompileGate,
    state: &mut Option<State>,
    job: &ViewJob,
) -> Result<(), String> {
    let Some(s) = state.as_mut() else {
        *state = Some(build(ctx, adapter, gate, job)?);
        return Ok(());
    };
    let e = |e: GpuError| e.to_string();
    if s.key != SceneKey::of(job) {
        // Another object or environment: its camera and material are the job's.
        let scene = Arc::new(build_scene(job)?);
        s.live.set_scene(Arc::clone(&scene)).map_err(e)?;
        s.edited = edited_materials(&scene);
        s.scene = scene;
        s.key = SceneKey::of(job);
        s.material = job.material.clone();
        s.camera = job.camera;
        s.mask = None;
    }
    if s.size != size_of(job) {
        s.size = size_of(job);
        s.live.resize(s.size.0, s.size.1).map_err(e)?;
        s.mask = None;
    }
    if s.material != job.material {
        let g = GpuMaterial::from_bsdf(&job.material.build());
        for &i in &s.edited {
            s.live.set_material(i as u32, &g).map_err(e)?;
        }
        s.material = job.material.clone();
    }
    if s.camera != job.camera {
        s.live.set_camera(&job.camera.camera());
        s.camera = job.camera;
        s.mask = None;
    }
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

/// Where the worker stands after a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Progress {
    /// More samples to take.
    Sampling,
    /// The preview's samples are done; the specialised kernel compiles (look again soon).
    AwaitingSwap,
    /// The job's samples are done.
    Finished,
}

/// Pixel samples taken in the shown accumulation.
fn total(s: &State) -> f64 {
    let (w, h) = s.size;
    f64::from(w) * (f64::from(h) * f64::from(s.live.spp()) + f64::from(s.live.rows_ahead()))
}

/// Restarts the counters when the shown accumulation restarted.
fn follow_generation(s: &mut State) {
    if s.generation != s.live.generation() {
        s.generation = s.live.generation();
        s.started = Instant::now();
        s.sampling = Duration::ZERO;
        s.images = 0;
        s.last_image = None;
    }
}

/// One step: sample for [`ADVANCE`] unless the job's samples are done, then, when an image
/// is due ([`image_interval`], or a job the last image did not show), read back and build it
/// (`None` before the first completed sweep).
fn step(
    s: &mut State,
    job: &ViewJob,
    received: u64,
) -> Result<(Option<ViewImage>, Progress, Option<String>), String> {
    let e = |e: GpuError| e.to_string();
    s.live.poll().map_err(e)?;
    follow_generation(s);
    let mut notice = None;
    let pipeline = match (s.live.is_preview(), s.live.background_error()) {
        (false, _) => Pipeline::Final,
        (true, None) => Pipeline::Preview,
        (true, Some(err)) => {
            if !s.failure_told {
                s.failure_told = true;
                notice = Some(format!(
                    "the material's specialised kernel failed ({err}); showing the preview"
                ));
            }
            Pipeline::PreviewOnly
        }
    };
    let done = s.live.spp() >= job.max_spp;
    let progress = match (done, pipeline) {
        (false, _) => Progress::Sampling,
        (true, Pipeline::Preview) => Progress::AwaitingSwap,
        (true, _) => Progress::Finished,
    };
    if !done {
        let t = Instant::now();
        let before = total(s);
        let frame = s.live.advance(ADVANCE).map_err(e)?;
        let before = if frame.generation == s.generation {
            before
        } else {
            // The specialised kernel took over in this call: a new accumulation.
            follow_generation(s);
            return Ok((None, Progress::Sampling, notice));
        };
        // Sampling time = the slices' own time (paths / their rate), not the wall time of the
        // call (the first dispatch of a pipeline also waits for lavapipe's shader JIT).
        let paths = total(s) - before;
        if frame.frame.msamples_per_second > 0.0 {
            s.sampling += Duration::from_secs_f64(paths / (frame.frame.msamples_per_second * 1e6));
        }
        if std::env::var_os("SPECULA_EDITOR_DEBUG").is_some() {
            eprintln!(
                "debug: advance {}x{} spp {} rows {} preview {} {:?}",
                s.size.0,
                s.size.1,
                s.live.spp(),
                s.live.rows_ahead(),
                frame.preview,
                t.elapsed()
            );
        }
    }
    let (spp, rows) = (s.live.spp(), s.live.rows_ahead());
    let due = match s.last_image {
        None => true,
        Some(last) if last.job != received => true,
        // Nothing new to show (the preview's samples are done, the compile goes on).
        Some(last) if (last.spp, last.rows) == (spp, rows) => false,
        Some(last) => done || last.at.elapsed() >= image_interval(s.started.elapsed()),
    };
    if spp == 0 || !due {
        return Ok((None, progress, notice));
    }
    let (w, h) = s.size;
    let img = s.live.image().map_err(e)?;
    let mut mean = mean_rows(&img.sum, w, spp, rows);
    if !job.background {
        let (scene, cam) = (&s.scene, job.camera.camera());
        let mask = s.mask.get_or_insert_with(|| coverage(scene, &cam, w, h));
        for (p, hit) in mean.iter_mut().zip(mask.iter()) {
            if !hit {
                *p = [0.0; 3];
            }
        }
    }
    let mut rgba = Vec::new();
    tonemap(&mean, job.exposure, job.tonemap, &mut rgba);
    s.images += 1;
    s.last_image = Some(Shown {
        at: Instant::now(),
        job: received,
        spp,
        rows,
    });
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
            pipeline,
        }),
        progress,
        notice,
    ))
}

fn worker(mut link: WorkerLink, adapter: wgpu::Adapter, gate: CompileGate) {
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
                apply(&d.ctx, &adapter, &gate, &mut state, &job)?;
                let s = state.as_mut().expect("applied above");
                step(s, &job, received)
            });
            let full_lost = state.as_ref().and_then(|s| {
                s.full_lost
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .take()
            });
            if let Some(reason) = full_lost {
                // The compile device was lost: a new LiveRender (both devices), same job.
                state = None;
                if !link.send(Msg::DeviceLost(reason)) {
                    return;
                }
                pending = Some(job);
                continue 'jobs;
            }
            if link.recover() {
                // Lost: the pipelines and buffers went with the device; same job, new device.
                state = None;
                pending = Some(job);
                continue 'jobs;
            }
            let progress = match result {
                Ok((image, progress, notice)) => {
                    if let Some(n) = notice
                        && !link.send(Msg::Notice(n))
                    {
                        return;
                    }
                    if let Some(i) = image
                        && !link.send(Msg::Image(i))
                    {
                        return;
                    }
                    progress
                }
                Err(e) => {
                    state = None;
                    if !link.send(Msg::Error(e)) {
                        return;
                    }
                    continue 'jobs;
                }
            };
            let next = match progress {
                Progress::Sampling => latest(&link.rx, &mut received),
                Progress::AwaitingSwap => latest_within(&link.rx, &mut received, SWAP_POLL),
                Progress::Finished => continue 'jobs,
            };
            match next {
                // A new job updates the render; a stop abandons this one.
                Ok(Some(Some(next))) => {
                    pending = Some(next);
                    continue 'jobs;
                }
                Ok(Some(None)) => continue 'jobs,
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
