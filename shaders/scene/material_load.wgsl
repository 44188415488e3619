// The material record of a hit or a fragment, loading only the fields its model reads.
// Needs the importer's `materials` binding (array<GpuMaterial>: scene/bindings.wgsl, raster.wgsl).
//
// Why not `materials[index]`: the 272-byte record holds a 128-byte energy table that only
// plastics and compensated conductors read, and the conductor constants; lavapipe copies a
// whole loaded record into per-lane memory, which cost the rasterizer 11 of its 57 ms per
// 1280×720 showcase frame (docs/PERFORMANCE.md). The fields a model does not read stay zero,
// so every value the BSDF computes is unchanged.

#import brdf/bsdf

fn load_material(index: u32) -> GpuMaterial {
    var m: GpuMaterial;
    m.kind = materials[index].kind;
    m.distribution = materials[index].distribution;
    m.masking = materials[index].masking;
    m.fresnel = materials[index].fresnel;
    m.lambda_mode = materials[index].lambda_mode;
    m.sampling = materials[index].sampling;
    m.multiscatter = materials[index].multiscatter;
    m.alpha_x = materials[index].alpha_x;
    m.alpha_y = materials[index].alpha_y;
    m.eta = materials[index].eta;
    m.sigma = materials[index].sigma;
    m.reflectance = materials[index].reflectance;
    m.e_avg = materials[index].e_avg;
    m.scale = materials[index].scale;
    let conductor = has_kind(KIND_CONDUCTOR) && m.kind == KIND_CONDUCTOR;
    if conductor {
        m.cond_eta = materials[index].cond_eta;
        m.cond_k = materials[index].cond_k;
        m.f0 = materials[index].f0;
        m.fms = materials[index].fms;
    }
    if (has_kind(KIND_PLASTIC) && m.kind == KIND_PLASTIC) || (conductor && m.multiscatter != 0u) {
        m.energy = materials[index].energy;
    }
    return m;
}
