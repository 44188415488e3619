// The traversal's records with 32-bit words: the form of scene/fetch.wgsl for a device without
// 64-bit integers (the host composes it in by an import alias, crates/gpu/build.rs). Same bytes,
// same functions; see scene/fetch.wgsl for the layout.

#import scene/records

// Per triangle, in BVH leaf order, four records: (p0.xyz, p1.x), (p1.yz, p2.xy),
// (p2.z, 0, i0, i1), (i2, material, 0, 0).
@group(0) @binding(4) var<storage, read> triangles: array<vec4<u32>>;
@group(0) @binding(5) var<storage, read> nodes: array<GpuBvhNode>;

// BVH node i.
fn bvh_node(i: u32) -> GpuBvhNode {
    return nodes[i];
}

// Triangle t's corner positions.
fn triangle_corners(t: u32) -> Corners {
    let a = triangles[4u * t];
    let b = triangles[4u * t + 1u];
    let z = triangles[4u * t + 2u].x;
    return Corners(bitcast<vec3<f32>>(a.xyz), bitcast<vec3<f32>>(vec3<u32>(a.w, b.xy)), bitcast<vec3<f32>>(vec3<u32>(b.zw, z)));
}

// Triangle t's record (i0, i1, i2, material id).
fn triangle_record(t: u32) -> vec4<u32> {
    let c = triangles[4u * t + 2u];
    let d = triangles[4u * t + 3u];
    return vec4<u32>(c.zw, d.xy);
}

