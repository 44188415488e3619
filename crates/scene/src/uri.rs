//! glTF URIs: `data:` URIs (RFC 2397, base64 per RFC 4648 §4) and relative file references
//! (percent-encoded per RFC 3986). Written here rather than taken from `gltf::import`, whose URI
//! decoding panics on malformed percent-encoding.

use std::path::{Path, PathBuf};

/// A resolved glTF URI.
pub(crate) enum UriData {
    /// Decoded `data:` payload.
    Bytes(Vec<u8>),
    /// A file next to the glTF file.
    File(PathBuf),
}

/// Resolves `uri` against the directory `base`. The error text says what is wrong with it.
pub(crate) fn resolve(uri: &str, base: &Path) -> Result<UriData, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (meta, payload) = rest
            .split_once(',')
            .ok_or("data URI without a ',' separator")?;
        if !meta.ends_with(";base64") {
            return Err("data URI is not base64-encoded (expected \";base64,\")".into());
        }
        return decode_base64(payload).map(UriData::Bytes);
    }
    if let Some(rest) = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
    {
        return Ok(UriData::File(PathBuf::from(percent_decode(rest)?)));
    }
    if uri.contains("://") {
        return Err(format!(
            "unsupported URI scheme in \"{uri}\" (only data: and relative files)"
        ));
    }
    Ok(UriData::File(base.join(percent_decode(uri)?)))
}

fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .ok_or_else(|| format!("truncated percent-escape in \"{s}\""))?;
            let hex =
                std::str::from_utf8(hex).map_err(|_| format!("bad percent-escape in \"{s}\""))?;
            out.push(
                u8::from_str_radix(hex, 16)
                    .map_err(|_| format!("bad percent-escape in \"{s}\""))?,
            );
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("percent-decoded URI \"{s}\" is not UTF-8"))
}

fn decode_base64(s: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0;
    let mut padding = 0;
    for (i, c) in s.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => {
                padding += 1;
                continue;
            }
            b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => {
                return Err(format!(
                    "invalid base64 character {:?} at offset {i}",
                    c as char
                ));
            }
        };
        if padding > 0 {
            return Err(format!(
                "base64 data continues after '=' padding at offset {i}"
            ));
        }
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if bits >= 6 {
        return Err("truncated base64 data".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips() {
        assert_eq!(decode_base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVsbG8h").unwrap(), b"hello!");
        assert!(decode_base64("aGV*bG8=").unwrap_err().contains("'*'"));
        assert!(decode_base64("a").is_err());
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("my%20mesh.bin").unwrap(), "my mesh.bin");
        assert!(percent_decode("bad%zz").is_err());
        assert!(percent_decode("bad%FF").is_err());
        assert!(percent_decode("bad%2").is_err());
    }
}
