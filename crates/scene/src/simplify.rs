//! `--simplify TOL` for a whole scene: every material replaced by the cheapest model within TOL
//! of it (`specula_brdf::simplify`, which defines the error and the substitutions).
//!
//! A material mapped from glTF metallic–roughness ([`MaterialSource::MetallicRoughness`]) takes
//! its α and reflectance from the glTF factors and textures at shading time, so its α is kept
//! (no delta substitution) and, with a base-colour texture, errors are measured at reflectance
//! 1, the worst case.

use crate::material::MaterialSource;
use crate::scene::Scene;
use rayon::prelude::*;
use specula_brdf::simplify::{Constraints, STRATA, Simplified, measured_cost, simplify};

/// What [`simplify_materials`] did to one material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSimplification {
    /// Index into `Scene::materials`.
    pub index: usize,
    pub name: String,
    /// The full description, before the substitutions.
    pub full: specula_brdf::MaterialDesc,
    pub result: Simplified,
}

/// The constraints a scene material puts on its simplification (module doc).
pub fn constraints(m: &crate::material::SceneMaterial) -> Constraints {
    let mapped = m.source == MaterialSource::MetallicRoughness;
    Constraints {
        fixed_alpha: mapped,
        textured_reflectance: mapped && m.base_color_texture.is_some(),
    }
}

/// Replaces every material of `scene` by its simplification within `tol`; returns one record
/// per material, in order (in parallel, rayon; each
/// decision compares two timings taken back to back on one thread).
pub fn simplify_materials(scene: &mut Scene, tol: f64) -> Vec<MaterialSimplification> {
    let out: Vec<MaterialSimplification> = scene
        .materials
        .par_iter()
        .enumerate()
        .map(|(index, m)| MaterialSimplification {
            index,
            name: m.name.clone(),
            full: m.desc.clone(),
            result: simplify(&m.desc, tol, &constraints(m), STRATA, measured_cost),
        })
        .collect();
    for r in &out {
        scene.materials[r.index].desc = r.result.desc.clone();
    }
    out
}
