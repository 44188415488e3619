// Shadow-map depth pass of the rasterizer: positions only, one layer's light view-projection
// (crates/gpu/src/raster/shadow.rs builds the matrices: 90° faces for point lights, the outer
// cone for spots, an orthographic box around the scene for directional lights).

@group(0) @binding(0) var<uniform> light_view_proj: mat4x4<f32>;

@vertex
fn shadow_vs(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return light_view_proj * vec4<f32>(position, 1.0);
}
