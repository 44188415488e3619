// Wavefront path tracer (Laine, Karras & Aila 2013, "Megakernels Considered Harmful"): the
// megakernel's integrator (integrator/path.wgsl) split into small kernels that communicate
// through a pool of path states in memory and three queues of pool slots, so every kernel runs
// one job on all its lanes: extension rays are traced together, vertices shaded together, shadow
// rays traced together, without the megakernel's lanes idling through the other phase.
// Driven by crates/gpu/src/pathtrace/wavefront.rs, which encodes per sample pass
//
//   wf_begin · (wf_args_ext · wf_extend · wf_args_shade · wf_shade · wf_args_shadow ·
//   wf_shadow) × max_depth · wf_finish
//
// `wf_args_*` turn a queue's push counter into the next kernel's indirect dispatch (an empty
// queue dispatches no workgroup). One slot is one pixel of the tile (slot = row · width + x),
// and a pass takes sample `params.sample0` of every pixel of the tile, so each pixel adds its
// samples in sample order and the random numbers are the megakernel's: the image is the
// megakernel's bit for bit (test `wavefront_matches_megakernel`).

#import integrator/path
#import scene/bvh

// Queue numbers: extension rays, vertices to shade, shadow rays.
const WF_EXT: u32 = 0u;
const WF_SHADE: u32 = 1u;
const WF_SHADOW: u32 = 2u;
// counters[WF_FROZEN + q]: the length of queue q as its consumer reads it.
const WF_FROZEN: u32 = 3u;
// Invocations per workgroup of every kernel but wf_args_* (Rust: wavefront.rs WF_GROUP).
const WF_GROUP: u32 = 64u;
// hits[slot].y when the ray found nothing.
const WF_NO_HIT: u32 = 0xffffffffu;

// A PathState between kernels (the pending shadow ray is in `shadow_rays`).
struct StoredPath {
    key: vec4<u32>,
    o: vec3<f32>,
    dim: u32,
    d: vec3<f32>,
    prev_pdf: f32,
    l: vec3<f32>,
    cur_mat: u32,
    beta: vec3<f32>,
    bad: u32,
    segment: u32,
    // Bit 0: prev_delta; bit 1: alive.
    flags: u32,
    pad: vec2<u32>,
}

// A shadow ray left pending by next-event estimation and its unoccluded contribution.
struct ShadowRay {
    o: vec3<f32>,
    t: f32,
    d: vec3<f32>,
    pad0: f32,
    l: vec3<f32>,
    pad1: f32,
}

@group(1) @binding(3) var<storage, read_write> paths: array<StoredPath>;
@group(1) @binding(4) var<storage, read_write> shadow_rays: array<ShadowRay>;
// The nearest hit of a slot's extension ray: (t, triangle or WF_NO_HIT, b1, b2) as bits.
@group(1) @binding(5) var<storage, read_write> hits: array<vec4<u32>>;
// Queue q holds pool slots at [q · pool, q · pool + length).
@group(1) @binding(6) var<storage, read_write> queues: array<u32>;
// Push counters of the three queues, then their frozen lengths (WF_FROZEN).
@group(1) @binding(7) var<storage, read_write> counters: array<atomic<u32>, 8>;
// Three indirect dispatches (x, y, z), one per queue: group 3, bound only by wf_args_*, as a
// buffer cannot be a dispatch's storage and its indirect arguments at once.
@group(3) @binding(0) var<storage, read_write> args: array<u32, 9>;

fn wf_pool() -> u32 {
    return arrayLength(&paths);
}

fn store_path(slot: u32, p: PathState) {
    let flags = select(0u, 1u, p.prev_delta) | select(0u, 2u, p.alive);
    paths[slot] = StoredPath(p.rng.key, p.o, p.rng.dim, p.d, p.prev_pdf, p.l, p.cur_mat, p.beta, p.bad, p.segment, flags, vec2<u32>(0u));
}

// The slot's path, with no shadow ray pending (wf_shadow has traced it).
fn load_path(slot: u32) -> PathState {
    let s = paths[slot];
    var p: PathState;
    p.rng = Rng(s.key, s.dim);
    p.o = s.o;
    p.d = s.d;
    p.l = s.l;
    p.beta = s.beta;
    p.prev_pdf = s.prev_pdf;
    p.prev_delta = (s.flags & 1u) != 0u;
    p.cur_mat = s.cur_mat;
    p.bad = s.bad;
    p.segment = s.segment;
    p.shadow = false;
    p.shadow_o = vec3<f32>(0.0);
    p.shadow_d = vec3<f32>(0.0);
    p.shadow_t = 0.0;
    p.shadow_l = vec3<f32>(0.0);
    p.alive = (s.flags & 2u) != 0u;
    return p;
}

fn push(q: u32, slot: u32) {
    let i = atomicAdd(&counters[q], 1u);
    queues[q * wf_pool() + i] = slot;
}

// Invocation `i` of a queue's consumer: its slot, or WF_NO_HIT past the queue's length.
fn queued(q: u32, i: u32) -> u32 {
    if i >= atomicLoad(&counters[WF_FROZEN + q]) {
        return WF_NO_HIT;
    }
    return queues[q * wf_pool() + i];
}

// Tile pixels this pass covers.
fn wf_slots() -> u32 {
    return params.tile_rows * params.width;
}

// Sample params.sample0 of every pixel of the tile: its camera ray, queued for extension.
@compute @workgroup_size(64)
fn wf_begin(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = gid.x;
    if slot >= wf_slots() {
        return;
    }
    store_path(slot, path_begin(slot % params.width, params.tile_y0 + slot / params.width, params.sample0));
    queues[WF_EXT * wf_pool() + slot] = slot;
    if slot == 0u {
        atomicStore(&counters[WF_EXT], wf_slots());
    }
}

// Freezes queue q's length for its consumer, restarts its push counter and writes the
// consumer's indirect dispatch.
fn wf_args(q: u32) {
    let n = atomicLoad(&counters[q]);
    atomicStore(&counters[q], 0u);
    atomicStore(&counters[WF_FROZEN + q], n);
    args[3u * q] = (n + WF_GROUP - 1u) / WF_GROUP;
    args[3u * q + 1u] = 1u;
    args[3u * q + 2u] = 1u;
}

@compute @workgroup_size(1)
fn wf_args_ext() {
    wf_args(WF_EXT);
}

@compute @workgroup_size(1)
fn wf_args_shade() {
    wf_args(WF_SHADE);
}

@compute @workgroup_size(1)
fn wf_args_shadow() {
    wf_args(WF_SHADOW);
}

// Traces each queued extension ray to its nearest hit and queues the vertex for shading.
@compute @workgroup_size(64)
fn wf_extend(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = queued(WF_EXT, gid.x);
    if slot == WF_NO_HIT {
        return;
    }
    let h = trace(paths[slot].o, paths[slot].d, PT_INF, false);
    hits[slot] = vec4<u32>(bitcast<u32>(h.t), select(WF_NO_HIT, h.triangle, h.found), bitcast<u32>(h.b1), bitcast<u32>(h.b2));
    push(WF_SHADE, slot);
}

// Shades each queued vertex (integrator/path.wgsl path_shade): queues its shadow ray, and its
// next segment while the path lives.
@compute @workgroup_size(64)
fn wf_shade(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = queued(WF_SHADE, gid.x);
    if slot == WF_NO_HIT {
        return;
    }
    var p = load_path(slot);
    let hw = hits[slot];
    let h = Hit(bitcast<f32>(hw.x), hw.y, bitcast<f32>(hw.z), bitcast<f32>(hw.w), hw.y != WF_NO_HIT);
    let ended = path_shade(&p, h);
    if p.shadow {
        shadow_rays[slot] = ShadowRay(p.shadow_o, p.shadow_t, p.shadow_d, 0.0, p.shadow_l, 0.0);
        push(WF_SHADOW, slot);
    }
    if !ended && p.alive {
        push(WF_EXT, slot);
    }
    store_path(slot, p);
}

// Traces each queued shadow ray; an unoccluded one adds its contribution (as shadow_done).
@compute @workgroup_size(64)
fn wf_shadow(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = queued(WF_SHADOW, gid.x);
    if slot == WF_NO_HIT {
        return;
    }
    let r = shadow_rays[slot];
    let h = trace(r.o, r.d, r.t, true);
    if !h.found {
        paths[slot].l += r.l;
    }
}

// Adds each pixel's finished sample to its accumulator (a non-finite one is dropped and
// counted, as in pathtrace_main).
@compute @workgroup_size(64)
fn wf_finish(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = gid.x;
    if slot >= wf_slots() {
        return;
    }
    let index = params.tile_y0 * params.width + slot;
    let r = path_result(load_path(slot));
    var c = r.l;
    if r.bad_material != PT_FINITE {
        record_nonfinite(index, r.bad_material);
        c = vec3<f32>(0.0);
    }
    let y = luminance(c);
    accum[index] += vec4<f32>(c, y * y);
}
