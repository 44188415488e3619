//! Valid files read correctly (`tests/data/good/`, written by `examples/make_good_corpus.rs`):
//! sparse accessors, COLOR_0, default morph weights, TEXCOORD_1 with KHR_texture_transform and
//! KHR_mesh_quantization each load to the values the glTF 2.0 specification defines. The
//! expected values are exact in f32 (sums and products of small dyadic numbers) except where a
//! tolerance says why.

use specula_scene::Scene;
use std::path::{Path, PathBuf};

fn good(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/good")
        .join(name);
    Scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn sorted(mut v: Vec<[f32; 3]>) -> Vec<[f32; 3]> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

#[test]
fn sparse_accessor_substitutes_values() {
    let s = good("sparse.gltf");
    assert_eq!(
        sorted(s.positions.clone()),
        vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0]]
    );
    let s = good("sparse_no_view.gltf");
    assert_eq!(
        sorted(s.positions.clone()),
        vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
    );
    assert!(s.report.warnings.is_empty(), "{:?}", s.report.warnings);
}

#[test]
fn vertex_colours_reach_the_scene() {
    let s = good("vertex_colors.gltf");
    // Normalized u8: c / 255 (glTF 2.0 §3.11); 51 / 255 = 0.2 up to f32 rounding (1 ulp).
    assert_eq!(s.colors.len(), s.positions.len());
    assert_eq!(s.colors[0], [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(s.colors[1], [0.0, 1.0, 0.0, 1.0]);
    assert!((s.colors[2][3] - 0.2).abs() < 1e-7 && s.colors[2][2] == 1.0);
    // No material: the default one, whose base colour COLOR_0 multiplies (no warning).
    assert!(s.report.warnings.is_empty(), "{:?}", s.report.warnings);
}

/// Writes `d` (a good-corpus document changed by a test) beside nothing else and loads it.
fn load_json(name: &str, d: &serde_json::Value) -> Scene {
    let dir = std::env::temp_dir().join(format!("specula-valid-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_string(d).unwrap()).unwrap();
    let s = Scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    std::fs::remove_dir_all(&dir).ok();
    s
}

fn good_json(name: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/good")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The renderers apply COLOR_0 to glTF base colours only: on an explicit extras.brdf BSDF it is
/// not applied, and the load report says so.
#[test]
fn vertex_colours_on_an_explicit_bsdf_are_reported() {
    let mut d = good_json("vertex_colors.gltf");
    d["materials"] = serde_json::json!([{"name": "explicit",
        "extras": {"brdf": {"bsdf": "diffuse", "reflectance": [0.5, 0.5, 0.5]}}}]);
    d["meshes"][0]["primitives"][0]["material"] = serde_json::json!(0);
    let s = load_json("explicit_colors", &d);
    assert!(
        s.report
            .warnings
            .iter()
            .any(|w| w.contains("COLOR_0 is not applied") && w.contains("extras.brdf")),
        "{:?}",
        s.report.warnings
    );
}

/// A slot reading TEXCOORD_2 (valid glTF; the renderers carry two sets) is reported.
#[test]
fn a_third_uv_set_is_reported() {
    let mut d = good_json("texcoord1_transform.gltf");
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_2"] = serde_json::json!(2);
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"]
        ["texCoord"] = serde_json::json!(2);
    let s = load_json("texcoord2", &d);
    assert!(
        s.report
            .warnings
            .iter()
            .any(|w| w.contains("TEXCOORD_2") && w.contains("baseColorTexture")),
        "{:?}",
        s.report.warnings
    );
}

/// The quads both renderers draw (`crates/gpu/tests/gltf_features.rs`) load as their
/// parameters say, without warnings.
#[test]
fn renderer_quads_load_their_parameters() {
    for name in [
        "quad_colors_u8.gltf",
        "quad_colors_float.gltf",
        "quad_texcoord1.gltf",
        "quad_transform.gltf",
    ] {
        let s = good(name);
        assert!(
            s.report.warnings.is_empty(),
            "{name}: {:?}",
            s.report.warnings
        );
        assert_eq!(s.positions.len(), 4, "{name}");
        assert_eq!(s.indices.len(), 2, "{name}");
    }
    // Normalized u8: exactly c / 255 in f32 for these values (0, 51, 153, 255).
    let s = good("quad_colors_u8.gltf");
    assert_eq!(s.colors[1], [1.0, 1.0, 153.0 / 255.0, 1.0]);
    let s = good("quad_colors_float.gltf");
    assert_eq!(s.colors[2], [0.75, 0.375, 0.5, 1.0], "RGB gets alpha 1");
    let s = good("quad_texcoord1.gltf");
    assert_eq!(s.materials[0].base_color_uv.tex_coord, 1);
    assert!(s.materials[0].base_color_uv.is_identity());
    assert_eq!(s.uvs1[2], [1.0, 0.0]);
    let s = good("quad_transform.gltf");
    let t = s.materials[0].base_color_uv;
    assert_eq!(
        (t.tex_coord, t.offset, t.rotation, t.scale),
        (1, [0.25, 0.5], 0.4, [1.5, 0.75])
    );
}

#[test]
fn default_morph_weights_are_applied() {
    let s = good("morph_weights.gltf");
    // p = p0 + 0.5 · (0, 0, 1) for every vertex.
    assert!(s.positions.iter().all(|p| p[2] == 0.5), "{:?}", s.positions);
    assert!(s.report.warnings.is_empty(), "{:?}", s.report.warnings);
}

#[test]
fn second_uv_set_and_texture_transform_are_read() {
    let s = good("texcoord1_transform.gltf");
    assert_eq!(s.uvs1.len(), s.positions.len());
    let mut uv1 = s.uvs1.clone();
    uv1.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(uv1, vec![[0.5, 0.5], [0.5, 0.75], [0.75, 0.5]]);
    let t = s.materials[0].base_color_uv;
    // The extension's texCoord (1) overrides the textureInfo's (0).
    assert_eq!(t.tex_coord, 1);
    assert_eq!(
        (t.offset, t.rotation, t.scale),
        ([0.5, 0.0], 0.25, [2.0, 3.0])
    );
    // Both renderers apply the set and the transform: nothing to warn about.
    assert!(s.report.warnings.is_empty(), "{:?}", s.report.warnings);
}

#[test]
fn quantized_attributes_are_dequantized() {
    let s = good("quantized.gltf");
    // SHORT positions (0, 2) × node scale 0.5 → (0, 1).
    assert_eq!(
        sorted(s.positions.clone()),
        vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
    );
    // Normalized BYTE 127 → 1.0 exactly; then normalised.
    assert!(
        s.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]),
        "{:?}",
        s.normals
    );
    let mut uv = s.uvs.clone();
    uv.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(uv, vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]);
}

#[path = "../examples/make_good_corpus.rs"]
#[allow(
    dead_code,
    reason = "only `write_corpus` and `documents` are used here"
)]
mod make_good_corpus;

/// The committed files are exactly what the generator writes, and each is listed above.
#[test]
fn corpus_matches_its_generator() {
    let dir: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort_unstable();
    let mut expected: Vec<String> = make_good_corpus::documents()
        .into_iter()
        .map(|(n, _)| n.to_string())
        .collect();
    expected.sort_unstable();
    assert_eq!(names, expected);
    for (name, d) in make_good_corpus::documents() {
        let fresh = serde_json::to_string_pretty(&d).unwrap() + "\n";
        let committed = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(
            fresh == committed,
            "{name} differs: re-run make_good_corpus"
        );
    }
}
