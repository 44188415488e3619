//! # specula-lighting — what the rasterizer precomputes on the CPU
//!
//! Everything here is integrated from `specula-brdf`'s own models and `specula-scene`'s
//! environment, so the rasterizer's approximations are built from the same formulas the path
//! tracer evaluates; nothing is copied from a published table.
//!
//! - [`dfg`]: the split-sum DFG table (Karis 2013) per distribution and masking mode, with the
//!   single-scattering albedo E = A + B that drives the multiple-scattering compensation
//!   (Kulla & Conty 2017; Turquin 2019).
//! - [`prefilter`]: the environment importance-sampled per distribution into a roughness mip
//!   chain (Karis 2013, with Colbert & Křivánek 2007's filtered importance sampling).
//! - [`ltc`]: linearly transformed cosines for glossy area lights (Heitz et al. 2016), fitted
//!   by Nelder–Mead from the crate's GGX and Beckmann lobes; the committed table and its
//!   generator (`examples/ltc_fit.rs`).
//! - [`reflection_albedo`]: a dielectric's reflection albedo with its exact Fresnel, for the
//!   split-sum where Schlick's F0·A + B does not apply.
//! - [`sh`]: diffuse irradiance by 9 spherical-harmonic coefficients (Ramamoorthi & Hanrahan
//!   2001).
//! - [`envsource`]: the environment as a filtered equirectangular pyramid (bilinear lookups),
//!   the common input of the two above.
//! - [`tonemap`]: exposure, the filmic curve (Hill's ACES fit) and sRGB encoding, the one display
//!   transform of both renderers' PNG output (WGSL twin: `shaders/common/tonemap.wgsl`).
//!
//! This crate has no GPU dependency (so its tests build without wgpu); `specula-gpu` uploads
//! the tables.

pub mod dfg;
pub mod envsource;
pub mod ltc;
mod ltc_table;
pub mod prefilter;
pub mod reflection_albedo;
pub mod sh;
pub mod tonemap;

/// The three distributions in tag order (`gpu_layout` tags: Beckmann 0, GGX 1, Blinn 2).
pub const DISTRIBUTIONS: [specula_brdf::microfacet::DistributionKind; 3] = [
    specula_brdf::microfacet::DistributionKind::Beckmann,
    specula_brdf::microfacet::DistributionKind::Ggx,
    specula_brdf::microfacet::DistributionKind::Blinn,
];

/// The three masking terms in tag order (Smith correlated 0, separable 1, V-cavity 2).
pub const MASKINGS: [specula_brdf::masking::Masking; 3] = [
    specula_brdf::masking::Masking::SmithCorrelated,
    specula_brdf::masking::Masking::SmithSeparable,
    specula_brdf::masking::Masking::VCavity,
];
