//! The rasterizer's FXAA pass (`shaders/raster_fxaa.wgsl`, `RasterSettings::fxaa`) against a
//! supersampled reference, on a scene of faceted spheres over a floor (silhouettes and
//! facet edges) at 160 × 120:
//!
//! - reference: 4× MSAA at 4× the resolution, box-filtered 4 × 4 (64 samples per pixel);
//! - the error of an image = RMS over the pixels of the display-like value c/(1 + c) per
//!   channel (bounded, so a highlight does not dominate) against the reference.
//!
//! Asserts: (1) FXAA at 1× brings the 1× image closer to the reference (its RMS error is
//! below the 1× image's: FXAA's purpose; measured ratio in docs/PERFORMANCE.md); (2) pixels
//! where the 1× image is flat (luma range of the 3 × 3 neighbourhood 0) come out bit-identical
//! (FXAA copies a non-edge pixel: same f16 texel in, same out); (3) every output channel lies
//! within [0, max of the input image] (a convex combination of input texels).

mod render_common;

use render_common::{context, lit_scene};
use specula_gpu::raster::{HdrImage, RasterSettings, Rasterizer};

fn render(scene: &specula_scene::Scene, w: u32, h: u32, msaa: u32, fxaa: bool) -> HdrImage {
    let ctx = context().expect("adapter");
    let mut r = Rasterizer::new(
        &ctx,
        scene,
        RasterSettings {
            width: w,
            height: h,
            msaa,
            fxaa,
            shadow_size: 256,
            ..RasterSettings::default()
        },
    )
    .expect("raster");
    r.render_hdr(&ctx).expect("render")
}

fn display(c: f32) -> f64 {
    let c = f64::from(c.max(0.0));
    c / (1.0 + c)
}

fn rms(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    let mut s = 0.0;
    for (p, q) in a.iter().zip(b) {
        for k in 0..3 {
            s += (display(p[k]) - display(q[k])).powi(2);
        }
    }
    (s / (3 * a.len()) as f64).sqrt()
}

#[test]
fn fxaa_moves_toward_the_supersampled_reference() {
    if context().is_none() {
        return;
    }
    let scene = lit_scene();
    let (w, h, k) = (160u32, 120u32, 4u32);
    let big = render(&scene, w * k, h * k, 4, false);
    let mut reference = vec![[0.0f32; 3]; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f64; 3];
            for dy in 0..k {
                for dx in 0..k {
                    let p = big.pixels[((y * k + dy) * w * k + x * k + dx) as usize];
                    for c in 0..3 {
                        acc[c] += f64::from(p[c]);
                    }
                }
            }
            reference[(y * w + x) as usize] = acc.map(|v| (v / f64::from(k * k)) as f32);
        }
    }
    let one = render(&scene, w, h, 1, false);
    let fx = render(&scene, w, h, 1, true);
    let four = render(&scene, w, h, 4, false);
    let (e1, ef, e4) = (
        rms(&one.pixels, &reference),
        rms(&fx.pixels, &reference),
        rms(&four.pixels, &reference),
    );
    println!(
        "RMS error against the 64-sample reference: 1× {e1:.5}, 1× + FXAA {ef:.5}, 4× MSAA {e4:.5}"
    );
    let changed = one
        .pixels
        .iter()
        .zip(&fx.pixels)
        .filter(|(a, b)| a != b)
        .count();
    let edge: Vec<usize> = (0..one.pixels.len())
        .filter(|&i| {
            (0..3).any(|c| (display(one.pixels[i][c]) - display(reference[i][c])).abs() > 0.02)
        })
        .collect();
    let sub = |img: &[[f32; 3]]| {
        let a: Vec<[f32; 3]> = edge.iter().map(|&i| img[i]).collect();
        let b: Vec<[f32; 3]> = edge.iter().map(|&i| reference[i]).collect();
        rms(&a, &b)
    };
    println!(
        "changed by FXAA {changed} px; {} px differ from the reference by > 0.02: RMS there 1× {:.4}, FXAA {:.4}, 4× {:.4}",
        edge.len(),
        sub(&one.pixels),
        sub(&fx.pixels),
        sub(&four.pixels)
    );
    assert!(ef < e1, "FXAA did not reduce the 1× error: {ef} ≥ {e1}");

    let luma = |p: [f32; 3]| {
        let y = (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]).max(0.0);
        (y / (1.0 + y)).sqrt()
    };
    let max_in = one
        .pixels
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(0.0f32, f32::max);
    let mut flat = 0;
    for y in 1..h as i32 - 1 {
        for x in 1..w as i32 - 1 {
            let at = |dx: i32, dy: i32| one.pixels[((y + dy) * w as i32 + x + dx) as usize];
            let l: Vec<f32> = [(0, 0), (-1, -1), (1, -1), (-1, 1), (1, 1)]
                .iter()
                .map(|&(dx, dy)| luma(at(dx, dy)))
                .collect();
            let range = l.iter().copied().fold(f32::MIN, f32::max)
                - l.iter().copied().fold(f32::MAX, f32::min);
            let i = (y * w as i32 + x) as usize;
            if range == 0.0 {
                flat += 1;
                assert_eq!(fx.pixels[i], one.pixels[i], "flat pixel ({x}, {y}) changed");
            }
        }
    }
    assert!(
        flat > 0,
        "the scene has flat regions (the constant background)"
    );
    for p in &fx.pixels {
        for &c in p {
            assert!(
                (0.0..=max_in).contains(&c),
                "FXAA output {c} outside [0, {max_in}]"
            );
        }
    }
}
