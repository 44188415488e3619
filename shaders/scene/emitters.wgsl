// Emissive triangles of the packed scene: emission (one-sided, on the side of the winding
// normal), the selection pmf (power alias table of crates/scene/src/emitter.rs, Walker 1977 /
// Vose 1991) and area sampling of a point, with solid-angle pdfs (pbrt-v4 §12.2).

#import material/surface
#import scene/bindings
#import scene/geometry
#import scene/textures

// Emission of material m at uv, its emissive texture applied when the scene has textures.
fn material_emission(m: u32, tc: TexCoords) -> vec3<f32> {
    let ext = material_ext[m];
    var texel = vec4<f32>(1.0);
    if textures_on() && surface_emission_textured(ext) {
        texel = material_texel(m, SLOT_EMISSIVE, ext.emissive_texture, tc);
    }
    return surface_emission(ext, texel);
}

// Selection probability of the emitter on triangle t (binary search; lights are sorted by
// triangle), 0 when it is not an emitter.
fn emitter_pmf(t: u32) -> f32 {
    var lo = 0u;
    var hi = scene_info.emitter_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        let m = lights[mid].triangle;
        if m == t {
            return lights[mid].pmf;
        }
        if m < t {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return 0.0;
}

// Solid-angle density of having sampled the point hit at distance dist along d on triangle t
// (winding normal cr), the emitters having been chosen with probability p_select.
fn emitter_hit_pdf(t: u32, cr: vec3<f32>, d: vec3<f32>, dist: f32, p_select: f32) -> f32 {
    let area = 0.5 * length(cr);
    let cos_l = -dot(cr, d) / length(cr);
    return p_select * emitter_pmf(t) / area * dist * dist / cos_l;
}

// A light sample: direction from the shading point, radiance, solid-angle pdf (0 = none) and
// the shadow ray's t_max.
struct LightSample {
    wi: vec3<f32>,
    radiance: vec3<f32>,
    pdf: f32,
    t_max: f32,
}

// Samples an emitter by the alias table (slot by u.x, biased coin by its fraction) and a
// point uniformly by area on it (u.yz, Turk 1990's square-root warp), seen from p; the
// emitters are chosen with probability p_select.
fn emitter_sample(u: vec3<f32>, p: vec3<f32>, p_select: f32) -> LightSample {
    var ls = LightSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, PT_INF);
    let n = scene_info.emitter_count;
    let xs = u.x * f32(n);
    let slot = min(u32(xs), n - 1u);
    var k = slot;
    if xs - f32(slot) >= lights[slot].alias_prob {
        k = lights[slot].alias_index;
    }
    let rec = lights[k];
    let ltri = triangle_record(rec.triangle);
    let corners = triangle_corners(rec.triangle);
    let q0 = corners.p0;
    let q1 = corners.p1;
    let q2 = corners.p2;
    let su = sqrt(u.y);
    let c0 = 1.0 - su;
    let c1 = u.z * su;
    let y = c0 * q0 + c1 * q1 + (1.0 - c0 - c1) * q2;
    let lcr = cross(q1 - q0, q2 - q0);
    let area = 0.5 * length(lcr);
    let to_l = y - p;
    let dist2 = dot(to_l, to_l);
    let dist = sqrt(dist2);
    ls.wi = to_l / dist;
    let cos_l = -dot(lcr, ls.wi) / length(lcr);
    if cos_l > 0.0 && dist > 0.0 {
        // y = c0 · q0 + c1 · q1 + c2 · q2: barycentrics (b1, b2) = (c1, c2).
        ls.radiance = material_emission(ltri.w, triangle_tex_coords(ltri, c1, 1.0 - c0 - c1));
        ls.pdf = p_select * rec.pmf / area * dist2 / cos_l;
        ls.t_max = dist * (1.0 - 1e-4);
    }
    return ls;
}
