//! glTF features on small hand-made files: normal generation, node transforms (inverse
//! transpose, mirroring, hierarchy), strips/fans, skipped and dropped primitives, lights, the
//! framing camera, the metallic–roughness mapping, textures and tangents.

mod common;

use common::{Doc, base64, one_mesh, scratch, write};
use glam::Vec3;
use serde_json::json;
use specula_brdf::BsdfKind;
use specula_scene::{CameraSource, LightKind, MaterialSource, Scene};

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

/// Geometric unit normal of triangle `t`.
fn geometric(s: &Scene, t: usize) -> Vec3 {
    let [a, b, c] = s.indices[t].map(|i| v3(s.positions[i as usize]));
    (b - a).cross(c - a).normalize()
}

fn load(name: &str, doc: &serde_json::Value) -> Scene {
    let dir = scratch(name);
    let s = Scene::load(write(&dir, &format!("{name}.gltf"), doc)).unwrap();
    std::fs::remove_dir_all(dir).ok();
    s
}

#[test]
fn missing_normals_are_area_weighted() {
    // A roof: two triangles sharing the ridge edge (vertices 0 and 1), one four times the area.
    let p = [
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 0.0],
        [-4.0, -3.0, 0.0],
    ];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    let idx = d.indices(&[0, 1, 2, 1, 0, 3]);
    let s = load(
        "normals",
        &one_mesh(
            &d,
            json!({"POSITION": pos}),
            Some(idx),
            json!({}),
            json!({}),
            json!({}),
        ),
    );
    assert_eq!(s.triangle_count(), 2);
    let n_small = Vec3::new(1.0, 1.0, 0.0).normalize();
    let n_big = Vec3::new(-4.0, 4.0, 0.0).normalize();
    // Each face adds its area vector (length 2A): (1, 1, 0) and (−4, 4, 0).
    let expect_ridge = Vec3::new(-3.0, 5.0, 0.0).normalize();
    let by_pos = |q: [f32; 3]| s.normals[s.positions.iter().position(|x| *x == q).unwrap()];
    assert!(
        close(v3(by_pos(p[0])), expect_ridge),
        "{:?} vs {expect_ridge}",
        by_pos(p[0])
    );
    assert!(close(v3(by_pos(p[2])), n_small));
    assert!(close(v3(by_pos(p[3])), n_big));
    for t in 0..2 {
        let g = geometric(&s, t);
        assert!(
            g.dot(v3(s.normals[s.indices[t][0] as usize])) > 0.0,
            "generated normals face the front"
        );
    }
}

#[test]
fn normals_use_the_inverse_transpose_and_mirrors_flip_winding() {
    // The plane x + y = 1 with its normal given; node scale y × 4 makes it x + y/4 = 1.
    let p = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]];
    let n = [[
        std::f32::consts::FRAC_1_SQRT_2,
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
    ]; 3];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    let nrm = d.floats(&n);
    let attrs = json!({"POSITION": pos, "NORMAL": nrm});
    for (name, scale, expect) in [
        (
            "scaled",
            [1.0, 4.0, 1.0],
            Vec3::new(1.0, 0.25, 0.0).normalize(),
        ),
        (
            "mirrored",
            [-1.0, 4.0, 1.0],
            Vec3::new(-1.0, 0.25, 0.0).normalize(),
        ),
    ] {
        let s = load(
            name,
            &one_mesh(
                &d,
                attrs.clone(),
                None,
                json!({"scale": scale}),
                json!({}),
                json!({}),
            ),
        );
        for v in &s.normals {
            assert!(close(v3(*v), expect), "{name}: {v:?} vs {expect}");
        }
        // The triangle winds counter-clockwise around its normal after the transform.
        let g = geometric(&s, 0);
        let given = Vec3::from_array(n[0]);
        assert!(
            g.dot(expect) > 0.999,
            "{name}: geometric {g} vs shading {expect}"
        );
        assert!(given.dot(Vec3::new(1.0, 1.0, 0.0)) > 0.0);
    }
}

#[test]
fn node_hierarchy_composes_transforms() {
    let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    // Parent: translate (10, 0, 0) by matrix; child: rotate 90° about Z.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let doc = d.doc(json!({
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1], "children": [1]},
            {"rotation": [0.0, 0.0, h, h], "mesh": 0}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}}]}]
    }));
    let s = load("hierarchy", &doc);
    let mut got: Vec<Vec3> = s.positions.iter().map(|p| v3(*p)).collect();
    got.sort_by(|a, b| a.y.total_cmp(&b.y).then(a.x.total_cmp(&b.x)));
    let expect = [
        Vec3::new(10.0, 0.0, 0.0),
        Vec3::new(9.0, 0.0, 0.0),
        Vec3::new(10.0, 1.0, 0.0),
    ];
    let mut expect = expect.to_vec();
    expect.sort_by(|a, b| a.y.total_cmp(&b.y).then(a.x.total_cmp(&b.x)));
    for (g, e) in got.iter().zip(&expect) {
        assert!(close(*g, *e), "{g} vs {e}");
    }
}

#[test]
fn strips_and_fans_become_front_facing_lists() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 2.0, 0.0],
    ];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    let s = load(
        "strip",
        &one_mesh(
            &d,
            json!({"POSITION": pos}),
            None,
            json!({}),
            json!({"mode": 5}),
            json!({}),
        ),
    );
    assert_eq!(s.triangle_count(), 3);
    for t in 0..3 {
        assert!(close(geometric(&s, t), Vec3::Z), "strip triangle {t}");
    }
    let fan = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let mut d = Doc::default();
    let pos = d.floats(&fan);
    let s = load(
        "fan",
        &one_mesh(
            &d,
            json!({"POSITION": pos}),
            None,
            json!({}),
            json!({"mode": 6}),
            json!({}),
        ),
    );
    assert_eq!(s.triangle_count(), 3);
    for t in 0..3 {
        assert!(close(geometric(&s, t), Vec3::Z), "fan triangle {t}");
    }
}

#[test]
fn points_and_lines_are_skipped_and_degenerate_triangles_dropped() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
    ];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    // Triangle 1 repeats an index, triangle 2 is collinear: both dropped.
    let idx = d.indices(&[0, 1, 2, 0, 0, 1, 0, 1, 3]);
    let doc = d.doc(json!({
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": pos}, "mode": 0},
            {"attributes": {"POSITION": pos}, "mode": 1},
            {"attributes": {"POSITION": pos}, "indices": idx}
        ]}]
    }));
    let s = load("skips", &doc);
    assert_eq!(s.triangle_count(), 1);
    assert_eq!(s.report.skipped_primitives, 2);
    assert_eq!(s.report.degenerate_triangles, 2);
    assert!(
        s.report
            .warnings
            .iter()
            .any(|w| w.contains("Points primitive skipped")),
        "{:?}",
        s.report.warnings
    );
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.materials[0].source, MaterialSource::Default);
}

#[test]
fn punctual_lights_and_framing_camera() {
    let p = [[-1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [1.0, 2.0, -1.0]];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let doc = d.doc(json!({
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 20.0, "name": "bulb"},
            {"type": "spot", "intensity": 5.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.4}},
            {"type": "directional", "intensity": 3.0}
        ]}},
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"mesh": 0},
            {"translation": [0.0, 5.0, 0.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"translation": [1.0, 2.0, 3.0], "rotation": [-h, 0.0, 0.0, h], "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"rotation": [-h, 0.0, 0.0, h], "extensions": {"KHR_lights_punctual": {"light": 2}}}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}}]}]
    }));
    let s = load("lights", &doc);
    assert_eq!(s.lights.len(), 3);
    assert_eq!(s.lights[0].name, "bulb");
    assert_eq!(s.lights[0].kind, LightKind::Point);
    assert_eq!(s.lights[0].color, [1.0, 0.5, 0.25]);
    assert!(close(s.lights[0].position, Vec3::new(0.0, 5.0, 0.0)));
    assert_eq!(
        s.lights[1].kind,
        LightKind::Spot {
            inner_cone: 0.2,
            outer_cone: 0.4
        }
    );
    assert!(close(s.lights[1].position, Vec3::new(1.0, 2.0, 3.0)));
    assert!(
        close(s.lights[1].direction, Vec3::NEG_Y),
        "{}",
        s.lights[1].direction
    );
    assert_eq!(s.lights[2].kind, LightKind::Directional);
    assert_eq!(s.lights[2].intensity, 3.0);

    // No camera in the file: the framing camera sees every corner of the bounds.
    assert_eq!(s.camera.source, CameraSource::Framing);
    let (lo, hi) = s.bounds();
    let c = s.camera;
    let t = (0.5 * c.yfov).tan();
    for k in 0..8 {
        let corner = Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let v = corner - c.position;
        let z = v.dot(c.forward);
        assert!(z > 0.0);
        assert!(
            v.dot(c.up).abs() / z < t,
            "corner {corner} outside the vertical field of view"
        );
        assert!(
            v.dot(c.right()).abs() / z < t,
            "corner {corner} outside a square image"
        );
    }
}

/// A 2 × 2 PNG as a data URI.
fn png_uri() -> String {
    let img = image::RgbaImage::from_fn(2, 2, |x, y| {
        image::Rgba([(x * 255) as u8, (y * 255) as u8, 128, 255])
    });
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    format!("data:image/png;base64,{}", base64(&bytes))
}

#[test]
fn metallic_roughness_mapping_and_textures() {
    let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let mut d = Doc::default();
    let pos = d.floats(&p);
    let tex = d.floats(&uv);
    let prims: Vec<serde_json::Value> = (0..6)
        .map(|m| json!({"attributes": {"POSITION": pos, "TEXCOORD_0": tex}, "material": m}))
        .collect();
    let doc = d.doc(json!({
        "extensionsUsed": ["KHR_materials_ior", "KHR_materials_transmission", "KHR_materials_specular", "KHR_materials_emissive_strength"],
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": prims}],
        "images": [{"uri": png_uri()}],
        "samplers": [{"wrapS": 33071, "wrapT": 33648}],
        "textures": [{"source": 0, "sampler": 0}],
        "materials": [
            {"name": "metal", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.6, 0.3, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.5}},
            {"name": "glass", "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 0.2},
             "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.33}}},
            {"name": "half-specular", "pbrMetallicRoughness": {"metallicFactor": 0.2},
             "extensions": {"KHR_materials_specular": {"specularFactor": 0.5}}},
            {"name": "lamp", "emissiveFactor": [1.0, 1.0, 1.0],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}},
            {"name": "textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0},
             "normalTexture": {"index": 0, "scale": 0.7}},
            {"name": "spec default", "pbrMetallicRoughness": {}}
        ]
    }));
    let s = load("mapping", &doc);
    let m = &s.materials;
    assert!(
        m.iter()
            .all(|m| m.source == MaterialSource::MetallicRoughness)
    );
    assert_eq!(m[0].desc.bsdf, BsdfKind::Conductor);
    assert_eq!(m[0].desc.reflectance, Some([0.9, 0.6, 0.3]));
    assert_eq!(m[0].desc.alpha, [0.25, 0.25]);
    assert_eq!(m[1].desc.bsdf, BsdfKind::Dielectric);
    assert_eq!(m[1].desc.int_ior, 1.33);
    // α = r² = 0.2² in f32 (one product, 1 ulp ≈ 4e-9); η from F0 = 0.02 through a square
    // root and a division (≲ 1e-6 relative of η ≈ 1.33; 1e-4 absolute is a loose bound).
    assert!((m[1].desc.alpha[0] - 0.04).abs() < 1e-6);
    assert_eq!(m[2].desc.bsdf, BsdfKind::Plastic);
    let sq = (0.04f32 * 0.5).sqrt();
    assert!((m[2].desc.int_ior - (1.0 + sq) / (1.0 - sq)).abs() < 1e-4);
    assert_eq!(m[3].emission, [4.0; 3]);
    // glTF's default metallicFactor is 1: a material without pbrMetallicRoughness is a metal.
    assert_eq!(m[5].desc.bsdf, BsdfKind::Conductor);

    // One image used as baseColor (sRGB) and normal map (linear): two textures.
    assert_eq!(s.textures.len(), 2);
    let base = &s.textures[m[4].base_color_texture.unwrap() as usize];
    let normal = &s.textures[m[4].normal_texture.unwrap() as usize];
    assert!(base.srgb && !normal.srgb);
    assert_eq!((base.width, base.height), (2, 2));
    assert_eq!(
        base.wrap,
        [
            specula_scene::Wrap::ClampToEdge,
            specula_scene::Wrap::MirroredRepeat
        ]
    );
    assert_eq!(m[4].normal_scale, 0.7);
    let g = m[4].gpu_textures();
    assert_eq!(g.normal_texture, m[4].normal_texture.unwrap());
    assert_eq!(
        g.flags & specula_scene::material::MATERIAL_FLAG_TEXTURED_BSDF,
        1
    );

    // A normal map needs tangents: generated, unit, orthogonal to the normal, along +U = +X.
    // Here v grows along +Y, and glTF's v runs down the image, so "up the image" (the normal
    // map's +Y, the bitangent −∂p/∂v) is −Y = w · (n × t): w = −1.
    assert_eq!(s.tangents.len(), s.positions.len());
    for (t, n) in s.tangents.iter().zip(&s.normals) {
        let tv = Vec3::new(t[0], t[1], t[2]);
        assert!((tv.length() - 1.0).abs() < 1e-5 && tv.dot(v3(*n)).abs() < 1e-5);
        assert!(close(tv, Vec3::X) && t[3] == -1.0, "{t:?}");
    }
    let uvs: Vec<[f32; 2]> = s.uvs.iter().copied().take(3).collect();
    assert!(uvs.iter().all(|u| uv.contains(u)));

    // The emissive triangle is the only emitter: Φ = π A L, A = 1/2, L = 4.
    assert_eq!(s.emitters.len(), 1);
    let e = s.emitters.emitters[0];
    assert_eq!(s.material_ids[e.triangle as usize], 3);
    assert!((e.power - std::f32::consts::PI * 0.5 * 4.0).abs() < 1e-4);
}
