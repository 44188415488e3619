// The rasterizer's main pass: one indexed draw of the scene, shaded per fragment with the ONE
// BSDF dispatch (bsdf_eval of shaders/brdf/bsdf.wgsl) for every analytic light, plus
// image-based lighting (shaders/raster/ibl.wgsl) and the filtered background. Composed with its
// imports by crates/gpu/build.rs and driven by crates/gpu/src/raster/; the host structs are in
// crates/gpu/src/raster/gpu_raster.rs (keep RasterFrame, RasterLight, AreaTriangle in sync;
// the Rust tests pin their sizes).
//
// Lights (KHR_lights_punctual, crates/scene light.rs units: W/sr, or W/m² for directional):
//   L += bsdf_eval(wo, wi) |cos θi| · radiance / d² · spot(θ) · shadow
// with spot(θ) the glTF smoothstep between the outer and inner cone cosines and shadow the
// 3 × 3 PCF of the light's shadow map (point lights: six 90° faces).
// Emissive triangles (area lights), one-sided like the path tracer's emitters, unshadowed:
// - Lambertian surfaces (f constant in wi): exactly, by the triangle's projected solid angle
//   clipped to the surface's upper hemisphere (Lambert's polygon formula, Arvo 1995 eq. 7;
//   the horizon clip of Heitz et al. 2016 §4):
//     L += f · Le · Ω⊥,  Ω⊥ = ½ |Σ_edges θ_e (n · ĉ_e)|,  θ_e = ∠(v_e, v_e+1),
//     ĉ_e = normalize(v_e × v_e+1), v the clipped polygon's vertices seen from p;
//   one bsdf_eval per triangle (at wi = n: any wi above the horizon gives the same f).
// - every other model: the midpoint rule on n² sub-triangles of a uniform barycentric
//   subdivision (n = RasterFrame.area_subdiv), the exact bsdf_eval at each centroid:
//     L += Σ_k bsdf_eval(wo, wi_k) |cos θi_k| · Le · cos θl_k / d_k² · (A / n²).
// This is the documented cheaper stand-in for LTCs; its error against the path tracer is
// measured in crates/gpu/tests/raster_agreement.rs and docs/raster-accuracy.md.
//
// Textured materials (glTF): the same texel fetch (scene/textures.wgsl, bind group 2, each slot
// its own UV set and KHR_texture_transform) and the same application (material/surface.wgsl:
// base colour × COLOR_0, metallic-roughness, normal map, emission) as the path tracer, from
// the interpolated vertex attributes of vertex buffer 1; the material records are group 1.
//
// Non-finite shaded values (NaN guard): the fragment outputs black with alpha −(1 + material)
// instead of 1 (f16 holds the integers exactly; materials beyond 2046 read as 2046), so a
// readback counts them and names the first pixel and its material
// (crates/gpu/src/raster/readback.rs). Everything else writes alpha 1.

#import common/math
#import brdf/frame
#import brdf/bsdf
#import raster/ibl
#import material/surface
#import scene/textures

struct RasterLight {
    position: vec3<f32>,
    kind: u32,
    direction: vec3<f32>,
    range: f32,
    radiance: vec3<f32>,
    shadow_layer: u32,
    cos_inner: f32,
    cos_outer: f32,
    normal_offset: f32,
    depth_bias: f32,
}

struct AreaTriangle {
    p0: vec3<f32>,
    area: f32,
    e1: vec3<f32>,
    pad0: f32,
    e2: vec3<f32>,
    pad1: f32,
    emission: vec3<f32>,
    pad2: f32,
}

const LIGHT_POINT: u32 = 0u;
const LIGHT_SPOT: u32 = 1u;
const LIGHT_DIRECTIONAL: u32 = 2u;
const NO_SHADOW: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> frame: RasterFrame;
@group(0) @binding(1) var<storage, read> materials: array<GpuMaterial>;
@group(0) @binding(2) var<storage, read> lights: array<RasterLight>;
@group(0) @binding(3) var<storage, read> area_lights: array<AreaTriangle>;
@group(0) @binding(4) var<storage, read> shadow_mats: array<mat4x4<f32>>;
@group(0) @binding(5) var prefiltered: texture_2d_array<f32>;
@group(0) @binding(6) var dfg_lut: texture_2d_array<f32>;
@group(0) @binding(7) var background: texture_2d<f32>;
@group(0) @binding(8) var linear_sampler: sampler;
@group(0) @binding(9) var shadow_maps: texture_depth_2d_array;
@group(0) @binding(10) var shadow_sampler: sampler_comparison;
@group(0) @binding(11) var<storage, read> emission: array<vec4<f32>>;
// Per material: a dielectric's reflection albedo E_R(μ) with its exact Fresnel
// (crates/lighting reflection_albedo.rs); unused (E ≡ 1) for the other models.
@group(0) @binding(12) var<storage, read> ibl_curves: array<EnergyCurve>;
// Per material: texture ids, normal scale, emission (crates/gpu/src/raster/surface.rs).
@group(1) @binding(0) var<storage, read> material_ext: array<GpuMaterialTextures>;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) material: u32,
    @location(3) uv0: vec2<f32>,
    @location(4) uv1: vec2<f32>,
    @location(5) color: vec4<f32>,
    @location(6) tangent: vec4<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) @interpolate(flat) material: u32,
    @location(3) uv0: vec2<f32>,
    @location(4) uv1: vec2<f32>,
    @location(5) color: vec4<f32>,
    @location(6) tangent: vec4<f32>,
}

@vertex
fn raster_vs(v: VertexIn) -> VertexOut {
    var o: VertexOut;
    o.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    o.world = v.position;
    o.normal = v.normal;
    o.material = v.material;
    o.uv0 = v.uv0;
    o.uv1 = v.uv1;
    o.color = v.color;
    o.tangent = v.tangent;
    return o;
}

fn prefiltered_radiance(dir: vec3<f32>, alpha: f32, distribution: u32) -> vec3<f32> {
    let lod = sqrt(max(alpha, 0.0)) * (frame.prefilter_levels - 1.0);
    return textureSampleLevel(prefiltered, linear_sampler, equirect_uv(dir), distribution, lod).rgb;
}

fn dfg_lookup(mu: f32, alpha: f32, distribution: u32, masking: u32) -> vec2<f32> {
    let layer = 3u * min(distribution, 2u) + min(masking, 2u);
    return textureSampleLevel(dfg_lut, linear_sampler, dfg_uv(mu, alpha), layer, 0.0).rg;
}

// The direction at which to read the prefiltered environment: the prefilter assumes n = v = r,
// but the lobe of f cos θi at a rough, oblique view leans from the mirror direction R toward the
// normal; Lagarde & de Rousiers 2014 ("Moving Frostbite to PBR", §4.9.3, listing 22) fit
// lerp(n, R, s (√s + α)) with s = 1 − α.
fn specular_dominant_dir(n: vec3<f32>, r: vec3<f32>, alpha: f32) -> vec3<f32> {
    let s = clamp(1.0 - alpha, 0.0, 1.0);
    return normalize(mix(n, r, s * (sqrt(s) + alpha)));
}

// E_R(μ) of material `index` (energy_curve_eval on the storage record, without copying it).
fn ibl_curve_eval(index: u32, mu: f32) -> f32 {
    let x = sqrt(clamp(mu, 0.0, 1.0)) * f32(ENERGY_NODES - 1u);
    let i = min(u32(x), ENERGY_NODES - 2u);
    let t = x - f32(i);
    return ibl_curves[index].e[i] * (1.0 - t) + ibl_curves[index].e[i + 1u] * t;
}

// Split-sum IBL of one fragment (formulas at the top of shaders/raster/ibl.wgsl).
fn ibl(mat: GpuMaterial, index: u32, s: IblInputs) -> vec3<f32> {
    let irradiance = sh_irradiance(frame.sh, s.n);
    let mu = clamp(abs(s.mu_o), 0.0, 1.0);
    switch mat.kind {
        case KIND_DIFFUSE: {
            return mat.reflectance * irradiance * FRAC_1_PI;
        }
        case KIND_OREN_NAYAR: {
            return mat.reflectance * mat.scale * irradiance * FRAC_1_PI;
        }
        default: {}
    }
    let alpha = sqrt(mat.alpha_x * mat.alpha_y);
    let distribution = specialized(mat.distribution, DISTRIBUTION);
    let spec_env = prefiltered_radiance(specular_dominant_dir(s.n, reflect(s.wo, s.n), alpha), alpha, distribution);
    if mat.kind == KIND_PLASTIC {
        let curve = material_energy_curve(mat);
        let e_o = energy_curve_eval(curve, mu);
        let eta2 = mat.eta * mat.eta;
        let t_int = (1.0 - mat.e_avg) / eta2;
        let rho = mat.reflectance;
        let diffuse_albedo = rho * ((1.0 - e_o) * (1.0 - mat.e_avg) / eta2) / (vec3<f32>(1.0) - rho * (1.0 - t_int));
        return spec_env * e_o + diffuse_albedo * irradiance * FRAC_1_PI;
    }
    if mat.kind == KIND_DIELECTRIC {
        let e_r = ibl_curve_eval(index, mu);
        var spec = spec_env * e_r;
        if (frame.flags & RASTER_FLAG_IBL_TRANSMISSION) != 0u {
            spec += max(1.0 - e_r, 0.0) * prefiltered_radiance(-s.wo, alpha, distribution);
        }
        return spec;
    }
    let ab = dfg_lookup(mu, alpha, distribution, material_masking(mat));
    let f0 = material_f0(mat);
    var spec = spec_env * (f0 * ab.x + ab.y);
    if mat.kind == KIND_CONDUCTOR && mat.multiscatter != 0u {
        let e_o = energy_curve_eval(material_energy_curve(mat), mu);
        spec += spec_env * mat.fms * (1.0 - e_o);
    }
    return spec;
}

// 1 when p is lit by light l (3 × 3 PCF over its shadow map), 0 when fully occluded.
fn shadow_factor(l: RasterLight, p: vec3<f32>, ng: vec3<f32>) -> f32 {
    if l.shadow_layer == NO_SHADOW || (frame.flags & RASTER_FLAG_SHADOWS) == 0u {
        return 1.0;
    }
    var layer = l.shadow_layer;
    var offset = l.normal_offset;
    if l.kind == LIGHT_POINT {
        let d = p - l.position;
        let a = abs(d);
        if a.x >= a.y && a.x >= a.z {
            layer += select(1u, 0u, d.x > 0.0);
        } else if a.y >= a.z {
            layer += select(3u, 2u, d.y > 0.0);
        } else {
            layer += select(5u, 4u, d.z > 0.0);
        }
    }
    if l.kind != LIGHT_DIRECTIONAL {
        offset *= length(p - l.position);
    }
    let q = shadow_mats[layer] * vec4<f32>(p + ng * offset, 1.0);
    if q.w <= 0.0 {
        return 1.0;
    }
    let ndc = q.xyz / q.w;
    let uv = vec2<f32>(0.5 + 0.5 * ndc.x, 0.5 - 0.5 * ndc.y);
    if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0 {
        return 1.0;
    }
    let texel = 1.0 / vec2<f32>(textureDimensions(shadow_maps));
    var lit = 0.0;
    for (var dy = -1; dy <= 1; dy += 1) {
        for (var dx = -1; dx <= 1; dx += 1) {
            let o = vec2<f32>(f32(dx), f32(dy)) * texel;
            lit += textureSampleCompareLevel(shadow_maps, shadow_sampler, uv + o, layer, ndc.z - l.depth_bias);
        }
    }
    return lit / 9.0;
}

// Radiance arriving from punctual light l at p (before the BSDF), and its direction.
struct Incident {
    wi: vec3<f32>,
    radiance: vec3<f32>,
}

fn punctual_incident(l: RasterLight, p: vec3<f32>) -> Incident {
    if l.kind == LIGHT_DIRECTIONAL {
        return Incident(-l.direction, l.radiance);
    }
    let to_l = l.position - p;
    let d2 = max(dot(to_l, to_l), 1e-12);
    let wi = to_l * inverseSqrt(d2);
    var e = l.radiance / d2;
    if l.range > 0.0 {
        // glTF's recommended range window: clamp(1 − (d / range)⁴, 0, 1)².
        let r = d2 / (l.range * l.range);
        let w = clamp(1.0 - r * r, 0.0, 1.0);
        e *= w * w;
    }
    if l.kind == LIGHT_SPOT {
        let c = dot(-wi, l.direction);
        e *= smoothstep(l.cos_outer, l.cos_inner, c);
    }
    return Incident(wi, e);
}

// Quadrature point s ∈ [0, n²) of an emissive triangle seen from p: the centroid of one
// sub-triangle of the uniform n-subdivision, row i = ⌊√s⌋ holding i + 1 upward and i downward
// sub-triangles (upward corner (a, c) with a + c = i: centroid ((a + ⅓)/n, (c + ⅓)/n);
// downward a + c = i − 1: ((a + ⅔)/n, (c + ⅔)/n) in the barycentrics of e1, e2), weighted by
// A/n²; the incident radiance Le cos θl / d² · A/n² of a one-sided emitter.
fn area_incident(tri: AreaTriangle, s: u32, n: u32, p: vec3<f32>) -> Incident {
    let none = Incident(vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0));
    var i = u32(sqrt(f32(s)));
    if i * i > s {
        i -= 1u;
    }
    if (i + 1u) * (i + 1u) <= s {
        i += 1u;
    }
    let r = s - i * i;
    var b = vec2<f32>(0.0);
    if r <= i {
        b = vec2<f32>(f32(r) + 1.0 / 3.0, f32(i - r) + 1.0 / 3.0);
    } else {
        let a = r - i - 1u;
        b = vec2<f32>(f32(a) + 2.0 / 3.0, f32(i - 1u - a) + 2.0 / 3.0);
    }
    b /= f32(n);
    let q = tri.p0 + b.x * tri.e1 + b.y * tri.e2;
    let to_q = q - p;
    let d2 = dot(to_q, to_q);
    if d2 <= 0.0 {
        return none;
    }
    let wi = to_q * inverseSqrt(d2);
    let nl = normalize(cross(tri.e1, tri.e2));
    let cos_l = -dot(nl, wi);
    if cos_l <= 0.0 {
        return none;
    }
    let w = tri.area / f32(n * n);
    return Incident(wi, tri.emission * (cos_l * w / d2));
}

// Projected-solid-angle term θ (n · ĉ) of the polygon edge u → w (unit vectors), with
// θ = atan2(|u × w|, u · w) (accurate for short edges, where acos(u · w) is not).
fn edge_projected_angle(u: vec3<f32>, w: vec3<f32>, n: vec3<f32>) -> f32 {
    let c = cross(u, w);
    let s = length(c);
    if s <= 0.0 {
        return 0.0;
    }
    return atan2(s, dot(u, w)) * dot(c, n) / s;
}

// The part of the edge a → b on or above the horizon n · v = 0, as the segment (p, q) (p = q:
// none), and the point x where the edge crosses the horizon, leaving (a above, b below) or
// entering (a below, b above). Branch-free, no arrays (lavapipe spills indexed locals).
struct ClippedEdge {
    p: vec3<f32>,
    q: vec3<f32>,
    x: vec3<f32>,
    leaves: bool,
    enters: bool,
}

fn clip_edge(a: vec3<f32>, b: vec3<f32>, n: vec3<f32>) -> ClippedEdge {
    let da = dot(n, a);
    let db = dot(n, b);
    let a_up = da >= 0.0;
    let b_up = db >= 0.0;
    let denom = da - db;
    let t = select(0.0, clamp(da / denom, 0.0, 1.0), a_up != b_up && denom != 0.0);
    let x = a + t * (b - a);
    let p = select(x, a, a_up);
    let q = select(select(p, x, a_up), b, b_up);
    return ClippedEdge(p, q, x, a_up && !b_up, !a_up && b_up);
}

// Projected solid angle term of the segment (p, q) seen from the origin (0 when p = q).
fn segment_projected_angle(p: vec3<f32>, q: vec3<f32>, n: vec3<f32>) -> f32 {
    return edge_projected_angle(normalize(p), normalize(q), n);
}

// Emissive triangle `tri` seen from p on a Lambertian surface of shading normal n: the exact
// irradiance Le Ω⊥ (formula at the top) over the triangle clipped to the upper hemisphere:
// the clipped polygon's edges are the clipped triangle edges plus, when the triangle crosses
// the horizon, the horizon segment from where it leaves to where it re-enters. Returned as an
// Incident from wi = n (cos θi = 1) carrying Le Ω⊥, so that the caller's f |cos θi| · radiance
// is f Le Ω⊥ (a Lambertian f is the same for every wi above the horizon).
fn area_incident_lambert(tri: AreaTriangle, p: vec3<f32>, n: vec3<f32>) -> Incident {
    let none = Incident(n, vec3<f32>(0.0));
    // One-sided emitter: it emits toward −(e1 × e2) (area_incident's cos θl = −nl · wi > 0);
    // strictly in front, so no vertex or edge point coincides with p.
    let nl = cross(tri.e1, tri.e2);
    let a = tri.p0 - p;
    if dot(nl, a) >= 0.0 {
        return none;
    }
    let b = a + tri.e1;
    let c = a + tri.e2;
    let ab = clip_edge(a, b, n);
    let bc = clip_edge(b, c, n);
    let ca = clip_edge(c, a, n);
    var sum = segment_projected_angle(ab.p, ab.q, n) + segment_projected_angle(bc.p, bc.q, n)
        + segment_projected_angle(ca.p, ca.q, n);
    // A plane cuts a triangle's boundary at most twice: one leaving and one entering edge.
    let exit = select(select(ca.x, bc.x, bc.leaves), ab.x, ab.leaves);
    let entry = select(select(ca.x, bc.x, bc.enters), ab.x, ab.enters);
    if (ab.leaves || bc.leaves || ca.leaves) && (ab.enters || bc.enters || ca.enters) {
        sum += segment_projected_angle(exit, entry, n);
    }
    let omega = 0.5 * abs(sum);
    if !(omega > 0.0) || !is_finite_f32(omega) {
        return none;
    }
    return Incident(n, tri.emission * omega);
}

struct FragmentOut {
    @location(0) color: vec4<f32>,
}

@fragment
fn raster_fs(in: VertexOut, @builtin(front_facing) front: bool) -> FragmentOut {
    var mat = materials[in.material];
    let p = in.world;
    let wo = normalize(frame.cam_pos - p);
    // Geometric normal toward the viewer from the screen-space derivatives of the position.
    var ng = cross(dpdx(p), dpdy(p));
    let lg = dot(ng, ng);
    if lg > 0.0 && is_finite_f32(lg) {
        ng = ng * inverseSqrt(lg);
    } else {
        ng = wo;
    }
    if dot(ng, wo) < 0.0 {
        ng = -ng;
    }
    var ns = in.normal;
    let ls = dot(ns, ns);
    if ls > 0.0 && is_finite_f32(ls) {
        ns = ns * inverseSqrt(ls);
    } else {
        ns = ng;
    }
    // Textures and vertex colours, as the path tracer applies them (its ng is turned to ns's
    // side before the normal map, the two-sided flip after).
    let tc = TexCoords(in.uv0, in.uv1);
    var le = emission[in.material].xyz;
    if textures_on() || vertex_colors_on() {
        let ext = material_ext[in.material];
        var base = material_texel(in.material, SLOT_BASE_COLOR, ext.base_color_texture, tc);
        if vertex_colors_on() {
            base *= in.color;
        }
        mat = surface_material(mat, ext, base, material_texel(in.material, SLOT_METALLIC_ROUGHNESS, ext.metallic_roughness_texture, tc));
        if textures_on() && ext.normal_texture != NO_TEXTURE {
            let ng_s = select(-ng, ng, dot(ng, ns) >= 0.0);
            ns = surface_normal(ext, material_texel(in.material, SLOT_NORMAL, ext.normal_texture, tc), in.tangent, ns, ng_s);
        }
        if textures_on() && surface_emission_textured(ext) {
            le = surface_emission(ext, material_texel(in.material, SLOT_EMISSIVE, ext.emissive_texture, tc));
        }
    }
    // As the path tracer: reflection models face the shading normal toward the viewer; the
    // dielectric keeps the winding side (a back face is seen from inside).
    if mat.kind != KIND_DIELECTRIC {
        if dot(ns, ng) < 0.0 {
            ns = -ns;
        }
    } else {
        let outward = select(-ng, ng, front);
        if dot(ns, outward) < 0.0 {
            ns = -ns;
        }
    }
    let frame_s = frame_from_normal(ns);
    let wo_l = frame_to_local(frame_s, wo);

    var l = vec3<f32>(0.0);
    // One-sided emission on the winding side, as the path tracer's emitters.
    if front && (frame.flags & RASTER_FLAG_EMISSION) != 0u {
        l += le;
    }
    // One loop, one bsdf_eval call site (lavapipe inlines the dispatch per call site): the
    // punctual lights first, then every emissive triangle (one exact term on a Lambertian
    // surface, else its n² quadrature points).
    let n = max(frame.area_subdiv, 1u);
    let lambert = mat.kind == KIND_DIFFUSE;
    let per_tri = select(n * n, 1u, lambert);
    let count = frame.light_count + frame.area_count * per_tri;
    for (var k = 0u; k < count; k += 1u) {
        var inc: Incident;
        var shadow_light = -1;
        if k < frame.light_count {
            inc = punctual_incident(lights[k], p);
            shadow_light = i32(k);
        } else if lambert {
            inc = area_incident_lambert(area_lights[k - frame.light_count], p, ns);
        } else {
            inc = area_incident(area_lights[(k - frame.light_count) / per_tri], (k - frame.light_count) % per_tri, n, p);
        }
        if max(inc.radiance.x, max(inc.radiance.y, inc.radiance.z)) <= 0.0 {
            continue;
        }
        let wi_l = frame_to_local(frame_s, inc.wi);
        let f = bsdf_eval(mat, wo_l, wi_l) * abs(wi_l.z);
        if max(f.x, max(f.y, f.z)) <= 0.0 {
            continue;
        }
        var vis = 1.0;
        if shadow_light >= 0 {
            let ngl = select(-ng, ng, dot(inc.wi, ng) > 0.0);
            vis = shadow_factor(lights[u32(shadow_light)], p, ngl);
        }
        l += f * inc.radiance * vis;
    }
    if (frame.flags & RASTER_FLAG_IBL) != 0u {
        l += ibl(mat, in.material, IblInputs(ns, wo, wo_l.z));
    }
    if !is_finite_vec3(l) {
        return FragmentOut(vec4<f32>(0.0, 0.0, 0.0, -1.0 - f32(min(in.material, 2046u))));
    }
    return FragmentOut(vec4<f32>(max(l, vec3<f32>(0.0)), 1.0));
}

// ---- background: a full-screen triangle at the far plane ----

struct BackgroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
}

@vertex
fn background_vs(@builtin(vertex_index) i: u32) -> BackgroundOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    let ndc = uv * 2.0 - 1.0;
    return BackgroundOut(vec4<f32>(ndc, 1.0, 1.0), ndc);
}

@fragment
fn background_fs(in: BackgroundOut) -> FragmentOut {
    if (frame.flags & RASTER_FLAG_BACKGROUND) == 0u {
        return FragmentOut(vec4<f32>(0.0, 0.0, 0.0, 1.0));
    }
    let far = frame.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let near = frame.inv_view_proj * vec4<f32>(in.ndc, 0.0, 1.0);
    let d = normalize(far.xyz / far.w - near.xyz / near.w);
    let c = textureSampleLevel(background, linear_sampler, equirect_uv(d), frame.background_lod).rgb;
    return FragmentOut(vec4<f32>(c, 1.0));
}
