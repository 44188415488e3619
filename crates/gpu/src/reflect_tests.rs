//! The Rust definitions checked against the composed WGSL as naga reflects it: every shared
//! enum tag and flag (defined once in Rust, `#[repr(u32)]`), and every GPU record's size and
//! field offsets. A WGSL constant or struct field that drifts from its Rust owner fails here.

use crate::shader::{CONFORMANCE, ComposedShader, PATHTRACE, PATHTRACE_NARROW, validate};
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::masking::Masking;
use specula_brdf::material::BsdfKind;
use specula_brdf::microfacet::{DistributionKind, LambdaMode, SamplingMode};
use std::collections::HashMap;

/// Every module-scope `const NAME: u32` of a composed shader, by name.
fn u32_constants(module: &naga::Module) -> HashMap<String, u32> {
    module
        .constants
        .iter()
        .filter_map(|(_, c)| {
            let name = c.name.clone()?;
            match module.global_expressions[c.init] {
                naga::Expression::Literal(naga::Literal::U32(v)) => Some((name, v)),
                _ => None,
            }
        })
        .collect()
}

/// (size, [(member name, offset)]) of the WGSL struct `name`.
fn struct_layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"))
        .1;
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect(),
        ),
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

fn module(shader: &ComposedShader) -> naga::Module {
    validate(shader).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn enum_tags_match_wgsl_constants() {
    use specula_brdf::bsdf::{BSDF_TRANSMISSION, BSDF_TWO_SIDED};
    use specula_brdf::gpu_layout::{MATERIAL_FLAG_DOUBLE_SIDED, MATERIAL_FLAG_TEXTURED_BSDF};
    use specula_brdf::{FLAG_DELTA, FLAG_REFLECTION, FLAG_TRANSMISSION};
    let mut expected: Vec<(String, u32)> = Vec::new();
    let mut tags = |prefix: &str, names: &[&str], values: Vec<u32>| {
        assert_eq!(
            names.len(),
            values.len(),
            "{prefix}: one WGSL name per Rust value"
        );
        for (n, v) in names.iter().zip(values) {
            expected.push((format!("{prefix}{n}"), v));
        }
    };
    tags(
        "KIND_",
        &[
            "DIFFUSE",
            "OREN_NAYAR",
            "CONDUCTOR",
            "DIELECTRIC",
            "PLASTIC",
        ],
        BsdfKind::ALL.iter().map(|k| k.tag()).collect(),
    );
    tags(
        "DIST_",
        &["BECKMANN", "GGX", "BLINN"],
        DistributionKind::ALL.iter().map(|k| k.tag()).collect(),
    );
    tags(
        "MASKING_",
        &["SMITH_CORRELATED", "SMITH_SEPARABLE", "V_CAVITY"],
        Masking::ALL.iter().map(|k| k.tag()).collect(),
    );
    tags(
        "FRESNEL_",
        &["EXACT", "SCHLICK", "NONE"],
        FresnelMode::ALL.iter().map(|k| k.tag()).collect(),
    );
    tags(
        "LAMBDA_",
        &["EXACT", "WALTER"],
        LambdaMode::ALL.iter().map(|k| k.tag()).collect(),
    );
    tags(
        "SAMPLING_",
        &["VISIBLE", "FULL"],
        SamplingMode::ALL.iter().map(|k| k.tag()).collect(),
    );
    tags(
        "FLAG_",
        &["REFLECTION", "TRANSMISSION", "DELTA"],
        vec![FLAG_REFLECTION, FLAG_TRANSMISSION, FLAG_DELTA],
    );
    tags(
        "BSDF_",
        &["TWO_SIDED", "TRANSMISSION"],
        vec![BSDF_TWO_SIDED, BSDF_TRANSMISSION],
    );
    tags(
        "MATERIAL_FLAG_",
        &["TEXTURED_BSDF", "DOUBLE_SIDED"],
        vec![MATERIAL_FLAG_TEXTURED_BSDF, MATERIAL_FLAG_DOUBLE_SIDED],
    );
    {
        use crate::pathtrace::gpu_scene as g;
        expected.extend(
            [
                ("NO_TEXTURE", specula_brdf::gpu_layout::NO_TEXTURE),
                ("DYNAMIC", crate::shader::DYNAMIC),
                (
                    "ENERGY_NODES",
                    specula_brdf::multiscatter::ENERGY_NODES as u32,
                ),
                ("ENV_NONE", g::ENV_NONE),
                ("ENV_CONSTANT", g::ENV_CONSTANT),
                ("ENV_MAP", g::ENV_MAP),
                ("SCENE_TEXTURES", g::FLAG_TEXTURES),
                ("SCENE_TANGENTS", g::FLAG_TANGENTS),
                ("SCENE_COLORS", g::FLAG_COLORS),
                ("SCENE_UV1", g::FLAG_UV1),
                ("SLOT_BASE_COLOR", 0),
                ("SLOT_METALLIC_ROUGHNESS", 1),
                ("SLOT_NORMAL", 2),
                ("SLOT_EMISSIVE", 3),
                ("TEXTURE_SRGB", g::TEXTURE_SRGB),
                ("TEXTURE_F32", g::TEXTURE_F32),
                ("PT_FLAG_NO_NEE", g::PT_FLAG_NO_NEE),
                ("PT_FLAG_INDEPENDENT", g::PT_FLAG_INDEPENDENT),
                ("PT_FLAG_LIGHT_ONLY", g::PT_FLAG_LIGHT_ONLY),
                ("PT_STACK", g::MAX_BVH_DEPTH as u32 + 2),
                ("PT_LEAF_REF", crate::pathtrace::bvh_pack::LEAF_REF),
                ("PT_LEAF_FIRST_BITS", crate::pathtrace::bvh_pack::FIRST_BITS),
                (
                    "PT_LEAF_COUNT_MASK",
                    crate::pathtrace::bvh_pack::MAX_LEAF_REF_COUNT - 1,
                ),
            ]
            .map(|(n, v)| (n.to_string(), v)),
        );
    }
    let shared_prefixes = [
        "KIND_",
        "DIST_",
        "MASKING_",
        "FRESNEL_",
        "LAMBDA_",
        "SAMPLING_",
        "FLAG_",
        "BSDF_",
        "MATERIAL_FLAG_",
    ];
    let mut checked = 0;
    for shader in [PATHTRACE, PATHTRACE_NARROW, CONFORMANCE] {
        let consts = u32_constants(&module(&shader));
        for (name, value) in &expected {
            let Some(&wgsl) = consts.get(name) else {
                // The conformance kernel does not import the scene modules.
                assert!(
                    shader.name == CONFORMANCE.name,
                    "{}: no WGSL const {name}",
                    shader.name
                );
                continue;
            };
            assert_eq!(wgsl, *value, "{}: WGSL {name} vs Rust", shader.name);
            checked += 1;
        }
        // Every WGSL tag of a shared family is one the Rust side defines.
        for name in consts.keys() {
            if shared_prefixes.iter().any(|p| name.starts_with(p)) {
                assert!(
                    expected.iter().any(|(n, _)| n == name),
                    "{}: WGSL const {name} has no Rust owner in this test",
                    shader.name
                );
            }
        }
    }
    assert!(checked > expected.len(), "{checked} checks");
}

/// Size and offsets of a Rust `#[repr(C)]` struct, for the listed fields (all of them).
macro_rules! rust_layout {
    ($t:ty, [$($f:ident),+ $(,)?]) => {
        (
            std::mem::size_of::<$t>() as u32,
            vec![$((stringify!($f).trim_start_matches('_').to_string(), std::mem::offset_of!($t, $f) as u32)),+],
        )
    };
}

/// A record's size and its (field name, offset) list.
type Layout = (u32, Vec<(String, u32)>);

#[test]
fn records_match_naga_layout() {
    use crate::kernel::{GpuResult, Params as ConformanceParams, Record};
    use crate::pathtrace::bvh_pack::GpuBvhNode;
    use crate::pathtrace::gpu_scene::{LightRecord, Params, SceneInfo, TextureHeader};
    use specula_brdf::gpu_layout::{GpuMaterial, GpuMaterialTextures};
    let pt = module(&PATHTRACE);
    let cf = module(&CONFORMANCE);
    let cases: Vec<(&naga::Module, &str, Layout)> = vec![
        (
            &pt,
            "GpuMaterial",
            rust_layout!(
                GpuMaterial,
                [
                    kind,
                    distribution,
                    masking,
                    fresnel,
                    lambda_mode,
                    sampling,
                    multiscatter,
                    pad0,
                    alpha_x,
                    alpha_y,
                    eta,
                    sigma,
                    reflectance,
                    e_avg,
                    cond_eta,
                    pad1,
                    cond_k,
                    pad2,
                    f0,
                    pad3,
                    fms,
                    pad4,
                    scale,
                    pad5,
                    energy
                ]
            ),
        ),
        (
            &pt,
            "GpuMaterialTextures",
            rust_layout!(
                GpuMaterialTextures,
                [
                    base_color_factor,
                    emission,
                    normal_scale,
                    metallic_factor,
                    roughness_factor,
                    flags,
                    base_color_texture,
                    metallic_roughness_texture,
                    normal_texture,
                    emissive_texture,
                    _pad
                ]
            ),
        ),
        (
            &pt,
            "SceneInfo",
            rust_layout!(
                SceneInfo,
                [
                    env_const,
                    p_env,
                    env_kind,
                    env_width,
                    env_height,
                    emitter_count,
                    off_func,
                    off_cond,
                    off_row,
                    off_marg,
                    env_integral,
                    triangle_count,
                    vertex_count,
                    texture_count,
                    flags,
                    off_guide_marg,
                    off_guide_cond,
                    env_guide_bits,
                    bvh_lo,
                    bvh_root,
                    bvh_step,
                    pad4
                ]
            ),
        ),
        (
            &pt,
            "Params",
            rust_layout!(
                Params,
                [
                    width,
                    height,
                    tile_y0,
                    tile_rows,
                    sample0,
                    samples,
                    seed,
                    max_depth,
                    cam_pos,
                    tan_half_fov,
                    cam_forward,
                    aspect,
                    cam_right,
                    flags,
                    cam_up,
                    rr_depth,
                    group_stride,
                    pad0
                ]
            ),
        ),
        (
            &pt,
            "LightRecord",
            rust_layout!(LightRecord, [triangle, pmf, alias_prob, alias_index]),
        ),
        (
            &pt,
            "TextureHeader",
            rust_layout!(TextureHeader, [offset, width, height, flags]),
        ),
        (
            &pt,
            "TextureInfo",
            rust_layout!(
                crate::textures::TextureInfo,
                [texture_count, flags, pad0, pad1]
            ),
        ),
        (
            &pt,
            "TextureSlot",
            rust_layout!(crate::textures::TextureSlot, [row0, tex_coord, row1, pad]),
        ),
        (&pt, "GpuBvhNode", rust_layout!(GpuBvhNode, [head, tail])),
        (
            &cf,
            "Record",
            rust_layout!(Record, [wo, material, wi, uc, u, pad]),
        ),
        (
            &cf,
            "ResultRecord",
            rust_layout!(
                GpuResult,
                [f, pdf, s_wi, s_pdf, s_f, s_flags, s_weight, s_valid]
            ),
        ),
        (
            &cf,
            "Params",
            rust_layout!(ConformanceParams, [count, row_stride, pad]),
        ),
    ];
    for (m, name, (rust_size, rust_fields)) in cases {
        let (size, members) = struct_layout(m, name);
        assert_eq!(
            size, rust_size,
            "{name}: size WGSL {size} vs Rust {rust_size}"
        );
        assert_eq!(members, rust_fields, "{name}: (field, offset) WGSL vs Rust");
    }
}

/// `shaders/scene/material_load.wgsl` reads a GpuMaterial as 17 rows of four words; the row and
/// word it takes each field from must be the field's offset in the record (the record's layout
/// itself is checked against naga by `records_match_naga_layout`).
#[test]
fn material_rows_are_the_record_layout() {
    use specula_brdf::gpu_layout::GpuMaterial;
    use std::mem::{offset_of, size_of};
    assert_eq!(size_of::<GpuMaterial>(), 17 * 16, "MATERIAL_ROWS = 17");
    let at = |row: usize, word: usize| 16 * row + 4 * word;
    assert_eq!(offset_of!(GpuMaterial, kind), at(0, 0));
    assert_eq!(offset_of!(GpuMaterial, distribution), at(0, 1));
    assert_eq!(offset_of!(GpuMaterial, masking), at(0, 2));
    assert_eq!(offset_of!(GpuMaterial, fresnel), at(0, 3));
    assert_eq!(offset_of!(GpuMaterial, lambda_mode), at(1, 0));
    assert_eq!(offset_of!(GpuMaterial, sampling), at(1, 1));
    assert_eq!(offset_of!(GpuMaterial, multiscatter), at(1, 2));
    assert_eq!(offset_of!(GpuMaterial, alpha_x), at(2, 0));
    assert_eq!(offset_of!(GpuMaterial, alpha_y), at(2, 1));
    assert_eq!(offset_of!(GpuMaterial, eta), at(2, 2));
    assert_eq!(offset_of!(GpuMaterial, sigma), at(2, 3));
    assert_eq!(offset_of!(GpuMaterial, reflectance), at(3, 0));
    assert_eq!(offset_of!(GpuMaterial, e_avg), at(3, 3));
    assert_eq!(offset_of!(GpuMaterial, cond_eta), at(4, 0));
    assert_eq!(offset_of!(GpuMaterial, cond_k), at(5, 0));
    assert_eq!(offset_of!(GpuMaterial, f0), at(6, 0));
    assert_eq!(offset_of!(GpuMaterial, fms), at(7, 0));
    assert_eq!(offset_of!(GpuMaterial, scale), at(8, 0));
    assert_eq!(offset_of!(GpuMaterial, energy), at(9, 0));
    let text = crate::shader::PATHTRACE.text;
    assert!(text.contains("const MATERIAL_ROWS: u32 = 17u;"));
    for (row, field) in [
        (4, "cond_eta"),
        (5, "cond_k"),
        (6, "f0"),
        (7, "fms"),
        (8, "scale"),
    ] {
        let line = format!("m.{field} = bitcast<vec3<f32>>(materials[base + {row}u].xyz);");
        assert!(
            text.contains(&line),
            "material_load reads {field} from row {row}"
        );
    }
}
