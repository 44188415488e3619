//! Writes `crates/scene/tests/data/good/` (or the directory given as the first argument): small
//! valid glTF files shaped like the Khronos sample models that use features a loader easily
//! misreads — sparse accessors (SimpleSparseAccessor), vertex colours (VertexColorTest), default
//! morph weights (SimpleMorph), a second UV set with KHR_texture_transform
//! (TextureTransformTest) and KHR_mesh_quantization. `tests/valid_features.rs` checks what each
//! must load as.
//!
//! The `quad_*` files are scenes both renderers draw (`crates/gpu/tests/gltf_features.rs`): a
//! 2 × 2 quad in z = 0 facing +Z, filling the view of a camera at z = 4, under a constant white
//! environment (`extras.environment`), with a glTF-mapped Lambertian (metallic 0, roughness 1,
//! KHR_materials_specular factor 0: the plastic with η = 1, f = base colour / π), whose base
//! colour comes from COLOR_0 (normalized UNSIGNED_BYTE VEC4; FLOAT VEC3), from a texture read
//! through TEXCOORD_1, or through KHR_texture_transform with a texCoord override. Their
//! parameters are the `QUAD_*` constants, which the GPU tests use for their expectations.
//!
//! Run: `cargo run -p specula-scene --example make_good_corpus`.

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

#[path = "../tests/common/quad_params.rs"]
mod quad_params;
pub use quad_params::*;

fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        ::base64::encode(bytes)
    )
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// One triangle in the z = 0 plane.
pub const TRI: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

/// A one-mesh document over `bin` (a data URI) with the given views, accessors and primitive.
fn doc(bin: &[u8], views: Value, accessors: Value, primitive: Value) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [primitive]}],
        "buffers": [{"uri": data_uri(bin), "byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors
    })
}

fn position_accessor(view: usize) -> Value {
    json!({"bufferView": view, "componentType": 5126, "count": 3, "type": "VEC3",
           "min": [0.0, 0.0, 0.0], "max": [2.0, 1.0, 0.0]})
}

/// A quad scene: positions, normals, u16 indices, then `extra` (the attribute data from byte
/// 108), with `accessors` (after the first three) and `attributes` (with POSITION 0, NORMAL 1).
fn quad_doc(
    extra: &[u8],
    views: Value,
    accessors: Value,
    attributes: Value,
    material: Value,
) -> Value {
    let mut bin = f32s(&[
        -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
    ]);
    bin.extend(f32s(&[0.0, 0.0, 1.0].repeat(4)));
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    bin.extend(extra);
    let mut all_views = vec![
        json!({"buffer": 0, "byteLength": 48}),
        json!({"buffer": 0, "byteOffset": 48, "byteLength": 48}),
        json!({"buffer": 0, "byteOffset": 96, "byteLength": 12}),
    ];
    all_views.extend(views.as_array().cloned().unwrap_or_default());
    let mut all_accessors = vec![
        json!({"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
               "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]}),
        json!({"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"}),
        json!({"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}),
    ];
    all_accessors.extend(accessors.as_array().cloned().unwrap_or_default());
    let mut attrs = json!({"POSITION": 0, "NORMAL": 1});
    for (k, v) in attributes.as_object().cloned().unwrap_or_default() {
        attrs[k] = v;
    }
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_specular", "KHR_texture_transform"],
        "extras": {"environment": [1.0, 1.0, 1.0]},
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0.0, 0.0, QUAD_DISTANCE]}],
        "cameras": [{"type": "perspective", "perspective": {
            "yfov": 2.0 * (1.0 / QUAD_DISTANCE).atan(), "aspectRatio": 1.0, "znear": 0.01}}],
        "meshes": [{"primitives": [{"attributes": attrs, "indices": 2, "material": 0}]}],
        "materials": [material],
        "buffers": [{"uri": data_uri(&bin), "byteLength": bin.len()}],
        "bufferViews": all_views,
        "accessors": all_accessors
    })
}

/// The glTF-mapped Lambertian of the quads, with `base` merged into pbrMetallicRoughness.
fn lambert_material(name: &str, base: Value) -> Value {
    let mut pbr = json!({"metallicFactor": 0.0, "roughnessFactor": 1.0});
    for (k, v) in base.as_object().cloned().unwrap_or_default() {
        pbr[k] = v;
    }
    json!({"name": name, "pbrMetallicRoughness": pbr,
           "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}})
}

/// The UV sets of the textured quads: TEXCOORD_0 constant, TEXCOORD_1 the quad's own
/// (u, v) = ((x + 1) / 2, (1 − y) / 2) (v = 0 at the image's top).
fn quad_uv_sets() -> Vec<u8> {
    let mut b = f32s(&QUAD_UV0.repeat(4));
    b.extend(f32s(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]));
    b
}

/// A textured quad document: the two UV sets, a `w` × `h` sRGB PNG, `sampler`, and the
/// baseColorTexture info.
fn textured_quad(
    name: &str,
    w: u32,
    h: u32,
    texels: &[[u8; 3]],
    sampler: Value,
    info: Value,
) -> Value {
    let mut d = quad_doc(
        &quad_uv_sets(),
        json!([{"buffer": 0, "byteOffset": 108, "byteLength": 32},
               {"buffer": 0, "byteOffset": 140, "byteLength": 32}]),
        json!([{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"},
               {"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC2"}]),
        json!({"TEXCOORD_0": 3, "TEXCOORD_1": 4}),
        lambert_material(name, json!({"baseColorTexture": info})),
    );
    d["samplers"] = json!([sampler]);
    d["textures"] = json!([{"source": 0, "sampler": 0}]);
    d["images"] =
        json!([{"uri": format!("data:image/png;base64,{}", ::base64::encode(png(w, h, texels)))}]);
    d
}

/// The quad scenes (see the module doc).
fn quad_documents(out: &mut Vec<(&'static str, Value)>) {
    let colors: Vec<u8> = QUAD_COLORS_U8.iter().flatten().copied().collect();
    out.push((
        "quad_colors_u8.gltf",
        quad_doc(
            &colors,
            json!([{"buffer": 0, "byteOffset": 108, "byteLength": 16}]),
            json!([{"bufferView": 3, "componentType": 5121, "normalized": true, "count": 4,
                    "type": "VEC4"}]),
            json!({"COLOR_0": 3}),
            lambert_material(
                "vertex colours u8",
                json!({"baseColorFactor": [
                QUAD_COLOR_FACTOR[0], QUAD_COLOR_FACTOR[1], QUAD_COLOR_FACTOR[2], 1.0]}),
            ),
        ),
    ));
    let colors: Vec<f32> = QUAD_COLORS_F32.iter().flatten().copied().collect();
    out.push((
        "quad_colors_float.gltf",
        quad_doc(
            &f32s(&colors),
            json!([{"buffer": 0, "byteOffset": 108, "byteLength": 48}]),
            json!([{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3"}]),
            json!({"COLOR_0": 3}),
            lambert_material(
                "vertex colours float",
                json!({"baseColorFactor": [
                QUAD_COLOR_FACTOR[0], QUAD_COLOR_FACTOR[1], QUAD_COLOR_FACTOR[2], 1.0]}),
            ),
        ),
    ));
    out.push((
        "quad_texcoord1.gltf",
        textured_quad(
            "texture on TEXCOORD_1",
            2,
            2,
            &QUAD_TEXELS_2X2,
            json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}),
            json!({"index": 0, "texCoord": 1}),
        ),
    ));
    let (offset, rotation, scale) = QUAD_TRANSFORM;
    out.push((
        "quad_transform.gltf",
        textured_quad(
            "KHR_texture_transform",
            4,
            4,
            &quad_texels_4x4(),
            json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 10497, "wrapT": 10497}),
            json!({"index": 0, "texCoord": 0, "extensions": {"KHR_texture_transform": {
                "offset": offset, "rotation": rotation, "scale": scale, "texCoord": 1}}}),
        ),
    ));
}

/// Every good corpus file as (name, JSON).
pub fn documents() -> Vec<(&'static str, Value)> {
    let mut out = Vec::new();
    quad_documents(&mut out);

    // Sparse over a bufferView: vertex 1 becomes (2, 0, 0).
    let mut bin = f32s(&TRI);
    bin.extend(1u16.to_le_bytes());
    bin.extend([0, 0]);
    bin.extend(f32s(&[2.0, 0.0, 0.0]));
    let mut pos = position_accessor(0);
    pos["sparse"] = json!({"count": 1, "indices": {"bufferView": 1, "componentType": 5123},
                           "values": {"bufferView": 2}});
    out.push((
        "sparse.gltf",
        doc(
            &bin,
            json!([{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 2},
                   {"buffer": 0, "byteOffset": 40, "byteLength": 12}]),
            json!([pos]),
            json!({"attributes": {"POSITION": 0}}),
        ),
    ));

    // Sparse without a bufferView: zeros, then vertices 1 and 2 set.
    let mut bin = Vec::new();
    bin.extend(1u16.to_le_bytes());
    bin.extend(2u16.to_le_bytes());
    bin.extend(f32s(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]));
    out.push((
        "sparse_no_view.gltf",
        doc(
            &bin,
            json!([{"buffer": 0, "byteLength": 4}, {"buffer": 0, "byteOffset": 4, "byteLength": 24}]),
            json!([{"componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0],
                    "max": [1.0, 1.0, 0.0],
                    "sparse": {"count": 2, "indices": {"bufferView": 0, "componentType": 5123},
                               "values": {"bufferView": 1}}}]),
            json!({"attributes": {"POSITION": 0}}),
        ),
    ));

    // COLOR_0 as normalized UNSIGNED_BYTE VEC4.
    let mut bin = f32s(&TRI);
    bin.extend([255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 51]);
    out.push((
        "vertex_colors.gltf",
        doc(
            &bin,
            json!([{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}]),
            json!([position_accessor(0),
                   {"bufferView": 1, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"}]),
            json!({"attributes": {"POSITION": 0, "COLOR_0": 1}}),
        ),
    ));

    // One morph target moving every vertex by (0, 0, 1); default weight 0.5.
    let mut bin = f32s(&TRI);
    bin.extend(f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]));
    let mut d = doc(
        &bin,
        json!([{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36}]),
        json!([position_accessor(0),
               {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3",
                "min": [0.0, 0.0, 1.0], "max": [0.0, 0.0, 1.0]}]),
        json!({"attributes": {"POSITION": 0}, "targets": [{"POSITION": 1}]}),
    );
    d["meshes"][0]["weights"] = json!([0.5]);
    out.push(("morph_weights.gltf", d));

    // TEXCOORD_1 sampled by the base colour texture through KHR_texture_transform.
    let mut bin = f32s(&TRI);
    bin.extend(f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]));
    bin.extend(f32s(&[0.5, 0.5, 0.75, 0.5, 0.5, 0.75]));
    let mut d = doc(
        &bin,
        json!([{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
               {"buffer": 0, "byteOffset": 60, "byteLength": 24}]),
        json!([position_accessor(0),
               {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
               {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}]),
        json!({"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2}, "material": 0}),
    );
    d["extensionsUsed"] = json!(["KHR_texture_transform"]);
    d["materials"] = json!([{"name": "atlas", "pbrMetallicRoughness": {"baseColorTexture": {
        "index": 0, "texCoord": 0,
        "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "rotation": 0.25,
                                                 "scale": [2.0, 3.0], "texCoord": 1}}}}}]);
    d["textures"] = json!([{"source": 0}]);
    d["images"] =
        json!([{"uri": format!("data:image/png;base64,{}", ::base64::encode(png_2x2()))}]);
    out.push(("texcoord1_transform.gltf", d));

    // KHR_mesh_quantization: SHORT positions (stride 8) dequantized by the node scale,
    // normalized BYTE normals (stride 4), normalized UNSIGNED_SHORT UVs.
    let mut bin = Vec::new();
    for p in [[0i16, 0, 0], [2, 0, 0], [0, 2, 0]] {
        bin.extend(p.iter().flat_map(|x| x.to_le_bytes()));
        bin.extend([0, 0]);
    }
    for _ in 0..3 {
        bin.extend([0u8, 0, 127, 0]);
    }
    for uv in [[0u16, 0], [65535, 0], [0, 65535]] {
        bin.extend(uv.iter().flat_map(|x| x.to_le_bytes()));
    }
    let mut d = doc(
        &bin,
        json!([{"buffer": 0, "byteLength": 24, "byteStride": 8},
               {"buffer": 0, "byteOffset": 24, "byteLength": 12, "byteStride": 4},
               {"buffer": 0, "byteOffset": 36, "byteLength": 12}]),
        json!([{"bufferView": 0, "componentType": 5122, "count": 3, "type": "VEC3",
                "min": [0, 0, 0], "max": [2, 2, 0]},
               {"bufferView": 1, "componentType": 5120, "normalized": true, "count": 3, "type": "VEC3"},
               {"bufferView": 2, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC2"}]),
        json!({"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}),
    );
    d["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    d["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    d["nodes"][0]["scale"] = json!([0.5, 0.5, 0.5]);
    out.push(("quantized.gltf", d));
    out
}

/// A 2 × 2 RGBA PNG.
fn png_2x2() -> Vec<u8> {
    let img = image::RgbaImage::from_fn(2, 2, |x, y| {
        image::Rgba([(x * 255) as u8, (y * 255) as u8, 0, 255])
    });
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("encode png");
    png
}

/// A `w` × `h` opaque RGB PNG of `texels` (row-major from the top).
fn png(w: u32, h: u32, texels: &[[u8; 3]]) -> Vec<u8> {
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb(texels[(y * w + x) as usize]));
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("encode png");
    png
}

/// Writes every good corpus file into `dir` (created if missing).
pub fn write_corpus(dir: &Path) {
    std::fs::create_dir_all(dir).expect("create the corpus directory");
    for (name, d) in documents() {
        let text = serde_json::to_string_pretty(&d).expect("json") + "\n";
        std::fs::write(dir.join(name), text).expect("write corpus file");
    }
}

fn main() {
    let dir = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/good"),
        PathBuf::from,
    );
    write_corpus(&dir);
}
