// Wavefront path tracer (Laine, Karras & Aila 2013, "Megakernels Considered Harmful"): the
// megakernel's integrator (integrator/path.wgsl) split into small kernels that communicate
// through a pool of path states in memory and three queues of pool slots, so every kernel runs
// one job on all its lanes: extension rays are traced together, vertices shaded together, shadow
// rays traced together, without the megakernel's lanes idling through the other phase.
// Driven by crates/gpu/src/pathtrace/wavefront.rs, which encodes per sample pass
//
//   wf_begin · (wf_args_ext · wf_extend · wf_args_shade · wf_shade[queue] … · wf_args_shadow ·
//   wf_shadow) × max_depth · wf_finish
//
// `wf_args_*` turn a queue's push counter into the next kernel's indirect dispatch (an empty
// queue dispatches no workgroup). wf_extend sorts the vertices it found by BSDF kind, one shade
// queue per kind and one for rays that left the scene; each shade queue has its own wf_shade
// pipeline (WF_SHADE_QUEUE), specialised to its one kind (BSDF_KINDS; none for the misses),
// so a shading SIMD group runs one model's code on all its lanes. A pass takes samples sample0 … sample0 + samples − 1 of every
// pixel of the tile, one slot each (slot = j · tile pixels + row · width + x for sample
// sample0 + j), and wf_finish adds each pixel's samples in sample order: with the megakernel's
// random numbers the image is the megakernel's bit for bit (test `wavefront_matches_megakernel`).

#import integrator/path
#import scene/bvh

// Queue numbers: extension rays, shadow rays, the vertices to shade of BSDF kind k
// (WF_SHADE_KIND0 + k, brdf/bsdf.wgsl KIND_*), the rays that found no surface (WF_SHADE_MISS).
const WF_EXT: u32 = 0u;
const WF_SHADOW: u32 = 1u;
const WF_SHADE_KIND0: u32 = 2u;
const WF_SHADE_MISS: u32 = 7u;
const WF_QUEUES: u32 = 8u;
// counters[WF_FROZEN + q]: the length of queue q as its consumer reads it.
const WF_FROZEN: u32 = 8u;
// The queue this wf_shade pipeline consumes (Rust: wavefront.rs, one pipeline per queue).
override WF_SHADE_QUEUE: u32 = WF_SHADE_MISS;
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
    eta_scale: f32,
    pad: u32,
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
// Push counters of the queues, then their frozen lengths (WF_FROZEN).
@group(1) @binding(7) var<storage, read_write> counters: array<atomic<u32>, 16>;
// One indirect dispatch (x, y, z) per queue: group 3, bound only by wf_args_*, as a buffer
// cannot be a dispatch's storage and its indirect arguments at once.
@group(3) @binding(0) var<storage, read_write> args: array<u32, 24>;

fn wf_pool() -> u32 {
    return arrayLength(&paths);
}

fn store_path(slot: u32, p: PathState) {
    let flags = select(0u, 1u, p.prev_delta) | select(0u, 2u, p.alive);
    paths[slot] = StoredPath(p.rng.key, p.o, p.rng.dim, p.d, p.prev_pdf, p.l, p.cur_mat, p.beta, p.bad, p.segment, flags, p.eta_scale, 0u);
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
    p.eta_scale = s.eta_scale;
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

// Invocation `i` of a queue's consumer: its slot, or WF_NO_HIT past the queue's length or at
// a padding entry.
fn queued(q: u32, i: u32) -> u32 {
    if i >= atomicLoad(&counters[WF_FROZEN + q]) {
        return WF_NO_HIT;
    }
    return queues[q * wf_pool() + i];
}

// Pixels of the tile this pass covers.
fn wf_pixels() -> u32 {
    return params.tile_rows * params.width;
}

// Slots this pass uses: every pixel of the tile, `samples` times.
fn wf_slots() -> u32 {
    return wf_pixels() * params.samples;
}

// The pass's samples of every pixel of the tile: their camera rays, queued for extension.
// Lavapipe hands each of its threads one contiguous block of a dispatch's workgroups, so the
// first extension queue lists the slots' 64-blocks in the Weyl order of pathtrace_main
// (block b at position (b · s) mod blocks, s = params.group_stride.x coprime to blocks): every
// thread's share spreads over the image instead of one taking the sky and the other the
// geometry. The queue is padded to whole blocks; a padding entry past the slots is WF_NO_HIT.
@compute @workgroup_size(64)
fn wf_begin(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = wf_slots();
    let blocks = (n + WF_GROUP - 1u) / WF_GROUP;
    if i >= blocks * WF_GROUP {
        return;
    }
    if i < n {
        let pixel = i % wf_pixels();
        store_path(i, path_begin(pixel % params.width, params.tile_y0 + pixel / params.width, params.sample0 + i / wf_pixels()));
    }
    let slot = (i / WF_GROUP * params.group_stride.x) % blocks * WF_GROUP + i % WF_GROUP;
    queues[WF_EXT * wf_pool() + i] = select(slot, WF_NO_HIT, slot >= n);
    if i == 0u {
        atomicStore(&counters[WF_EXT], blocks * WF_GROUP);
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
    for (var q = WF_SHADE_KIND0; q <= WF_SHADE_MISS; q++) {
        wf_args(q);
    }
}

@compute @workgroup_size(1)
fn wf_args_shadow() {
    wf_args(WF_SHADOW);
}

// Traces each queued extension ray to its nearest hit and queues the vertex for shading by the
// kind of its material (a miss to WF_SHADE_MISS).
@compute @workgroup_size(64)
fn wf_extend(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = queued(WF_EXT, gid.x);
    if slot == WF_NO_HIT {
        return;
    }
    let h = trace(paths[slot].o, paths[slot].d, PT_INF, false);
    hits[slot] = vec4<u32>(bitcast<u32>(h.t), select(WF_NO_HIT, h.triangle, h.found), bitcast<u32>(h.b1), bitcast<u32>(h.b2));
    var q = WF_SHADE_MISS;
    if h.found {
        q = WF_SHADE_KIND0 + min(materials[MATERIAL_ROWS * triangle_record(h.triangle).w].x, WF_SHADE_MISS - WF_SHADE_KIND0 - 1u);
    }
    push(q, slot);
}

// Shades each vertex of queue WF_SHADE_QUEUE (integrator/path.wgsl path_shade): queues its
// shadow ray, and its next segment while the path lives.
@compute @workgroup_size(64)
fn wf_shade(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = queued(WF_SHADE_QUEUE, gid.x);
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

// Adds each pixel's finished samples to its accumulator in sample order (a non-finite one is
// dropped and counted, as in pathtrace_main).
@compute @workgroup_size(64)
fn wf_finish(@builtin(global_invocation_id) gid: vec3<u32>) {
    let pixel = gid.x;
    if pixel >= wf_pixels() {
        return;
    }
    let index = params.tile_y0 * params.width + pixel;
    var acc = accum[index];
    for (var j = 0u; j < params.samples; j++) {
        acc = accumulate(acc, load_path(j * wf_pixels() + pixel), index);
    }
    accum[index] = acc;
}
