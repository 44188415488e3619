//! `specula eval`: reads JSON lines `{"material": {...}, "wo": [x,y,z], "wi": [x,y,z]}` on stdin
//! and writes one line per input, `{"f": [r,g,b], "pdf": p}` or `{"error": "..."}`. Directions
//! are in the local shading frame, any length > 0, normalised here (in f64). Exits non-zero if
//! any line failed.
//!
//! Throughput: input is read in blocks of lines that rayon evaluates in parallel (output order
//! kept); built materials are cached by their raw JSON text, so a stream with few distinct
//! materials pays parsing and table integration once per material.

use anyhow::Context;
use glam::Vec3;
use rayon::prelude::*;
use serde::Deserialize;
use serde_json::value::RawValue;
use specula_brdf::{Bsdf, Bxdf, MaterialDesc};
use std::collections::HashMap;
use std::io::{BufRead, BufWriter, Write};
use std::sync::{Arc, RwLock};

/// Arguments of `specula eval` (none yet: the input is stdin).
#[derive(Debug, clap::Args)]
pub struct EvalArgs {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Line<'a> {
    #[serde(borrow)]
    material: &'a RawValue,
    wo: [f64; 3],
    wi: [f64; 3],
}

type Built = Arc<Result<Bsdf, String>>;

/// Materials built so far, keyed by their JSON text.
#[derive(Default)]
struct Cache {
    map: RwLock<HashMap<String, Built>>,
}

impl Cache {
    fn get(&self, raw: &str) -> Built {
        if let Some(b) = self.map.read().ok().and_then(|m| m.get(raw).cloned()) {
            return b;
        }
        let built = Arc::new(
            MaterialDesc::from_json_str(raw)
                .map(|d| d.build())
                .map_err(|e| e.to_string()),
        );
        if let Ok(mut m) = self.map.write() {
            if m.len() > 100_000 {
                m.clear();
            }
            m.insert(raw.to_string(), built.clone());
        }
        built
    }
}

fn direction(name: &str, v: [f64; 3]) -> Result<Vec3, String> {
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !v.iter().all(|x| x.is_finite()) || len <= 0.0 || !len.is_finite() {
        return Err(format!(
            "field `{name}`: expected 3 finite numbers with length > 0, got {v:?}"
        ));
    }
    Ok(Vec3::new(
        (v[0] / len) as f32,
        (v[1] / len) as f32,
        (v[2] / len) as f32,
    ))
}

/// Evaluates one input line into one output line; `Err` carries the error line.
fn eval_line(cache: &Cache, text: &str) -> Result<String, String> {
    let line: Line = serde_json::from_str(text).map_err(|e| format!("invalid input line: {e}"))?;
    let wo = direction("wo", line.wo)?;
    let wi = direction("wi", line.wi)?;
    let built = cache.get(line.material.get());
    let bsdf = built.as_ref().as_ref().map_err(|e| e.clone())?;
    let f = bsdf.eval(wo, wi);
    let pdf = bsdf.pdf(wo, wi);
    if !f.is_finite() || !pdf.is_finite() {
        return Err(format!(
            "non-finite result f={f} pdf={pdf} (a bug: please report the line)"
        ));
    }
    #[derive(serde::Serialize)]
    struct Out {
        f: [f32; 3],
        pdf: f32,
    }
    serde_json::to_string(&Out {
        f: f.to_array(),
        pdf,
    })
    .map_err(|e| e.to_string())
}

/// Lines per parallel block.
const BLOCK: usize = 1 << 15;

pub fn run(_args: &EvalArgs) -> anyhow::Result<bool> {
    let cache = Cache::default();
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let stdout = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 20, stdout.lock());
    let mut ok = true;
    let mut lines: Vec<String> = Vec::with_capacity(BLOCK);
    let mut line_no = 0usize;
    loop {
        lines.clear();
        for _ in 0..BLOCK {
            let mut s = String::new();
            if input.read_line(&mut s).context("reading stdin")? == 0 {
                break;
            }
            lines.push(s);
        }
        if lines.is_empty() {
            break;
        }
        let results: Vec<Result<String, String>> = lines
            .par_iter()
            .map(|l| eval_line(&cache, l.trim_end_matches(['\n', '\r'])))
            .collect();
        for r in results {
            line_no += 1;
            match r {
                Ok(s) => writeln!(out, "{s}"),
                Err(e) => {
                    ok = false;
                    let msg = serde_json::json!({ "error": format!("line {line_no}: {e}") });
                    writeln!(out, "{msg}")
                }
            }
            .context("writing stdout")?;
        }
        if lines.len() < BLOCK {
            break;
        }
    }
    out.flush().context("writing stdout")?;
    Ok(ok)
}
