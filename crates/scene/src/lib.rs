//! # specula-scene — everything both renderers consume
//!
//! Turns files into a [`Scene`]: flat world-space vertex arrays (positions, normals, UVs,
//! tangents), a triangle index array with per-triangle material ids, materials
//! (`specula_brdf::MaterialDesc` + glTF texture references), decoded textures, emissive
//! triangles with a power-proportional alias table, KHR_lights_punctual lights, the camera, the
//! environment with its importance-sampling tables, and a binned-SAH BVH whose flattened nodes
//! the GPU reads unchanged. No GPU code lives here; neither renderer re-parses files.
//!
//! - [`Scene::load`] reads glTF 2.0 (`.gltf` + `.bin`/data URIs, `.glb`); see [`gltf_load`] for
//!   what is accepted, skipped or refused.
//! - [`Environment::load`], [`Environment::constant`], [`Environment::parse_arg`].
//! - [`Scene::synthetic_grid`] generates large meshes for memory/BVH tests.
//! - [`simplify::simplify_materials`] applies `--simplify TOL` to every material.
//! - [`Scene::gpu_bytes`] counts GPU bytes; the per-triangle budget is in [`scene`].
//!
//! Conventions: world +Y up, right-handed (glTF); front faces wind counter-clockwise; radiance in
//! W·sr⁻¹·m⁻² per linear RGB channel; glTF perceptual roughness r ↦ α = r².
//! Every error is a [`SceneError`] whose message names the file and the problem.

pub mod atomic;
pub mod bvh;
pub mod camera;
pub mod distribution;
pub mod emitter;
pub mod environment;
mod error;
pub mod geometry;
pub mod gltf_load;
pub mod gltf_rules;
pub mod light;
pub mod material;
pub mod mesh;
pub mod scene;
pub mod simplify;
pub mod texture;
mod uri;

pub use bvh::{Bvh, BvhNode, BvhStats, Hit};
pub use camera::{Camera, CameraSource};
pub use distribution::{Distribution1D, Distribution2D};
pub use emitter::{AliasSlot, Emitter, Emitters};
pub use environment::{EnvMap, EnvSample, Environment, EnvironmentKind};
pub use error::SceneError;
pub use light::{LightKind, PunctualLight};
pub use material::{
    GpuMaterialTextures, MaterialSource, PbrParams, SceneMaterial, UvTransform, desc_from_pbr,
};
pub use scene::{GpuBytes, LoadReport, MeshInput, Scene, SceneBuilder};
pub use texture::{Texture, TextureData, Wrap};
