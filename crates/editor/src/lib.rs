//! # specula-editor — the material editor
//!
//! An eframe (wgpu renderer) desktop app over `specula-brdf`: the material panel
//! ([`material_panel`]), live CPU plots ([`plots`], [`curves`]), files and glTF export
//! ([`files`]), the preset library ([`presets`]), bounded undo/redo ([`history`]) and the
//! progressive path-traced viewport on eframe's own wgpu device ([`viewport`]).
//! [`app::EditorApp`] ties them together; the binary only parses arguments.

pub mod app;
pub mod compare;
pub mod curves;
pub mod files;
pub mod history;
pub mod material_panel;
pub mod meshes;
pub mod panes;
pub mod plots;
pub mod presets;
pub mod raster_view;
pub mod viewport;

pub use app::EditorApp;
