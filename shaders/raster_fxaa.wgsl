// The rasterizer's optional post-process anti-aliasing (RasterSettings::fxaa): FXAA in the
// form of Lottes's "FXAA 3.11 PC console" / the widely used FXAA-lite (Lottes 2009/2011, NVIDIA
// white paper "FXAA"), on the linear HDR image before the display pass, so the EXR, the PNG
// and the editor's view all see it.
//
// Per pixel, with ℓ(c) = √(Y/(1 + Y)), Y the Rec. 709 luminance (bounded, and ≈ gamma-2
// encoded as the display-space luma FXAA is tuned for; HDR highlights would swamp plain Y):
// 1. ℓ at the centre M and the four diagonal neighbours NW, NE, SW, SE; if
//    max − min < max(EDGE_MIN, EDGE_REL · max) the pixel is not on an edge and is copied.
// 2. The edge's tangent d = (−((NW + NE) − (SW + SE)), (NW + SW) − (NE + SE)), scaled so that
//    its smaller component is ≈ 1 texel (with the reduction (ΣNW..SE) · REDUCE_MUL / 4 ≥
//    REDUCE_MIN against noise) and clamped to ±SPAN_MAX texels.
// 3. A = ½ (S(p + d(⅓ − ½)) + S(p + d(⅔ − ½))), B = ½ A + ¼ (S(p − d/2) + S(p + d/2)) with S
//    bilinear; the result is B unless ℓ(B) leaves [min, max] of step 1 (it crossed another
//    edge), then A.
// The output is a convex combination of input texels (never brighter than the brightest, no
// negative value); flat regions are copied exactly, and alpha (the NaN guard's marker) is the
// centre's.

struct FxaaOut {
    @builtin(position) pos: vec4<f32>,
}

@group(0) @binding(0) var aliased: texture_2d<f32>;

const FXAA_EDGE_MIN: f32 = 1.0 / 32.0;
const FXAA_EDGE_REL: f32 = 1.0 / 8.0;
const FXAA_REDUCE_MIN: f32 = 1.0 / 128.0;
const FXAA_REDUCE_MUL: f32 = 1.0 / 8.0;
const FXAA_SPAN_MAX: f32 = 8.0;

@vertex
fn fxaa_vs(@builtin(vertex_index) i: u32) -> FxaaOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return FxaaOut(vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0));
}

fn fxaa_load(p: vec2<i32>) -> vec3<f32> {
    let size = vec2<i32>(textureDimensions(aliased));
    return textureLoad(aliased, clamp(p, vec2<i32>(0), size - 1), 0).rgb;
}

// Bilinear at x in pixel units (texel centres at integer + ½), clamped to the edge.
fn fxaa_sample(x: vec2<f32>) -> vec3<f32> {
    let f = x - 0.5;
    let i = vec2<i32>(floor(f));
    let t = f - floor(f);
    let a = mix(fxaa_load(i), fxaa_load(i + vec2<i32>(1, 0)), t.x);
    let b = mix(fxaa_load(i + vec2<i32>(0, 1)), fxaa_load(i + vec2<i32>(1, 1)), t.x);
    return mix(a, b, t.y);
}

fn fxaa_luma(c: vec3<f32>) -> f32 {
    let y = max(dot(c, vec3<f32>(0.2126, 0.7152, 0.0722)), 0.0);
    return sqrt(y / (1.0 + y));
}

@fragment
fn fxaa_fs(in: FxaaOut) -> @location(0) vec4<f32> {
    let p = vec2<i32>(in.pos.xy);
    let centre = textureLoad(aliased, p, 0);
    let m = centre.rgb;
    let lm = fxaa_luma(m);
    let nw = fxaa_luma(fxaa_load(p + vec2<i32>(-1, -1)));
    let ne = fxaa_luma(fxaa_load(p + vec2<i32>(1, -1)));
    let sw = fxaa_luma(fxaa_load(p + vec2<i32>(-1, 1)));
    let se = fxaa_luma(fxaa_load(p + vec2<i32>(1, 1)));
    let lo = min(lm, min(min(nw, ne), min(sw, se)));
    let hi = max(lm, max(max(nw, ne), max(sw, se)));
    // Flat, or the NaN guard's marker (alpha < 0, crates/gpu/src/raster/readback.rs): copied.
    if hi - lo < max(FXAA_EDGE_MIN, FXAA_EDGE_REL * hi) || centre.a < 0.0 {
        return centre;
    }
    var d = vec2<f32>(-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
    let reduce = max((nw + ne + sw + se) * (0.25 * FXAA_REDUCE_MUL), FXAA_REDUCE_MIN);
    let scale = 1.0 / (min(abs(d.x), abs(d.y)) + reduce);
    d = clamp(d * scale, vec2<f32>(-FXAA_SPAN_MAX), vec2<f32>(FXAA_SPAN_MAX));
    let x = in.pos.xy;
    let a = 0.5 * (fxaa_sample(x + d * (1.0 / 3.0 - 0.5)) + fxaa_sample(x + d * (2.0 / 3.0 - 0.5)));
    let b = 0.5 * a + 0.25 * (fxaa_sample(x - 0.5 * d) + fxaa_sample(x + 0.5 * d));
    let lb = fxaa_luma(b);
    if lb < lo || lb > hi {
        return vec4<f32>(a, centre.a);
    }
    return vec4<f32>(b, centre.a);
}
