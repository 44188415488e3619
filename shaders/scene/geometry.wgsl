// Triangle geometry of the packed scene: vertex attributes, barycentric interpolation, ray–
// triangle intersection and the shading point. Rust: crates/scene/src/bvh.rs
// (intersect_triangle, the same arithmetic), crates/gpu/src/pathtrace/gpu_scene.rs (packing).

#import common/math
#import scene/bindings
#import scene/fetch
#import scene/textures

// "No limit" for a ray's t_max.
const PT_INF: f32 = 3.0e38;

// Positions are not in `vertices`: they are in the triangle records (triangle_corners).
fn vertex_normal(i: u32) -> vec3<f32> {
    let b = 3u * i;
    return vec3<f32>(vertices[b], vertices[b + 1u], vertices[b + 2u]);
}

fn vertex_uv(i: u32) -> vec2<f32> {
    let b = 3u * scene_info.vertex_count + 2u * i;
    return vec2<f32>(vertices[b], vertices[b + 1u]);
}

fn vertex_tangent(i: u32) -> vec4<f32> {
    let b = 5u * scene_info.vertex_count + 4u * i;
    return vec4<f32>(vertices[b], vertices[b + 1u], vertices[b + 2u], vertices[b + 3u]);
}

// COLOR_0 of vertex i (SCENE_COLORS set).
fn vertex_color(i: u32) -> vec4<f32> {
    let b = 4u * i;
    return vec4<f32>(vertex_extra[b], vertex_extra[b + 1u], vertex_extra[b + 2u], vertex_extra[b + 3u]);
}

// TEXCOORD_1 of vertex i (SCENE_UV1 set).
fn vertex_uv1(i: u32) -> vec2<f32> {
    let b = select(0u, 4u * scene_info.vertex_count, (scene_info.flags & SCENE_COLORS) != 0u) + 2u * i;
    return vec2<f32>(vertex_extra[b], vertex_extra[b + 1u]);
}

// UV at barycentrics (b1, b2) of triangle tri.
fn triangle_uv(tri: vec4<u32>, b1: f32, b2: f32) -> vec2<f32> {
    return (1.0 - b1 - b2) * vertex_uv(tri.x) + b1 * vertex_uv(tri.y) + b2 * vertex_uv(tri.z);
}

// TEXCOORD_1 at barycentrics (b1, b2) of triangle tri; 0 without SCENE_UV1.
fn triangle_uv1(tri: vec4<u32>, b1: f32, b2: f32) -> vec2<f32> {
    if (scene_info.flags & SCENE_UV1) == 0u {
        return vec2<f32>(0.0);
    }
    return (1.0 - b1 - b2) * vertex_uv1(tri.x) + b1 * vertex_uv1(tri.y) + b2 * vertex_uv1(tri.z);
}

// The UV sets texture slots sample at barycentrics (b1, b2) of triangle tri (zero, and not read,
// when textures are off).
fn triangle_tex_coords(tri: vec4<u32>, b1: f32, b2: f32) -> TexCoords {
    var tc = TexCoords(vec2<f32>(0.0), vec2<f32>(0.0));
    if textures_on() {
        tc.uv0 = triangle_uv(tri, b1, b2);
        if UV_TRANSFORMS_COMPILED {
            tc.uv1 = triangle_uv1(tri, b1, b2);
        }
    }
    return tc;
}

// COLOR_0 at barycentrics (b1, b2) of triangle tri; 1 without SCENE_COLORS.
fn triangle_color(tri: vec4<u32>, b1: f32, b2: f32) -> vec4<f32> {
    if (scene_info.flags & SCENE_COLORS) == 0u {
        return vec4<f32>(1.0);
    }
    return (1.0 - b1 - b2) * vertex_color(tri.x) + b1 * vertex_color(tri.y) + b2 * vertex_color(tri.z);
}


// Winding normal (unnormalized; length = 2 · area) of triangle t.
fn triangle_cross(t: u32) -> vec3<f32> {
    let c = triangle_corners(t);
    return cross(c.p1 - c.p0, c.p2 - c.p0);
}

// Interpolated tangent (xyz, handedness w) at barycentrics (b1, b2) of triangle tri.
fn triangle_tangent(tri: vec4<u32>, b1: f32, b2: f32) -> vec4<f32> {
    let b0 = 1.0 - b1 - b2;
    return b0 * vertex_tangent(tri.x) + b1 * vertex_tangent(tri.y) + b2 * vertex_tangent(tri.z);
}

// Möller–Trumbore, the same arithmetic as crates/scene bvh::intersect_triangle. Branch-free
// (every test folded into one select): a device that predicates divergent branches (lavapipe)
// runs all of it anyway, and each early return would add mask bookkeeping.
fn intersect_triangle(o: vec3<f32>, d: vec3<f32>, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>, t_max: f32) -> vec3<f32> {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    let inv = 1.0 / det;
    let tv = o - p0;
    let b1 = dot(tv, pv) * inv;
    let qv = cross(tv, e1);
    let b2 = dot(d, qv) * inv;
    let t = dot(e2, qv) * inv;
    // The Rust tests, NaN included: b1 ∈ [0, 1], and not (b2 < 0 or b1 + b2 > 1).
    let inside = b1 >= 0.0 && b1 <= 1.0 && !(b2 < 0.0 || b1 + b2 > 1.0);
    let hit = det != 0.0 && is_finite_f32(det) && inside && t > 0.0 && t < t_max;
    return select(vec3<f32>(-1.0, 0.0, 0.0), vec3<f32>(t, b1, b2), hit);
}


// Origin offset off the surface along the geometric normal, to the side of `dir`.
fn offset_origin(p: vec3<f32>, ng: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    let scale = 2e-5 * (1.0 + max(max(abs(p.x), abs(p.y)), abs(p.z)));
    return p + ng * select(-scale, scale, dot(dir, ng) > 0.0);
}

// A surface point: position, geometric normal ng turned to the side of the interpolated
// shading normal ns.
struct Vertex {
    p: vec3<f32>,
    ng: vec3<f32>,
    ns: vec3<f32>,
}

// The shading point at barycentrics (b1, b2) of triangle t.
fn surface_point(t: u32, b1: f32, b2: f32) -> Vertex {
    let tri = triangle_record(t);
    let c = triangle_corners(t);
    let p0 = c.p0;
    let p1 = c.p1;
    let p2 = c.p2;
    let b0 = 1.0 - b1 - b2;
    let p = b0 * p0 + b1 * p1 + b2 * p2;
    var ng = normalize(cross(p1 - p0, p2 - p0));
    var ns = b0 * vertex_normal(tri.x) + b1 * vertex_normal(tri.y) + b2 * vertex_normal(tri.z);
    let ls = dot(ns, ns);
    if ls > 0.0 && is_finite_f32(ls) {
        ns = ns * inverseSqrt(ls);
    } else {
        ns = ng;
    }
    if dot(ng, ns) < 0.0 {
        ng = -ng;
    }
    return Vertex(p, ng, ns);
}
