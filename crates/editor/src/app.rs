//! The editor application: state, layout, files, history, shortcuts, drag-and-drop, and the
//! viewport plumbing. Panels are small structs with `ui(&mut self, ui, …)` (egui demo style);
//! the persisted state is `#[serde(default)]` and transient fields are `#[serde(skip)]`.

use crate::compare::{ErrorPoint, ErrorSeries, relative_rmse};
use crate::file_browser::{BrowseAction, BrowseMode, FileBrowser};
use crate::files::{self, FileKind};
use crate::history::History;
use crate::material_panel::{MaterialPanel, validate};
pub use crate::panes::ViewStats;
use crate::panes::{GpuView, PaneKey, Slot, SplitMode, ViewMode};
use crate::plots::PlotKind;
use crate::plots::PlotsPanel;
use crate::presets::{GROUPS, PRESETS};
use crate::simplify_panel::SimplifyPanel;
use crate::viewport::{EnvChoice, OrbitCamera, Pipeline, PreviewObject, ToneChoice, ViewJob};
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
/// for its first image of the edit (edit-to-pixel latency: the first image of the edited view,
/// interactive or still) and then for its still frame (edit-to-still latency: after
/// [`INTERACTIVE_HOLD`]), then `rapid` edits one per UI frame (the history, plot cache and
/// viewport must keep resident memory flat: RSS sampled every quarter), then `rapid` UI
/// frames each orbiting the camera a little (a drag: the material and plots unchanged), with
/// the UI frame intervals and the viewport's own image rate of both phases.
#[derive(Clone, Debug, Default)]
pub struct EditBench {
    pub rapid: u32,
    done_latency: u32,
    done_rapid: u32,
    pending: Option<std::time::Instant>,
    /// The pending edit's first image arrived.
    pending_seen: bool,
    latencies_ms: Vec<f64>,
    still_ms: Vec<f64>,
    rss_kb: Vec<u64>,
    last_frame: Option<std::time::Instant>,
    frame_ms: Vec<f64>,
    show_ms: Vec<f64>,
    done_orbit: u32,
    orbit_ms: Vec<f64>,
    /// (start, viewport images at the start) of the rapid and orbit phases, and their ends.
    phases: [Option<(std::time::Instant, u64)>; 4],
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
        self.done_latency >= LATENCY_EDITS
            && self.done_rapid >= self.rapid
            && self.done_orbit >= self.rapid
    }

    /// Viewport images per second between phase marks `a` and `b`, and the image count.
    fn image_rate(&self, a: usize, b: usize) -> (u64, f64) {
        match (self.phases[a], self.phases[b]) {
            (Some((t0, n0)), Some((t1, n1))) => {
                let n = n1.saturating_sub(n0);
                (n, n as f64 / t1.duration_since(t0).as_secs_f64().max(1e-9))
            }
            _ => (0, 0.0),
        }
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
    /// "Simplify (tol)": the viewport renders the simplified material A.
    pub simplify: SimplifyPanel,
    pub plots: PlotsPanel,
    pub camera: OrbitCamera,
    pub object: PreviewObject,
    pub env: EnvChoice,
    /// Exposure in stops.
    pub exposure: f32,
    pub tonemap: ToneChoice,
    /// Draw the environment behind the object (raster viewport).
    pub background: bool,
    /// Raster (default) or path traced.
    pub mode: ViewMode,
    pub split: SplitMode,
    /// The split's divider, as a fraction of the viewport's width.
    pub divider: f32,
    /// Material B of the A | B split (the panel edits A; "Swap A/B" edits B).
    pub material_b: MaterialDesc,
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
    /// The Browse… / Save as… window.
    #[serde(skip)]
    pub browser: FileBrowser,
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
    /// Raster-vs-path-traced error of the current view (the "Error" plot).
    #[serde(skip)]
    pub error_series: ErrorSeries,
    /// What the viewport showed last frame (materials A and B, camera) and when it last
    /// changed: the view is interactive for [`INTERACTIVE_HOLD`] after a change.
    #[serde(skip)]
    last_view: Option<(MaterialDesc, MaterialDesc, OrbitCamera)>,
    #[serde(skip)]
    view_changed: Option<std::time::Instant>,
    /// The viewport's jobs of this frame were interactive.
    #[serde(skip)]
    shown_interactive: bool,
}

/// How long after the last change of the camera or a material the viewport draws interactive
/// frames ([`ViewJob::interactive`]); then one still frame.
pub const INTERACTIVE_HOLD: std::time::Duration = std::time::Duration::from_millis(250);

impl Default for EditorApp {
    fn default() -> Self {
        Self {
            material: MaterialDesc::from_json_str(PRESETS[0].json).unwrap_or_default(),
            material_panel: MaterialPanel::default(),
            simplify: SimplifyPanel::default(),
            plots: PlotsPanel::default(),
            camera: OrbitCamera::default(),
            object: PreviewObject::Sphere,
            env: EnvChoice::Sky,
            exposure: 0.0,
            tonemap: ToneChoice::Filmic,
            background: true,
            mode: ViewMode::Raster,
            split: SplitMode::Off,
            divider: 0.5,
            material_b: MaterialDesc::from_json_str(PRESETS[1 % PRESETS.len()].json)
                .unwrap_or_default(),
            resolution_scale: 0.5,
            max_spp: 4096,
            file_path: "material.json".into(),
            export_path: "material.gltf".into(),
            export_index: 0,
            history: History::default(),
            browser: FileBrowser::default(),
            status: None,
            screenshot: None,
            no_persist: false,
            bounds: None,
            gpu: None,
            viewport_rect: None,
            error_series: ErrorSeries::default(),
            last_view: None,
            view_changed: None,
            shown_interactive: false,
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

    /// Runs the viewport's renderers on `rs`'s device (each on its own worker thread,
    /// started when its pane is first shown).
    pub fn attach_gpu(&mut self, rs: egui_wgpu::RenderState, ctx: egui::Context) {
        self.gpu = Some(GpuView::new(rs, ctx));
    }

    /// The panes shown: left (or only) and right of the divider.
    pub fn shown_panes(&self) -> (PaneKey, Option<PaneKey>) {
        match self.split {
            SplitMode::Off => ((self.mode, Slot::A), None),
            SplitMode::Materials => ((self.mode, Slot::A), Some((self.mode, Slot::B))),
            SplitMode::Renderers => (
                (ViewMode::Raster, Slot::A),
                Some((ViewMode::PathTraced, Slot::A)),
            ),
        }
    }

    /// Figures of the newest image of the left (or only) pane.
    pub fn view_stats(&self) -> Option<ViewStats> {
        let key = self.shown_panes().0;
        self.gpu
            .as_ref()
            .and_then(|g| g.panes.get(&key))
            .and_then(|p| p.last)
    }

    /// Images received by the shown panes (all jobs).
    fn shown_images(&self) -> u64 {
        let Some(g) = &self.gpu else {
            return 0;
        };
        let (l, r) = self.shown_panes();
        [Some(l), r]
            .into_iter()
            .flatten()
            .filter_map(|k| g.panes.get(&k))
            .map(|p| p.images)
            .sum()
    }

    /// Every shown pane has an image of its newest job.
    fn shown_current(&self) -> bool {
        self.shown_all(|p| p.current)
    }

    /// Does every shown pane have an image of its newest view ([`Pane::current_view`]:
    /// interactive or still)?
    fn shown_view_current(&self) -> bool {
        self.shown_all(|p| p.current_view)
    }

    /// Does every shown pane have an image, and `test` hold for it?
    fn shown_all(&self, test: impl Fn(&crate::panes::Pane) -> bool) -> bool {
        let Some(g) = &self.gpu else {
            return false;
        };
        let (l, r) = self.shown_panes();
        [Some(l), r]
            .into_iter()
            .flatten()
            .all(|k| g.panes.get(&k).is_some_and(|p| p.last.is_some() && test(p)))
    }

    /// Swaps materials A and B (one undo step for A).
    pub fn swap_ab(&mut self) {
        let b = self.material_b.clone();
        let a = self.material.clone();
        if self.set_material(b, None) {
            self.material_b = a;
        }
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
                    if matches!(s.camera.source, specula_scene::CameraSource::Gltf(_)) {
                        // The file's own camera, orbiting the scene's centre.
                        let (lo, hi) = s.bounds();
                        self.camera = OrbitCamera::from_camera(&s.camera, (lo + hi) * 0.5);
                    } else {
                        self.frame_object();
                    }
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
        if self.object == PreviewObject::Plane {
            // A plane seen edge-on shows nothing: look down at it.
            self.camera.pitch = self.camera.pitch.max(0.6);
        }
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
                if ui.button("Browse to open…").clicked() {
                    self.browser
                        .open(BrowseMode::Open, Path::new(&self.file_path));
                    ui.close();
                }
                if ui.button("Save as…").clicked() {
                    self.browser
                        .open(BrowseMode::SaveAs, Path::new(&self.file_path));
                    ui.close();
                }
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
                for (o, name) in [
                    (PreviewObject::Sphere, "Sphere"),
                    (PreviewObject::MaterialBall, "Material ball"),
                    (PreviewObject::Plane, "Plane"),
                ] {
                    if ui.selectable_label(self.object == o, name).clicked() {
                        self.object = o;
                        self.frame_object();
                        ui.close();
                    }
                }
                if let PreviewObject::Gltf(p) = &self.object {
                    ui.label(format!("glTF: {}", p.display()));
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
                if let Some(g) = self.gpu.as_mut()
                    && ui
                        .button("Simulate GPU device loss")
                        .on_hover_text("destroys the renderers' devices: they report and recover")
                        .clicked()
                {
                    g.lose_devices();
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
            if ui
                .button("Browse…")
                .on_hover_text("pick a material, scene or environment to open")
                .clicked()
            {
                self.browser
                    .open(BrowseMode::Open, Path::new(&self.file_path));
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

    /// The viewport's toolbar: mode, split, A/B slots, environment.
    fn viewport_toolbar(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label("Viewport");
            for m in [ViewMode::Raster, ViewMode::PathTraced] {
                ui.selectable_value(&mut self.mode, m, m.label());
            }
            ui.separator();
            egui::ComboBox::from_label("Split")
                .selected_text(self.split.label())
                .show_ui(ui, |ui| {
                    for s in [SplitMode::Off, SplitMode::Materials, SplitMode::Renderers] {
                        ui.selectable_value(&mut self.split, s, s.label());
                    }
                });
            if self.split == SplitMode::Materials {
                if ui
                    .button("Copy A to B")
                    .on_hover_text("B becomes the edited material A")
                    .clicked()
                {
                    self.material_b = self.material.clone();
                }
                if ui
                    .button("Swap A/B")
                    .on_hover_text("the panel edits A: swap to edit B")
                    .clicked()
                {
                    self.swap_ab();
                }
            }
        });
    }

    /// The environment panel: lighting, exposure, tonemap, background, resolution.
    fn environment_ui(&mut self, ui: &mut Ui) {
        let name = match &self.env {
            EnvChoice::Sky => "Sky (generated)".to_string(),
            EnvChoice::White => "White furnace".to_string(),
            EnvChoice::File(p) => p
                .file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
        };
        egui::ComboBox::from_label("Environment")
            .selected_text(name)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut self.env, EnvChoice::Sky, "Sky (generated)");
                ui.selectable_value(&mut self.env, EnvChoice::White, "White furnace");
            });
        ui.add(egui::Slider::new(&mut self.exposure, -8.0..=8.0).text("Exposure (EV)"));
        egui::ComboBox::from_label("Tonemap")
            .selected_text(match self.tonemap {
                ToneChoice::Filmic => "Filmic",
                ToneChoice::Clamp => "Clamp",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut self.tonemap, ToneChoice::Filmic, "Filmic");
                ui.selectable_value(&mut self.tonemap, ToneChoice::Clamp, "Clamp");
            });
        ui.checkbox(&mut self.background, "Background");
        ui.add(egui::Slider::new(&mut self.resolution_scale, 0.125..=1.0).text("Resolution"));
    }

    /// The material the viewport renders in slot A: the edited one, or its simplification
    /// when "Simplify (tol)" is on and its run finished.
    pub fn rendered_material(&self) -> &MaterialDesc {
        self.simplify.shown(&self.material)
    }

    /// The job of pane `key` at `rect`'s size. Only the raster draws interactive frames: a
    /// path-traced job that changed in `interactive` alone would restart its accumulation when
    /// the hold ends.
    fn job(
        &self,
        (mode, slot): PaneKey,
        rect: egui::Rect,
        ppp: f32,
        linear: bool,
        interactive: bool,
    ) -> ViewJob {
        ViewJob {
            material: match slot {
                Slot::A => self.rendered_material().clone(),
                Slot::B => self.material_b.clone(),
            },
            camera: self.camera,
            object: self.object.clone(),
            env: self.env.clone(),
            width: ((rect.width() * ppp * self.resolution_scale) as u32).max(8),
            height: ((rect.height() * ppp * self.resolution_scale) as u32).max(8),
            exposure: self.exposure,
            tonemap: self.tonemap,
            background: self.background,
            max_spp: self.max_spp,
            linear,
            interactive: interactive && mode == ViewMode::Raster,
        }
    }

    /// True while the camera or a material changed less than [`INTERACTIVE_HOLD`] ago (asks
    /// for a repaint when the hold ends, so the still frame follows).
    fn interactive(&mut self, ctx: &egui::Context) -> bool {
        let now = std::time::Instant::now();
        let view = (
            self.rendered_material().clone(),
            self.material_b.clone(),
            self.camera,
        );
        if self.last_view.as_ref() != Some(&view) {
            if self.last_view.is_some() {
                self.view_changed = Some(now);
            }
            self.last_view = Some(view);
        }
        let since = self.view_changed.map(|t| now.duration_since(t));
        match since {
            Some(d) if d < INTERACTIVE_HOLD => {
                ctx.request_repaint_after(INTERACTIVE_HOLD - d);
                true
            }
            _ => false,
        }
    }

    fn viewport_ui(&mut self, ui: &mut Ui) {
        self.viewport_toolbar(ui);
        let (rect, response) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        self.viewport_rect = Some(rect);
        let (left, right) = self.shown_panes();
        // The divider: a handle over the viewport (added after it, so it takes the drag).
        let mut split_x = rect.max.x;
        if right.is_some() {
            self.divider = self.divider.clamp(0.02, 0.98);
            split_x = rect.min.x + self.divider * rect.width();
            let handle = egui::Rect::from_center_size(
                egui::pos2(split_x, rect.center().y),
                egui::vec2(12.0, rect.height()),
            );
            let id = ui.scope_id().with("divider");
            let h = ui
                .interact(handle, id, egui::Sense::drag())
                .on_hover_cursor(egui::CursorIcon::ResizeHorizontal);
            // The divider follows the pointer while dragged.
            if let (true, Some(p)) = (h.dragged(), h.interact_pointer_pos()) {
                self.divider = ((p.x - rect.min.x) / rect.width().max(1.0)).clamp(0.02, 0.98);
                split_x = rect.min.x + self.divider * rect.width();
            }
        }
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
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::from_gray(24));
        // The error plot needs raster and path-traced images of material A, linear.
        let want_error = self.plots.kind == PlotKind::Error;
        let interactive = self.interactive(ui.ctx());
        self.shown_interactive = interactive;
        let mut wanted: Vec<(PaneKey, ViewJob)> = Vec::new();
        for key in [Some(left), right].into_iter().flatten() {
            let linear = want_error && key.1 == Slot::A;
            wanted.push((key, self.job(key, rect, ppp, linear, interactive)));
        }
        if want_error {
            for mode in [ViewMode::Raster, ViewMode::PathTraced] {
                if !wanted.iter().any(|(k, _)| *k == (mode, Slot::A)) {
                    let job = self.job((mode, Slot::A), rect, ppp, true, interactive);
                    wanted.push(((mode, Slot::A), job));
                }
            }
        }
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
        let changed = gpu.drive(&wanted);
        if want_error {
            update_error(gpu, &changed, &mut self.error_series);
        }
        let sides = [
            (
                left,
                egui::Rect::from_min_max(rect.min, egui::pos2(split_x, rect.max.y)),
            ),
            (
                right.unwrap_or(left),
                egui::Rect::from_min_max(egui::pos2(split_x, rect.min.y), rect.max),
            ),
        ];
        for (i, (key, part)) in sides.iter().enumerate() {
            if i == 1 && right.is_none() {
                break;
            }
            let Some(pane) = gpu.panes.get(key) else {
                continue;
            };
            if let Some(id) = pane.texture_id() {
                // The part of the full-view image under this side of the divider.
                let u0 = (part.min.x - rect.min.x) / rect.width().max(1.0);
                let u1 = (part.max.x - rect.min.x) / rect.width().max(1.0);
                painter.image(
                    id,
                    *part,
                    egui::Rect::from_min_max(egui::pos2(u0, 0.0), egui::pos2(u1, 1.0)),
                    egui::Color32::WHITE,
                );
            }
            let name = pane.renderer.name();
            let slot = if right.is_some() && self.split == SplitMode::Materials {
                match key.1 {
                    Slot::A => "A · ",
                    Slot::B => "B · ",
                }
            } else {
                ""
            };
            let text = match (pane.renderer.error(), pane.last) {
                (Some(e), _) => format!("{slot}{name}: {e}"),
                (None, Some(s)) if key.0 == ViewMode::Raster => format!(
                    "{slot}{name} · {:.0} ms/frame · {}×{}",
                    s.seconds * 1e3,
                    s.size.0,
                    s.size.1,
                ),
                (None, Some(s)) => format!(
                    "{slot}{name}{} · {} spp · {:.2} Msamples/s · {:.1} s",
                    match s.pipeline {
                        Pipeline::Final => "",
                        Pipeline::Preview => " (preview: compiling the material's kernel…)",
                        Pipeline::PreviewOnly => " (preview only)",
                    },
                    s.spp,
                    s.msamples_per_s,
                    s.seconds
                ),
                (None, None) => format!("{slot}{name} · starting…"),
            };
            let at = if i == 0 {
                part.left_top() + egui::vec2(8.0, 8.0)
            } else {
                part.left_top() + egui::vec2(14.0, 8.0)
            };
            painter.text(
                at,
                egui::Align2::LEFT_TOP,
                text,
                egui::FontId::monospace(12.0),
                egui::Color32::from_gray(230),
            );
        }
        if right.is_some() {
            painter.line_segment(
                [
                    egui::pos2(split_x, rect.min.y),
                    egui::pos2(split_x, rect.max.y),
                ],
                egui::Stroke::new(2.0, egui::Color32::from_gray(230)),
            );
        }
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
            // Frame intervals of the rapid-edit phase and of the orbit phase, separately (the
            // latency phase waits for images on purpose).
            if let Some(t) = b.last_frame.replace(now) {
                let ms = now.duration_since(t).as_secs_f64() * 1e3;
                if b.done_latency >= LATENCY_EDITS && b.done_rapid > 0 {
                    if b.done_orbit == 0 {
                        b.frame_ms.push(ms);
                    } else {
                        b.orbit_ms.push(ms);
                    }
                }
            }
            let current = self.shown_current();
            let images = self.shown_images();
            let mut edit = None;
            if b.done_latency < LATENCY_EDITS {
                if let Some(t0) = b.pending
                    && !b.pending_seen
                    && self.shown_view_current()
                {
                    b.latencies_ms.push(t0.elapsed().as_secs_f64() * 1e3);
                    b.pending_seen = true;
                }
                match b.pending {
                    // The still frame: the job after the hold, or an interactive job drawn
                    // still; the hold must be over so the job is the last of the edit.
                    Some(t0) if current && b.pending_seen && !self.shown_interactive => {
                        b.still_ms.push(t0.elapsed().as_secs_f64() * 1e3);
                        b.pending = None;
                        b.pending_seen = false;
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
                    b.phases[0] = Some((now, images));
                }
                edit = Some(b.done_rapid);
                b.done_rapid += 1;
                // RSS after each quarter of the edits: growth that continues is a leak, a
                // step early on is a one-time allocation (e.g. the interactive rasterizer).
                if b.done_rapid % (b.rapid / 4).max(1) == 0 || b.done_rapid == b.rapid {
                    b.rss_kb.extend(rss_kb());
                }
                if b.done_rapid == b.rapid {
                    b.phases[1] = Some((now, images));
                }
            } else if b.done_orbit < b.rapid {
                if b.done_orbit == 0 {
                    b.phases[2] = Some((now, images));
                }
                self.camera.orbit(3.0, 0.0);
                b.done_orbit += 1;
                if b.done_orbit == b.rapid {
                    b.phases[3] = Some((now, images));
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
                    // (The rapid and orbit phases: one frame after the other.)
                    ctx.request_repaint();
                }
                if let Some(plan) = self.screenshot.as_mut() {
                    plan.bench = bench;
                }
                return;
            }
        }
        // Ready: every shown pane shows its newest job, and a path-traced pane has rendered
        // `frames` samples per pixel of it (the raster renders each job once).
        let shown = {
            let (l, r) = self.shown_panes();
            [Some(l), r]
        };
        let Some(plan) = self.screenshot.as_mut() else {
            return;
        };
        plan.bench = bench;
        let panes = self.gpu.as_ref().map(|g| {
            shown
                .iter()
                .flatten()
                .filter_map(|k| g.panes.get(k).map(|p| (k.0, p)))
                .collect::<Vec<_>>()
        });
        let gpu_failed = panes
            .as_ref()
            .is_some_and(|ps| ps.iter().any(|(_, p)| p.renderer.error().is_some()));
        let all_ready = panes.as_ref().is_some_and(|ps| {
            ps.len() == shown.iter().flatten().count()
                && ps.iter().all(|(mode, p)| {
                    p.current
                        && p.last.is_some_and(|s| {
                            *mode == ViewMode::Raster
                                || (s.spp >= plan.frames && s.pipeline != Pipeline::Preview)
                        })
                })
        });
        let ready =
            all_ready || gpu_failed || (self.gpu.is_none() && plan.ui_frames >= plan.frames);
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
                    let key = self.shown_panes().0;
                    if let Some(j) = self
                        .gpu
                        .as_ref()
                        .and_then(|g| g.panes.get(&key))
                        .and_then(|p| p.job())
                    {
                        println!("viewport_image {} {} {}", j.width, j.height, key.0.label());
                    }
                    if let Some(b) = &plan_bench {
                        println!(
                            "ui frames {} (edit phase) frame_interval_ms mean {:.1} p95 {:.1}",
                            b.frame_ms.len(),
                            mean(&b.frame_ms),
                            percentile(&b.frame_ms, 0.95)
                        );
                        let (n, rate) = b.image_rate(0, 1);
                        println!(
                            "edit_phase edits {} viewport_images {n} viewport_fps {rate:.2}",
                            b.rapid
                        );
                        let (n, rate) = b.image_rate(2, 3);
                        println!(
                            "orbit_phase frames {} frame_interval_ms mean {:.1} p95 {:.1} viewport_images {n} viewport_fps {rate:.2}",
                            b.orbit_ms.len(),
                            mean(&b.orbit_ms),
                            percentile(&b.orbit_ms, 0.95)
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
                            "edit_to_still_ms mean {:.1} p50 {:.1} p95 {:.1} (n = {})",
                            mean(&b.still_ms),
                            percentile(&b.still_ms, 0.5),
                            percentile(&b.still_ms, 0.95),
                            b.still_ms.len()
                        );
                        let series: Vec<String> = b.rss_kb.iter().map(u64::to_string).collect();
                        println!(
                            "rss_kb before_rapid_edits {} after {} edits {} at_exit {} (each quarter: {})",
                            b.rss_kb.first().copied().unwrap_or(0),
                            b.rapid,
                            b.rss_kb.last().copied().unwrap_or(0),
                            rss_kb().unwrap_or(0),
                            series.join(" ")
                        );
                        println!("history entries {}", self.history.len());
                    }
                    if let Some(e) = self.error_series.points.last() {
                        println!(
                            "raster_error spp {} relative_rmse {:.4} points {}",
                            e.spp,
                            e.error,
                            self.error_series.points.len()
                        );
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
        self.simplify.update(&self.material, &ctx);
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
                    ui.separator();
                    self.simplify.ui(ui, &self.material);
                    ui.separator();
                    ui.heading("Environment");
                    self.environment_ui(ui);
                });
            });
        egui::Panel::right("plots")
            .resizable(true)
            .default_size(380.0)
            .show(ui, |ui| {
                ui.heading("Plots");
                let m = self.material.clone();
                self.plots.ui(ui, &m, &self.error_series);
            });
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui));
        match self.browser.show(&ctx) {
            Some(BrowseAction::Open(p)) => self.open_path(&p),
            Some(BrowseAction::Save(p)) => {
                self.file_path = p.display().to_string();
                self.save();
            }
            None => {}
        }
        let notices = self
            .gpu
            .as_mut()
            .map(|g| std::mem::take(&mut g.notices))
            .unwrap_or_default();
        if let Some(n) = notices.last() {
            // Shown as an error: the user should know the GPU reset (material, history and
            // scene are kept; the renderers start again on a new device).
            self.fail(n.clone());
        }
        self.screenshot_step(&ctx, started);
    }
}

/// Adds a point to the error curve when a new path-traced image of material A arrived and
/// the raster image of the same view is current (both linear); clears the curve when the
/// path tracer restarted.
fn update_error(gpu: &GpuView, changed: &[PaneKey], series: &mut ErrorSeries) {
    let (Some(r), Some(p)) = (
        gpu.panes.get(&(ViewMode::Raster, Slot::A)),
        gpu.panes.get(&(ViewMode::PathTraced, Slot::A)),
    ) else {
        return;
    };
    if !changed.contains(&(ViewMode::PathTraced, Slot::A)) || !p.current || !r.current {
        return;
    }
    let (Some(rl), Some(pl), Some(stats)) = (&r.linear, &p.linear, p.last) else {
        return;
    };
    if stats.pipeline != Pipeline::Final {
        // The preview's Lambert stand-ins are not the material: no error to plot.
        return;
    }
    if series.points.last().is_some_and(|l| l.spp >= stats.spp) {
        series.clear();
    }
    if let Some(error) = relative_rmse(rl, pl) {
        series.push(ErrorPoint {
            spp: stats.spp,
            seconds: stats.seconds,
            error,
        });
    }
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
