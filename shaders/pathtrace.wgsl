// Megakernel path tracer: one invocation per pixel of a tile, looping over a batch of samples
// and, per sample, over the path's segments. The schedule only: the integrator (a path's state,
// its camera ray, the shading of a vertex; shared with the wavefront kernels of
// pathtrace_wavefront.wgsl) is integrator/path.wgsl, and the scene (geometry, BVH, environment,
// emitters, textures), the textured material and the one BSDF dispatch are its imports. The
// header below documents the estimator both variants compute. Driven by
// crates/gpu/src/pathtrace/ (Params and the bindings are declared there and checked against
// this file through naga by the crate's tests).
//
// ## Estimator (Veach 1997, ch. 9; pbrt-v4 PathIntegrator)
// Unidirectional path tracing. At every non-delta vertex, next-event estimation picks the
// environment with probability p_env, else an emissive triangle by the scene's power alias table
// and a point uniformly by area on it; the light sample and the BSDF sample are combined with
// the power heuristic (β = 2). Light pdfs are in solid angle: p_tri · pmf / A · d² / cos θ_l for
// a triangle, p_env · pdf_ω for the environment. Delta BSDF samples take no NEE and weight 1 on
// the emitter they hit. `PT_FLAG_NO_NEE` disables NEE: pure BSDF sampling, every emitter hit
// weighted 1 (the reference estimator of the MIS test). `PT_FLAG_LIGHT_ONLY` (with NEE) keeps
// light sampling alone: light samples weighted 1, emitters reached by a non-delta BSDF sample
// weighted 0 (BSDF sampling still continues the path; delta vertices keep weight 1).
//
// ## Depth
// `max_depth` counts path segments (Mitsuba 3's max_depth): 1 = emitters seen directly,
// 2 = direct lighting. Russian roulette starts after `rr_depth` segments with survival
// probability min(max component of β · Π η², 0.95): the η² of each transmission undoes the
// 1/η² of radiance mode (pbrt-v4's etaScale, Mitsuba 3's rr_prob), so a path inside glass is not
// cut for a drop in β that its exit gives back.
//
// ## Shading frame and light leaks
// ng is the winding normal (p1 − p0) × (p2 − p0), turned to the side of the interpolated
// normal ns. Reflection-only models are two-sided: both normals are flipped to face wo. The
// dielectric keeps its orientation (wo.z < 0 means inside). A direction whose geometric side
// (sign of wi·ng against wo·ng) disagrees with its shading-frame side (reflection vs
// transmission) carries no light: sampled directions are rejected, NEE contributes zero.
//
// ## Determinism
// Random numbers are Owen-scrambled Sobol points (common/rng.wgsl `ld_next4`, Burley 2020): each
// 4D draw of a path (camera jitter; NEE choice and point; BSDF lobe, direction and roulette)
// is a padded sequence over the pixel's sample index, scrambled by a pcg4d hash (Jarzynski &
// Olano 2020) of (pixel x, pixel y, seed, draw number), so a sample's value depends on nothing
// but its coordinates; each invocation adds its samples to
// the pixel's accumulator in sample order, so the sum does not depend on how samples are
// batched into dispatches.
//
// ## Non-finite samples
// A sample that goes non-finite anywhere (the radiance sum, the throughput, a BSDF value or a
// contribution of next-event estimation) is a numerical failure upstream: it is dropped (adds
// zero) and counted in `nonfinite` (count, then the pixel index and the material of the first
// sample recorded), which the host reads after a render and reports. A correct render counts 0.

// ## Textures (scene/textures.wgsl fetches, material/surface.wgsl applies)
// Each texture slot samples its own UV set (TEXCOORD_0 or _1, barycentric interpolation)
// through its KHR_texture_transform; COLOR_0 multiplies the base colour. Scenes without
// textures or vertex colours take none of these paths (compiled out by overrides).

#import integrator/path
#import scene/bvh

// One iteration of a path: traces either the path's next segment or the shadow ray that
// next-event estimation left pending, and shades what it found. Returns true when the path has
// ended (no segment and no shadow ray left). The one `trace` call site (one inlined copy of the
// traversal and its stack). The random numbers are drawn in the same order as with a shadow ray
// traced on the spot, so the image does not depend on this schedule.
fn path_step(p: ptr<function, PathState>, shadow_phase: bool) -> bool {
    // Not this lane's phase: a pending shadow ray waits for a shadow phase, a path segment for
    // an extension phase (see `pathtrace_main`).
    if (*p).shadow != shadow_phase {
        return false;
    }
    let shadow = (*p).shadow;
    var ray_o = (*p).o;
    var ray_d = (*p).d;
    var ray_t = PT_INF;
    if shadow {
        ray_o = (*p).shadow_o;
        ray_d = (*p).shadow_d;
        ray_t = (*p).shadow_t;
    }
    let h = trace(ray_o, ray_d, ray_t, shadow);
    if shadow {
        return shadow_done(p, h.found);
    }
    return path_shade(p, h);
}

@compute @workgroup_size(8, 8)
fn pathtrace_main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    // Workgroup (x, y) renders tile (x s.x mod groups.x, y s.y mod groups.y), s coprime to
    // the counts: a permutation that spreads every contiguous block of workgroups (lavapipe
    // gives each thread one) over the whole tile, so the threads' shares cost alike.
    let tile = (wg.xy * params.group_stride) % groups.xy;
    let gid = tile * 8u + lid.xy;
    let px = gid.x;
    let py = params.tile_y0 + gid.y;
    if px >= params.width || gid.y >= params.tile_rows || py >= params.height {
        return;
    }
    let index = py * params.width + px;
    var acc = accum[index];
    // Path regeneration (Novák et al. 2010): a lane whose path ended starts the pixel's next
    // sample in the same loop, so a SIMD group (8 invocations on lavapipe) runs until its
    // lanes' summed path lengths are done rather than its longest path once per sample. Each
    // pixel still adds its samples in sample order.
    if params.samples > 0u {
        var s = 0u;
        var p = path_begin(px, py, params.sample0);
        // Iterations alternate between extension phases (path segments, then shading) and
        // shadow phases (the shadow rays NEE left pending), so a SIMD group's lanes shade in
        // the same iterations rather than half of them idling through every shading pass
        // (−2.4 % kernel instructions on the Cornell box, docs/PERFORMANCE-render.md).
        var shadow_phase = false;
        loop {
            let ended = path_step(&p, shadow_phase);
            shadow_phase = !shadow_phase;
            if ended {
                acc = accumulate(acc, p, index);
                s += 1u;
                if s >= params.samples {
                    break;
                }
                p = path_begin(px, py, params.sample0 + s);
            }
        }
    }
    accum[index] = acc;
}
