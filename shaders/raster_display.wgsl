// Display pass of the rasterizer: the resolved linear HDR image → exposure → the filmic curve
// (shaders/common/tonemap.wgsl, the twin of crates/lighting tonemap.rs) → sRGB, into the
// caller's texture. `encode_srgb` is 0 when the target format is *Srgb (the hardware encodes).

#import common/tonemap

struct Display {
    exposure_scale: f32,
    tonemap: u32,
    encode_srgb: u32,
    pad: u32,
}

@group(0) @binding(0) var hdr: texture_2d<f32>;
@group(0) @binding(1) var<uniform> display: Display;

@vertex
fn display_vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn display_fs(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(hdr, vec2<i32>(pos.xy), 0).rgb * display.exposure_scale;
    var t = tonemap_apply(display.tonemap, c);
    if display.encode_srgb != 0u {
        t = srgb_encode(t);
    }
    return vec4<f32>(t, 1.0);
}
