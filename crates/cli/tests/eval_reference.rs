//! `specula eval` against an independent f64 implementation (tests/reference/brdf_f64.py):
//! random materials and directions from a fixed seed, every model the reference supports.
//!
//! Bounds, per model, on f and pdf, plus an absolute 1e-6 for values near zero:
//! - Lambert: relative 1e-6 (ρ/π and cos θ/π are a few f32 roundings of 2⁻²⁴ ≈ 6e-8 each,
//!   the direction normalised in f32 vs f64: ≲ 5e-7).
//! - Oren–Nayar, conductors, dielectrics, smooth plastic: relative 1e-4 (the crate's f32
//!   target), or 1e-3 when a direction is grazing (|cos θ| < 0.02) or α ≤ 0.01 (1/cos and
//!   1/α² amplify the rounding of the inputs ~50×), or for Blinn–Phong (its Λ is a 16-point
//!   quadrature in the crate and a Simpson rule in the reference, ~1e-3 apart; README).
//!
//! Not compared here: rough plastic and multiscatter (their tabulated E(μ) needs a quadrature
//! the pure-Python reference cannot afford to the table's accuracy; `crates/brdf/tests/energy.rs`
//! checks both against Rust f64 quadratures and white furnaces).
//!
//! Known f32 limit: decisions at a boundary (a back-facing facet test, the TIR edge, Walter's
//! a = 1.6 cut) can fall on opposite sides in f32 and f64. Such a zero/non-zero disagreement
//! is accepted only when the reference's own decision flips within 1e-4 rad of the inputs
//! (checked by perturbing them), and at most 0.5% of the cases.
//!
//! Covered: every metal preset, explicit η/k, ext_ior, Fresnel exact/Schlick/none, Walter Λ,
//! full-NDF and visible-normal sampling, every masking for conductors and dielectrics, α up
//! to 1.5, Oren–Nayar with ρ up to 1 (energy scale < 1), smooth plastic.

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

/// What a case is, for its tolerance.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Lambert,
    OrenNayar,
    Microfacet,
    /// Smooth plastic (the classic closed form).
    SmoothPlastic,
}

struct Case {
    wo: Vec3,
    wi: Vec3,
    mat: String,
    kind: Kind,
    grazing_or_sharp: bool,
    blinn: bool,
}

impl Case {
    fn line(&self) -> String {
        line(&self.mat, self.wo, self.wi)
    }

    /// Relative tolerance of f and pdf for this case (see the module doc).
    fn rel_tol(&self) -> f64 {
        match self.kind {
            Kind::Lambert => 1e-6,
            Kind::OrenNayar => 1e-4,
            _ if self.blinn || self.grazing_or_sharp => 1e-3,
            _ => 1e-4,
        }
    }
}

fn line(mat: &str, wo: Vec3, wi: Vec3) -> String {
    format!(
        r#"{{"material":{mat},"wo":[{},{},{}],"wi":[{},{},{}]}}"#,
        wo.x, wo.y, wo.z, wi.x, wi.y, wi.z
    )
}

const METALS: [&str; 9] = ["Ag", "Al", "Au", "Cr", "Cu", "Fe", "Ni", "Ti", "W"];

fn cases(n: usize) -> Vec<Case> {
    let mut r = rand_pcg::Pcg64::seed_from_u64(2026);
    let mut out = Vec::new();
    let dists = ["ggx", "beckmann", "blinn"];
    let masks = ["smith_correlated", "smith_separable", "v_cavity"];
    for i in 0..n {
        let dist = dists[i % 3];
        let blinn = dist == "blinn";
        let mask = masks[(i / 3) % 3];
        let alpha: f32 = [0.005, 0.01, 0.05, 0.2, 0.5, 0.9, 1.0, 1.5][r.gen_range(0..8)];
        let alpha_json = if !blinn && r.gen_bool(0.3) {
            format!("[{alpha},{}]", alpha * r.gen_range(0.3_f32..3.0))
        } else {
            format!("{alpha}")
        };
        let kind = i % 5;
        let (mat, k) = match kind {
            0 => (
                format!(
                    r#"{{"bsdf":"diffuse","reflectance":[{},{},{}]}}"#,
                    r.r#gen::<f32>(),
                    r.r#gen::<f32>(),
                    0.5
                ),
                Kind::Lambert,
            ),
            1 => (
                // ρ up to 1: above ≈ 0.95 the crate's energy scale is < 1 (the reference
                // integrates the published model's albedo to get the same scale).
                format!(
                    r#"{{"bsdf":"oren_nayar","reflectance":[{},{},{}],"sigma":{}}}"#,
                    r.r#gen::<f32>(),
                    r.gen_range(0.8_f32..1.0),
                    1.0,
                    // a few σ: the reference integrates the albedo once per σ
                    [0.0_f32, 0.2, 0.5, 1.0, 1.5][r.gen_range(0..5)]
                ),
                Kind::OrenNayar,
            ),
            2 => {
                let fres = ["exact", "exact", "schlick", "none"][r.gen_range(0..4)];
                let extra = match (fres, r.gen_range(0..3)) {
                    ("exact", 0) => format!(
                        r#","eta":[{},{},{}],"k":[{},{},{}]"#,
                        r.gen_range(0.1_f32..3.0),
                        r.gen_range(0.1_f32..3.0),
                        r.gen_range(0.1_f32..3.0),
                        r.gen_range(0.0_f32..6.0),
                        r.gen_range(0.0_f32..6.0),
                        r.gen_range(0.0_f32..6.0)
                    ),
                    ("exact", 1) => {
                        format!(r#","metal":"{}","ext_ior":1.33"#, METALS[r.gen_range(0..9)])
                    }
                    ("exact", _) => format!(r#","metal":"{}""#, METALS[r.gen_range(0..9)]),
                    ("schlick", _) => r#","reflectance":[0.9,0.7,0.4]"#.to_string(),
                    _ => String::new(),
                };
                let lambda = if dist != "ggx" && r.gen_bool(0.3) {
                    r#","lambda":"walter""#
                } else {
                    ""
                };
                let sampling = if r.gen_bool(0.25) {
                    r#","sampling":"full""#
                } else {
                    ""
                };
                (
                    format!(
                        r#"{{"bsdf":"conductor","distribution":"{dist}","masking":"{mask}","alpha":{alpha_json},"fresnel":"{fres}"{extra}{lambda}{sampling}}}"#
                    ),
                    Kind::Microfacet,
                )
            }
            3 => {
                let (int, ext) =
                    [(1.5, 1.0), (1.33, 1.0), (1.0, 1.5), (2.4, 1.0)][r.gen_range(0..4)];
                let fres = ["exact", "schlick", "none"][r.gen_range(0..3)];
                (
                    format!(
                        r#"{{"bsdf":"dielectric","distribution":"{dist}","masking":"{mask}","alpha":{alpha_json},"int_ior":{int},"ext_ior":{ext},"fresnel":"{fres}"}}"#
                    ),
                    Kind::Microfacet,
                )
            }
            _ => {
                let eta = [1.33_f32, 1.5][r.gen_range(0..2)];
                let fres = ["exact", "schlick"][r.gen_range(0..2)];
                let rho = format!(
                    "[{},{},{}]",
                    r.r#gen::<f32>(),
                    r.r#gen::<f32>(),
                    r.gen_range(0.9_f32..1.0)
                );
                (
                    format!(
                        r#"{{"bsdf":"plastic","alpha":0,"int_ior":{eta},"fresnel":"{fres}","reflectance":{rho}}}"#
                    ),
                    Kind::SmoothPlastic,
                )
            }
        };
        if blinn && (2..=3).contains(&kind) && i % 4 != 0 {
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
        if kind != 3 && wi.z * wo.z < 0.0 {
            wi.z = -wi.z;
        }
        let sharp = k == Kind::Microfacet && alpha <= 0.01;
        let grazing_or_sharp = wo.z.abs() < 0.02 || wi.z.abs() < 0.02 || sharp;
        out.push(Case {
            wo,
            wi,
            mat,
            kind: k,
            grazing_or_sharp,
            blinn: blinn && (2..=3).contains(&kind),
        });
    }
    out
}

/// Parses one output line into (f, pdf).
fn parse(line: &str) -> ([f64; 3], f64) {
    let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
    let f = [0, 1, 2].map(|k| v["f"][k].as_f64().expect("f"));
    (f, v["pdf"].as_f64().expect("pdf"))
}

/// Directions rotated by about `delta` radians about 8 fixed axes (each of wo and wi in turn).
fn perturbed(c: &Case, delta: f32) -> Vec<String> {
    let axes = [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 1.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(1.0, -1.0, 1.0),
        Vec3::new(-1.0, 1.0, 1.0),
    ];
    let rot = |w: Vec3, a: Vec3, s: f32| glam::Quat::from_axis_angle(a.normalize(), s * delta) * w;
    let mut out = Vec::new();
    for a in axes {
        for s in [-1.0, 1.0] {
            out.push(line(&c.mat, rot(c.wo, a, s), c.wi));
            out.push(line(&c.mat, c.wo, rot(c.wi, a, s)));
        }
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
        eprintln!("SKIPPED eval_matches_the_independent_f64_reference: python3 not found");
        return;
    }
    let cases = cases(3000);
    let input: String = cases.iter().map(|c| format!("{}\n", c.line())).collect();
    let (ours, ok) = run(
        Command::new(env!("CARGO_BIN_EXE_specula")).arg("eval"),
        &input,
    );
    assert!(ok, "specula eval failed:\n{ours}");
    let (theirs, ok) = run(Command::new("python3").arg(reference_script()), &input);
    assert!(ok, "reference failed");
    // One output line per input line, on both sides (a dropped or extra line would shift every
    // comparison after it, or silently shorten the zip below).
    assert_eq!(
        ours.lines().count(),
        cases.len(),
        "specula eval output lines"
    );
    assert_eq!(
        theirs.lines().count(),
        cases.len(),
        "reference output lines"
    );
    let mut disputed = Vec::new();
    let mut worst = std::collections::BTreeMap::new();
    let mut kinds = std::collections::BTreeMap::new();
    for ((c, a), b) in cases.iter().zip(ours.lines()).zip(theirs.lines()) {
        let (fa, pa) = parse(a);
        let (fb, pb) = parse(b);
        *kinds.entry(format!("{:?}", c.kind)).or_insert(0usize) += 1;
        let tol = c.rel_tol();
        let vals = [(fa[0], fb[0]), (fa[1], fb[1]), (fa[2], fb[2]), (pa, pb)];
        for (x, y) in vals {
            let err = (x - y).abs();
            if (x == 0.0) != (y == 0.0) && err > 1e-6 {
                disputed.push(c);
                break;
            }
            assert!(
                err <= tol * y.abs() + 1e-6,
                "ours {x} vs reference {y} (rel tol {tol}): {}",
                c.line()
            );
            if y.abs() > 1e-3 {
                let w = worst.entry(format!("{:?}", c.kind)).or_insert(0.0_f64);
                *w = w.max(err / y.abs());
            }
        }
    }
    // A zero/non-zero disagreement is excused only at a decision boundary: the reference
    // itself (f64) must change its zero/non-zero decision within 1e-4 rad of the directions
    // (f32 direction components carry ~6e-8 of rounding, and the decisions — back-facing
    // facets, the TIR edge, Walter's a = 1.6 cut — amplify it by the conditioning of the
    // half-vector, ≲ 1e3 away from the degenerate wo = −wi; 1e-4 covers that).
    let probes: Vec<Vec<String>> = disputed.iter().map(|c| perturbed(c, 1e-4)).collect();
    let probe_input: String = probes.iter().flatten().map(|l| format!("{l}\n")).collect();
    let (probe_out, ok) = run(
        Command::new("python3").arg(reference_script()),
        &probe_input,
    );
    assert!(ok, "reference failed on the perturbed cases");
    let probe_lines: Vec<&str> = probe_out.lines().collect();
    assert_eq!(
        probe_lines.len(),
        probes.iter().map(Vec::len).sum::<usize>()
    );
    let mut at = 0;
    for (c, p) in disputed.iter().zip(&probes) {
        let (fb, pb) = parse(theirs.lines().nth(index_of(&cases, c)).expect("line"));
        let zero = |f: [f64; 3], p: f64| f.iter().all(|x| *x == 0.0) && p == 0.0;
        let base = zero(fb, pb);
        let flips = p_lines(&probe_lines[at..at + p.len()])
            .filter(|(f, p)| zero(*f, *p) != base)
            .count();
        at += p.len();
        eprintln!(
            "boundary case ({flips} of {} probes flip): {}",
            p.len(),
            c.line()
        );
        assert!(
            flips > 0,
            "ours and the reference disagree on zero/non-zero away from any boundary (no probe within 1e-4 rad flips the f64 decision): {}",
            c.line()
        );
    }
    eprintln!(
        "{} cases {kinds:?}, worst relative error per kind {worst:?}, {} boundary cases",
        cases.len(),
        disputed.len()
    );
    assert!(
        disputed.len() * 200 <= cases.len(),
        "{} boundary disagreements",
        disputed.len()
    );
    // Every kind was exercised (a generator change that drops one would otherwise pass).
    assert_eq!(kinds.len(), 4, "{kinds:?}");
}

fn index_of(cases: &[Case], c: &Case) -> usize {
    cases
        .iter()
        .position(|x| std::ptr::eq(x, c))
        .expect("a case of the list")
}

fn p_lines<'a>(lines: &'a [&'a str]) -> impl Iterator<Item = ([f64; 3], f64)> + 'a {
    lines.iter().map(|l| parse(l))
}
