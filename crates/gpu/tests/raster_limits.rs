//! The rasterizer's uploads against the device limits (issue 12): a scene whose buffer exceeds
//! a limit is a typed error naming the buffer and the limit, not a panic or a device loss.
//!
//! An absurd scene (gigabytes of triangles) would cost the test machine that memory, so the
//! device is made small instead: the same adapter, its own limits except
//! `max_storage_buffer_binding_size` = 64 KiB, and a scene with 2 048 emissive triangles
//! (32 × 32 quads: at least 1 024 area polygons of 80 bytes, ≥ 81 920 bytes). Everything else in the scene fits
//! (3 materials, no punctual light; the LTC table is 32 KiB), so the error must name the area
//! lights, and the same scene must render on the same small device once the emitter is smaller.

mod render_common;

use render_common::{context, emitter_grid_scene as scene, small_device};
use specula_gpu::GpuError;
use specula_gpu::raster::area_lights::{AreaPolygon, pack_area_lights};
use specula_gpu::raster::{RasterSettings, Rasterizer};

const LIMIT: u64 = 64 << 10;

#[test]
fn oversized_upload_is_a_typed_error() {
    let Some(ctx) = context() else { return };
    let small = small_device(&ctx, LIMIT);
    let settings = RasterSettings {
        width: 32,
        height: 24,
        ..RasterSettings::default()
    };
    let big = scene(32);
    let bytes = (pack_area_lights(&big).len() * size_of::<AreaPolygon>()) as u64;
    assert!(bytes > LIMIT, "{bytes} bytes of area lights");
    match Rasterizer::new(&small, &big, settings) {
        Err(GpuError::TooLarge {
            what,
            needed,
            limit,
        }) => {
            assert_eq!(what, "raster area lights");
            assert_eq!(needed, bytes);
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
        Ok(_) => panic!("{bytes} bytes of area lights passed a 64 KiB limit"),
    }
    // The device is intact: a scene within the limit renders on it.
    let mut r = Rasterizer::new(&small, &scene(4), settings).expect("a scene within the limit");
    let img = r.render_hdr(&small).expect("render on the small device");
    assert_eq!(img.non_finite.count, 0);
}
