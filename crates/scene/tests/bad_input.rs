//! The malformed-input corpus (`tests/data/bad/`, written by `examples/make_bad_corpus.rs`):
//! every file must load as a typed error — never a panic — whose message names the file and
//! the problem.

use specula_scene::{Environment, Scene, SceneError};
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad")
}

#[path = "data/bad_cases.rs"]
mod bad_cases;
use bad_cases::CASES;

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
