//! The bundled scenes load as documented: the showcase (one sphere per BSDF model, ground, area
//! light, camera, sky map), its GLB twin, and the furnace (data-URI buffer).

mod common;

use common::{assets, scratch};
use glam::Vec3;
use specula_brdf::BsdfKind;
use specula_scene::{CameraSource, EnvironmentKind, MaterialSource, Scene};

/// 5 UV spheres of 48 × 24 quads minus the 2 × 48 pole triangles, plus two 2-triangle quads.
const SHOWCASE_TRIANGLES: usize = 5 * (48 * 24 * 2 - 2 * 48) + 4;

#[test]
fn showcase_loads_with_every_model() {
    let s = Scene::load(assets().join("showcase.gltf")).unwrap();
    assert_eq!(s.triangle_count(), SHOWCASE_TRIANGLES);
    assert_eq!(s.report.degenerate_triangles, 0);
    assert!(s.report.warnings.is_empty(), "{:?}", s.report.warnings);
    let kinds: Vec<(&str, BsdfKind)> = s
        .materials
        .iter()
        .map(|m| (m.name.as_str(), m.desc.bsdf))
        .collect();
    assert_eq!(
        kinds,
        vec![
            ("diffuse", BsdfKind::Diffuse),
            ("oren_nayar", BsdfKind::OrenNayar),
            ("gold", BsdfKind::Conductor),
            ("glass", BsdfKind::Dielectric),
            ("plastic", BsdfKind::Plastic),
            ("ground", BsdfKind::Diffuse),
            ("light", BsdfKind::Diffuse),
        ]
    );
    assert!(
        s.materials
            .iter()
            .all(|m| m.source == MaterialSource::Extras)
    );
    assert_eq!(s.materials[2].desc.metal.as_deref(), Some("Au"));
    assert_eq!(s.materials[1].desc.sigma, 0.5);

    // The area light: a 1.2 × 1.2 quad, emission (1, 0.95, 0.9) × strength 10, facing down.
    assert_eq!(s.emitters.len(), 2);
    let area: f32 = s.emitters.emitters.iter().map(|e| e.area).sum();
    // f32 cross products and sums of O(1) values: rounding ≲ 1e-6; 1e-4 is 100× that and
    // far below a wrong quad (a missing triangle halves the area).
    assert!((area - 1.44).abs() < 1e-4, "{area}");
    let lum = 10.0 * (0.2126 + 0.7152 * 0.95 + 0.0722 * 0.9);
    // Φ = π A L_lum ≈ 43: f32 rounding ≲ 1e-5; 1e-3 (2e-5 relative) leaves 100× margin.
    assert!((s.emitters.total_power - std::f32::consts::PI * 1.44 * lum).abs() < 1e-3);
    for e in &s.emitters.emitters {
        let [a, b, c] =
            s.indices[e.triangle as usize].map(|i| Vec3::from_array(s.positions[i as usize]));
        let n = (b - a).cross(c - a).normalize();
        // Normals and camera vectors from normalised f32 products: ≲ 1e-6; 1e-5 leaves margin.
        assert!((n - Vec3::NEG_Y).length() < 1e-5, "light faces down: {n}");
        assert_eq!(s.material_ids[e.triangle as usize], 6);
        assert_eq!(s.emitters.pmf_of_triangle(e.triangle), 0.5);
    }

    assert_eq!(s.camera.source, CameraSource::Gltf(0));
    assert_eq!(s.camera.aspect, Some(1.5));
    assert!((s.camera.position - Vec3::new(0.0, 1.8, 7.5)).length() < 1e-6);
    let to_target = (Vec3::new(0.0, 0.5, 0.0) - s.camera.position).normalize();
    assert!((s.camera.forward - to_target).length() < 1e-5);
    match &s.environment.kind {
        EnvironmentKind::Map(m) => assert_eq!((m.width, m.height), (128, 64)),
        other => panic!("expected the sky map, got {other:?}"),
    }

    s.bvh.validate(&s.positions, &s.indices).unwrap();
    assert!(
        s.gpu_bytes_per_triangle() < 100.0,
        "{}",
        s.gpu_bytes_per_triangle()
    );
    for n in &s.normals {
        // Generated normals are normalised in f32: |n| = 1 to ≲ 1e-6.
        assert!((Vec3::from_array(*n).length() - 1.0).abs() < 1e-5);
    }
    assert!(s.tangents.is_empty(), "no normal map, no tangents");

    // The centre ray hits the middle (gold) sphere, scaled 0.5 at (0, 0.5, 0).
    let hit = s
        .intersect(s.camera.position, s.camera.forward, f32::MAX)
        .unwrap();
    assert_eq!(s.material_ids[hit.triangle as usize], 2);
    let p = s.camera.position + s.camera.forward * hit.t;
    // A facet of the 48 × 24 UV sphere (quads of π/24 × π/24) lies inside the sphere by at
    // most r(1 − cos²(π/48)) ≈ 0.5 · 4.3e-3 = 2.1e-3 at its centre; 0.01 is that plus margin,
    // and still far from the next surface the ray could hit (the floor, 0.5 below).
    assert!(
        ((p - Vec3::new(0.0, 0.5, 0.0)).length() - 0.5).abs() < 0.01,
        "{p}"
    );
    // Straight down onto the top of the Oren–Nayar sphere (centre (−1.2, 0.5, 0), radius 0.5).
    let hit = s
        .intersect(Vec3::new(-1.2, 2.0, 0.0), Vec3::NEG_Y, f32::MAX)
        .unwrap();
    assert_eq!(s.material_ids[hit.triangle as usize], 1);
    // The ray passes through the pole vertex at y = 1 (t = 1 to f32 rounding of the
    // transformed vertex, ~1e-7); the first ring below it sits at 1 − 0.5(1 − cos(π/24)) =
    // 0.9957, so 1e-3 tells the pole from a facet under it.
    assert!((hit.t - 1.0).abs() < 1e-3, "{}", hit.t);
}

/// Writes the showcase as a GLB (JSON chunk + BIN chunk) and checks it loads identically.
#[test]
fn glb_twin_matches_gltf() {
    let dir = scratch("glb");
    std::fs::copy(assets().join("sky.hdr"), dir.join("sky.hdr")).unwrap();
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(assets().join("showcase.gltf")).unwrap()).unwrap();
    let bin = std::fs::read(assets().join("showcase.bin")).unwrap();
    json["buffers"] = serde_json::json!([{"byteLength": bin.len()}]);
    let mut j = serde_json::to_vec(&json).unwrap();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut b = bin.clone();
    while b.len() % 4 != 0 {
        b.push(0);
    }
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(((12 + 8 + j.len() + 8 + b.len()) as u32).to_le_bytes());
    glb.extend((j.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&j);
    glb.extend((b.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(&b);
    let path = dir.join("showcase.glb");
    std::fs::write(&path, glb).unwrap();
    let a = Scene::load(assets().join("showcase.gltf")).unwrap();
    let g = Scene::load(&path).unwrap();
    assert_eq!(a.positions, g.positions);
    assert_eq!(a.indices, g.indices);
    assert_eq!(a.material_ids, g.material_ids);
    assert_eq!(a.materials, g.materials);
    assert_eq!(a.bvh.nodes, g.bvh.nodes);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn furnace_is_one_white_lambert_sphere_in_a_white_environment() {
    let s = Scene::load(assets().join("furnace.gltf")).unwrap();
    assert_eq!(s.triangle_count(), 32 * 16 * 2 - 2 * 32);
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.materials[0].desc.bsdf, BsdfKind::Diffuse);
    assert_eq!(s.materials[0].desc.reflectance, Some([1.0; 3]));
    assert!(s.emitters.is_empty() && s.lights.is_empty());
    assert_eq!(s.environment.kind, EnvironmentKind::Constant([1.0; 3]));
    assert_eq!(s.camera.source, CameraSource::Gltf(0));
    let (lo, hi) = s.bounds();
    // The unit box's corners through the node transform in f32: ≲ 1e-6.
    assert!((lo + Vec3::ONE).length() < 1e-5 && (hi - Vec3::ONE).length() < 1e-5);
    s.bvh.validate(&s.positions, &s.indices).unwrap();
}

#[path = "../examples/make_default_scene.rs"]
#[allow(dead_code, reason = "only the scene writers are used here")]
mod make_default_scene;

/// The committed assets are exactly what `examples/make_default_scene.rs` writes.
#[test]
fn assets_match_their_generator() {
    let dir = scratch("regen");
    make_default_scene::showcase(&dir);
    make_default_scene::furnace(&dir);
    for f in ["showcase.gltf", "showcase.bin", "sky.hdr", "furnace.gltf"] {
        let committed = std::fs::read(assets().join(f)).unwrap();
        let fresh = std::fs::read(dir.join(f)).unwrap();
        assert!(
            committed == fresh,
            "{f} differs from the generator's output: re-run make_default_scene"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}
