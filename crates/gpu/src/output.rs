//! Image output of a render, for the CLI and the editor: EXR (linear float RGB, the pixel
//! estimates as rendered) or PNG (8-bit sRGB of the exposed, tonemapped value), written to a
//! hidden temporary name beside the destination and renamed into place, so a failure never
//! leaves a partial file.
//!
//! Display transform: `specula_lighting::tonemap` (2^EV exposure, [`Tonemap::Filmic`] — Hill's
//! ACES fit, the default — or [`Tonemap::Clamp`], then the sRGB transfer function, IEC
//! 61966-2-1; non-finite values become 0), the twin of `shaders/common/tonemap.wgsl`, which the
//! rasterizer's display pass runs.

use crate::pathtrace::RenderImage;
use std::path::Path;

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The extension is neither `.exr` nor `.png`.
    #[error("{path}: unsupported output extension (expected .exr or .png)")]
    Extension { path: String },
    /// The destination is a directory.
    #[error("{path}: cannot write the output: is a directory")]
    IsDirectory { path: String },
    /// Creating, encoding or renaming the file failed.
    #[error("{path}: cannot write the output: {message}")]
    Write { path: String, message: String },
}

/// The file format, from the extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Exr,
    Png,
}

impl Format {
    /// `.exr` or `.png` (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("exr") => Ok(Self::Exr),
            Some("png") => Ok(Self::Png),
            _ => Err(OutputError::Extension {
                path: path.display().to_string(),
            }),
        }
    }
}

/// How linear radiance becomes a display value in [0, 1] (8-bit outputs only): the one display
/// transform of both renderers, `specula_lighting::tonemap` (default: the filmic curve).
pub use specula_lighting::tonemap::Tonemap;

/// Display settings of an 8-bit output.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Display {
    /// Exposure in stops (the value is scaled by 2^EV).
    pub exposure: f32,
    pub tonemap: Tonemap,
}

pub use specula_lighting::tonemap::srgb_encode;

/// 8-bit sRGB of the exposed, tonemapped pixels (RGB interleaved); non-finite values become 0.
pub fn to_srgb8(pixels: &[[f32; 3]], display: Display) -> Vec<u8> {
    specula_lighting::tonemap::display_image(pixels, display.exposure, display.tonemap)
}

/// Hidden temporary sibling of `out` (same directory, so the rename is atomic).
pub use specula_scene::atomic::temp_path;

fn write_error(out: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError::Write {
        path: out.display().to_string(),
        message: e.to_string(),
    }
}

/// Checks, before a render starts, that `out` has a known format and that its directory
/// accepts a file.
pub fn check_output(out: &Path) -> Result<Format, OutputError> {
    let format = Format::from_path(out)?;
    if out.is_dir() {
        return Err(OutputError::IsDirectory {
            path: out.display().to_string(),
        });
    }
    let tmp = temp_path(out);
    std::fs::File::create(&tmp).map_err(|e| write_error(out, e))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(format)
}

/// Writes `image` (its per-pixel means) to `out` through a temporary file renamed into place.
pub fn write_image(
    image: &RenderImage,
    out: &Path,
    format: Format,
    display: Display,
) -> Result<(), OutputError> {
    write_pixels(
        &image.mean(),
        (image.width, image.height),
        out,
        format,
        display,
    )
}

/// Writes linear RGB `pixels` (`width` × `height`, row-major from the top) to `out` through a
/// temporary file renamed into place (the rasterizer's readback and the path tracer's means).
pub fn write_pixels(
    pixels: &[[f32; 3]],
    (width, height): (u32, u32),
    out: &Path,
    format: Format,
    display: Display,
) -> Result<(), OutputError> {
    let (w, h) = (width as usize, height as usize);
    // Encoded in memory, then written whole: an encoder writing through its own buffered file
    // drops the error of its last flush (a full disk gave a 0-byte PNG and exit 0).
    let mut bytes = std::io::Cursor::new(Vec::new());
    match format {
        Format::Exr => {
            use exr::prelude::*;
            let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
                let c = pixels[p.y() * w + p.x()];
                (c[0], c[1], c[2])
            });
            Image::from_channels((w, h), channels)
                .write()
                .to_buffered(&mut bytes)
                .map_err(|e| write_error(out, e))?;
        }
        Format::Png => image::write_buffer_with_format(
            &mut bytes,
            &to_srgb8(pixels, display),
            width,
            height,
            image::ExtendedColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| write_error(out, e))?,
    }
    // Temporary file, fsync, rename, directory fsync: a killed process leaves the old file or
    // the new one (`specula_scene::atomic`, tested by killing a writer mid-write).
    specula_scene::atomic::write_bytes_atomic(out, bytes.get_ref()).map_err(|e| write_error(out, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_clamps_and_encodes() {
        let d = |ev| Display {
            exposure: ev,
            tonemap: Tonemap::Clamp,
        };
        assert_eq!(to_srgb8(&[[0.0, 1.0, 4.0]], d(0.0)), vec![0, 255, 255]);
        assert_eq!(to_srgb8(&[[0.25, f32::NAN, -1.0]], d(1.0)), vec![188, 0, 0]);
    }

    #[test]
    fn output_extension_is_checked() {
        assert_eq!(Format::from_path(Path::new("a.exr")).unwrap(), Format::Exr);
        assert_eq!(Format::from_path(Path::new("a.PNG")).unwrap(), Format::Png);
        let msg = Format::from_path(Path::new("a.jpg"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("a.jpg"), "{msg}");
    }
}
