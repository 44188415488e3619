//! `specula eval` against an independent f64 implementation (tests/reference/brdf_f64.py):
//! random materials and directions from a fixed seed, every model the reference supports.
//!
//! Bounds (the issue's accuracy target): relative 1e-4, or 1e-3 when a direction is grazing
//! (|cos θ| < 0.02) or α ≤ 0.01, plus an absolute 1e-6 for values near zero. Known f32 limits,
//! documented in the README: (1) decisions at a boundary — a back-facing facet test, a TIR edge
//! or Walter's a = 1.6 cut — can fall on opposite sides in f32 and f64; such cases are counted
//! and must stay below 0.5% of the cases; (2) Blinn–Phong's Λ is a 16-point quadrature in the
//! crate and a 2D midpoint rule in the reference, compared at 1e-3.

use glam::Vec3;
use rand::{Rng, SeedableRng};
use std::io::Write;
use std::process::{Command, Stdio};

fn reference_script() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/brdf_f64.py")
}

fn have_python() -> bool {
    Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn run(cmd: &mut Command, input: &str) -> (String, bool) {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut stdin = child.stdin.take().expect("stdin");
    let input = input.to_string();
    // Feed stdin from a thread: a child that writes as it reads would otherwise fill the
    // stdout pipe and deadlock against our write.
    let feeder =
        std::thread::spawn(move || stdin.write_all(input.as_bytes()).expect("write stdin"));
    let out = child.wait_with_output().expect("wait");
    feeder.join().expect("stdin feeder");
    (
        String::from_utf8(out.stdout).expect("utf8"),
        out.status.success(),
    )
}

struct Case {
    line: String,
    grazing_or_sharp: bool,
    blinn: bool,
}

fn cases(n: usize) -> Vec<Case> {
    let mut r = rand_pcg::Pcg64::seed_from_u64(2026);
    let mut out = Vec::new();
    let dists = ["ggx", "beckmann", "blinn"];
    let masks = ["smith_correlated", "smith_separable", "v_cavity"];
    let metals = ["Au", "Cu", "Ag", "Al"];
    for i in 0..n {
        let dist = dists[i % 3];
        let blinn = dist == "blinn";
        let mask = masks[(i / 3) % 3];
        let alpha: f32 = [0.005, 0.01, 0.05, 0.2, 0.5, 0.9][r.gen_range(0..6)];
        let alpha_json = if !blinn && r.gen_bool(0.3) {
            format!("[{alpha},{}]", alpha * r.gen_range(0.3_f32..3.0))
        } else {
            format!("{alpha}")
        };
        let kind = i % 5;
        let mat = match kind {
            0 => format!(
                r#"{{"bsdf":"diffuse","reflectance":[{},{},{}]}}"#,
                r.r#gen::<f32>(),
                r.r#gen::<f32>(),
                0.5
            ),
            1 => format!(
                r#"{{"bsdf":"oren_nayar","reflectance":{},"sigma":{}}}"#,
                0.8 * r.r#gen::<f32>(),
                1.5 * r.r#gen::<f32>()
            ),
            2 => {
                let fres = ["exact", "schlick", "none"][r.gen_range(0..3)];
                let extra = match fres {
                    "exact" => format!(r#","metal":"{}""#, metals[r.gen_range(0..4)]),
                    "schlick" => r#","reflectance":[0.9,0.7,0.4]"#.to_string(),
                    _ => String::new(),
                };
                format!(
                    r#"{{"bsdf":"conductor","distribution":"{dist}","masking":"{mask}","alpha":{alpha_json},"fresnel":"{fres}"{extra}}}"#
                )
            }
            _ => {
                let (int, ext) =
                    [(1.5, 1.0), (1.33, 1.0), (1.0, 1.5), (2.4, 1.0)][r.gen_range(0..4)];
                let fres = ["exact", "schlick"][r.gen_range(0..2)];
                format!(
                    r#"{{"bsdf":"dielectric","distribution":"{dist}","masking":"smith_correlated","alpha":{alpha_json},"int_ior":{int},"ext_ior":{ext},"fresnel":"{fres}"}}"#
                )
            }
        };
        if blinn && kind >= 2 && i % 4 != 0 {
            continue; // the reference's Blinn Λ is slow: keep a quarter of those cases
        }
        let sphere = |r: &mut rand_pcg::Pcg64| {
            let z: f32 = r.gen_range(-1.0..1.0);
            let s = (1.0 - z * z).sqrt();
            let p: f32 = r.gen_range(0.0..std::f32::consts::TAU);
            Vec3::new(s * p.cos(), s * p.sin(), z)
        };
        let wo = sphere(&mut r);
        let mut wi = sphere(&mut r);
        if kind < 3 && wi.z * wo.z < 0.0 {
            wi.z = -wi.z;
        }
        let grazing_or_sharp = wo.z.abs() < 0.02 || wi.z.abs() < 0.02 || alpha <= 0.01;
        out.push(Case {
            line: format!(
                r#"{{"material":{mat},"wo":[{},{},{}],"wi":[{},{},{}]}}"#,
                wo.x, wo.y, wo.z, wi.x, wi.y, wi.z
            ),
            grazing_or_sharp,
            blinn,
        });
    }
    out
}

#[test]
fn eval_matches_the_independent_f64_reference() {
    if !have_python() {
        assert!(
            std::env::var("CI").is_err(),
            "python3 is required in CI (bash .ci/setup installs it)"
        );
        eprintln!("skipping: python3 not found");
        return;
    }
    let cases = cases(3000);
    let input: String = cases.iter().map(|c| format!("{}\n", c.line)).collect();
    let (ours, ok) = run(
        Command::new(env!("CARGO_BIN_EXE_specula")).arg("eval"),
        &input,
    );
    assert!(ok, "specula eval failed:\n{ours}");
    let (theirs, ok) = run(Command::new("python3").arg(reference_script()), &input);
    assert!(ok, "reference failed");
    let mut boundary = 0usize;
    let mut worst = 0.0_f64;
    for ((c, a), b) in cases.iter().zip(ours.lines()).zip(theirs.lines()) {
        let a: serde_json::Value = serde_json::from_str(a).expect("ours is JSON");
        let b: serde_json::Value = serde_json::from_str(b).expect("reference is JSON");
        let mut vals: Vec<(f64, f64)> = (0..3)
            .map(|k| (a["f"][k].as_f64().unwrap(), b["f"][k].as_f64().unwrap()))
            .collect();
        vals.push((a["pdf"].as_f64().unwrap(), b["pdf"].as_f64().unwrap()));
        let tol = if c.blinn || c.grazing_or_sharp {
            1e-3
        } else {
            1e-4
        };
        for (x, y) in vals {
            let err = (x - y).abs();
            if (x == 0.0) != (y == 0.0) && err > 1e-6 {
                boundary += 1;
                eprintln!("boundary case: ours {x} reference {y}: {}", c.line);
                break;
            }
            assert!(
                err <= tol * y.abs() + 1e-6,
                "ours {x} vs reference {y} (tol {tol}): {}",
                c.line
            );
            if y.abs() > 1e-3 {
                worst = worst.max(err / y.abs());
            }
        }
    }
    eprintln!(
        "{} cases, worst relative error {worst:.2e}, {boundary} boundary cases",
        cases.len()
    );
    assert!(
        boundary * 200 <= cases.len(),
        "{boundary} boundary disagreements"
    );
}
