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

    let textured_as = |mime: &str, bytes: &[u8]| {
        let mut d = with_uvs(triangle_doc(&good, None));
        d["meshes"][0]["primitives"][0]["material"] = json!(0);
        d["materials"] = json!([{"name": "textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
        d["textures"] = json!([{"source": 0}]);
        d["images"] = json!([{"uri": format!("data:{mime};base64,{}", base64(bytes))}]);
        d
    };
    let textured = |png: &[u8]| textured_as("image/png", png);
    // A 64 × 64 baseline JPEG cut at 4/5 (its entropy-coded data ends early), an empty image,
    // and a KTX2 container (KHR_texture_basisu's format, which the loader does not decode).
    let jpeg = {
        let mut out = Vec::new();
        let px: Vec<u8> = (0..64 * 64 * 3).map(|i| (i * 7 % 251) as u8).collect();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90)
            .encode(&px, 64, 64, image::ExtendedColorType::Rgb8)
            .expect("jpeg");
        out
    };
    write_json(
        &dir,
        "truncated_jpeg.gltf",
        &textured_as("image/jpeg", &jpeg[..jpeg.len() * 4 / 5]),
    );
    write_json(&dir, "empty_texture.gltf", &textured_as("image/png", b""));
    let mut ktx2 = b"\xabKTX 20\xbb\r\n\x1a\n".to_vec();
    ktx2.extend([0u8; 64]);
    write_json(&dir, "ktx2_texture.gltf", &textured_as("image/ktx2", &ktx2));
    write_json(
        &dir,
        "corrupt_texture.gltf",
        &textured(b"\x89PNG\r\n\x1a\nnot really a png"),
    );
    write_json(&dir, "texture_0x0.gltf", &textured(&png_header(0, 0)));
    write_json(
        &dir,
        "texture_65536x65536.gltf",
        &textured(&png_header(65536, 65536)),
    );
    write_rule_cases(&dir, &good);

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
    write(&dir, "huge_header.exr", &huge_exr());
    // A whole, valid EXR with one NaN texel: radiance must be finite (never clamped away).
    write(
        &dir,
        "nan_sky.exr",
        &exr_with(|x, y| {
            if (x, y) == (3, 2) {
                (f32::NAN, 0.5, 0.5)
            } else {
                (1.0, 1.0, 1.0)
            }
        }),
    );
    write(&dir, "sky.png", b"\x89PNG\r\n\x1a\n");
    // Zero-byte files of every loader's format.
    for name in ["empty.gltf", "empty.glb", "empty.hdr", "empty.exr"] {
        write(&dir, name, b"");
    }
}

/// TEXCOORD_0 (accessor 2, reading the first 24 bytes of the positions as UVs) on the
/// triangle of [`triangle_doc`].
fn with_uvs(mut d: Value) -> Value {
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(2);
    d["accessors"]
        .as_array_mut()
        .expect("accessors")
        .push(json!({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC2"}));
    d
}

/// CRC-32 (ISO 3309, as PNG §5.5 uses), bitwise.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A PNG signature, a valid IHDR chunk claiming `w` × `h` RGBA8, a 2-byte IDAT (a zlib header
/// only) and IEND: a decoder learns the size without any pixel data.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = |kind: &[u8], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        out.extend(&body);
        out.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &[0x78, 0x9c]);
    chunk(b"IEND", &[]);
    out
}

/// One file per glTF 2.0 rule the loader checks (`gltf_rules`, and the data-dependent rules in
/// `gltf_load`), each otherwise valid.
fn write_rule_cases(dir: &Path, good: &[u8]) {
    let base = || triangle_doc(good, None);
    let cases = {
        let mut cases: Vec<(&str, Value)> = Vec::new();
        let mut with = |name: &'static str, f: &dyn Fn(&mut Value)| {
            let mut d = base();
            f(&mut d);
            cases.push((name, d));
        };
        let material = |m: Value| {
            move |d: &mut Value| {
                d["meshes"][0]["primitives"][0]["material"] = json!(0);
                d["materials"] = json!([m.clone()]);
            }
        };
        with(
            "rule_base_color_factor.gltf",
            &material(json!({"pbrMetallicRoughness": {"baseColorFactor": [1.5, 0.5, 0.5, 1.0]}})),
        );
        with(
            "rule_metallic_factor.gltf",
            &material(json!({"pbrMetallicRoughness": {"metallicFactor": 2.0}})),
        );
        with(
            "rule_roughness_factor.gltf",
            &material(json!({"pbrMetallicRoughness": {"roughnessFactor": -0.25}})),
        );
        with(
            "rule_emissive_factor.gltf",
            &material(json!({"emissiveFactor": [4.0, 0.0, 0.0]})),
        );
        with(
            "rule_alpha_cutoff.gltf",
            &material(json!({"alphaCutoff": -1.0})),
        );
        with(
            "rule_ior.gltf",
            &material(json!({"extensions": {"KHR_materials_ior": {"ior": 0.5}}})),
        );
        with(
            "rule_emissive_strength.gltf",
            &material(
                json!({"extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": -2.0}}}),
            ),
        );
        with(
            "rule_transmission_factor.gltf",
            &material(
                json!({"extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.5}}}),
            ),
        );
        with("rule_missing_texcoord.gltf", &|d: &mut Value| {
            *d = with_uvs(d.clone());
            d["meshes"][0]["primitives"][0]["material"] = json!(0);
            d["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}}}]);
            d["textures"] = json!([{"source": 0}]);
            d["images"] = json!([{"uri": "unused.png"}]);
        });
        with("rule_sampler_wrap.gltf", &|d: &mut Value| {
            d["samplers"] = json!([{"wrapS": 1234}])
        });
        with("rule_normal_ubyte.gltf", &|d: &mut Value| {
            d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(2);
            d["accessors"].as_array_mut().unwrap().push(json!({"bufferView": 0, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC3"}));
        });
        // bufferView 0 read as normals: element 0 is the position (0, 0, 0).
        with("rule_normal_zero.gltf", &|d: &mut Value| {
            d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(2);
            d["accessors"]
                .as_array_mut()
                .unwrap()
                .push(json!({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}));
        });
        with("rule_position_short.gltf", &|d: &mut Value| {
            d["accessors"][0]["componentType"] = json!(5122);
            d["bufferViews"][0]["byteStride"] = json!(8);
        });
        with("rule_float_normalized.gltf", &|d: &mut Value| {
            d["accessors"][0]["normalized"] = json!(true)
        });
        with("rule_indices_float.gltf", &|d: &mut Value| {
            d["accessors"][1]["componentType"] = json!(5126)
        });
        with("rule_unequal_count.gltf", &|d: &mut Value| {
            d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(2);
            d["accessors"]
                .as_array_mut()
                .unwrap()
                .push(json!({"bufferView": 0, "componentType": 5126, "count": 2, "type": "VEC3"}));
        });
        with("rule_position_without_bounds.gltf", &|d: &mut Value| {
            d["accessors"][0].as_object_mut().unwrap().remove("min");
            d["accessors"][0].as_object_mut().unwrap().remove("max");
        });
        with("rule_position_max_mismatch.gltf", &|d: &mut Value| {
            d["accessors"][0]["max"] = json!([0.5, 1.0, 0.0])
        });
        with("rule_byte_stride.gltf", &|d: &mut Value| {
            d["bufferViews"][0]["byteStride"] = json!(6)
        });
        with("rule_offset_alignment.gltf", &|d: &mut Value| {
            d["accessors"][0]["byteOffset"] = json!(2);
            d["accessors"][0]["count"] = json!(2);
        });
        with("rule_mode.gltf", &|d: &mut Value| {
            d["meshes"][0]["primitives"][0]["mode"] = json!(9)
        });
        with("rule_weights_count.gltf", &|d: &mut Value| {
            d["meshes"][0]["weights"] = json!([0.5])
        });
        with("rule_matrix_and_trs.gltf", &|d: &mut Value| {
            d["nodes"][0]["matrix"] = json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
            d["nodes"][0]["scale"] = json!([2, 2, 2]);
        });
        with("rule_camera_znear.gltf", &|d: &mut Value| {
            d["cameras"] =
                json!([{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.0}}]);
            d["nodes"][0]["camera"] = json!(0);
        });
        with("rule_light_intensity.gltf", &|d: &mut Value| {
            d["extensionsUsed"] = json!(["KHR_lights_punctual"]);
            d["extensions"] =
                json!({"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": -1.0}]}});
        });
        with("rule_primitive_restart.gltf", &|d: &mut Value| {
            let bin = triangle_bin(TRI, [0, 1, 0xffff]);
            d["buffers"][0]["uri"] = json!(data_uri(&bin));
        });
        // Non-indexed triangle whose POSITION is sparse, the sparse indices read from the
        // (now unused) index view holding `idx`.
        let sparse = |idx: [u16; 3], count: usize| {
            move |d: &mut Value| {
                d["buffers"][0]["uri"] = json!(data_uri(&triangle_bin(TRI, idx)));
                d["meshes"][0]["primitives"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("indices");
                d["accessors"][0]["sparse"] = json!({
                    "count": count,
                    "indices": {"bufferView": 1, "componentType": 5123},
                    "values": {"bufferView": 0}
                });
            }
        };
        with("rule_sparse_index_out_of_range.gltf", &sparse([7, 1, 2], 1));
        with("rule_sparse_non_increasing.gltf", &sparse([1, 1, 2], 2));
        with("absurd_count_no_view.gltf", &|d: &mut Value| {
            d["accessors"][0] = json!({"componentType": 5126, "count": 2_147_483_648u64, "type": "VEC3",
            "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0],
            "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 0}}});
        });
        cases
    };
    for (name, d) in cases {
        write_json(dir, name, &d);
    }
}

/// A valid 16 × 8 EXR whose header's `dataWindow` is patched to claim 2³⁰ × 2³⁰ pixels.
fn huge_exr() -> Vec<u8> {
    let mut b = small_exr();
    let key = b"dataWindow\0box2i\0";
    let at = b
        .windows(key.len())
        .position(|w| w == key)
        .expect("dataWindow attribute")
        + key.len()
        + 4;
    let max = (1i32 << 30) - 1;
    b[at + 8..at + 12].copy_from_slice(&max.to_le_bytes());
    b[at + 12..at + 16].copy_from_slice(&max.to_le_bytes());
    b
}

fn small_exr() -> Vec<u8> {
    exr_with(|x, y| (x as f32, y as f32, 1.0))
}

/// A valid 16 × 8 RGB float EXR with texel (x, y) = `f(x, y)`.
fn exr_with(f: impl Fn(usize, usize) -> (f32, f32, f32) + Sync) -> Vec<u8> {
    use exr::prelude::*;
    let tmp = std::env::temp_dir().join(format!("specula-corpus-{}.exr", std::process::id()));
    write_rgb_file(&tmp, 16, 8, f).expect("write exr");
    let bytes = std::fs::read(&tmp).expect("read exr");
    std::fs::remove_file(&tmp).ok();
    bytes
}

/// The first 200 bytes of a valid 16 × 8 RGB EXR (the header survives, the pixels do not).
fn truncated_exr() -> Vec<u8> {
    let bytes = small_exr();
    bytes[..bytes.len().min(400) - 60].to_vec()
}
