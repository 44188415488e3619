// The material record of a hit or a fragment, loading only the fields its model reads.
// Needs the importer's `materials` binding: GpuMaterial's 272 bytes as 17 rows of vec4<u32>
// per material (array<vec4<u32>>: scene/bindings.wgsl, raster.wgsl).
//
// Why not `materials[index]`: the record holds a 128-byte energy table that only plastics and
// compensated conductors read, and the conductor constants; lavapipe copies a whole loaded
// record into per-lane memory, which cost the rasterizer 11 of its 57 ms per 1280×720 showcase
// frame (docs/PERFORMANCE.md). The fields a model does not read stay zero, so every value the
// BSDF computes is unchanged. Why rows: lavapipe loads a storage buffer at a per-invocation
// offset with a loop over the invocations per load, so five 16-byte rows cost less than the
// fourteen fields they hold, loaded one by one (docs/PERFORMANCE-render.md, session 9). The
// row offsets are GpuMaterial's (Rust test `material_rows_are_the_record_layout`).

#import brdf/bsdf

// Rows of one GpuMaterial in `materials`.
const MATERIAL_ROWS: u32 = 17u;

fn load_material(index: u32) -> GpuMaterial {
    let base = MATERIAL_ROWS * index;
    let r0 = materials[base];
    let r1 = materials[base + 1u];
    let r2 = bitcast<vec4<f32>>(materials[base + 2u]);
    let r3 = bitcast<vec4<f32>>(materials[base + 3u]);
    var m: GpuMaterial;
    m.kind = r0.x;
    m.distribution = r0.y;
    m.masking = r0.z;
    m.fresnel = r0.w;
    m.lambda_mode = r1.x;
    m.sampling = r1.y;
    m.multiscatter = r1.z;
    m.alpha_x = r2.x;
    m.alpha_y = r2.y;
    m.eta = r2.z;
    m.sigma = r2.w;
    m.reflectance = r3.xyz;
    m.e_avg = r3.w;
    m.scale = bitcast<vec3<f32>>(materials[base + 8u].xyz);
    let conductor = has_kind(KIND_CONDUCTOR) && m.kind == KIND_CONDUCTOR;
    if conductor {
        m.cond_eta = bitcast<vec3<f32>>(materials[base + 4u].xyz);
        m.cond_k = bitcast<vec3<f32>>(materials[base + 5u].xyz);
        m.f0 = bitcast<vec3<f32>>(materials[base + 6u].xyz);
        m.fms = bitcast<vec3<f32>>(materials[base + 7u].xyz);
    }
    if (has_kind(KIND_PLASTIC) && m.kind == KIND_PLASTIC) || (conductor && m.multiscatter != 0u) {
        // Unrolled: constant indices keep m.energy in registers.
        let e0 = bitcast<vec4<f32>>(materials[base + 9u]);
        let e1 = bitcast<vec4<f32>>(materials[base + 10u]);
        let e2 = bitcast<vec4<f32>>(materials[base + 11u]);
        let e3 = bitcast<vec4<f32>>(materials[base + 12u]);
        let e4 = bitcast<vec4<f32>>(materials[base + 13u]);
        let e5 = bitcast<vec4<f32>>(materials[base + 14u]);
        let e6 = bitcast<vec4<f32>>(materials[base + 15u]);
        let e7 = bitcast<vec4<f32>>(materials[base + 16u]);
        m.energy = array<f32, 32>(e0.x, e0.y, e0.z, e0.w, e1.x, e1.y, e1.z, e1.w, e2.x, e2.y, e2.z, e2.w, e3.x, e3.y, e3.z, e3.w, e4.x, e4.y, e4.z, e4.w, e5.x, e5.y, e5.z, e5.w, e6.x, e6.y, e6.z, e6.w, e7.x, e7.y, e7.z, e7.w);
    }
    return m;
}
