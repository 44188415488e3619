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

use render_common::{context, emitter_grid_scene as scene, small_device};
use specula_gpu::GpuError;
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
