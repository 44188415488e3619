//! Material files and glTF export.
//!
//! - Material JSON in the schema of `specula eval` ([`MaterialDesc::from_json_str`] validates;
//!   a file that fails leaves the editor unchanged: callers only replace state on `Ok`).
//! - Saves are atomic: the text goes to a temporary file beside the target, then a rename.
//! - [`export_into_gltf`] writes the material into a glTF's `materials[i].extras.brdf` plus a
//!   metallic–roughness fallback ([`pbr_fallback`]) for viewers that ignore the extras.

use glam::Vec3;
use serde_json::{Value, json};
use specula_brdf::{BsdfKind, MaterialDesc, MaterialError};
use std::path::{Path, PathBuf};

/// Why a file operation failed; every message names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FileError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Material {
        path: PathBuf,
        source: MaterialError,
    },
    #[error("{path}: not a glTF JSON document: {message}")]
    Gltf { path: PathBuf, message: String },
    #[error(
        "{path}: unsupported file type (open .json materials, .gltf/.glb scenes, .exr/.hdr environments)"
    )]
    Unsupported { path: PathBuf },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + '_ {
    move |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What a dropped or opened file is, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    Material,
    Scene,
    Environment,
}

impl FileKind {
    pub fn of(path: &Path) -> Result<Self, FileError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("json") => Ok(Self::Material),
            Some("gltf" | "glb") => Ok(Self::Scene),
            Some("exr" | "hdr") => Ok(Self::Environment),
            _ => Err(FileError::Unsupported {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Reads and validates a material file.
pub fn load_material(path: &Path) -> Result<MaterialDesc, FileError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    MaterialDesc::from_json_str(&text).map_err(|source| FileError::Material {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `bytes` to `path` atomically (`specula_scene::atomic`: temporary sibling, fsync, rename,
/// directory fsync), so a reader never sees a half-written file and a failed write leaves the old
/// file intact.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    specula_scene::atomic::write_bytes_atomic(path, bytes).map_err(|e| io(path)(e.into_io()))
}

/// Saves a material as pretty JSON (every field written out).
pub fn save_material(path: &Path, desc: &MaterialDesc) -> Result<(), FileError> {
    let mut text = serde_json::to_string_pretty(&desc.to_json()).expect("JSON value");
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// glTF metallic–roughness parameters approximating a material, for viewers that ignore
/// `extras.brdf`. The inverse of the scene crate's `desc_from_pbr` where one exists: conductor →
/// metallic 1, base colour = F0 (normal-incidence Fresnel); plastic / diffuse → metallic 0, base
/// colour = reflectance; dielectric → white, KHR_materials_transmission 1 and KHR_materials_ior.
/// Perceptual roughness r = √α with α the geometric mean of (αx, αy) (glTF: α = r²), clamped to
/// [0, 1]; the diffuse models take r = 1.
pub fn pbr_fallback(desc: &MaterialDesc) -> Value {
    let alpha = (desc.alpha[0] * desc.alpha[1]).max(0.0).sqrt();
    let r = alpha.sqrt().clamp(0.0, 1.0);
    let rgb = |c: Vec3| {
        json!([
            c.x.clamp(0.0, 1.0),
            c.y.clamp(0.0, 1.0),
            c.z.clamp(0.0, 1.0),
            1.0
        ])
    };
    let mut m = json!({});
    let (base, metallic, roughness) = match desc.bsdf {
        BsdfKind::Conductor => (rgb(desc.conductor_fresnel().f0()), 1.0, r),
        BsdfKind::Dielectric => (rgb(Vec3::ONE), 0.0, r),
        BsdfKind::Plastic => (rgb(desc.reflectance_or_default()), 0.0, r),
        BsdfKind::Diffuse | BsdfKind::OrenNayar => (rgb(desc.reflectance_or_default()), 0.0, 1.0),
    };
    m["pbrMetallicRoughness"] = json!({
        "baseColorFactor": base,
        "metallicFactor": metallic,
        "roughnessFactor": roughness,
    });
    if matches!(desc.bsdf, BsdfKind::Dielectric | BsdfKind::Plastic) {
        let mut ext = json!({"KHR_materials_ior": {"ior": desc.int_ior / desc.ext_ior}});
        if desc.bsdf == BsdfKind::Dielectric {
            ext["KHR_materials_transmission"] = json!({"transmissionFactor": 1.0});
        }
        m["extensions"] = ext;
    }
    m
}

/// Writes `desc` into material `index` of the glTF JSON at `target` (created as a minimal
/// document when missing; the material list grows when `index` is past its end), keeping every
/// other field. `.glb` targets are refused (their JSON chunk would need re-packing).
pub fn export_into_gltf(target: &Path, index: usize, desc: &MaterialDesc) -> Result<(), FileError> {
    let gltf_err = |message: String| FileError::Gltf {
        path: target.to_path_buf(),
        message,
    };
    if target.extension().and_then(|e| e.to_str()) != Some("gltf") {
        return Err(gltf_err("export writes .gltf (JSON) files".into()));
    }
    let mut doc: Value = if target.exists() {
        let text = std::fs::read_to_string(target).map_err(io(target))?;
        serde_json::from_str(&text).map_err(|e| gltf_err(e.to_string()))?
    } else {
        json!({"asset": {"version": "2.0", "generator": "specula-editor"}})
    };
    let root = doc
        .as_object_mut()
        .ok_or_else(|| gltf_err("the document is not a JSON object".into()))?;
    let materials = root.entry("materials").or_insert_with(|| json!([]));
    let list = materials
        .as_array_mut()
        .ok_or_else(|| gltf_err("`materials` is not an array".into()))?;
    while list.len() <= index {
        list.push(json!({"name": format!("material {}", list.len())}));
    }
    let fallback = pbr_fallback(desc);
    let mat = list[index]
        .as_object_mut()
        .ok_or_else(|| gltf_err(format!("materials[{index}] is not an object")))?;
    for (k, v) in fallback.as_object().expect("object") {
        mat.insert(k.clone(), v.clone());
    }
    let extras = mat.entry("extras").or_insert_with(|| json!({}));
    if !extras.is_object() {
        *extras = json!({});
    }
    extras["brdf"] = desc.to_json();
    if let Some(ext) = fallback.get("extensions").and_then(Value::as_object) {
        let used = root.entry("extensionsUsed").or_insert_with(|| json!([]));
        if let Some(used) = used.as_array_mut() {
            for name in ext.keys() {
                if !used.iter().any(|u| u == name) {
                    used.push(json!(name));
                }
            }
        }
    }
    let mut text = serde_json::to_string_pretty(&doc).expect("JSON value");
    text.push('\n');
    write_atomic(target, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn save_load_round_trip_and_bad_files_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.json");
        let d =
            MaterialDesc::from_json_str(r#"{"bsdf":"conductor","metal":"Cu","alpha":[0.1,0.2]}"#)
                .unwrap();
        save_material(&p, &d).unwrap();
        assert_eq!(load_material(&p).unwrap(), d);
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        std::fs::write(&p, r#"{"alpha": -1}"#).unwrap();
        let e = load_material(&p).unwrap_err().to_string();
        assert!(e.contains("m.json") && e.contains("`alpha`"), "{e}");
        assert!(FileKind::of(Path::new("x.txt")).is_err());
        assert_eq!(FileKind::of(Path::new("a.GLB")).unwrap(), FileKind::Scene);
    }

    #[test]
    fn export_keeps_the_document_and_loads_back_through_the_scene_crate() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.gltf");
        let d = MaterialDesc::from_json_str(r#"{"bsdf":"dielectric","int_ior":1.33,"alpha":0.2}"#)
            .unwrap();
        export_into_gltf(&p, 1, &d).unwrap();
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(doc["materials"].as_array().unwrap().len(), 2);
        let m = &doc["materials"][1];
        assert_eq!(MaterialDesc::from_json(&m["extras"]["brdf"]).unwrap(), d);
        assert_eq!(m["pbrMetallicRoughness"]["metallicFactor"], json!(0.0));
        let r = m["pbrMetallicRoughness"]["roughnessFactor"]
            .as_f64()
            .unwrap();
        // f32 rounding: O(1) values through a few operations, ε = 6e-8 each: r = √0.2 squared back (≲ 3 ulps).
        assert!((r * r - 0.2).abs() < 1e-6, "glTF α = r²: {r}");
        assert!(
            doc["extensionsUsed"]
                .as_array()
                .unwrap()
                .contains(&json!("KHR_materials_ior"))
        );
        // The gold F0 fallback: metallic with a yellow base colour.
        let g = MaterialDesc::from_json_str(r#"{"bsdf":"conductor","metal":"Au"}"#).unwrap();
        let f = pbr_fallback(&g);
        let c = &f["pbrMetallicRoughness"]["baseColorFactor"];
        assert!(c[0].as_f64().unwrap() > c[2].as_f64().unwrap());
    }
}
