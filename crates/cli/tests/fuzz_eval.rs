//! Structured random fuzzing of the `specula eval` line parser, through the binary: one run
//! reads a stream of mutated lines (valid lines with a field replaced, removed, retyped, an
//! extreme number, truncated or with junk bytes). The process must exit 0 or 1 (never a panic's
//! 101 or a signal), write exactly one output line per input line, each either `{"f", "pdf"}`
//! with finite non-negative values or `{"error": "line N: …"}` with the right N.
//!
//! Size bounded by time: lines generated for `SPECULA_FUZZ_SECS` / 4 seconds (default 5 s), at
//! most 200 000.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde_json::{Value, json};
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn budget() -> Duration {
    let secs = std::env::var("SPECULA_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(5.0);
    Duration::from_secs_f64(secs / 4.0)
}

fn valid(rng: &mut Pcg64) -> Value {
    let materials = [
        json!({"bsdf": "diffuse", "reflectance": 0.5}),
        json!({"bsdf": "conductor", "alpha": 0.2, "metal": "Au"}),
        json!({"bsdf": "dielectric", "alpha": 0.1, "int_ior": 1.5}),
        json!({"bsdf": "plastic", "alpha": [0.3, 0.05], "reflectance": [0.8, 0.2, 0.1]}),
        json!({"bsdf": "oren_nayar", "sigma": 0.4}),
    ];
    json!({
        "material": materials[rng.gen_range(0..materials.len())].clone(),
        "wo": [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)],
        "wi": [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)],
    })
}

fn extreme(rng: &mut Pcg64) -> Value {
    let v = [
        json!(0),
        json!(-0.0),
        json!(1e-45),
        json!(1e39),
        json!(-1e300),
        json!(1e300),
        json!("x"),
        json!(null),
        json!([]),
        json!([0, 0, 0]),
        json!([1, 0]),
        json!([0, 0, 1e-300]),
        json!({}),
        json!(true),
        json!(100.0),
        json!(0.0009),
    ];
    v[rng.gen_range(0..v.len())].clone()
}

fn mutant(rng: &mut Pcg64) -> String {
    let mut v = valid(rng);
    let keys = ["material", "wo", "wi"];
    match rng.gen_range(0..8) {
        0 => return v.to_string(),
        1 => {
            v.as_object_mut().unwrap().remove(keys[rng.gen_range(0..3)]);
        }
        2 => v[keys[rng.gen_range(0..3)]] = extreme(rng),
        3 => v[keys[1 + rng.gen_range(0..2)]][rng.gen_range(0..3)] = extreme(rng),
        4 => {
            let fields = [
                "bsdf",
                "alpha",
                "reflectance",
                "int_ior",
                "metal",
                "sigma",
                "eta",
                "k",
            ];
            v["material"][fields[rng.gen_range(0..fields.len())]] = extreme(rng);
        }
        5 => v["extra"] = json!(1),
        6 => {
            let s = v.to_string();
            let cut = rng.gen_range(0..s.len());
            return s[..cut].to_string();
        }
        _ => {
            let mut b = v.to_string().into_bytes();
            let i = rng.gen_range(0..b.len());
            b[i] = rng.gen_range(0x20..0x7f);
            return String::from_utf8_lossy(&b).into_owned();
        }
    }
    v.to_string()
}

#[test]
fn eval_survives_mutated_lines() {
    let mut rng = Pcg64::seed_from_u64(12);
    let start = Instant::now();
    let mut input = String::new();
    let mut n = 0usize;
    while (start.elapsed() < budget() || n < 5_000) && n < 200_000 {
        input.push_str(&mutant(&mut rng).replace('\n', " "));
        input.push('\n');
        n += 1;
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_specula"))
        .arg("eval")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run specula eval");
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().expect("write stdin");
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "exit {:?}; stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("UTF-8 output");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), n, "one output line per input line");
    let mut errors = 0;
    for (i, l) in lines.iter().enumerate() {
        let v: Value =
            serde_json::from_str(l).unwrap_or_else(|e| panic!("line {}: {e}: {l}", i + 1));
        if let Some(e) = v.get("error") {
            errors += 1;
            let e = e.as_str().expect("error string");
            assert!(
                e.starts_with(&format!("line {}:", i + 1)),
                "line {}: {e}",
                i + 1
            );
        } else {
            let f = v["f"].as_array().expect("f");
            let pdf = v["pdf"].as_f64().expect("pdf");
            assert!(
                f.len() == 3
                    && f.iter()
                        .all(|x| x.as_f64().is_some_and(|x| x.is_finite() && x >= 0.0)),
                "line {}: {l}",
                i + 1
            );
            assert!(pdf.is_finite() && pdf >= 0.0, "line {}: {l}", i + 1);
        }
    }
    assert!(
        errors > 0 && errors < n,
        "both outcomes must occur ({errors}/{n})"
    );
    eprintln!(
        "eval fuzz: {n} lines, {errors} errors, {:.1} s",
        start.elapsed().as_secs_f64()
    );
}
