//! The lighting tables of `specula-lighting` as GPU textures: the prefiltered environment
//! (2D array, one layer per distribution, one mip per roughness level), the DFG table (2D
//! array, layer 3·distribution + masking), the background (the source map with its box
//! pyramid as mips) and the SH9 coefficients (into the frame uniform). All Rgba16Float, which
//! every adapter filters; f16's 11-bit mantissa (relative step 4.9·10⁻⁴) is below the tables'
//! own integration error.
//!
//! Tables are computed only for the distributions and (distribution, masking) pairs the
//! scene's materials use; [`LightingTextures::ensure`] adds missing layers when a material
//! changes.

use crate::device::GpuContext;
use glam::Vec3;
use specula_brdf::gpu_layout::{GpuMaterial, KIND_CONDUCTOR, KIND_DIELECTRIC, KIND_PLASTIC};
use specula_lighting::dfg::{DFG_ALPHA_NODES, MU_NODES, dfg_table};
use specula_lighting::envsource::EnvPyramid;
use specula_lighting::prefilter::{PrefilteredEnv, base_width, level_count};
use specula_lighting::sh::Sh9;
use specula_lighting::{DISTRIBUTIONS, MASKINGS};
use specula_scene::Environment;

/// The texture format of every lighting table.
pub const TABLE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

fn to_f16(texels: &[[f32; 4]]) -> Vec<u8> {
    texels
        .iter()
        .flatten()
        .flat_map(|&x| half::f16::from_f32(x).to_le_bytes())
        .collect()
}

fn write_layer(
    ctx: &GpuContext,
    tex: &wgpu::Texture,
    mip: u32,
    layer: u32,
    w: u32,
    h: u32,
    texels: &[[f32; 4]],
) {
    ctx.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: mip,
            origin: wgpu::Origin3d {
                x: 0,
                y: 0,
                z: layer,
            },
            aspect: wgpu::TextureAspect::All,
        },
        &to_f16(texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(8 * w),
            rows_per_image: Some(h),
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
}

fn texture(ctx: &GpuContext, label: &str, w: u32, h: u32, layers: u32, mips: u32) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: layers,
        },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: TABLE_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// Which tables the materials need: distributions (bit = tag) and DFG layers (bit = layer).
fn needs(materials: &[GpuMaterial]) -> (u32, u32) {
    let mut dists = 0u32;
    let mut layers = 0u32;
    for m in materials {
        if [KIND_CONDUCTOR, KIND_DIELECTRIC, KIND_PLASTIC].contains(&m.kind) {
            let d = m.distribution.min(2);
            dists |= 1 << d;
            layers |= 1 << (3 * d + m.masking.min(2));
        }
    }
    (dists, layers)
}

/// The uploaded tables.
pub struct LightingTextures {
    pub prefiltered: wgpu::Texture,
    pub dfg: wgpu::Texture,
    pub background: wgpu::Texture,
    pub prefilter_levels: u32,
    /// Width of the background's level 0.
    pub background_width: u32,
    pub sh: [Vec3; 9],
    pyramid: EnvPyramid,
    dists_done: u32,
    layers_done: u32,
}

impl LightingTextures {
    /// Builds the tables the materials need for `env`.
    pub fn new(ctx: &GpuContext, env: &Environment, materials: &[GpuMaterial]) -> Self {
        let pyramid = EnvPyramid::new(env);
        let (w, h) = pyramid.size();
        let base = base_width(w);
        let levels = level_count(base) as u32;
        let prefiltered = texture(
            ctx,
            "prefiltered env",
            base as u32,
            (base / 2) as u32,
            3,
            levels,
        );
        let dfg = texture(ctx, "dfg", MU_NODES as u32, DFG_ALPHA_NODES as u32, 9, 1);
        // Mips of the background: the pyramid levels whose size is wgpu's (w >> k, h >> k).
        let mips = pyramid
            .levels
            .iter()
            .enumerate()
            .take_while(|(k, l)| l.width == (w >> k).max(1) && l.height == (h >> k).max(1))
            .count() as u32;
        let background = texture(ctx, "background", w as u32, h as u32, 1, mips.max(1));
        for (k, l) in pyramid.levels.iter().take(mips.max(1) as usize).enumerate() {
            let t: Vec<[f32; 4]> = l.texels.iter().map(|c| [c.x, c.y, c.z, 1.0]).collect();
            write_layer(
                ctx,
                &background,
                k as u32,
                0,
                l.width as u32,
                l.height as u32,
                &t,
            );
        }
        let sh = Sh9::project(&pyramid).irradiance_coefficients();
        let mut s = Self {
            prefiltered,
            dfg,
            background,
            prefilter_levels: levels,
            background_width: w as u32,
            sh,
            pyramid,
            dists_done: 0,
            layers_done: 0,
        };
        s.ensure(ctx, materials);
        s
    }

    /// Computes and uploads any prefiltered layer or DFG layer `materials` need and the
    /// textures lack.
    pub fn ensure(&mut self, ctx: &GpuContext, materials: &[GpuMaterial]) {
        let (dists, layers) = needs(materials);
        for (d, kind) in DISTRIBUTIONS.iter().enumerate() {
            if dists & (1 << d) != 0 && self.dists_done & (1 << d) == 0 {
                let p = PrefilteredEnv::compute(&self.pyramid, *kind);
                for (k, lvl) in p.levels.iter().enumerate() {
                    let (w, h) = ((p.width >> k).max(1) as u32, (p.height >> k).max(1) as u32);
                    write_layer(ctx, &self.prefiltered, k as u32, d as u32, w, h, lvl);
                }
                self.dists_done |= 1 << d;
            }
            for (m, masking) in MASKINGS.iter().enumerate() {
                let layer = 3 * d + m;
                if layers & (1 << layer) != 0 && self.layers_done & (1 << layer) == 0 {
                    let t = dfg_table(*kind, *masking);
                    let texels: Vec<[f32; 4]> =
                        t.ab.iter().map(|ab| [ab[0], ab[1], 0.0, 1.0]).collect();
                    write_layer(
                        ctx,
                        &self.dfg,
                        0,
                        layer as u32,
                        MU_NODES as u32,
                        DFG_ALPHA_NODES as u32,
                        &texels,
                    );
                    self.layers_done |= 1 << layer;
                }
            }
        }
    }
}
