//! The line format of `specula eval`: `{"material": {...}, "wo": [x,y,z], "wi": [x,y,z]}`, one
//! JSON object per line, parsed by serde_json ([`parse_reference`], the reference) or by a fast
//! path for the canonical shape ([`parse_fast`]) that gives the same values bit for bit.
//!
//! Here beside the material schema rather than in the CLI so that the coverage-guided fuzz
//! workspace (`fuzz/`, which builds only this crate and the scene crate instrumented) can check
//! the fast path against the reference (`fuzz/src/bin/eval_line.rs`).

use glam::Vec3;
use serde::Deserialize;
use serde_json::value::RawValue;

/// One line as serde_json reads it: the material kept as its text (it is built, and cached,
/// by that text), the directions as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Line<'a> {
    #[serde(borrow)]
    material: &'a RawValue,
    wo: [f64; 3],
    wi: [f64; 3],
}

/// A direction as written, normalised in f64 and rounded to f32; an error naming the field
/// `name` unless it is 3 finite numbers with a finite length > 0.
pub fn direction(name: &str, v: [f64; 3]) -> Result<Vec3, String> {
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

/// One input line by serde_json, the reference parser: the material text and the two
/// direction triples as written (every line the fast path declines goes here).
pub fn parse_reference(text: &str) -> Result<(&str, [f64; 3], [f64; 3]), String> {
    let line: Line = serde_json::from_str(text).map_err(|e| format!("invalid input line: {e}"))?;
    Ok((line.material.get(), line.wo, line.wi))
}

/// One parsed input line: the material text and the normalised directions
/// ([`parse_reference`], then [`direction`]).
pub fn parse_line(text: &str) -> Result<(&str, Vec3, Vec3), String> {
    let (material, wo, wi) = parse_reference(text)?;
    Ok((material, direction("wo", wo)?, direction("wi", wi)?))
}

/// The fast path for the canonical line shape `{"material": {…}, "wo": [x, y, z],
/// "wi": [x, y, z]}` (keys in that order, JSON whitespace anywhere between tokens): the
/// material object's extent is found by brace matching outside strings (its bytes are checked
/// as UTF-8 and JSON when it is built, by `specula eval`; everything else on the line is ASCII
/// tokens checked here), and the six numbers are checked against the JSON number grammar and
/// converted by `Scan::number` (correctly rounded, as serde_json with `float_roundtrip`).
/// `None` for anything else — another key order, a malformed number — and the caller parses
/// the line with [`parse_line`], so both paths accept the same lines with the same values.
///
/// `known` is the material text of the previous line, if any (an extent this function found
/// before): when the line's material starts with exactly those bytes, brace matching would
/// stop at the same end (it is a deterministic scan of the same bytes, which end with the
/// object's closing brace), so one comparison replaces the scan.
pub fn parse_fast<'a>(
    text: &'a [u8],
    known: Option<&[u8]>,
) -> Option<(&'a [u8], [f64; 3], [f64; 3])> {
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
            let (lm, lwo, lwi) = parse_reference(line).expect(line);
            assert_eq!(m, lm.as_bytes(), "{line}");
            assert_eq!(wo.map(f64::to_bits), lwo.map(f64::to_bits), "{line}");
            assert_eq!(wi.map(f64::to_bits), lwi.map(f64::to_bits), "{line}");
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
                let (_, lwo, _) = parse_reference(&line).expect(&line);
                assert_eq!(wo[0].to_bits(), lwo[0].to_bits(), "{t}");
            }
        }
    }
}
