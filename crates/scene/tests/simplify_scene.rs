//! Simplification per scene (`specula_scene::simplify`): the scene pass makes a kernel mode
//! that the per-material pass split uniform again, toward the approximation when every
//! material stays within TOL, else back to the full mode, and never leaves a material above
//! TOL.

mod common;

use common::assets;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::simplify::{STRATA, Simplified, constrained_error, simplify};
use specula_scene::Scene;
use specula_scene::simplify::{
    KernelModes, MaterialSimplification, constraints, simplify_materials, unify_modes,
};

const TOL: f64 = 0.05;

#[test]
fn showcase_fresnel_split_is_made_uniform_within_tol() {
    let full = Scene::load(assets().join("showcase.gltf")).unwrap();
    let mut simple = full.clone();
    let s = simplify_materials(&mut simple, TOL);
    // The premise (measured: gold 1.45e-2 and glass 3.9e-2 take Schlick per material, the
    // plastic's 5.8e-2 exceeds TOL): the per-material pass splits the Fresnel axis.
    assert_eq!(
        s.modes_per_material.fresnels,
        vec![FresnelMode::Exact, FresnelMode::Schlick],
        "{}",
        s.modes_per_material
    );
    assert_eq!(s.modes_full.dynamic_axes(), 0, "{}", s.modes_full);
    // Schlick for all was tried first and refused because of the plastic alone.
    let first = &s.unifications[0];
    assert_eq!((first.axis, first.target.as_str()), ("Fresnel", "Schlick"));
    assert!(!first.accepted);
    let over: Vec<&str> = first
        .changes
        .iter()
        .filter(|(_, e)| e.worst() >= TOL)
        .map(|(i, _)| full.materials[*i].name.as_str())
        .collect();
    assert_eq!(over, vec!["plastic"]);
    // The result: one Fresnel mode, no axis decided per hit, as the per-material records say.
    assert_eq!(s.modes.dynamic_axes(), 0, "{}", s.modes);
    assert_eq!(
        s.modes,
        KernelModes::of(simple.materials.iter().map(|m| &m.desc))
    );
    // Every material's final model, re-measured against its full model with the same
    // quadrature (deterministic: same strata and seeds), is within TOL, and equals the error
    // its record reports.
    for (r, m) in s.materials.iter().zip(&full.materials) {
        let e = constrained_error(&m.desc, &r.result.desc, &constraints(m), STRATA);
        assert!(e.worst() < TOL, "{}: {e:?}", m.name);
        assert_eq!(e, r.result.error(), "{}", m.name);
    }
}

#[test]
fn a_mode_refused_for_cost_alone_is_made_uniform_toward_the_approximation() {
    // Two copies of the showcase gold: one took Schlick per material, the other refused it
    // (here by a cost function that calls Schlick slower); the gold's Schlick error is
    // 1.45e-2 < TOL, so the scene pass moves the second to Schlick too.
    let scene = Scene::load(assets().join("showcase.gltf")).unwrap();
    let gold = scene
        .materials
        .iter()
        .position(|m| m.name == "gold")
        .unwrap();
    let m = &scene.materials[gold];
    let c = constraints(m);
    let cheap = |b: &specula_brdf::Bsdf| {
        if format!("{b:?}").contains("Schlick") {
            1.0
        } else {
            2.0
        }
    };
    let dear = |b: &specula_brdf::Bsdf| {
        if format!("{b:?}").contains("Schlick") {
            2.0
        } else {
            1.0
        }
    };
    let record = |result: Simplified| MaterialSimplification {
        index: gold,
        name: m.name.clone(),
        full: m.desc.clone(),
        result,
    };
    let mut out = vec![
        record(simplify(&m.desc, TOL, &c, STRATA, cheap)),
        record(simplify(&m.desc, TOL, &c, STRATA, dear)),
    ];
    assert_eq!(out[0].result.desc.fresnel, FresnelMode::Schlick);
    assert_eq!(out[1].result.desc.fresnel, FresnelMode::Exact);
    let tried = unify_modes(&scene, &mut out, TOL, STRATA, cheap);
    assert_eq!(tried.len(), 1, "{tried:?}");
    assert!(
        tried[0].accepted && tried[0].target == "Schlick",
        "{tried:?}"
    );
    assert!(
        out.iter()
            .all(|r| r.result.desc.fresnel == FresnelMode::Schlick)
    );
    let d = out[1].result.decisions.last().unwrap();
    assert!(d.accepted && d.change.contains("Schlick"), "{d:?}");
    assert!(d.error.worst() < TOL, "{d:?}");
}
