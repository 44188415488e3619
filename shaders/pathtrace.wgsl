// Megakernel path tracer: one invocation per pixel of a tile, looping over a batch of samples
// and, per sample, over the path's segments. Composed after the BSDF library (shaders/brdf/*.wgsl)
// by crates/gpu/src/shader.rs; driven by crates/gpu/src/pathtrace/.
//
// Keep Params, MaterialTextures, BvhNode and LightRecord in sync with
// crates/gpu/src/pathtrace/gpu_scene.rs (the Rust tests pin the layouts).
//
// ## Estimator (Veach 1997, ch. 9; pbrt-v4 PathIntegrator)
// Unidirectional path tracing. At every non-delta vertex, next-event estimation picks the
// environment with probability p_env, else an emissive triangle by the scene's power alias table
// and a point uniformly by area on it; the light sample and the BSDF sample are combined with
// the power heuristic (β = 2). Light pdfs are in solid angle: p_tri · pmf / A · d² / cos θ_l for
// a triangle, p_env · pdf_ω for the environment. Delta BSDF samples take no NEE and weight 1 on
// the emitter they hit. `PT_FLAG_NO_NEE` disables NEE: pure BSDF sampling, every emitter hit
// weighted 1 (the reference estimator of the MIS test).
//
// ## Depth
// `max_depth` counts path segments (Mitsuba 3's max_depth): 1 = emitters seen directly,
// 2 = direct lighting. Russian roulette starts after `rr_depth` segments with survival
// probability min(max component of the throughput, 0.95).
//
// ## Shading frame and light leaks
// ng is the winding normal (p1 − p0) × (p2 − p0), turned to the side of the interpolated
// normal ns. Reflection-only models are two-sided: both normals are flipped to face wo. The
// dielectric keeps its orientation (wo.z < 0 means inside). A direction whose geometric side
// (sign of wi·ng against wo·ng) disagrees with its shading-frame side (reflection vs
// transmission) carries no light: sampled directions are rejected, NEE contributes zero.
//
// ## Determinism
// Random numbers are a counter-based hash, pcg4d (Jarzynski & Olano 2020, "Hash Functions for
// GPU Rendering", JCGT 9(3)) of (pixel x, pixel y, sample index, seed ⊕ dimension), so a
// sample's value depends on nothing but its coordinates; each invocation adds its samples to
// the pixel's accumulator in sample order, so the sum does not depend on how samples are
// batched into dispatches.
//
// ## Textures (crates/gpu/src/pathtrace/gpu_scene.rs packs them; PT_FLAG_TEXTURES)
// Nearest-texel lookups with the glTF sampler's wrap mode, UV = barycentric interpolation of
// TEXCOORD_0, sRGB texels decoded per texel. For glTF-mapped materials
// (MATERIAL_FLAG_TEXTURED_BSDF) baseColor multiplies the reflectance (Lambert / plastic base)
// and the Schlick F0, and metallicRoughness G multiplies the perceptual roughness (α · G²,
// kept ≥ MIN_ALPHA for a rough lobe). The precomputed energy tables (plastic E(μ), conductor
// multiscatter) stay those of the factor values. The emissive texture multiplies emission for
// hits and light samples (the light-selection power already uses its mean). The tangent-space
// normal map (xy · scale) perturbs the shading normal when the scene has tangents; a perturbed
// normal below the geometric one is ignored. Scenes without textures take none of these paths.

struct Params {
    width: u32,
    height: u32,
    tile_y0: u32,
    tile_rows: u32,
    sample0: u32,
    samples: u32,
    seed: u32,
    max_depth: u32,
    cam_pos: vec3<f32>,
    tan_half_fov: f32,
    cam_forward: vec3<f32>,
    aspect: f32,
    cam_right: vec3<f32>,
    flags: u32,
    cam_up: vec3<f32>,
    rr_depth: u32,
    env_const: vec3<f32>,
    p_env: f32,
    env_kind: u32,
    env_width: u32,
    env_height: u32,
    emitter_count: u32,
    off_func: u32,
    off_cond: u32,
    off_row: u32,
    off_marg: u32,
    env_integral: f32,
    triangle_count: u32,
    vertex_count: u32,
    texture_count: u32,
}

// Scene material record beside the packed BSDF (crates/scene GpuMaterialTextures, 64 bytes).
struct MaterialTextures {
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

// crates/scene BvhNode (32 bytes): count == 0 marks an interior node whose children are
// left_or_first and left_or_first + 1; a leaf holds triangles left_or_first .. + count.
struct BvhNode {
    min: vec3<f32>,
    left_or_first: u32,
    max: vec3<f32>,
    count: u32,
}

// One emissive triangle with its alias slot (crates/scene Emitter + AliasSlot).
struct LightRecord {
    triangle: u32,
    pmf: f32,
    alias_prob: f32,
    alias_index: u32,
}

const PT_FLAG_NO_NEE: u32 = 1u;
const PT_FLAG_TEXTURES: u32 = 2u;
const PT_FLAG_TANGENTS: u32 = 4u;
const PT_NO_TEXTURE: u32 = 0xffffffffu;
const PT_TEX_SRGB: u32 = 1u;
const PT_TEX_F32: u32 = 2u;
const PT_MATERIAL_TEXTURED_BSDF: u32 = 1u;

// Bit k set: the scene has materials of BSDF kind k (KIND_* of bsdf.wgsl). Set per scene by the
// host so that the driver folds away the models the scene does not use: lavapipe executes both
// sides of every divergent branch (predication), so an unused model still costs its full
// evaluation at every vertex unless it is compiled out.
override PT_KINDS: u32 = 0x1fu;
const ENV_NONE: u32 = 0u;
const ENV_CONSTANT: u32 = 1u;
const ENV_MAP: u32 = 2u;
const PT_STACK: u32 = 64u;
const PT_INF: f32 = 3.0e38;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> materials: array<GpuMaterial>;
@group(0) @binding(2) var<storage, read> material_ext: array<MaterialTextures>;
// Positions (3 floats per vertex) then normals (3 floats per vertex, from 3 · vertex_count).
@group(0) @binding(3) var<storage, read> vertices: array<f32>;
// (i0, i1, i2, material id) per triangle, in BVH leaf order.
@group(0) @binding(4) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(5) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(6) var<storage, read> lights: array<LightRecord>;
// Environment texels (3 floats each) then its sampling tables at the params offsets.
@group(0) @binding(7) var<storage, read> env_data: array<f32>;
// Per pixel: Σ rgb over samples, Σ luminance².
@group(0) @binding(8) var<storage, read_write> accum: array<vec4<f32>>;
// Per texture (offset, width, height, flags) then the texels: one packed RGBA8 word or four f32
// bit patterns each.
@group(0) @binding(9) var<storage, read> textures: array<u32>;

// ---- random numbers ----

fn pcg4d(v_in: vec4<u32>) -> vec4<u32> {
    var v = v_in * 1664525u + 1013904223u;
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    v = v ^ (v >> vec4<u32>(16u));
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    return v;
}

struct Rng {
    key: vec4<u32>,
    dim: u32,
}

// Four uniforms in [0, 1) for the next dimension.
fn rng_next4(rng: ptr<function, Rng>) -> vec4<f32> {
    let k = (*rng).key;
    let h = pcg4d(vec4<u32>(k.x, k.y, k.z, k.w ^ ((*rng).dim * 0x9e3779b9u)));
    (*rng).dim += 1u;
    return vec4<f32>(h >> vec4<u32>(8u)) * (1.0 / 16777216.0);
}

// ---- geometry ----

fn vertex_position(i: u32) -> vec3<f32> {
    return vec3<f32>(vertices[3u * i], vertices[3u * i + 1u], vertices[3u * i + 2u]);
}

fn vertex_normal(i: u32) -> vec3<f32> {
    let b = 3u * params.vertex_count + 3u * i;
    return vec3<f32>(vertices[b], vertices[b + 1u], vertices[b + 2u]);
}

fn vertex_uv(i: u32) -> vec2<f32> {
    let b = 6u * params.vertex_count + 2u * i;
    return vec2<f32>(vertices[b], vertices[b + 1u]);
}

fn vertex_tangent(i: u32) -> vec4<f32> {
    let b = 8u * params.vertex_count + 4u * i;
    return vec4<f32>(vertices[b], vertices[b + 1u], vertices[b + 2u], vertices[b + 3u]);
}

// ---- textures ----

fn textures_on() -> bool {
    return (params.flags & PT_FLAG_TEXTURES) != 0u;
}

fn srgb_decode(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}

// Texel index along one axis of n texels (mode 0 repeat, 1 clamp to edge, 2 mirrored repeat).
fn wrap_texel(x: f32, n: u32, mode: u32) -> u32 {
    var f = x - floor(x);
    if mode == 1u {
        f = clamp(x, 0.0, 1.0);
    } else if mode == 2u {
        let t = x - 2.0 * floor(0.5 * x);
        f = select(t, 2.0 - t, t >= 1.0);
    }
    let i = i32(floor(f * f32(n)));
    return u32(clamp(i, 0, i32(n) - 1));
}

// Linear RGBA of texture id at uv (nearest texel); 1 when absent or skipped.
fn texture_sample(id: u32, uv: vec2<f32>) -> vec4<f32> {
    if id >= params.texture_count {
        return vec4<f32>(1.0);
    }
    let off = textures[4u * id];
    let w = textures[4u * id + 1u];
    let h = textures[4u * id + 2u];
    let flags = textures[4u * id + 3u];
    if w == 0u || h == 0u {
        return vec4<f32>(1.0);
    }
    let k = wrap_texel(uv.y, h, (flags >> 10u) & 3u) * w + wrap_texel(uv.x, w, (flags >> 8u) & 3u);
    var c: vec4<f32>;
    if (flags & PT_TEX_F32) != 0u {
        let b = off + 4u * k;
        c = bitcast<vec4<f32>>(vec4<u32>(textures[b], textures[b + 1u], textures[b + 2u], textures[b + 3u]));
    } else {
        c = unpack4x8unorm(textures[off + k]);
    }
    if (flags & PT_TEX_SRGB) != 0u {
        c = vec4<f32>(srgb_decode(c.rgb), c.a);
    }
    return c;
}

// UV at barycentrics (b1, b2) of triangle tri.
fn triangle_uv(tri: vec4<u32>, b1: f32, b2: f32) -> vec2<f32> {
    return (1.0 - b1 - b2) * vertex_uv(tri.x) + b1 * vertex_uv(tri.y) + b2 * vertex_uv(tri.z);
}

// Emission of material m at uv (textures on).
fn textured_emission(m: u32, uv: vec2<f32>) -> vec3<f32> {
    let ext = material_ext[m];
    var le = ext.emission;
    if ext.emissive_texture != PT_NO_TEXTURE && max3(le) > 0.0 {
        le *= texture_sample(ext.emissive_texture, uv).rgb;
    }
    return le;
}

// The material with its base colour and roughness textures applied (glTF-mapped only).
fn textured_material(mat_in: GpuMaterial, ext: MaterialTextures, uv: vec2<f32>) -> GpuMaterial {
    var mat = mat_in;
    if (ext.flags & PT_MATERIAL_TEXTURED_BSDF) == 0u {
        return mat;
    }
    if ext.base_color_texture != PT_NO_TEXTURE {
        let bc = texture_sample(ext.base_color_texture, uv).rgb;
        mat.reflectance *= bc;
        mat.f0 *= bc;
    }
    if ext.metallic_roughness_texture != PT_NO_TEXTURE {
        let g = clamp(texture_sample(ext.metallic_roughness_texture, uv).g, 0.0, 1.0);
        if mat.alpha_x > 0.0 {
            mat.alpha_x = max(mat.alpha_x * g * g, MIN_ALPHA);
        }
        if mat.alpha_y > 0.0 {
            mat.alpha_y = max(mat.alpha_y * g * g, MIN_ALPHA);
        }
    }
    return mat;
}

// Shading normal ns perturbed by the tangent-space normal map (ns unchanged when degenerate or
// below the geometric normal ng).
fn normal_mapped(tri: vec4<u32>, b1: f32, b2: f32, ext: MaterialTextures, uv: vec2<f32>, ns: vec3<f32>, ng: vec3<f32>) -> vec3<f32> {
    let b0 = 1.0 - b1 - b2;
    let t4 = b0 * vertex_tangent(tri.x) + b1 * vertex_tangent(tri.y) + b2 * vertex_tangent(tri.z);
    let t = t4.xyz - ns * dot(ns, t4.xyz);
    let lt = dot(t, t);
    if !(lt > 1e-12) || !is_finite_f32(lt) {
        return ns;
    }
    let tn = t * inverseSqrt(lt);
    let bn = cross(ns, tn) * select(1.0, -1.0, t4.w < 0.0);
    var m = texture_sample(ext.normal_texture, uv).xyz * 2.0 - 1.0;
    m = vec3<f32>(m.xy * ext.normal_scale, m.z);
    let n = tn * m.x + bn * m.y + ns * m.z;
    let ln = dot(n, n);
    if !(ln > 1e-12) || !is_finite_f32(ln) {
        return ns;
    }
    let nn = n * inverseSqrt(ln);
    if dot(nn, ng) <= 0.0 {
        return ns;
    }
    return nn;
}

struct Hit {
    t: f32,
    triangle: u32,
    b1: f32,
    b2: f32,
    found: bool,
}

// Möller–Trumbore, the same arithmetic as crates/scene bvh::intersect_triangle.
fn intersect_triangle(o: vec3<f32>, d: vec3<f32>, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>, t_max: f32) -> vec3<f32> {
    let miss = vec3<f32>(-1.0, 0.0, 0.0);
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    if det == 0.0 || !is_finite_f32(det) {
        return miss;
    }
    let inv = 1.0 / det;
    let tv = o - p0;
    let b1 = dot(tv, pv) * inv;
    if b1 < 0.0 || b1 > 1.0 {
        return miss;
    }
    let qv = cross(tv, e1);
    let b2 = dot(d, qv) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return miss;
    }
    let t = dot(e2, qv) * inv;
    if t > 0.0 && t < t_max {
        return vec3<f32>(t, b1, b2);
    }
    return miss;
}

// Entry distance of the slab test, or −1 when the box is missed within (0, t_max).
fn slab(n: BvhNode, o: vec3<f32>, inv: vec3<f32>, t_max: f32) -> f32 {
    let t0 = (n.min - o) * inv;
    let t1 = (n.max - o) * inv;
    let lo = min(t0, t1);
    let hi = max(t0, t1);
    let tn = max(max(max(lo.x, lo.y), lo.z), 0.0);
    let tf = min(min(min(hi.x, hi.y), hi.z), t_max);
    return select(-1.0, tn, tn <= tf);
}

// Stack traversal, nearer child first. `any_hit` stops at the first hit (shadow rays).
fn trace(o: vec3<f32>, d: vec3<f32>, t_max_in: f32, any_hit: bool) -> Hit {
    var hit = Hit(t_max_in, 0u, 0.0, 0.0, false);
    if params.triangle_count == 0u {
        return hit;
    }
    let inv = 1.0 / d;
    var stack: array<u32, PT_STACK>;
    var sp = 0u;
    if slab(nodes[0], o, inv, hit.t) < 0.0 {
        return hit;
    }
    stack[0] = 0u;
    sp = 1u;
    while sp > 0u {
        sp -= 1u;
        let node = nodes[stack[sp]];
        if slab(node, o, inv, hit.t) < 0.0 {
            continue;
        }
        if node.count > 0u {
            for (var t = node.left_or_first; t < node.left_or_first + node.count; t += 1u) {
                let tri = triangles[t];
                let r = intersect_triangle(o, d, vertex_position(tri.x), vertex_position(tri.y), vertex_position(tri.z), hit.t);
                if r.x > 0.0 {
                    hit = Hit(r.x, t, r.y, r.z, true);
                    if any_hit {
                        return hit;
                    }
                }
            }
        } else {
            let l = node.left_or_first;
            let tl = slab(nodes[l], o, inv, hit.t);
            let tr = slab(nodes[l + 1u], o, inv, hit.t);
            // The stack cannot overflow: the host refuses BVHs deeper than PT_STACK − 2.
            if tl >= 0.0 && tr >= 0.0 {
                if tl <= tr {
                    stack[sp] = l + 1u;
                    stack[sp + 1u] = l;
                } else {
                    stack[sp] = l;
                    stack[sp + 1u] = l + 1u;
                }
                sp += 2u;
            } else if tl >= 0.0 {
                stack[sp] = l;
                sp += 1u;
            } else if tr >= 0.0 {
                stack[sp] = l + 1u;
                sp += 1u;
            }
        }
    }
    return hit;
}

// Origin offset off the surface along the geometric normal, to the side of `dir`.
fn offset_origin(p: vec3<f32>, ng: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    let scale = 2e-5 * (1.0 + max(max(abs(p.x), abs(p.y)), abs(p.z)));
    return p + ng * select(-scale, scale, dot(dir, ng) > 0.0);
}

// ---- environment ----

fn env_texel(i: u32) -> vec3<f32> {
    return vec3<f32>(env_data[3u * i], env_data[3u * i + 1u], env_data[3u * i + 2u]);
}

// Equirectangular mapping of crates/scene environment.rs (u = 0.5 + atan2(x, −z)/2π,
// v = acos(y)/π), nearest texel.
fn env_texel_index(d: vec3<f32>) -> u32 {
    let u = 0.5 + atan2(d.x, -d.z) * (0.5 * FRAC_1_PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) * FRAC_1_PI;
    let w = params.env_width;
    let h = params.env_height;
    let x = min(u32(max(u * f32(w), 0.0)), w - 1u);
    let y = min(u32(max(v * f32(h), 0.0)), h - 1u);
    return y * w + x;
}

fn env_eval(d: vec3<f32>) -> vec3<f32> {
    switch params.env_kind {
        case ENV_CONSTANT: {
            return params.env_const;
        }
        case ENV_MAP: {
            return env_texel(env_texel_index(d));
        }
        default: {
            return vec3<f32>(0.0);
        }
    }
}

// Solid-angle density of env_sample producing d (before the p_env choice).
fn env_pdf(d: vec3<f32>) -> f32 {
    switch params.env_kind {
        case ENV_CONSTANT: {
            return 0.25 * FRAC_1_PI;
        }
        case ENV_MAP: {
            let sin_t = sqrt(max(1.0 - d.y * d.y, 0.0));
            if sin_t <= 0.0 {
                return 0.0;
            }
            let f = env_data[params.off_func + env_texel_index(d)];
            return f / params.env_integral / (2.0 * PI * PI * sin_t);
        }
        default: {
            return 0.0;
        }
    }
}

// pbrt's FindInterval over env_data[base .. base + n + 1]: the largest i < n with cdf[i] ≤ u.
fn find_interval(base: u32, n: u32, u: f32) -> u32 {
    var lo = 0u;
    var hi = n + 1u;
    // Invariant: cdf[lo] ≤ u (cdf[0] = 0), and every index ≥ hi has cdf > u.
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if env_data[base + mid] <= u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return min(lo, n - 1u);
}

struct Sample1D {
    x: f32,
    bin: u32,
}

// crates/scene distribution.rs sample_1d (the CDF inversion within the bin).
fn sample_1d(cdf_base: u32, n: u32, u_in: f32) -> Sample1D {
    let u = clamp(u_in, 0.0, 0.99999994);
    let i = find_interval(cdf_base, n, u);
    let c0 = env_data[cdf_base + i];
    let width = env_data[cdf_base + i + 1u] - c0;
    var du = 0.0;
    if width > 0.0 {
        du = (u - c0) / width;
    }
    return Sample1D(min((f32(i) + du) / f32(n), 0.99999994), i);
}

struct EnvSample {
    dir: vec3<f32>,
    radiance: vec3<f32>,
    pdf: f32,
}

fn env_sample(u: vec2<f32>) -> EnvSample {
    if params.env_kind == ENV_CONSTANT {
        let z = 1.0 - 2.0 * u.x;
        let r = sqrt(max(1.0 - z * z, 0.0));
        let phi = 2.0 * PI * u.y;
        return EnvSample(vec3<f32>(r * cos(phi), z, r * sin(phi)), params.env_const, 0.25 * FRAC_1_PI);
    }
    let w = params.env_width;
    let h = params.env_height;
    let vs = sample_1d(params.off_marg, h, u.y);
    let us = sample_1d(params.off_cond + vs.bin * (w + 1u), w, u.x);
    let texel = vs.bin * w + us.bin;
    let pdf_uv = env_data[params.off_func + texel] / params.env_integral;
    let theta = PI * vs.x;
    let phi = 2.0 * PI * (us.x - 0.5);
    let sin_t = sin(theta);
    let dir = vec3<f32>(sin_t * sin(phi), cos(theta), -sin_t * cos(phi));
    var pdf = 0.0;
    if sin_t > 0.0 {
        pdf = pdf_uv / (2.0 * PI * PI * sin_t);
    }
    return EnvSample(dir, env_texel(texel), pdf);
}

// ---- emitters ----

// Winding normal (unnormalized; length = 2 · area) of triangle t.
fn triangle_cross(t: u32) -> vec3<f32> {
    let tri = triangles[t];
    let p0 = vertex_position(tri.x);
    return cross(vertex_position(tri.y) - p0, vertex_position(tri.z) - p0);
}

fn triangle_emission(t: u32) -> vec3<f32> {
    return material_ext[triangles[t].w].emission;
}

// Selection probability of the emitter on triangle t (binary search; lights are sorted by
// triangle), 0 when it is not an emitter.
fn emitter_pmf(t: u32) -> f32 {
    var lo = 0u;
    var hi = params.emitter_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        let m = lights[mid].triangle;
        if m == t {
            return lights[mid].pmf;
        }
        if m < t {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return 0.0;
}

fn power_heuristic(a: f32, b: f32) -> f32 {
    let a2 = a * a;
    let b2 = b * b;
    if !is_finite_f32(a2) {
        return 1.0;
    }
    return a2 / max(a2 + b2, F32_MIN_POSITIVE);
}

fn max3(v: vec3<f32>) -> f32 {
    return max(max(v.x, v.y), v.z);
}

fn luminance(c: vec3<f32>) -> f32 {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

// True when wi's geometric side agrees with its side in the shading frame (see the header).
fn sides_agree(wo: vec3<f32>, wi: vec3<f32>, ng: vec3<f32>, wo_l: vec3<f32>, wi_l: vec3<f32>) -> bool {
    let geo_reflect = dot(wo, ng) * dot(wi, ng) > 0.0;
    let shade_reflect = wo_l.z * wi_l.z > 0.0;
    return geo_reflect == shade_reflect;
}

// ---- BSDF dispatch restricted to PT_KINDS ----
// The same dispatch as bsdf_eval / bsdf_sample / bsdf_pdf in shaders/brdf/bsdf.wgsl (keep in
// sync), each case guarded by the pipeline constant PT_KINDS so unused models compile out.

fn has_kind(kind: u32) -> bool {
    return (PT_KINDS & (1u << kind)) != 0u;
}

fn pt_bsdf_eval(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    var f = vec3<f32>(0.0);
    if has_kind(KIND_DIFFUSE) && mat.kind == KIND_DIFFUSE {
        f = lambert_eval(material_lambert(mat), wo, wi);
    }
    if has_kind(KIND_OREN_NAYAR) && mat.kind == KIND_OREN_NAYAR {
        f = oren_nayar_eval(material_oren_nayar(mat), wo, wi);
    }
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        f = conductor_eval(material_conductor(mat), wo, wi);
    }
    if has_kind(KIND_DIELECTRIC) && mat.kind == KIND_DIELECTRIC {
        f = dielectric_eval(material_dielectric(mat), wo, wi);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        f = plastic_eval(material_plastic(mat), wo, wi);
    }
    return f;
}

fn pt_bsdf_sample(mat: GpuMaterial, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    var s = sample_none();
    if has_kind(KIND_DIFFUSE) && mat.kind == KIND_DIFFUSE {
        s = lambert_sample(material_lambert(mat), wo, uc, u);
    }
    if has_kind(KIND_OREN_NAYAR) && mat.kind == KIND_OREN_NAYAR {
        s = oren_nayar_sample(material_oren_nayar(mat), wo, uc, u);
    }
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        s = conductor_sample(material_conductor(mat), wo, uc, u);
    }
    if has_kind(KIND_DIELECTRIC) && mat.kind == KIND_DIELECTRIC {
        s = dielectric_sample(material_dielectric(mat), wo, uc, u);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        s = plastic_sample(material_plastic(mat), wo, uc, u);
    }
    return s;
}

fn pt_bsdf_pdf(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    var p = 0.0;
    if has_kind(KIND_DIFFUSE) && mat.kind == KIND_DIFFUSE {
        p = lambert_pdf(material_lambert(mat), wo, wi);
    }
    if has_kind(KIND_OREN_NAYAR) && mat.kind == KIND_OREN_NAYAR {
        p = oren_nayar_pdf(material_oren_nayar(mat), wo, wi);
    }
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        p = conductor_pdf(material_conductor(mat), wo, wi);
    }
    if has_kind(KIND_DIELECTRIC) && mat.kind == KIND_DIELECTRIC {
        p = dielectric_pdf(material_dielectric(mat), wo, wi);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        p = plastic_pdf(material_plastic(mat), wo, wi);
    }
    return p;
}

// ---- the integrator ----

struct Vertex {
    p: vec3<f32>,
    ng: vec3<f32>,
    ns: vec3<f32>,
}

fn surface(h: Hit, o: vec3<f32>, d: vec3<f32>) -> Vertex {
    let tri = triangles[h.triangle];
    let p0 = vertex_position(tri.x);
    let p1 = vertex_position(tri.y);
    let p2 = vertex_position(tri.z);
    let b0 = 1.0 - h.b1 - h.b2;
    let p = b0 * p0 + h.b1 * p1 + h.b2 * p2;
    var ng = normalize(cross(p1 - p0, p2 - p0));
    var ns = b0 * vertex_normal(tri.x) + h.b1 * vertex_normal(tri.y) + h.b2 * vertex_normal(tri.z);
    let ls = dot(ns, ns);
    if ls > 0.0 && is_finite_f32(ls) {
        ns = ns * inverseSqrt(ls);
    } else {
        ns = ng;
    }
    if dot(ng, ns) < 0.0 {
        ng = -ng;
    }
    return Vertex(p, ng, ns);
}

fn radiance(px: u32, py: u32, sample: u32) -> vec3<f32> {
    var rng = Rng(vec4<u32>(px, py, sample, params.seed), 0u);
    let nee = (params.flags & PT_FLAG_NO_NEE) == 0u;
    let have_env = params.env_kind != ENV_NONE;
    let have_tri = params.emitter_count > 0u;
    let p_env = params.p_env;

    let jitter = rng_next4(&rng);
    let ndc_x = 2.0 * (f32(px) + jitter.x) / f32(params.width) - 1.0;
    let ndc_y = 1.0 - 2.0 * (f32(py) + jitter.y) / f32(params.height);
    var d = normalize(params.cam_forward + params.cam_right * (ndc_x * params.tan_half_fov * params.aspect) + params.cam_up * (ndc_y * params.tan_half_fov));
    var o = params.cam_pos;

    var l = vec3<f32>(0.0);
    var beta = vec3<f32>(1.0);
    // Solid-angle pdf of the BSDF sample that produced d, and whether it was a delta lobe
    // (the camera ray counts as delta: emitters it sees get weight 1).
    var prev_pdf = 0.0;
    var prev_delta = true;
    for (var segment = 1u; segment <= params.max_depth; segment += 1u) {
        let h = trace(o, d, PT_INF, false);
        if !h.found {
            if have_env {
                var w = 1.0;
                if nee && !prev_delta {
                    w = power_heuristic(prev_pdf, p_env * env_pdf(d));
                }
                l += beta * env_eval(d) * w;
            }
            break;
        }
        let cr = triangle_cross(h.triangle);
        let tri = triangles[h.triangle];
        var uv = vec2<f32>(0.0);
        if textures_on() {
            uv = triangle_uv(tri, h.b1, h.b2);
        }
        // One-sided emitter: it emits on the side of its winding normal.
        var le = material_ext[tri.w].emission;
        if textures_on() {
            le = textured_emission(tri.w, uv);
        }
        if dot(cr, d) < 0.0 && max3(le) > 0.0 {
            var w = 1.0;
            if nee && !prev_delta {
                let area = 0.5 * length(cr);
                let cos_l = -dot(cr, d) / length(cr);
                let p_light = (1.0 - p_env) * emitter_pmf(h.triangle) / area * h.t * h.t / cos_l;
                w = power_heuristic(prev_pdf, p_light);
            }
            l += beta * le * w;
        }
        if segment >= params.max_depth {
            break;
        }
        let v = surface(h, o, d);
        var mat = materials[tri.w];
        var ng = v.ng;
        var ns = v.ns;
        if textures_on() {
            let ext = material_ext[tri.w];
            mat = textured_material(mat, ext, uv);
            if ext.normal_texture != PT_NO_TEXTURE && (params.flags & PT_FLAG_TANGENTS) != 0u {
                ns = normal_mapped(tri, h.b1, h.b2, ext, uv, ns, ng);
            }
        }
        let wo = -d;
        if mat.kind != KIND_DIELECTRIC && dot(wo, ng) < 0.0 {
            ng = -ng;
            ns = -ns;
        }
        let frame = frame_from_normal(ns);
        let wo_l = frame_to_local(frame, wo);

        // Next-event estimation (one more segment: allowed since segment < max_depth).
        if nee && (have_env || have_tri) {
            let ul = rng_next4(&rng);
            var wi = vec3<f32>(0.0);
            var le_l = vec3<f32>(0.0);
            var pdf_l = 0.0;
            var t_max = PT_INF;
            if have_env && (!have_tri || ul.x < p_env) {
                let es = env_sample(ul.yz);
                wi = es.dir;
                le_l = es.radiance;
                pdf_l = p_env * es.pdf;
            } else {
                // Alias table: slot by the first uniform, biased coin by its fraction.
                let n = params.emitter_count;
                let xs = ul.y * f32(n);
                let slot = min(u32(xs), n - 1u);
                var k = slot;
                if xs - f32(slot) >= lights[slot].alias_prob {
                    k = lights[slot].alias_index;
                }
                let rec = lights[k];
                let ltri = triangles[rec.triangle];
                let q0 = vertex_position(ltri.x);
                let q1 = vertex_position(ltri.y);
                let q2 = vertex_position(ltri.z);
                let su = sqrt(ul.z);
                let c0 = 1.0 - su;
                let c1 = ul.w * su;
                let y = c0 * q0 + c1 * q1 + (1.0 - c0 - c1) * q2;
                let lcr = cross(q1 - q0, q2 - q0);
                let area = 0.5 * length(lcr);
                let to_l = y - v.p;
                let dist2 = dot(to_l, to_l);
                let dist = sqrt(dist2);
                wi = to_l / dist;
                let cos_l = -dot(lcr, wi) / length(lcr);
                if cos_l > 0.0 && dist > 0.0 {
                    le_l = material_ext[ltri.w].emission;
                    if textures_on() {
                        // y = c0 · q0 + c1 · q1 + c2 · q2: barycentrics (b1, b2) = (c1, c2).
                        le_l = textured_emission(ltri.w, triangle_uv(ltri, c1, 1.0 - c0 - c1));
                    }
                    pdf_l = (1.0 - p_env) * rec.pmf / area * dist2 / cos_l;
                    t_max = dist * (1.0 - 1e-4);
                }
            }
            if pdf_l > 0.0 && is_finite_f32(pdf_l) && max3(le_l) > 0.0 {
                let wi_l = frame_to_local(frame, wi);
                if sides_agree(wo, wi, ng, wo_l, wi_l) {
                    let f = pt_bsdf_eval(mat, wo_l, wi_l) * abs(wi_l.z);
                    if max3(f) > 0.0 {
                        let pdf_b = pt_bsdf_pdf(mat, wo_l, wi_l);
                        let contrib = beta * f * le_l * (power_heuristic(pdf_l, pdf_b) / pdf_l);
                        let so = offset_origin(v.p, ng, wi);
                        if max3(contrib) > 0.0 && is_finite_vec3(contrib) && !trace(so, wi, t_max, true).found {
                            l += contrib;
                        }
                    }
                }
            }
        }

        // BSDF sampling continues the path.
        let ub = rng_next4(&rng);
        let s = pt_bsdf_sample(mat, wo_l, ub.x, ub.yz);
        if !s.valid {
            break;
        }
        let wi = frame_to_world(frame, s.wi);
        if !sides_agree(wo, wi, ng, wo_l, s.wi) {
            break;
        }
        beta *= s.weight;
        prev_delta = (s.flags & FLAG_DELTA) != 0u;
        prev_pdf = s.pdf;
        o = offset_origin(v.p, ng, wi);
        d = normalize3(wi);
        if segment >= params.rr_depth {
            let q = min(max3(beta), 0.95);
            if !(ub.w < q) {
                break;
            }
            beta /= q;
        }
        if !is_finite_vec3(beta) || max3(beta) <= 0.0 {
            break;
        }
    }
    return l;
}

@compute @workgroup_size(8, 8)
fn pathtrace_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let px = gid.x;
    let py = params.tile_y0 + gid.y;
    if px >= params.width || gid.y >= params.tile_rows || py >= params.height {
        return;
    }
    let index = py * params.width + px;
    var acc = accum[index];
    for (var s = 0u; s < params.samples; s += 1u) {
        var c = radiance(px, py, params.sample0 + s);
        // A non-finite sample (a numerical failure upstream) is dropped, not accumulated.
        if !is_finite_vec3(c) {
            c = vec3<f32>(0.0);
        }
        let y = luminance(c);
        acc += vec4<f32>(c, y * y);
    }
    accum[index] = acc;
}
