//! A small in-app file browser for Open and Save as (README "Hand-written pieces"): native
//! dialogs need an xdg-desktop-portal over D-Bus (`rfd` 0.18) or GTK, which headless machines
//! and CI do not have, and egui-file-dialog 0.15 is built on egui 0.36; an egui window works
//! everywhere eframe does and egui_kittest drives it by labels like the rest of the UI.
//!
//! It lists one directory: sub-directories first (click to enter, "Up" to leave), then the
//! files the editor can open (.json, .gltf/.glb, .exr/.hdr; .json only when saving). A click on
//! a file opens it; Save as takes a file name and writes there.

use eframe::egui;
use std::path::{Path, PathBuf};

/// What the browser is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BrowseMode {
    Open,
    SaveAs,
}

/// What the user chose.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BrowseAction {
    Open(PathBuf),
    Save(PathBuf),
}

/// One directory entry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    pub name: String,
    pub is_dir: bool,
}

/// Extensions listed (lower case).
fn listed(mode: BrowseMode, name: &str) -> bool {
    let ext = Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match mode {
        BrowseMode::Open => matches!(
            ext.as_deref(),
            Some("json" | "gltf" | "glb" | "exr" | "hdr")
        ),
        BrowseMode::SaveAs => ext.as_deref() == Some("json"),
    }
}

/// The file name Save as writes: the typed name, with ".json" when it has no extension.
pub fn save_name(typed: &str) -> String {
    let n = typed.trim();
    if Path::new(n).extension().is_some() {
        n.to_string()
    } else {
        format!("{n}.json")
    }
}

/// The entries of `dir` shown in `mode`: directories, then listed files, each sorted by
/// name; hidden entries (a leading dot) are left out.
pub fn list(dir: &Path, mode: BrowseMode) -> Result<Vec<Entry>, String> {
    let rd = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut out: Vec<Entry> = rd
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let is_dir = e.path().is_dir();
            (!name.starts_with('.') && (is_dir || listed(mode, &name)))
                .then_some(Entry { name, is_dir })
        })
        .collect();
    out.sort_by(|a, b| b.is_dir.cmp(&a.is_dir).then_with(|| a.name.cmp(&b.name)));
    Ok(out)
}

/// The browser window's state (closed when `mode` is `None`).
#[derive(Default)]
pub struct FileBrowser {
    pub mode: Option<BrowseMode>,
    pub dir: PathBuf,
    /// File name of Save as.
    pub name: String,
    /// The listing of `dir` (re-read when `dir` changes or the window opens).
    entries: Option<(PathBuf, Result<Vec<Entry>, String>)>,
}

impl FileBrowser {
    /// Opens the window in `mode` at the directory of `current` (a file path; the working
    /// directory when it has none).
    pub fn open(&mut self, mode: BrowseMode, current: &Path) {
        let dir = current
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        self.dir = std::fs::canonicalize(&dir).unwrap_or(dir);
        self.name = current.file_name().map_or_else(
            || "material.json".into(),
            |n| n.to_string_lossy().into_owned(),
        );
        self.mode = Some(mode);
        self.entries = None;
    }

    /// Draws the window when open; returns the user's choice (the window closes with it).
    pub fn show(&mut self, ctx: &egui::Context) -> Option<BrowseAction> {
        let mode = self.mode?;
        if self.entries.as_ref().is_none_or(|(d, _)| *d != self.dir) {
            self.entries = Some((self.dir.clone(), list(&self.dir, mode)));
        }
        let mut action = None;
        let mut enter = None;
        let mut close = false;
        let title = match mode {
            BrowseMode::Open => "Open a file",
            BrowseMode::SaveAs => "Save the material as",
        };
        egui::Window::new(title)
            .collapsible(false)
            .default_size([420.0, 360.0])
            .show(ctx, |ui| {
                ui.horizontal(|ui| {
                    if ui.button("Up").clicked()
                        && let Some(p) = self.dir.parent()
                    {
                        enter = Some(p.to_path_buf());
                    }
                    ui.label(self.dir.display().to_string());
                });
                ui.separator();
                egui::ScrollArea::vertical()
                    .max_height(260.0)
                    .show(ui, |ui| match self.entries.as_ref().map(|e| &e.1) {
                        Some(Ok(entries)) if entries.is_empty() => {
                            ui.label("(no directories or files of a type the editor opens)");
                        }
                        Some(Ok(entries)) => {
                            for e in entries {
                                let text = if e.is_dir {
                                    format!("{}/", e.name)
                                } else {
                                    e.name.clone()
                                };
                                if ui.selectable_label(false, text).clicked() {
                                    let p = self.dir.join(&e.name);
                                    if e.is_dir {
                                        enter = Some(p);
                                    } else if mode == BrowseMode::Open {
                                        action = Some(BrowseAction::Open(p));
                                    } else {
                                        self.name = e.name.clone();
                                    }
                                }
                            }
                        }
                        Some(Err(e)) => {
                            ui.colored_label(ui.visuals().error_fg_color, e);
                        }
                        None => {}
                    });
                ui.separator();
                ui.horizontal(|ui| {
                    if mode == BrowseMode::SaveAs {
                        let l = ui.label("File name");
                        ui.add(egui::TextEdit::singleline(&mut self.name).desired_width(200.0))
                            .labelled_by(l.id);
                        let valid = !self.name.trim().is_empty()
                            && !self.name.contains(std::path::MAIN_SEPARATOR);
                        if ui
                            .add_enabled(valid, egui::Button::new("Save here"))
                            .clicked()
                        {
                            action = Some(BrowseAction::Save(self.dir.join(save_name(&self.name))));
                        }
                    }
                    if ui.button("Cancel").clicked() {
                        close = true;
                    }
                });
            });
        if let Some(d) = enter {
            self.dir = d;
        }
        if close || action.is_some() {
            self.mode = None;
            self.entries = None;
        }
        action
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_directories_first_and_only_openable_files() {
        let d = tempfile::tempdir().unwrap();
        for f in ["b.json", "a.gltf", "notes.txt", "sky.HDR", ".hidden.json"] {
            std::fs::write(d.path().join(f), "").unwrap();
        }
        std::fs::create_dir(d.path().join("sub")).unwrap();
        let names = |m| {
            list(d.path(), m)
                .unwrap()
                .into_iter()
                .map(|e| e.name)
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(BrowseMode::Open),
            ["sub", "a.gltf", "b.json", "sky.HDR"]
        );
        assert_eq!(names(BrowseMode::SaveAs), ["sub", "b.json"]);
        assert!(list(&d.path().join("missing"), BrowseMode::Open).is_err());
    }
}
