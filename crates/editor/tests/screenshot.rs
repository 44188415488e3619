//! `specula-editor --screenshot` opens the real window (under Xvfb when there is no display),
//! renders a few path-traced slices on lavapipe and saves a PNG; the viewport part of it must
//! show the sphere, not the empty background. GPU test: runs when `CI` is set.

use std::process::Command;

#[test]
fn screenshot_viewport_is_not_empty() {
    if std::env::var_os("CI").is_none() {
        eprintln!("skipped: GPU/GUI test (set CI=true)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shot.png");
    let exe = env!("CARGO_BIN_EXE_specula-editor");
    let mut cmd = if std::env::var_os("DISPLAY").is_some() {
        Command::new(exe)
    } else {
        let mut c = Command::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1280x800x24", exe]);
        c
    };
    // A fresh storage directory: the run neither reads nor writes the user's saved state.
    let output = cmd
        .args(["--screenshot"])
        .arg(&out)
        .args(["--frames", "1", "--size", "900x560"])
        .env("HOME", dir.path())
        .env("XDG_DATA_HOME", dir.path())
        .output()
        .expect("running specula-editor");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "exit {:?}\n{stdout}\n{stderr}",
        output.status
    );
    let rect: Vec<u32> = stdout
        .lines()
        .find_map(|l| l.strip_prefix("viewport "))
        .expect("the viewport rectangle line")
        .split(' ')
        .map(|v| v.parse::<f32>().unwrap() as u32)
        .collect();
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
}
