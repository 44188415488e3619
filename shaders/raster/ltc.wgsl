// Polygonal area lights by linearly transformed cosines (Heitz, Dupuy, Hill & Neubelt 2016,
// "Real-Time Polygonal-Light Shading with Linearly Transformed Cosines"). The M⁻¹ tables are
// fitted by crates/lighting/src/ltc.rs from crates/brdf's own lobes (layout, fit and error
// there and in docs/raster-accuracy.md); raster.wgsl binds and interpolates them.
//
// In the LTC frame (t, b, n) of a shading point, with n the normal and wo in the (t, n) plane
// (paper §5.1), an isotropic lobe's normalised f cos θi / E(μo) is approximated by
//   D(ω) = D_o(M⁻¹ω / |M⁻¹ω|) |det M⁻¹| / |M⁻¹ω|³,   D_o(ω) = max(ω_z, 0) / π,
//          | a 0 b |
//   M⁻¹ =  | 0 1 0 |,
//          | c 0 d |
// and its integral over a polygon P is the clamped-cosine integral of M⁻¹P (paper eq. 10),
// in closed form after clipping M⁻¹P to the horizon z ≥ 0 (paper §4; Lambert / Arvo 1995
// eq. 7, the vector form factor):
//   ∫_P D dω = |F_z| / π,   F = ½ Σ_edges θ_e ĉ_e,   θ_e = ∠(v_e, v_e+1),
//   ĉ_e = normalize(v_e × v_e+1), v the clipped polygon's vertices (any length).
// With M⁻¹ = I the same sum is the projected solid angle Ω⊥ = |F_z| of P, the exact
// irradiance factor of a Lambertian surface, and F/|F| the direction the polygon's irradiance
// comes from (the direction at which the raster evaluates the near-constant diffuse lobes).
//
// Branch-free clipping without indexed local arrays: lavapipe spills a dynamically indexed
// `var` array to memory per lane.

// M⁻¹ (a, b, c, d) applied to v (layout above).
fn ltc_to_cosine(minv: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(minv.x * v.x + minv.y * v.z, v.y, minv.z * v.x + minv.w * v.z);
}

// θ ĉ of the edge u → w (unit vectors): (u × w) θ / sin θ, θ = acos(u · w), with θ / sin θ
// from Hill & Heitz's rational fit in x = u · w ("Real-Time Area Lighting: a Journey from
// Research to Production", SIGGRAPH 2016 course; the LTC sample code's IntegrateEdgeVec):
//   θ / (2π sin θ) ≈ (0.8543985 + 0.4965155 y + 0.0145206 y²) / (3.4175940 + 4.1616724 y + y²),
//   y = |x|, and 1 / (2 sin θ) − that for x < 0 (θ(x) = π − θ(−x)),
// relative error ≤ 1.5·10⁻⁶ over x ∈ (−1, 1) (checked in f64 on 2·10⁶ points), so no atan2 and
// no length of u × w (−2 ms of 37 per 1280×720 frame, docs/PERFORMANCE.md). Near θ = π it
// inherits f32's error in 1 − x² (10⁻³ at θ = π − 0.01: a point almost in the light's plane).
fn ltc_edge_vector(u: vec3<f32>, w: vec3<f32>) -> vec3<f32> {
    let x = dot(u, w);
    let y = abs(x);
    let v = (0.8543985 + (0.4965155 + 0.0145206 * y) * y) / (3.4175940 + (4.1616724 + y) * y);
    let theta_over_sin = 2.0 * PI * select(0.5 * inverseSqrt(max(1.0 - x * x, 1e-7)) - v, v, x > 0.0);
    return cross(u, w) * theta_over_sin;
}

// v / |v| (not finite when v = 0: the callers' vertices are never at the shading point, and
// their final finiteness check catches the rest).
fn ltc_unit(v: vec3<f32>) -> vec3<f32> {
    return v * inverseSqrt(dot(v, v));
}

// The part of the edge a → b on or above the horizon z = 0, as the unit segment (p, q) (p = q:
// none), and the unit direction x of the point where the edge crosses the horizon, leaving
// (a above, b below) or entering (a below, b above). `au`, `bu`: a and b normalised (each
// vertex is normalised once for its two edges).
struct LtcClippedEdge {
    p: vec3<f32>,
    q: vec3<f32>,
    x: vec3<f32>,
    leaves: bool,
    enters: bool,
}

fn ltc_clip_edge(a: vec3<f32>, b: vec3<f32>, au: vec3<f32>, bu: vec3<f32>) -> LtcClippedEdge {
    let da = a.z;
    let db = b.z;
    let a_up = da >= 0.0;
    let b_up = db >= 0.0;
    let denom = da - db;
    let crosses = a_up != b_up && denom != 0.0;
    let t = select(0.0, clamp(da / denom, 0.0, 1.0), crosses);
    // Off the crossing x is a itself, whose unit is known (and x could be 0 there).
    let x = select(au, ltc_unit(a + t * (b - a)), crosses);
    let p = select(x, au, a_up);
    let q = select(select(p, x, a_up), bu, b_up);
    return LtcClippedEdge(p, q, x, a_up && !b_up, !a_up && b_up);
}

// F = ½ Σ θ_e ĉ_e of the convex polygon (a, b, c, d) (vertices relative to the shading point,
// in the cosine space, in boundary order; a triangle repeats c as d, a zero-length edge that
// adds 0) clipped to z ≥ 0: the clipped edges plus, when it crosses the horizon, the horizon
// segment from where it leaves to where it re-enters (a plane cuts a convex polygon's boundary
// at most twice). Either winding: the caller takes |F_z| and orients F.
fn ltc_polygon_vector(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let au = ltc_unit(a);
    let bu = ltc_unit(b);
    let cu = ltc_unit(c);
    let du = ltc_unit(d);
    let ab = ltc_clip_edge(a, b, au, bu);
    let bc = ltc_clip_edge(b, c, bu, cu);
    let cd = ltc_clip_edge(c, d, cu, du);
    let da = ltc_clip_edge(d, a, du, au);
    var sum = ltc_edge_vector(ab.p, ab.q) + ltc_edge_vector(bc.p, bc.q) + ltc_edge_vector(cd.p, cd.q) + ltc_edge_vector(da.p, da.q);
    let exit = select(select(select(da.x, cd.x, cd.leaves), bc.x, bc.leaves), ab.x, ab.leaves);
    let entry = select(select(select(da.x, cd.x, cd.enters), bc.x, bc.enters), ab.x, ab.enters);
    if (ab.leaves || bc.leaves || cd.leaves || da.leaves) && (ab.enters || bc.enters || cd.enters || da.enters) {
        sum += ltc_edge_vector(exit, entry);
    }
    let f = 0.5 * sum;
    if !is_finite_vec3(f) {
        return vec3<f32>(0.0);
    }
    return f;
}

// The polygon mapped into the cosine space by M⁻¹.
fn ltc_polygon_cosine(minv: vec4<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    return ltc_polygon_vector(ltc_to_cosine(minv, a), ltc_to_cosine(minv, b), ltc_to_cosine(minv, c), ltc_to_cosine(minv, d));
}

// ∫ D dω of the LTC M⁻¹ over the polygon (a, b, c, d) in the LTC frame: |F_z(M⁻¹ P)| / π.
fn ltc_polygon_integral(minv: vec4<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> f32 {
    let f = ltc_polygon_cosine(minv, a, b, c, d);
    return min(abs(f.z) * FRAC_1_PI, 1.0);
}

// M ω_o: the inverse of M⁻¹ (its xz block [[a, b], [c, d]] inverted, 1 on y).
fn ltc_from_cosine(minv: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let det = minv.x * minv.w - minv.y * minv.z;
    return vec3<f32>(minv.w * v.x - minv.y * v.z, v.y * det, -minv.z * v.x + minv.x * v.z) / det;
}

// The LTC integral over the polygon (w) and the direction (xyz, LTC frame) the lobe receives
// the polygon's light from: the clipped polygon's vector form factor in the cosine space (the
// clamped cosine's centroid direction over M⁻¹P) mapped back by M. (0, 0, 1, 0) when none.
fn ltc_polygon_lobe(minv: vec4<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec4<f32> {
    let f = ltc_polygon_cosine(minv, a, b, c, d);
    let w = ltc_from_cosine(minv, f * sign(f.z));
    let l2 = dot(w, w);
    if !(l2 > 0.0) || !is_finite_f32(l2) {
        return vec4<f32>(0.0, 0.0, 1.0, 0.0);
    }
    return vec4<f32>(w * inverseSqrt(l2), min(abs(f.z) * FRAC_1_PI, 1.0));
}

// The LTC frame of a shading point: n, and t along wo's projection onto the tangent plane (any
// tangent when wo ∥ n, where the isotropic lobe is symmetric about n).
fn ltc_frame(n: vec3<f32>, wo: vec3<f32>) -> Frame {
    let tw = wo - n * dot(n, wo);
    let l2 = dot(tw, tw);
    if l2 > 1e-12 {
        let t = tw * inverseSqrt(l2);
        return Frame(t, cross(n, t), n);
    }
    return frame_from_normal(n);
}
