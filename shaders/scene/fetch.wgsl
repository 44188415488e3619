// The traversal's records, read with 64-bit words (SHADER_INT64). Rust: crates/gpu/src/pathtrace/
// gpu_scene.rs (triangles), bvh_pack.rs (nodes). The same bytes as scene/fetch_narrow.wgsl, which
// the host composes in instead (an import alias, crates/gpu/build.rs) on a device without
// 64-bit integers; the two define the same functions.
//
// Why 64-bit words: lavapipe loads a storage buffer at a divergent offset with a loop over the
// invocations of a SIMD group, testing each invocation's execution mask and bounds-checking
// each component; the same bytes in half the components cost about half the instructions.

#import scene/records

// Per triangle, in BVH leaf order, 64 bytes: A = (p0.xy, p0.z p1.x, p1.yz, p2.xy) and
// B = (p2.z 0, i0 i1, i2 material, 0), as u32 pairs (low word first; positions as f32 bits).
@group(0) @binding(4) var<storage, read> triangles: array<vec4<u64>>;
// GpuBvhNode i as one 32-byte word group: (head.xy, head.zw, tail.xy, tail.zw).
@group(0) @binding(5) var<storage, read> nodes: array<vec4<u64>>;

fn lo32(w: u64) -> u32 {
    return u32(w & 0xfffffffflu);
}

fn hi32(w: u64) -> u32 {
    return u32(w >> 32u);
}

// BVH node i (one load).
fn bvh_node(i: u32) -> GpuBvhNode {
    let n = nodes[i];
    return GpuBvhNode(vec4<u32>(lo32(n.x), hi32(n.x), lo32(n.y), hi32(n.y)), vec4<u32>(lo32(n.z), hi32(n.z), lo32(n.w), hi32(n.w)));
}

// Triangle t's corner positions (a 32-byte load and an 8-byte one).
fn triangle_corners(t: u32) -> Corners {
    let a = triangles[2u * t];
    let z = lo32(triangles[2u * t + 1u].x);
    return Corners(
        bitcast<vec3<f32>>(vec3<u32>(lo32(a.x), hi32(a.x), lo32(a.y))),
        bitcast<vec3<f32>>(vec3<u32>(hi32(a.y), lo32(a.z), hi32(a.z))),
        bitcast<vec3<f32>>(vec3<u32>(lo32(a.w), hi32(a.w), z)),
    );
}

// Triangle t's record (i0, i1, i2, material id).
fn triangle_record(t: u32) -> vec4<u32> {
    let b = triangles[2u * t + 1u];
    return vec4<u32>(lo32(b.y), hi32(b.y), lo32(b.z), hi32(b.z));
}

