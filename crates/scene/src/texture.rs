//! Decoded textures. glTF images (PNG, JPEG) are decoded to RGBA8; the `srgb` flag records
//! whether the texel values are sRGB-encoded (baseColor, emissive) or linear (metallicRoughness,
//! normal), so the GPU can pick an `*-srgb` format or decode in the shader.

use crate::error::SceneError;
use std::path::Path;

/// Largest accepted texture, in texels.
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 26;

/// Texel storage.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum TextureData {
    /// 8-bit RGBA, row-major, row 0 at the top of the image (glTF UV (0, 0) is the top left).
    Rgba8(Vec<[u8; 4]>),
    /// Linear f32 RGBA.
    RgbaF32(Vec<[f32; 4]>),
}

/// Texture wrap mode (glTF sampler `wrapS`/`wrapT`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

/// A decoded texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Texel values are sRGB-encoded (decode to linear before use).
    pub srgb: bool,
    pub wrap: [Wrap; 2],
    pub data: TextureData,
}

/// sRGB → linear (IEC 61966-2-1).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Does a JPEG's last scan end with the end-of-image marker FF D9 (ITU-T T.81 §B.2.1)? The
/// decoder fills a scan whose entropy-coded data ends early with grey and reports no error, so
/// a truncated file would be read silently. FF D9 cannot occur inside entropy-coded data (an FF
/// byte there is followed by 00 or a restart marker D0–D7), and an EXIF thumbnail's own FF D9
/// comes before the main image's start-of-scan FF DA.
fn jpeg_complete(bytes: &[u8]) -> bool {
    let last = |m: u8| bytes.windows(2).rposition(|w| w == [0xFF, m]);
    match (last(0xDA), last(0xD9)) {
        (Some(sos), Some(eoi)) => eoi > sos,
        _ => false,
    }
}

impl Texture {
    /// Decodes PNG or JPEG bytes (format guessed from the content).
    pub(crate) fn decode(
        bytes: &[u8],
        name: String,
        path: &Path,
        index: usize,
    ) -> Result<Self, SceneError> {
        let bad = |message: String| SceneError::Image {
            path: path.to_path_buf(),
            index,
            message,
        };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(format!("cannot read image data: {e}")))?;
        match reader.format() {
            None => return Err(bad("unknown image format (expected PNG or JPEG)".into())),
            Some(image::ImageFormat::Jpeg) if !jpeg_complete(bytes) => {
                return Err(bad(
                    "truncated JPEG: no end-of-image marker (FFD9) after the last scan".into(),
                ));
            }
            _ => {}
        }
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(MAX_TEXTURE_TEXELS * 4);
        reader.limits(limits);
        let (w, h) = reader
            .into_dimensions()
            .map_err(|e| bad(format!("corrupt image header: {e}")))?;
        if u64::from(w) * u64::from(h) > MAX_TEXTURE_TEXELS {
            return Err(SceneError::TooLarge {
                path: path.to_path_buf(),
                what: "texture texel",
                count: u64::from(w) * u64::from(h),
                limit: MAX_TEXTURE_TEXELS,
            });
        }
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(format!("cannot read image data: {e}")))?;
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(MAX_TEXTURE_TEXELS * 16);
        reader.limits(limits);
        let img = reader
            .decode()
            .map_err(|e| bad(format!("corrupt image: {e}")))?;
        let rgba = img.into_rgba8();
        let (width, height) = rgba.dimensions();
        let data = TextureData::Rgba8(rgba.pixels().map(|p| p.0).collect());
        Ok(Self {
            name,
            width,
            height,
            srgb: false,
            wrap: [Wrap::Repeat; 2],
            data,
        })
    }

    /// Mean linear RGB over all texels (sRGB decoded when `srgb`).
    pub fn mean_linear_rgb(&self) -> [f32; 3] {
        let mut acc = [0.0f64; 3];
        let n = match &self.data {
            TextureData::Rgba8(px) => {
                let lut: Vec<f32> = (0..256)
                    .map(|i| {
                        let c = i as f32 / 255.0;
                        if self.srgb { srgb_to_linear(c) } else { c }
                    })
                    .collect();
                for p in px {
                    for k in 0..3 {
                        acc[k] += f64::from(lut[p[k] as usize]);
                    }
                }
                px.len()
            }
            TextureData::RgbaF32(px) => {
                for p in px {
                    for k in 0..3 {
                        acc[k] += f64::from(p[k]);
                    }
                }
                px.len()
            }
        };
        let n = n.max(1) as f64;
        acc.map(|a| (a / n) as f32)
    }

    /// Bytes on the GPU (4 per RGBA8 texel, 16 per RGBA f32 texel).
    pub fn gpu_bytes(&self) -> u64 {
        match &self.data {
            TextureData::Rgba8(p) => p.len() as u64 * 4,
            TextureData::RgbaF32(p) => p.len() as u64 * 16,
        }
    }
}
