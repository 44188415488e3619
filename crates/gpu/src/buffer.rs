//! Buffer helpers (bytemuck), readback and timing.

use crate::device::GpuContext;
use crate::error::GpuError;
use bytemuck::Pod;
use std::time::{Duration, Instant};
use wgpu::util::DeviceExt;

/// A storage buffer initialised from a slice of `Pod` values (at least 4 bytes, so that an empty
/// slice still binds).
pub fn storage_buffer<T: Pod>(
    ctx: &GpuContext,
    label: &str,
    data: &[T],
    writable: bool,
) -> wgpu::Buffer {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    let usage = wgpu::BufferUsages::STORAGE
        | wgpu::BufferUsages::COPY_DST
        | if writable {
            wgpu::BufferUsages::COPY_SRC
        } else {
            wgpu::BufferUsages::empty()
        };
    if bytes.is_empty() {
        return ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: 16,
            usage,
            mapped_at_creation: false,
        });
    }
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage,
        })
}

/// A zeroed read-write storage buffer of `bytes` bytes (wgpu zero-initialises a buffer before
/// its first use), created under an out-of-memory error scope: nothing is staged on the host,
/// and an allocation the device cannot make is [`GpuError::Wgpu`] naming `operation`, not a panic
/// of wgpu's uncaptured-error handler. The caller checks `bytes` against the device limits.
pub fn zeroed_storage_buffer(
    ctx: &GpuContext,
    label: &'static str,
    operation: &'static str,
    bytes: u64,
) -> Result<wgpu::Buffer, GpuError> {
    zeroed_buffer_with(ctx, label, operation, bytes, wgpu::BufferUsages::empty())
}

/// [`zeroed_storage_buffer`] with the `extra` usages too (e.g. `INDIRECT` for dispatch
/// arguments a kernel writes).
pub fn zeroed_buffer_with(
    ctx: &GpuContext,
    label: &'static str,
    operation: &'static str,
    bytes: u64,
    extra: wgpu::BufferUsages,
) -> Result<wgpu::Buffer, GpuError> {
    let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC
            | extra,
        mapped_at_creation: false,
    });
    crate::pipeline::pop_scope(guard, operation)?;
    Ok(buffer)
}

/// A uniform buffer holding one `Pod` value.
pub fn uniform_buffer<T: Pod>(ctx: &GpuContext, label: &str, value: &T) -> wgpu::Buffer {
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::bytes_of(value),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        })
}

/// Blocks until all submitted work is done.
pub fn wait(ctx: &GpuContext) -> Result<(), GpuError> {
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Poll(e.to_string()))
}

/// Copies `count` values of `T` from the start of `src` (a `COPY_SRC` buffer) to the host.
/// A staging buffer the device cannot allocate ([`GpuError::Wgpu`]) or a host vector the
/// process cannot reserve ([`GpuError::Readback`]) is an error, not a panic or an abort.
pub fn read_buffer<T: Pod>(
    ctx: &GpuContext,
    src: &wgpu::Buffer,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    let size = (count * std::mem::size_of::<T>()) as u64;
    if size == 0 {
        return Ok(Vec::new());
    }
    let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    crate::pipeline::pop_scope(guard, "allocating a readback buffer")?;
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
    enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
    ctx.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    wait(ctx)?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let out = {
        let view = staging
            .get_mapped_range(..)
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let mut out: Vec<T> = Vec::new();
        out.try_reserve_exact(count)
            .map_err(|e| GpuError::Readback(format!("{size} bytes of host memory: {e}")))?;
        out.extend(
            view.chunks_exact(std::mem::size_of::<T>())
                .map(bytemuck::pod_read_unaligned::<T>),
        );
        out
    };
    staging.unmap();
    Ok(out)
}

/// How a duration was measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    /// GPU timestamp queries around the compute pass.
    Timestamp,
    /// Host wall clock around submit + wait.
    WallClock,
}

/// Timestamp queries around one compute pass, when the device has them.
pub struct PassTimer {
    set: Option<(wgpu::QuerySet, wgpu::Buffer)>,
    start: Instant,
}

impl PassTimer {
    /// Starts a timer (query set when the device has `TIMESTAMP_QUERY`).
    pub fn new(ctx: &GpuContext) -> Self {
        let set = ctx.timestamps.then(|| {
            let qs = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timer"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            });
            let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass timer resolve"),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (qs, buf)
        });
        Self {
            set,
            start: Instant::now(),
        }
    }

    /// The `timestamp_writes` of the pass.
    pub fn writes(&self) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.set
            .as_ref()
            .map(|(qs, _)| wgpu::ComputePassTimestampWrites {
                query_set: qs,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            })
    }

    /// Records the resolve into the encoder (call after the pass, before `finish`).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        if let Some((qs, buf)) = &self.set {
            enc.resolve_query_set(qs, 0..2, buf, 0);
        }
    }

    /// Restarts the wall clock (call right before submit).
    pub fn mark_submit(&mut self) {
        self.start = Instant::now();
    }

    /// The pass duration (after the work completed). Falls back to the wall clock when the
    /// timestamps are missing or zero (some drivers report 0 for unsupported queries).
    pub fn elapsed(&self, ctx: &GpuContext) -> Result<(Duration, TimingSource), GpuError> {
        let wall = self.start.elapsed();
        if let Some((_, buf)) = &self.set {
            let t: Vec<u64> = read_buffer(ctx, buf, 2)?;
            let period = f64::from(ctx.queue.get_timestamp_period());
            if t.len() == 2 && t[1] > t[0] {
                let ns = (t[1] - t[0]) as f64 * period;
                return Ok((Duration::from_nanos(ns as u64), TimingSource::Timestamp));
            }
        }
        Ok((wall, TimingSource::WallClock))
    }
}
