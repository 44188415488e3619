//! The malformed-input corpus (`tests/data/bad/`, written by `examples/make_bad_corpus.rs`):
//! every file must load as a typed error — never a panic — whose message names the file and
//! the problem.

use specula_scene::{Environment, Scene, SceneError};
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad")
}

/// (file, substrings the message must contain).
const CASES: &[(&str, &[&str])] = &[
    ("truncated_json.gltf", &["invalid glTF", "JSON", "EOF"]),
    ("not_json.gltf", &["invalid glTF", "JSON"]),
    (
        "missing_buffer.gltf",
        &["buffer 0", "does_not_exist.bin", "cannot read"],
    ),
    (
        "short_buffer.gltf",
        &["buffer 0", "12 bytes", "byteLength is 44", "short"],
    ),
    (
        "accessor_out_of_bounds.gltf",
        &[
            "accessor 0 (POSITION)",
            "count 100",
            "36 bytes of bufferView 0",
        ],
    ),
    (
        "absurd_count.gltf",
        &["accessor 0 (POSITION)", "count 4000000000"],
    ),
    (
        "view_out_of_bounds.gltf",
        &[
            "accessor 0 (POSITION)",
            "bufferView 0",
            "exceeds buffer 0 of 44 bytes",
        ],
    ),
    (
        "index_out_of_range.gltf",
        &["mesh 0 primitive 0", "index 2 is 5", "only 3 vertices"],
    ),
    (
        "nan_position.gltf",
        &[
            "mesh 0 primitive 0",
            "vertex 1",
            "non-finite position",
            "NaN",
        ],
    ),
    (
        "inf_position.gltf",
        &[
            "mesh 0 primitive 0",
            "vertex 0",
            "non-finite position (inf, 0, 0)",
        ],
    ),
    (
        "indices_not_triangles.gltf",
        &["mesh 0 primitive 0", "2 indices", "not a multiple of 3"],
    ),
    (
        "wrong_position_type.gltf",
        &["accessor 0 (POSITION)", "expected type Vec3, got Vec2"],
    ),
    (
        "invalid_reference.gltf",
        &["invalid glTF", "validation", "attributes"],
    ),
    (
        "bad_material_extras.gltf",
        &[
            "material 0 \"glassy\"",
            "extras.brdf",
            "`bsdf`",
            "\"glass\"",
        ],
    ),
    (
        "bad_material_alpha.gltf",
        &[
            "material 0 \"rough\"",
            "extras.brdf",
            "`alpha`",
            "out of range",
        ],
    ),
    (
        "negative_emission.gltf",
        &["material 0 \"dark light\"", "emission", "≥ 0"],
    ),
    ("node_cycle.gltf", &["node 0", "reached twice", "cycle"]),
    ("infinite_transform.gltf", &["node 0", "non-finite"]),
    (
        "required_extension.gltf",
        &["unsupported glTF feature", "KHR_draco_mesh_compression"],
    ),
    ("sparse_accessor.gltf", &["accessor 0 (POSITION)", "sparse"]),
    ("corrupt_texture.gltf", &["image 0", "corrupt image"]),
    (
        "missing_environment.gltf",
        &[
            "extras.environment \"missing_sky.hdr\"",
            "missing_sky.hdr: cannot read",
        ],
    ),
    (
        "bad_base64.gltf",
        &["buffer 0", "invalid base64 character '*'"],
    ),
    (
        "glb_without_bin.glb",
        &["buffer 0", "BIN chunk", "has none"],
    ),
    ("glb_bad_length.glb", &["GLB", "header length"]),
    ("glb_version_1.glb", &["GLB", "version 1"]),
    ("glb_chunk_too_long.glb", &["GLB", "past the end"]),
    ("glb_header_only.glb", &["GLB", "truncated"]),
    (
        "corrupt_sky.hdr",
        &["environment map", "corrupt Radiance .hdr data"],
    ),
    (
        "huge_sky.hdr",
        &["environment texel count 9999800001 exceeds the limit"],
    ),
    (
        "not_an_image.hdr",
        &["environment map", "not a valid Radiance .hdr"],
    ),
    ("truncated.exr", &["environment map", "OpenEXR"]),
    (
        "sky.png",
        &["environment map", "unsupported extension \"png\""],
    ),
];

fn load_any(path: &Path) -> Result<(), SceneError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("gltf" | "glb") => Scene::load(path).map(drop),
        _ => Environment::load(path).map(drop),
    }
}

#[test]
fn every_corpus_file_fails_with_a_message_naming_file_and_problem() {
    let mut failures = Vec::new();
    for (file, needles) in CASES {
        let path = corpus().join(file);
        match load_any(&path) {
            Ok(()) => failures.push(format!("{file}: loaded without error")),
            Err(e) => {
                let msg = e.to_string();
                let mut missing: Vec<&str> = needles
                    .iter()
                    .copied()
                    .filter(|n| !msg.contains(n))
                    .collect();
                if !msg.contains(file) {
                    missing.push(file);
                }
                if !missing.is_empty() {
                    failures.push(format!("{file}: message {msg:?} lacks {missing:?}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn every_corpus_file_has_an_expectation() {
    let mut listed: Vec<&str> = CASES.iter().map(|c| c.0).collect();
    listed.sort_unstable();
    let mut files: Vec<String> = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort_unstable();
    assert_eq!(files, listed);
}

#[test]
fn errors_are_typed() {
    let e = Scene::load(corpus().join("bad_material_extras.gltf")).unwrap_err();
    match e {
        SceneError::Material {
            index,
            name,
            source,
            ..
        } => {
            assert_eq!((index, name.as_str()), (0, "glassy"));
            assert!(source.to_string().contains("`bsdf`"));
        }
        other => panic!("expected SceneError::Material, got {other:?}"),
    }
    assert!(matches!(
        Scene::load(corpus().join("missing_buffer.gltf")),
        Err(SceneError::Buffer { index: 0, .. })
    ));
    assert!(matches!(
        Scene::load(corpus().join("no_such_file.gltf")),
        Err(SceneError::Io { .. })
    ));
}

#[path = "../examples/make_bad_corpus.rs"]
#[allow(dead_code, reason = "only `write_corpus` is used here")]
mod make_bad_corpus;

/// The committed corpus is exactly what `examples/make_bad_corpus.rs` writes.
#[test]
fn corpus_matches_its_generator() {
    let dir = std::env::temp_dir().join(format!("specula-scene-{}-corpus", std::process::id()));
    make_bad_corpus::write_corpus(&dir);
    for (file, _) in CASES {
        let committed = std::fs::read(corpus().join(file)).unwrap();
        let fresh = std::fs::read(dir.join(file)).unwrap();
        assert!(
            committed == fresh,
            "{file} differs from the generator's output: re-run make_bad_corpus"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}
