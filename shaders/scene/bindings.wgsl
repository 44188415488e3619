// The scene on the GPU: bind group 0, shared by every renderer that draws a packed scene.
// Rust: crates/gpu/src/pathtrace/gpu_scene.rs packs the buffers and declares these bindings
// (SCENE_BINDINGS; the test `bindings_match_naga_reflection` checks them against this file).

#import brdf/gpu_layout
#import scene/records

@group(0) @binding(0) var<uniform> scene_info: SceneInfo;
// GpuMaterial records as 17 rows each (scene/material_load.wgsl load_material).
@group(0) @binding(1) var<storage, read> materials: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read> material_ext: array<GpuMaterialTextures>;
// Normals (3 floats per vertex), then with textures UVs (2 floats, from 3 · vertex_count) and
// tangents (4 floats, from 5 · vertex_count). Positions are in `triangles`.
@group(0) @binding(3) var<storage, read> vertices: array<f32>;
// Bindings 4 (triangles) and 5 (nodes) are declared by scene/fetch.wgsl, which reads them with
// 64-bit words where the device has them (scene/fetch_narrow.wgsl otherwise).
@group(0) @binding(6) var<storage, read> lights: array<LightRecord>;
// Environment texels (3 floats each) then its sampling tables at the scene_info offsets.
@group(0) @binding(7) var<storage, read> env_data: array<f32>;
// Vertex attributes beyond the vertices buffer: with SCENE_COLORS, COLOR_0 (4 floats per vertex,
// linear RGBA) from 0; with SCENE_UV1, TEXCOORD_1 (2 floats per vertex) after them. The textures
// themselves are bind group 2 (scene/texture_bindings.wgsl).
@group(0) @binding(8) var<storage, read> vertex_extra: array<f32>;
