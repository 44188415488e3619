//! The viewport's panes: one renderer per (mode, material slot), created when first shown,
//! stopped while hidden (a hidden path tracer would take the CPU from the shown one), each
//! with its egui texture and the figures of its newest image.

use crate::path_view::PathTracedViewport;
use crate::raster_view::RasterViewport;
use crate::viewport::{Pipeline, ViewImage, ViewJob, Viewport};
use eframe::{egui, egui_wgpu};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Arc;

/// Which renderer draws a pane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ViewMode {
    /// The live rasterizer (every edit shows in its next frame).
    #[default]
    Raster,
    /// The progressive path tracer (restarts on every edit).
    PathTraced,
}

impl ViewMode {
    pub fn label(self) -> &'static str {
        match self {
            ViewMode::Raster => "Raster",
            ViewMode::PathTraced => "Path traced",
        }
    }
}

/// Material slot of a pane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Slot {
    A,
    B,
}

/// What the viewport shows side by side.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SplitMode {
    /// One image: material A in the chosen mode.
    #[default]
    Off,
    /// Materials A | B, both in the chosen mode.
    Materials,
    /// Material A, raster | path traced.
    Renderers,
}

impl SplitMode {
    pub fn label(self) -> &'static str {
        match self {
            SplitMode::Off => "No split",
            SplitMode::Materials => "A | B materials",
            SplitMode::Renderers => "Raster | Path traced",
        }
    }
}

/// A pane's identity.
pub type PaneKey = (ViewMode, Slot);

/// Figures of a pane's newest image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewStats {
    pub spp: u32,
    pub msamples_per_s: f64,
    pub seconds: f64,
    pub slices: u32,
    /// Which pipeline drew it (the path tracer's preview while its kernel compiles).
    pub pipeline: Pipeline,
    /// Its size in pixels.
    pub size: (u32, u32),
}

/// One renderer with its texture.
pub struct Pane {
    pub renderer: Box<dyn Viewport>,
    /// The texture egui samples (on eframe's device; the pane uploads each newest image) and
    /// its id.
    texture: Option<(wgpu::Texture, egui::TextureId)>,
    last_job: Option<ViewJob>,
    pub last: Option<ViewStats>,
    /// Jobs sent to the renderer.
    sent: u64,
    /// The newest image shows the newest job.
    pub current: bool,
    /// The first job sent of the newest view ([`ViewJob::same_view`]): jobs from it on differ
    /// at most in `interactive`.
    view_since: u64,
    /// The newest image shows the newest view (the newest job's material and camera), drawn
    /// interactive or still: the edit-to-pixel latency ends here.
    pub current_view: bool,
    /// Linear radiance of the newest image, when the job asked for it.
    pub linear: Option<Arc<Vec<[f32; 3]>>>,
    /// Images received (all jobs).
    pub images: u64,
    running: bool,
}

impl Pane {
    fn new(renderer: Box<dyn Viewport>) -> Self {
        Self {
            renderer,
            texture: None,
            last_job: None,
            last: None,
            sent: 0,
            current: false,
            view_since: 0,
            current_view: false,
            linear: None,
            images: 0,
            running: false,
        }
    }

    /// The egui texture of the newest image.
    pub fn texture_id(&self) -> Option<egui::TextureId> {
        self.texture.as_ref().map(|t| t.1)
    }

    /// The job the pane renders.
    pub fn job(&self) -> Option<&ViewJob> {
        self.last_job.as_ref()
    }
}

/// The GPU side of the viewport (absent in UI tests and without a wgpu renderer).
pub struct GpuView {
    render_state: egui_wgpu::RenderState,
    repaint: egui::Context,
    pub panes: HashMap<PaneKey, Pane>,
    /// Device losses the renderers recovered from, not yet shown.
    pub notices: Vec<String>,
}

impl GpuView {
    pub fn new(rs: egui_wgpu::RenderState, repaint: egui::Context) -> Self {
        Self {
            render_state: rs,
            repaint,
            panes: HashMap::new(),
            notices: Vec::new(),
        }
    }

    /// Fault injection (View → "Simulate GPU device loss", and the tests): every running
    /// renderer's device is destroyed at its next GPU work, and the panes' jobs are sent again so
    /// that work happens now.
    pub fn lose_devices(&mut self) {
        for pane in self.panes.values_mut() {
            pane.renderer.lose_device();
            if let Some(job) = pane.last_job.clone().filter(|_| pane.running) {
                pane.renderer.restart(job);
                pane.sent += 1;
                pane.current = false;
            }
        }
    }

    /// Runs the panes in `wanted` on their jobs (creating, restarting as needed), stops the
    /// others, and takes each running pane's newest image. Returns the keys whose image
    /// changed this frame.
    pub fn drive(&mut self, wanted: &[(PaneKey, ViewJob)]) -> Vec<PaneKey> {
        for (key, pane) in &mut self.panes {
            if pane.running && !wanted.iter().any(|(k, _)| k == key) {
                pane.renderer.stop();
                pane.running = false;
                // A stopped pane's job is forgotten: showing it again restarts it.
                pane.last_job = None;
                pane.current = false;
                pane.current_view = false;
            }
        }
        let mut changed = Vec::new();
        for (key, job) in wanted {
            let pane = self.panes.entry(*key).or_insert_with(|| {
                // Each renderer on a device of its own (same adapter), so that the UI's queue
                // never waits behind a render (crate::worker_device).
                let adapter = self.render_state.adapter.clone();
                let r = self.repaint.clone();
                let repaint = move || r.request_repaint();
                Pane::new(match key.0 {
                    ViewMode::Raster => Box::new(RasterViewport::new(adapter, repaint)),
                    ViewMode::PathTraced => Box::new(PathTracedViewport::new(adapter, repaint)),
                })
            });
            if pane.last_job.as_ref() != Some(job) {
                let same_view = pane.last_job.as_ref().is_some_and(|l| l.same_view(job));
                pane.renderer.restart(job.clone());
                pane.last_job = Some(job.clone());
                pane.sent += 1;
                pane.current = false;
                if !same_view {
                    pane.view_since = pane.sent;
                    pane.current_view = false;
                }
                pane.running = true;
            }
            self.notices.extend(pane.renderer.take_notices());
            if let Some(img) = pane.renderer.poll() {
                upload(&self.render_state, pane, &img);
                pane.current = img.job == pane.sent;
                // Images come in job order; every job from `view_since` on shows this view.
                pane.current_view = img.job >= pane.view_since;
                pane.linear = img.linear.clone();
                pane.images += 1;
                pane.last = Some(ViewStats {
                    spp: img.spp,
                    msamples_per_s: img.msamples_per_s,
                    seconds: img.elapsed.as_secs_f64(),
                    slices: img.slices,
                    pipeline: img.pipeline,
                    size: (img.width, img.height),
                });
                changed.push(*key);
            }
        }
        changed
    }
}

/// Shows an image in the pane's egui texture: the RGBA8 bytes are copied into a texture the
/// pane owns on eframe's device (recreated when the size changes).
fn upload(rs: &egui_wgpu::RenderState, pane: &mut Pane, img: &ViewImage) {
    let size = wgpu::Extent3d {
        width: img.width,
        height: img.height,
        depth_or_array_layers: 1,
    };
    if img.pixels.len() != (4 * img.width * img.height) as usize {
        return;
    }
    if pane.texture.as_ref().is_none_or(|(t, _)| t.size() != size) {
        let tex = rs.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("specula viewport"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            // sRGB-encoded bytes, sampled as such by egui (see `VIEW_FORMAT`).
            format: crate::raster_view::VIEW_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        let mut renderer = rs.renderer.write();
        let id = match pane.texture.take() {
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
        pane.texture = Some((tex, id));
    }
    let (tex, _) = pane.texture.as_ref().expect("created above");
    rs.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        &img.pixels,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * img.width),
            rows_per_image: Some(img.height),
        },
        size,
    );
}
