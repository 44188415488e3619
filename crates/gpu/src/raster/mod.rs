//! The rasterizer: a wgpu render pipeline over the same [`specula_scene::Scene`] and the same
//! BSDF dispatch (`bsdf_eval` of `shaders/brdf/bsdf.wgsl`) as the path tracer, for the
//! editor's live viewport and the "speed" end of the speed–accuracy chart.
//!
//! - [`gpu_raster`]: the GPU records (frame uniform, lights, area triangles, vertices) and
//!   their packing from a scene, with the shadow-map matrices.
//! - [`textures`]: the lighting tables of `specula-lighting` (prefiltered environment, DFG,
//!   background, SH9) on the device.
//! - [`renderer`]: the [`Rasterizer`] (pipelines, passes, the editor API, readback).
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
//! # Ok::<(), specula_gpu::GpuError>(())
//! ```

pub mod gpu_raster;
pub mod renderer;
pub mod textures;

pub use renderer::{HdrImage, RasterSettings, Rasterizer};
