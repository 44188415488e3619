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

/// A complete JPEG base-colour texture (glTF images are PNG or JPEG) loads with its size and
/// colours: a solid 64 × 64 JPEG of sRGB (200, 100, 50) at quality 95 decodes to within 2 levels
/// per channel (a flat block has only a DC coefficient, quantised by ≤ 2 at that quality), so the
/// mean linear colour is the sRGB decode of those levels within the slope of the curve times
/// 2/255. The document is the bad corpus's `truncated_jpeg.gltf` with its image made whole.
#[test]
fn a_complete_jpeg_texture_loads() {
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad/truncated_jpeg.gltf");
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&bad).expect("corpus file")).expect("json");
    let rgb = [200u8, 100, 50];
    let px: Vec<u8> = (0..64 * 64).flat_map(|_| rgb).collect();
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 95)
        .encode(&px, 64, 64, image::ExtendedColorType::Rgb8)
        .expect("encode");
    doc["images"][0]["uri"] =
        serde_json::json!(format!("data:image/jpeg;base64,{}", base64::encode(&jpeg)));
    let dir = std::env::temp_dir().join(format!("specula-jpeg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("jpeg.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).expect("json")).expect("write");
    let s = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(s.textures.len(), 1);
    let t = &s.textures[0];
    assert_eq!((t.width, t.height), (64, 64));
    assert!(t.srgb, "a base-colour texture is sRGB");
    let mean = t.mean_linear_rgb();
    for k in 0..3 {
        let c = f32::from(rgb[k]) / 255.0;
        let want = specula_scene::texture::srgb_to_linear(c);
        let slope = (specula_scene::texture::srgb_to_linear((c + 0.01).min(1.0)) - want) / 0.01;
        let tol = slope * 2.0 / 255.0 + 1e-6;
        assert!(
            (mean[k] - want).abs() <= tol,
            "channel {k}: mean {} vs {want} (tol {tol})",
            mean[k]
        );
    }
}
