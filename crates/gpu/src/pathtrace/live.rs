//! A live progressive render for an interactive viewport: the first image within a couple of
//! seconds of a cold start, the scene's specialised pipeline swapped in when it is ready.
//!
//! ## Why two devices
//! lavapipe compiles a compute pipeline (LLVM, 83% of a cold start) at its *first dispatch*,
//! on the device's queue: while the queue compiles the specialised megakernel (4–6 s CPU for a
//! multi-kind scene), every other submission to that device waits behind it. Measured with a
//! worker thread warming the showcase pipeline while the main thread dispatched 64×64 slices
//! on the same device: one slice took 8.1 s. With the compile on a second device the slices
//! kept running at 5–28 ms throughout (docs/PERFORMANCE-render.md "Cold start: the preview").
//! So [`LiveRender`] holds two [`GpuContext`]s:
//!
//! - the *preview* device: the scene uploaded with every material replaced by its Lambert
//!   stand-in ([`super::preview`]) and no textures, rendered by the diffuse-only kernel
//!   (the cheapest to compile), always warm;
//! - the *full* device: the scene as it is, its specialised pipelines ([`PathTracer::for_scene`]'s
//!   compile, cached per specialisation), compiled and warmed on a worker thread.
//!
//! [`LiveRender::advance`] renders with the full pipeline once it is ready and serves the
//! current materials, else with the preview; the swap starts a fresh accumulation (its
//! [`LiveFrame::generation`] changes). A material edit never recompiles when the current
//! pipeline serves the edited scene (a parameter change: colour, roughness, IOR, …); an edit
//! that changes the scene's set of kinds or modes shows the preview at once and compiles the
//! new specialisation in the background (or takes it from the cache). The scene's buffers
//! exist on both devices (twice the scene's GPU bytes).
//!
//! A viewport keeps one `LiveRender` for its whole life: [`LiveRender::set_scene`] (another
//! object or environment) and [`LiveRender::resize`] keep both devices and every compiled
//! pipeline, so they cost an upload, not a compile, when the specialisation is one seen
//! before. [`LiveRender::with_device_factory`] lets the caller make the full device (the
//! editor's on the window's adapter, with its loss recorded).
//!
//! What the full pipeline accumulates is exactly [`ProgressiveRender`]'s (so, after n sweeps,
//! `PathTracer::render` with `Budget::Samples(n)`, bit for bit).

use super::gpu_scene::{GpuScene, KernelSpec};
use super::image::RenderImage;
use super::progressive::{FrameStats, ProgressiveRender};
use super::renderer::{NonFinite, PathTracer, RenderSettings};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::textures::TextureUsage;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_scene::{Camera, Scene};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// A pipeline's identity: its specialisation and the texture paths compiled in.
type Key = (KernelSpec, TextureUsage);

/// Makes the full device; called on the compile thread, once per [`LiveRender`].
pub type DeviceFactory = Arc<dyn Fn() -> Result<GpuContext, GpuError> + Send + Sync>;

/// What one [`LiveRender::advance`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveFrame {
    /// The accumulation's figures (spp, slices, Msamples/s, …).
    pub frame: FrameStats,
    /// True when this frame was rendered by the preview pipeline.
    pub preview: bool,
    /// True while a specialised pipeline compiles in the background.
    pub compiling: bool,
    /// Changes on every restart of the displayed accumulation (edit, camera, swap).
    pub generation: u64,
}

/// The full device: the scene as it is and its specialised pipelines.
struct Full {
    ctx: GpuContext,
    scene: GpuScene,
    /// Which [`LiveRender::set_scene`] call `scene` is the upload of (0: the first scene).
    epoch: u64,
    /// Compiled pipelines (a few at most: one per set of kinds the edits went through).
    tracers: Vec<(Key, PathTracer)>,
    /// The accumulation and the index in `tracers` of the pipeline it renders with.
    view: Option<(usize, ProgressiveRender)>,
    /// Image size of `view`.
    view_size: (u32, u32),
}

impl Full {
    /// The pipeline that serves the scene as it is now.
    fn key(&self) -> Key {
        (self.scene.spec, self.scene.textures.usage)
    }

    /// True when the current accumulation's pipeline serves the current scene.
    fn serving(&self) -> bool {
        self.view
            .as_ref()
            .is_some_and(|(i, _)| self.tracers[*i].1.serves_scene(&self.scene))
    }

    /// Makes the accumulation use the pipeline of [`Self::key`] if it is compiled (a bind and
    /// one warm dispatch, no compile); false when it is not.
    fn bind_cached(&mut self, settings: &RenderSettings, cam: &Camera) -> Result<bool, GpuError> {
        let key = self.key();
        let Some(i) = self.tracers.iter().position(|(k, _)| *k == key) else {
            return Ok(false);
        };
        self.scene.camera = *cam;
        let view = ProgressiveRender::new(&self.ctx, &self.tracers[i].1, &self.scene, settings)?;
        self.view = Some((i, view));
        self.view_size = (settings.width, settings.height);
        Ok(true)
    }
}

/// The full side's state.
enum Background {
    /// Ready (its accumulation may be absent when the pipeline is not compiled yet).
    Idle(Box<Full>),
    /// A worker thread compiles and warms a pipeline.
    Compiling(JoinHandle<Result<Box<Full>, GpuError>>),
    /// The background compile failed (message); the preview goes on.
    Failed(String),
}

/// What a background compile works on.
struct CompileJob {
    scene: Arc<Scene>,
    /// The scene's [`Full::epoch`].
    epoch: u64,
    materials: Vec<GpuMaterial>,
    settings: RenderSettings,
    cam: Camera,
}

/// Compiles and warms, on a worker thread, the pipeline serving `job.materials`; creates the
/// full device (`factory`) and uploads the scene first when `full` is `None`, uploads it again
/// when `full` holds an older scene ([`LiveRender::set_scene`]).
fn spawn_compile(
    full: Option<Box<Full>>,
    factory: DeviceFactory,
    job: CompileJob,
) -> Result<JoinHandle<Result<Box<Full>, GpuError>>, GpuError> {
    std::thread::Builder::new()
        .name("specula-pipeline".into())
        .spawn(move || {
            let mut full = match full {
                Some(f) => f,
                None => {
                    let ctx = factory()?;
                    let gpu = GpuScene::new(&ctx, &job.scene)?;
                    Box::new(Full {
                        ctx,
                        scene: gpu,
                        epoch: job.epoch,
                        tracers: Vec::new(),
                        view: None,
                        view_size: (0, 0),
                    })
                }
            };
            if full.epoch != job.epoch {
                // Another scene: the old accumulation and buffers go before the new upload.
                full.view = None;
                full.scene = GpuScene::new(&full.ctx, &job.scene)?;
                full.epoch = job.epoch;
            }
            full.scene.replace_materials(&full.ctx, &job.materials)?;
            let key = full.key();
            if !full.tracers.iter().any(|(k, _)| *k == key) {
                let tracer = PathTracer::compile(&full.ctx, key.0, key.1)?;
                full.tracers.push((key, tracer));
            }
            // Binding dispatches once: lavapipe compiles the pipeline there.
            full.bind_cached(&job.settings, &job.cam)?;
            Ok(full)
        })
        .map_err(|e| GpuError::Background(format!("starting the compile thread: {e}")))
}

/// A progressive render that shows the preview pipeline's image until the scene's own
/// pipeline is compiled (module doc).
pub struct LiveRender {
    preview_ctx: GpuContext,
    preview_scene: GpuScene,
    preview_tracer: PathTracer,
    preview_view: ProgressiveRender,
    background: Background,
    /// The scene as given (kept for the full device's upload).
    scene: Arc<Scene>,
    /// The full materials as edited.
    materials: Vec<GpuMaterial>,
    camera: Camera,
    settings: RenderSettings,
    /// True when the last frame came from the full pipeline.
    showing_full: bool,
    generation: u64,
    /// Pipelines compiled so far by the background (a material parameter edit adds none).
    compiles: u32,
    /// Incremented by every [`Self::set_scene`] (the full side re-uploads when its
    /// [`Full::epoch`] differs).
    epoch: u64,
    factory: DeviceFactory,
}

impl LiveRender {
    /// Starts the background compile of `scene`'s pipeline, then uploads the preview scene to
    /// `ctx` and compiles the preview pipeline there (returns when the preview can render).
    /// The budget field of `settings` is ignored, as by [`ProgressiveRender`].
    pub fn new(
        ctx: GpuContext,
        scene: Arc<Scene>,
        settings: &RenderSettings,
    ) -> Result<Self, GpuError> {
        Self::with_device_factory(ctx, scene, settings, Arc::new(GpuContext::new))
    }

    /// As [`Self::new`], the full device made by `factory` (on the compile thread) instead of
    /// [`GpuContext::new`].
    pub fn with_device_factory(
        ctx: GpuContext,
        scene: Arc<Scene>,
        settings: &RenderSettings,
        factory: DeviceFactory,
    ) -> Result<Self, GpuError> {
        let (materials, _) = super::gpu_scene::pack_materials(&scene);
        let camera = scene.camera;
        let handle = spawn_compile(
            None,
            Arc::clone(&factory),
            CompileJob {
                scene: Arc::clone(&scene),
                epoch: 0,
                materials: materials.clone(),
                settings: *settings,
                cam: camera,
            },
        )?;
        let preview_scene = GpuScene::preview(&ctx, &scene)?;
        let preview_tracer = PathTracer::for_scene(&ctx, &preview_scene)?;
        let preview_view = ProgressiveRender::new(&ctx, &preview_tracer, &preview_scene, settings)?;
        Ok(Self {
            preview_ctx: ctx,
            preview_scene,
            preview_tracer,
            preview_view,
            background: Background::Compiling(handle),
            scene,
            materials,
            camera,
            settings: *settings,
            showing_full: false,
            generation: 0,
            compiles: 1,
            epoch: 0,
            factory,
        })
    }

    /// Takes a finished background compile: the full pipeline is shown when it serves the
    /// current scene, materials and size; otherwise the next compile starts. [`Self::advance`]
    /// calls it first; a caller that stopped advancing (its samples are done) calls it to
    /// learn whether the preview gave way ([`Self::is_preview`]).
    pub fn poll(&mut self) -> Result<(), GpuError> {
        let Background::Compiling(handle) = &self.background else {
            return Ok(());
        };
        if !handle.is_finished() {
            return Ok(());
        }
        let Background::Compiling(handle) =
            std::mem::replace(&mut self.background, Background::Failed(String::new()))
        else {
            unreachable!("matched above");
        };
        let mut full = match handle.join() {
            Ok(Ok(full)) => full,
            Ok(Err(e)) => {
                self.background = Background::Failed(e.to_string());
                return Ok(());
            }
            Err(_) => {
                self.background = Background::Failed("the compile thread panicked".into());
                return Ok(());
            }
        };
        if full.epoch != self.epoch {
            // The scene changed while it compiled: upload it and compile for it.
            return self.start_compile(Some(full));
        }
        // Edits made while it compiled.
        full.scene.replace_materials(&full.ctx, &self.materials)?;
        let size = (self.settings.width, self.settings.height);
        if (full.serving() && full.view_size == size)
            || full.bind_cached(&self.settings, &self.camera)?
        {
            if let Some((_, view)) = &mut full.view {
                view.set_camera(&full.ctx, &self.camera);
            }
            self.background = Background::Idle(full);
            self.showing_full = true;
            self.generation += 1;
        } else {
            self.start_compile(Some(full))?;
        }
        Ok(())
    }

    /// Compiles the full pipeline on a worker: on `full`'s device, or on a new device from the
    /// factory when there is none (`None`: the previous one failed).
    fn start_compile(&mut self, full: Option<Box<Full>>) -> Result<(), GpuError> {
        self.background = Background::Compiling(spawn_compile(
            full,
            Arc::clone(&self.factory),
            CompileJob {
                scene: Arc::clone(&self.scene),
                epoch: self.epoch,
                materials: self.materials.clone(),
                settings: self.settings,
                cam: self.camera,
            },
        )?);
        self.compiles += 1;
        Ok(())
    }

    /// Runs slices for about `budget` (as [`ProgressiveRender::advance`]) with the full
    /// pipeline when it is ready, else with the preview.
    pub fn advance(&mut self, budget: Duration) -> Result<LiveFrame, GpuError> {
        self.poll()?;
        let frame = match (&mut self.background, self.showing_full) {
            (Background::Idle(full), true) if full.view.is_some() => {
                let Full {
                    ctx, tracers, view, ..
                } = full.as_mut();
                match view {
                    Some((i, view)) => view.advance(ctx, &tracers[*i].1, budget)?,
                    None => unreachable!("checked by the guard"),
                }
            }
            _ => {
                self.showing_full = false;
                self.preview_view
                    .advance(&self.preview_ctx, &self.preview_tracer, budget)?
            }
        };
        Ok(LiveFrame {
            frame,
            preview: !self.showing_full,
            compiling: self.is_compiling(),
            generation: self.generation,
        })
    }

    /// True while a pipeline compiles in the background.
    pub fn is_compiling(&self) -> bool {
        matches!(self.background, Background::Compiling(_))
    }

    /// True when the next frame comes from the preview pipeline.
    pub fn is_preview(&self) -> bool {
        !self.showing_full
    }

    /// The background compile's error, if it failed (the preview goes on).
    pub fn background_error(&self) -> Option<&str> {
        match &self.background {
            Background::Failed(e) => Some(e),
            _ => None,
        }
    }

    /// Changes on every restart of the displayed accumulation (as [`LiveFrame::generation`]).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Pipelines the background has compiled or is compiling (a parameter edit adds none; a
    /// [`Self::set_scene`] counts one, compiled or taken from the cache).
    pub fn compiles(&self) -> u32 {
        self.compiles
    }

    /// The full specialisation the scene needs now.
    pub fn spec(&self) -> KernelSpec {
        KernelSpec::for_materials(&self.materials)
    }

    /// Moves the camera; both accumulations restart.
    pub fn set_camera(&mut self, cam: &Camera) {
        self.camera = *cam;
        self.preview_view.set_camera(&self.preview_ctx, cam);
        if let Background::Idle(full) = &mut self.background
            && let Some((_, view)) = &mut full.view
        {
            view.set_camera(&full.ctx, cam);
        }
        self.generation += 1;
    }

    /// Replaces material `index` and restarts. Never recompiles when the pipeline in use
    /// serves the edited scene; otherwise the preview (edited too) is shown until the
    /// pipeline for the new set of kinds is ready (from the cache or compiled now).
    pub fn set_material(&mut self, index: u32, material: &GpuMaterial) -> Result<(), GpuError> {
        let i = index as usize;
        if i >= self.materials.len() {
            return Err(GpuError::InvalidInput(format!(
                "material {index} of {}",
                self.materials.len()
            )));
        }
        let stand_in = super::preview::preview_material(material);
        self.preview_view.set_material(
            &self.preview_ctx,
            &self.preview_tracer,
            &mut self.preview_scene,
            index,
            &stand_in,
        )?;
        self.materials[i] = *material;
        self.generation += 1;
        let Background::Idle(full) = &mut self.background else {
            // Compiling: applied when it finishes. Failed: the preview goes on.
            return Ok(());
        };
        full.scene.replace_materials(&full.ctx, &self.materials)?;
        if full.serving() {
            if let Some((_, view)) = &mut full.view {
                view.restart(&full.ctx);
            }
            return Ok(());
        }
        if full.bind_cached(&self.settings, &self.camera)? {
            return Ok(());
        }
        self.showing_full = false;
        let Background::Idle(full) =
            std::mem::replace(&mut self.background, Background::Failed(String::new()))
        else {
            unreachable!("matched above");
        };
        self.start_compile(Some(full))
    }

    /// Renders at `width × height` from now on (both accumulations restart; no compile).
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), GpuError> {
        let settings = RenderSettings {
            width,
            height,
            ..self.settings
        };
        self.preview_scene.camera = self.camera;
        let view = ProgressiveRender::new(
            &self.preview_ctx,
            &self.preview_tracer,
            &self.preview_scene,
            &settings,
        )?;
        self.preview_view = view;
        self.settings = settings;
        self.generation += 1;
        if let Background::Idle(full) = &mut self.background
            && full.view.is_some()
        {
            // Idle: its pipeline serves the scene (a bind, no compile). Compiling: `poll`
            // binds at the new size.
            full.bind_cached(&self.settings, &self.camera)?;
        }
        Ok(())
    }

    /// Replaces the scene (another object or environment; its camera becomes the camera):
    /// the preview shows it at once (its pipeline compiled again only when the new preview
    /// scene needs other texture paths), the full device uploads it and binds or compiles its
    /// pipeline in the background (from the cache when seen before).
    pub fn set_scene(&mut self, scene: Arc<Scene>) -> Result<(), GpuError> {
        let preview_scene = GpuScene::preview(&self.preview_ctx, &scene)?;
        if !self.preview_tracer.serves_scene(&preview_scene) {
            self.preview_tracer = PathTracer::for_scene(&self.preview_ctx, &preview_scene)?;
        }
        self.preview_view = ProgressiveRender::new(
            &self.preview_ctx,
            &self.preview_tracer,
            &preview_scene,
            &self.settings,
        )?;
        self.preview_scene = preview_scene;
        self.materials = super::gpu_scene::pack_materials(&scene).0;
        self.camera = scene.camera;
        self.scene = scene;
        self.epoch += 1;
        self.generation += 1;
        self.showing_full = false;
        match std::mem::replace(&mut self.background, Background::Failed(String::new())) {
            Background::Idle(full) => self.start_compile(Some(full)),
            // `poll` sees the older epoch and starts again.
            compiling @ Background::Compiling(_) => {
                self.background = compiling;
                Ok(())
            }
            // The full device failed before: another scene may compile.
            Background::Failed(_) => self.start_compile(None),
        }
    }

    /// The displayed accumulation and its device.
    fn shown(&self) -> (&GpuContext, &ProgressiveRender) {
        if self.showing_full
            && let Background::Idle(full) = &self.background
            && let Some((_, view)) = &full.view
        {
            return (&full.ctx, view);
        }
        (&self.preview_ctx, &self.preview_view)
    }

    /// The displayed accumulation, read back ([`ProgressiveRender::image`]).
    pub fn image(&self) -> Result<RenderImage, GpuError> {
        let (ctx, view) = self.shown();
        view.image(ctx)
    }

    /// Non-finite samples of the displayed accumulation ([`ProgressiveRender::nonfinite`]).
    pub fn nonfinite(&self) -> Result<NonFinite, GpuError> {
        let (ctx, view) = self.shown();
        view.nonfinite(ctx)
    }

    /// Samples per pixel of the displayed accumulation.
    pub fn spp(&self) -> u32 {
        self.shown().1.spp()
    }

    /// Rows of the displayed accumulation's sweep in progress that hold one sample more
    /// ([`ProgressiveRender::rows_ahead`]).
    pub fn rows_ahead(&self) -> u32 {
        self.shown().1.rows_ahead()
    }
}

impl Drop for LiveRender {
    /// Waits for a background compile to end, so that no thread still holds the full device
    /// when the owner goes on (a Vulkan device torn down while the process exits can
    /// deadlock lavapipe: `crates/editor`'s `WorkerViewport` drop).
    fn drop(&mut self) {
        if let Background::Compiling(handle) =
            std::mem::replace(&mut self.background, Background::Failed(String::new()))
        {
            let _ = handle.join();
        }
    }
}
