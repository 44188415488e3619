//! # specula-brdf — the CPU reference of every Specula material model
//!
//! Pure Rust + glam, f32, no GPU. Every model is a small type implementing [`Bxdf`]
//! (`eval`, `sample`, `pdf`, after pbrt-v4's `BxDF`), and each topic file has a WGSL twin in
//! `shaders/brdf/` with the same function names.
//!
//! ## Conventions (the contract every test and tool relies on)
//! - Local shading frame: z is the normal. `wo` points toward the viewer and `wi` toward the
//!   light, both away from the surface (pbrt convention).
//! - BSDF values exclude the cosine: the rendering integrand is f(wo, wi) |cos θi|.
//! - Transmission is in radiance transport mode: the BTDF carries 1/η'² with
//!   η' = η(wi side) / η(wo side), as in pbrt-v4 and Mitsuba 3, so that
//!   f(wo, wi) / η(wo side)² = f(wi, wo) / η(wi side)² (Veach 1997, generalized reciprocity).
//! - α is the microfacet width (GGX α, Beckmann RMS slope m). glTF's perceptual roughness r maps
//!   to α = r². Blinn–Phong exponent n = 2/α² − 2.
//! - Below `microfacet::SMOOTH_ALPHA` (max of αx, αy) a lobe is a delta: `eval` and `pdf`
//!   return 0 for it and `sample` returns it with the `FLAG_DELTA` flag.
//! - Reflection-only models are two-sided (wo and wi on the same side, either side).
//! - `pdf` is the solid-angle density of the material's default sampling strategy: visible
//!   normals for GGX and Beckmann, the full NDF for Blinn–Phong; mixtures carry their weights.

pub mod batch;
pub mod bench;
pub mod bsdf;
pub mod conductor;
pub mod dielectric;
pub mod eval_line;
pub mod frame;
pub mod fresnel;
pub mod gpu_layout;
pub mod lambert;
pub mod lane;
pub mod masking;
pub mod material;
pub mod microfacet;
pub mod multiscatter;
pub mod oren_nayar;
pub mod plastic;
pub mod reflection;
pub mod sample;
pub mod sampling;
#[cfg(target_arch = "x86_64")]
mod simd_ops;
pub mod simplify;
pub mod special;
#[cfg(target_arch = "x86_64")]
mod ymm;
#[cfg(target_arch = "x86_64")]
mod zmm;

pub use bsdf::{Bsdf, Bxdf, FLAG_DELTA, FLAG_REFLECTION, FLAG_TRANSMISSION, Sample};
pub use material::{BsdfKind, MaterialDesc, MaterialError};
