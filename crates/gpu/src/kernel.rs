//! The conformance compute pipeline: one dispatch over a batch of records.

use crate::buffer::{PassTimer, TimingSource, read_buffer, storage_buffer, uniform_buffer, wait};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::shader::{
    CONFORMANCE_ENTRY, CONFORMANCE_KERNEL, CONFORMANCE_WORKGROUP, Specialization, compose,
};
use bytemuck::{Pod, Zeroable};
use specula_brdf::gpu_layout::GpuMaterial;
use std::time::Duration;

/// One conformance input. Keep in sync with `struct Record` in `shaders/conformance.wgsl`.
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

/// One conformance output. Keep in sync with `struct ResultRecord` in
/// `shaders/conformance.wgsl`.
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

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    count: u32,
    row_stride: u32,
    pad: [u32; 2],
}

/// The compiled conformance pipeline.
pub struct ConformanceKernel {
    pipeline: wgpu::ComputePipeline,
}

fn scope_error(
    ctx: &GpuContext,
    guard: wgpu::ErrorScopeGuard,
    operation: &'static str,
) -> Result<(), GpuError> {
    let _ = ctx;
    match pollster::block_on(guard.pop()) {
        Some(e) => Err(GpuError::Wgpu {
            operation,
            message: e.to_string(),
        }),
        None => Ok(()),
    }
}

impl ConformanceKernel {
    /// Compiles `shaders/conformance.wgsl` with the BRDF library and the given specialisation.
    pub fn new(ctx: &GpuContext, spec: Specialization) -> Result<Self, GpuError> {
        let source = compose(CONFORMANCE_KERNEL);
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("conformance"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        let constants = spec.constants();
        let pipeline = ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("conformance"),
                layout: None,
                module: &module,
                entry_point: Some(CONFORMANCE_ENTRY),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            });
        scope_error(ctx, guard, "creating the conformance pipeline")?;
        Ok(Self { pipeline })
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

        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mat_buf = storage_buffer(ctx, "materials", materials, false);
        let rec_buf = storage_buffer(ctx, "records", records, false);
        let out_buf = storage_buffer(
            ctx,
            "results",
            &vec![GpuResult::zeroed(); records.len()],
            true,
        );
        let par_buf = uniform_buffer(ctx, "params", &params);
        let layout = self.pipeline.get_bind_group_layout(0);
        let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("conformance"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: mat_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: rec_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: out_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: par_buf.as_entire_binding(),
                },
            ],
        });
        let mut timer = PassTimer::new(ctx);
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("conformance"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("conformance"),
                timestamp_writes: timer.writes(),
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        timer.resolve(&mut enc);
        scope_error(ctx, guard, "encoding the conformance dispatch")?;
        timer.mark_submit();
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        let (elapsed, source) = timer.elapsed(ctx)?;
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
