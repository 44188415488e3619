//! `specula render` on bad inputs: non-zero exit, a message naming the file, no output file.
//! These cases fail before any GPU work (the output is checked and the scene and environment
//! are loaded before the device is created), so they need no adapter.

use std::path::{Path, PathBuf};
use std::process::Command;

fn specula() -> Command {
    Command::new(env!("CARGO_BIN_EXE_specula"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("specula-render-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs `specula render ARGS --out OUT`; returns (success, stderr).
fn render(args: &[&str], out: &Path) -> (bool, String) {
    let o = specula()
        .arg("render")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run specula");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn assert_no_output(dir: &Path) {
    let left: Vec<_> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "files left behind: {left:?}");
}

#[test]
fn missing_scene_file() {
    let dir = scratch("missing");
    let (ok, err) = render(&["no/such/scene.gltf"], &dir.join("out.png"));
    assert!(!ok, "must fail");
    assert!(err.contains("no/such/scene.gltf"), "{err}");
    assert_no_output(&dir);
}

#[test]
fn malformed_gltf() {
    let dir = scratch("malformed");
    let bad = repo().join("crates/scene/tests/data/bad/not_json.gltf");
    let (ok, err) = render(&[bad.to_str().unwrap()], &dir.join("out.exr"));
    assert!(!ok, "must fail");
    assert!(err.contains("not_json.gltf"), "{err}");
    assert_no_output(&dir);
}

#[test]
fn bad_environment() {
    let dir = scratch("env");
    for env in ["no/such/sky.hdr", "1,-2,3"] {
        let (ok, err) = render(&["--env", env], &dir.join("out.png"));
        assert!(!ok, "--env {env} must fail");
        assert!(err.contains(env), "--env {env}: {err}");
    }
    let corrupt = repo().join("crates/scene/tests/data/bad/corrupt_sky.hdr");
    let (ok, err) = render(&["--env", corrupt.to_str().unwrap()], &dir.join("out.png"));
    assert!(!ok, "corrupt env must fail");
    assert!(err.contains("corrupt_sky.hdr"), "{err}");
    assert_no_output(&dir);
}

#[test]
fn unwritable_output() {
    let dir = scratch("out");
    // The parent of the output is a regular file, so nothing can be created there (this holds
    // for root too, unlike a permission test).
    let blocker = dir.join("file");
    std::fs::write(&blocker, b"x").expect("blocker");
    let out = blocker.join("out.png");
    let (ok, err) = render(&[], &out);
    assert!(!ok, "must fail");
    assert!(err.contains(out.to_str().unwrap()), "{err}");
    let (ok, err) = render(&[], &dir.join("out.jpg"));
    assert!(!ok, "unsupported extension must fail");
    assert!(err.contains("out.jpg"), "{err}");
    std::fs::remove_file(&blocker).expect("cleanup");
    assert_no_output(&dir);
}

/// A scene with no light and no environment renders under the bundled studio, with one line
/// saying so, and — run with no `XDG_RUNTIME_DIR`, as a headless CI job — prints no `error:`
/// or `warning:` line (the Mesa device-select layer used to print two). Needs the GPU: runs
/// when `CI=true`, as the other GPU tests.
#[test]
fn unlit_scene_gets_studio_and_a_clean_terminal() {
    if std::env::var("CI").map_or(true, |v| v != "true") {
        eprintln!("skipping: GPU test (set CI=true)");
        return;
    }
    let dir = scratch("studio");
    let text = std::fs::read_to_string(repo().join("assets/furnace.gltf")).expect("furnace");
    let mut doc: serde_json::Value = serde_json::from_str(&text).expect("json");
    doc.as_object_mut().expect("object").remove("extras");
    let scene = dir.join("unlit.gltf");
    std::fs::write(&scene, doc.to_string()).expect("write scene");
    let out = dir.join("out.exr");
    let o = specula()
        .env_remove("XDG_RUNTIME_DIR")
        .args([
            "render", "--spp", "1", "--width", "16", "--height", "12", "--out",
        ])
        .arg(&out)
        .arg(&scene)
        .output()
        .expect("run specula");
    let err = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{err}");
    assert_eq!(
        err.matches("bundled studio environment").count(),
        1,
        "one line names the default: {err}"
    );
    for line in err.lines().chain(stdout.lines()) {
        let l = line.to_lowercase();
        assert!(
            !l.contains("error") && !l.contains("warning"),
            "unexpected line: {line}"
        );
    }
    assert!(
        stdout.contains("driver "),
        "the summary names the driver: {stdout}"
    );
    // The cold-start figure of issue 8: time from the command's start to the first dispatch.
    assert!(
        stdout.contains("(first sample after "),
        "the summary gives the time to the first sample: {stdout}"
    );
    let (ok, err) = render(
        &[
            "--spp",
            "1",
            "--width",
            "4",
            "--height",
            "3",
            "--env",
            "black",
            scene.to_str().unwrap(),
        ],
        &dir.join("black.exr"),
    );
    assert!(ok, "{err}");
    assert!(
        !err.contains("studio"),
        "--env black is not the studio: {err}"
    );
}
