//! `--simplify TOL` for a whole scene: every material replaced by the cheapest model within TOL
//! of it (`specula_brdf::simplify`, which defines the error and the substitutions), then a
//! scene pass that makes each kernel mode uniform across the materials where it can.
//!
//! A material mapped from glTF metallic–roughness ([`MaterialSource::MetallicRoughness`]) takes
//! its α and reflectance from the glTF factors and textures at shading time, so its α is kept
//! (no delta substitution) and, with a base-colour texture, errors are measured at reflectance
//! 1, the worst case.
//!
//! ## Why a scene pass ([`unify_modes`])
//! Both renderers compile one kernel per scene, specialised to the modes its materials use
//! (`specula_gpu::shader::Specialization::for_materials`): a mode axis (Fresnel, masking)
//! is fixed at compile time only when every microfacet material uses the same value, else
//! the kernel keeps every variant and chooses per hit. Per-material decisions can split an
//! axis that was uniform — at TOL 0.05 on the showcase the gold and the glass take Schlick's
//! Fresnel while the plastic (error 0.058) keeps the exact one — and then the kernel is no
//! smaller than before. So after the per-material pass, for each axis with more than one
//! value, the targets are tried in order: the approximate mode (Schlick, separable), then the
//! full one (exact, height-correlated); a target is taken when every material that would
//! change stays below TOL against its full model (re-measured with the substitution on top of
//! its other accepted ones). Reverting to the full mode only ever undoes a substitution, so it
//! is refused only where the material's other substitutions alone exceed TOL. Each change is
//! recorded as one more [`Decision`] of that material (its CPU cost before and after
//! included), and [`SceneSimplification`] reports the kernel modes of the full scene, after the
//! per-material pass and after this pass.

use crate::material::MaterialSource;
use crate::scene::Scene;
use rayon::prelude::*;
use specula_brdf::MaterialDesc;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::masking::Masking;
use specula_brdf::material::BsdfKind;
use specula_brdf::microfacet::DistributionKind;
use specula_brdf::simplify::{
    Constraints, Decision, STRATA, Simplified, constrained_error, measured_cost, simplify,
};
use std::fmt;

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

/// The modes a scene's kernel compiles in: the BSDF kinds, and per microfacet axis the values
/// its conductor, dielectric and plastic materials use (one value: fixed at compile time).
/// Each list is in tag order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KernelModes {
    pub kinds: Vec<BsdfKind>,
    pub distributions: Vec<DistributionKind>,
    pub maskings: Vec<Masking>,
    pub fresnels: Vec<FresnelMode>,
}

impl KernelModes {
    /// The modes of `descs`.
    pub fn of<'a>(descs: impl IntoIterator<Item = &'a MaterialDesc>) -> Self {
        fn add<T: PartialEq + Copy>(v: &mut Vec<T>, x: T) {
            if !v.contains(&x) {
                v.push(x);
            }
        }
        let mut m = Self::default();
        for d in descs {
            add(&mut m.kinds, d.bsdf);
            if d.uses_microfacet() {
                add(&mut m.distributions, d.distribution);
                add(&mut m.maskings, d.masking);
                add(&mut m.fresnels, d.fresnel);
            }
        }
        m.kinds.sort_by_key(|k| k.tag());
        m.distributions.sort_by_key(|k| k.tag());
        m.maskings.sort_by_key(|k| k.tag());
        m.fresnels.sort_by_key(|k| k.tag());
        m
    }

    /// Axes with more than one value (decided per hit by the kernel).
    pub fn dynamic_axes(&self) -> usize {
        [
            self.distributions.len(),
            self.maskings.len(),
            self.fresnels.len(),
        ]
        .iter()
        .filter(|&&n| n > 1)
        .count()
    }
}

impl fmt::Display for KernelModes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn list<T: fmt::Debug>(v: &[T]) -> String {
            match v.len() {
                0 => "-".into(),
                1 => format!("{:?} (fixed)", v[0]),
                _ => format!(
                    "{{{}}} (per hit)",
                    v.iter()
                        .map(|x| format!("{x:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }
        }
        write!(
            f,
            "kinds {}; distribution {}; masking {}; Fresnel {}",
            self.kinds
                .iter()
                .map(|k| format!("{k:?}"))
                .collect::<Vec<_>>()
                .join(", "),
            list(&self.distributions),
            list(&self.maskings),
            list(&self.fresnels)
        )
    }
}

/// One attempt of [`unify_modes`] to make an axis uniform.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeUnification {
    /// "Fresnel" or "masking".
    pub axis: &'static str,
    /// The target value, e.g. "Schlick".
    pub target: String,
    /// (material index, error against its full model with the target) of every material the
    /// target would change, in order.
    pub changes: Vec<(usize, specula_brdf::simplify::ApproxError)>,
    /// Every change within TOL (taken)?
    pub accepted: bool,
}

/// What [`simplify_materials`] did to a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSimplification {
    /// One record per material, in order (the scene pass's changes included).
    pub materials: Vec<MaterialSimplification>,
    /// Every target the scene pass tried, in order.
    pub unifications: Vec<ModeUnification>,
    /// Kernel modes of the full scene.
    pub modes_full: KernelModes,
    /// Kernel modes after the per-material pass alone.
    pub modes_per_material: KernelModes,
    /// Kernel modes of the result.
    pub modes: KernelModes,
}

/// The constraints a scene material puts on its simplification (module doc).
pub fn constraints(m: &crate::material::SceneMaterial) -> Constraints {
    let mapped = m.source == MaterialSource::MetallicRoughness;
    Constraints {
        fixed_alpha: mapped,
        textured_reflectance: mapped && m.base_color_texture.is_some(),
    }
}

/// One axis of the scene pass: its name, the targets in the order tried (each with the
/// decision label), how to read it and how to set it.
struct Axis {
    name: &'static str,
    targets: [(&'static str, &'static str); 2],
    get: fn(&MaterialDesc) -> String,
    set: fn(&MaterialDesc, &str) -> MaterialDesc,
}

const AXES: [Axis; 2] = [
    Axis {
        name: "Fresnel",
        targets: [
            ("Schlick", "scene: Fresnel → Schlick (uniform)"),
            ("Exact", "scene: Fresnel → exact (uniform)"),
        ],
        get: |d| format!("{:?}", d.fresnel),
        set: |d, t| MaterialDesc {
            fresnel: if t == "Schlick" {
                FresnelMode::Schlick
            } else {
                FresnelMode::Exact
            },
            ..d.clone()
        },
    },
    Axis {
        name: "masking",
        targets: [
            ("SmithSeparable", "scene: masking → separable (uniform)"),
            ("SmithCorrelated", "scene: masking → correlated (uniform)"),
        ],
        get: |d| format!("{:?}", d.masking),
        set: |d, t| MaterialDesc {
            masking: if t == "SmithSeparable" {
                Masking::SmithSeparable
            } else {
                Masking::SmithCorrelated
            },
            ..d.clone()
        },
    },
];

/// The scene pass (module doc) over the per-material results `out` of `scene`'s materials:
/// errors with `strata²` samples per view direction, CPU cost by `cost`.
pub fn unify_modes(
    scene: &Scene,
    out: &mut [MaterialSimplification],
    tol: f64,
    strata: usize,
    cost: impl Fn(&specula_brdf::Bsdf) -> f64 + Sync,
) -> Vec<ModeUnification> {
    let mut tried = Vec::new();
    for axis in &AXES {
        let values = |out: &[MaterialSimplification]| {
            let mut v: Vec<String> = out
                .iter()
                .filter(|r| r.result.desc.uses_microfacet())
                .map(|r| (axis.get)(&r.result.desc))
                .collect();
            v.sort();
            v.dedup();
            v
        };
        if values(out).len() <= 1 {
            continue;
        }
        for (target, label) in axis.targets {
            let movers: Vec<usize> = (0..out.len())
                .filter(|&i| {
                    let d = &out[i].result.desc;
                    d.uses_microfacet() && (axis.get)(d) != target
                })
                .collect();
            let measured: Vec<(usize, MaterialDesc, specula_brdf::simplify::ApproxError)> = movers
                .par_iter()
                .map(|&i| {
                    let r = &out[i];
                    let c = constraints(&scene.materials[r.index]);
                    let candidate = (axis.set)(&r.result.desc, target);
                    let e = constrained_error(&r.full, &candidate, &c, strata);
                    (i, candidate, e)
                })
                .collect();
            let accepted = measured
                .iter()
                .all(|(_, _, e)| e.shape < tol && e.albedo < tol);
            tried.push(ModeUnification {
                axis: axis.name,
                target: target.to_string(),
                changes: measured
                    .iter()
                    .map(|(i, _, e)| (out[*i].index, *e))
                    .collect(),
                accepted,
            });
            if !accepted {
                continue;
            }
            for (i, candidate, error) in measured {
                let r = &mut out[i];
                let before = cost(&r.result.desc.build());
                let after = cost(&candidate.build());
                r.result.decisions.push(Decision {
                    change: label,
                    error,
                    cost: (before, after),
                    accepted: true,
                });
                r.result.desc = candidate;
            }
            break;
        }
    }
    tried
}

/// Replaces every material of `scene` by its simplification within `tol`, per material (in
/// parallel, rayon; each decision compares two timings taken back to back on one thread) and
/// then per scene ([`unify_modes`]).
pub fn simplify_materials(scene: &mut Scene, tol: f64) -> SceneSimplification {
    let mut out: Vec<MaterialSimplification> = scene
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
    let modes_full = KernelModes::of(out.iter().map(|r| &r.full));
    let modes_per_material = KernelModes::of(out.iter().map(|r| &r.result.desc));
    let unifications = unify_modes(scene, &mut out, tol, STRATA, measured_cost);
    for r in &out {
        scene.materials[r.index].desc = r.result.desc.clone();
    }
    SceneSimplification {
        modes: KernelModes::of(out.iter().map(|r| &r.result.desc)),
        materials: out,
        unifications,
        modes_full,
        modes_per_material,
    }
}
