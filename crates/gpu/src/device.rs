//! Headless device creation.
//!
//! Adapter choice, in order: `SPECULA_ADAPTER=<substring>` (case-insensitive match on the
//! adapter name, error if nothing matches); otherwise a hardware adapter (discrete, integrated,
//! virtual), then a CPU Vulkan adapter (lavapipe), then a GL adapter (llvmpipe), then anything
//! else. The instance is built with `InstanceDescriptor::new_without_display_handle_from_env`,
//! so `WGPU_BACKEND=vulkan|gl` restricts the backends searched (it only works through the
//! `*_from_env` constructors). The chosen adapter and its driver (`AdapterInfo::driver` and
//! `driver_info`, e.g. "llvmpipe, Mesa 25.0.7") are printed once per process to stderr.
//!
//! Headless: without `WGPU_BACKEND`, only the Vulkan (and Metal/DX12) backends are searched
//! first; the GL backend — which initialises EGL, i.e. window-system code — is created only
//! when that finds no adapter. (The `XDG_RUNTIME_DIR` error lines a headless command used to
//! print came from Mesa's Vulkan device-select layer connecting to Wayland, not from EGL:
//! [`HEADLESS_ENV`] is what the CLI sets to keep that layer out.)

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

/// Environment a headless process sets before its first Vulkan instance: disables Mesa's
/// implicit `VK_LAYER_MESA_device_select` layer (its `disable_environment`), which connects to
/// the Wayland and X servers to find the display's GPU — printing `error: XDG_RUNTIME_DIR is
/// invalid or not set` twice when there is none. Adapter choice does not need it: `rank` and
/// `SPECULA_ADAPTER` decide. Not applied when the user already set `NODEVICE_SELECT` or chose
/// a device with `MESA_VK_DEVICE_SELECT`. Setting the environment is the caller's job (it is
/// only sound before other threads exist), see `crates/cli/src/main.rs`.
pub const HEADLESS_ENV: (&str, &str) = ("NODEVICE_SELECT", "1");

/// True when [`HEADLESS_ENV`] should be applied to this process's environment.
pub fn headless_env_wanted() -> bool {
    std::env::var_os(HEADLESS_ENV.0).is_none()
        && std::env::var_os("MESA_VK_DEVICE_SELECT").is_none()
}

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
        let from_env = wgpu::Backends::from_env().is_some();
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let mut backends = desc.backends;
        if !from_env {
            backends = wgpu::Backends::PRIMARY;
        }
        let mut adapters = Self::enumerate(desc, backends).await;
        if adapters.is_empty() && !from_env {
            // No Vulkan adapter: fall back to GL (EGL) and anything else wgpu offers.
            backends = wgpu::Backends::all();
            let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            adapters = Self::enumerate(desc, backends).await;
        }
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
        let mut required_features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        // 64-bit integers where offered: the path tracer reads its records with 64-bit words
        // then (pathtrace::RecordFetch).
        required_features |= chosen.features() & wgpu::Features::SHADER_INT64;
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
                "specula-gpu: adapter \"{}\" ({:?}, {:?}), driver {}",
                info.name,
                info.backend,
                info.device_type,
                driver(&info)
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

    async fn enumerate(
        mut desc: wgpu::InstanceDescriptor,
        backends: wgpu::Backends,
    ) -> Vec<wgpu::Adapter> {
        desc.backends = backends;
        wgpu::Instance::new(desc).enumerate_adapters(backends).await
    }

    /// "name (backend), driver" for reports, e.g.
    /// `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan), llvmpipe Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)`.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}), {}",
            self.info.name,
            self.info.backend,
            driver(&self.info)
        )
    }

    /// The driver and its version (`AdapterInfo::driver` + `driver_info`).
    pub fn driver(&self) -> String {
        driver(&self.info)
    }
}

/// `driver driver_info` of an adapter ("unknown driver" when the backend reports neither).
fn driver(info: &wgpu::AdapterInfo) -> String {
    let s = format!("{} {}", info.driver, info.driver_info);
    let s = s.trim();
    if s.is_empty() {
        "unknown driver".to_string()
    } else {
        s.to_string()
    }
}

fn list(found: &[String]) -> String {
    if found.is_empty() {
        "none".to_string()
    } else {
        found.join(", ")
    }
}
