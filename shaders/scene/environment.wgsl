// Environment light of the packed scene: constant or equirectangular map, evaluation, pdf and
// importance sampling by the marginal–conditional tables of crates/scene/src/distribution.rs
// (pbrt-v4 PiecewiseConstant2D). Mapping: crates/scene/src/environment.rs.

#import common/math
#import scene/bindings

// SceneInfo.env_kind (Rust ENV_*).
const ENV_NONE: u32 = 0u;
const ENV_CONSTANT: u32 = 1u;
const ENV_MAP: u32 = 2u;

fn env_texel(i: u32) -> vec3<f32> {
    return vec3<f32>(env_data[3u * i], env_data[3u * i + 1u], env_data[3u * i + 2u]);
}

// Equirectangular mapping of crates/scene environment.rs (u = 0.5 + atan2(x, −z)/2π,
// v = acos(y)/π), nearest texel.
fn env_texel_index(d: vec3<f32>) -> u32 {
    let u = 0.5 + atan2(d.x, -d.z) * (0.5 * FRAC_1_PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) * FRAC_1_PI;
    let w = scene_info.env_width;
    let h = scene_info.env_height;
    let x = min(u32(max(u * f32(w), 0.0)), w - 1u);
    let y = min(u32(max(v * f32(h), 0.0)), h - 1u);
    return y * w + x;
}

fn env_eval(d: vec3<f32>) -> vec3<f32> {
    switch scene_info.env_kind {
        case ENV_CONSTANT: {
            return scene_info.env_const;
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
    switch scene_info.env_kind {
        case ENV_CONSTANT: {
            return 0.25 * FRAC_1_PI;
        }
        case ENV_MAP: {
            let sin_t = sqrt(max(1.0 - d.y * d.y, 0.0));
            if sin_t <= 0.0 {
                return 0.0;
            }
            let f = env_data[scene_info.off_func + env_texel_index(d)];
            return f / scene_info.env_integral / (2.0 * PI * PI * sin_t);
        }
        default: {
            return 0.0;
        }
    }
}

// pbrt's FindInterval over env_data[base .. base + n + 1]: the largest i < n with cdf[i] ≤ u,
// u ∈ [0, 1). The bisection runs only between two consecutive entries of the table's guide
// (2^bits + 1 entries at `guide`, u32 bits; crates/scene distribution.rs guide_table and
// find_interval_guided, whose test holds it to the full search): cell j = ⌊u 2^bits⌋ (exact,
// a power of two) has cdf[guide[j]] ≤ u, and every index above guide[j + 1] has cdf > u.
// On lavapipe each step is a per-lane load; the guide cuts ~7 + 8 of them to ~2 + 2 per
// environment sample on a 128 × 64 map.
fn find_interval(base: u32, n: u32, guide: u32, bits: u32, u: f32) -> u32 {
    let j = u32(u * f32(1u << bits));
    var lo = bitcast<u32>(env_data[guide + j]);
    var hi = bitcast<u32>(env_data[guide + j + 1u]) + 1u;
    // Invariant: cdf[lo] ≤ u, and every index ≥ hi has cdf > u.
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
fn sample_1d(cdf_base: u32, n: u32, guide: u32, bits: u32, u_in: f32) -> Sample1D {
    let u = clamp(u_in, 0.0, 0.99999994);
    let i = find_interval(cdf_base, n, guide, bits, u);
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
    if scene_info.env_kind == ENV_CONSTANT {
        let z = 1.0 - 2.0 * u.x;
        let r = sqrt(max(1.0 - z * z, 0.0));
        let phi = 2.0 * PI * u.y;
        return EnvSample(vec3<f32>(r * cos(phi), z, r * sin(phi)), scene_info.env_const, 0.25 * FRAC_1_PI);
    }
    let w = scene_info.env_width;
    let h = scene_info.env_height;
    let bits_w = scene_info.env_guide_bits & 0xffu;
    let bits_h = scene_info.env_guide_bits >> 8u;
    let vs = sample_1d(scene_info.off_marg, h, scene_info.off_guide_marg, bits_h, u.y);
    let us = sample_1d(scene_info.off_cond + vs.bin * (w + 1u), w, scene_info.off_guide_cond + vs.bin * ((1u << bits_w) + 1u), bits_w, u.x);
    let texel = vs.bin * w + us.bin;
    let pdf_uv = env_data[scene_info.off_func + texel] / scene_info.env_integral;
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

