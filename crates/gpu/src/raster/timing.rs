//! Per-pass GPU timestamps of a raster frame ([`super::Rasterizer::set_pass_timing`]): a
//! timestamp query at the beginning and the end of each render pass (wgpu
//! `RenderPassTimestampWrites`, which needs only `TIMESTAMP_QUERY`), resolved after the frame
//! and read back after it completed, so the frame time itself does not include the readback.

use crate::buffer::read_buffer;
use crate::device::GpuContext;
use crate::error::GpuError;
use std::time::Duration;

/// Passes one frame can time (shadow maps, depth pre-pass, main, FXAA, display).
const MAX_PASSES: u32 = 8;

/// The query set of one frame's passes and the labels of the passes recorded so far.
pub struct PassTimer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    labels: Vec<&'static str>,
}

impl PassTimer {
    /// A timer, or `None` when the device was created without `TIMESTAMP_QUERY`.
    pub fn new(ctx: &GpuContext) -> Option<Self> {
        ctx.timestamps.then(|| Self {
            set: ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("raster pass timer"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * MAX_PASSES,
            }),
            resolve: ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("raster pass timer resolve"),
                size: 16 * u64::from(MAX_PASSES),
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            labels: Vec::new(),
        })
    }

    /// Starts a new frame (forgets the passes of the last one).
    pub fn begin_frame(&mut self) {
        self.labels.clear();
    }

    /// The `timestamp_writes` of the next pass, `label`; `None` once `MAX_PASSES` are used.
    pub fn pass(&mut self, label: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let i = self.labels.len() as u32;
        if i >= MAX_PASSES {
            return None;
        }
        self.labels.push(label);
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// Records the resolve of this frame's queries (after its last pass).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        let n = 2 * self.labels.len() as u32;
        if n > 0 {
            enc.resolve_query_set(&self.set, 0..n, &self.resolve, 0);
        }
    }

    /// The duration of each pass of the completed frame (end − beginning timestamp; zero when
    /// the driver reported an end before the beginning).
    pub fn read(&self, ctx: &GpuContext) -> Result<Vec<(&'static str, Duration)>, GpuError> {
        let t: Vec<u64> = read_buffer(ctx, &self.resolve, 2 * self.labels.len())?;
        let period = f64::from(ctx.queue.get_timestamp_period());
        Ok(self
            .labels
            .iter()
            .zip(t.chunks_exact(2))
            .map(|(&label, q)| {
                let ticks = q[1].saturating_sub(q[0]);
                (label, Duration::from_nanos((ticks as f64 * period) as u64))
            })
            .collect())
    }
}
