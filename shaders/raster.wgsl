// The rasterizer's main pass: one indexed draw of the scene, shaded per fragment with the ONE
// BSDF dispatch (bsdf_eval of shaders/brdf/bsdf.wgsl) for every analytic light, plus
// image-based lighting (shaders/raster/ibl.wgsl) and the filtered background. Composed with its
// imports by crates/gpu/build.rs and driven by crates/gpu/src/raster/; the host structs are in
// crates/gpu/src/raster/gpu_raster.rs (keep RasterFrame, RasterLight, AreaPolygon in sync;
// the Rust tests pin their sizes).
//
// Lights (KHR_lights_punctual, crates/scene light.rs units: W/sr, or W/m² for directional):
//   L += bsdf_eval(wo, wi) |cos θi| · radiance / d² · spot(θ) · shadow
// with spot(θ) the glTF smoothstep between the outer and inner cone cosines and shadow the
// 3 × 3 PCF of the light's shadow map (point lights: six 90° faces).
// Emissive triangles (area lights; two coplanar triangles of one emission that form a convex
// quad are one polygon, crates/gpu/src/raster/area_lights.rs), one-sided like the path tracer's
// emitters, unshadowed, by
// linearly transformed cosines (Heitz et al. 2016; shaders/raster/ltc.wgsl, tables fitted by
// crates/lighting/src/ltc.rs from crates/brdf). Per polygon T of emission Le, in the LTC
// frame of the fragment (n, wo in the (t, n) plane), Ω⊥ = the exact projected solid angle of T
// clipped to the horizon and ωc = the direction of its vector form factor:
// - Lambert, Oren–Nayar:  L += f(wo, ωc) · Le · Ω⊥ (exact for Lambert: f is constant; for
//   Oren–Nayar its near-constant f at the irradiance-weighted direction);
// - conductor:   L += Le · [E_R(μo) · I_LTC(T) + f_ms(μo, ωc) Ω⊥ when compensated], E_R its
//   albedo with its Fresnel (conductor_albedo);
// - dielectric:  L += Le · E(μo) F(wo · h_T) · I_LTC(T), E the F = 1 albedo (DFG A + B) and
//   h_T the half vector of wo and the direction the LTC receives T from (its vector form factor
//   in the cosine space mapped back by M): the light's own Fresnel, which at grazing views
//   differs from the lobe average E_R(μo)/E(μo) by up to +19 % on a plane (reflection only; a
//   light behind the surface, seen through it, is not drawn);
// - plastic:     L += Le · [E(μo) F(wo · h_T) · I_LTC(T) + f_diff(wo, ωc) · Ω⊥], the coat's
//   F = 1 albedo and its Fresnel at the light's half vector, as the dielectric's (a smooth
//   coat: F(μo));
// with I_LTC(T) = ∫_T D_LTC dω the LTC integral at (√(αx αy), μo) of the material's
// distribution (Blinn–Phong reads Beckmann's), and the albedos from the split-sum IBL's tables
// (shaders/raster/ibl.wgsl): the DFG table's F = 1 albedo A + B, the conductor's E_R.
// The error against the path tracer is measured in crates/gpu/tests/raster_agreement.rs and
// docs/raster-accuracy.md.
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
#import raster/ltc
#import material/surface
#import scene/textures
#import scene/material_load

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

// A convex emissive polygon: p0, p0 + e1, p0 + e2, p0 + e3 in boundary order (a triangle has
// e3 = e2); it emits toward −(e1 × e2).
struct AreaPolygon {
    p0: vec3<f32>,
    area: f32,
    e1: vec3<f32>,
    pad0: f32,
    e2: vec3<f32>,
    pad1: f32,
    e3: vec3<f32>,
    pad2: f32,
    emission: vec3<f32>,
    pad3: f32,
}

const LIGHT_POINT: u32 = 0u;
const LIGHT_SPOT: u32 = 1u;
const LIGHT_DIRECTIONAL: u32 = 2u;
const NO_SHADOW: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> frame: RasterFrame;
// GpuMaterial records as 17 rows each (scene/material_load.wgsl load_material).
@group(0) @binding(1) var<storage, read> materials: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read> lights: array<RasterLight>;
@group(0) @binding(3) var<storage, read> area_lights: array<AreaPolygon>;
@group(0) @binding(4) var<storage, read> shadow_mats: array<mat4x4<f32>>;
@group(0) @binding(5) var prefiltered: texture_2d_array<f32>;
@group(0) @binding(6) var dfg_lut: texture_2d_array<f32>;
@group(0) @binding(7) var background: texture_2d<f32>;
@group(0) @binding(8) var linear_sampler: sampler;
@group(0) @binding(9) var shadow_maps: texture_depth_2d_array;
@group(0) @binding(10) var shadow_sampler: sampler_comparison;
@group(0) @binding(11) var<storage, read> emission: array<vec4<f32>>;
// Per material, three curves (3 index + channel): a dielectric's reflection albedo E_R(μ) with
// its exact Fresnel, an exact-Fresnel conductor's per channel (crates/lighting
// reflection_albedo.rs); unused (E ≡ 1) for the other models.
@group(0) @binding(12) var<storage, read> ibl_curves: array<EnergyCurve>;
// The LTC M⁻¹ tables (crates/lighting ltc.rs gpu_table): 2 layers (Beckmann, GGX) of
// LTC_SIZE² nodes, row √α, column √(1 − μo).
@group(0) @binding(13) var<storage, read> ltc_table: array<vec4<f32>>;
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
    // Invariant: the depth pre-pass and the main pass run this same vertex code, and the main
    // pass's LessEqual test without writes relies on their depths agreeing exactly.
    @builtin(position) @invariant clip: vec4<f32>,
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

// Curve `c` (0–2) of material `index`'s reflection albedo, E_R(μ) (energy_curve_eval on the
// storage record, without copying it): three per material (crates/gpu/src/raster/renderer.rs
// ibl_curves), the dielectric's E_R in each, the exact-Fresnel conductor's per channel.
fn ibl_curve_channel(index: u32, c: u32, mu: f32) -> f32 {
    let x = sqrt(clamp(mu, 0.0, 1.0)) * f32(ENERGY_NODES - 1u);
    let i = min(u32(x), ENERGY_NODES - 2u);
    let t = x - f32(i);
    let k = 3u * index + c;
    return ibl_curves[k].e[i] * (1.0 - t) + ibl_curves[k].e[i + 1u] * t;
}

fn ibl_curve_eval(index: u32, mu: f32) -> f32 {
    return ibl_curve_channel(index, 0u, mu);
}

// A conductor's single-scattering albedo with its Fresnel at μo: F0·A + B from the DFG table,
// exact for Schlick's Fresnel and F = 1 (the table's factorisation), or for the exact
// complex-IOR Fresnel the material's own curves per channel (crates/lighting
// reflection_albedo.rs conductor_reflection_albedo).
fn conductor_albedo(mat: GpuMaterial, index: u32, mu: f32, alpha: f32, distribution: u32) -> vec3<f32> {
    if material_fresnel(mat) == FRESNEL_EXACT {
        return vec3<f32>(ibl_curve_channel(index, 0u, mu), ibl_curve_channel(index, 1u, mu), ibl_curve_channel(index, 2u, mu));
    }
    let ab = dfg_lookup(mu, alpha, distribution, material_masking(mat));
    return material_f0(mat) * ab.x + ab.y;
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
    var spec = spec_env * conductor_albedo(mat, index, mu, alpha, distribution);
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

const LTC_SIZE: u32 = 32u;

// M⁻¹ at (α, μo) of a distribution's table: bilinear in (√α, √(1 − μo)), the rule of
// crates/lighting ltc.rs LtcTable::lookup (Blinn–Phong reads the Beckmann layer).
fn ltc_lookup(alpha: f32, mu: f32, distribution: u32) -> vec4<f32> {
    let base = select(0u, LTC_SIZE * LTC_SIZE, distribution == DIST_GGX);
    let n = f32(LTC_SIZE - 1u);
    let fx = sqrt(clamp(alpha, 0.0, 1.0)) * n;
    let fy = sqrt(1.0 - clamp(mu, 0.0, 1.0)) * n;
    let i = min(u32(fx), LTC_SIZE - 2u);
    let j = min(u32(fy), LTC_SIZE - 2u);
    let tx = fx - f32(i);
    let ty = fy - f32(j);
    let k = base + i * LTC_SIZE + j;
    let lo = mix(ltc_table[k], ltc_table[k + 1u], ty);
    let hi = mix(ltc_table[k + LTC_SIZE], ltc_table[k + LTC_SIZE + 1u], ty);
    return mix(lo, hi, tx);
}

// What a fragment needs to shade area lights (formulas at the top), set once per fragment.
struct AreaShading {
    lf: Frame,
    minv: vec4<f32>,
    // Magnitude of the glossy lobe, E with Fresnel at μo (0: no glossy lobe).
    spec: vec3<f32>,
    glossy: bool,
    // Ω⊥ and ωc are needed (a diffuse or compensation lobe).
    diffuse: bool,
    // The dielectric and a rough plastic's coat: spec is the F = 1 albedo, times F at the
    // light's half vector per polygon (formulas at the top).
    fresnel_per_light: bool,
}

fn area_shading(mat: GpuMaterial, index: u32, ns: vec3<f32>, wo: vec3<f32>) -> AreaShading {
    // The dielectric seen from inside reflects on the viewer's side (as the split-sum IBL,
    // with the outside's E_R).
    let n = select(-ns, ns, dot(ns, wo) >= 0.0);
    let lf = ltc_frame(n, wo);
    let mu = clamp(dot(n, wo), 0.0, 1.0);
    var s = AreaShading(lf, vec4<f32>(1.0, 0.0, 0.0, 1.0), vec3<f32>(0.0), false, true, false);
    if mat.kind == KIND_DIFFUSE || mat.kind == KIND_OREN_NAYAR {
        return s;
    }
    let alpha = sqrt(mat.alpha_x * mat.alpha_y);
    let distribution = specialized(mat.distribution, DISTRIBUTION);
    s.minv = ltc_lookup(alpha, mu, distribution);
    s.glossy = true;
    let rough_coat = mat.kind == KIND_PLASTIC && max(mat.alpha_x, mat.alpha_y) >= SMOOTH_ALPHA;
    if mat.kind == KIND_DIELECTRIC || rough_coat {
        // The lobe's F = 1 albedo A + B, times F at each light's half vector (formulas at the
        // top); the dielectric has no diffuse lobe.
        let ab = dfg_lookup(mu, alpha, distribution, material_masking(mat));
        s.spec = vec3<f32>(ab.x + ab.y);
        s.fresnel_per_light = true;
        s.diffuse = rough_coat;
    } else if mat.kind == KIND_PLASTIC {
        s.spec = vec3<f32>(fresnel_dielectric_mode(material_fresnel(mat), mu, mat.eta));
    } else {
        s.spec = conductor_albedo(mat, index, mu, alpha, distribution);
        s.diffuse = mat.multiscatter != 0u;
    }
    return s;
}

// One emissive polygon seen from p: the LTC integral I_LTC, Ω⊥ and ωc (world) (formulas at
// the top; zero when the polygon faces away from p).
struct AreaTerms {
    ltc: f32,
    omega: f32,
    wi: vec3<f32>,
    // The direction the glossy lobe receives this polygon's light from (world).
    lobe_wi: vec3<f32>,
}

fn area_terms(tri: AreaPolygon, p: vec3<f32>, s: AreaShading) -> AreaTerms {
    var t = AreaTerms(0.0, 0.0, s.lf.n, s.lf.n);
    // One-sided emitter: it emits toward −(e1 × e2); strictly in front, so no vertex or edge
    // point coincides with p.
    let a = tri.p0 - p;
    if dot(cross(tri.e1, tri.e2), a) >= 0.0 {
        return t;
    }
    let al = frame_to_local(s.lf, a);
    let bl = frame_to_local(s.lf, a + tri.e1);
    let cl = frame_to_local(s.lf, a + tri.e2);
    let dl = frame_to_local(s.lf, a + tri.e3);
    if s.fresnel_per_light {
        let lobe = ltc_polygon_lobe(s.minv, al, bl, cl, dl);
        t.ltc = lobe.w;
        t.lobe_wi = frame_to_world(s.lf, lobe.xyz);
    } else if s.glossy {
        t.ltc = ltc_polygon_integral(s.minv, al, bl, cl, dl);
    }
    if s.diffuse {
        let f = ltc_polygon_vector(al, bl, cl, dl);
        let fl = length(f);
        if fl > 0.0 {
            t.omega = abs(f.z);
            t.wi = frame_to_world(s.lf, f * (sign(f.z) / fl));
        }
    }
    return t;
}

struct FragmentOut {
    @location(0) color: vec4<f32>,
}

@fragment
fn raster_fs(in: VertexOut, @builtin(front_facing) front: bool) -> FragmentOut {
    var mat = load_material(in.material);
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
    // punctual lights first, then every emissive polygon (formulas at the top).
    let area = area_shading(mat, in.material, ns, wo);
    let through_bsdf = mat.kind == KIND_DIFFUSE || mat.kind == KIND_OREN_NAYAR;
    let count = frame.light_count + frame.area_count;
    for (var k = 0u; k < count; k += 1u) {
        var inc: Incident;
        var shadow_light = -1;
        if k < frame.light_count {
            inc = punctual_incident(lights[k], p);
            shadow_light = i32(k);
        } else {
            let tri = area_lights[k - frame.light_count];
            let t = area_terms(tri, p, area);
            if !through_bsdf {
                var d = vec3<f32>(0.0);
                if t.omega > 0.0 {
                    let wi_l = frame_to_local(frame_s, t.wi);
                    if mat.kind == KIND_PLASTIC {
                        d = plastic_diffuse(material_plastic(mat), wo_l, wi_l);
                    } else if mat.kind == KIND_CONDUCTOR {
                        d = multiscatter_eval(material_energy_curve(mat), mat.fms, abs(wo_l.z), wi_l.z);
                    }
                }
                var spec = area.spec;
                if area.fresnel_per_light {
                    // F at the half vector of wo and the lobe's light direction, from the
                    // viewer's side (cos < 0: seen from inside).
                    let h = normalize(wo + t.lobe_wi);
                    let side = select(-1.0, 1.0, dot(ns, wo) >= 0.0);
                    spec *= fresnel_dielectric_mode(material_fresnel(mat), side * max(dot(wo, h), 0.0), mat.eta);
                }
                l += tri.emission * (spec * t.ltc + d * t.omega);
                continue;
            }
            // f(wo, ωc) |cos θc| · Le Ω⊥ / cos θc = f Le Ω⊥.
            let c = dot(t.wi, area.lf.n);
            inc = Incident(t.wi, tri.emission * (t.omega / max(c, 1e-6)));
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
