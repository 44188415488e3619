//! The rasterizer's frame structure against its plain form, on the bundled scenes at
//! 160 × 90 (`assets/showcase.gltf`: five spheres over a floor under an area light and the
//! studio environment; `assets/cornell.gltf`: walls drawn before the spheres, so there is
//! overdraw to remove):
//!
//! 1. The depth pre-pass and the front-to-back draw order change which fragments are shaded,
//!    never the image: with either or both on, every linear `Rgba16Float` value read back is
//!    bit-identical to the plain single pass in index order. (The pre-pass's `LessEqual`
//!    without writes passes exactly the nearest fragment of each sample; `raster_vs`'s
//!    position is `@invariant`. Only exact depth ties between two surfaces could resolve
//!    differently, and the bundled scenes have none — a difference here is a defect.)
//! 2. Switching quality at run time ([`Rasterizer::set_quality`], `set_interactive`) gives the
//!    same pixels as a rasterizer built with those settings (same pipelines, same targets).
//! 3. A render scale below 1: `render_hdr` returns the output size, every value a convex
//!    combination of the internal image's (bilinear: within its [min, max] per channel; the
//!    internal image is the same scene rendered at the internal size directly).

mod render_common;

use render_common::context;
use specula_gpu::GpuContext;
use specula_gpu::raster::{HdrImage, RasterSettings, Rasterizer};
use specula_scene::Scene;

fn bundled(name: &str) -> Scene {
    let path = format!("{}/../../assets/{name}", env!("CARGO_MANIFEST_DIR"));
    Scene::load(&path).expect("bundled scene")
}

fn settings(msaa: u32) -> RasterSettings {
    RasterSettings {
        width: 160,
        height: 90,
        msaa,
        shadow_size: 256,
        ..RasterSettings::default()
    }
}

fn render(ctx: &GpuContext, scene: &Scene, s: RasterSettings) -> HdrImage {
    Rasterizer::new(ctx, scene, s)
        .expect("raster")
        .render_hdr(ctx)
        .expect("render")
}

fn bits(img: &HdrImage) -> Vec<u32> {
    img.pixels
        .iter()
        .flat_map(|p| p.map(f32::to_bits))
        .collect()
}

/// How many pixels of `a` and `b` differ in any channel's bits.
fn differing(a: &HdrImage, b: &HdrImage) -> usize {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| p.map(f32::to_bits) != q.map(f32::to_bits))
        .count()
}

#[test]
fn depth_prepass_and_draw_order_leave_the_image_unchanged() {
    let Some(ctx) = context() else { return };
    for name in ["showcase.gltf", "cornell.gltf"] {
        let scene = bundled(name);
        for msaa in [1, 4] {
            let plain = RasterSettings {
                depth_prepass: false,
                front_to_back: false,
                ..settings(msaa)
            };
            let reference = render(&ctx, &scene, plain);
            assert_eq!(reference.non_finite.count, 0, "{name}");
            for (prepass, sort) in [(true, false), (false, true), (true, true)] {
                let s = RasterSettings {
                    depth_prepass: prepass,
                    front_to_back: sort,
                    ..plain
                };
                let img = render(&ctx, &scene, s);
                assert_eq!(
                    differing(&img, &reference),
                    0,
                    "{name}, msaa {msaa}, pre-pass {prepass}, front to back {sort}: pixels differ from the plain pass"
                );
            }
        }
    }
}

#[test]
fn quality_switches_match_a_rasterizer_built_with_them() {
    let Some(ctx) = context() else { return };
    let scene = bundled("showcase.gltf");
    let still = settings(4);
    let interactive = still.interactive();
    let mut r = Rasterizer::new(&ctx, &scene, still).expect("raster");
    let first = r.render_hdr(&ctx).expect("render");
    r.set_interactive(&ctx, true).expect("interactive");
    assert_eq!(r.settings().msaa, 1);
    let moving = r.render_hdr(&ctx).expect("render");
    r.set_interactive(&ctx, false).expect("still");
    let back = r.render_hdr(&ctx).expect("render");
    assert_eq!(bits(&back), bits(&first), "still → interactive → still");
    let fresh = render(&ctx, &scene, interactive);
    assert_eq!(
        bits(&moving),
        bits(&fresh),
        "interactive switch against a rasterizer built interactive"
    );
    assert!(
        r.set_quality(&ctx, 2, false, 1.0).is_err(),
        "msaa 2 is refused"
    );
    assert!(
        r.set_quality(&ctx, 1, false, 0.0).is_err(),
        "scale 0 is refused"
    );
    assert!(
        r.set_quality(&ctx, 1, false, f32::NAN).is_err(),
        "scale NaN is refused"
    );
}

#[test]
fn render_scale_scales_up_within_the_internal_range() {
    let Some(ctx) = context() else { return };
    let scene = bundled("showcase.gltf");
    let full = settings(1);
    let half = RasterSettings {
        render_scale: 0.5,
        ..full
    };
    assert_eq!(half.internal_size(), (80, 45));
    // The internal image: the same scene rendered at the internal size directly.
    let internal = render(
        &ctx,
        &scene,
        RasterSettings {
            width: 80,
            height: 45,
            ..full
        },
    );
    let up = render(&ctx, &scene, half);
    assert_eq!((up.width, up.height), (160, 90));
    assert_eq!(up.pixels.len(), 160 * 90);
    assert_eq!(up.non_finite.count, 0);
    for k in 0..3 {
        let (lo, hi) = internal
            .pixels
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        // f16 storage of the bilinear mix: one f16 ulp (2⁻¹⁰ relative) of slack.
        let slack = 1e-3 * hi.abs().max(1e-3);
        for p in &up.pixels {
            assert!(
                p[k] >= lo - slack && p[k] <= hi + slack,
                "channel {k}: {} outside [{lo}, {hi}]",
                p[k]
            );
        }
    }
}
