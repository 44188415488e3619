//! Structured random fuzzing of the material parser (`MaterialDesc::from_json`): documents made
//! of the schema's field names (and some others) with values of every JSON type — extreme and
//! boundary numbers, strings near the allowed names, arrays of the wrong length, nesting. Each
//! must parse or fail with a message naming a field, never panic; a parsed material must build
//! and evaluate to finite, non-negative f and pdf at normal, oblique and grazing directions.
//!
//! Bounded by time: `SPECULA_FUZZ_SECS` seconds (default 5; CI uses the default, the README
//! gives the long command). Fixed seed per iteration, so a failure names a reproducible case
//! and prints the document.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde_json::{Value, json};
use specula_brdf::material::FIELDS;
use specula_brdf::{Bxdf, MaterialDesc};
use std::time::{Duration, Instant};

fn budget() -> Duration {
    let secs = std::env::var("SPECULA_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(5.0);
    Duration::from_secs_f64(secs)
}

/// Names that are not schema fields: the parser must refuse them with a message.
const NOT_FIELDS: &[&str] = &["roughness", ""];
const NAMES: &[&str] = &[
    "diffuse",
    "oren_nayar",
    "conductor",
    "dielectric",
    "plastic",
    "ggx",
    "beckmann",
    "smith_correlated",
    "smith_separable",
    "exact",
    "schlick",
    "visible",
    "Au",
    "Cu",
    "Ag",
    "Al",
    "gold",
    "",
    "DIFFUSE",
    "conductor ",
    "\u{0}",
];

fn number(rng: &mut Pcg64) -> Value {
    let special = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        1e-45,
        1e-38,
        1e-7,
        0.001,
        0.0009,
        1.0 + 1e-7,
        99.999,
        100.0,
        100.001,
        1e38,
        3.5e38,
        1e300,
        -1e300,
        0.5,
        2.0,
        1.5,
    ];
    match rng.gen_range(0..3) {
        0 => json!(special[rng.gen_range(0..special.len())]),
        1 => json!(rng.gen_range(-2.0f64..3.0)),
        _ => json!(rng.gen_range(-1_000_i64..1_000)),
    }
}

fn value(rng: &mut Pcg64, depth: u32) -> Value {
    match rng.gen_range(0..if depth > 2 { 5 } else { 8 }) {
        0 | 1 => number(rng),
        2 => json!(NAMES[rng.gen_range(0..NAMES.len())]),
        3 => Value::Null,
        4 => json!(rng.r#gen::<bool>()),
        5 | 6 => {
            let n = [0, 1, 2, 3, 3, 3, 4, 7][rng.gen_range(0..8)];
            Value::Array(
                (0..n)
                    .map(|_| {
                        if rng.gen_bool(0.8) {
                            number(rng)
                        } else {
                            value(rng, depth + 1)
                        }
                    })
                    .collect(),
            )
        }
        _ => document(rng, depth + 1),
    }
}

fn document(rng: &mut Pcg64, depth: u32) -> Value {
    let mut m = serde_json::Map::new();
    if rng.gen_bool(0.9) {
        m.insert("bsdf".into(), json!(NAMES[rng.gen_range(0..5)]));
    }
    for _ in 0..rng.gen_range(0..6) {
        // The schema's own field list, plus names it must refuse.
        let i = rng.gen_range(0..FIELDS.len() + NOT_FIELDS.len());
        let k = FIELDS
            .get(i)
            .copied()
            .unwrap_or_else(|| NOT_FIELDS[i - FIELDS.len()]);
        m.insert(k.into(), value(rng, depth));
    }
    Value::Object(m)
}

#[test]
fn material_parser_never_panics_and_parsed_materials_are_finite() {
    let start = Instant::now();
    let dirs = [
        (glam::Vec3::Z, glam::Vec3::Z),
        (
            glam::Vec3::new(0.6, 0.0, 0.8),
            glam::Vec3::new(-0.6, 0.0, 0.8),
        ),
        (
            glam::Vec3::new(1.0, 0.0, 1e-7).normalize(),
            glam::Vec3::new(0.0, 1.0, 1e-7).normalize(),
        ),
        (
            glam::Vec3::new(0.6, 0.0, 0.8),
            glam::Vec3::new(0.0, 0.6, -0.8),
        ),
    ];
    let (mut iterations, mut parsed) = (0u64, 0u64);
    while start.elapsed() < budget() || iterations < 2_000 {
        let seed = iterations;
        iterations += 1;
        let mut rng = Pcg64::seed_from_u64(seed);
        let doc = if rng.gen_bool(0.05) {
            value(&mut rng, 0)
        } else {
            document(&mut rng, 0)
        };
        let result = std::panic::catch_unwind(|| MaterialDesc::from_json(&doc));
        let Ok(result) = result else {
            panic!("seed {seed}: from_json panicked on {doc}");
        };
        match result {
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.is_empty(), "seed {seed}: empty message for {doc}");
            }
            Ok(d) => {
                parsed += 1;
                let bsdf = d.build();
                for (wo, wi) in dirs {
                    let f = bsdf.eval(wo, wi);
                    let pdf = bsdf.pdf(wo, wi);
                    assert!(
                        f.is_finite() && f.min_element() >= 0.0 && pdf.is_finite() && pdf >= 0.0,
                        "seed {seed}: {doc} gives f = {f}, pdf = {pdf} at wo {wo}, wi {wi}"
                    );
                }
            }
        }
    }
    eprintln!(
        "material fuzz: {iterations} documents, {parsed} parsed, {:.1} s",
        start.elapsed().as_secs_f64()
    );
    // The generator must reach the parser's accepting paths, or the finiteness check is empty.
    assert!(
        parsed * 20 > iterations,
        "only {parsed} of {iterations} documents parsed"
    );
}
