// The path integrator shared by the megakernel (pathtrace.wgsl) and the wavefront kernels
// (pathtrace_wavefront.wgsl): the per-dispatch uniform and the accumulation bindings, a path's
// state, its camera ray, the shading of one vertex and the BSDF sampling of the next segment.
// The estimator, the depth convention and the determinism argument are documented at the top
// of pathtrace.wgsl. Rust: crates/gpu/src/pathtrace/ (Params, the bindings).

#import common/math
#import common/rng
#import common/color
#import brdf/frame
#import brdf/bsdf
#import material/surface
#import scene/bindings
#import scene/material_load
#import scene/geometry
#import scene/bvh
#import scene/environment
#import scene/emitters
#import scene/textures

// The per-dispatch uniform (Rust: crates/gpu/src/pathtrace/gpu_scene.rs Params).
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
    // Workgroup order (see `pathtrace_main`; Rust: gpu_scene.rs group_stride).
    group_stride: vec2<u32>,
    pad0: vec2<u32>,
}

// Params.flags: no next-event estimation (BSDF sampling only).
const PT_FLAG_NO_NEE: u32 = 1u;
// Params.flags: independent samples (the hash alone) instead of Owen-scrambled Sobol.
const PT_FLAG_INDEPENDENT: u32 = 2u;
// Params.flags: light sampling only (with NEE; see the header).
const PT_FLAG_LIGHT_ONLY: u32 = 4u;

@group(1) @binding(0) var<uniform> params: Params;
// Per pixel: Σ rgb over samples, Σ luminance².
@group(1) @binding(1) var<storage, read_write> accum: array<vec4<f32>>;
// Non-finite samples: [count, pixel index of the first recorded, its material, unused]
// (Rust: crates/gpu/src/pathtrace/renderer.rs NonFinite).
@group(1) @binding(2) var<storage, read_write> nonfinite: array<atomic<u32>, 4>;

// PathSample.bad_material when the sample is finite.
const PT_FINITE: u32 = 0xffffffffu;
// PathSample.bad_material when the failure came before any surface (camera ray, environment).
const PT_NO_MATERIAL: u32 = 0xfffffffeu;

// One path's radiance, and the material at the vertex where it went non-finite.
struct PathSample {
    l: vec3<f32>,
    bad_material: u32,
}

// MIS weight of the power heuristic, β = 2 (Veach 1997 eq. 9.13).
fn power_heuristic(a: f32, b: f32) -> f32 {
    let a2 = a * a;
    let b2 = b * b;
    if !is_finite_f32(a2) {
        return 1.0;
    }
    return a2 / max(a2 + b2, F32_MIN_POSITIVE);
}

// True when wi's geometric side agrees with its side in the shading frame (see the header).
fn sides_agree(wo: vec3<f32>, wi: vec3<f32>, ng: vec3<f32>, wo_l: vec3<f32>, wi_l: vec3<f32>) -> bool {
    let geo_reflect = dot(wo, ng) * dot(wi, ng) > 0.0;
    let shade_reflect = wo_l.z * wi_l.z > 0.0;
    return geo_reflect == shade_reflect;
}

// The state of one path between two iterations of the kernel's loop (path regeneration: a lane
// whose path ended starts its pixel's next sample in the same loop, see `pathtrace_main`).
struct PathState {
    rng: Rng,
    // The ray of the path's next segment.
    o: vec3<f32>,
    d: vec3<f32>,
    // Radiance so far and path throughput.
    l: vec3<f32>,
    beta: vec3<f32>,
    // Π η² over the path's transmissions (pbrt-v4's etaScale; Mitsuba 3 keeps η and squares
    // it): a radiance-mode transmission scales β by 1/η² (η = η(wi side)/η(wo side)), which
    // says nothing about the path's importance, so Russian roulette reads β · eta_scale.
    eta_scale: f32,
    // Solid-angle pdf of the BSDF sample that produced d, and whether it was a delta lobe
    // (the camera ray counts as delta: emitters it sees get weight 1).
    prev_pdf: f32,
    prev_delta: bool,
    // Material of the current vertex (PT_NO_MATERIAL before the first hit), and of the vertex
    // where a non-finite value was first seen (PT_FINITE: none).
    cur_mat: u32,
    bad: u32,
    // Segments traced so far + 1.
    segment: u32,
    // A shadow ray left pending by next-event estimation, traced by the next iteration; its
    // contribution shadow_l is added when nothing occludes it.
    shadow: bool,
    shadow_o: vec3<f32>,
    shadow_d: vec3<f32>,
    shadow_t: f32,
    shadow_l: vec3<f32>,
    // False once the path has ended (its pending shadow ray, if any, is still traced).
    alive: bool,
}

// Sample `sample` of pixel (px, py): its camera ray (the first draw of its random numbers).
fn path_begin(px: u32, py: u32, sample: u32) -> PathState {
    var p: PathState;
    var rng = Rng(vec4<u32>(px, py, sample, params.seed), 0u);
    let jitter = ld_next4(&rng, (params.flags & PT_FLAG_INDEPENDENT) != 0u);
    p.rng = rng;
    let ndc_x = 2.0 * (f32(px) + jitter.x) / f32(params.width) - 1.0;
    let ndc_y = 1.0 - 2.0 * (f32(py) + jitter.y) / f32(params.height);
    p.d = normalize(params.cam_forward + params.cam_right * (ndc_x * params.tan_half_fov * params.aspect) + params.cam_up * (ndc_y * params.tan_half_fov));
    p.o = params.cam_pos;
    p.l = vec3<f32>(0.0);
    p.beta = vec3<f32>(1.0);
    p.eta_scale = 1.0;
    p.prev_pdf = 0.0;
    p.prev_delta = true;
    p.cur_mat = PT_NO_MATERIAL;
    p.bad = PT_FINITE;
    p.segment = 1u;
    p.shadow = false;
    p.shadow_o = vec3<f32>(0.0);
    p.shadow_d = vec3<f32>(0.0);
    p.shadow_t = 0.0;
    p.shadow_l = vec3<f32>(0.0);
    p.alive = true;
    return p;
}

// The sample's radiance once its path has ended, with the material where it went non-finite.
fn path_result(p: PathState) -> PathSample {
    var bad = p.bad;
    if bad == PT_FINITE && !is_finite_vec3(p.l) {
        bad = p.cur_mat;
    }
    return PathSample(p.l, bad);
}

// Adds the contribution of the shadow ray next-event estimation left pending when nothing
// `occluded` it, and clears it. Returns true when the path has ended.
fn shadow_done(p: ptr<function, PathState>, occluded: bool) -> bool {
    (*p).shadow = false;
    if !occluded {
        (*p).l += (*p).shadow_l;
    }
    return !(*p).alive;
}

// Shades the vertex `h` the path's segment (*p).o + t (*p).d found (or the environment when it
// found none): emission with its MIS weight, next-event estimation (leaving a shadow ray
// pending in (*p).shadow*), and BSDF sampling of the next segment. Returns true when the path
// has ended with no shadow ray pending; otherwise (*p).alive says whether a segment follows.
fn path_shade(p: ptr<function, PathState>, h: Hit) -> bool {
    let nee = (params.flags & PT_FLAG_NO_NEE) == 0u;
    let light_only = nee && (params.flags & PT_FLAG_LIGHT_ONLY) != 0u;
    let independent = (params.flags & PT_FLAG_INDEPENDENT) != 0u;
    let have_env = scene_info.env_kind != ENV_NONE;
    let have_tri = scene_info.emitter_count > 0u;
    let p_env = scene_info.p_env;
    let d = (*p).d;
    if (*p).segment > params.max_depth {
        return true;
    }
    if !h.found {
        if have_env {
            var w = 1.0;
            if nee && !(*p).prev_delta {
                w = select(power_heuristic((*p).prev_pdf, p_env * env_pdf(d)), 0.0, light_only);
            }
            (*p).l += (*p).beta * env_eval(d) * w;
        }
        return true;
    }
    let cr = triangle_cross(h.triangle);
    let tri = triangle_record(h.triangle);
    (*p).cur_mat = tri.w;
    let tc = triangle_tex_coords(tri, h.b1, h.b2);
    // One-sided emitter: it emits on the side of its winding normal.
    let le = material_emission(tri.w, tc);
    if dot(cr, d) < 0.0 && max3(le) > 0.0 {
        var w = 1.0;
        if nee && !(*p).prev_delta {
            w = select(power_heuristic((*p).prev_pdf, emitter_hit_pdf(h.triangle, cr, d, h.t, 1.0 - p_env)), 0.0, light_only);
        }
        (*p).l += (*p).beta * le * w;
    }
    if (*p).segment >= params.max_depth {
        return true;
    }
    let v = surface_point(h.triangle, h.b1, h.b2);
    var mat = load_material(tri.w);
    var ng = v.ng;
    var ns = v.ns;
    let colors = vertex_colors_on() && (scene_info.flags & SCENE_COLORS) != 0u;
    if textures_on() || colors {
        let ext = material_ext[tri.w];
        var base = material_texel(tri.w, SLOT_BASE_COLOR, ext.base_color_texture, tc);
        if colors {
            base *= triangle_color(tri, h.b1, h.b2);
        }
        mat = surface_material(mat, ext, base, material_texel(tri.w, SLOT_METALLIC_ROUGHNESS, ext.metallic_roughness_texture, tc));
        if textures_on() && ext.normal_texture != NO_TEXTURE && (scene_info.flags & SCENE_TANGENTS) != 0u {
            ns = surface_normal(ext, material_texel(tri.w, SLOT_NORMAL, ext.normal_texture, tc), triangle_tangent(tri, h.b1, h.b2), ns, ng);
        }
    }
    let wo = -d;
    // A two-sided model sees both normals turned to face wo; a transmitter keeps them
    // (wo.z < 0 then means inside).
    if (bsdf_flags(mat) & BSDF_TRANSMISSION) == 0u && dot(wo, ng) < 0.0 {
        ng = -ng;
        ns = -ns;
    }
    let frame = frame_from_normal(ns);
    let wo_l = frame_to_local(frame, wo);
    let beta = (*p).beta;

    // Next-event estimation (one more segment: allowed since segment < max_depth).
    if nee && (have_env || have_tri) {
        var rng = (*p).rng;
        let ul = ld_next4(&rng, independent);
        (*p).rng = rng;
        var ls: LightSample;
        if have_env && (!have_tri || ul.x < p_env) {
            let es = env_sample(ul.yz);
            ls = LightSample(es.dir, es.radiance, p_env * es.pdf, PT_INF);
        } else {
            ls = emitter_sample(ul.yzw, v.p, 1.0 - p_env);
        }
        if ls.pdf > 0.0 && is_finite_f32(ls.pdf) && max3(ls.radiance) > 0.0 {
            let wi_l = frame_to_local(frame, ls.wi);
            if sides_agree(wo, ls.wi, ng, wo_l, wi_l) {
                let e = bsdf_eval_pdf(mat, wo_l, wi_l);
                let f = e.f * abs(wi_l.z);
                let contrib = beta * f * ls.radiance * (select(power_heuristic(ls.pdf, e.pdf), 1.0, light_only) / ls.pdf);
                if !is_finite_vec3(contrib) {
                    (*p).bad = (*p).cur_mat;
                    return true;
                }
                if max3(contrib) > 0.0 {
                    (*p).shadow = true;
                    (*p).shadow_o = offset_origin(v.p, ng, ls.wi);
                    (*p).shadow_d = ls.wi;
                    (*p).shadow_t = ls.t_max;
                    (*p).shadow_l = contrib;
                }
            }
        }
    }

    // BSDF sampling continues the path; a path that ends here still traces its pending
    // shadow ray.
    (*p).alive = bsdf_continue(p, mat, frame, wo, wo_l, ng, v.p, independent);
    if !(*p).alive {
        return !(*p).shadow;
    }
    (*p).segment += 1u;
    return false;
}

// The BSDF-sampling half of a path vertex: the next segment's ray, throughput and pdf, and
// Russian roulette. Returns false when the path ends here.
fn bsdf_continue(p: ptr<function, PathState>, mat: GpuMaterial, frame: Frame, wo: vec3<f32>, wo_l: vec3<f32>, ng: vec3<f32>, pos: vec3<f32>, independent: bool) -> bool {
    var rng = (*p).rng;
    let ub = ld_next4(&rng, independent);
    (*p).rng = rng;
    let s = bsdf_sample(mat, wo_l, ub.x, ub.yz);
    if !s.valid {
        return false;
    }
    let wi = frame_to_world(frame, s.wi);
    if !sides_agree(wo, wi, ng, wo_l, s.wi) {
        return false;
    }
    var beta = (*p).beta * s.weight;
    if (s.flags & FLAG_TRANSMISSION) != 0u {
        let eta = dielectric_etap(mat.eta, wo_l.z, s.wi.z);
        (*p).eta_scale *= eta * eta;
    }
    (*p).prev_delta = (s.flags & FLAG_DELTA) != 0u;
    (*p).prev_pdf = s.pdf;
    (*p).o = offset_origin(pos, ng, wi);
    (*p).d = normalize3(wi);
    if (*p).segment >= params.rr_depth {
        let q = min(max3(beta) * (*p).eta_scale, 0.95);
        if !(ub.w < q) {
            (*p).beta = beta;
            return false;
        }
        beta /= q;
    }
    (*p).beta = beta;
    if !is_finite_vec3(beta) || !is_finite_vec3((*p).l) {
        (*p).bad = (*p).cur_mat;
        return false;
    }
    return max3(beta) > 0.0;
}

// The accumulator `acc` of pixel `index` with the ended path p's sample added (Σ rgb,
// Σ luminance²); a non-finite sample (a numerical failure upstream) is dropped and counted.
fn accumulate(acc: vec4<f32>, p: PathState, index: u32) -> vec4<f32> {
    let r = path_result(p);
    var c = r.l;
    if r.bad_material != PT_FINITE {
        record_nonfinite(index, r.bad_material);
        c = vec3<f32>(0.0);
    }
    let y = luminance(c);
    return acc + vec4<f32>(c, y * y);
}

// Counts a non-finite sample; the first one recorded also leaves its pixel and material.
fn record_nonfinite(index: u32, material: u32) {
    if atomicAdd(&nonfinite[0], 1u) == 0u {
        atomicStore(&nonfinite[1], index);
        atomicStore(&nonfinite[2], material);
    }
}

