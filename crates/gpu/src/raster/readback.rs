//! Reading the main pass back: linear radiance and the NaN guard.
//!
//! The main pass writes alpha 1 for every finite fragment and −(1 + material) for a fragment
//! whose shaded value was not finite (its colour is then black; `shaders/raster.wgsl`). After
//! the MSAA resolve a pixel with any such sample has alpha < 1, and an interior pixel keeps the
//! exact code, so one scan of the readback counts them and names the first one.

use crate::device::GpuContext;
use crate::error::GpuError;

/// Pixels whose shaded value was not finite in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NonFinite {
    /// How many pixels had at least one non-finite sample.
    pub count: u32,
    /// The first such pixel in row-major order from the top-left: (x, y).
    pub first_pixel: Option<(u32, u32)>,
    /// The material index of the first pixel (`None` when its samples mixed several
    /// fragments, e.g. at an MSAA edge; materials beyond 2046 read as 2046).
    pub first_material: Option<u32>,
}

/// A linear RGB image read back from the main pass, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct HdrImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
    /// The NaN guard's report for this frame.
    pub non_finite: NonFinite,
}

/// The material of a NaN-guard alpha code −(1 + m), if it is one exactly.
fn material_of(alpha: f32) -> Option<u32> {
    let m = -alpha - 1.0;
    (m >= 0.0 && m.fract() == 0.0).then_some(m as u32)
}

/// Decodes rows of `Rgba16Float` texels (`row` bytes apart) into an [`HdrImage`].
pub fn decode(data: &[u8], width: u32, height: u32, row: usize) -> HdrImage {
    let mut pixels = Vec::with_capacity((width * height) as usize);
    let mut non_finite = NonFinite::default();
    for y in 0..height as usize {
        let r = &data[y * row..y * row + 8 * width as usize];
        for (x, px) in r.chunks_exact(8).enumerate() {
            let c = |k: usize| half::f16::from_le_bytes([px[2 * k], px[2 * k + 1]]).to_f32();
            pixels.push([c(0), c(1), c(2)]);
            let alpha = c(3);
            if alpha < 1.0 {
                if non_finite.count == 0 {
                    non_finite.first_pixel = Some((x as u32, y as u32));
                    non_finite.first_material = material_of(alpha);
                }
                non_finite.count += 1;
            }
        }
    }
    HdrImage {
        width,
        height,
        pixels,
        non_finite,
    }
}

impl HdrImage {
    /// The RMS difference from `other` of the display-like value c / (1 + c) per channel
    /// (negative values as 0; bounded, so a highlight does not dominate), over every pixel and
    /// channel: the error measure of the anti-aliasing and interactive-quality figures in
    /// docs/PERFORMANCE.md. `None` when the sizes differ or the images are empty.
    pub fn display_rms(&self, other: &HdrImage) -> Option<f64> {
        let same = (self.width, self.height) == (other.width, other.height);
        if !same || self.pixels.is_empty() || self.pixels.len() != other.pixels.len() {
            return None;
        }
        let display = |c: f32| {
            let c = f64::from(c.max(0.0));
            if c.is_finite() { c / (1.0 + c) } else { 1.0 }
        };
        let sum: f64 = self
            .pixels
            .iter()
            .zip(&other.pixels)
            .flat_map(|(p, q)| (0..3).map(move |k| (display(p[k]) - display(q[k])).powi(2)))
            .sum();
        Some((sum / (3 * self.pixels.len()) as f64).sqrt())
    }
}

/// Copies `texture` (`Rgba16Float`, `width` × `height`) to the host and decodes it.
pub fn read_hdr(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    width: u32,
    height: u32,
) -> Result<HdrImage, GpuError> {
    let row = (8 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("raster readback"),
        size: u64::from(row) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("raster readback"),
        });
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([enc.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    crate::buffer::wait(ctx)?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let data = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let image = decode(&data, width, height, row as usize);
    drop(data);
    buffer.unmap();
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texel(rgba: [f32; 4]) -> Vec<u8> {
        rgba.iter()
            .flat_map(|&x| half::f16::from_f32(x).to_le_bytes())
            .collect()
    }

    /// Alpha 1 is finite; −(1 + m) names material m; a resolved mix (alpha in (−1, 1)) is
    /// counted without a material.
    #[test]
    fn decode_counts_and_names_the_first_non_finite_pixel() {
        let row = [
            texel([0.5, 0.25, 1.0, 1.0]),
            texel([0.0, 0.0, 0.0, -8.0]),
            texel([0.1, 0.1, 0.1, 0.25]),
        ]
        .concat();
        let img = decode(&row, 3, 1, row.len());
        assert_eq!(img.pixels[0], [0.5, 0.25, 1.0]);
        assert_eq!(
            img.non_finite,
            NonFinite {
                count: 2,
                first_pixel: Some((1, 0)),
                first_material: Some(7),
            }
        );
        assert_eq!(material_of(0.25), None);
        assert_eq!(material_of(-1.0), Some(0));
        let ok = decode(&texel([1.0, 2.0, 3.0, 1.0]), 1, 1, 8);
        assert_eq!(ok.non_finite, NonFinite::default());
    }

    /// c / (1 + c): 1 → 0.5 and 3 → 0.75, so one channel of three differing gives
    /// √(0.25² / 3); other sizes are refused.
    #[test]
    fn display_rms_of_known_images() {
        let image = |pixels: Vec<[f32; 3]>| HdrImage {
            width: pixels.len() as u32,
            height: 1,
            pixels,
            non_finite: NonFinite::default(),
        };
        let a = image(vec![[1.0, 0.0, 0.0]]);
        let b = image(vec![[3.0, 0.0, -1.0]]);
        let e = a.display_rms(&b).expect("same size");
        assert!((e - (0.0625f64 / 3.0).sqrt()).abs() < 1e-12, "{e}");
        assert_eq!(a.display_rms(&a), Some(0.0));
        assert_eq!(a.display_rms(&image(vec![[1.0; 3]; 2])), None);
    }
}
