//! The conformance compute pipeline: one dispatch over a batch of records, through the one
//! BSDF dispatch compiled with a [`Specialization`] exactly as the renderers compile it.
//!
//! The result buffer starts filled with [`SENTINEL`] words, so a record the kernel never
//! wrote reads as `s_valid = 0xffffffff` (and NaN values) and fails the comparison instead of
//! reading as f = 0, pdf = 0.

use crate::buffer::{TimingSource, read_buffer, storage_buffer, uniform_buffer};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::pipeline::{BindingDecl, ComputeKernel};
use crate::shader::{CONFORMANCE, CONFORMANCE_ENTRY, CONFORMANCE_WORKGROUP, Specialization};
use bytemuck::{Pod, Zeroable};
use specula_brdf::gpu_layout::GpuMaterial;
use std::time::Duration;

/// The fill word of the result buffer before the dispatch.
pub const SENTINEL: u32 = 0xffff_ffff;

/// The conformance kernel's bindings, group 0 (`shaders/conformance.wgsl`).
pub const CONFORMANCE_BINDINGS: [BindingDecl; 4] = [
    BindingDecl::storage("materials", 0, 0),
    BindingDecl::storage("records", 0, 1),
    BindingDecl::storage_rw("results", 0, 2),
    BindingDecl::uniform("params", 0, 3),
];

/// The conformance kernel's bind groups.
pub const CONFORMANCE_GROUPS: [&[BindingDecl]; 1] = [&CONFORMANCE_BINDINGS];

/// One conformance input (`struct Record` of `shaders/conformance.wgsl`; offsets checked by
/// `records_match_naga_layout`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Record {
    pub wo: [f32; 3],
    /// Index into the material array.
    pub material: u32,
    pub wi: [f32; 3],
    pub uc: f32,
    pub u: [f32; 2],
    pub pad: [f32; 2],
}

/// One conformance output (`struct ResultRecord` of `shaders/conformance.wgsl`; offsets checked
/// by `records_match_naga_layout`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuResult {
    pub f: [f32; 3],
    pub pdf: f32,
    pub s_wi: [f32; 3],
    pub s_pdf: f32,
    pub s_f: [f32; 3],
    pub s_flags: u32,
    pub s_weight: [f32; 3],
    pub s_valid: u32,
}

/// The conformance uniform (`struct Params` of `shaders/conformance.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Params {
    pub count: u32,
    pub row_stride: u32,
    pub pad: [u32; 2],
}

/// The compiled conformance pipeline.
pub struct ConformanceKernel {
    kernel: ComputeKernel,
    spec: Specialization,
}

impl ConformanceKernel {
    /// Compiles `shaders/conformance.wgsl` with the given specialisation.
    pub fn new(ctx: &GpuContext, spec: Specialization) -> Result<Self, GpuError> {
        let kernel = ComputeKernel::new(
            ctx,
            "conformance",
            &CONFORMANCE,
            CONFORMANCE_ENTRY,
            &CONFORMANCE_GROUPS,
            &spec.constants(),
        )?;
        Ok(Self { kernel, spec })
    }

    /// The specialisation this kernel was compiled with.
    pub fn spec(&self) -> Specialization {
        self.spec
    }

    /// Runs the kernel over `records`; returns the results and the pass duration.
    pub fn run(
        &self,
        ctx: &GpuContext,
        materials: &[GpuMaterial],
        records: &[Record],
    ) -> Result<(Vec<GpuResult>, Duration, TimingSource), GpuError> {
        if records.is_empty() {
            return Ok((Vec::new(), Duration::ZERO, TimingSource::WallClock));
        }
        if let Some(r) = records
            .iter()
            .find(|r| r.material as usize >= materials.len())
        {
            return Err(GpuError::InvalidInput(format!(
                "record names material {} of {}",
                r.material,
                materials.len()
            )));
        }
        let limits = ctx.device.limits();
        let out_bytes = (records.len() * std::mem::size_of::<GpuResult>()) as u64;
        let max_binding = limits.max_storage_buffer_binding_size;
        if out_bytes > max_binding {
            return Err(GpuError::TooLarge {
                what: "the result buffer",
                needed: out_bytes,
                limit: max_binding,
            });
        }
        let n = records.len() as u32;
        let groups = n.div_ceil(CONFORMANCE_WORKGROUP);
        let max_dim = limits.max_compute_workgroups_per_dimension.max(1);
        let gx = groups.min(max_dim);
        let gy = groups.div_ceil(gx);
        let params = Params {
            count: n,
            row_stride: gx * CONFORMANCE_WORKGROUP,
            pad: [0; 2],
        };

        let mat_buf = storage_buffer(ctx, "materials", materials, false);
        let rec_buf = storage_buffer(ctx, "records", records, false);
        let words = std::mem::size_of::<GpuResult>() / 4 * records.len();
        let out_buf = storage_buffer(ctx, "results", &vec![SENTINEL; words], true);
        let par_buf = uniform_buffer(ctx, "params", &params);
        let bind = self.kernel.bind_group(
            ctx,
            0,
            &[
                ("materials", &mat_buf),
                ("records", &rec_buf),
                ("results", &out_buf),
                ("params", &par_buf),
            ],
        )?;
        let (elapsed, source) = self.kernel.dispatch(ctx, &[&bind], [gx, gy, 1], true)?;
        let results = read_buffer(ctx, &out_buf, records.len())?;
        Ok((results, elapsed, source))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn record_layouts_match_wgsl() {
        assert_eq!(size_of::<Record>(), 48);
        assert_eq!(offset_of!(Record, wi), 16);
        assert_eq!(offset_of!(Record, u), 32);
        assert_eq!(size_of::<GpuResult>(), 64);
        assert_eq!(offset_of!(GpuResult, s_wi), 16);
        assert_eq!(offset_of!(GpuResult, s_f), 32);
        assert_eq!(offset_of!(GpuResult, s_weight), 48);
        assert_eq!(offset_of!(GpuResult, s_valid), 60);
    }
}
