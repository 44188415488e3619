//! Shadow maps of the punctual lights: a `Depth32Float` 2D array (one layer per spot or
//! directional light, six per point light; matrices from [`super::gpu_raster::pack_lights`]),
//! one depth-only draw of the scene per layer.

use super::DEPTH_FORMAT;
use super::bindings::{bind_group, shadow_layout};
use super::pipelines::shadow_pipeline;
use super::timing::PassTimer;
use crate::buffer::{storage_buffer, uniform_buffer};
use crate::device::GpuContext;
use glam::Mat4;

/// The shadow-map array and what draws it.
pub struct ShadowMaps {
    /// Every layer's view-projection (binding 4 of the main pass, read by `shadow_factor`).
    pub matrices: wgpu::Buffer,
    /// The depth array (binding 9 of the main pass).
    pub texture: wgpu::Texture,
    /// Per layer: its view-projection uniform and bind group.
    layers: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    pipeline: wgpu::RenderPipeline,
}

impl ShadowMaps {
    /// Maps of `size`² texels for the layer matrices `mats` (at least one layer is allocated,
    /// so the main pass always has something bound).
    pub fn new(ctx: &GpuContext, mats: &[Mat4], size: u32) -> Self {
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow maps"),
            size: wgpu::Extent3d {
                width: size.max(1),
                height: size.max(1),
                depth_or_array_layers: (mats.len() as u32).max(1),
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let layout = shadow_layout(ctx);
        let layers = mats
            .iter()
            .map(|m| {
                let b = uniform_buffer(ctx, "shadow view-projection", &m.to_cols_array_2d());
                let g = bind_group(ctx, "raster shadow", &layout, &[b.as_entire_binding()]);
                (b, g)
            })
            .collect();
        let mut data: Vec<[[f32; 4]; 4]> = mats.iter().map(|m| m.to_cols_array_2d()).collect();
        if data.is_empty() {
            data.push([[0.0; 4]; 4]);
        }
        Self {
            matrices: storage_buffer(ctx, "shadow matrices", &data, false),
            texture,
            layers,
            pipeline: shadow_pipeline(ctx, &layout),
        }
    }

    /// Records one depth pass per layer over the scene's geometry (the first timed as
    /// `"shadow maps"` when `timer` is given: the layers are alike).
    pub fn encode(
        &self,
        enc: &mut wgpu::CommandEncoder,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        index_count: u32,
        mut timer: Option<&mut PassTimer>,
    ) {
        for (layer, (_, group)) in self.layers.iter().enumerate() {
            let view = self.texture.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: layer as u32,
                array_layer_count: Some(1),
                ..Default::default()
            });
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("raster shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: if layer == 0 {
                    timer.as_mut().and_then(|t| t.pass("shadow maps"))
                } else {
                    None
                },
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..index_count, 0, 0..1);
        }
    }
}
