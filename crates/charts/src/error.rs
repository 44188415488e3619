//! The error type of `specula-charts`.

use thiserror::Error;

/// What can go wrong while measuring or writing a chart.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ChartError {
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// plotters or the PNG encoder failed while drawing a chart.
    #[error("drawing {path}: {message}")]
    Draw { path: String, message: String },
    /// A GPU measurement failed (device, pipeline or dispatch).
    #[error("GPU measurement ({what}): {source}")]
    Gpu {
        what: &'static str,
        #[source]
        source: specula_gpu::GpuError,
    },
    /// A scene the renderer chart needs could not be loaded.
    #[error("loading the scene {path}: {message}")]
    Scene { path: String, message: String },
}
