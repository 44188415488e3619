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
use glam::Vec3;
use rayon::prelude::*;
use serde::Deserialize;
use serde_json::value::RawValue;
use specula_brdf::batch::{DirBuf, EvalPdfBuf, eval_pdf_batch};
use specula_brdf::{Bsdf, MaterialDesc};
use std::collections::HashMap;
use std::io::{Read, Write};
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

/// One parsed input line: the material text and the normalised directions (serde_json, the
/// reference parser: every line the fast path declines goes here).
fn parse_line(text: &str) -> Result<(&str, Vec3, Vec3), String> {
    let line: Line = serde_json::from_str(text).map_err(|e| format!("invalid input line: {e}"))?;
    let wo = direction("wo", line.wo)?;
    let wi = direction("wi", line.wi)?;
    Ok((line.material.get(), wo, wi))
}

/// The fast path for the canonical line shape `{"material": {…}, "wo": [x, y, z],
/// "wi": [x, y, z]}` (keys in that order, JSON whitespace anywhere between tokens): the
/// material object's extent is found by brace matching outside strings (its bytes are checked
/// as UTF-8 and JSON when it is built, see [`eval_block`]; everything else on the line is ASCII
/// tokens checked here), and the six numbers are checked against the JSON number grammar and
/// converted by [`Scan::number`] (correctly rounded, as serde_json with `float_roundtrip`).
/// `None` for anything else — another key order, a malformed number — and the caller parses
/// the line with [`parse_line`], so both paths accept the same lines with the same values.
///
/// `known` is the material text of the previous line, if any (an extent this function found
/// before): when the line's material starts with exactly those bytes, brace matching would
/// stop at the same end (it is a deterministic scan of the same bytes, which end with the
/// object's closing brace), so one comparison replaces the scan.
fn parse_fast<'a>(text: &'a [u8], known: Option<&[u8]>) -> Option<(&'a [u8], [f64; 3], [f64; 3])> {
    let mut p = Scan { b: text, i: 0 };
    p.byte(b'{')?;
    p.key(b"material")?;
    p.ws();
    let material = match known {
        Some(k) if !k.is_empty() && text[p.i..].starts_with(k) => {
            p.i += k.len();
            (p.i - k.len(), p.i)
        }
        _ => p.object()?,
    };
    p.byte(b',')?;
    p.key(b"wo")?;
    let wo = p.triple()?;
    p.byte(b',')?;
    p.key(b"wi")?;
    let wi = p.triple()?;
    p.byte(b'}')?;
    p.ws();
    if p.i != p.b.len() {
        return None;
    }
    Some((&text[material.0..material.1], wo, wi))
}

/// 10ᵏ for k ≤ 22: every one is exact in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A cursor over one line for [`parse_fast`].
struct Scan<'a> {
    b: &'a [u8],
    i: usize,
}

impl Scan<'_> {
    fn ws(&mut self) {
        while matches!(self.b.get(self.i), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.i += 1;
        }
    }

    /// Whitespace, then exactly `c`.
    fn byte(&mut self, c: u8) -> Option<()> {
        self.ws();
        (self.b.get(self.i) == Some(&c)).then(|| self.i += 1)
    }

    /// `"name"` then `:`.
    fn key(&mut self, name: &[u8]) -> Option<()> {
        self.byte(b'"')?;
        let end = self.i + name.len();
        if self.b.get(self.i..end)? != name || self.b.get(end) != Some(&b'"') {
            return None;
        }
        self.i = end + 1;
        self.byte(b':')
    }

    /// A `{…}` value's byte range: braces and brackets balanced outside strings, strings
    /// skipped with their escapes. Its content is not validated here.
    fn object(&mut self) -> Option<(usize, usize)> {
        self.ws();
        let start = self.i;
        if self.b.get(self.i) != Some(&b'{') {
            return None;
        }
        let mut depth = 0usize;
        while let Some(&c) = self.b.get(self.i) {
            self.i += 1;
            match c {
                b'{' | b'[' => depth += 1,
                b'}' | b']' => {
                    depth -= 1;
                    if depth == 0 {
                        return (c == b'}').then_some((start, self.i));
                    }
                }
                b'"' => loop {
                    match *self.b.get(self.i)? {
                        b'\\' => self.i += 2,
                        b'"' => {
                            self.i += 1;
                            break;
                        }
                        _ => self.i += 1,
                    }
                },
                _ => {}
            }
        }
        None
    }

    /// `[n, n, n]`.
    fn triple(&mut self) -> Option<[f64; 3]> {
        self.byte(b'[')?;
        let x = self.number()?;
        self.byte(b',')?;
        let y = self.number()?;
        self.byte(b',')?;
        let z = self.number()?;
        self.byte(b']')?;
        Some([x, y, z])
    }

    /// A JSON number: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?, as serde_json gives it
    /// to an f64 field. With at most 19 digits m (leading zeros counted) and a decimal exponent |e| ≤ 22
    /// and m < 2⁵³, v = m × 10ᵉ or m / 10⁻ᵉ is one correctly rounded operation on exact
    /// operands (Clinger 1990, the fast path of every correct parser); otherwise the text goes
    /// to `str::parse::<f64>` (correctly rounded). Out of f64 range: `None` (serde_json
    /// reports it).
    fn number(&mut self) -> Option<f64> {
        self.ws();
        let b = self.b;
        let start = self.i;
        let mut i = self.i;
        let neg = b.get(i) == Some(&b'-');
        if neg {
            i += 1;
        }
        // Every digit (leading zeros included) goes into m while there are at most 19 of them,
        // so m is exact (< 10¹⁹ < 2⁶⁴); a longer mantissa takes the slow path below.
        let mut m: u64 = 0;
        let mut nd = 0usize;
        let mut e10: i64 = 0;
        match *b.get(i)? {
            b'0' => {
                i += 1;
                nd = 1;
            }
            b'1'..=b'9' => {
                while let Some(&c) = b.get(i).filter(|c| c.is_ascii_digit()) {
                    m = m.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
                    nd += 1;
                    i += 1;
                }
            }
            _ => return None,
        }
        if b.get(i) == Some(&b'.') {
            i += 1;
            let s = i;
            while let Some(&c) = b.get(i).filter(|c| c.is_ascii_digit()) {
                m = m.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
                i += 1;
            }
            if i == s {
                return None;
            }
            nd += i - s;
            e10 = -((i - s) as i64);
        }
        if matches!(b.get(i), Some(b'e' | b'E')) {
            i += 1;
            let eneg = match b.get(i) {
                Some(b'-') => {
                    i += 1;
                    true
                }
                Some(b'+') => {
                    i += 1;
                    false
                }
                _ => false,
            };
            let s = i;
            let mut e: i64 = 0;
            while let Some(&c) = b.get(i).filter(|c| c.is_ascii_digit()) {
                e = (e * 10 + i64::from(c - b'0')).min(1 << 40);
                i += 1;
            }
            if i == s {
                return None;
            }
            e10 += if eneg { -e } else { e };
        }
        self.i = i;
        let v = if nd <= 19 && m < (1 << 53) && (-22..=22).contains(&e10) {
            let x = m as f64;
            let k = e10.unsigned_abs() as usize;
            let v = if e10 < 0 { x / POW10[k] } else { x * POW10[k] };
            if neg { -v } else { v }
        } else {
            // ASCII by construction.
            std::str::from_utf8(&b[start..i]).ok()?.parse().ok()?
        };
        v.is_finite().then_some(v)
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

    /// Lines the fast path must accept, with serde_json's values (bit for bit: both parsers
    /// round correctly; serde_json is built with `float_roundtrip`).
    const CANONICAL: &[&str] = &[
        r#"{"material":{"bsdf":"diffuse","reflectance":0.5},"wo":[0,0,1],"wi":[0.3,-0.2,0.9]}"#,
        r#" { "material" : { "bsdf" : "conductor" , "metal" : "Au" , "alpha" : [0.1, 0.2] } , "wo" : [ -0.0 , 1e-3 , 0.5E+2 ] , "wi" : [1, 2.5e0, 3] } "#,
        "{\"material\":{\"bsdf\":\"diffuse\",\"name\":\"a}\\\"]{\"},\"wo\":[0.1,0.2,0.3],\"wi\":[0.7,0.1,0.70710678118654757]}\r",
        r#"{"material":{"bsdf":"diffuse"},"wo":[123456789012345678901234567890,1,1],"wi":[1e-300,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[-0,-0.0,0e5],"wi":[9007199254740993,0.1e-22,1.7976931348623157e308]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0.000000000000000000000000123456,12345678901234567890e-30,-5],"wi":[2.2250738585072014e-308,4.9e-324,1E22]}"#,
    ];

    /// Lines it must decline (serde_json then accepts or reports them).
    const DECLINED: &[&str] = &[
        r#"{"wo":[0,0,1],"material":{"bsdf":"diffuse"},"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[01,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[1.,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[+1,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[1e400,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[inf,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0,1],"wi":[0,0,1]} x"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0,1],"wi":[0,0,1],"x":1}"#,
        r#"{"material":{"bsdf":"diffuse"],"wo":[0,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0,1,2],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diff"#,
    ];

    #[test]
    fn fast_path_agrees_with_serde() {
        for line in CANONICAL {
            let (m, wo, wi) =
                parse_fast(line.as_bytes(), None).unwrap_or_else(|| panic!("declined {line}"));
            let l: Line = serde_json::from_str(line).expect(line);
            assert_eq!(m, l.material.get().as_bytes(), "{line}");
            assert_eq!(wo.map(f64::to_bits), l.wo.map(f64::to_bits), "{line}");
            assert_eq!(wi.map(f64::to_bits), l.wi.map(f64::to_bits), "{line}");
            // With the previous line's material known (this one's, or another line's): the
            // same extent and values as the scan.
            for other in CANONICAL {
                let k = parse_fast(other.as_bytes(), None).expect(other).0;
                assert_eq!(
                    parse_fast(line.as_bytes(), Some(k)),
                    Some((m, wo, wi)),
                    "{line}"
                );
            }
        }
        for line in DECLINED {
            assert!(
                parse_fast(line.as_bytes(), None).is_none(),
                "accepted {line}"
            );
        }
    }

    #[test]
    fn fast_numbers_equal_serde_bit_for_bit() {
        // 30k values spanning 10⁻³⁰…10³⁰ in three notations (shortest round trip, scientific,
        // 9 fixed decimals) on both sides of the fast path's limits (19 digits, |e| ≤ 22).
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..10_000 {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (next() % 61) as i32 - 30;
            let v = (u - 0.5) * 10f64.powi(e);
            for t in [format!("{v}"), format!("{v:e}"), format!("{v:.9}")] {
                let line = format!(r#"{{"material":{{}},"wo":[{t},0,1],"wi":[0,0,1]}}"#);
                let (_, wo, _) = parse_fast(line.as_bytes(), None).expect(&line);
                let l: Line = serde_json::from_str(&line).expect(&line);
                assert_eq!(wo[0].to_bits(), l.wo[0].to_bits(), "{t}");
            }
        }
    }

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
