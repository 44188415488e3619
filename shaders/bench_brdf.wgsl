// Throughput kernel of `specula bench brdf --gpu` (crates/gpu/src/bench_brdf.rs): one
// invocation per direction pair, the fused bsdf_eval_pdf of brdf/bsdf.wgsl (what the path
// tracer calls at each next-event vertex), f and pdf written out. The same inputs as the CPU
// batch figure: pairs read from a buffer, results written to one.

#import brdf/bsdf

struct Pair {
    wo: vec3<f32>,
    pad0: f32,
    wi: vec3<f32>,
    pad1: f32,
}

struct Params {
    count: u32,
    // Invocations per row of the 2D dispatch (workgroups in x × 64).
    row_stride: u32,
    pad: vec2<u32>,
}

@group(0) @binding(0) var<storage, read> materials: array<GpuMaterial>;
@group(0) @binding(1) var<storage, read> pairs: array<Pair>;
@group(0) @binding(2) var<storage, read_write> results: array<vec4<f32>>;
@group(0) @binding(3) var<uniform> params: Params;

@compute @workgroup_size(64)
fn bench_brdf_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let index = gid.y * params.row_stride + gid.x;
    if index >= params.count {
        return;
    }
    let p = pairs[index];
    let e = bsdf_eval_pdf(materials[0], p.wo, p.wi);
    results[index] = vec4<f32>(e.f, e.pdf);
}
