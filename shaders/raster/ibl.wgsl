// Image-based lighting of the rasterizer: the split-sum approximation (Karis 2013) with the
// prefiltered environment (crates/lighting prefilter.rs), the DFG table (dfg.rs) and the SH9
// irradiance (sh.rs). Every BSDF quantity comes from the material record and the shared
// library (bsdf.wgsl, fresnel.wgsl, multiscatter.wgsl); this file only combines them.
//
// Per model, with R = lerp(n, reflect(wo, n), s(√s + α)), s = 1 − α, the specular dominant
// direction (Lagarde & de Rousiers 2014, §4.9.3: the prefilter assumes n = v = r, but at an
// oblique view a rough lobe leans toward n; reading P at the mirror direction made α = 1
// conductors 17 % and dielectrics 21 % too dark against the path tracer, 7 % and 11 % with R),
// α = √(αx αy), μo = cos θo, (A, B) = DFG(μo, α) and P(R, α) the prefiltered radiance, E(n)
// the SH irradiance:
//   diffuse       ρ E(n) / π
//   Oren–Nayar    ρ · scale · E(n) / π            (its σ-dependent shape is not captured)
//   conductor     P E_R(μo) [+ P F_ms (1 − E_ms(μo)) when compensated: the albedo of
//                 the Kulla–Conty lobe, ∫ f_ms cos dωi = F_ms (1 − E(μo))]; E_R = F0 A + B
//                 for Schlick's Fresnel or F = 1 (exact there), the material's own per-channel
//                 curves for the exact complex-IOR Fresnel (reflection_albedo.rs; Schlick's
//                 curve is not the exact one's)
//   dielectric    P E_R(μo), E_R the reflection lobe's albedo with its own (exact) Fresnel at
//                 its η (crates/lighting reflection_albedo.rs; F0 A + B assumes Schlick's
//                 Fresnel, 8–11 % below the exact one's albedo for glass); plus, when
//                 RASTER_FLAG_IBL_TRANSMISSION, (1 − E_R) P(−wo, α): a thin-slab stand-in
//                 for refraction
//   plastic       P E_coat(μo) + ρ (1 − E_coat(μo)) (1 − E_avg) / (η² (1 − ρ (1 − T_int))) E(n)/π,
//                 the exact albedo of the plastic's diffuse lobe under a constant environment
//                 (∫ (1 − E(μi)) cos dωi = π (1 − E_avg)), T_int = (1 − E_avg)/η²

#import common/math
#import brdf/frame
#import brdf/fresnel
#import brdf/multiscatter
#import brdf/bsdf

struct RasterFrame {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    cam_pos: vec3<f32>,
    light_count: u32,
    area_count: u32,
    pad_area: u32,
    prefilter_levels: f32,
    flags: u32,
    background_lod: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
    sh: array<vec4<f32>, 9>,
}

const RASTER_FLAG_IBL: u32 = 1u;
const RASTER_FLAG_IBL_TRANSMISSION: u32 = 2u;
const RASTER_FLAG_SHADOWS: u32 = 4u;
const RASTER_FLAG_BACKGROUND: u32 = 8u;
const RASTER_FLAG_EMISSION: u32 = 16u;
const DFG_NODES: f32 = 32.0;
const DFG_ALPHA_MAX: f32 = 2.0;

// The SH9 irradiance polynomial (twin of crates/lighting sh.rs eval_irradiance).
fn sh_irradiance(sh: array<vec4<f32>, 9>, n: vec3<f32>) -> vec3<f32> {
    let e = sh[0].xyz + sh[1].xyz * n.y + sh[2].xyz * n.z + sh[3].xyz * n.x
        + sh[4].xyz * (n.x * n.y) + sh[5].xyz * (n.y * n.z) + sh[6].xyz * (3.0 * n.z * n.z - 1.0)
        + sh[7].xyz * (n.x * n.z) + sh[8].xyz * (n.x * n.x - n.y * n.y);
    return max(e, vec3<f32>(0.0));
}

// Equirectangular (u, v) of a world direction (crates/scene environment.rs dir_to_uv).
fn equirect_uv(d: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(0.5 + atan2(d.x, -d.z) * (0.5 * FRAC_1_PI), acos(clamp(d.y, -1.0, 1.0)) * FRAC_1_PI);
}

// Texture coordinate of DFG node space: texel centres are the nodes x = √μ, y = √(α/α_max).
fn dfg_uv(mu: f32, alpha: f32) -> vec2<f32> {
    let x = sqrt(clamp(mu, 0.0, 1.0));
    let y = sqrt(clamp(alpha / DFG_ALPHA_MAX, 0.0, 1.0));
    return (vec2<f32>(x, y) * (DFG_NODES - 1.0) + 0.5) / DFG_NODES;
}

// The material's Fresnel at normal incidence, per its own mode.
fn material_f0(mat: GpuMaterial) -> vec3<f32> {
    let mode = material_fresnel(mat);
    if mode == FRESNEL_NONE {
        return vec3<f32>(1.0);
    }
    if mat.kind == KIND_CONDUCTOR {
        if mode == FRESNEL_SCHLICK {
            return mat.f0;
        }
        return f0_conductor(mat.cond_eta, mat.cond_k);
    }
    return vec3<f32>(f0_from_ior(mat.eta));
}

struct IblInputs {
    // World shading normal (toward the viewer's side for reflection models).
    n: vec3<f32>,
    // World direction toward the viewer.
    wo: vec3<f32>,
    // cos θo in the shading frame.
    mu_o: f32,
}
