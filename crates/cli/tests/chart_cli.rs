//! `specula chart --quick`: the CI smoke run. It must exit 0, write every chart as a non-empty
//! SVG and a PNG, and CSV tables whose rows all have the header's field count and whose
//! numeric columns parse as numbers. The quick run skips the GPU parts, so this needs no
//! adapter; the renderer chart then says why it is empty in one line.

use std::path::PathBuf;
use std::process::Command;

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("specula-chart-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Columns that hold text; every other column must parse as f64 (NaN allowed: a comparison
/// that was not run in --quick).
const TEXT_COLUMNS: &[&str] = &[
    "family",
    "model",
    "param",
    "distribution",
    "sampler",
    "scene",
    "method",
];

#[test]
fn quick_chart_run_writes_every_file() {
    let out = scratch();
    let o = Command::new(env!("CARGO_BIN_EXE_specula"))
        .args(["chart", "--quick", "--out"])
        .arg(&out)
        .output()
        .expect("run specula");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "specula chart --quick failed:\n{stderr}"
    );
    for stem in [
        "brdf-approximations",
        "samplers",
        "failure-nonfinite",
        "failure-energy",
        "failure-weight-variance",
        "failure-f32-vs-f64",
        "failure-cpu-vs-gpu",
        "renderers",
    ] {
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).expect(stem);
        assert!(
            svg.contains("<svg") && svg.len() > 1000,
            "{stem}.svg is empty"
        );
        let png = std::fs::read(out.join(format!("{stem}.png"))).expect(stem);
        assert!(
            png.starts_with(b"\x89PNG") && png.len() > 1000,
            "{stem}.png is not a PNG"
        );
    }
    for stem in ["brdf-approximations", "samplers", "failure"] {
        let text = std::fs::read_to_string(out.join(format!("{stem}.csv"))).expect(stem);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let mut rows = 0;
        for line in lines {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{stem}.csv: {line}");
            for (h, f) in header.iter().zip(&fields) {
                if !TEXT_COLUMNS.contains(h) {
                    assert!(f.parse::<f64>().is_ok(), "{stem}.csv column {h}: {f:?}");
                }
            }
            rows += 1;
        }
        assert!(rows > 0, "{stem}.csv has no rows");
    }
    // Nothing went wrong, so no line may say so (the skipped GPU parts are reported as such).
    assert!(!stderr.contains("error"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}
