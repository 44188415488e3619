//! The fuzz targets' shared harness: each target feeds AFL++'s bytes to one loader and requires an
//! `Ok` or an `Err`, never a panic (`panic = "abort"` in this crate's profile: AFL++ records an
//! abort as a crash and keeps the input under `fuzz/out/<target>/default/crashes/`).
//!
//! Loaders that read from a path get the bytes through a per-process scratch file under
//! `/dev/shm` (or the temp directory) named with the extension that selects the decoder.

use glam::{Vec2, Vec3};
use specula_brdf::{Bxdf, MaterialDesc};
use std::path::PathBuf;

/// Writes `data` to a per-process scratch file with extension `ext` and returns its path.
pub fn scratch_file(ext: &str, data: &[u8]) -> PathBuf {
    let dir = if std::path::Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    let path = dir.join(format!("specula-fuzz-{}.{ext}", std::process::id()));
    // A failing write is the harness's fault, not the loader's: abort loudly.
    std::fs::write(&path, data).expect("fuzz scratch file");
    path
}

/// Directions where models fail first: normal, oblique, grazing, exactly in the plane, and the
/// lower hemisphere (transmission, two-sided reflection).
fn directions() -> [(Vec3, Vec3); 6] {
    let g = Vec3::new(1.0, 0.0, 1e-7).normalize();
    [
        (Vec3::Z, Vec3::Z),
        (Vec3::new(0.6, 0.0, 0.8), Vec3::new(-0.6, 0.0, 0.8)),
        (g, Vec3::new(-g.x, 0.0, g.z)),
        (Vec3::X, Vec3::Z),
        (
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(-0.3, 0.1, -0.9).normalize(),
        ),
        (Vec3::new(0.0, 0.6, -0.8), Vec3::new(0.0, -0.6, -0.8)),
    ]
}

/// Material JSON (a file, a glTF `extras.brdf`, a `specula eval` material): when it parses, the
/// model's f, pdf and sample weight must be finite and non-negative at `directions()`.
pub fn material_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let desc = match MaterialDesc::from_json_str(text) {
        Ok(d) => d,
        Err(e) => {
            assert!(!e.to_string().is_empty(), "an error without a message");
            return;
        }
    };
    let bsdf = desc.build();
    for (wo, wi) in directions() {
        let f = bsdf.eval(wo, wi);
        let pdf = bsdf.pdf(wo, wi);
        assert!(
            f.is_finite() && f.min_element() >= 0.0 && pdf.is_finite() && pdf >= 0.0,
            "{text}: f = {f}, pdf = {pdf} at wo {wo}, wi {wi}"
        );
        for u in [Vec2::new(0.3, 0.7), Vec2::new(0.999_999, 0.0), Vec2::ZERO] {
            if let Some(s) = bsdf.sample(wo, 0.5, u) {
                assert!(
                    s.f.is_finite()
                        && s.f.min_element() >= 0.0
                        && s.pdf.is_finite()
                        && s.pdf >= 0.0,
                    "{text}: sample at wo {wo}, u {u}: f = {}, pdf = {}",
                    s.f,
                    s.pdf
                );
            }
        }
    }
}

/// glTF or GLB bytes through the whole scene build (rules, accessors, textures, BVH).
pub fn scene(data: &[u8]) {
    let ext = if data.starts_with(b"glTF") {
        "glb"
    } else {
        "gltf"
    };
    let path = scratch_file(ext, data);
    if let Err(e) = specula_scene::Scene::load(&path) {
        assert!(!e.to_string().is_empty(), "an error without a message");
    }
}

/// An environment map (`ext` is "exr" or "hdr") through decode, validation and the sampling tables.
pub fn environment(ext: &str, data: &[u8]) {
    let path = scratch_file(ext, data);
    if let Err(e) = specula_scene::Environment::load(&path) {
        assert!(!e.to_string().is_empty(), "an error without a message");
    }
}

/// `specula eval` input lines (`specula_brdf::eval_line`): the fast path must never disagree
/// with serde_json. For every line the fast path accepts whose material text is JSON, serde_json
/// must accept the line with the same material text and the same six numbers bit for bit; with
/// the material known from a previous line the fast path must give the same result as its scan;
/// the reference and `parse_line` must return (never panic) on any line.
pub fn eval_line(data: &[u8]) {
    use specula_brdf::eval_line::{parse_fast, parse_line, parse_reference};
    for raw in data.split(|&b| b == b'\n') {
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let text = std::str::from_utf8(raw).ok();
        if let Some(t) = text {
            let _ = parse_line(t);
        }
        let Some((m, wo, wi)) = parse_fast(raw, None) else {
            continue;
        };
        assert_eq!(
            parse_fast(raw, Some(m)),
            Some((m, wo, wi)),
            "known material"
        );
        let material_is_json = std::str::from_utf8(m)
            .ok()
            .is_some_and(|s| serde_json::from_str::<serde::de::IgnoredAny>(s).is_ok());
        let Some(t) = text.filter(|_| material_is_json) else {
            continue;
        };
        let (rm, rwo, rwi) = match parse_reference(t) {
            Ok(r) => r,
            Err(e) => panic!("fast path accepted, serde_json refused: {e}\n{t}"),
        };
        assert_eq!(rm.as_bytes(), m, "material text\n{t}");
        assert_eq!(rwo.map(f64::to_bits), wo.map(f64::to_bits), "wo\n{t}");
        assert_eq!(rwi.map(f64::to_bits), wi.map(f64::to_bits), "wi\n{t}");
    }
}
