//! `specula raster` end to end on lavapipe (runs when `CI=true`, as the other GPU tests): a
//! bundled scene renders with a clean terminal (no `warning`/`error` line), and a scene whose
//! light overflows f32 (intensity f32::MAX, which glTF's rules allow) gets the NaN guard's one
//! `warning:` line naming the count, the first pixel and the material, and still writes its
//! image and exits 0.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("specula-raster-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn gpu_tests_on() -> bool {
    let on = std::env::var("CI").is_ok_and(|v| v == "true");
    if !on {
        eprintln!("skipping: GPU test (set CI=true)");
    }
    on
}

fn raster(scene: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_specula"))
        .args(["raster", "--width", "32", "--height", "18", "--out"])
        .arg(out)
        .arg(scene)
        .output()
        .expect("run specula")
}

#[test]
fn bundled_scene_renders_with_a_clean_terminal() {
    if !gpu_tests_on() {
        return;
    }
    let dir = scratch("showcase");
    let out = dir.join("showcase.png");
    let o = raster(&repo().join("assets/showcase.gltf"), &out);
    let err = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{err}");
    assert!(out.is_file(), "no image written");
    for line in err.lines().chain(stdout.lines()) {
        let l = line.to_lowercase();
        assert!(
            !l.contains("error") && !l.contains("warning"),
            "unexpected line: {line}"
        );
    }
}

#[test]
fn overflowing_light_is_reported_once() {
    if !gpu_tests_on() {
        return;
    }
    let dir = scratch("overflow");
    let text = std::fs::read_to_string(repo().join("assets/furnace.gltf")).expect("furnace");
    let mut doc: serde_json::Value = serde_json::from_str(&text).expect("json");
    let root = doc.as_object_mut().expect("object");
    // The unit sphere at the origin, seen from +4 z; the light 0.5 in front of it, so that
    // I/d² = 3.4·10³⁸ / 0.25 overflows on the sphere's front cap.
    root.insert(
        "extensions".into(),
        serde_json::json!({"KHR_lights_punctual": {"lights": [
            {"type": "point", "intensity": f32::MAX}
        ]}}),
    );
    root.insert(
        "extensionsUsed".into(),
        serde_json::json!(["KHR_lights_punctual"]),
    );
    let nodes = root["nodes"].as_array_mut().expect("nodes");
    nodes.push(serde_json::json!({
        "name": "too bright",
        "translation": [0.0, 0.0, 1.5],
        "extensions": {"KHR_lights_punctual": {"light": 0}}
    }));
    let light_node = nodes.len() - 1;
    root["scenes"][0]["nodes"]
        .as_array_mut()
        .expect("scene nodes")
        .push(light_node.into());
    let scene = dir.join("overflow.gltf");
    std::fs::write(&scene, doc.to_string()).expect("write scene");
    let out = dir.join("overflow.png");
    let o = raster(&scene, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(out.is_file(), "no image written");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    let w = warnings[0];
    assert!(
        w.contains("overflow.gltf") && w.contains("non-finite"),
        "{w}"
    );
    assert!(
        w.contains("material 0") || w.contains("material unknown"),
        "{w}"
    );
}
