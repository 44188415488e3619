// CPU–GPU conformance kernel (crates/gpu/src/conformance.rs runs the same records through
// specula-brdf). One invocation per record: eval f and pdf at (wo, wi), then sample at
// (wo, uc, u), through the one dispatch of brdf/bsdf.wgsl compiled with the same override
// constants as the renderers. Record / ResultRecord: crates/gpu/src/kernel.rs (layouts checked
// against this file through naga).

#import brdf/bsdf

struct Record {
    wo: vec3<f32>,
    material: u32,
    wi: vec3<f32>,
    uc: f32,
    u: vec2<f32>,
    pad: vec2<f32>,
}

struct ResultRecord {
    f: vec3<f32>,
    pdf: f32,
    s_wi: vec3<f32>,
    s_pdf: f32,
    s_f: vec3<f32>,
    s_flags: u32,
    s_weight: vec3<f32>,
    s_valid: u32,
}

struct Params {
    count: u32,
    // Invocations per row of the 2D dispatch (workgroups in x × WORKGROUP_SIZE).
    row_stride: u32,
    pad: vec2<u32>,
}

@group(0) @binding(0) var<storage, read> materials: array<GpuMaterial>;
@group(0) @binding(1) var<storage, read> records: array<Record>;
@group(0) @binding(2) var<storage, read_write> results: array<ResultRecord>;
@group(0) @binding(3) var<uniform> params: Params;

@compute @workgroup_size(64)
fn conformance_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let index = gid.y * params.row_stride + gid.x;
    if index >= params.count {
        return;
    }
    let rec = records[index];
    let mat = materials[rec.material];
    let f = bsdf_eval(mat, rec.wo, rec.wi);
    let pdf = bsdf_pdf(mat, rec.wo, rec.wi);
    let s = bsdf_sample(mat, rec.wo, rec.uc, rec.u);
    results[index] = ResultRecord(f, pdf, s.wi, s.pdf, s.f, s.flags, s.weight, select(0u, 1u, s.valid));
}

// Cost entries (crates/charts/src/gpu_cost.rs times them for the approximation chart). Each
// invocation evaluates COST_RECORDS records in turn from a small table (`params.count` records,
// cache-resident) and stores their sum once, so the result traffic is 1/COST_RECORDS of a
// record per eval; the invocation count is the length of `results`. `eval_cost_main` calls
// `bsdf_eval`; `copy_cost_main` does the same loads, indexing and store without the eval, and
// its time is subtracted so that what is left is the evaluation's own cost.
const COST_RECORDS: u32 = 16u;

@compute @workgroup_size(64)
fn eval_cost_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let index = gid.y * params.row_stride + gid.x;
    if index >= arrayLength(&results) {
        return;
    }
    var f = vec3<f32>(0.0);
    for (var j = 0u; j < COST_RECORDS; j++) {
        let rec = records[(index * COST_RECORDS + j) % params.count];
        f += bsdf_eval(materials[rec.material], rec.wo, rec.wi);
    }
    results[index].f = f;
}

@compute @workgroup_size(64)
fn copy_cost_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let index = gid.y * params.row_stride + gid.x;
    if index >= arrayLength(&results) {
        return;
    }
    var f = vec3<f32>(0.0);
    for (var j = 0u; j < COST_RECORDS; j++) {
        let rec = records[(index * COST_RECORDS + j) % params.count];
        f += rec.wo * materials[rec.material].alpha_x + rec.wi;
    }
    results[index].f = f;
}
