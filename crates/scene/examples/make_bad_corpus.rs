//! Writes the malformed-input corpus `crates/scene/tests/data/bad/` (or the directory given as
//! the first argument): one file per failure the loader must report as a typed error naming the
//! file and the problem. `tests/bad_input.rs` lists the expected message of each file.
//!
//! Run: `cargo run -p specula-scene --example make_bad_corpus`.

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// Standard base64 with padding (RFC 4648 §4), for data URIs.
fn base64(data: &[u8]) -> String {
    ::base64::encode(data)
}

fn data_uri(bytes: &[u8]) -> String {
    format!("data:application/octet-stream;base64,{}", base64(bytes))
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// One triangle: 3 positions (36 bytes) then 3 u16 indices (6 bytes, padded to 8).
fn triangle_bin(positions: [f32; 9], indices: [u16; 3]) -> Vec<u8> {
    let mut b = f32_bytes(&positions);
    b.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    b.extend([0, 0]);
    b
}

const TRI: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

/// A minimal valid one-triangle glTF whose buffer is `bin` (as a data URI unless `uri` is given).
fn triangle_doc(bin: &[u8], uri: Option<&str>) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"uri": uri.map_or_else(|| data_uri(bin), str::to_string), "byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ]
    })
}

fn glb(json: &Value, bin: Option<&[u8]>) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).expect("json");
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut chunks = Vec::new();
    chunks.extend((j.len() as u32).to_le_bytes());
    chunks.extend(b"JSON");
    chunks.extend(&j);
    if let Some(b) = bin {
        chunks.extend((b.len() as u32).to_le_bytes());
        chunks.extend(b"BIN\0");
        chunks.extend(b);
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + chunks.len()) as u32).to_le_bytes());
    out.extend(chunks);
    out
}

fn write(dir: &Path, name: &str, bytes: &[u8]) {
    std::fs::write(dir.join(name), bytes).expect("write corpus file");
}

fn write_json(dir: &Path, name: &str, v: &Value) {
    write(
        dir,
        name,
        (serde_json::to_string_pretty(v).expect("json") + "\n").as_bytes(),
    );
}

fn main() {
    let dir = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad"),
        PathBuf::from,
    );
    write_corpus(&dir);
}

/// Writes every corpus file into `dir` (created if missing).
pub fn write_corpus(dir: &Path) {
    std::fs::create_dir_all(dir).expect("create the corpus directory");
    let dir = dir.to_path_buf();
    let good = triangle_bin(TRI, [0, 1, 2]);

    write(
        &dir,
        "truncated_json.gltf",
        br#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": 0"#,
    );
    write(&dir, "not_json.gltf", b"\x00\x01binary garbage\xff\xfe");
    write_json(
        &dir,
        "missing_buffer.gltf",
        &triangle_doc(&good, Some("does_not_exist.bin")),
    );

    let mut d = triangle_doc(&good[..12], None);
    d["buffers"][0]["byteLength"] = json!(good.len());
    write_json(&dir, "short_buffer.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["accessors"][0]["count"] = json!(100);
    write_json(&dir, "accessor_out_of_bounds.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["accessors"][0]["count"] = json!(4_000_000_000u64);
    write_json(&dir, "absurd_count.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["bufferViews"][0]["byteLength"] = json!(1_000_000);
    write_json(&dir, "view_out_of_bounds.gltf", &d);

    write_json(
        &dir,
        "index_out_of_range.gltf",
        &triangle_doc(&triangle_bin(TRI, [0, 1, 5]), None),
    );

    let mut nan = TRI;
    nan[4] = f32::NAN;
    write_json(
        &dir,
        "nan_position.gltf",
        &triangle_doc(&triangle_bin(nan, [0, 1, 2]), None),
    );
    let mut inf = TRI;
    inf[0] = f32::INFINITY;
    write_json(
        &dir,
        "inf_position.gltf",
        &triangle_doc(&triangle_bin(inf, [0, 1, 2]), None),
    );

    let mut d = triangle_doc(&good, None);
    d["accessors"][1]["count"] = json!(2);
    write_json(&dir, "indices_not_triangles.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["accessors"][0]["type"] = json!("VEC2");
    write_json(&dir, "wrong_position_type.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7);
    write_json(&dir, "invalid_reference.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["meshes"][0]["primitives"][0]["material"] = json!(0);
    d["materials"] = json!([{"name": "glassy", "extras": {"brdf": {"bsdf": "glass"}}}]);
    write_json(&dir, "bad_material_extras.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["meshes"][0]["primitives"][0]["material"] = json!(0);
    d["materials"] =
        json!([{"name": "rough", "extras": {"brdf": {"bsdf": "conductor", "alpha": -0.5}}}]);
    write_json(&dir, "bad_material_alpha.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["materials"] = json!([{"name": "dark light", "emissiveFactor": [-1.0, 0.0, 0.0]}]);
    write_json(&dir, "negative_emission.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["nodes"] = json!([{"children": [1]}, {"children": [0], "mesh": 0}]);
    write_json(&dir, "node_cycle.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["nodes"][0]["translation"] = json!([1e39, 0.0, 0.0]);
    write_json(&dir, "infinite_transform.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    write_json(&dir, "required_extension.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["accessors"][0]["sparse"] = json!({
        "count": 1,
        "indices": {"bufferView": 1, "componentType": 5123},
        "values": {"bufferView": 0}
    });
    write_json(&dir, "sparse_accessor.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["meshes"][0]["primitives"][0]["material"] = json!(0);
    d["materials"] =
        json!([{"name": "textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
    d["textures"] = json!([{"source": 0}]);
    d["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(b"\x89PNG\r\n\x1a\nnot really a png"))}]);
    write_json(&dir, "corrupt_texture.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["extras"] = json!({"environment": "missing_sky.hdr"});
    write_json(&dir, "missing_environment.gltf", &d);

    let mut d = triangle_doc(&good, None);
    d["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,AAAA*AAA");
    write_json(&dir, "bad_base64.gltf", &d);

    let doc = triangle_doc(&good, None);
    let mut bin_doc = doc.clone();
    bin_doc["buffers"] = json!([{"byteLength": good.len()}]);
    write(&dir, "glb_without_bin.glb", &glb(&bin_doc, None));
    let mut g = glb(&bin_doc, Some(&good));
    let too_long = g.len() as u32 + 100;
    g[8..12].copy_from_slice(&too_long.to_le_bytes());
    write(&dir, "glb_bad_length.glb", &g);
    let mut g = glb(&bin_doc, Some(&good));
    g[4..8].copy_from_slice(&1u32.to_le_bytes());
    write(&dir, "glb_version_1.glb", &g);
    let mut g = glb(&bin_doc, Some(&good));
    g[12..16].copy_from_slice(&0x00FF_FFFFu32.to_le_bytes());
    write(&dir, "glb_chunk_too_long.glb", &g);
    write(&dir, "glb_header_only.glb", b"glTF\x02\x00\x00\x00");

    write(
        &dir,
        "huge_sky.hdr",
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 99999 +X 99999\n\x02\x02",
    );
    write(
        &dir,
        "corrupt_sky.hdr",
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\n\x80\x80\x80",
    );
    write(&dir, "not_an_image.hdr", b"this is not an HDR image at all");
    write(&dir, "truncated.exr", &truncated_exr());
    write(&dir, "sky.png", b"\x89PNG\r\n\x1a\n");
}

/// The first 200 bytes of a valid 16 × 8 RGB EXR (the header survives, the pixels do not).
fn truncated_exr() -> Vec<u8> {
    use exr::prelude::*;
    let tmp = std::env::temp_dir().join(format!("specula-corpus-{}.exr", std::process::id()));
    write_rgb_file(&tmp, 16, 8, |x, y| (x as f32, y as f32, 1.0f32)).expect("write exr");
    let bytes = std::fs::read(&tmp).expect("read exr");
    std::fs::remove_file(&tmp).ok();
    bytes[..bytes.len().min(400) - 60].to_vec()
}
