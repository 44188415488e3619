//! # specula-gpu — the wgpu runtime of Specula
//!
//! - [`device`]: headless device creation (hardware adapter first, then lavapipe on Vulkan, then
//!   llvmpipe on GL), with `SPECULA_ADAPTER` and `WGPU_BACKEND` overrides.
//! - [`shader`]: the WGSL library in `shaders/` (the twin of `specula-brdf`), composed and
//!   naga-validated at build time by `build.rs` with the [`compose`] preprocessor, and the one
//!   typed [`shader::Specialization`] of the BSDF dispatch.
//! - [`pipeline`]: the one compute pipeline / dispatch helper and the binding declarations.
//! - [`buffer`]: bytemuck buffer helpers, readback and timing (timestamp queries where the
//!   adapter supports them, the wall clock otherwise).
//! - [`kernel`]: the conformance compute pipeline (records in, eval/pdf/sample out).
//! - [`conformance`]: the CPU–GPU conformance harness (the same records through `specula-brdf`
//!   and `shaders/conformance.wgsl`), its per-model table and tolerances.
//! - [`pathtrace`]: the compute-shader path tracer behind `specula render`.
//! - [`raster`]: the render-pipeline rasterizer behind `specula raster` and the editor viewport.
//! - [`output`]: EXR/PNG output of a render (exposure, tonemap, atomic write).
//! - [`estimate`]: noise and time-to-error estimates (`specula bench render`).
//! - [`textures`]: the scene's textures, bind group 2 of both renderers (one sampling code).
//!
//! This crate never re-implements a formula: everything shading-related comes from
//! `shaders/brdf`, whose CPU twin is `crates/brdf`.

pub mod bench_brdf;
pub mod buffer;
pub mod compose;
pub mod conformance;
pub mod device;
pub mod error;
pub mod estimate;
pub mod kernel;
pub mod output;
pub mod pathtrace;
pub mod pipeline;
pub mod raster;
#[cfg(test)]
mod reflect_tests;
pub mod shader;
pub mod textures;

pub use device::GpuContext;
pub use error::GpuError;
