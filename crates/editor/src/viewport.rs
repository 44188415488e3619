//! The viewport: a [`Viewport`] trait so renderers plug in, the orbit camera, the preview
//! scene, and [`WorkerViewport`], a renderer on a worker thread with a device of its own
//! ([`crate::worker_device`]). The renderers are `crate::raster_view` (live raster) and
//! `crate::path_view` (progressive path tracing).

use crate::meshes;
use crate::worker_device::WorkerDevice;
use glam::Vec3;
use specula_brdf::MaterialDesc;
use specula_lighting::tonemap::Tonemap;
use specula_scene::{
    Camera, Environment, MaterialSource, MeshInput, Scene, SceneBuilder, SceneMaterial,
};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::time::Duration;

/// Orbit camera around a target (world +Y up).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct OrbitCamera {
    /// Azimuth around +Y, radians (0 looks from +Z).
    pub yaw: f32,
    /// Elevation, radians, within ±[`PITCH_LIMIT`].
    pub pitch: f32,
    pub distance: f32,
    pub target: [f32; 3],
    /// Vertical field of view, radians.
    pub yfov: f32,
}

/// Elevation limit (keeps the up vector well defined).
pub const PITCH_LIMIT: f32 = 1.5;

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            yaw: 0.0,
            pitch: 0.25,
            distance: 4.8,
            target: [0.0, 0.0, 0.0],
            yfov: 40f32.to_radians(),
        }
    }
}

impl OrbitCamera {
    /// Drag by (dx, dy) pixels: orbit.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.01;
        self.pitch = (self.pitch + dy * 0.01).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Scroll: zoom by a factor (distance stays positive and finite).
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-scroll * 0.002).exp()).clamp(0.05, 1e4);
    }

    /// Pan in the view plane by (dx, dy) pixels of a `height`-pixel view.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let cam = self.camera();
        let scale = 2.0 * self.distance * (0.5 * self.yfov).tan() / height.max(1.0);
        let t = Vec3::from_array(self.target) - cam.right() * dx * scale + cam.up * dy * scale;
        self.target = t.to_array();
    }

    /// Frames a bounding box (F).
    pub fn frame(&mut self, min: Vec3, max: Vec3) {
        let c = (min + max) * 0.5;
        let r = ((max - min).length() * 0.5).max(1e-3);
        self.target = c.to_array();
        self.distance = 1.15 * r / (0.5 * self.yfov).sin();
    }

    /// The orbit camera at `camera`'s eye, looking the same way, orbiting the point of the
    /// view ray nearest to `pivot` (world +Y up; a rolled camera loses its roll).
    pub fn from_camera(camera: &Camera, pivot: Vec3) -> Self {
        let f = camera.forward.try_normalize().unwrap_or(Vec3::NEG_Z);
        let distance = (pivot - camera.position).dot(f).max(0.05);
        let back = -f;
        Self {
            yaw: back.x.atan2(back.z),
            pitch: back
                .y
                .clamp(-1.0, 1.0)
                .asin()
                .clamp(-PITCH_LIMIT, PITCH_LIMIT),
            distance,
            target: (camera.position + f * distance).to_array(),
            yfov: camera.yfov,
        }
    }

    pub fn eye(&self) -> Vec3 {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Vec3::from_array(self.target) + dir * self.distance
    }

    pub fn camera(&self) -> Camera {
        Camera::look_at(
            self.eye(),
            Vec3::from_array(self.target),
            Vec3::Y,
            self.yfov,
        )
    }
}

/// The object the material is shown on.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum PreviewObject {
    /// A unit sphere on a grey floor.
    #[default]
    Sphere,
    /// The material ball ([`meshes::material_ball`]) on a grey floor.
    MaterialBall,
    /// A square of the material (grazing views show the microfacet highlights' shape).
    Plane,
    /// Every material of the glTF replaced by the edited one.
    Gltf(PathBuf),
}

/// The display curve (the rasterizer's display pass and the path tracer's CPU tonemap both
/// apply `specula_lighting::tonemap`'s definition).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ToneChoice {
    /// Hill's ACES fit.
    #[default]
    Filmic,
    /// Clamp only.
    Clamp,
}

impl From<ToneChoice> for Tonemap {
    fn from(t: ToneChoice) -> Self {
        match t {
            ToneChoice::Filmic => Tonemap::Filmic,
            ToneChoice::Clamp => Tonemap::Clamp,
        }
    }
}

/// The environment lighting the preview.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum EnvChoice {
    /// The project's generated sky (`assets/sky.hdr`).
    #[default]
    Sky,
    /// Uniform white (a furnace: a lossless material disappears).
    White,
    /// An .exr/.hdr the user opened.
    File(PathBuf),
}

/// The bundled sky.
pub fn sky_path() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sky.hdr"))
}

/// What a viewport renders.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewJob {
    pub material: MaterialDesc,
    pub camera: OrbitCamera,
    pub object: PreviewObject,
    pub env: EnvChoice,
    pub width: u32,
    pub height: u32,
    pub exposure: f32,
    pub tonemap: ToneChoice,
    /// Draw the environment behind the object (off: black where a camera ray through the
    /// pixel's centre misses the scene, in both renderers).
    pub background: bool,
    /// Stop after this many samples per pixel.
    pub max_spp: u32,
    /// Also deliver the linear radiance (for the raster-vs-path-traced error).
    pub linear: bool,
    /// The camera or the material is changing (a drag, a run of edits): the raster draws
    /// its cheap interactive frame ([`crate::raster_view`]); the path tracer ignores it.
    pub interactive: bool,
}

impl ViewJob {
    /// Do both jobs show the same view (every field but [`Self::interactive`], which changes
    /// only how the raster draws it)? An image of either then shows the pixels of the other's
    /// material and camera.
    pub fn same_view(&self, other: &ViewJob) -> bool {
        let mut a = self.clone();
        a.interactive = other.interactive;
        a == *other
    }
}

impl Default for ViewJob {
    fn default() -> Self {
        Self {
            material: MaterialDesc::default(),
            camera: OrbitCamera::default(),
            object: PreviewObject::Sphere,
            env: EnvChoice::Sky,
            width: 64,
            height: 64,
            exposure: 0.0,
            tonemap: ToneChoice::Filmic,
            background: true,
            max_spp: 4096,
            linear: false,
            interactive: false,
        }
    }
}

/// Pixels of a viewport image: sRGB-encoded RGBA8, row-major (read back by the worker from
/// its own device, uploaded by the UI thread into the pane's egui texture).
pub type ViewPixels = Vec<u8>;

/// The latest image of a viewport.
pub struct ViewImage {
    pub width: u32,
    pub height: u32,
    pub pixels: ViewPixels,
    /// Linear radiance, row-major, when the job asked for it.
    pub linear: Option<Arc<Vec<[f32; 3]>>>,
    pub spp: u32,
    /// Sampling time since the job started.
    pub elapsed: Duration,
    /// Millions of pixel samples per second over the job so far.
    pub msamples_per_s: f64,
    /// Slices (path tracer) or frames (raster) delivered since the job started.
    pub slices: u32,
    /// Jobs the worker had received when it rendered this image (compare with the number of
    /// `restart` calls to tell whether the image shows the newest job).
    pub job: u64,
    /// Which pipeline drew it.
    pub pipeline: Pipeline,
}

/// Which pipeline drew a viewport image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Pipeline {
    /// The renderer's own: the rasterizer's, or the path tracer's kernel specialised to the
    /// scene's materials.
    #[default]
    Final,
    /// The path tracer's preview (every material drawn as its Lambert stand-in,
    /// `specula_gpu::pathtrace::preview`) while the specialised kernel compiles.
    Preview,
    /// The preview, because the specialised kernel failed to compile (a notice says why).
    PreviewOnly,
}

/// A renderer behind the viewport.
pub trait Viewport {
    /// Short name for the UI.
    fn name(&self) -> &'static str;
    /// Starts rendering `job`, abandoning the current one.
    fn restart(&mut self, job: ViewJob);
    /// Stops rendering (the pane is hidden); the next `restart` resumes.
    fn stop(&mut self);
    /// The newest image, if one arrived since the last call.
    fn poll(&mut self) -> Option<ViewImage>;
    /// The last error, if the renderer failed.
    fn error(&self) -> Option<&str>;
    /// Device losses the renderer recovered from since the last call (one line each).
    fn take_notices(&mut self) -> Vec<String>;
    /// Fault injection: destroys the renderer's device at its next GPU work (the next frame or
    /// slice), as a driver reset would; the renderer must report it and recover.
    fn lose_device(&mut self);
}

/// Name of the scene materials that show the edited material.
pub const EDITED: &str = "edited";

/// Indices of the materials that show the edited one.
pub fn edited_materials(scene: &Scene) -> Vec<usize> {
    scene
        .materials
        .iter()
        .enumerate()
        .filter(|(_, m)| m.name == EDITED)
        .map(|(i, _)| i)
        .collect()
}

/// The environment of a job.
pub fn load_env(env: &EnvChoice) -> Result<Environment, String> {
    Ok(match env {
        EnvChoice::Sky => {
            Environment::load(sky_path()).unwrap_or_else(|_| Environment::constant([1.0; 3]))
        }
        EnvChoice::White => Environment::constant([1.0; 3]),
        EnvChoice::File(p) => Environment::load(p).map_err(|e| e.to_string())?,
    })
}

/// Builds the preview scene of a job: the object (materials named [`EDITED`] show the edited
/// material) under the job's environment, seen by the job's camera.
pub fn build_scene(job: &ViewJob) -> Result<Scene, String> {
    let env = load_env(&job.env)?;
    let builtin = |name: &str| {
        let mut b = SceneBuilder::new(name);
        let m = b.add_material(SceneMaterial::plain(
            EDITED,
            job.material.clone(),
            MaterialSource::Extras,
        ));
        let grey = b.add_material(SceneMaterial::plain(
            "floor",
            MaterialDesc {
                reflectance: Some([0.35; 3]),
                ..MaterialDesc::default()
            },
            MaterialSource::Extras,
        ));
        (b, m, grey)
    };
    let floor = |material: u32| {
        let (y, s) = (-1.0, 6.0);
        MeshInput {
            positions: vec![[-s, y, -s], [s, y, -s], [s, y, s], [-s, y, s]],
            normals: Some(vec![[0.0, 1.0, 0.0]; 4]),
            indices: vec![[0, 2, 1], [0, 3, 2]],
            material,
            ..Default::default()
        }
    };
    let mut scene = match &job.object {
        PreviewObject::Sphere => {
            let (mut b, m, grey) = builtin("preview sphere");
            b.add_mesh(meshes::uv_sphere(48, 96, m))?;
            b.add_mesh(floor(grey))?;
            b.environment = env;
            b.build()
        }
        PreviewObject::MaterialBall => {
            let (mut b, m, grey) = builtin("preview material ball");
            for mesh in meshes::material_ball(m, grey) {
                b.add_mesh(mesh)?;
            }
            b.add_mesh(floor(grey))?;
            b.environment = env;
            b.build()
        }
        PreviewObject::Plane => {
            let (mut b, m, _) = builtin("preview plane");
            b.add_mesh(meshes::plane(m))?;
            b.environment = env;
            b.build()
        }
        PreviewObject::Gltf(p) => {
            let mut s = Scene::load(p).map_err(|e| e.to_string())?;
            for m in &mut s.materials {
                m.desc = job.material.clone();
                m.source = MaterialSource::Extras;
                m.name = EDITED.to_string();
            }
            s.environment = env;
            s
        }
    };
    scene.camera = job.camera.camera();
    Ok(scene)
}

/// Linear radiance → sRGB RGBA8 through `specula_gpu::output::to_srgb8` (2^EV exposure, the
/// tonemap curve, sRGB transfer), the same display transform as `specula render` PNGs.
pub fn tonemap(mean: &[[f32; 3]], exposure: f32, curve: ToneChoice, out: &mut Vec<u8>) {
    let display = specula_gpu::output::Display {
        exposure,
        tonemap: curve.into(),
    };
    let rgb = specula_gpu::output::to_srgb8(mean, display);
    out.clear();
    for px in rgb.chunks_exact(3) {
        out.extend_from_slice(px);
        out.push(255);
    }
}

pub(crate) enum Msg {
    Image(ViewImage),
    Error(String),
    /// The device was lost and recreated (the reason).
    DeviceLost(String),
    /// Something the user should know that is not an error of the image (shown once).
    Notice(String),
}

/// A renderer on its own worker thread: jobs go in over a channel, images and errors come
/// back over another; the UI side never waits.
pub struct WorkerViewport {
    name: &'static str,
    /// `None` once dropped (the worker then ends).
    jobs: Option<Sender<Command>>,
    thread: Option<std::thread::JoinHandle<()>>,
    results: Receiver<Msg>,
    error: Option<String>,
    notices: Vec<String>,
    lose: Arc<AtomicBool>,
}

/// What a worker body gets: its commands, where to send results, and the device it renders on.
pub(crate) struct WorkerLink {
    pub rx: Receiver<Command>,
    pub tx: Sender<Msg>,
    pub device: DeviceSlot,
    pub repaint: Box<dyn Fn() + Send>,
}

impl WorkerLink {
    /// Sends `msg` and wakes the UI; false when the UI side is gone.
    pub fn send(&self, msg: Msg) -> bool {
        let ok = self.tx.send(msg).is_ok();
        (self.repaint)();
        ok
    }

    /// After a failed or finished step: when the device was lost, reports it, drops the device
    /// (the next [`DeviceSlot::get`] recreates it) and returns true — the caller drops its
    /// renderers and retries the job. Gives up (false, an error stays shown) after
    /// [`MAX_RECOVERIES`] consecutive losses.
    pub fn recover(&mut self) -> bool {
        let Some(reason) = self.device.take_lost() else {
            self.device.consecutive = 0;
            return false;
        };
        self.device.consecutive += 1;
        if self.device.consecutive > MAX_RECOVERIES {
            self.send(Msg::Error(format!(
                "GPU device lost {MAX_RECOVERIES} times in a row ({reason}); edit to retry"
            )));
            self.device.consecutive = 0;
            return false;
        }
        self.send(Msg::DeviceLost(reason))
    }
}

/// Consecutive device losses a worker recovers from before it stops retrying.
pub const MAX_RECOVERIES: u32 = 3;

/// The worker's device, created on first use and after a loss.
pub(crate) struct DeviceSlot {
    adapter: wgpu::Adapter,
    device: Option<WorkerDevice>,
    lose: Arc<AtomicBool>,
    consecutive: u32,
}

impl DeviceSlot {
    /// The device (created when missing); applies a requested [`Viewport::lose_device`].
    pub fn get(&mut self) -> Result<&WorkerDevice, String> {
        if self.device.is_none() {
            self.device = Some(WorkerDevice::new(&self.adapter)?);
        }
        let d = self.device.as_ref().expect("created above");
        if self.lose.swap(false, Ordering::Relaxed) {
            d.destroy();
        }
        Ok(d)
    }

    /// The reason the device is unusable, dropping it.
    fn take_lost(&mut self) -> Option<String> {
        let reason = self.device.as_ref()?.lost()?;
        self.device = None;
        Some(reason)
    }
}

impl WorkerViewport {
    /// Spawns `body(link)` on a thread called `thread`, rendering on a device of its own
    /// requested from `adapter` ([`WorkerDevice`]). `repaint` is called when a message is
    /// ready (e.g. `egui::Context::request_repaint`).
    pub(crate) fn spawn(
        name: &'static str,
        thread: &str,
        adapter: wgpu::Adapter,
        repaint: impl Fn() + Send + 'static,
        body: impl FnOnce(WorkerLink) + Send + 'static,
    ) -> Self {
        let (jobs, job_rx) = channel::<Command>();
        let (tx, results) = channel();
        let lose = Arc::new(AtomicBool::new(false));
        let link = WorkerLink {
            rx: job_rx,
            tx,
            device: DeviceSlot {
                adapter,
                device: None,
                lose: lose.clone(),
                consecutive: 0,
            },
            repaint: Box::new(repaint),
        };
        let thread = std::thread::Builder::new()
            .name(thread.into())
            .spawn(move || {
                crate::worker_device::lower_thread_priority();
                body(link)
            })
            .expect("spawning a viewport worker thread");
        Self {
            name,
            jobs: Some(jobs),
            thread: Some(thread),
            results,
            error: None,
            notices: Vec::new(),
            lose,
        }
    }
}

impl Viewport for WorkerViewport {
    fn name(&self) -> &'static str {
        self.name
    }

    fn restart(&mut self, job: ViewJob) {
        self.error = None;
        if let Some(j) = &self.jobs {
            let _ = j.send(Some(job));
        }
    }

    fn stop(&mut self) {
        if let Some(j) = &self.jobs {
            let _ = j.send(None);
        }
    }

    fn poll(&mut self) -> Option<ViewImage> {
        let mut newest = None;
        while let Ok(m) = self.results.try_recv() {
            match m {
                Msg::Image(i) => {
                    self.error = None;
                    newest = Some(i);
                }
                Msg::Error(e) => self.error = Some(e),
                Msg::DeviceLost(r) => self.notices.push(format!(
                    "{}: GPU device lost ({r}); recreated the device and the renderer",
                    self.name
                )),
                Msg::Notice(n) => self.notices.push(format!("{}: {n}", self.name)),
            }
        }
        newest
    }

    fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    fn take_notices(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notices)
    }

    fn lose_device(&mut self) {
        self.lose.store(true, Ordering::Relaxed);
    }
}

/// Longest wait for a worker to end when its viewport is dropped.
pub const WORKER_EXIT_WAIT: Duration = Duration::from_secs(10);

impl Drop for WorkerViewport {
    /// Ends the worker and waits (up to [`WORKER_EXIT_WAIT`]: the end of its current frame or
    /// compile) until it has released its device. A worker still tearing down its Vulkan
    /// device while the process runs its exit handlers deadlocks inside lavapipe (seen: the
    /// worker in `vkDestroyInstance`, the main thread joining lavapipe's threads in `exit`).
    fn drop(&mut self) {
        self.jobs = None;
        let Some(t) = self.thread.take() else {
            return;
        };
        let start = std::time::Instant::now();
        while !t.is_finished() && start.elapsed() < WORKER_EXIT_WAIT {
            std::thread::sleep(Duration::from_millis(5));
        }
        if t.is_finished() {
            let _ = t.join();
        }
    }
}

/// What the UI sends a worker: a job to render, or `None` = stop.
pub(crate) type Command = Option<ViewJob>;

/// Takes the newest of the queued commands without waiting (`Ok(None)`: nothing queued;
/// `Err`: the UI side is gone). `count` counts the jobs received.
pub(crate) fn latest(rx: &Receiver<Command>, count: &mut u64) -> Result<Option<Command>, ()> {
    let mut newest = None;
    loop {
        match rx.try_recv() {
            Ok(c) => {
                *count += u64::from(c.is_some());
                newest = Some(c);
            }
            Err(TryRecvError::Empty) => return Ok(newest),
            Err(TryRecvError::Disconnected) => return Err(()),
        }
    }
}

/// As [`latest`], waiting up to `timeout` for a first command.
pub(crate) fn latest_within(
    rx: &Receiver<Command>,
    count: &mut u64,
    timeout: Duration,
) -> Result<Option<Command>, ()> {
    match rx.recv_timeout(timeout) {
        Ok(c) => {
            *count += u64::from(c.is_some());
            Ok(latest(rx, count)?.or(Some(c)))
        }
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Ok(None),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err(()),
    }
}

/// Waits for the next job (skipping stops), then takes any newer one; `None` when the UI
/// side is gone.
pub(crate) fn next_job(rx: &Receiver<Command>, count: &mut u64) -> Option<ViewJob> {
    let mut job = None;
    loop {
        if job.is_none() {
            let c = rx.recv().ok()?;
            *count += u64::from(c.is_some());
            job = c;
        }
        match latest(rx, count) {
            Err(()) => return None,
            Ok(Some(c)) => job = c,
            Ok(None) if job.is_some() => return job,
            Ok(None) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_closed_and_the_scene_builds() {
        let m = meshes::uv_sphere(8, 16, 0);
        // Every vertex is on the unit sphere, normals equal positions.
        for p in &m.positions {
            let l = Vec3::from_array(*p).length();
            assert!((l - 1.0).abs() < 1e-5);
        }
        // 2 triangles per quad, minus the degenerate ones at both poles.
        assert_eq!(m.indices.len(), (2 * 8 * 16 - 2 * 16) as usize);
        let mut job = ViewJob {
            env: EnvChoice::White,
            width: 16,
            height: 16,
            max_spp: 1,
            ..ViewJob::default()
        };
        let s = build_scene(&job).unwrap();
        assert_eq!(s.materials.len(), 2);
        assert_eq!(edited_materials(&s), vec![0]);
        for object in [PreviewObject::MaterialBall, PreviewObject::Plane] {
            job.object = object;
            let s = build_scene(&job).unwrap();
            assert_eq!(edited_materials(&s), vec![0]);
            assert!(s.triangle_count() > 0);
        }
    }

    #[test]
    fn orbit_camera_from_a_camera_reproduces_it() {
        // An orbit camera built from a look-at camera gives back the same eye, view
        // direction and field of view (up to f32 rounding of asin/atan2: 1e-4).
        let c = Camera::look_at(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::Y,
            0.7,
        );
        let o = OrbitCamera::from_camera(&c, Vec3::new(0.0, 0.5, 0.0));
        let back = o.camera();
        assert!((back.position - c.position).length() < 1e-4, "{back:?}");
        assert!((back.forward - c.forward).length() < 1e-4);
        assert_eq!(back.yfov, 0.7);
    }

    #[test]
    fn orbit_camera_stays_finite() {
        let mut c = OrbitCamera::default();
        c.orbit(1e6, 1e6);
        c.zoom(1e9);
        c.pan(10.0, 10.0, 100.0);
        assert!(c.eye().is_finite() && c.pitch.abs() <= PITCH_LIMIT);
        let cam = c.camera();
        assert!(cam.forward.is_finite());
    }

    #[test]
    fn tonemap_maps_black_and_bright() {
        let mut out = Vec::new();
        let mean = [[0.0; 3], [1e9, 1e9, 1e9], [f32::NAN, 0.0, 0.0]];
        tonemap(&mean, 0.0, ToneChoice::Filmic, &mut out);
        assert_eq!(&out[0..4], &[0, 0, 0, 255]);
        assert_eq!(out[4], 255);
        assert_eq!(out[8], 0);
    }
}
