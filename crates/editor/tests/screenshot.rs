//! `specula-editor --screenshot` opens the real window (under Xvfb when there is no display)
//! and saves a PNG. The raster | path-traced split must show the sphere, not the empty
//! background, and its error plot a raster-vs-path-traced error below 1;
//! the raster viewport must match the headless `specula raster` of the same material and
//! scene. GPU tests: run when `CI` is set.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The editor binary, under `xvfb-run` when there is no display, with a fresh storage
/// directory (the run neither reads nor writes the user's saved state).
fn editor(home: &Path) -> Command {
    let exe = env!("CARGO_BIN_EXE_specula-editor");
    let mut cmd = if std::env::var_os("DISPLAY").is_some() {
        Command::new(exe)
    } else {
        let mut c = Command::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1280x800x24", exe]);
        c
    };
    cmd.env("HOME", home).env("XDG_DATA_HOME", home);
    cmd
}

fn check(output: &Output) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "exit {:?}\n{stdout}\n{stderr}",
        output.status
    );
    stdout
}

/// The numbers after `prefix` on the first stdout line that starts with it.
fn numbers(stdout: &str, prefix: &str) -> Vec<u32> {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(prefix))
        .unwrap_or_else(|| panic!("no `{prefix}` line in\n{stdout}"))
        .split(' ')
        .filter_map(|v| v.parse::<f32>().ok())
        .map(|v| v as u32)
        .collect()
}

fn repo() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn raster_viewport_matches_headless_specula_raster() {
    if std::env::var_os("CI").is_none() {
        eprintln!("skipped: GPU/GUI test (set CI=true)");
        return;
    }
    let cli = Path::new(env!("CARGO_BIN_EXE_specula-editor")).with_file_name("specula");
    assert!(
        cli.exists(),
        "{} is missing: build the workspace (cargo build --release -p specula-cli)",
        cli.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let json = r#"{"bsdf":"conductor","metal":"Au","alpha":0.09}"#;
    let material = dir.path().join("gold.json");
    std::fs::write(&material, json).unwrap();
    // The same material in the scene file, for `specula raster` (the editor replaces every
    // material of an opened scene by the edited one).
    let scene = dir.path().join("furnace.gltf");
    std::fs::copy(repo().join("assets/furnace.gltf"), &scene).unwrap();
    let desc = specula_editor::files::load_material(&material).unwrap();
    specula_editor::files::export_into_gltf(&scene, 0, &desc).unwrap();

    let shot = dir.path().join("shot.png");
    let stdout = check(
        &editor(dir.path())
            .arg("--screenshot")
            .arg(&shot)
            .arg("--material")
            .arg(&material)
            .arg("--scene")
            .arg(&scene)
            .args([
                "--mode",
                "raster",
                "--resolution",
                "1",
                "--size",
                "1280x800",
            ])
            .output()
            .expect("running specula-editor"),
    );
    let rect = numbers(&stdout, "viewport ");
    let size = numbers(&stdout, "viewport_image ");
    assert!(
        stdout.contains("viewport_image") && stdout.contains("Raster"),
        "{stdout}"
    );
    let (x0, y0, w, h) = (rect[0], rect[1], size[0], size[1]);
    // The image fills the viewport 1:1 (resolution 1, 1 pixel per point under Xvfb).
    assert!(
        w.abs_diff(rect[2]) <= 1 && h.abs_diff(rect[3]) <= 1 && w > 100 && h > 100,
        "{rect:?} {size:?}"
    );

    let reference = dir.path().join("raster.png");
    check(
        &Command::new(&cli)
            .arg("raster")
            .arg(&scene)
            .args(["--width", &w.to_string(), "--height", &h.to_string()])
            .arg("--env")
            .arg(repo().join("assets/sky.hdr"))
            .arg("--out")
            .arg(&reference)
            .output()
            .expect("running specula raster"),
    );
    let img = image::open(&shot).expect("the screenshot PNG").to_rgba8();
    let refimg = image::open(&reference).expect("the raster PNG").to_rgba8();
    assert_eq!((refimg.width(), refimg.height()), (w, h));
    assert!(x0 + w <= img.width() && y0 + h <= img.height());
    // Same scene, camera (the glTF's, no roll), rasterizer and shader; the editor's display
    // pass tonemaps on the GPU (f32, then the hardware sRGB encode) where the CLI does it on
    // the CPU (f32, `specula_lighting::tonemap`), then egui samples the texture bilinearly at
    // the viewport's (possibly fractional) position and re-encodes it for the framebuffer.
    // Interior pixels therefore agree to ±1–2 levels of 255 (two 8-bit roundings); pixels on
    // the sphere's silhouette and the highlight's edge can differ by more under a sub-pixel
    // shift, and they are a thin set (the silhouette of a sphere of radius ~150 px is ~3% of
    // the view). The top 30 rows carry the overlay text and are left out. Measured on lavapipe
    // (Mesa 25.0.7) under Xvfb at 1280×800: mean |diff| 0.000, every channel within 8 levels.
    let mut diffs = Vec::new();
    let mut sum_ref = 0u64;
    for y in 30..h {
        for x in 0..w {
            let a = img.get_pixel(x0 + x, y0 + y).0;
            let b = refimg.get_pixel(x, y).0;
            for c in 0..3 {
                diffs.push(i32::from(a[c]).abs_diff(i32::from(b[c])));
                sum_ref += u64::from(b[c]);
            }
        }
    }
    let n = diffs.len() as f64;
    let mean = diffs.iter().map(|&d| f64::from(d)).sum::<f64>() / n;
    let within = diffs.iter().filter(|&&d| d <= 8).count() as f64 / n;
    eprintln!(
        "mean |diff| {mean:.3}, {:.2}% within 8 levels",
        within * 100.0
    );
    assert!(sum_ref as f64 / n > 20.0, "the reference is (nearly) black");
    assert!(mean < 2.0, "mean |diff| {mean:.3} levels (bound 2)");
    assert!(
        within > 0.95,
        "only {:.2}% of channels within 8 levels",
        within * 100.0
    );
}

#[test]
fn split_screenshot_is_not_empty_and_has_an_error_curve() {
    if std::env::var_os("CI").is_none() {
        eprintln!("skipped: GPU/GUI test (set CI=true)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shot.png");
    let stdout = check(
        &editor(dir.path())
            .args(["--screenshot"])
            .arg(&out)
            .args([
                "--frames",
                "2",
                "--size",
                "1280x800",
                "--split",
                "renderers",
            ])
            .arg("--error-plot")
            .output()
            .expect("running specula-editor"),
    );
    let rect = numbers(&stdout, "viewport ");
    let img = image::open(&out).expect("the screenshot PNG").to_rgba8();
    let (x0, y0, w, h) = (rect[0], rect[1], rect[2], rect[3]);
    assert!(
        w > 100 && h > 100 && x0 + w <= img.width() && y0 + h <= img.height(),
        "{rect:?}"
    );
    // The placeholder background is grey 24; the path-traced sphere on the sky covers most of
    // the view with varied colours. Count pixels clearly off the background (> 12 levels in a
    // channel) and the spread of luminance: an empty or black viewport fails both.
    let mut off = 0usize;
    let mut lum = Vec::new();
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let p = img.get_pixel(x, y).0;
            if p[..3].iter().any(|&c| (i32::from(c) - 24).abs() > 12) {
                off += 1;
            }
            lum.push(
                0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]),
            );
        }
    }
    let n = lum.len() as f64;
    let mean = lum.iter().sum::<f64>() / n;
    let sd = (lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(
        off as f64 > 0.5 * n,
        "only {off} of {n} viewport pixels differ from the background"
    );
    assert!(sd > 10.0, "viewport luminance spread {sd:.1} (flat image)");
    assert!(stdout.contains("spp "), "{stdout}");
    // The error plot got points: raster vs path traced of the same view. The relative RMSE
    // of two images of the same lit sphere is the raster's approximation error plus the
    // path tracer's noise at a few spp (0.3–0.7 measured, falling with spp); a black image on
    // either side gives ≥ 1 (black raster: exactly 1) and a broken one a non-finite value.
    let err = stdout
        .lines()
        .find_map(|l| l.strip_prefix("raster_error "))
        .unwrap_or_else(|| panic!("no raster_error line in\n{stdout}"));
    let e: f64 = err
        .split(' ')
        .skip_while(|w| *w != "relative_rmse")
        .nth(1)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(e.is_finite() && e > 0.0 && e < 1.0, "relative RMSE {e}");
}
