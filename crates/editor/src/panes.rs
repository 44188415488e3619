//! The viewport's panes: one renderer per (mode, material slot), created when first shown,
//! stopped while hidden (a hidden path tracer would take the CPU from the shown one), each
//! with its egui texture and the figures of its newest image.

use crate::raster_view::RasterViewport;
use crate::viewport::{PathTracedViewport, ViewImage, ViewJob, ViewPixels, Viewport};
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
}

/// One renderer with its texture.
pub struct Pane {
    pub renderer: Box<dyn Viewport>,
    /// The texture egui samples, its id, and whether the pane created it (uploads) or the
    /// renderer did (drawn on the device).
    texture: Option<(wgpu::Texture, egui::TextureId, bool)>,
    last_job: Option<ViewJob>,
    pub last: Option<ViewStats>,
    /// Jobs sent to the renderer.
    sent: u64,
    /// The newest image shows the newest job.
    pub current: bool,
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
}

impl GpuView {
    pub fn new(rs: egui_wgpu::RenderState, repaint: egui::Context) -> Self {
        Self {
            render_state: rs,
            repaint,
            panes: HashMap::new(),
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
            }
        }
        let mut changed = Vec::new();
        for (key, job) in wanted {
            let pane = self.panes.entry(*key).or_insert_with(|| {
                let rs = &self.render_state;
                let ctx = specula_gpu::GpuContext::from_existing(
                    rs.adapter.clone(),
                    rs.device.clone(),
                    rs.queue.clone(),
                );
                let r = self.repaint.clone();
                let repaint = move || r.request_repaint();
                Pane::new(match key.0 {
                    ViewMode::Raster => Box::new(RasterViewport::new(ctx, repaint)),
                    ViewMode::PathTraced => Box::new(PathTracedViewport::new(ctx, repaint)),
                })
            });
            if pane.last_job.as_ref() != Some(job) {
                pane.renderer.restart(job.clone());
                pane.last_job = Some(job.clone());
                pane.sent += 1;
                pane.current = false;
                pane.running = true;
            }
            if let Some(img) = pane.renderer.poll() {
                upload(&self.render_state, pane, &img);
                pane.current = img.job == pane.sent;
                pane.linear = img.linear.clone();
                pane.images += 1;
                pane.last = Some(ViewStats {
                    spp: img.spp,
                    msamples_per_s: img.msamples_per_s,
                    seconds: img.elapsed.as_secs_f64(),
                    slices: img.slices,
                });
                changed.push(*key);
            }
        }
        changed
    }
}

/// Shows an image in the pane's egui texture: an RGBA8 image is copied into a texture the
/// pane owns (recreated when the size changes); a renderer's texture is registered as is.
fn upload(rs: &egui_wgpu::RenderState, pane: &mut Pane, img: &ViewImage) {
    let size = wgpu::Extent3d {
        width: img.width,
        height: img.height,
        depth_or_array_layers: 1,
    };
    let register = |pane: &mut Pane, tex: wgpu::Texture, owned: bool| {
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        let mut renderer = rs.renderer.write();
        let id = match pane.texture.take() {
            Some((old, id, old_owned)) => {
                renderer.update_egui_texture_from_wgpu_texture(
                    &rs.device,
                    &view,
                    wgpu::FilterMode::Linear,
                    id,
                );
                if old_owned {
                    old.destroy();
                }
                id
            }
            None => renderer.register_native_texture(&rs.device, &view, wgpu::FilterMode::Linear),
        };
        pane.texture = Some((tex, id, owned));
    };
    match &img.pixels {
        ViewPixels::Texture(t) => {
            if pane.texture.as_ref().map(|p| &p.0) != Some(t) {
                register(pane, t.clone(), false);
            }
        }
        ViewPixels::Rgba(rgba) => {
            let reuse = pane
                .texture
                .as_ref()
                .is_some_and(|(t, _, owned)| *owned && t.size() == size);
            if !reuse {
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
                register(pane, tex, true);
            }
            let (tex, _, _) = pane.texture.as_ref().expect("created above");
            rs.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: tex,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * img.width),
                    rows_per_image: Some(img.height),
                },
                size,
            );
        }
    }
}
