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
