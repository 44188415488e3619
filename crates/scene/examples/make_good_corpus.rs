//! Writes `crates/scene/tests/data/good/` (or the directory given as the first argument): small
//! valid glTF files shaped like the Khronos sample models that use features a loader easily
//! misreads — sparse accessors (SimpleSparseAccessor), vertex colours (VertexColorTest), default
//! morph weights (SimpleMorph), a second UV set with KHR_texture_transform
//! (TextureTransformTest) and KHR_mesh_quantization. `tests/valid_features.rs` checks what each
//! must load as.
//!
//! Run: `cargo run -p specula-scene --example make_good_corpus`.

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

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

/// Every good corpus file as (name, JSON).
pub fn documents() -> Vec<(&'static str, Value)> {
    let mut out = Vec::new();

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
