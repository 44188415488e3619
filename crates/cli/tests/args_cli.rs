//! Issue 12's CLI-argument corpus: every bad value of a `specula` argument fails before any work
//! with a non-zero exit (1 for a value Specula checks, 2 for one clap refuses), one line naming
//! the argument and what is allowed, and no output file. No GPU is needed: each case is refused
//! before the adapter is opened (the test also checks that no adapter line was printed, so a
//! check that moved after the scene load or the device would fail here).

use std::path::PathBuf;
use std::process::Command;

/// (arguments before `--out`, expected exit code, substrings of stderr).
const CASES: &[(&[&str], i32, &[&str])] = &[
    (&["render", "--spp", "0"], 1, &["--spp", "at least 1"]),
    (&["render", "--width", "0"], 1, &["--width", "at least 1"]),
    (&["render", "--height", "0"], 1, &["--height", "at least 1"]),
    (
        &["render", "--time", "nan"],
        1,
        &["--time", "positive number of seconds"],
    ),
    (
        &["render", "--time", "0"],
        1,
        &["--time", "positive number of seconds"],
    ),
    (
        &["render", "--exposure", "nan"],
        1,
        &["--exposure NaN", "finite"],
    ),
    (
        &["render", "--exposure", "inf"],
        1,
        &["--exposure inf", "finite"],
    ),
    (
        &["render", "--simplify", "nan"],
        1,
        &["--simplify NaN", "0 < TOL ≤ 1"],
    ),
    (
        &["render", "--simplify", "2"],
        1,
        &["--simplify 2", "0 < TOL ≤ 1"],
    ),
    (
        &["render", "--env", "1,2"],
        1,
        &["\"1,2\"", "r,g,b", ".exr/.hdr"],
    ),
    (
        &["render", "--env=-1,0,0"],
        1,
        &["\"-1,0,0\"", "finite and ≥ 0"],
    ),
    (
        &["render", "--env=nan,0,0"],
        1,
        &["\"nan,0,0\"", "finite and ≥ 0"],
    ),
    (
        &["render", "--max-depth", "0"],
        2,
        &["--max-depth", "1..=1024"],
    ),
    (
        &["render", "--max-depth", "5000"],
        2,
        &["--max-depth", "1..=1024"],
    ),
    (
        &["render", "--spp", "99999999999"],
        2,
        &["--spp", "0..=4294967295"],
    ),
    (&["render", "--spp", "-3"], 2, &["-3"]),
    (
        &["render", "--tonemap", "sepia"],
        2,
        &["--tonemap", "sepia"],
    ),
    (&["render", "--bogus"], 2, &["--bogus"]),
    (&["raster", "--msaa", "3"], 1, &["--msaa 3", "1 and 4"]),
    (
        &["raster", "--render-scale", "0"],
        1,
        &["--render-scale 0", "(0, 1]"],
    ),
    (
        &["raster", "--render-scale", "1.5"],
        1,
        &["--render-scale 1.5", "(0, 1]"],
    ),
    (
        &["raster", "--exposure", "inf"],
        1,
        &["--exposure inf", "finite"],
    ),
    (&["raster", "--width", "0"], 1, &["--width", "at least 1"]),
    (&["raster", "--frames", "0"], 2, &["--frames", "1..=100000"]),
];

#[test]
fn bad_arguments_fail_with_the_rule_and_write_nothing() {
    let dir = std::env::temp_dir().join(format!("specula-args-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let mut problems = Vec::new();
    for (i, (args, code, needles)) in CASES.iter().enumerate() {
        let out: PathBuf = dir.join(format!("case{i}.png"));
        let o = Command::new(env!("CARGO_BIN_EXE_specula"))
            .args(*args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("run specula");
        let err = String::from_utf8_lossy(&o.stderr);
        let what = format!("specula {}", args.join(" "));
        if o.status.code() != Some(*code) {
            problems.push(format!(
                "{what}: exit {:?}, expected {code}\n{err}",
                o.status.code()
            ));
        }
        for n in needles.iter().filter(|n| !err.contains(*n)) {
            problems.push(format!("{what}: stderr lacks {n:?}\n{err}"));
        }
        if err.contains("adapter") {
            problems.push(format!(
                "{what}: refused only after opening the adapter\n{err}"
            ));
        }
        if out.exists() {
            problems.push(format!("{what}: wrote {}", out.display()));
        }
        if !o.stdout.is_empty() {
            problems.push(format!(
                "{what}: printed on stdout: {}",
                String::from_utf8_lossy(&o.stdout)
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}
