//! The editor application: state, layout, files, history, shortcuts, drag-and-drop, and the
//! viewport plumbing. Panels are small structs with `ui(&mut self, ui, …)` (egui demo style);
//! the persisted state is `#[serde(default)]` and transient fields are `#[serde(skip)]`.

use crate::files::{self, FileKind};
use crate::history::History;
use crate::material_panel::{MaterialPanel, validate};
use crate::plots::PlotsPanel;
use crate::presets::{GROUPS, PRESETS};
use crate::viewport::{
    EnvChoice, OrbitCamera, PathTracedViewport, PreviewObject, ViewImage, ViewJob, Viewport,
};
use eframe::{egui, egui_wgpu};
use egui::{Key, KeyboardShortcut, Modifiers, Ui};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use specula_brdf::MaterialDesc;
use std::path::{Path, PathBuf};

/// A message in the status bar.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    pub text: String,
    pub error: bool,
}

/// `--screenshot` run: save the window after `frames` viewport images, then quit.
#[derive(Clone, Debug)]
pub struct ScreenshotPlan {
    pub path: PathBuf,
    pub frames: u32,
    requested: bool,
    /// Filled by the screenshot callback.
    image: std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<egui::ColorImage>>>>,
    /// UI frames drawn (a fallback when there is no GPU viewport).
    ui_frames: u32,
    /// Scripted edits before the screenshot (`--bench-edits`), see [`EditBench`].
    pub bench: Option<EditBench>,
}

/// A scripted measurement run (for `docs/PERFORMANCE.md`): [`LATENCY_EDITS`] edits each waiting
/// for its first path-traced image (edit-to-pixel latency), then `rapid` edits one per UI frame
/// (the history, plot cache and viewport must keep resident memory flat), with UI frame times.
#[derive(Clone, Debug, Default)]
pub struct EditBench {
    pub rapid: u32,
    done_latency: u32,
    done_rapid: u32,
    pending: Option<std::time::Instant>,
    latencies_ms: Vec<f64>,
    rss_kb: Vec<u64>,
    last_frame: Option<std::time::Instant>,
    frame_ms: Vec<f64>,
    show_ms: Vec<f64>,
}

/// Edits whose edit-to-pixel latency is measured.
pub const LATENCY_EDITS: u32 = 5;

impl EditBench {
    pub fn new(rapid: u32) -> Self {
        Self {
            rapid,
            ..Self::default()
        }
    }

    fn finished(&self) -> bool {
        self.done_latency >= LATENCY_EDITS && self.done_rapid >= self.rapid
    }
}

/// Resident set size of this process in KiB (Linux; `None` elsewhere).
pub fn rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn percentile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.get(((s.len() as f64 - 1.0) * q).round() as usize)
        .copied()
        .unwrap_or(0.0)
}

impl ScreenshotPlan {
    pub fn new(path: PathBuf, frames: u32) -> Self {
        Self {
            path,
            frames: frames.max(1),
            requested: false,
            image: Default::default(),
            ui_frames: 0,
            bench: None,
        }
    }
}

/// The GPU side of the viewport (absent in UI tests and without a wgpu renderer).
struct GpuView {
    renderer: Box<dyn Viewport>,
    render_state: egui_wgpu::RenderState,
    texture: Option<(wgpu::Texture, egui::TextureId)>,
    last_job: Option<ViewJob>,
    last: Option<ViewStats>,
    /// Jobs sent to the renderer.
    sent: u64,
    /// The newest displayed image shows the newest job.
    current: bool,
}

/// Figures of the newest viewport image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewStats {
    pub spp: u32,
    pub msamples_per_s: f64,
    pub seconds: f64,
    pub slices: u32,
}

const SHORTCUT_SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
const SHORTCUT_OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
const SHORTCUT_UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
const SHORTCUT_REDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);

/// The whole editor.
#[derive(Serialize, Deserialize)]
#[serde(default)]
pub struct EditorApp {
    pub material: MaterialDesc,
    pub material_panel: MaterialPanel,
    pub plots: PlotsPanel,
    pub camera: OrbitCamera,
    pub object: PreviewObject,
    pub env: EnvChoice,
    /// Exposure in stops.
    pub exposure: f32,
    /// Render resolution relative to the viewport's pixels.
    pub resolution_scale: f32,
    pub max_spp: u32,
    /// The path the Open / Save buttons use.
    pub file_path: String,
    /// The glTF `Export` writes into, and the material index in it.
    pub export_path: String,
    pub export_index: usize,
    #[serde(skip)]
    pub history: History<MaterialDesc>,
    #[serde(skip)]
    pub status: Option<Status>,
    #[serde(skip)]
    pub screenshot: Option<ScreenshotPlan>,
    /// Write the state to eframe storage on exit (skipped for `--screenshot` runs).
    #[serde(skip)]
    pub no_persist: bool,
    /// Bounds of the preview object (for F = frame).
    #[serde(skip)]
    bounds: Option<(Vec3, Vec3)>,
    #[serde(skip)]
    gpu: Option<GpuView>,
    /// The viewport's rectangle in points, last frame.
    #[serde(skip)]
    pub viewport_rect: Option<egui::Rect>,
}

impl Default for EditorApp {
    fn default() -> Self {
        Self {
            material: MaterialDesc::from_json_str(PRESETS[0].json).unwrap_or_default(),
            material_panel: MaterialPanel::default(),
            plots: PlotsPanel::default(),
            camera: OrbitCamera::default(),
            object: PreviewObject::Sphere,
            env: EnvChoice::Sky,
            exposure: 0.0,
            resolution_scale: 0.5,
            max_spp: 4096,
            file_path: "material.json".into(),
            export_path: "material.gltf".into(),
            export_index: 0,
            history: History::default(),
            status: None,
            screenshot: None,
            no_persist: false,
            bounds: None,
            gpu: None,
            viewport_rect: None,
        }
    }
}

impl EditorApp {
    /// The app as eframe starts it: last state restored from storage, the path-traced
    /// viewport on eframe's wgpu device when there is one.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let mut app: Self = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        if let Some(rs) = cc.wgpu_render_state.clone() {
            app.attach_gpu(rs, cc.egui_ctx.clone());
        }
        app
    }

    /// Starts the path-traced viewport on `rs`'s device.
    pub fn attach_gpu(&mut self, rs: egui_wgpu::RenderState, ctx: egui::Context) {
        let gpu = specula_gpu::GpuContext::from_existing(
            rs.adapter.clone(),
            rs.device.clone(),
            rs.queue.clone(),
        );
        let renderer = PathTracedViewport::new(gpu, move || ctx.request_repaint());
        self.gpu = Some(GpuView {
            renderer: Box::new(renderer),
            render_state: rs,
            texture: None,
            last_job: None,
            last: None,
            sent: 0,
            current: false,
        });
    }

    /// Figures of the newest viewport image.
    pub fn view_stats(&self) -> Option<ViewStats> {
        self.gpu.as_ref().and_then(|g| g.last)
    }

    fn info(&mut self, text: impl Into<String>) {
        self.status = Some(Status {
            text: text.into(),
            error: false,
        });
    }

    fn fail(&mut self, text: impl Into<String>) {
        self.status = Some(Status {
            text: text.into(),
            error: true,
        });
    }

    /// Replaces the material through validation; an accepted change is one undo step (edits
    /// within one drag gesture merge).
    pub fn set_material(&mut self, candidate: MaterialDesc, gesture: Option<u64>) -> bool {
        if candidate == self.material {
            return false;
        }
        match validate(&candidate) {
            Ok(v) => {
                let before = std::mem::replace(&mut self.material, v);
                self.history.commit(before, gesture);
                if self.status.as_ref().is_some_and(|s| s.error) {
                    self.status = None;
                }
                true
            }
            Err(e) => {
                self.fail(format!("not applied: {e}"));
                false
            }
        }
    }

    pub fn undo(&mut self) {
        if let Some(prev) = self.history.undo(self.material.clone()) {
            self.material = prev;
        }
    }

    pub fn redo(&mut self) {
        if let Some(next) = self.history.redo(self.material.clone()) {
            self.material = next;
        }
    }

    /// Opens a material, scene or environment by extension. On failure the error is shown and
    /// nothing else changes.
    pub fn open_path(&mut self, path: &Path) {
        let result = (|| -> Result<String, String> {
            match FileKind::of(path).map_err(|e| e.to_string())? {
                FileKind::Material => {
                    let d = files::load_material(path).map_err(|e| e.to_string())?;
                    if d != self.material {
                        let before = std::mem::replace(&mut self.material, d);
                        self.history.commit(before, None);
                    }
                    self.file_path = path.display().to_string();
                    Ok(format!("opened {}", path.display()))
                }
                FileKind::Scene => {
                    let s = specula_scene::Scene::load(path).map_err(|e| e.to_string())?;
                    self.bounds = Some(s.bounds());
                    self.object = PreviewObject::Gltf(path.to_path_buf());
                    self.export_path = path.display().to_string();
                    self.frame_object();
                    Ok(format!(
                        "scene {} ({} triangles; every material shows the edited one)",
                        path.display(),
                        s.triangle_count()
                    ))
                }
                FileKind::Environment => {
                    specula_scene::Environment::load(path).map_err(|e| e.to_string())?;
                    self.env = EnvChoice::File(path.to_path_buf());
                    Ok(format!("environment {}", path.display()))
                }
            }
        })();
        match result {
            Ok(msg) => self.info(msg),
            Err(e) => self.fail(format!("could not open: {e}")),
        }
    }

    /// Saves the material to `file_path` (atomic).
    pub fn save(&mut self) {
        let p = PathBuf::from(&self.file_path);
        match files::save_material(&p, &self.material) {
            Ok(()) => self.info(format!("saved {}", p.display())),
            Err(e) => self.fail(format!("could not save: {e}")),
        }
    }

    /// Writes the material into `export_path`'s material `export_index`.
    pub fn export_gltf(&mut self) {
        let p = PathBuf::from(&self.export_path);
        match files::export_into_gltf(&p, self.export_index, &self.material) {
            Ok(()) => self.info(format!(
                "exported into {} materials[{}].extras.brdf",
                p.display(),
                self.export_index
            )),
            Err(e) => self.fail(format!("could not export: {e}")),
        }
    }

    /// F: frame the preview object.
    pub fn frame_object(&mut self) {
        let (min, max) = match (&self.object, self.bounds) {
            (PreviewObject::Gltf(_), Some(b)) => b,
            _ => (Vec3::splat(-1.0), Vec3::splat(1.0)),
        };
        self.camera.frame(min, max);
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let (save, open, undo, redo) = ctx.input_mut(|i| {
            (
                i.consume_shortcut(&SHORTCUT_SAVE),
                i.consume_shortcut(&SHORTCUT_OPEN),
                i.consume_shortcut(&SHORTCUT_UNDO),
                i.consume_shortcut(&SHORTCUT_REDO),
            )
        });
        if save {
            self.save();
        }
        if open {
            let p = PathBuf::from(&self.file_path);
            self.open_path(&p);
        }
        if undo {
            self.undo();
        }
        if redo {
            self.redo();
        }
        // F frames unless a text field has the keyboard.
        if !ctx.egui_wants_keyboard_input() && ctx.input(|i| i.key_pressed(Key::F)) {
            self.frame_object();
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        for p in dropped {
            self.open_path(&p);
        }
    }

    fn menu_bar(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open (Ctrl+O)").clicked() {
                    let p = PathBuf::from(&self.file_path);
                    self.open_path(&p);
                    ui.close();
                }
                if ui.button("Save (Ctrl+S)").clicked() {
                    self.save();
                    ui.close();
                }
                if ui.button("Export into glTF").clicked() {
                    self.export_gltf();
                    ui.close();
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add_enabled(self.history.can_undo(), egui::Button::new("Undo (Ctrl+Z)"))
                    .clicked()
                {
                    self.undo();
                }
                if ui
                    .add_enabled(self.history.can_redo(), egui::Button::new("Redo (Ctrl+Y)"))
                    .clicked()
                {
                    self.redo();
                }
            });
            ui.menu_button("Presets", |ui| {
                for group in GROUPS {
                    ui.menu_button(*group, |ui| {
                        for p in PRESETS.iter().filter(|p| p.group == *group) {
                            if ui.button(p.name).clicked() {
                                match p.desc() {
                                    Ok(d) => {
                                        self.set_material(d, None);
                                        self.info(format!("preset {}", p.name));
                                    }
                                    Err(e) => self.fail(format!("preset {}: {e}", p.name)),
                                }
                                ui.close();
                            }
                        }
                    });
                }
            });
            ui.menu_button("View", |ui| {
                ui.label("Object");
                if ui
                    .selectable_label(self.object == PreviewObject::Sphere, "Sphere")
                    .clicked()
                {
                    self.object = PreviewObject::Sphere;
                    self.frame_object();
                }
                ui.separator();
                ui.label("Environment");
                ui.selectable_value(&mut self.env, EnvChoice::Sky, "Sky (generated)");
                ui.selectable_value(&mut self.env, EnvChoice::White, "White furnace");
                ui.separator();
                if ui.button("Frame (F)").clicked() {
                    self.frame_object();
                    ui.close();
                }
            });
        });
    }

    fn file_row(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let l = ui.label("File path");
            ui.add(egui::TextEdit::singleline(&mut self.file_path).desired_width(180.0))
                .labelled_by(l.id);
            if ui.button("Open").clicked() {
                let p = PathBuf::from(&self.file_path);
                self.open_path(&p);
            }
            if ui.button("Save").clicked() {
                self.save();
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("glTF export");
            ui.add(egui::TextEdit::singleline(&mut self.export_path).desired_width(140.0))
                .labelled_by(l.id);
            ui.add(
                egui::DragValue::new(&mut self.export_index)
                    .range(0..=1023)
                    .prefix("#"),
            );
            if ui.button("Export").clicked() {
                self.export_gltf();
            }
        });
        ui.horizontal(|ui| {
            if ui
                .add_enabled(self.history.can_undo(), egui::Button::new("Undo"))
                .clicked()
            {
                self.undo();
            }
            if ui
                .add_enabled(self.history.can_redo(), egui::Button::new("Redo"))
                .clicked()
            {
                self.redo();
            }
        });
    }

    /// The material panel over a candidate copy, applied through validation.
    fn material_ui(&mut self, ui: &mut Ui) {
        let mut candidate = self.material.clone();
        self.material_panel.ui(ui, &mut candidate);
        if candidate != self.material {
            // One drag gesture (pointer held on a widget) = one undo step.
            let gesture = ui.ctx().dragged_id().map(|id| {
                use std::hash::{Hash, Hasher};
                let mut h = std::collections::hash_map::DefaultHasher::new();
                id.hash(&mut h);
                h.finish()
            });
            self.set_material(candidate, gesture);
        }
    }

    fn viewport_ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.add(egui::Slider::new(&mut self.exposure, -8.0..=8.0).text("Exposure (EV)"));
            ui.add(egui::Slider::new(&mut self.resolution_scale, 0.125..=1.0).text("Resolution"));
        });
        let stats = self.view_stats();
        let (rect, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        self.viewport_rect = Some(rect);
        // Camera: left-drag orbits, right/middle-drag or Shift+drag pans, scroll zooms.
        let d = response.drag_delta();
        let pan = response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
            || (response.dragged_by(egui::PointerButton::Primary)
                && ui.input(|i| i.modifiers.shift));
        if pan {
            self.camera.pan(d.x, d.y, rect.height());
        } else if response.dragged_by(egui::PointerButton::Primary) {
            self.camera.orbit(d.x, d.y);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll);
            }
        }
        let ppp = ui.ctx().pixels_per_point();
        let job = ViewJob {
            material: self.material.clone(),
            camera: self.camera,
            object: self.object.clone(),
            env: self.env.clone(),
            width: ((rect.width() * ppp * self.resolution_scale) as u32).max(8),
            height: ((rect.height() * ppp * self.resolution_scale) as u32).max(8),
            exposure: self.exposure,
            max_spp: self.max_spp,
        };
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::from_gray(24));
        let Some(gpu) = self.gpu.as_mut() else {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "no GPU viewport (the wgpu renderer is not running)",
                egui::FontId::proportional(14.0),
                egui::Color32::GRAY,
            );
            return;
        };
        if gpu.last_job.as_ref() != Some(&job) {
            gpu.renderer.restart(job.clone());
            gpu.last_job = Some(job);
            gpu.sent += 1;
            gpu.current = false;
        }
        if let Some(img) = gpu.renderer.poll() {
            upload(gpu, &img);
            gpu.current = img.job == gpu.sent;
            gpu.last = Some(ViewStats {
                spp: img.spp,
                msamples_per_s: img.msamples_per_s,
                seconds: img.elapsed.as_secs_f64(),
                slices: img.slices,
            });
        }
        if let Some((_, id)) = &gpu.texture {
            painter.image(
                *id,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
        }
        let text = match (gpu.renderer.error(), stats) {
            (Some(e), _) => format!("{}: {e}", gpu.renderer.name()),
            (None, Some(s)) => format!(
                "{} · {} spp · {:.2} Msamples/s · {:.1} s",
                gpu.renderer.name(),
                s.spp,
                s.msamples_per_s,
                s.seconds
            ),
            (None, None) => format!("{} · starting…", gpu.renderer.name()),
        };
        painter.text(
            rect.left_top() + egui::vec2(8.0, 8.0),
            egui::Align2::LEFT_TOP,
            text,
            egui::FontId::monospace(12.0),
            egui::Color32::from_gray(230),
        );
    }

    /// Drives `--screenshot`: request the window image once enough viewport images arrived,
    /// save it when it comes back, then close.
    fn screenshot_step(&mut self, ctx: &egui::Context, show_started: std::time::Instant) {
        let Some(plan) = self.screenshot.as_mut() else {
            return;
        };
        plan.ui_frames += 1;
        let mut bench = plan.bench.take();
        if let Some(b) = bench.as_mut() {
            b.show_ms.push(show_started.elapsed().as_secs_f64() * 1e3);
            let now = std::time::Instant::now();
            if let Some(t) = b.last_frame.replace(now) {
                b.frame_ms.push(now.duration_since(t).as_secs_f64() * 1e3);
            }
            let current = self
                .gpu
                .as_ref()
                .is_some_and(|g| g.current && g.last.is_some());
            let mut edit = None;
            if b.done_latency < LATENCY_EDITS {
                match b.pending {
                    Some(t0) if current => {
                        b.latencies_ms.push(t0.elapsed().as_secs_f64() * 1e3);
                        b.pending = None;
                        b.done_latency += 1;
                    }
                    Some(_) => {}
                    None if current || self.gpu.is_none() => {
                        edit = Some(b.done_latency);
                        b.pending = Some(now);
                        if self.gpu.is_none() {
                            b.done_latency += 1;
                            b.pending = None;
                        }
                    }
                    None => {}
                }
            } else if b.done_rapid < b.rapid {
                if b.done_rapid == 0 {
                    b.rss_kb.extend(rss_kb());
                }
                edit = Some(b.done_rapid);
                b.done_rapid += 1;
                if b.done_rapid == b.rapid {
                    b.rss_kb.extend(rss_kb());
                }
            }
            if let Some(i) = edit {
                // Alternate between two widths with a varying third digit: every edit is a
                // real change (a new undo step, new curves, a restarted render).
                let mut m = self.material.clone();
                let a = 0.05 + 0.001 * (i % 200) as f32 + if i % 2 == 0 { 0.2 } else { 0.0 };
                m.alpha = [a, a];
                self.set_material(m, None);
            }
            if !b.finished() {
                // The rapid phase draws one frame per edit; while a latency edit waits, the
                // worker's image wakes the UI (a continuous repaint would take the CPU the
                // path tracer needs on lavapipe).
                if b.done_latency >= LATENCY_EDITS || edit.is_some() || self.gpu.is_none() {
                    ctx.request_repaint();
                }
                if let Some(plan) = self.screenshot.as_mut() {
                    plan.bench = bench;
                }
                return;
            }
        }
        let Some(plan) = self.screenshot.as_mut() else {
            return;
        };
        plan.bench = bench;
        let slices = self
            .gpu
            .as_ref()
            .and_then(|g| g.last)
            .map_or(0, |s| s.slices);
        let gpu_failed = self
            .gpu
            .as_ref()
            .is_some_and(|g| g.renderer.error().is_some());
        let ready = slices >= plan.frames
            || gpu_failed
            || (self.gpu.is_none() && plan.ui_frames >= plan.frames);
        if ready && !plan.requested {
            plan.requested = true;
            let slot = plan.image.clone();
            let repaint = ctx.clone();
            ctx.request_screenshot(move |image| {
                *slot
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(image);
                repaint.request_repaint();
            });
        }
        let shot = plan
            .image
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
        if let Some(image) = shot {
            let path = plan.path.clone();
            let plan_bench = plan.bench.clone();
            let ppp = ctx.pixels_per_point();
            match save_png(&path, &image) {
                Ok(()) => {
                    if let Some(r) = self.viewport_rect {
                        println!(
                            "viewport {} {} {} {}",
                            (r.min.x * ppp).round(),
                            (r.min.y * ppp).round(),
                            (r.width() * ppp).round(),
                            (r.height() * ppp).round()
                        );
                    }
                    if let Some(b) = &plan_bench {
                        println!(
                            "ui frames {} frame_interval_ms mean {:.1} p95 {:.1}",
                            b.frame_ms.len(),
                            mean(&b.frame_ms),
                            percentile(&b.frame_ms, 0.95)
                        );
                        println!(
                            "ui show_cpu_ms mean {:.2} p95 {:.2}",
                            mean(&b.show_ms),
                            percentile(&b.show_ms, 0.95)
                        );
                        println!(
                            "edit_to_pixel_ms mean {:.1} p50 {:.1} p95 {:.1} (n = {})",
                            mean(&b.latencies_ms),
                            percentile(&b.latencies_ms, 0.5),
                            percentile(&b.latencies_ms, 0.95),
                            b.latencies_ms.len()
                        );
                        println!(
                            "rss_kb before_rapid_edits {} after {} edits {} at_exit {}",
                            b.rss_kb.first().copied().unwrap_or(0),
                            b.rapid,
                            b.rss_kb.get(1).copied().unwrap_or(0),
                            rss_kb().unwrap_or(0)
                        );
                        println!("history entries {}", self.history.len());
                    }
                    if let Some(s) = self.view_stats() {
                        println!(
                            "spp {} msamples_per_s {:.3} seconds {:.2}",
                            s.spp, s.msamples_per_s, s.seconds
                        );
                    }
                }
                Err(e) => eprintln!(
                    "error: could not write the screenshot {}: {e}",
                    path.display()
                ),
            }
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.gpu.is_none() || plan.requested {
            // Without a GPU viewport nothing else wakes the UI; after the request the frame
            // must be drawn for the capture. Otherwise the worker's images wake it.
            ctx.request_repaint();
        }
    }

    /// The whole UI (also what the egui_kittest tests drive).
    pub fn show(&mut self, ui: &mut Ui) {
        let started = std::time::Instant::now();
        let ctx = ui.ctx().clone();
        self.shortcuts(&ctx);
        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| match &self.status {
                Some(s) if s.error => {
                    ui.colored_label(ui.visuals().error_fg_color, &s.text);
                }
                Some(s) => {
                    ui.label(&s.text);
                }
                None => {
                    ui.label(
                        "Drop a .json material, a .gltf/.glb scene or an .exr/.hdr environment",
                    );
                }
            });
        });
        egui::Panel::left("material")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    ui.heading("Material");
                    self.file_row(ui);
                    ui.separator();
                    self.material_ui(ui);
                });
            });
        egui::Panel::right("plots")
            .resizable(true)
            .default_size(380.0)
            .show(ui, |ui| {
                ui.heading("Plots");
                let m = self.material.clone();
                self.plots.ui(ui, &m);
            });
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui));
        self.screenshot_step(&ctx, started);
    }
}

/// Copies an image into the viewport's wgpu texture (recreated when the size changes) and
/// registers it with egui_wgpu once per texture.
fn upload(gpu: &mut GpuView, img: &ViewImage) {
    let rs = &gpu.render_state;
    let size = wgpu::Extent3d {
        width: img.width,
        height: img.height,
        depth_or_array_layers: 1,
    };
    let same = gpu.texture.as_ref().is_some_and(|(t, _)| t.size() == size);
    if !same {
        let tex = rs.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("specula viewport"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        let mut renderer = rs.renderer.write();
        let id = match gpu.texture.take() {
            Some((old, id)) => {
                renderer.update_egui_texture_from_wgpu_texture(
                    &rs.device,
                    &view,
                    wgpu::FilterMode::Linear,
                    id,
                );
                old.destroy();
                id
            }
            None => renderer.register_native_texture(&rs.device, &view, wgpu::FilterMode::Linear),
        };
        gpu.texture = Some((tex, id));
    }
    let (tex, _) = gpu.texture.as_ref().expect("created above");
    rs.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        &img.rgba,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * img.width),
            rows_per_image: Some(img.height),
        },
        size,
    );
}

/// Writes an egui screenshot as PNG through a temporary file and a rename.
pub fn save_png(path: &Path, image: &egui::ColorImage) -> Result<(), String> {
    let [w, h] = image.size;
    let mut bytes = Vec::with_capacity(w * h * 4);
    for c in &image.pixels {
        bytes.extend_from_slice(&c.to_array());
    }
    let buf = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or_else(|| "screenshot buffer size mismatch".to_string())?;
    let mut png = Vec::new();
    buf.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    files::write_atomic(path, &png).map_err(|e| e.to_string())
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if !self.no_persist {
            eframe::set_value(storage, eframe::APP_KEY, self);
        }
    }
}
