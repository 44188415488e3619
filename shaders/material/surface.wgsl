// The textured material: glTF texture values applied to the packed BSDF, the emission and the
// shading normal. Fed texel values (linear RGBA, 1 where a renderer has no texel), so the path
// tracer (which fetches from scene/textures.wgsl) and a rasterizer (which samples real
// textures) apply them the same way. Rust: crates/scene/src/material.rs (what is mapped),
// crates/brdf/src/gpu_layout.rs (GpuMaterialTextures).
//
// For glTF-mapped materials (MATERIAL_FLAG_TEXTURED_BSDF) the base colour (the texel times
// the interpolated COLOR_0, glTF 2.0 §3.9.2; each 1 where absent) multiplies the
// reflectance (Lambert / plastic base) and the Schlick F0, and metallicRoughness G multiplies
// the perceptual roughness (α · G², kept ≥ MIN_ALPHA for a rough lobe). The precomputed energy
// tables (plastic E(μ), conductor multiscatter) stay those of the factor values. The emissive
// texture multiplies the emission. The tangent-space normal map (xy · scale) perturbs the
// shading normal; a perturbed normal below the geometric one is ignored.

#import common/math
#import brdf/gpu_layout
#import brdf/microfacet

// False compiles vertex colours out (scenes without COLOR_0; set by both renderers' hosts).
override VERTEX_COLORS_COMPILED: bool = true;

// Are vertex colours compiled in?
fn vertex_colors_on() -> bool {
    return VERTEX_COLORS_COMPILED;
}

// Does the emission use the emissive texel?
fn surface_emission_textured(ext: GpuMaterialTextures) -> bool {
    return ext.emissive_texture != NO_TEXTURE && max3(ext.emission) > 0.0;
}

// Emission of the material with its emissive texel.
fn surface_emission(ext: GpuMaterialTextures, emissive: vec4<f32>) -> vec3<f32> {
    var le = ext.emission;
    if surface_emission_textured(ext) {
        le *= emissive.rgb;
    }
    return le;
}

// The material with its base colour (texel × COLOR_0) and metallic-roughness texel applied
// (glTF-mapped only).
fn surface_material(mat_in: GpuMaterial, ext: GpuMaterialTextures, base_color: vec4<f32>, metallic_roughness: vec4<f32>) -> GpuMaterial {
    var mat = mat_in;
    if (ext.flags & MATERIAL_FLAG_TEXTURED_BSDF) == 0u {
        return mat;
    }
    // Clamped to [0, 1]: a float COLOR_0 or texel above 1 would make the surface gain energy.
    let bc = clamp(base_color.rgb, vec3<f32>(0.0), vec3<f32>(1.0));
    mat.reflectance *= bc;
    mat.f0 *= bc;
    if ext.metallic_roughness_texture != NO_TEXTURE {
        let g = clamp(metallic_roughness.g, 0.0, 1.0);
        if mat.alpha_x > 0.0 {
            mat.alpha_x = max(mat.alpha_x * g * g, MIN_ALPHA);
        }
        if mat.alpha_y > 0.0 {
            mat.alpha_y = max(mat.alpha_y * g * g, MIN_ALPHA);
        }
    }
    return mat;
}

// Shading normal ns perturbed by the tangent-space normal texel, given the interpolated
// tangent t4 (xyz, handedness w); ns unchanged when degenerate or below the geometric normal ng.
fn surface_normal(ext: GpuMaterialTextures, normal: vec4<f32>, t4: vec4<f32>, ns: vec3<f32>, ng: vec3<f32>) -> vec3<f32> {
    let t = t4.xyz - ns * dot(ns, t4.xyz);
    let lt = dot(t, t);
    if !(lt > 1e-12) || !is_finite_f32(lt) {
        return ns;
    }
    let tn = t * inverseSqrt(lt);
    let bn = cross(ns, tn) * select(1.0, -1.0, t4.w < 0.0);
    var m = normal.xyz * 2.0 - 1.0;
    m = vec3<f32>(m.xy * ext.normal_scale, m.z);
    let n = tn * m.x + bn * m.y + ns * m.z;
    let ln = dot(n, n);
    if !(ln > 1e-12) || !is_finite_f32(ln) {
        return ns;
    }
    let nn = n * inverseSqrt(ln);
    if dot(nn, ng) <= 0.0 {
        return ns;
    }
    return nn;
}
