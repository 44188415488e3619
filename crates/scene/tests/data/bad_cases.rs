//! What loading each file of the malformed-input corpus (`data/bad/`) must report: shared by
//! `tests/bad_input.rs` (library) and `crates/cli/tests/corpus_cli.rs` (the `specula` binary).

/// (file, substrings the message must contain).
pub const CASES: &[(&str, &[&str])] = &[
    ("truncated_json.gltf", &["invalid glTF", "JSON", "EOF"]),
    ("not_json.gltf", &["invalid glTF", "JSON"]),
    (
        "missing_buffer.gltf",
        &["buffer 0", "does_not_exist.bin", "cannot read"],
    ),
    (
        "short_buffer.gltf",
        &["buffer 0", "12 bytes", "byteLength is 44", "short"],
    ),
    (
        "accessor_out_of_bounds.gltf",
        &[
            "accessor 0 (POSITION)",
            "count 100",
            "36 bytes of bufferView 0",
        ],
    ),
    (
        "absurd_count.gltf",
        &["accessor 0 (POSITION)", "count 4000000000"],
    ),
    (
        "view_out_of_bounds.gltf",
        &[
            "accessor 0 (POSITION)",
            "bufferView 0",
            "exceeds buffer 0 of 44 bytes",
        ],
    ),
    (
        "index_out_of_range.gltf",
        &["mesh 0 primitive 0", "index 2 is 5", "only 3 vertices"],
    ),
    (
        "nan_position.gltf",
        &[
            "mesh 0 primitive 0",
            "vertex 1",
            "non-finite position",
            "NaN",
        ],
    ),
    (
        "inf_position.gltf",
        &[
            "mesh 0 primitive 0",
            "vertex 0",
            "non-finite position (inf, 0, 0)",
        ],
    ),
    (
        "indices_not_triangles.gltf",
        &["mesh 0 primitive 0", "2 indices", "not a multiple of 3"],
    ),
    (
        "wrong_position_type.gltf",
        &[
            "accessors[0].min",
            "VEC2 has 2 components",
            "ARRAY_LENGTH_NOT_IN_LIST",
        ],
    ),
    (
        "invalid_reference.gltf",
        &["invalid glTF", "validation", "attributes"],
    ),
    (
        "bad_material_extras.gltf",
        &[
            "material 0 \"glassy\"",
            "extras.brdf",
            "`bsdf`",
            "\"glass\"",
        ],
    ),
    (
        "bad_material_alpha.gltf",
        &[
            "material 0 \"rough\"",
            "extras.brdf",
            "`alpha`",
            "out of range",
        ],
    ),
    (
        "negative_emission.gltf",
        &[
            "materials[0].emissiveFactor[0]",
            "-1 is not in [0, 1]",
            "VALUE_NOT_IN_RANGE",
        ],
    ),
    ("node_cycle.gltf", &["node 0", "reached twice", "cycle"]),
    // 1e39 overflows the f32 of `translation`: with serde_json's float_roundtrip (workspace) the
    // JSON parse itself refuses it, naming the line and column.
    (
        "infinite_transform.gltf",
        &["number out of range", "line 63 column 13"],
    ),
    (
        "required_extension.gltf",
        &["unsupported glTF feature", "KHR_draco_mesh_compression"],
    ),
    ("corrupt_texture.gltf", &["image 0", "corrupt image"]),
    ("texture_0x0.gltf", &["image 0", "Invalid image dimensions"]),
    (
        "truncated_jpeg.gltf",
        &["image 0", "truncated JPEG", "end-of-image marker"],
    ),
    (
        "empty_texture.gltf",
        &["image 0", "unknown image format (expected PNG or JPEG)"],
    ),
    (
        "ktx2_texture.gltf",
        &["image 0", "unknown image format (expected PNG or JPEG)"],
    ),
    (
        "texture_65536x65536.gltf",
        &["texture texel count 4294967296 exceeds the limit of 67108864"],
    ),
    (
        "absurd_count_no_view.gltf",
        &[
            "accessor 0 (POSITION)",
            "count 2147483648 without a bufferView exceeds the limit",
        ],
    ),
    (
        "missing_environment.gltf",
        &[
            "extras.environment \"missing_sky.hdr\"",
            "missing_sky.hdr: cannot read",
        ],
    ),
    (
        "bad_base64.gltf",
        &["buffer 0", "invalid base64 character '*'"],
    ),
    (
        "glb_without_bin.glb",
        &["buffer 0", "BIN chunk", "has none"],
    ),
    ("glb_bad_length.glb", &["GLB", "header length"]),
    ("glb_version_1.glb", &["GLB", "version 1"]),
    ("glb_chunk_too_long.glb", &["GLB", "past the end"]),
    ("glb_header_only.glb", &["GLB", "truncated"]),
    (
        "corrupt_sky.hdr",
        &["environment map", "corrupt Radiance .hdr data"],
    ),
    (
        "huge_sky.hdr",
        &["environment texel count 9999800001 exceeds the limit"],
    ),
    (
        "not_an_image.hdr",
        &["environment map", "not a valid Radiance .hdr"],
    ),
    ("truncated.exr", &["environment map", "OpenEXR"]),
    (
        "empty.gltf",
        &["invalid glTF", "the file is empty (0 bytes)"],
    ),
    (
        "empty.glb",
        &["invalid glTF", "the file is empty (0 bytes)"],
    ),
    (
        "empty.hdr",
        &["environment map", "the file is empty (0 bytes)"],
    ),
    (
        "empty.exr",
        &["environment map", "the file is empty (0 bytes)"],
    ),
    (
        "huge_header.exr",
        &["environment map", "OpenEXR", "data window"],
    ),
    ("nan_sky.exr", &["texel (3, 2) is not finite", "NaN"]),
    (
        "rule_alpha_cutoff.gltf",
        &["materials[0].alphaCutoff", "VALUE_NOT_IN_RANGE"],
    ),
    (
        "rule_base_color_factor.gltf",
        &[
            "materials[0].pbrMetallicRoughness.baseColorFactor[0]",
            "1.5 is not in [0, 1]",
            "VALUE_NOT_IN_RANGE",
        ],
    ),
    (
        "rule_byte_stride.gltf",
        &[
            "bufferViews[0].byteStride",
            "BUFFER_VIEW_INVALID_BYTE_STRIDE",
        ],
    ),
    (
        "rule_camera_znear.gltf",
        &["cameras[0].perspective.znear", "must be > 0"],
    ),
    (
        "rule_emissive_factor.gltf",
        &["materials[0].emissiveFactor[0]", "4 is not in [0, 1]"],
    ),
    (
        "rule_emissive_strength.gltf",
        &[
            "materials[0].extensions.KHR_materials_emissive_strength.emissiveStrength",
            "VALUE_NOT_IN_RANGE",
        ],
    ),
    (
        "rule_float_normalized.gltf",
        &["accessors[0].normalized", "ACCESSOR_NORMALIZED_INVALID"],
    ),
    (
        "rule_indices_float.gltf",
        &[
            "meshes[0].primitives[0].indices",
            "SCALAR FLOAT",
            "MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT",
        ],
    ),
    (
        "rule_ior.gltf",
        &[
            "materials[0].extensions.KHR_materials_ior.ior",
            "must be 0 or ≥ 1",
        ],
    ),
    (
        "rule_light_intensity.gltf",
        &[
            "extensions.KHR_lights_punctual.lights[0].intensity",
            "VALUE_NOT_IN_RANGE",
        ],
    ),
    ("rule_matrix_and_trs.gltf", &["nodes[0]", "NODE_MATRIX_TRS"]),
    (
        "rule_metallic_factor.gltf",
        &[
            "materials[0].pbrMetallicRoughness.metallicFactor",
            "2 is not in [0, 1]",
        ],
    ),
    (
        "rule_missing_texcoord.gltf",
        &[
            "meshes[0].primitives[0]",
            "baseColorTexture samples TEXCOORD_1",
            "MESH_PRIMITIVE_TOO_FEW_TEXCOORDS",
        ],
    ),
    (
        "rule_mode.gltf",
        &["meshes[0].primitives[0].mode", "VALUE_NOT_IN_LIST"],
    ),
    (
        "rule_normal_ubyte.gltf",
        &[
            "meshes[0].primitives[0].attributes.NORMAL",
            "VEC3 UNSIGNED_BYTE normalized",
            "MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT",
        ],
    ),
    (
        "rule_normal_zero.gltf",
        &[
            "accessor 2 (NORMAL)",
            "element 0 is (0, 0, 0)",
            "length 0",
            "ACCESSOR_NON_UNIT",
        ],
    ),
    (
        "rule_offset_alignment.gltf",
        &["accessors[0].byteOffset", "ACCESSOR_OFFSET_ALIGNMENT"],
    ),
    (
        "rule_position_max_mismatch.gltf",
        &[
            "accessor 0 (POSITION)",
            "element 1 component 0",
            "ACCESSOR_MAX_MISMATCH",
        ],
    ),
    (
        "rule_position_short.gltf",
        &[
            "meshes[0].primitives[0].attributes.POSITION",
            "only with KHR_mesh_quantization",
            "MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT",
        ],
    ),
    (
        "rule_position_without_bounds.gltf",
        &[
            "attributes.POSITION",
            "MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS",
        ],
    ),
    (
        "rule_primitive_restart.gltf",
        &[
            "accessor 1 (indices)",
            "65535",
            "ACCESSOR_INDEX_PRIMITIVE_RESTART",
        ],
    ),
    (
        "rule_roughness_factor.gltf",
        &["materials[0].pbrMetallicRoughness.roughnessFactor", "-0.25"],
    ),
    (
        "rule_sampler_wrap.gltf",
        &["samplers[0].wrapS", "1234", "VALUE_NOT_IN_LIST"],
    ),
    (
        "rule_sparse_index_out_of_range.gltf",
        &[
            "accessor 0 (POSITION)",
            "sparse index 0 is 7",
            "ACCESSOR_SPARSE_INDEX_OOB",
        ],
    ),
    (
        "rule_sparse_non_increasing.gltf",
        &[
            "accessor 0 (POSITION)",
            "ACCESSOR_SPARSE_INDICES_NON_INCREASING",
        ],
    ),
    (
        "rule_transmission_factor.gltf",
        &[
            "materials[0].extensions.KHR_materials_transmission.transmissionFactor",
            "VALUE_NOT_IN_RANGE",
        ],
    ),
    (
        "rule_unequal_count.gltf",
        &[
            "meshes[0].primitives[0].attributes",
            "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT",
        ],
    ),
    (
        "rule_weights_count.gltf",
        &["meshes[0].weights", "MESH_INVALID_WEIGHTS_COUNT"],
    ),
    (
        "sky.png",
        &["environment map", "unsupported extension \"png\""],
    ),
];
