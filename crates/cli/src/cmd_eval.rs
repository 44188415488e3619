//! `specula eval`: reads JSON lines `{"material": {...}, "wo": [x,y,z], "wi": [x,y,z]}` on stdin
//! and writes one line per input, `{"f": [r,g,b], "pdf": p}` or `{"error": "..."}`. Directions
//! are in the local shading frame, any length > 0, normalised here (in f64). Exits non-zero if
//! any line failed.
//!
//! Streaming, in memory that does not grow with the input: stdin is read in chunks of
//! [`CHUNK`] bytes cut at a line end; each chunk is split into blocks of about [`BLOCK`] bytes
//! that rayon parses and evaluates in parallel, and the blocks' outputs are written in input
//! order before the next chunk is read. Within a block, consecutive lines with the same
//! material text form a run whose directions are gathered in structure-of-arrays form and
//! evaluated with `batch::eval_pdf_batch` (the SIMD lane kernels where the model has one).
//! Built materials are cached by their raw JSON text (a material change within a block is one
//! cache look-up), so a stream with few distinct materials pays parsing and table
//! integration once per material. Numbers are written as serde_json writes f32 (`zmij`).

use anyhow::Context;
use rayon::prelude::*;
use specula_brdf::batch::{DirBuf, EvalPdfBuf, eval_pdf_batch};
use specula_brdf::eval_line::{direction, parse_fast, parse_line};
use specula_brdf::{Bsdf, MaterialDesc};
use std::collections::HashMap;
use std::io::{Read, Write};
use std::sync::{Arc, RwLock};

/// Arguments of `specula eval` (none yet: the input is stdin).
#[derive(Debug, clap::Args)]
pub struct EvalArgs {}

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

/// A run of consecutive lines with one material, gathered for the batch path.
struct Run<'a> {
    material: &'a str,
    built: Built,
    wo: DirBuf,
    wi: DirBuf,
    out: EvalPdfBuf,
}

fn write_error(out: &mut Vec<u8>, line_no: usize, e: &str) {
    let msg = serde_json::json!({ "error": format!("line {line_no}: {e}") });
    out.extend_from_slice(msg.to_string().as_bytes());
    out.push(b'\n');
}

impl Run<'_> {
    /// Evaluates the gathered lines (first line number `first`) and appends their output.
    fn flush(&mut self, out: &mut Vec<u8>, first: usize, ok: &mut bool) {
        let n = self.wo.len();
        if n == 0 {
            return;
        }
        match self.built.as_ref() {
            Err(e) => {
                for j in 0..n {
                    *ok = false;
                    write_error(out, first + j, e);
                }
            }
            Ok(bsdf) => {
                self.out.resize(n);
                // The lengths agree by construction, so the batch cannot fail; report it as a
                // line error rather than panic if it ever did.
                if let Err(e) = eval_pdf_batch(
                    bsdf,
                    self.wo.as_dirs(),
                    self.wi.as_dirs(),
                    self.out.as_out(),
                ) {
                    for j in 0..n {
                        *ok = false;
                        write_error(out, first + j, &e.to_string());
                    }
                } else {
                    let mut num = zmij::Buffer::new();
                    for j in 0..n {
                        let (f, pdf) = self.out.get(j);
                        if !f.is_finite() || !pdf.is_finite() {
                            *ok = false;
                            write_error(
                                out,
                                first + j,
                                &format!(
                                    "non-finite result f={f} pdf={pdf} (a bug: please report the line)"
                                ),
                            );
                            continue;
                        }
                        out.extend_from_slice(b"{\"f\":[");
                        out.extend_from_slice(num.format_finite(f.x).as_bytes());
                        out.push(b',');
                        out.extend_from_slice(num.format_finite(f.y).as_bytes());
                        out.push(b',');
                        out.extend_from_slice(num.format_finite(f.z).as_bytes());
                        out.extend_from_slice(b"],\"pdf\":");
                        out.extend_from_slice(num.format_finite(pdf).as_bytes());
                        out.extend_from_slice(b"}\n");
                    }
                }
            }
        }
        self.wo.clear();
        self.wi.clear();
    }
}

/// Evaluates a block of whole lines whose first line is number `first_line`; returns the
/// output bytes and whether every line succeeded.
fn eval_block(cache: &Cache, block: &[u8], first_line: usize) -> (Vec<u8>, bool) {
    let mut out = Vec::with_capacity(block.len());
    let mut ok = true;
    let mut run: Option<Run> = None;
    let mut run_first = first_line;
    let mut line_no = first_line;
    let mut rest = block;
    while !rest.is_empty() {
        let end = memchr::memchr(b'\n', rest).map_or(rest.len(), |p| p + 1);
        let (raw, r) = rest.split_at(end);
        rest = r;
        let raw = raw.strip_suffix(b"\n").unwrap_or(raw);
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let known = run.as_ref().map(|r| r.material.as_bytes());
        let fast = parse_fast(raw, known).and_then(|(mb, wo, wi)| {
            // The fast path's material bytes are valid (UTF-8 and JSON) once they built: the
            // current run's material, or the cache's verdict. A material that fails goes
            // through serde so that the line gets serde's error, exactly as without the fast
            // path.
            let m = match run.as_ref() {
                Some(r) if r.material.as_bytes() == mb && r.built.is_ok() => r.material,
                _ => {
                    let m = std::str::from_utf8(mb).ok()?;
                    cache.get(m).is_ok().then_some(m)?
                }
            };
            Some((m, wo, wi))
        });
        let parsed = match fast {
            Some((m, wo, wi)) => {
                direction("wo", wo).and_then(|wo| Ok((m, wo, direction("wi", wi)?)))
            }
            None => std::str::from_utf8(raw)
                .map_err(|e| format!("invalid input line: {e}"))
                .and_then(parse_line),
        };
        match parsed {
            Ok((material, wo, wi)) => {
                if run.as_ref().is_some_and(|r| r.material != material) {
                    if let Some(r) = run.as_mut() {
                        r.flush(&mut out, run_first, &mut ok);
                    }
                    run = None;
                }
                let r = run.get_or_insert_with(|| {
                    run_first = line_no;
                    Run {
                        material,
                        built: cache.get(material),
                        wo: DirBuf::default(),
                        wi: DirBuf::default(),
                        out: EvalPdfBuf::default(),
                    }
                });
                if r.wo.is_empty() {
                    run_first = line_no;
                }
                r.wo.push(wo);
                r.wi.push(wi);
            }
            Err(e) => {
                if let Some(r) = run.as_mut() {
                    r.flush(&mut out, run_first, &mut ok);
                }
                ok = false;
                write_error(&mut out, line_no, &e);
            }
        }
        line_no += 1;
    }
    if let Some(r) = run.as_mut() {
        r.flush(&mut out, run_first, &mut ok);
    }
    (out, ok)
}

/// Bytes read from stdin per chunk (the memory bound, with the chunk's output).
const CHUNK: usize = 8 << 20;

/// Bytes per parallel block within a chunk.
const BLOCK: usize = 64 << 10;

/// Splits `chunk` (whole lines) into blocks of about [`BLOCK`] bytes at line ends, with the
/// number of the first line of each.
fn blocks(chunk: &[u8], first_line: usize) -> (Vec<(&[u8], usize)>, usize) {
    let mut out = Vec::with_capacity(chunk.len() / BLOCK + 1);
    let mut rest = chunk;
    let mut line = first_line;
    while !rest.is_empty() {
        let cut = if rest.len() <= BLOCK {
            rest.len()
        } else {
            memchr::memchr(b'\n', &rest[BLOCK..]).map_or(rest.len(), |p| BLOCK + p + 1)
        };
        let (b, r) = rest.split_at(cut);
        out.push((b, line));
        line += memchr::memchr_iter(b'\n', b).count() + usize::from(!b.ends_with(b"\n"));
        rest = r;
    }
    (out, line)
}

/// Appends up to `want` bytes from `input` to `buf` (into its spare capacity, no zeroing);
/// sets `eof` when the input ended.
fn fill(
    input: &mut impl Read,
    buf: &mut Vec<u8>,
    want: usize,
    eof: &mut bool,
) -> anyhow::Result<()> {
    let n = input
        .take(want as u64)
        .read_to_end(buf)
        .context("reading stdin")?;
    *eof |= n < want;
    Ok(())
}

pub fn run(_args: &EvalArgs) -> anyhow::Result<bool> {
    let cache = Cache::default();
    let mut input = std::io::stdin();
    let mut out = std::io::stdout();
    let mut ok = true;
    let mut buf: Vec<u8> = Vec::with_capacity(CHUNK + (64 << 10));
    let mut next: Vec<u8> = Vec::with_capacity(CHUNK + (64 << 10));
    let mut pending: Vec<(Vec<u8>, bool)> = Vec::new();
    let mut line_no = 1usize;
    let mut eof = false;
    fill(&mut input, &mut buf, CHUNK, &mut eof)?;
    loop {
        // Cut the chunk after its last newline; the partial line starts the next chunk.
        let cut = if eof {
            buf.len()
        } else {
            match memchr::memrchr(b'\n', &buf) {
                Some(p) => p + 1,
                None => {
                    // A line longer than the chunk: keep reading into it.
                    fill(&mut input, &mut buf, 64 << 10, &mut eof)?;
                    continue;
                }
            }
        };
        if cut == 0 {
            break;
        }
        next.clear();
        next.extend_from_slice(&buf[cut..]);
        let (parts, next_line) = blocks(&buf[..cut], line_no);
        // Evaluate this chunk in parallel while the previous chunk's output is written and
        // the next chunk is read (two chunks in memory at most, each with its output).
        let (results, io) = rayon::join(
            || {
                parts
                    .par_iter()
                    .map(|(b, first)| eval_block(&cache, b, *first))
                    .collect::<Vec<_>>()
            },
            || -> anyhow::Result<()> {
                for (bytes, _) in &pending {
                    out.write_all(bytes).context("writing stdout")?;
                }
                if !eof {
                    let want = CHUNK.saturating_sub(next.len());
                    fill(&mut input, &mut next, want, &mut eof)?;
                }
                Ok(())
            },
        );
        io?;
        ok &= pending.iter().all(|r| r.1);
        pending = results;
        line_no = next_line;
        std::mem::swap(&mut buf, &mut next);
    }
    for (bytes, good) in &pending {
        ok &= good;
        out.write_all(bytes).context("writing stdout")?;
    }
    out.flush().context("writing stdout")?;
    Ok(ok)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_material_json_gets_serdes_error() {
        // Balanced braces but not JSON: the fast path finds the extent, the build fails, and
        // the line is reported by serde_json as without the fast path.
        let line = br#"{"material":{"bsdf" "diffuse"},"wo":[0,0,1],"wi":[0,0,1]}"#;
        let (out, ok) = eval_block(&Cache::default(), line, 1);
        assert!(!ok);
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("line 1: invalid input line"), "{text}");
    }
}
