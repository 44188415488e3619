// Display pass of the rasterizer: the resolved linear HDR image → exposure → the filmic curve
// (shaders/common/tonemap.wgsl, the twin of crates/lighting tonemap.rs) → sRGB, into the
// caller's texture. `encode_srgb` is 0 when the target format is *Srgb (the hardware encodes).
// When the HDR image is smaller than the target (RasterSettings::render_scale < 1) it is
// scaled up bilinearly (texel centres at (i + 0.5) · target/source, edges clamped); at the
// same size each pixel reads its own texel. With `linear` set the pass only scales: the linear
// radiance and the main pass's alpha (the NaN guard's code; the smallest of the four taps)
// into an Rgba16Float target (Rasterizer::render_hdr at a render scale below 1).

#import common/tonemap

struct Display {
    exposure_scale: f32,
    tonemap: u32,
    encode_srgb: u32,
    linear: u32,
    // The target's size in pixels (crates/gpu/src/raster/renderer.rs render_to).
    target_size: vec2<u32>,
    pad2: vec2<u32>,
}

@group(0) @binding(0) var hdr: texture_2d<f32>;
@group(0) @binding(1) var<uniform> display: Display;

@vertex
fn display_vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// The linear radiance at target pixel position `p` (pixel centre at integer + 0.5).
fn hdr_at(p: vec2<f32>) -> vec4<f32> {
    let size = textureDimensions(hdr);
    if all(size == display.target_size) {
        return textureLoad(hdr, vec2<i32>(p), 0);
    }
    let src = vec2<f32>(size);
    let x = p * src / vec2<f32>(max(display.target_size, vec2<u32>(1u))) - 0.5;
    let f = floor(x);
    let t = x - f;
    let hi = vec2<i32>(size) - 1;
    let i0 = clamp(vec2<i32>(f), vec2<i32>(0), hi);
    let i1 = clamp(vec2<i32>(f) + 1, vec2<i32>(0), hi);
    let c00 = textureLoad(hdr, i0, 0);
    let c10 = textureLoad(hdr, vec2<i32>(i1.x, i0.y), 0);
    let c01 = textureLoad(hdr, vec2<i32>(i0.x, i1.y), 0);
    let c11 = textureLoad(hdr, i1, 0);
    let rgb = mix(mix(c00.rgb, c10.rgb, t.x), mix(c01.rgb, c11.rgb, t.x), t.y);
    return vec4<f32>(rgb, min(min(c00.a, c10.a), min(c01.a, c11.a)));
}

@fragment
fn display_fs(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let h = hdr_at(pos.xy);
    if display.linear != 0u {
        return h;
    }
    let c = h.rgb * display.exposure_scale;
    var t = tonemap_apply(display.tonemap, c);
    if display.encode_srgb != 0u {
        t = srgb_encode(t);
    }
    return vec4<f32>(t, 1.0);
}
