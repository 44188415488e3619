// Local shading frame helpers. Twin: crates/brdf/src/frame.rs
//
// z is the surface normal; `wo` points toward the viewer, `wi` toward the light, both away from
// the surface (pbrt-v4 convention). sin²θ = x² + y² (not 1 − cos²θ) keeps full relative
// precision near the pole; tan²θ = sin²θ / cos²θ is guarded at the horizon.
//
// The small helpers that stand in for glam (copysign, normalize, dot in glam's operation order)
// live here; π, the f32 limits and is_finite are in common/math.wgsl.

#import common/math

// Rust's f32::copysign: magnitude of x, sign bit of s (−0.0 counts as negative).
fn copysign(x: f32, s: f32) -> f32 {
    return bitcast<f32>((bitcast<u32>(x) & 0x7fffffffu) | (bitcast<u32>(s) & 0x80000000u));
}

// glam's Vec3::normalize, v · (1/√(v·v)), instead of WGSL normalize (which may use an
// approximate inverse square root).
fn normalize3(v: vec3<f32>) -> vec3<f32> {
    return v * (1.0 / sqrt(v.x * v.x + v.y * v.y + v.z * v.z));
}

// glam's Vec3::length_squared with the same summation order.
fn length_squared3(v: vec3<f32>) -> f32 {
    return v.x * v.x + v.y * v.y + v.z * v.z;
}

// glam's Vec3::dot with the same summation order.
fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// cos θ of a unit vector in the local frame.
fn cos_theta(w: vec3<f32>) -> f32 {
    return w.z;
}

// |cos θ|.
fn abs_cos_theta(w: vec3<f32>) -> f32 {
    return abs(w.z);
}

// sin²θ = x² + y².
fn sin2_theta(w: vec3<f32>) -> f32 {
    return w.x * w.x + w.y * w.y;
}

// tan²θ = sin²θ / cos²θ; +∞ on the horizon.
fn tan2_theta(w: vec3<f32>) -> f32 {
    let c2 = w.z * w.z;
    if c2 > 0.0 {
        return sin2_theta(w) / c2;
    }
    return f32_infinity();
}

// True when both directions lie strictly on the same side of the surface.
fn same_hemisphere(a: vec3<f32>, b: vec3<f32>) -> bool {
    return same_side(a.z, b.z);
}

// |cos θ| below which a direction is on the horizon, on neither side: f = pdf = 0 and no sample
// (products of two cosines below 1e-19 underflow, and GPUs flush them to 0). Twin: Rust
// frame::COS_HORIZON (the reasoning and what it drops are written there).
const COS_HORIZON: f32 = 1e-9;

// Is the cosine c on the horizon? NaN counts as on the horizon. Twin: Rust frame::on_horizon.
fn on_horizon(c: f32) -> bool {
    return !(abs(c) >= COS_HORIZON);
}

// a and b strictly on one side of the surface, off the horizon: a·b > 0 decided by the signs
// (the product underflows to 0 for e.g. two cosines of 1e-30). Twin: Rust frame::same_side.
fn same_side(a: f32, b: f32) -> bool {
    return (a >= COS_HORIZON && b >= COS_HORIZON) || (a <= -COS_HORIZON && b <= -COS_HORIZON);
}

// a and b strictly on opposite sides of the surface, off the horizon. Twin: Rust
// frame::opposite_sides.
fn opposite_sides(a: f32, b: f32) -> bool {
    return (a >= COS_HORIZON && b <= -COS_HORIZON) || (a <= -COS_HORIZON && b >= COS_HORIZON);
}

// Mirror reflection of w about the unit normal n: 2(w·n)n − w.
fn reflect(w: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return 2.0 * dot3(w, n) * n - w;
}

// Result of `refract`: Rust's Option<(Vec3, f32)>.
struct Refracted {
    wt: vec3<f32>,
    etap: f32,
    valid: bool,
}

// Refraction of wi through a surface with unit normal n and relative IOR
// eta = η(transmitted side) / η(incident side) (pbrt-v4 Refract). n is flipped to the side of
// wi; `valid` is false on total internal reflection.
fn refract(wi: vec3<f32>, n_in: vec3<f32>, eta_in: f32) -> Refracted {
    var n = n_in;
    var eta = eta_in;
    var cos_i = dot3(n, wi);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = max(1.0 - cos_i * cos_i, 0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return Refracted(vec3<f32>(0.0), 1.0, false);
    }
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let wt = -wi / eta + (cos_i / eta - cos_t) * n;
    return Refracted(wt, eta, true);
}

// Orthonormal basis (t, b) around a unit vector, (t, b, n) right-handed (Duff et al. 2017,
// "Building an Orthonormal Basis, Revisited", JCGT 6(1), listing 3).
fn orthonormal_basis(n: vec3<f32>) -> array<vec3<f32>, 2> {
    let sign = copysign(1.0, n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return array<vec3<f32>, 2>(
        vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        vec3<f32>(b, sign + n.y * n.y * a, -n.y),
    );
}

// A shading frame (tangent, bitangent, normal).
struct Frame {
    t: vec3<f32>,
    b: vec3<f32>,
    n: vec3<f32>,
}

// Frame around a unit normal with an arbitrary tangent.
fn frame_from_normal(n: vec3<f32>) -> Frame {
    let tb = orthonormal_basis(n);
    return Frame(tb[0], tb[1], n);
}

// World → local.
fn frame_to_local(f: Frame, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot3(v, f.t), dot3(v, f.b), dot3(v, f.n));
}

// Local → world.
fn frame_to_world(f: Frame, v: vec3<f32>) -> vec3<f32> {
    return f.t * v.x + f.b * v.y + f.n * v.z;
}
