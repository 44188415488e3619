//! The path tracer against the device limits (issue 12: "a scene bigger than the adapter's
//! buffer limits is an error naming the limit, never a device loss"), the twin of
//! `raster_limits.rs`: on a device whose `max_storage_buffer_binding_size` is 64 KiB (the same
//! adapter, its other limits unchanged), a scene with 20 000 emissive triangles (its BVH, triangle
//! and emitter buffers are each over 64 KiB) is refused by `GpuScene::new` with
//! `GpuError::TooLarge` naming the buffer and the limit, and an image whose accumulation buffer
//! (16 bytes per pixel) exceeds the limit is refused by `PathTracer::render` with the exact byte
//! count. The same device then uploads and renders a small scene: the refusals left it intact.

mod render_common;

use render_common::{context, emitter_grid_scene, settings, small_device};
use specula_gpu::GpuError;
use specula_gpu::pathtrace::{GpuScene, PathTracer};

const LIMIT: u64 = 64 << 10;

/// The storage buffers `GpuScene` uploads (the labels `GpuError::TooLarge` names).
const SCENE_BUFFERS: [&str; 8] = [
    "materials",
    "material records",
    "vertices",
    "triangles",
    "BVH nodes",
    "emitters",
    "environment",
    "vertex attributes",
];

#[test]
fn oversized_scene_and_image_are_typed_errors() {
    let Some(ctx) = context() else { return };
    let small = small_device(&ctx, LIMIT);

    match GpuScene::new(&small, &emitter_grid_scene(100)) {
        Err(GpuError::TooLarge {
            what,
            needed,
            limit,
        }) => {
            assert!(SCENE_BUFFERS.contains(&what), "unexpected buffer {what}");
            assert!(
                needed > LIMIT,
                "{what}: {needed} bytes refused under {LIMIT}"
            );
            assert_eq!(limit, LIMIT);
            let msg = GpuError::TooLarge {
                what,
                needed,
                limit,
            }
            .to_string();
            assert!(
                msg.contains(what) && msg.contains("65536") && msg.contains(&needed.to_string()),
                "the message names the buffer, its size and the limit: {msg}"
            );
        }
        Err(e) => panic!("expected TooLarge, got {e}"),
        Ok(_) => panic!("a scene with 20 000 emitters fitted 64 KiB buffers"),
    }

    // A small scene on the same device: uploads, compiles and renders, every sample finite.
    let gpu = GpuScene::new(&small, &emitter_grid_scene(4)).expect("a scene within the limit");
    let tracer = PathTracer::for_scene(&small, &gpu).expect("compile on the small device");
    let (img, stats) = tracer
        .render(&small, &gpu, &settings(32, 24, 1, 4, 0), |_| {})
        .expect("render within the limit");
    assert_eq!((img.width, img.height), (32, 24));
    assert_eq!(stats.nonfinite.count, 0);

    // 128 × 64 pixels × 16 bytes = 131 072 bytes of accumulation: refused before any dispatch.
    match tracer.render(&small, &gpu, &settings(128, 64, 1, 4, 0), |_| {}) {
        Err(GpuError::TooLarge {
            what,
            needed,
            limit,
        }) => {
            assert_eq!(what, "the accumulation buffer");
            assert_eq!(needed, 128 * 64 * 16);
            assert_eq!(limit, LIMIT);
        }
        Err(e) => panic!("expected TooLarge for the accumulation buffer, got {e}"),
        Ok(_) => panic!("131 072 bytes of accumulation passed a 64 KiB limit"),
    }
    // And the device still renders after that refusal.
    let (_, stats) = tracer
        .render(&small, &gpu, &settings(32, 24, 1, 4, 1), |_| {})
        .expect("render after the refusal");
    assert_eq!(stats.nonfinite.count, 0);
}
