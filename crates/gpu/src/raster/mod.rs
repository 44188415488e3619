//! The rasterizer: a wgpu render pipeline over the same [`specula_scene::Scene`] and the same
//! BSDF dispatch (`bsdf_eval` of `shaders/brdf/bsdf.wgsl`) as the path tracer, for the
//! editor's live viewport and the "speed" end of the speed–accuracy chart.
//!
//! - [`gpu_raster`]: the GPU records (frame uniform, lights, vertices) and their packing from
//!   a scene, with the shadow-map matrices.
//! - [`area_lights`]: the emissive triangles as area-light polygons (quads merged).
//! - [`textures`]: the lighting tables of `specula-lighting` (prefiltered environment, DFG,
//!   background, SH9) on the device.
//! - [`bindings`]: the bind-group layouts (one declaration per shader group) and bind groups.
//! - [`pipelines`]: the main, background, shadow and display pipelines.
//! - [`shadows`]: the shadow-map array and its depth passes.
//! - [`surface`]: textured surfaces: UV sets, vertex colours and tangents (vertex buffer 1),
//!   material records (group 1) and the scene's textures (group 2, shared with the path tracer).
//! - [`readback`]: the linear image back to the host, with the NaN guard's count.
//! - [`timing`]: per-pass GPU timestamps of a frame.
//! - [`renderer`]: the [`Rasterizer`] (the frame, the editor API).
//!
//! What is shaded how, and the approximations with their sources, are documented at the top of
//! `shaders/raster.wgsl` and `shaders/raster/ibl.wgsl`; the measured errors against the path
//! tracer are in `docs/raster-accuracy.md`.
//!
//! ```no_run
//! use specula_gpu::GpuContext;
//! use specula_gpu::raster::{Rasterizer, RasterSettings};
//! let ctx = GpuContext::new()?;
//! let scene = specula_scene::Scene::load("assets/showcase.gltf").expect("scene");
//! let mut r = Rasterizer::new(&ctx, &scene, RasterSettings::default())?;
//! let image = r.render_hdr(&ctx)?;
//! println!("{}×{} in {:?}", image.width, image.height, r.last_frame_time());
//! assert_eq!(image.non_finite.count, 0);
//! # Ok::<(), specula_gpu::GpuError>(())
//! ```

pub mod area_lights;
pub mod bindings;
pub mod gpu_raster;
pub mod pipelines;
pub mod readback;
pub mod renderer;
pub mod shadows;
pub mod surface;
pub mod textures;
pub mod timing;

pub use readback::{HdrImage, NonFinite};
pub use renderer::{RasterSettings, Rasterizer};

/// Colour format of the main pass (linear radiance).
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth format of the main pass and the shadow maps.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
