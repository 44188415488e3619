//! # specula-editor — the material editor
//!
//! An eframe (wgpu renderer) desktop app over `specula-brdf`: the material panel
//! ([`material_panel`]), live CPU plots ([`plots`], [`curves`]), files and glTF export
//! ([`files`], the in-app [`file_browser`]), the preset library ([`presets`]), bounded undo/redo ([`history`]) and the
//! raster and progressive path-traced viewports ([`viewport`], [`raster_view`],
//! [`path_view`]), each on a worker thread with a wgpu device of its own ([`worker_device`]).
//! [`app::EditorApp`] ties them together; the binary only parses arguments.

pub mod app;
pub mod compare;
pub mod curves;
pub mod file_browser;
pub mod files;
pub mod history;
pub mod material_panel;
pub mod meshes;
pub mod panes;
pub mod path_view;
pub mod plots;
pub mod presets;
pub mod raster_view;
pub mod simplify_panel;
pub mod viewport;
pub mod worker_device;

pub use app::EditorApp;
