// BVH traversal of the packed scene (crates/scene/src/bvh.rs builds the binned-SAH tree and
// flattens it depth first; BvhNode is in scene/records.wgsl).

#import scene/bindings
#import scene/records
#import scene/geometry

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
// Each stack entry keeps the entry distance its slab test gave when it was pushed: a popped
// entry farther than the nearest hit so far is dropped without loading its node (the same
// test as re-running the slab with the shortened t_max: tn ≤ min(tf, t) ⇔ tn ≤ t, as tn ≤ tf
// held at the push), so each node is loaded and slab-tested once, by its parent.
fn trace(o: vec3<f32>, d: vec3<f32>, t_max_in: f32, any_hit: bool) -> Hit {
    var hit = Hit(t_max_in, 0u, 0.0, 0.0, false);
    if scene_info.triangle_count == 0u {
        return hit;
    }
    let inv = 1.0 / d;
    var stack: array<u32, PT_STACK>;
    var stack_t: array<f32, PT_STACK>;
    var sp = 0u;
    let t_root = slab(nodes[0], o, inv, hit.t);
    if t_root < 0.0 {
        return hit;
    }
    stack[0] = 0u;
    stack_t[0] = t_root;
    sp = 1u;
    while sp > 0u {
        sp -= 1u;
        if stack_t[sp] > hit.t {
            continue;
        }
        let node = nodes[stack[sp]];
        if node.count > 0u {
            for (var t = node.left_or_first; t < node.left_or_first + node.count; t += 1u) {
                let r = intersect_triangle(o, d, triangle_corner(t, 0u), triangle_corner(t, 1u), triangle_corner(t, 2u), hit.t);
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
                    stack_t[sp] = tr;
                    stack[sp + 1u] = l;
                    stack_t[sp + 1u] = tl;
                } else {
                    stack[sp] = l;
                    stack_t[sp] = tl;
                    stack[sp + 1u] = l + 1u;
                    stack_t[sp + 1u] = tr;
                }
                sp += 2u;
            } else if tl >= 0.0 {
                stack[sp] = l;
                stack_t[sp] = tl;
                sp += 1u;
            } else if tr >= 0.0 {
                stack[sp] = l + 1u;
                stack_t[sp] = tr;
                sp += 1u;
            }
        }
    }
    return hit;
}
