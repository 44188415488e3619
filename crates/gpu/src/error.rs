//! The crate's error type.

/// Everything that can go wrong between adapter selection and readback.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter (or none matching `SPECULA_ADAPTER` / `WGPU_BACKEND`).
    #[error(
        "no GPU adapter found{detail}. Install a Vulkan driver — on Debian/Ubuntu \
         `apt-get install mesa-vulkan-drivers` provides lavapipe, a CPU Vulkan device — or check \
         SPECULA_ADAPTER / WGPU_BACKEND"
    )]
    NoAdapter {
        /// What was searched and what was found.
        detail: String,
    },
    /// The adapter refused to create a device.
    #[error("adapter `{adapter}` refused to create a device: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// A composed WGSL module does not parse.
    #[error("shader `{name}` does not parse:\n{message}")]
    ShaderParse { name: String, message: String },
    /// A composed WGSL module parses but does not validate.
    #[error("shader `{name}` does not validate:\n{message}")]
    ShaderValidation { name: String, message: String },
    /// wgpu reported a validation or out-of-memory error for an operation.
    #[error("wgpu error during {operation}: {message}")]
    Wgpu {
        operation: &'static str,
        message: String,
    },
    /// Mapping a buffer for readback failed.
    #[error("buffer readback failed: {0}")]
    Readback(String),
    /// Waiting for the device failed (device lost or timeout).
    #[error("waiting for the GPU failed: {0}")]
    Poll(String),
    /// A request is larger than the device limits allow.
    #[error("{what} needs {needed} bytes, the device allows {limit}")]
    TooLarge {
        what: &'static str,
        needed: u64,
        limit: u64,
    },
    /// A pipeline compiled on the background device failed.
    #[error("background pipeline compile: {0}")]
    Background(String),
    /// The inputs of a run are inconsistent (e.g. a record names a missing material).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// The scene's BVH does not fit the GPU node layout.
    #[error("invalid input: {0}")]
    Bvh(#[from] crate::pathtrace::bvh_pack::PackError),
    /// Writing a report failed.
    #[error("writing {path}: {message}")]
    Report { path: String, message: String },
}
