// The GPU records of a material. Twin: crates/brdf/src/gpu_layout.rs (GpuMaterial,
// GpuMaterialTextures); the test `records_match_naga_layout` in crates/gpu checks every field
// offset and size of both structs against this file.

// The packed material (272 bytes).
struct GpuMaterial {
    kind: u32,
    distribution: u32,
    masking: u32,
    fresnel: u32,
    lambda_mode: u32,
    sampling: u32,
    multiscatter: u32,
    pad0: u32,
    alpha_x: f32,
    alpha_y: f32,
    eta: f32,
    sigma: f32,
    reflectance: vec3<f32>,
    e_avg: f32,
    cond_eta: vec3<f32>,
    pad1: f32,
    cond_k: vec3<f32>,
    pad2: f32,
    f0: vec3<f32>,
    pad3: f32,
    fms: vec3<f32>,
    pad4: f32,
    scale: vec3<f32>,
    pad5: f32,
    energy: array<f32, 32>,
}

// The per-material record beside the packed BSDF (64 bytes): glTF factors, emission and
// texture slots (NO_TEXTURE when absent).
struct GpuMaterialTextures {
    base_color_factor: vec4<f32>,
    emission: vec3<f32>,
    normal_scale: f32,
    metallic_factor: f32,
    roughness_factor: f32,
    flags: u32,
    base_color_texture: u32,
    metallic_roughness_texture: u32,
    normal_texture: u32,
    emissive_texture: u32,
    pad: u32,
}

// GpuMaterialTextures slot of an absent texture.
const NO_TEXTURE: u32 = 0xffffffffu;
// GpuMaterialTextures.flags: textures modulate the BSDF parameters (glTF-mapped materials).
const MATERIAL_FLAG_TEXTURED_BSDF: u32 = 1u;
// GpuMaterialTextures.flags: the glTF material is double-sided (informative).
const MATERIAL_FLAG_DOUBLE_SIDED: u32 = 2u;
