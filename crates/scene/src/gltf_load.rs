//! glTF 2.0 loading (`.gltf` with `.bin` files or `data:` URIs, and `.glb`).
//!
//! The `gltf` crate parses and validates the JSON (object references, enum values); everything
//! that touches bytes is done here with bounds checks, so a malformed file yields a
//! [`SceneError`] naming the file and the object, never a panic: the GLB container, buffers
//! (missing, short), buffer views and accessors (out of bounds, wrong type), indices (out of
//! range), positions (NaN/Inf), node transforms and hierarchy (non-finite, cycles).
//!
//! Policy for input the renderers cannot use:
//! - point and line primitives are skipped with a warning (`LoadReport::skipped_primitives`);
//!   triangle strips and fans are converted to triangle lists;
//! - zero-area triangles (repeated index or collinear vertices, tested in f64) are dropped and
//!   counted (`LoadReport::degenerate_triangles`);
//! - the specification's rules that matter for rendering are checked first by
//!   [`crate::gltf_rules`] (ranges, accessor formats per attribute, alignment, counts), as the
//!   Khronos glTF-Validator does; integer vertex attributes are read only under
//!   KHR_mesh_quantization (normalized per §3.11, unnormalized as their integer values);
//! - sparse accessors (with or without a bufferView) are applied; index values, sparse indices
//!   and POSITION against its `min`/`max` are checked as they are read;
//! - the default morph `weights` (node, else mesh) are applied to positions, normals and
//!   tangents; skins and animations are ignored with a warning (rest pose); extensions listed
//!   in `extensionsRequired` that are not supported are an error;
//! - `COLOR_0` goes to `Scene::colors`, `TEXCOORD_1` to `Scene::uvs1`, each texture slot's UV set
//!   and KHR_texture_transform to `SceneMaterial::*_uv`; both renderers apply them (COLOR_0
//!   multiplies the base colour of glTF metallic-roughness materials and of the default one). The load report warns
//!   where they cannot be used: a slot reading TEXCOORD_2 or above (sampled with TEXCOORD_0),
//!   COLOR_0 on a primitive whose material is an explicit `extras.brdf` BSDF (whose reflectance
//!   is not a glTF base colour; the loader's default material, glTF's default, takes COLOR_0).
//!
//! Root `extras.environment` may name an `.exr`/`.hdr` file (relative to the glTF file) or give a
//! constant `[r, g, b]`: the scene's default environment, which a renderer may override.

use crate::camera::Camera;
use crate::environment::Environment;
use crate::error::SceneError;
use crate::light::{LightKind, PunctualLight};
use crate::material::{MaterialSource, PbrParams, SceneMaterial, UvTransform, desc_from_pbr};
use crate::scene::{MeshInput, Scene, SceneBuilder};
use crate::texture::{Texture, Wrap};
use crate::uri::{UriData, resolve};
use glam::{Mat3, Mat4, Quat, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use specula_brdf::MaterialDesc;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Extensions the loader understands (others in `extensionsRequired` are refused).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

struct Loader<'a> {
    path: &'a Path,
    base: PathBuf,
    doc: &'a gltf::Document,
    buffers: Vec<Vec<u8>>,
    /// (image index, sRGB) → texture id.
    texture_ids: HashMap<(usize, bool), u32>,
    decoded: HashMap<usize, Texture>,
    builder: SceneBuilder,
    default_material: Option<u32>,
    /// The document as JSON, for what `gltf` does not expose (KHR_texture_transform on every
    /// textureInfo, sparse index component types).
    json: serde_json::Value,
    warned_colors: bool,
}

impl Scene {
    /// Loads a `.gltf` or `.glb` file and builds the BVH and emitter table.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        load(path.as_ref())
    }
}

fn load(path: &Path) -> Result<Scene, SceneError> {
    let start = Instant::now();
    let bytes = std::fs::read(path).map_err(|e| SceneError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    if bytes.is_empty() {
        return Err(SceneError::gltf(path, "the file is empty (0 bytes)"));
    }
    let (json, blob) = if bytes.starts_with(b"glTF") {
        split_glb(path, &bytes)?
    } else {
        (&bytes[..], None)
    };
    let mut root: gltf::json::Root = gltf::json::deserialize::from_slice(json)
        .map_err(|e| SceneError::gltf(path, format!("JSON: {e}")))?;
    for ext in &root.extensions_required {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(SceneError::unsupported(
                path,
                format!(
                    "required extension {ext} (supported: {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    let value: serde_json::Value =
        serde_json::from_slice(json).map_err(|e| SceneError::gltf(path, format!("JSON: {e}")))?;
    crate::gltf_rules::check(path, &value)?;
    precheck(path, &root)?;
    // Supported here but unknown to `gltf`'s validation, which refuses them when required.
    root.extensions_required.retain(|e| {
        !matches!(
            e.as_str(),
            "KHR_mesh_quantization" | "KHR_texture_transform"
        )
    });
    let doc = gltf::Document::from_json(root)
        .map_err(|e| SceneError::gltf(path, format!("validation: {e}")))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut loader = Loader {
        path,
        base,
        doc: &doc,
        buffers: Vec::new(),
        texture_ids: HashMap::new(),
        decoded: HashMap::new(),
        builder: SceneBuilder::new(name),
        default_material: None,
        json: value,
        warned_colors: false,
    };
    loader.load_buffers(blob)?;
    loader.load_materials()?;
    loader.load_nodes()?;
    loader.load_environment()?;
    loader.builder.report.load_time = start.elapsed();
    Ok(loader.builder.build())
}

/// Checks what `gltf` and `gltf-json` dereference or unwrap without checking first: the
/// POSITION accessor of each primitive (validation's `min`/`max` hook), attribute names, camera
/// projections matching their `type`, image sources (`bufferView` needs `mimeType`, otherwise a
/// `uri`), and node light indices.
fn precheck(path: &Path, root: &gltf::json::Root) -> Result<(), SceneError> {
    use gltf::json::validation::Checked;
    let fail = |m: String| Err(SceneError::gltf(path, format!("validation: {m}")));
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                let Checked::Valid(semantic) = semantic else {
                    return fail(format!(
                        "meshes[{m}].primitives[{p}].attributes: invalid attribute name"
                    ));
                };
                if index.value() >= root.accessors.len() {
                    return fail(format!(
                        "meshes[{m}].primitives[{p}].attributes.{semantic:?}: accessor {} does not exist ({} accessors)",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    for (i, cam) in root.cameras.iter().enumerate() {
        let ok = match cam.type_ {
            Checked::Valid(gltf::json::camera::Type::Perspective) => cam.perspective.is_some(),
            Checked::Valid(gltf::json::camera::Type::Orthographic) => cam.orthographic.is_some(),
            Checked::Invalid => true,
        };
        if !ok {
            return fail(format!(
                "cameras[{i}]: the object for its `type` is missing"
            ));
        }
    }
    for (i, img) in root.images.iter().enumerate() {
        if img.buffer_view.is_some() && img.mime_type.is_none() {
            return fail(format!("images[{i}]: a bufferView image needs a mimeType"));
        }
        if img.buffer_view.is_none() && img.uri.is_none() {
            return fail(format!("images[{i}]: neither uri nor bufferView"));
        }
    }
    let lights = root
        .extensions
        .as_ref()
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .map_or(0, |l| l.lights.len());
    for (i, node) in root.nodes.iter().enumerate() {
        let light = node
            .extensions
            .as_ref()
            .and_then(|e| e.khr_lights_punctual.as_ref());
        if let Some(l) = light.filter(|l| l.light.value() >= lights) {
            return fail(format!(
                "nodes[{i}]: light {} does not exist ({lights} lights)",
                l.light.value()
            ));
        }
    }
    Ok(())
}

fn read_u32(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// Splits a GLB container (glTF 2.0 §4.4) into its JSON chunk and optional BIN chunk.
fn split_glb<'b>(path: &Path, b: &'b [u8]) -> Result<(&'b [u8], Option<&'b [u8]>), SceneError> {
    let bad = |m: String| SceneError::gltf(path, format!("GLB: {m}"));
    let version = read_u32(b, 4).ok_or_else(|| bad("truncated 12-byte header".into()))?;
    let length = read_u32(b, 8).ok_or_else(|| bad("truncated 12-byte header".into()))? as usize;
    if version != 2 {
        return Err(bad(format!("version {version} (only 2 is supported)")));
    }
    if length > b.len() || length < 20 {
        return Err(bad(format!(
            "header length {length} but the file has {} bytes",
            b.len()
        )));
    }
    let b = &b[..length];
    let mut chunks = Vec::new();
    let mut at = 12;
    while at < b.len() {
        let len = read_u32(b, at)
            .ok_or_else(|| bad(format!("truncated chunk header at byte {at}")))?
            as usize;
        let kind = b
            .get(at + 4..at + 8)
            .ok_or_else(|| bad(format!("truncated chunk header at byte {at}")))?;
        let data = b.get(at + 8..(at + 8).saturating_add(len)).ok_or_else(|| {
            bad(format!(
                "chunk at byte {at} declares {len} bytes, past the end of the file"
            ))
        })?;
        chunks.push((kind, data));
        at = (at + 8 + len + 3) & !3;
    }
    match chunks.as_slice() {
        [(k, json), rest @ ..] if *k == b"JSON" => {
            let bin = rest.iter().find(|(k, _)| *k == b"BIN\0").map(|(_, d)| *d);
            Ok((json, bin))
        }
        _ => Err(bad("the first chunk is not JSON".into())),
    }
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn dims_count(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// Reads one component as f32 (glTF 2.0 §3.11 normalized integers; unnormalized integers as
/// KHR_mesh_quantization).
fn component(b: &[u8], t: DataType, normalized: bool) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        DataType::U8 => {
            let v = f32::from(b[0]);
            if normalized { v / 255.0 } else { v }
        }
        DataType::I8 => {
            let v = f32::from(b[0] as i8);
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U16 => {
            let v = f32::from(u16::from_le_bytes([b[0], b[1]]));
            if normalized { v / 65535.0 } else { v }
        }
        DataType::I16 => {
            let v = f32::from(i16::from_le_bytes([b[0], b[1]]));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
    }
}

/// An accessor's elements: borrowed with a stride, or owned and packed (sparse, no bufferView).
enum Elements<'b> {
    Strided { bytes: &'b [u8], stride: usize },
    Owned { bytes: Vec<u8>, elem: usize },
}

/// `count` zero elements of `elem` bytes (an accessor without bufferView), refusing absurd
/// counts before allocating.
fn zeros(count: usize, elem: usize) -> Result<Vec<u8>, String> {
    let limit = crate::scene::MAX_VERTICES as usize;
    if count > limit {
        return Err(format!(
            "count {count} without a bufferView exceeds the limit of {limit} elements"
        ));
    }
    Ok(vec![0; count * elem])
}

impl Elements<'_> {
    /// Bytes of element `i` (at least one element long).
    fn get(&self, i: usize) -> &[u8] {
        match self {
            Elements::Strided { bytes, stride } => &bytes[i * stride..],
            Elements::Owned { bytes, elem } => &bytes[i * elem..(i + 1) * elem],
        }
    }
}

fn uri_name(uri: &str) -> String {
    if uri.starts_with("data:") {
        "data URI".into()
    } else {
        format!("\"{uri}\"")
    }
}

impl Loader<'_> {
    fn load_buffers(&mut self, blob: Option<&[u8]>) -> Result<(), SceneError> {
        let path = self.path;
        for buffer in self.doc.buffers() {
            let index = buffer.index();
            let err = |message: String| SceneError::Buffer {
                path: path.to_path_buf(),
                index,
                message,
            };
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => blob
                    .ok_or_else(
                        || err("refers to the GLB BIN chunk, but the file has none".into()),
                    )?
                    .to_vec(),
                gltf::buffer::Source::Uri(uri) => match resolve(uri, &self.base).map_err(err)? {
                    UriData::Bytes(b) => b,
                    UriData::File(f) => std::fs::read(&f)
                        .map_err(|e| err(format!("cannot read {}: {e}", f.display())))?,
                },
            };
            if data.len() < buffer.length() {
                let src = match buffer.source() {
                    gltf::buffer::Source::Bin => "the GLB BIN chunk".to_string(),
                    gltf::buffer::Source::Uri(u) => uri_name(u),
                };
                return Err(err(format!(
                    "{src} has {} bytes but byteLength is {} (short or truncated buffer)",
                    data.len(),
                    buffer.length()
                )));
            }
            self.buffers.push(data);
        }
        Ok(())
    }

    /// Bytes of buffer view `view`, bounds-checked.
    fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8], String> {
        let buf = &self.buffers[view.buffer().index()];
        let (off, len) = (view.offset(), view.length());
        off.checked_add(len).and_then(|end| buf.get(off..end)).ok_or_else(|| {
            format!(
                "bufferView {} (byteOffset {off}, byteLength {len}) exceeds buffer {} of {} bytes",
                view.index(),
                view.buffer().index(),
                buf.len()
            )
        })
    }

    /// Reads a float (or, under KHR_mesh_quantization, integer) vertex accessor with `N`
    /// components per element, sparse substitution applied; the format was checked against the
    /// attribute's semantic by [`crate::gltf_rules`]. Non-finite values are an error
    /// (glTF-Validator ACCESSOR_INVALID_FLOAT).
    fn read_floats<const N: usize>(
        &self,
        acc: &gltf::Accessor,
        semantic: &str,
        dims: Dimensions,
    ) -> Result<Vec<[f32; N]>, SceneError> {
        let err = |message: String| SceneError::Accessor {
            path: self.path.to_path_buf(),
            index: acc.index(),
            semantic: semantic.to_string(),
            message,
        };
        if acc.dimensions() != dims {
            return Err(err(format!(
                "expected type {dims:?}, got {:?}",
                acc.dimensions()
            )));
        }
        let t = acc.data_type();
        if t == DataType::U32 {
            return Err(err(
                "component type UNSIGNED_INT is not allowed for a vertex attribute".into(),
            ));
        }
        let data = self.elements(acc).map_err(err)?;
        let cs = component_size(t);
        let normalized = acc.normalized();
        let mut out = Vec::with_capacity(acc.count());
        for i in 0..acc.count() {
            let e = data.get(i);
            let mut v = [0.0f32; N];
            for (k, x) in v.iter_mut().enumerate() {
                *x = component(&e[k * cs..], t, normalized);
            }
            if v.iter().any(|x| !x.is_finite()) && semantic != "POSITION" {
                return Err(err(format!(
                    "element {i} is {v:?}: not finite (ACCESSOR_INVALID_FLOAT)"
                )));
            }
            out.push(v);
        }
        Ok(out)
    }

    /// The elements of `acc`: its buffer view (or zeros when it has none) with the sparse
    /// substitution applied (glTF 2.0 §3.6.2.3), bounds-checked before anything is allocated.
    fn elements(&self, acc: &gltf::Accessor) -> Result<Elements<'_>, String> {
        let elem = component_size(acc.data_type()) * dims_count(acc.dimensions());
        let count = acc.count();
        let base = match acc.view() {
            Some(view) => Some(self.accessor_layout(acc, &view, elem)?),
            None => None,
        };
        let Some(sparse) = acc.sparse() else {
            return match base {
                Some((bytes, stride)) => Ok(Elements::Strided { bytes, stride }),
                None => Ok(Elements::Owned {
                    bytes: zeros(count, elem)?,
                    elem,
                }),
            };
        };
        let n = sparse.count();
        if n == 0 || n > count {
            return Err(format!(
                "sparse.count {n} must be in [1, count {count}] (VALUE_NOT_IN_RANGE)"
            ));
        }
        let sparse_json = &self.json["accessors"][acc.index()]["sparse"];
        let index_size = match sparse_json["indices"]["componentType"].as_u64() {
            Some(5121) => 1,
            Some(5123) => 2,
            Some(5125) => 4,
            other => {
                return Err(format!(
                    "sparse.indices.componentType {other:?} must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT (VALUE_NOT_IN_LIST)"
                ));
            }
        };
        let slice = |view: gltf::buffer::View, offset: usize, len: usize, what: &str| {
            let bytes = self.view_bytes(&view)?;
            offset
                .checked_add(len)
                .and_then(|end| bytes.get(offset..end))
                .ok_or_else(|| {
                    format!(
                        "sparse.{what}: {len} bytes at byteOffset {offset} exceed bufferView {} of {} bytes (ACCESSOR_SPARSE_INDICES_OOB)",
                        view.index(),
                        bytes.len()
                    )
                })
        };
        let idx = sparse.indices();
        let idx_bytes = slice(idx.view(), idx.offset(), n * index_size, "indices")?;
        let vals = sparse.values();
        let val_bytes = slice(vals.view(), vals.offset(), n * elem, "values")?;
        let mut subs = Vec::with_capacity(n);
        let mut prev: Option<usize> = None;
        for k in 0..n {
            let b = &idx_bytes[k * index_size..];
            let i = match index_size {
                1 => usize::from(b[0]),
                2 => usize::from(u16::from_le_bytes([b[0], b[1]])),
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
            };
            if i >= count {
                return Err(format!(
                    "sparse index {k} is {i}, but count is {count} (ACCESSOR_SPARSE_INDEX_OOB)"
                ));
            }
            if prev.is_some_and(|p| i <= p) {
                return Err(format!(
                    "sparse index {k} is {i}, not greater than the previous one (ACCESSOR_SPARSE_INDICES_NON_INCREASING)"
                ));
            }
            prev = Some(i);
            subs.push((i, &val_bytes[k * elem..(k + 1) * elem]));
        }
        let mut out = match base {
            Some((bytes, stride)) => {
                let mut v = Vec::with_capacity(count * elem);
                for i in 0..count {
                    v.extend_from_slice(&bytes[i * stride..i * stride + elem]);
                }
                v
            }
            None => zeros(count, elem)?,
        };
        for (i, v) in subs {
            out[i * elem..(i + 1) * elem].copy_from_slice(v);
        }
        Ok(Elements::Owned { bytes: out, elem })
    }

    /// (bytes from the accessor's first element, stride), bounds-checked.
    fn accessor_layout(
        &self,
        acc: &gltf::Accessor,
        view: &gltf::buffer::View,
        elem: usize,
    ) -> Result<(&[u8], usize), String> {
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(format!(
                "byteStride {stride} is smaller than the element size {elem}"
            ));
        }
        let bytes = self.view_bytes(view)?;
        let count = acc.count();
        if count == 0 {
            return Ok((&[], stride));
        }
        let need = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(elem))
            .and_then(|x| x.checked_add(acc.offset()));
        match need {
            Some(n) if n <= bytes.len() => Ok((&bytes[acc.offset()..], stride)),
            _ => Err(format!(
                "count {count} × stride {stride} at byteOffset {} needs more than the {} bytes of bufferView {}",
                acc.offset(),
                bytes.len(),
                view.index()
            )),
        }
    }

    fn read_indices(&self, acc: &gltf::Accessor) -> Result<Vec<u32>, SceneError> {
        let err = |message: String| SceneError::Accessor {
            path: self.path.to_path_buf(),
            index: acc.index(),
            semantic: "indices".into(),
            message,
        };
        if acc.dimensions() != Dimensions::Scalar {
            return Err(err(format!(
                "expected type Scalar, got {:?}",
                acc.dimensions()
            )));
        }
        let t = acc.data_type();
        if !matches!(t, DataType::U8 | DataType::U16 | DataType::U32) {
            return Err(err(format!(
                "component type {t:?} is not an unsigned integer"
            )));
        }
        let data = self.elements(acc).map_err(err)?;
        let restart = match t {
            DataType::U8 => 0xff,
            DataType::U16 => 0xffff,
            _ => u32::MAX,
        };
        let mut out = Vec::with_capacity(acc.count());
        for i in 0..acc.count() {
            let e = data.get(i);
            let v = match t {
                DataType::U8 => u32::from(e[0]),
                DataType::U16 => u32::from(u16::from_le_bytes([e[0], e[1]])),
                _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
            };
            if v == restart {
                return Err(err(format!(
                    "index {i} is the primitive restart value {v}, which glTF forbids (ACCESSOR_INDEX_PRIMITIVE_RESTART)"
                )));
            }
            out.push(v);
        }
        Ok(out)
    }

    /// Scene texture id of glTF texture `tex` with the given colour encoding (decoded once).
    fn texture(&mut self, tex: gltf::Texture, srgb: bool) -> Result<u32, SceneError> {
        let image = tex.source();
        let index = image.index();
        if let Some(&id) = self.texture_ids.get(&(index, srgb)) {
            return Ok(id);
        }
        if !self.decoded.contains_key(&index) {
            let err = |message: String| SceneError::Image {
                path: self.path.to_path_buf(),
                index,
                message,
            };
            let bytes = match image.source() {
                gltf::image::Source::View { view, .. } => {
                    self.view_bytes(&view).map_err(err)?.to_vec()
                }
                gltf::image::Source::Uri { uri, .. } => {
                    match resolve(uri, &self.base).map_err(err)? {
                        UriData::Bytes(b) => b,
                        UriData::File(f) => std::fs::read(&f)
                            .map_err(|e| err(format!("cannot read {}: {e}", f.display())))?,
                    }
                }
            };
            let name = image
                .name()
                .map_or_else(|| format!("image {index}"), str::to_string);
            let t = Texture::decode(&bytes, name, self.path, index)?;
            self.decoded.insert(index, t);
        }
        let mut t = self.decoded[&index].clone();
        t.srgb = srgb;
        let sampler = tex.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        };
        t.wrap = [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())];
        self.builder.textures.push(t);
        let id = (self.builder.textures.len() - 1) as u32;
        self.texture_ids.insert((index, srgb), id);
        Ok(id)
    }

    fn load_materials(&mut self) -> Result<(), SceneError> {
        let doc = self.doc;
        let materials: Vec<gltf::Material> = doc.materials().collect();
        for (index, m) in materials.into_iter().enumerate() {
            let name = m
                .name()
                .map_or_else(|| format!("material {index}"), str::to_string);
            let pbr = m.pbr_metallic_roughness();
            let extras_brdf = match m.extras() {
                Some(raw) => {
                    let v: serde_json::Value =
                        serde_json::from_str(raw.get()).map_err(|e| SceneError::MaterialValue {
                            path: self.path.to_path_buf(),
                            index,
                            name: name.clone(),
                            message: format!("extras is not valid JSON: {e}"),
                        })?;
                    v.get("brdf").cloned()
                }
                None => None,
            };
            let (desc, source) = match extras_brdf {
                Some(b) => {
                    let d = MaterialDesc::from_json(&b).map_err(|e| SceneError::Material {
                        path: self.path.to_path_buf(),
                        index,
                        name: name.clone(),
                        source: Box::new(e),
                    })?;
                    (d, MaterialSource::Extras)
                }
                None => {
                    let params = PbrParams {
                        base_color: pbr.base_color_factor(),
                        metallic: pbr.metallic_factor(),
                        roughness: pbr.roughness_factor(),
                        ior: m.ior(),
                        transmission: m.transmission().map_or(0.0, |t| t.transmission_factor()),
                        specular: m
                            .specular()
                            .map(|s| (s.specular_factor(), s.specular_color_factor())),
                    };
                    let (d, warnings) = desc_from_pbr(&params);
                    let w = &mut self.builder.report.warnings;
                    w.extend(
                        warnings
                            .into_iter()
                            .map(|x| format!("material {index} \"{name}\": {x}")),
                    );
                    (d, MaterialSource::MetallicRoughness)
                }
            };
            let strength = m.emissive_strength().unwrap_or(1.0);
            let emission = m.emissive_factor().map(|e| e * strength);
            if emission.iter().any(|e| !e.is_finite() || *e < 0.0) {
                return Err(SceneError::MaterialValue {
                    path: self.path.to_path_buf(),
                    index,
                    name,
                    message: format!(
                        "emission {emission:?} (emissiveFactor × emissive_strength) must be finite and ≥ 0"
                    ),
                });
            }
            let mut sm = SceneMaterial::plain(&name, desc, source);
            sm.base_color_factor = pbr.base_color_factor();
            sm.metallic_factor = pbr.metallic_factor();
            sm.roughness_factor = pbr.roughness_factor();
            sm.emission = emission;
            sm.double_sided = m.double_sided();
            if let Some(t) = pbr.base_color_texture() {
                sm.base_color_texture = Some(self.texture(t.texture(), true)?);
                sm.base_color_uv =
                    self.uv_transform(index, &["pbrMetallicRoughness", "baseColorTexture"]);
            }
            if let Some(t) = pbr.metallic_roughness_texture() {
                sm.metallic_roughness_texture = Some(self.texture(t.texture(), false)?);
                sm.metallic_roughness_uv =
                    self.uv_transform(index, &["pbrMetallicRoughness", "metallicRoughnessTexture"]);
            }
            if let Some(t) = m.normal_texture() {
                sm.normal_scale = t.scale();
                sm.normal_texture = Some(self.texture(t.texture(), false)?);
                sm.normal_uv = self.uv_transform(index, &["normalTexture"]);
            }
            if let Some(t) = m.emissive_texture() {
                sm.emissive_texture = Some(self.texture(t.texture(), true)?);
                sm.emissive_uv = self.uv_transform(index, &["emissiveTexture"]);
            }
            let uvs = [
                ("baseColorTexture", sm.base_color_texture, sm.base_color_uv),
                (
                    "metallicRoughnessTexture",
                    sm.metallic_roughness_texture,
                    sm.metallic_roughness_uv,
                ),
                ("normalTexture", sm.normal_texture, sm.normal_uv),
                ("emissiveTexture", sm.emissive_texture, sm.emissive_uv),
            ];
            for (slot, _, uv) in uvs
                .iter()
                .filter(|(_, t, uv)| t.is_some() && uv.tex_coord > 1)
            {
                self.builder.report.warnings.push(format!(
                    "material {index} \"{name}\": {slot} uses TEXCOORD_{}; the renderers read TEXCOORD_0 and TEXCOORD_1 only and sample it with TEXCOORD_0",
                    uv.tex_coord
                ));
            }
            self.builder.add_material(sm);
        }
        Ok(())
    }

    /// UV set and KHR_texture_transform of the textureInfo at `materials[m].<slot path>`
    /// (values checked finite by [`crate::gltf_rules`]).
    fn uv_transform(&self, m: usize, slot: &[&str]) -> UvTransform {
        let mut info = &self.json["materials"][m];
        for k in slot {
            info = &info[*k];
        }
        let f = |v: &serde_json::Value, d: f32| v.as_f64().map_or(d, |x| x as f32);
        let pair = |v: &serde_json::Value, d: f32| [f(&v[0], d), f(&v[1], d)];
        let tt = &info["extensions"]["KHR_texture_transform"];
        let tex_coord = tt["texCoord"]
            .as_u64()
            .or_else(|| info["texCoord"].as_u64())
            .unwrap_or(0);
        UvTransform {
            tex_coord: u32::try_from(tex_coord).unwrap_or(u32::MAX),
            offset: pair(&tt["offset"], 0.0),
            rotation: f(&tt["rotation"], 0.0),
            scale: pair(&tt["scale"], 1.0),
        }
    }

    fn material_id(&mut self, m: Option<usize>) -> u32 {
        match m {
            Some(i) => i as u32,
            None => *self.default_material.get_or_insert_with(|| {
                self.builder.add_material(SceneMaterial::default_material())
            }),
        }
    }

    /// Local transform of a node, validated.
    fn local_matrix(&self, node: &gltf::Node) -> Result<Mat4, SceneError> {
        let err = |message: String| SceneError::Node {
            path: self.path.to_path_buf(),
            node: node.index(),
            message,
        };
        let m = match node.transform() {
            gltf::scene::Transform::Matrix { matrix } => Mat4::from_cols_array_2d(&matrix),
            gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                let q = Quat::from_array(rotation);
                if !(q.is_finite() && q.length_squared() > 0.0) {
                    return Err(err(format!(
                        "rotation {rotation:?} is not a valid quaternion"
                    )));
                }
                Mat4::from_scale_rotation_translation(
                    Vec3::from_array(scale),
                    q.normalize(),
                    Vec3::from_array(translation),
                )
            }
        };
        if !m.is_finite() {
            return Err(err("transform has non-finite entries".into()));
        }
        Ok(m)
    }

    fn load_nodes(&mut self) -> Result<(), SceneError> {
        let doc = self.doc;
        let nodes: Vec<gltf::Node> = doc.nodes().collect();
        let mut roots: Vec<usize> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().map(|n| n.index()).collect(),
            None => {
                let mut child = vec![false; nodes.len()];
                for n in &nodes {
                    for c in n.children() {
                        child[c.index()] = true;
                    }
                }
                (0..nodes.len()).filter(|&i| !child[i]).collect()
            }
        };
        roots.reverse();
        let mut visited = vec![false; nodes.len()];
        let mut stack: Vec<(usize, Mat4)> =
            roots.into_iter().map(|r| (r, Mat4::IDENTITY)).collect();
        let mut camera_found = false;
        let mut warned_skin = false;
        while let Some((i, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[i], true) {
                return Err(SceneError::Node {
                    path: self.path.to_path_buf(),
                    node: i,
                    message:
                        "reached twice: the node hierarchy has a cycle or a node with two parents"
                            .into(),
                });
            }
            let node = nodes[i].clone();
            let world = parent * self.local_matrix(&node)?;
            if !world.is_finite() {
                return Err(SceneError::Node {
                    path: self.path.to_path_buf(),
                    node: i,
                    message: "world transform overflows".into(),
                });
            }
            if node.skin().is_some() && !warned_skin {
                warned_skin = true;
                self.builder
                    .report
                    .warnings
                    .push("skins and animations are ignored (rest pose)".into());
            }
            if let Some(mesh) = node.mesh() {
                let weights = node.weights().or_else(|| mesh.weights()).unwrap_or(&[]);
                self.load_mesh(&mesh, world, weights)?;
            }
            let perspective =
                node.camera()
                    .filter(|_| !camera_found)
                    .and_then(|cam| match cam.projection() {
                        gltf::camera::Projection::Perspective(p) => {
                            Some((cam.index(), p.yfov(), p.aspect_ratio(), p.znear()))
                        }
                        gltf::camera::Projection::Orthographic(_) => None,
                    });
            if let Some((cam_index, yfov, aspect, znear)) = perspective {
                if yfov.is_finite() && yfov > 0.0 && yfov < std::f32::consts::PI {
                    self.builder.camera =
                        Some(Camera::from_world(world, yfov, aspect, znear, cam_index));
                    camera_found = true;
                } else {
                    self.builder.report.warnings.push(format!(
                        "camera {cam_index}: yfov {yfov} is not in (0, π); ignored"
                    ));
                }
            }
            if let Some(light) = node.light() {
                self.add_light(&light, world);
            }
            let children: Vec<usize> = node.children().map(|c| c.index()).collect();
            for c in children.into_iter().rev() {
                stack.push((c, world));
            }
        }
        Ok(())
    }

    fn add_light(&mut self, light: &gltf::khr_lights_punctual::Light, world: Mat4) {
        let kind = match light.kind() {
            gltf::khr_lights_punctual::Kind::Point => LightKind::Point,
            gltf::khr_lights_punctual::Kind::Directional => LightKind::Directional,
            gltf::khr_lights_punctual::Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => LightKind::Spot {
                inner_cone: inner_cone_angle,
                outer_cone: outer_cone_angle,
            },
        };
        let name = light
            .name()
            .map_or_else(|| format!("light {}", light.index()), str::to_string);
        let (color, intensity) = (light.color(), light.intensity());
        if !(color.iter().all(|c| c.is_finite() && *c >= 0.0)
            && intensity.is_finite()
            && intensity >= 0.0)
        {
            self.builder.report.warnings.push(format!(
                "{name}: negative or non-finite colour/intensity; ignored"
            ));
            return;
        }
        self.builder.lights.push(PunctualLight {
            name,
            kind,
            position: world.transform_point3(Vec3::ZERO),
            direction: world
                .transform_vector3(Vec3::NEG_Z)
                .try_normalize()
                .unwrap_or(Vec3::NEG_Z),
            color,
            intensity,
            range: light.range(),
        });
    }

    /// Loads every triangle primitive of `mesh` in world space, with the morph `weights` (the
    /// node's, else the mesh's defaults) applied: `p = p₀ + Σₖ wₖ Δpₖ`, likewise normals and
    /// tangents (glTF 2.0 §3.7.2.2).
    fn load_mesh(
        &mut self,
        mesh: &gltf::Mesh,
        world: Mat4,
        weights: &[f32],
    ) -> Result<(), SceneError> {
        let mesh_name = mesh.name().map_or_else(
            || format!("{}", mesh.index()),
            |n| format!("{} \"{n}\"", mesh.index()),
        );
        let m3 = Mat3::from_mat4(world);
        let det = m3.determinant();
        let flip = det < 0.0;
        let sign = if flip { -1.0 } else { 1.0 };
        // Inverse transpose up to the positive factor |det|: the cofactor matrix times sign(det).
        let cof = Mat3::from_cols(
            m3.y_axis.cross(m3.z_axis),
            m3.z_axis.cross(m3.x_axis),
            m3.x_axis.cross(m3.y_axis),
        ) * sign;
        for prim in mesh.primitives() {
            let pi = prim.index();
            let perr = |message: String| SceneError::Primitive {
                path: self.path.to_path_buf(),
                mesh: mesh_name.clone(),
                primitive: pi,
                message,
            };
            let mode = prim.mode();
            if matches!(
                mode,
                Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
            ) {
                self.builder.report.skipped_primitives += 1;
                self.builder.report.warnings.push(format!(
                    "mesh {mesh_name} primitive {pi}: {mode:?} primitive skipped"
                ));
                continue;
            }
            let pos_acc = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| perr("no POSITION attribute".into()))?;
            let mut positions: Vec<[f32; 3]> =
                self.read_floats::<3>(&pos_acc, "POSITION", Dimensions::Vec3)?;
            self.check_bounds(&pos_acc, &positions)?;
            let mut normals = match prim.get(&gltf::Semantic::Normals) {
                Some(a) => {
                    let ns = self.read_floats::<3>(&a, "NORMAL", Dimensions::Vec3)?;
                    self.check_normals(&a, &ns)?;
                    Some(ns)
                }
                None => None,
            };
            let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
                Some(a) => Some(self.read_floats::<2>(&a, "TEXCOORD_0", Dimensions::Vec2)?),
                None => None,
            };
            let uvs1 = match prim.get(&gltf::Semantic::TexCoords(1)) {
                Some(a) => Some(self.read_floats::<2>(&a, "TEXCOORD_1", Dimensions::Vec2)?),
                None => None,
            };
            let colors = match prim.get(&gltf::Semantic::Colors(0)) {
                Some(a) if a.dimensions() == Dimensions::Vec3 => Some(
                    self.read_floats::<3>(&a, "COLOR_0", Dimensions::Vec3)?
                        .into_iter()
                        .map(|c| [c[0], c[1], c[2], 1.0])
                        .collect(),
                ),
                Some(a) => Some(self.read_floats::<4>(&a, "COLOR_0", Dimensions::Vec4)?),
                None => None,
            };
            let mut tangents = match prim.get(&gltf::Semantic::Tangents) {
                Some(a) => Some(self.read_floats::<4>(&a, "TANGENT", Dimensions::Vec4)?),
                None => None,
            };
            for (k, target) in prim.morph_targets().enumerate() {
                let w = weights.get(k).copied().unwrap_or(0.0);
                if w == 0.0 {
                    continue;
                }
                let add = |base: &mut [f32], d: [f32; 3]| {
                    for (b, d) in base.iter_mut().zip(d) {
                        *b += w * d;
                    }
                };
                if let Some(a) = target.positions() {
                    let d = self.read_floats::<3>(&a, "morph target POSITION", Dimensions::Vec3)?;
                    positions.iter_mut().zip(d).for_each(|(p, d)| add(p, d));
                }
                if let (Some(a), Some(ns)) = (target.normals(), normals.as_mut()) {
                    let d = self.read_floats::<3>(&a, "morph target NORMAL", Dimensions::Vec3)?;
                    ns.iter_mut().zip(d).for_each(|(n, d)| add(n, d));
                }
                if let (Some(a), Some(ts)) = (target.tangents(), tangents.as_mut()) {
                    let d = self.read_floats::<3>(&a, "morph target TANGENT", Dimensions::Vec3)?;
                    ts.iter_mut().zip(d).for_each(|(t, d)| add(&mut t[..3], d));
                }
            }
            let nv = positions.len();
            if let Some((i, p)) = positions
                .iter()
                .enumerate()
                .find(|(_, p)| p.iter().any(|c| !c.is_finite()))
            {
                return Err(perr(format!(
                    "vertex {i} has a non-finite position ({}, {}, {})",
                    p[0], p[1], p[2]
                )));
            }
            let list: Vec<u32> = match prim.indices() {
                Some(a) => self.read_indices(&a)?,
                None => (0..nv as u32).collect(),
            };
            if let Some((k, &bad)) = list.iter().enumerate().find(|(_, i)| **i as usize >= nv) {
                return Err(perr(format!(
                    "index {k} is {bad}, but POSITION has only {nv} vertices"
                )));
            }
            let mut tris: Vec<[u32; 3]> = match mode {
                Mode::Triangles => {
                    if list.len() % 3 != 0 {
                        return Err(perr(format!(
                            "TRIANGLES with {} indices (not a multiple of 3)",
                            list.len()
                        )));
                    }
                    list.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
                }
                Mode::TriangleStrip => (0..list.len().saturating_sub(2))
                    .map(|i| {
                        if i % 2 == 0 {
                            [list[i], list[i + 1], list[i + 2]]
                        } else {
                            [list[i + 1], list[i], list[i + 2]]
                        }
                    })
                    .collect(),
                _ => (1..list.len().saturating_sub(1))
                    .map(|i| [list[i], list[i + 1], list[0]])
                    .collect(),
            };
            drop(list);
            if flip {
                tris.iter_mut().for_each(|t| t.swap(1, 2));
            }
            let positions: Vec<[f32; 3]> = positions
                .into_iter()
                .map(|p| world.transform_point3(Vec3::from_array(p)).to_array())
                .collect();
            let normals = normals.map(|ns| {
                ns.into_iter()
                    .map(|n| (cof * Vec3::from_array(n)).to_array())
                    .collect()
            });
            let tangents = tangents.map(|ts| {
                ts.into_iter()
                    .map(|t| {
                        let v = (m3 * Vec3::new(t[0], t[1], t[2]))
                            .try_normalize()
                            .unwrap_or(Vec3::X);
                        [v.x, v.y, v.z, if t[3] < 0.0 { -sign } else { sign }]
                    })
                    .collect()
            });
            let material = self.material_id(prim.material().index());
            let explicit = self
                .builder
                .materials
                .get(material as usize)
                .is_some_and(|m| m.source == MaterialSource::Extras);
            if colors.is_some() && explicit && !std::mem::replace(&mut self.warned_colors, true) {
                self.builder.report.warnings.push(format!(
                    "mesh {mesh_name} primitive {pi}: COLOR_0 is not applied: its material is an explicit extras.brdf BSDF, whose reflectance is not a glTF base colour"
                ));
            }
            self.builder
                .add_mesh(MeshInput {
                    positions,
                    normals,
                    uvs,
                    uvs1,
                    colors,
                    tangents,
                    indices: tris,
                    material,
                })
                .map_err(perr)?;
        }
        Ok(())
    }

    /// NORMAL values must be unit length (glTF 2.0 §3.7.2.1; glTF-Validator ACCESSOR_NON_UNIT).
    /// What matters for rendering is a normal with no direction: a zero (or subnormal) vector
    /// is refused, naming the element. A non-zero normal off unit length is accepted and
    /// normalised by both renderers (exporters write them; the direction is unambiguous).
    fn check_normals(&self, acc: &gltf::Accessor, normals: &[[f32; 3]]) -> Result<(), SceneError> {
        let bad = normals.iter().position(|n| {
            let l2 = n.iter().map(|&c| f64::from(c) * f64::from(c)).sum::<f64>();
            l2.is_finite() && l2 < 1e-12
        });
        match bad {
            None => Ok(()),
            Some(i) => {
                let n = normals[i];
                Err(SceneError::Accessor {
                    path: self.path.to_path_buf(),
                    index: acc.index(),
                    semantic: "NORMAL".into(),
                    message: format!(
                        "element {i} is ({}, {}, {}), of length 0; NORMAL must be unit length (ACCESSOR_NON_UNIT)",
                        n[0], n[1], n[2]
                    ),
                })
            }
        }
    }

    /// POSITION values within the accessor's `min`/`max` (glTF-Validator ACCESSOR_MIN_MISMATCH /
    /// ACCESSOR_MAX_MISMATCH; compared in f32, as stored, before morphing). Integer
    /// (quantized) accessors are compared on their dequantized values only when not normalized.
    fn check_bounds(&self, acc: &gltf::Accessor, positions: &[[f32; 3]]) -> Result<(), SceneError> {
        if acc.normalized() {
            return Ok(());
        }
        let bound = |v: Option<serde_json::Value>| -> Option<[f32; 3]> {
            let a = v?;
            let a = a.as_array()?;
            Some([
                a.first()?.as_f64()? as f32,
                a.get(1)?.as_f64()? as f32,
                a.get(2)?.as_f64()? as f32,
            ])
        };
        let (Some(lo), Some(hi)) = (bound(acc.min()), bound(acc.max())) else {
            return Ok(());
        };
        for (i, p) in positions.iter().enumerate() {
            for k in (0..3).filter(|&k| p[k].is_finite()) {
                let (code, ok, b) = if p[k] < lo[k] {
                    ("ACCESSOR_MIN_MISMATCH", false, lo[k])
                } else if p[k] > hi[k] {
                    ("ACCESSOR_MAX_MISMATCH", false, hi[k])
                } else {
                    ("", true, 0.0)
                };
                if !ok {
                    return Err(SceneError::Accessor {
                        path: self.path.to_path_buf(),
                        index: acc.index(),
                        semantic: "POSITION".into(),
                        message: format!(
                            "element {i} component {k} is {}, outside the declared bound {b} ({code})",
                            p[k]
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    fn load_environment(&mut self) -> Result<(), SceneError> {
        let Some(raw) = &self.doc.as_json().extras else {
            return Ok(());
        };
        let v: serde_json::Value = serde_json::from_str(raw.get()).map_err(|e| {
            SceneError::gltf(self.path, format!("root extras is not valid JSON: {e}"))
        })?;
        let Some(env) = v.get("environment") else {
            return Ok(());
        };
        self.builder.report.environment_given = true;
        self.builder.environment = match env {
            serde_json::Value::String(file) => {
                Environment::load(self.base.join(file)).map_err(|e| SceneError::Referenced {
                    path: self.path.to_path_buf(),
                    context: format!("extras.environment \"{file}\""),
                    source: Box::new(e),
                })?
            }
            serde_json::Value::Array(a) if a.len() == 3 => {
                let c: Vec<f32> = a
                    .iter()
                    .filter_map(|x| x.as_f64())
                    .map(|x| x as f32)
                    .collect();
                if c.len() != 3 || c.iter().any(|x| !x.is_finite() || *x < 0.0) {
                    return Err(SceneError::gltf(
                        self.path,
                        "extras.environment: expected [r, g, b] with components ≥ 0",
                    ));
                }
                Environment::constant([c[0], c[1], c[2]])
            }
            _ => {
                return Err(SceneError::gltf(
                    self.path,
                    "extras.environment: expected a file name (\"sky.hdr\") or [r, g, b]",
                ));
            }
        };
        Ok(())
    }
}
