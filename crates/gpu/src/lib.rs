//! # specula-gpu — the wgpu runtime of Specula
//!
//! - [`device`]: headless device creation (hardware adapter first, then lavapipe on Vulkan, then
//!   llvmpipe on GL), with `SPECULA_ADAPTER` and `WGPU_BACKEND` overrides.
//! - [`shader`]: the WGSL library in `shaders/` (the twin of `specula-brdf`), its composition and
//!   naga validation, and the pipeline-overridable specialisation constants.
//! - [`buffer`]: bytemuck buffer helpers, readback and timing (timestamp queries where the
//!   adapter supports them, the wall clock otherwise).
//! - [`kernel`]: the conformance compute pipeline (records in, eval/pdf/sample out).
//! - [`conformance`]: the CPU–GPU conformance harness (the same records through `specula-brdf`
//!   and `shaders/conformance.wgsl`), its per-model table and tolerances.
//! - [`chart`]: the stability heatmaps written to `docs/stability.svg`.
//! - [`pathtrace`]: the compute-shader path tracer behind `specula render`.
//! - [`raster`]: the render-pipeline rasterizer behind `specula raster` and the editor viewport.
//!
//! This crate never re-implements a formula: everything shading-related comes from
//! `shaders/brdf`, whose CPU twin is `crates/brdf`.

pub mod buffer;
pub mod chart;
pub mod conformance;
pub mod device;
pub mod error;
pub mod kernel;
pub mod pathtrace;
pub mod raster;
pub mod shader;

pub use device::GpuContext;
pub use error::GpuError;
