//! glTF 2.0 specification rules that matter for rendering, checked on the JSON before anything
//! is read, the way the Khronos glTF-Validator checks them. A violation is a
//! [`SceneError::Rule`] naming the file, the item (`meshes[2].primitives[0].attributes.NORMAL`)
//! and the rule, with the glTF-Validator issue code, e.g. `VALUE_NOT_IN_RANGE`.
//!
//! Rules (glTF 2.0 specification, section numbers of the 2.0.1 text):
//! - material factors (§5.19–5.22): `baseColorFactor`, `metallicFactor`, `roughnessFactor`,
//!   `emissiveFactor`, `occlusionTexture.strength` in [0, 1]; `alphaCutoff` ≥ 0; `texCoord` ≥ 0;
//!   KHR_materials_ior `ior` = 0 or ≥ 1, KHR_materials_transmission `transmissionFactor` and
//!   KHR_materials_specular `specularFactor` in [0, 1], `specularColorFactor` ≥ 0,
//!   KHR_materials_emissive_strength `emissiveStrength` ≥ 0; KHR_texture_transform values finite;
//! - samplers (§5.26): filter and wrap enums;
//! - accessors (§3.6.2, §5.1): component type and type enums, `count` ≥ 1, `normalized` only
//!   for 8/16-bit integers, `byteOffset` and the total offset multiples of the component size,
//!   `min`/`max` with one value per component;
//! - buffer views (§5.11): `byteLength` ≥ 1, `byteStride` in [4, 252] and a multiple of 4;
//! - mesh primitives (§3.7.2): `mode` in 0..=6; each attribute in a format the specification
//!   allows for its semantic (§3.7.2.1 table), or one KHR_mesh_quantization allows when the
//!   file uses that extension; vertex attributes 4-byte aligned; every attribute with the same
//!   `count`; POSITION with `min` and `max`; `indices` a SCALAR of unsigned 8/16/32-bit integers,
//!   not normalized, its buffer view without `byteStride`; morph targets only
//!   POSITION/NORMAL/TANGENT (and TEXCOORD_n/COLOR_n) with the base's count, the same number of
//!   targets in every primitive of a mesh and `weights` of that length (mesh and node); every
//!   `texCoord` a material asks for present as a `TEXCOORD_n` attribute;
//! - nodes (§5.25): not both `matrix` and TRS;
//! - cameras (§5.12–5.14): `yfov`, `aspectRatio`, `znear` > 0, `zfar` > `znear`;
//! - KHR_lights_punctual: `intensity` ≥ 0, `color` in [0, 1], `range` > 0,
//!   0 ≤ `innerConeAngle` < `outerConeAngle` ≤ π/2.
//!
//! Data-dependent rules (index values, primitive restart, non-finite floats, POSITION within
//! `min`/`max`, sparse index order) are checked where the data is read, in [`crate::gltf_load`].

use crate::error::SceneError;
use serde_json::{Map, Value};
use std::path::Path;

/// The extension that allows integer vertex attributes (KHR_mesh_quantization).
pub const MESH_QUANTIZATION: &str = "KHR_mesh_quantization";

const BYTE: u64 = 5120;
const UNSIGNED_BYTE: u64 = 5121;
const SHORT: u64 = 5122;
const UNSIGNED_SHORT: u64 = 5123;
const UNSIGNED_INT: u64 = 5125;
const FLOAT: u64 = 5126;

/// glTF name of a component type.
pub fn component_type_name(t: u64) -> &'static str {
    match t {
        BYTE => "BYTE",
        UNSIGNED_BYTE => "UNSIGNED_BYTE",
        SHORT => "SHORT",
        UNSIGNED_SHORT => "UNSIGNED_SHORT",
        UNSIGNED_INT => "UNSIGNED_INT",
        FLOAT => "FLOAT",
        _ => "unknown",
    }
}

fn component_size(t: u64) -> u64 {
    match t {
        BYTE | UNSIGNED_BYTE => 1,
        SHORT | UNSIGNED_SHORT => 2,
        _ => 4,
    }
}

fn type_components(t: &str) -> Option<usize> {
    Some(match t {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// An accessor format: (type, component type, normalized).
type Format = (&'static str, u64, bool);

const F: bool = false;
const N: bool = true;

/// Formats glTF 2.0 §3.7.2.1 allows per vertex attribute semantic (and, in the second list,
/// the ones KHR_mesh_quantization adds). `None`: a semantic this table does not constrain
/// (application-specific `_NAME` attributes).
fn allowed_formats(semantic: &str, target: bool) -> Option<(Vec<Format>, Vec<Format>)> {
    let un = |ty: &'static str| vec![(ty, UNSIGNED_BYTE, N), (ty, UNSIGNED_SHORT, N)];
    let quant_signed = |ty: &'static str| vec![(ty, BYTE, N), (ty, SHORT, N)];
    let base = |ty| vec![(ty, FLOAT, F)];
    let family = semantic.split_once('_').map_or(semantic, |(f, _)| f);
    Some(match (semantic, family) {
        ("POSITION", _) => {
            let ints = [BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT];
            let quant = ints
                .iter()
                .flat_map(|&t| [("VEC3", t, F), ("VEC3", t, N)])
                .collect();
            (base("VEC3"), quant)
        }
        ("NORMAL", _) => (base("VEC3"), quant_signed("VEC3")),
        // Morph-target tangents are VEC3 (no handedness), §3.7.2.2.
        ("TANGENT", _) if target => (base("VEC3"), quant_signed("VEC3")),
        ("TANGENT", _) => (base("VEC4"), quant_signed("VEC4")),
        (_, "TEXCOORD") => {
            let mut b = base("VEC2");
            b.extend(un("VEC2"));
            let quant = vec![
                ("VEC2", BYTE, F),
                ("VEC2", BYTE, N),
                ("VEC2", UNSIGNED_BYTE, F),
                ("VEC2", SHORT, F),
                ("VEC2", SHORT, N),
                ("VEC2", UNSIGNED_SHORT, F),
            ];
            (b, quant)
        }
        (_, "COLOR") => {
            let mut b = base("VEC3");
            b.extend(base("VEC4"));
            b.extend(un("VEC3"));
            b.extend(un("VEC4"));
            (b, Vec::new())
        }
        (_, "JOINTS") => (
            vec![("VEC4", UNSIGNED_BYTE, F), ("VEC4", UNSIGNED_SHORT, F)],
            Vec::new(),
        ),
        (_, "WEIGHTS") => {
            let mut b = base("VEC4");
            b.extend(un("VEC4"));
            (b, Vec::new())
        }
        _ => return None,
    })
}

fn format_name((ty, ct, norm): Format) -> String {
    let n = if norm { " normalized" } else { "" };
    format!("{ty} {}{n}", component_type_name(ct))
}

/// The first rule violation, as `(item, rule)`.
type Violation = (String, String);

struct Checker<'a> {
    root: &'a Map<String, Value>,
    quantization: bool,
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

fn get<'v>(v: &'v Value, key: &str) -> Option<&'v Value> {
    v.as_object().and_then(|o| o.get(key))
}

fn array<'v>(root: &'v Map<String, Value>, key: &str) -> &'v [Value] {
    root.get(key)
        .and_then(Value::as_array)
        .map_or(&[], Vec::as_slice)
}

fn index(v: Option<&Value>) -> Option<usize> {
    v.and_then(Value::as_u64).map(|i| i as usize)
}

/// `Err((item, rule))` unless `ok`.
fn require(
    ok: bool,
    item: impl FnOnce() -> String,
    rule: impl FnOnce() -> String,
) -> Result<(), Violation> {
    if ok { Ok(()) } else { Err((item(), rule())) }
}

/// A number in `[lo, hi]` (f32 range: a JSON number that overflows f32 is out of range too).
fn in_range(item: &str, v: Option<&Value>, lo: f64, hi: f64) -> Result<(), Violation> {
    let Some(x) = v.and_then(num) else {
        return Ok(());
    };
    let f = x as f32;
    let range = match (lo == f64::MIN, hi == f64::MAX) {
        (true, true) => "a finite f32".to_string(),
        (false, true) => format!("a finite f32 ≥ {lo}"),
        _ => format!("in [{lo}, {hi}]"),
    };
    require(
        f.is_finite() && f64::from(f) >= lo && f64::from(f) <= hi,
        || item.to_string(),
        || format!("value {x} is not {range} (VALUE_NOT_IN_RANGE)"),
    )
}

/// Each element of an array value in `[lo, hi]`, with the expected length.
fn array_in_range(
    item: &str,
    v: Option<&Value>,
    len: usize,
    lo: f64,
    hi: f64,
) -> Result<(), Violation> {
    let Some(v) = v else {
        return Ok(());
    };
    let Some(a) = v.as_array() else {
        return Ok(());
    };
    require(
        a.len() == len,
        || item.to_string(),
        || {
            format!(
                "has {} elements, expected {len} (ARRAY_LENGTH_NOT_IN_LIST)",
                a.len()
            )
        },
    )?;
    for (i, x) in a.iter().enumerate() {
        in_range(&format!("{item}[{i}]"), Some(x), lo, hi)?;
    }
    Ok(())
}

fn in_list(item: &str, v: Option<&Value>, allowed: &[u64]) -> Result<(), Violation> {
    let Some(x) = v else {
        return Ok(());
    };
    require(
        x.as_u64().is_some_and(|x| allowed.contains(&x)),
        || item.to_string(),
        || format!("value {x} is not one of {allowed:?} (VALUE_NOT_IN_LIST)"),
    )
}

/// Checks every rule in the module docs on the parsed JSON of `path`.
pub(crate) fn check(path: &Path, json: &Value) -> Result<(), SceneError> {
    let Some(root) = json.as_object() else {
        return Ok(());
    };
    let quantization = array(root, "extensionsUsed")
        .iter()
        .any(|e| e.as_str() == Some(MESH_QUANTIZATION));
    let c = Checker { root, quantization };
    c.all().map_err(|(item, rule)| SceneError::Rule {
        path: path.to_path_buf(),
        item,
        rule,
    })
}

impl Checker<'_> {
    fn all(&self) -> Result<(), Violation> {
        self.buffer_views()?;
        self.accessors()?;
        self.samplers()?;
        self.materials()?;
        self.meshes()?;
        self.nodes()?;
        self.cameras()?;
        self.lights()
    }

    fn buffer_views(&self) -> Result<(), Violation> {
        for (i, v) in array(self.root, "bufferViews").iter().enumerate() {
            let item = format!("bufferViews[{i}]");
            if let Some(l) = get(v, "byteLength").and_then(Value::as_u64) {
                require(
                    l >= 1,
                    || format!("{item}.byteLength"),
                    || "must be ≥ 1 (VALUE_NOT_IN_RANGE)".into(),
                )?;
            }
            if let Some(s) = get(v, "byteStride").and_then(Value::as_u64) {
                require(
                    (4..=252).contains(&s) && s % 4 == 0,
                    || format!("{item}.byteStride"),
                    || {
                        format!(
                            "{s} must be a multiple of 4 in [4, 252] (BUFFER_VIEW_INVALID_BYTE_STRIDE)"
                        )
                    },
                )?;
            }
        }
        Ok(())
    }

    fn accessors(&self) -> Result<(), Violation> {
        let views = array(self.root, "bufferViews");
        for (i, a) in array(self.root, "accessors").iter().enumerate() {
            let item = format!("accessors[{i}]");
            let ct_item = format!("{item}.componentType");
            in_list(
                &ct_item,
                get(a, "componentType"),
                &[
                    BYTE,
                    UNSIGNED_BYTE,
                    SHORT,
                    UNSIGNED_SHORT,
                    UNSIGNED_INT,
                    FLOAT,
                ],
            )?;
            let ct = get(a, "componentType")
                .and_then(Value::as_u64)
                .unwrap_or(FLOAT);
            let ty = get(a, "type").and_then(Value::as_str).unwrap_or("SCALAR");
            let Some(n) = type_components(ty) else {
                return Err((
                    format!("{item}.type"),
                    format!(
                        "\"{ty}\" is not one of SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3, MAT4 (VALUE_NOT_IN_LIST)"
                    ),
                ));
            };
            if let Some(count) = get(a, "count").and_then(Value::as_u64) {
                require(
                    count >= 1,
                    || format!("{item}.count"),
                    || "must be ≥ 1 (VALUE_NOT_IN_RANGE)".into(),
                )?;
            }
            let normalized = get(a, "normalized")
                .and_then(Value::as_bool)
                .unwrap_or(false);
            require(
                !normalized || matches!(ct, BYTE | UNSIGNED_BYTE | SHORT | UNSIGNED_SHORT),
                || format!("{item}.normalized"),
                || {
                    format!(
                        "only 8- and 16-bit integer accessors can be normalized, not {} (ACCESSOR_NORMALIZED_INVALID)",
                        component_type_name(ct)
                    )
                },
            )?;
            let size = component_size(ct);
            let offset = get(a, "byteOffset").and_then(Value::as_u64).unwrap_or(0);
            require(
                offset % size == 0,
                || format!("{item}.byteOffset"),
                || {
                    format!(
                        "{offset} is not a multiple of the component size {size} (ACCESSOR_OFFSET_ALIGNMENT)"
                    )
                },
            )?;
            if let Some(view) = index(get(a, "bufferView")).and_then(|v| views.get(v)) {
                let view_offset = get(view, "byteOffset").and_then(Value::as_u64).unwrap_or(0);
                require(
                    (view_offset + offset) % size == 0,
                    || item.clone(),
                    || {
                        format!(
                            "bufferView byteOffset {view_offset} + byteOffset {offset} is not a multiple of the component size {size} (ACCESSOR_TOTAL_OFFSET_ALIGNMENT)"
                        )
                    },
                )?;
            }
            for key in ["min", "max"] {
                if let Some(m) = get(a, key).and_then(Value::as_array) {
                    require(
                        m.len() == n,
                        || format!("{item}.{key}"),
                        || {
                            format!(
                                "has {} values, but a {ty} has {n} components (ARRAY_LENGTH_NOT_IN_LIST)",
                                m.len()
                            )
                        },
                    )?;
                }
            }
        }
        Ok(())
    }

    fn samplers(&self) -> Result<(), Violation> {
        for (i, s) in array(self.root, "samplers").iter().enumerate() {
            let item = |k: &str| format!("samplers[{i}].{k}");
            in_list(&item("magFilter"), get(s, "magFilter"), &[9728, 9729])?;
            in_list(
                &item("minFilter"),
                get(s, "minFilter"),
                &[9728, 9729, 9984, 9985, 9986, 9987],
            )?;
            for k in ["wrapS", "wrapT"] {
                in_list(&item(k), get(s, k), &[33071, 33648, 10497])?;
            }
        }
        Ok(())
    }

    /// Every textureInfo of material `m` as (item path, effective texCoord).
    fn texture_infos<'v>(m: &'v Value, item: &str) -> Vec<(String, &'v Value)> {
        let mut out = Vec::new();
        let pbr = get(m, "pbrMetallicRoughness");
        for (parent, pitem, keys) in [
            (
                pbr,
                format!("{item}.pbrMetallicRoughness"),
                &["baseColorTexture", "metallicRoughnessTexture"][..],
            ),
            (
                Some(m),
                item.to_string(),
                &["normalTexture", "occlusionTexture", "emissiveTexture"][..],
            ),
        ] {
            for k in keys {
                if let Some(t) = parent.and_then(|p| get(p, k)) {
                    out.push((format!("{pitem}.{k}"), t));
                }
            }
        }
        if let Some(ext) = get(m, "extensions") {
            for (e, k) in [
                ("KHR_materials_transmission", "transmissionTexture"),
                ("KHR_materials_specular", "specularTexture"),
                ("KHR_materials_specular", "specularColorTexture"),
            ] {
                if let Some(t) = get(ext, e).and_then(|x| get(x, k)) {
                    out.push((format!("{item}.extensions.{e}.{k}"), t));
                }
            }
        }
        out
    }

    /// The texCoord a textureInfo samples (KHR_texture_transform may override it).
    fn tex_coord(info: &Value) -> u64 {
        get(info, "extensions")
            .and_then(|e| get(e, "KHR_texture_transform"))
            .and_then(|t| get(t, "texCoord"))
            .or_else(|| get(info, "texCoord"))
            .and_then(Value::as_u64)
            .unwrap_or(0)
    }

    fn materials(&self) -> Result<(), Violation> {
        for (i, m) in array(self.root, "materials").iter().enumerate() {
            let item = format!("materials[{i}]");
            if let Some(pbr) = get(m, "pbrMetallicRoughness") {
                let p = format!("{item}.pbrMetallicRoughness");
                array_in_range(
                    &format!("{p}.baseColorFactor"),
                    get(pbr, "baseColorFactor"),
                    4,
                    0.0,
                    1.0,
                )?;
                in_range(
                    &format!("{p}.metallicFactor"),
                    get(pbr, "metallicFactor"),
                    0.0,
                    1.0,
                )?;
                in_range(
                    &format!("{p}.roughnessFactor"),
                    get(pbr, "roughnessFactor"),
                    0.0,
                    1.0,
                )?;
            }
            array_in_range(
                &format!("{item}.emissiveFactor"),
                get(m, "emissiveFactor"),
                3,
                0.0,
                1.0,
            )?;
            in_range(
                &format!("{item}.alphaCutoff"),
                get(m, "alphaCutoff"),
                0.0,
                f64::MAX,
            )?;
            in_range(
                &format!("{item}.occlusionTexture.strength"),
                get(m, "occlusionTexture").and_then(|t| get(t, "strength")),
                0.0,
                1.0,
            )?;
            in_range(
                &format!("{item}.normalTexture.scale"),
                get(m, "normalTexture").and_then(|t| get(t, "scale")),
                f64::MIN,
                f64::MAX,
            )?;
            for (t_item, info) in Self::texture_infos(m, &item) {
                if let Some(tc) = get(info, "texCoord") {
                    require(
                        tc.as_u64().is_some(),
                        || format!("{t_item}.texCoord"),
                        || format!("{tc} is not an integer ≥ 0 (VALUE_NOT_IN_RANGE)"),
                    )?;
                }
                if let Some(tt) =
                    get(info, "extensions").and_then(|e| get(e, "KHR_texture_transform"))
                {
                    let tt_item = format!("{t_item}.extensions.KHR_texture_transform");
                    array_in_range(
                        &format!("{tt_item}.offset"),
                        get(tt, "offset"),
                        2,
                        f64::MIN,
                        f64::MAX,
                    )?;
                    array_in_range(
                        &format!("{tt_item}.scale"),
                        get(tt, "scale"),
                        2,
                        f64::MIN,
                        f64::MAX,
                    )?;
                    in_range(
                        &format!("{tt_item}.rotation"),
                        get(tt, "rotation"),
                        f64::MIN,
                        f64::MAX,
                    )?;
                }
            }
            let Some(ext) = get(m, "extensions") else {
                continue;
            };
            let e = |name: &str, key: &str| {
                (
                    format!("{item}.extensions.{name}.{key}"),
                    get(ext, name).and_then(|x| get(x, key)),
                )
            };
            let (it, v) = e("KHR_materials_ior", "ior");
            if let Some(x) = v.and_then(num) {
                require(
                    x == 0.0 || ((x as f32).is_finite() && x >= 1.0),
                    || it,
                    || format!("value {x} must be 0 or ≥ 1 (VALUE_NOT_IN_RANGE)"),
                )?;
            }
            let (it, v) = e("KHR_materials_transmission", "transmissionFactor");
            in_range(&it, v, 0.0, 1.0)?;
            let (it, v) = e("KHR_materials_specular", "specularFactor");
            in_range(&it, v, 0.0, 1.0)?;
            let (it, v) = e("KHR_materials_specular", "specularColorFactor");
            array_in_range(&it, v, 3, 0.0, f64::MAX)?;
            let (it, v) = e("KHR_materials_emissive_strength", "emissiveStrength");
            in_range(&it, v, 0.0, f64::MAX)?;
        }
        Ok(())
    }

    fn accessor(&self, i: usize) -> Option<&Value> {
        array(self.root, "accessors").get(i)
    }

    fn format_of(a: &Value) -> (String, u64, bool) {
        (
            get(a, "type")
                .and_then(Value::as_str)
                .unwrap_or("SCALAR")
                .to_string(),
            get(a, "componentType")
                .and_then(Value::as_u64)
                .unwrap_or(FLOAT),
            get(a, "normalized")
                .and_then(Value::as_bool)
                .unwrap_or(false),
        )
    }

    /// Format, alignment and count of one vertex attribute (or morph-target attribute).
    fn attribute(
        &self,
        item: &str,
        semantic: &str,
        acc: usize,
        target: bool,
    ) -> Result<Option<u64>, Violation> {
        let Some(a) = self.accessor(acc) else {
            return Ok(None);
        };
        let (ty, ct, norm) = Self::format_of(a);
        if let Some((base, quant)) = allowed_formats(semantic, target) {
            let is = |f: &Format| f.0 == ty && f.1 == ct && f.2 == norm;
            if !base.iter().any(is) {
                let by_quant = quant.iter().any(is);
                let got = format!(
                    "{ty} {}{}",
                    component_type_name(ct),
                    if norm { " normalized" } else { "" }
                );
                let allowed: Vec<String> = base.iter().copied().map(format_name).collect();
                if !(by_quant && self.quantization) {
                    let hint = if by_quant {
                        format!(
                            " ({got} is allowed only with {MESH_QUANTIZATION} in extensionsUsed)"
                        )
                    } else {
                        String::new()
                    };
                    return Err((
                        item.to_string(),
                        format!(
                            "accessor {acc} is {got}; {semantic} must be {}{hint} (MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT)",
                            allowed.join(" or ")
                        ),
                    ));
                }
            }
        }
        let offset = get(a, "byteOffset").and_then(Value::as_u64).unwrap_or(0);
        let views = array(self.root, "bufferViews");
        let view = index(get(a, "bufferView")).and_then(|v| views.get(v));
        let stride = view
            .and_then(|v| get(v, "byteStride"))
            .and_then(Value::as_u64)
            .unwrap_or(0);
        let view_offset = view
            .and_then(|v| get(v, "byteOffset"))
            .and_then(Value::as_u64)
            .unwrap_or(0);
        require(
            offset % 4 == 0 && view_offset % 4 == 0 && stride % 4 == 0,
            || item.to_string(),
            || {
                format!(
                    "accessor {acc} (byteOffset {offset}, bufferView byteOffset {view_offset}, byteStride {stride}): vertex attribute data must be aligned to 4 bytes (MESH_PRIMITIVE_ACCESSOR_UNALIGNED)"
                )
            },
        )?;
        Ok(get(a, "count").and_then(Value::as_u64))
    }

    fn meshes(&self) -> Result<(), Violation> {
        let materials = array(self.root, "materials");
        for (m, mesh) in array(self.root, "meshes").iter().enumerate() {
            let prims = get(mesh, "primitives")
                .and_then(Value::as_array)
                .map_or(&[][..], Vec::as_slice);
            let mut targets_per_prim = None;
            for (p, prim) in prims.iter().enumerate() {
                let item = format!("meshes[{m}].primitives[{p}]");
                in_list(
                    &format!("{item}.mode"),
                    get(prim, "mode"),
                    &[0, 1, 2, 3, 4, 5, 6],
                )?;
                let mut count = None;
                let attrs = get(prim, "attributes").and_then(Value::as_object);
                for (semantic, acc) in attrs.into_iter().flatten() {
                    let Some(acc) = acc.as_u64() else { continue };
                    let a_item = format!("{item}.attributes.{semantic}");
                    let n = self.attribute(&a_item, semantic, acc as usize, false)?;
                    if let (Some(n), Some((first, c))) = (n, count.as_ref()) {
                        require(
                            n == *c,
                            || a_item.clone(),
                            || {
                                format!(
                                    "count {n} differs from {first}'s count {c} (MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT)"
                                )
                            },
                        )?;
                    }
                    if count.is_none() {
                        count = n.map(|n| (semantic.clone(), n));
                    }
                    if semantic == "POSITION" {
                        let a = self.accessor(acc as usize);
                        require(
                            a.is_none_or(|a| get(a, "min").is_some() && get(a, "max").is_some()),
                            || a_item.clone(),
                            || {
                                format!(
                                    "accessor {acc} must define min and max (MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS)"
                                )
                            },
                        )?;
                    }
                }
                if let Some(acc) = index(get(prim, "indices")) {
                    self.indices(&format!("{item}.indices"), acc)?;
                }
                let targets = get(prim, "targets")
                    .and_then(Value::as_array)
                    .map_or(&[][..], Vec::as_slice);
                for (t, target) in targets.iter().enumerate() {
                    for (semantic, acc) in target.as_object().into_iter().flatten() {
                        let t_item = format!("{item}.targets[{t}].{semantic}");
                        let family = semantic
                            .split_once('_')
                            .map_or(semantic.as_str(), |(f, _)| f);
                        require(
                            matches!(semantic.as_str(), "POSITION" | "NORMAL" | "TANGENT")
                                || matches!(family, "TEXCOORD" | "COLOR"),
                            || t_item.clone(),
                            || {
                                "morph targets may hold only POSITION, NORMAL, TANGENT, TEXCOORD_n and COLOR_n (MESH_PRIMITIVE_MORPH_TARGET_INVALID_ATTRIBUTE)".into()
                            },
                        )?;
                        let Some(acc) = acc.as_u64() else { continue };
                        let n = self.attribute(&t_item, semantic, acc as usize, true)?;
                        if let (Some(n), Some((first, c))) = (n, count.as_ref()) {
                            require(
                                n == *c,
                                || t_item.clone(),
                                || {
                                    format!(
                                        "count {n} differs from the base attribute {first}'s count {c} (MESH_PRIMITIVE_MORPH_TARGET_INVALID_ATTRIBUTE_COUNT)"
                                    )
                                },
                            )?;
                        }
                    }
                }
                match targets_per_prim {
                    None => targets_per_prim = Some(targets.len()),
                    Some(n) => require(
                        n == targets.len(),
                        || format!("{item}.targets"),
                        || {
                            format!(
                                "{} morph targets, but primitive 0 has {n} (MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT)",
                                targets.len()
                            )
                        },
                    )?,
                }
                if let Some(mat) =
                    index(get(prim, "material")).and_then(|i| materials.get(i).map(|v| (i, v)))
                {
                    for (t_item, info) in
                        Self::texture_infos(mat.1, &format!("materials[{}]", mat.0))
                    {
                        let tc = Self::tex_coord(info);
                        let name = format!("TEXCOORD_{tc}");
                        require(
                            attrs.is_some_and(|a| a.contains_key(&name)),
                            || item.clone(),
                            || {
                                format!(
                                    "{t_item} samples {name}, which the primitive does not have (MESH_PRIMITIVE_TOO_FEW_TEXCOORDS)"
                                )
                            },
                        )?;
                    }
                }
            }
            let n_targets = targets_per_prim.unwrap_or(0);
            if let Some(w) = get(mesh, "weights").and_then(Value::as_array) {
                require(
                    w.len() == n_targets,
                    || format!("meshes[{m}].weights"),
                    || {
                        format!(
                            "{} weights for {n_targets} morph targets (MESH_INVALID_WEIGHTS_COUNT)",
                            w.len()
                        )
                    },
                )?;
                for (k, x) in w.iter().enumerate() {
                    in_range(
                        &format!("meshes[{m}].weights[{k}]"),
                        Some(x),
                        f64::MIN,
                        f64::MAX,
                    )?;
                }
            }
        }
        Ok(())
    }

    fn indices(&self, item: &str, acc: usize) -> Result<(), Violation> {
        let Some(a) = self.accessor(acc) else {
            return Ok(());
        };
        let (ty, ct, norm) = Self::format_of(a);
        require(
            ty == "SCALAR" && matches!(ct, UNSIGNED_BYTE | UNSIGNED_SHORT | UNSIGNED_INT) && !norm,
            || item.to_string(),
            || {
                format!(
                    "accessor {acc} is {ty} {}{}; indices must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not normalized (MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT)",
                    component_type_name(ct),
                    if norm { " normalized" } else { "" }
                )
            },
        )?;
        let views = array(self.root, "bufferViews");
        let stride = index(get(a, "bufferView"))
            .and_then(|v| views.get(v))
            .and_then(|v| get(v, "byteStride"));
        require(
            stride.is_none(),
            || item.to_string(),
            || {
                format!(
                    "the bufferView of indices accessor {acc} must not define byteStride (MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE)"
                )
            },
        )
    }

    fn nodes(&self) -> Result<(), Violation> {
        let meshes = array(self.root, "meshes");
        for (i, n) in array(self.root, "nodes").iter().enumerate() {
            let item = format!("nodes[{i}]");
            let trs = ["translation", "rotation", "scale"]
                .iter()
                .any(|k| get(n, k).is_some());
            require(
                !(trs && get(n, "matrix").is_some()),
                || item.clone(),
                || "defines both matrix and translation/rotation/scale (NODE_MATRIX_TRS)".into(),
            )?;
            if let Some(w) = get(n, "weights").and_then(Value::as_array) {
                let targets = index(get(n, "mesh"))
                    .and_then(|m| meshes.get(m))
                    .and_then(|m| get(m, "primitives"))
                    .and_then(Value::as_array)
                    .and_then(|p| p.first())
                    .and_then(|p| get(p, "targets"))
                    .and_then(Value::as_array)
                    .map_or(0, Vec::len);
                require(
                    w.len() == targets,
                    || format!("{item}.weights"),
                    || {
                        format!(
                            "{} weights for {targets} morph targets of its mesh (NODE_WEIGHTS_INVALID)",
                            w.len()
                        )
                    },
                )?;
            }
        }
        Ok(())
    }

    fn cameras(&self) -> Result<(), Violation> {
        for (i, cam) in array(self.root, "cameras").iter().enumerate() {
            for kind in ["perspective", "orthographic"] {
                let Some(p) = get(cam, kind) else { continue };
                let item = |k: &str| format!("cameras[{i}].{kind}.{k}");
                let positive = |k: &str| -> Result<(), Violation> {
                    if let Some(x) = get(p, k).and_then(num) {
                        require(
                            (x as f32).is_finite() && x > 0.0,
                            || item(k),
                            || format!("value {x} must be > 0 (VALUE_NOT_IN_RANGE)"),
                        )?;
                    }
                    Ok(())
                };
                if kind == "perspective" {
                    positive("yfov")?;
                    positive("aspectRatio")?;
                    positive("znear")?;
                } else {
                    in_range(&item("znear"), get(p, "znear"), 0.0, f64::MAX)?;
                }
                if let (Some(near), Some(far)) =
                    (get(p, "znear").and_then(num), get(p, "zfar").and_then(num))
                {
                    require(
                        far > near,
                        || item("zfar"),
                        || {
                            format!(
                                "{far} must be greater than znear {near} (CAMERA_ZFAR_LEQUAL_ZNEAR)"
                            )
                        },
                    )?;
                }
            }
        }
        Ok(())
    }

    fn lights(&self) -> Result<(), Violation> {
        let lights = self
            .root
            .get("extensions")
            .and_then(|e| get(e, "KHR_lights_punctual"))
            .and_then(|l| get(l, "lights"))
            .and_then(Value::as_array)
            .map_or(&[][..], Vec::as_slice);
        for (i, l) in lights.iter().enumerate() {
            let item = |k: &str| format!("extensions.KHR_lights_punctual.lights[{i}].{k}");
            in_range(&item("intensity"), get(l, "intensity"), 0.0, f64::MAX)?;
            array_in_range(&item("color"), get(l, "color"), 3, 0.0, 1.0)?;
            if let Some(r) = get(l, "range").and_then(num) {
                require(
                    (r as f32).is_finite() && r > 0.0,
                    || item("range"),
                    || format!("value {r} must be > 0 (VALUE_NOT_IN_RANGE)"),
                )?;
            }
            if let Some(s) = get(l, "spot") {
                let inner = get(s, "innerConeAngle").and_then(num).unwrap_or(0.0);
                let outer = get(s, "outerConeAngle")
                    .and_then(num)
                    .unwrap_or(std::f64::consts::FRAC_PI_4);
                in_range(
                    &item("spot.innerConeAngle"),
                    get(s, "innerConeAngle"),
                    0.0,
                    std::f64::consts::FRAC_PI_2,
                )?;
                in_range(
                    &item("spot.outerConeAngle"),
                    get(s, "outerConeAngle"),
                    0.0,
                    std::f64::consts::FRAC_PI_2,
                )?;
                require(
                    inner < outer,
                    || item("spot"),
                    || {
                        format!(
                            "innerConeAngle {inner} must be less than outerConeAngle {outer} (VALUE_NOT_IN_RANGE)"
                        )
                    },
                )?;
            }
        }
        Ok(())
    }
}
