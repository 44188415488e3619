// BVH traversal of the packed scene (crates/scene/src/bvh.rs builds the binned-SAH tree and
// flattens it depth first; crates/gpu/src/pathtrace/bvh_pack.rs packs GpuBvhNode, in
// scene/records.wgsl).

#import scene/bindings
#import scene/records
#import scene/geometry
#import scene/fetch

// Traversal stack entries (the host refuses BVHs deeper than PT_STACK − 2: MAX_BVH_DEPTH).
const PT_STACK: u32 = 64u;

// The nearest hit of a ray: distance, triangle (leaf order), barycentrics (b1, b2).
struct Hit {
    t: f32,
    triangle: u32,
    b1: f32,
    b2: f32,
    found: bool,
}

// Entry distance of the slab test of the box (c + q_lo · step, c + q_hi · step) in ray space
// (c = bvh_lo − o), or −1 when it is missed within (0, t_max).
fn slab(c: vec3<f32>, step: vec3<f32>, q_lo: vec3<f32>, q_hi: vec3<f32>, inv: vec3<f32>, t_max: f32) -> f32 {
    let t0 = (c + q_lo * step) * inv;
    let t1 = (c + q_hi * step) * inv;
    let lo = min(t0, t1);
    let hi = max(t0, t1);
    let tn = max(max(max(lo.x, lo.y), lo.z), 0.0);
    let tf = min(min(min(hi.x, hi.y), hi.z), t_max);
    return select(-1.0, tn, tn <= tf);
}

// The low and high 16 bits of three words, as f32: (w0.lo, w0.hi, w1.lo) and (w1.hi, w2.lo,
// w2.hi) are a child box's quantised min and max (GpuBvhNode).
fn box_min(w0: u32, w1: u32) -> vec3<f32> {
    return vec3<f32>(f32(w0 & 0xffffu), f32(w0 >> 16u), f32(w1 & 0xffffu));
}

fn box_max(w1: u32, w2: u32) -> vec3<f32> {
    return vec3<f32>(f32(w1 >> 16u), f32(w2 & 0xffffu), f32(w2 >> 16u));
}

// Stack traversal, nearer child first. `any_hit` stops at the first hit (shadow rays).
// A node holds its two children's boxes (16-bit coordinates in the scene's frame, rounded
// outwards; crates/gpu/src/pathtrace/bvh_pack.rs), so an interior node tests both children from
// its own 32 bytes, and their references, so a leaf's triangles are known without a load.
// The nearer child hit is visited next without a stack round trip; the farther one is pushed
// with the entry distance its slab test gave, and a popped entry farther than the nearest hit
// so far is dropped without loading its node (the same test as re-running the slab with the
// shortened t_max: tn ≤ min(tf, t) ⇔ tn ≤ t, as tn ≤ tf held at the push).
// The top entry of the stack lives in registers (`top`), only older entries in the arrays: on a
// device that predicates divergent branches (lavapipe) each array access costs one masked
// scalar access per lane, while a branch no lane takes is skipped, so a push reaches the
// arrays only when the top is taken, and a pop only when it is not. One store site per array.
// Measured with 1 to 6 register entries (docs/PERFORMANCE-render.md, session 11): one is the
// cheapest, since every further entry adds a select per push and per pop on all lanes.
fn trace(o: vec3<f32>, d: vec3<f32>, t_max_in: f32, any_hit: bool) -> Hit {
    var hit = Hit(t_max_in, 0u, 0.0, 0.0, false);
    if scene_info.triangle_count == 0u {
        return hit;
    }
    let inv = 1.0 / d;
    let c = scene_info.bvh_lo - o;
    let step = scene_info.bvh_step;
    if slab(c, step, vec3<f32>(0.0), vec3<f32>(65535.0), inv, hit.t) < 0.0 {
        return hit;
    }
    // The stack's top entry (reference, entry distance), when `have_top`.
    var top = 0u;
    var top_t = 0.0;
    var have_top = false;
    // The entries below the top (bottom first).
    var stack: array<u32, PT_STACK>;
    var stack_t: array<f32, PT_STACK>;
    var sp = 0u;
    // The reference of the node to visit next, when `have_node` (the root first).
    var node = scene_info.bvh_root;
    var have_node = true;
    loop {
        if !have_node {
            var entry_t: f32;
            if have_top {
                node = top;
                entry_t = top_t;
                have_top = false;
            } else {
                if sp == 0u {
                    break;
                }
                sp -= 1u;
                entry_t = stack_t[sp];
                node = stack[sp];
            }
            if entry_t > hit.t {
                continue;
            }
        }
        have_node = false;
        if node >= PT_LEAF_REF {
            // A leaf: its triangles are in the reference, no record to load.
            let first = node & ((1u << PT_LEAF_FIRST_BITS) - 1u);
            let end = first + ((node >> PT_LEAF_FIRST_BITS) & PT_LEAF_COUNT_MASK) + 1u;
            for (var t = first; t < end; t += 1u) {
                let c = triangle_corners(t);
                let r = intersect_triangle(o, d, c.p0, c.p1, c.p2, hit.t);
                if r.x > 0.0 {
                    hit = Hit(r.x, t, r.y, r.z, true);
                    if any_hit {
                        return hit;
                    }
                }
            }
        } else {
            let n = bvh_node(node);
            let head = n.head;
            let tail = n.tail;
            let tl = slab(c, step, box_min(head.z, head.w), box_max(head.w, tail.x), inv, hit.t);
            let tr = slab(c, step, box_min(tail.y, tail.z), box_max(tail.z, tail.w), inv, hit.t);
            let hit_l = tl >= 0.0;
            let hit_r = tr >= 0.0;
            // Left is the nearer when it is hit and the right is missed or not nearer.
            let left_near = hit_l && (!hit_r || tl <= tr);
            node = select(head.y, head.x, left_near);
            have_node = hit_l || hit_r;
            if hit_l && hit_r {
                // The farther child becomes the top; the old top goes to the arrays, which
                // cannot overflow: the host refuses BVHs deeper than PT_STACK − 2.
                if have_top {
                    stack[sp] = top;
                    stack_t[sp] = top_t;
                    sp += 1u;
                }
                top = select(head.x, head.y, left_near);
                top_t = select(tl, tr, left_near);
                have_top = true;
            }
        }
    }
    return hit;
}
