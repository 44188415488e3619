//! The GPU figure of `specula bench brdf --gpu`: the fused `bsdf_eval_pdf` of
//! `shaders/brdf/bsdf.wgsl` over a batch of direction pairs (`shaders/bench_brdf.wgsl`), one
//! invocation per pair, compiled with the material's [`Specialization`] as the renderers
//! compile it.
//!
//! Timing: the buffers are uploaded and the pipeline compiled before the clock starts; each
//! repetition is one dispatch over the whole batch, timed by GPU timestamps around the pass
//! when the device has them, else by the host wall clock from submit to completion (the
//! [`TimingSource`] says which); the figure is the fastest repetition.

use crate::buffer::{TimingSource, read_buffer, storage_buffer, uniform_buffer};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pipeline::{BindingDecl, ComputeKernel};
use crate::shader::{BENCH_BRDF, Specialization};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use specula_brdf::gpu_layout::GpuMaterial;
use std::time::Duration;

/// Entry point of `shaders/bench_brdf.wgsl`.
pub const BENCH_BRDF_ENTRY: &str = "bench_brdf_main";

/// Workgroup size (`@workgroup_size` in `bench_brdf.wgsl`).
pub const BENCH_BRDF_WORKGROUP: u32 = 64;

/// The kernel's bindings, group 0.
pub const BENCH_BRDF_BINDINGS: [BindingDecl; 4] = [
    BindingDecl::storage("materials", 0, 0),
    BindingDecl::storage("pairs", 0, 1),
    BindingDecl::storage_rw("results", 0, 2),
    BindingDecl::uniform("params", 0, 3),
];

/// The kernel's bind groups.
pub const BENCH_BRDF_GROUPS: [&[BindingDecl]; 1] = [&BENCH_BRDF_BINDINGS];

/// One input pair (`struct Pair` of `bench_brdf.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Pair {
    pub wo: [f32; 3],
    pub pad0: f32,
    pub wi: [f32; 3],
    pub pad1: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    count: u32,
    row_stride: u32,
    pad: [u32; 2],
}

/// What one run measured.
#[derive(Clone, Debug)]
pub struct BrdfBench {
    /// Mevals/s of the fastest repetition.
    pub mevals: f64,
    /// Its duration.
    pub best: Duration,
    pub repetitions: usize,
    pub timing: TimingSource,
    /// (f.r, f.g, f.b, pdf) per pair, read back after the runs.
    pub results: Vec<[f32; 4]>,
}

/// Evaluates `material` at every pair, `repetitions` times (≥ 1), and reports the fastest.
pub fn run(
    ctx: &GpuContext,
    material: &GpuMaterial,
    pairs: &[(Vec3, Vec3)],
    repetitions: usize,
) -> Result<BrdfBench, GpuError> {
    if pairs.is_empty() {
        return Err(GpuError::InvalidInput("no direction pairs".into()));
    }
    let spec = Specialization::for_materials(std::slice::from_ref(material));
    let kernel = ComputeKernel::new(
        ctx,
        "bench_brdf",
        &BENCH_BRDF,
        BENCH_BRDF_ENTRY,
        &BENCH_BRDF_GROUPS,
        &spec.constants(),
    )?;
    let limits = ctx.device.limits();
    let out_bytes = (pairs.len() * 16) as u64;
    if out_bytes > limits.max_storage_buffer_binding_size {
        return Err(GpuError::TooLarge {
            what: "the result buffer",
            needed: out_bytes,
            limit: limits.max_storage_buffer_binding_size,
        });
    }
    let n = u32::try_from(pairs.len())
        .map_err(|_| GpuError::InvalidInput(format!("{} pairs", pairs.len())))?;
    let groups = n.div_ceil(BENCH_BRDF_WORKGROUP);
    let gx = groups.min(limits.max_compute_workgroups_per_dimension.max(1));
    let gy = groups.div_ceil(gx);
    let params = Params {
        count: n,
        row_stride: gx * BENCH_BRDF_WORKGROUP,
        pad: [0; 2],
    };
    let packed: Vec<Pair> = pairs
        .iter()
        .map(|(o, i)| Pair {
            wo: o.to_array(),
            pad0: 0.0,
            wi: i.to_array(),
            pad1: 0.0,
        })
        .collect();
    let mat_buf = storage_buffer(ctx, "materials", std::slice::from_ref(material), false);
    let pair_buf = storage_buffer(ctx, "pairs", &packed, false);
    let out_buf = storage_buffer(ctx, "results", &vec![[0.0f32; 4]; pairs.len()], true);
    let par_buf = uniform_buffer(ctx, "params", &params);
    let bind = kernel.bind_group(
        ctx,
        0,
        &[
            ("materials", &mat_buf),
            ("pairs", &pair_buf),
            ("results", &out_buf),
            ("params", &par_buf),
        ],
    )?;
    let mut best = Duration::MAX;
    let mut timing = TimingSource::WallClock;
    for _ in 0..repetitions.max(1) {
        let (t, source) = kernel.dispatch(ctx, &[&bind], [gx, gy, 1], true)?;
        if t < best {
            best = t;
            timing = source;
        }
    }
    let results: Vec<[f32; 4]> = read_buffer(ctx, &out_buf, pairs.len())?;
    Ok(BrdfBench {
        mevals: f64::from(n) / best.as_secs_f64().max(1e-12) / 1e6,
        best,
        repetitions: repetitions.max(1),
        timing,
        results,
    })
}
