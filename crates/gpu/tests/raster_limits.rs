//! The rasterizer's uploads against the device limits (issue 12): a scene whose buffer exceeds
//! a limit is a typed error naming the buffer and the limit, not a panic or a device loss.
//!
//! An absurd scene (gigabytes of triangles) would cost the test machine that memory, so the
//! device is made small instead: the same adapter, its own limits except
//! `max_storage_buffer_binding_size` = 64 KiB, and a scene with 1 250 emissive triangles
//! (`AreaTriangle` is 64 bytes: 80 000 bytes of area lights). Everything else in the scene fits
//! (3 materials, no punctual light; the LTC table is 32 KiB), so the error must name the area
//! lights, and the same scene must render on the same small device once the emitter is smaller.

mod render_common;

use render_common::{context, material, quad};
use specula_gpu::raster::{RasterSettings, Rasterizer};
use specula_gpu::{GpuContext, GpuError};
use specula_scene::{MeshInput, Scene, SceneBuilder};

const LIMIT: u64 = 64 << 10;

fn small_device(ctx: &GpuContext) -> GpuContext {
    let limits = wgpu::Limits {
        max_storage_buffer_binding_size: LIMIT,
        ..ctx.adapter.limits()
    };
    let (device, queue) = pollster::block_on(ctx.adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("small limits"),
        required_limits: limits,
        ..Default::default()
    }))
    .expect("a device with lower limits");
    GpuContext::from_existing(ctx.adapter.clone(), device, queue)
}

/// A floor and an emissive n × n grid of quads (2 n² triangles) facing down over it.
fn scene(n: u32) -> Scene {
    let mut b = SceneBuilder::new("many emitters");
    let floor = b.add_material(material(r#"{"bsdf":"diffuse","reflectance":0.5}"#));
    let mut light = material(r#"{"bsdf":"diffuse","reflectance":0.0}"#);
    light.emission = [1.0; 3];
    let light = b.add_material(light);
    b.add_mesh(quad(
        [-2.0, 0.0, 2.0],
        [2.0, 0.0, 2.0],
        [2.0, 0.0, -2.0],
        [-2.0, 0.0, -2.0],
        floor,
    ))
    .expect("floor");
    let mut grid = MeshInput::default();
    let s = 1.0 / n as f32;
    for i in 0..=n {
        for j in 0..=n {
            grid.positions
                .push([i as f32 * s - 0.5, 2.0, j as f32 * s - 0.5]);
        }
    }
    grid.normals = Some(vec![[0.0, -1.0, 0.0]; grid.positions.len()]);
    for i in 0..n {
        for j in 0..n {
            let v = |a: u32, c: u32| a * (n + 1) + c;
            // Counter-clockwise seen from below: faces down.
            grid.indices.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            grid.indices.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    grid.material = light;
    b.add_mesh(grid).expect("emitters");
    b.build()
}

#[test]
fn oversized_upload_is_a_typed_error() {
    let Some(ctx) = context() else { return };
    let small = small_device(&ctx);
    let settings = RasterSettings {
        width: 32,
        height: 24,
        ..RasterSettings::default()
    };
    match Rasterizer::new(&small, &scene(25), settings) {
        Err(GpuError::TooLarge {
            what,
            needed,
            limit,
        }) => {
            assert_eq!(what, "raster area lights");
            assert_eq!(needed, 2 * 25 * 25 * 64);
            assert_eq!(limit, LIMIT);
            let msg = GpuError::TooLarge {
                what,
                needed,
                limit,
            }
            .to_string();
            assert!(
                msg.contains("raster area lights") && msg.contains("65536"),
                "{msg}"
            );
        }
        Err(e) => panic!("expected TooLarge for the area lights, got {e}"),
        Ok(_) => panic!("80 000 bytes of area lights passed a 64 KiB limit"),
    }
    // The device is intact: a scene within the limit renders on it.
    let mut r = Rasterizer::new(&small, &scene(4), settings).expect("a scene within the limit");
    let img = r.render_hdr(&small).expect("render on the small device");
    assert_eq!(img.non_finite.count, 0);
}
