//! The renderers' own wgpu device.
//!
//! Each viewport worker renders on a device of its own, requested from the adapter eframe
//! chose (seen through an instance of the worker's own, [`own_adapter`]), instead of sharing
//! eframe's device and queue: lavapipe executes a queue's
//! submissions in order on the CPU, so on a shared queue the UI's frame was presented only
//! after the raster frame (200–420 ms) or path-tracing slice submitted before it. With a queue
//! per device the UI's submissions never wait behind a render; the worker reads its image back
//! and the UI uploads it into its egui texture (docs/PERFORMANCE.md, the editor section).
//!
//! The device records its loss (the wgpu device-lost callback: a driver reset, an out-of-memory
//! kill, or [`WorkerDevice::destroy`] as a test's fault injection) and the first uncaptured
//! error (instead of wgpu's default handler, which panics); the worker reports either and
//! recreates its device and renderers.

use specula_gpu::GpuContext;

/// Nice value of the viewport workers' threads (Linux), unless `SPECULA_EDITOR_WORKER_NICE`
/// says otherwise (0 disables it).
pub const WORKER_NICE: i32 = 10;

/// Lowers the calling thread's CPU priority to [`WORKER_NICE`] (Linux: the nice value is per
/// thread, and threads inherit it from the thread that creates them). Called on a viewport
/// worker before it creates its device, so that lavapipe's rasterizer threads of that device
/// (created with it) inherit it too: on a CPU driver the UI's own frame then runs first and the
/// renders take the rest of the CPU. Elsewhere a no-op.
#[cfg_attr(
    target_os = "linux",
    expect(
        unsafe_code,
        reason = "libc::setpriority has no safe wrapper in std; the call takes no pointers"
    )
)]
pub fn lower_thread_priority() {
    #[cfg(target_os = "linux")]
    {
        let nice = std::env::var("SPECULA_EDITOR_WORKER_NICE")
            .ok()
            .and_then(|v| v.parse::<i32>().ok())
            .unwrap_or(WORKER_NICE)
            .clamp(0, 19);
        if nice > 0 {
            // SAFETY: setpriority with PRIO_PROCESS and who = 0 changes the calling thread's
            // nice value on Linux; it takes no pointers and fails harmlessly (EACCES, ignored).
            unsafe {
                libc::setpriority(libc::PRIO_PROCESS, 0, nice);
            }
        }
    }
}
use std::sync::{Arc, Mutex, PoisonError};

/// Where a device's loss is recorded (the first reason).
pub type LossSlot = Arc<Mutex<Option<String>>>;

/// A device of the worker's own, with its loss recorded.
pub struct WorkerDevice {
    pub ctx: GpuContext,
    lost: LossSlot,
}

/// Another handle on `ctx`'s adapter, device and queue (wgpu handles are reference counted).
pub fn share(ctx: &GpuContext) -> GpuContext {
    GpuContext {
        adapter: ctx.adapter.clone(),
        device: ctx.device.clone(),
        queue: ctx.queue.clone(),
        info: ctx.info.clone(),
        timestamps: ctx.timestamps,
    }
}

/// The same physical adapter as `adapter` (name, vendor, device, backend) seen through a new
/// wgpu instance of the worker's own, or `adapter` itself when none matches or
/// `SPECULA_EDITOR_WORKER_INSTANCE=shared`.
///
/// Why: lavapipe (llvmpipe) has one rasterizer and thread pool per *screen*, i.e. per Vulkan
/// instance's physical device, shared by every device and queue made from it: on eframe's
/// instance the UI's draw waited behind the viewport's draws in that pool whatever the device.
/// A new instance gives the worker its own screen, rasterizer and threads — created on the
/// worker thread, so they also inherit its lower priority ([`lower_thread_priority`]).
pub fn own_adapter(adapter: &wgpu::Adapter) -> wgpu::Adapter {
    if std::env::var("SPECULA_EDITOR_WORKER_INSTANCE").as_deref() == Ok("shared") {
        return adapter.clone();
    }
    let info = adapter.get_info();
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    let backends = wgpu::Backends::from(info.backend);
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    pollster::block_on(instance.enumerate_adapters(backends))
        .into_iter()
        .find(|a| {
            let i = a.get_info();
            i.name == info.name
                && i.vendor == info.vendor
                && i.device == info.device
                && i.backend == info.backend
        })
        .unwrap_or_else(|| adapter.clone())
}

impl WorkerDevice {
    /// Requests a device on [`own_adapter`]`(adapter)` with the adapter's own limits (the path
    /// tracer binds 9 storage buffers, more than wgpu's default 8) and `TIMESTAMP_QUERY` when
    /// offered.
    pub fn new(adapter: &wgpu::Adapter) -> Result<Self, String> {
        Self::with_loss_slot(adapter, LossSlot::default())
    }

    /// As [`Self::new`], the loss recorded in `lost` (which the caller keeps: the path
    /// tracer's second device, made on `LiveRender`'s compile thread, reports through it).
    pub fn with_loss_slot(adapter: &wgpu::Adapter, lost: LossSlot) -> Result<Self, String> {
        let adapter = &own_adapter(adapter);
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("specula-editor viewport"),
            required_features: if timestamps {
                wgpu::Features::TIMESTAMP_QUERY
            } else {
                wgpu::Features::empty()
            },
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| format!("could not create the viewport's GPU device: {e}"))?;
        let l = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            let text = match reason {
                wgpu::DeviceLostReason::Destroyed => format!("destroyed ({message})"),
                wgpu::DeviceLostReason::Unknown => message,
            };
            l.lock()
                .unwrap_or_else(PoisonError::into_inner)
                .get_or_insert(text);
        });
        // Errors outside an error scope would panic in wgpu's default handler; after a loss
        // every call fails this way. Record the first, so the worker reports it.
        let errors = lost.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            errors
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .get_or_insert_with(|| format!("uncaptured GPU error: {e}"));
        }));
        Ok(Self {
            ctx: GpuContext::from_existing(adapter.clone(), device, queue),
            lost,
        })
    }

    /// Why the device is unusable, once it is (lost, destroyed, or an uncaptured error).
    pub fn lost(&self) -> Option<String> {
        // Deliver the device-lost callback if the loss happened since the last call.
        let _ = self.ctx.device.poll(wgpu::PollType::Poll);
        self.lost
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Destroys the device (fault injection: what a driver reset does to it).
    pub fn destroy(&self) {
        self.ctx.device.destroy();
    }
}
