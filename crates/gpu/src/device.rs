//! Headless device creation.
//!
//! Adapter choice, in order: `SPECULA_ADAPTER=<substring>` (case-insensitive match on the
//! adapter name, error if nothing matches); otherwise a hardware adapter (discrete, integrated,
//! virtual), then a CPU Vulkan adapter (lavapipe), then a GL adapter (llvmpipe), then anything
//! else. The instance is built with `InstanceDescriptor::new_without_display_handle_from_env`,
//! so `WGPU_BACKEND=vulkan|gl` restricts the backends searched (it only works through the
//! `*_from_env` constructors). The chosen adapter is printed once per process to stderr.

use crate::error::GpuError;
use std::sync::Once;

/// A device, its queue and what was chosen.
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// True when the device was created with `TIMESTAMP_QUERY`.
    pub timestamps: bool,
}

static ANNOUNCE: Once = Once::new();

/// Preference rank of an adapter: lower is better.
fn rank(info: &wgpu::AdapterInfo) -> u32 {
    use wgpu::{Backend, DeviceType};
    match (info.device_type, info.backend) {
        (DeviceType::DiscreteGpu, _) => 0,
        (DeviceType::IntegratedGpu, _) => 1,
        (DeviceType::VirtualGpu, _) => 2,
        (DeviceType::Cpu, Backend::Vulkan) => 3,
        (_, Backend::Gl) => 4,
        _ => 5,
    }
}

impl GpuContext {
    /// Creates a device following the rules of the module doc.
    pub fn new() -> Result<Self, GpuError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Self, GpuError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapters = instance.enumerate_adapters(backends).await;
        let found: Vec<String> = adapters
            .iter()
            .map(|a| a.get_info())
            .map(|i| format!("{} ({:?})", i.name, i.backend))
            .collect();
        let wanted = std::env::var("SPECULA_ADAPTER")
            .ok()
            .filter(|s| !s.is_empty());
        let chosen = match &wanted {
            Some(sub) => {
                let sub_l = sub.to_lowercase();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&sub_l))
                    .ok_or_else(|| GpuError::NoAdapter {
                        detail: format!(
                            " matching SPECULA_ADAPTER=\"{sub}\" (available: {})",
                            list(&found)
                        ),
                    })?
            }
            None => adapters
                .into_iter()
                .min_by_key(|a| rank(&a.get_info()))
                .ok_or_else(|| GpuError::NoAdapter {
                    detail: format!(" (backends searched: {backends:?})"),
                })?,
        };
        let info = chosen.get_info();
        let timestamps = chosen.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let required_features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = chosen
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("specula"),
                required_features,
                required_limits: chosen.limits(),
                ..Default::default()
            })
            .await
            .map_err(|source| GpuError::RequestDevice {
                adapter: info.name.clone(),
                source,
            })?;
        ANNOUNCE.call_once(|| {
            eprintln!(
                "specula-gpu: adapter \"{}\" ({:?}, {:?})",
                info.name, info.backend, info.device_type
            );
        });
        Ok(Self {
            adapter: chosen,
            device,
            queue,
            info,
            timestamps,
        })
    }

    /// Wraps a device someone else created (e.g. eframe's wgpu renderer), so Specula's renderers
    /// share it with the UI. The device must have been requested with limits that fit the kernels
    /// (the path tracer binds 9 storage buffers: request the adapter's own limits).
    /// `timestamps` is read from the device's enabled features.
    pub fn from_existing(adapter: wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue) -> Self {
        let info = adapter.get_info();
        let timestamps = device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        Self {
            adapter,
            device,
            queue,
            info,
            timestamps,
        }
    }

    /// "name (backend)" for reports.
    pub fn describe(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }
}

fn list(found: &[String]) -> String {
    if found.is_empty() {
        "none".to_string()
    } else {
        found.join(", ")
    }
}
