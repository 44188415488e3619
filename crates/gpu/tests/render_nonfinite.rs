//! The kernel's non-finite guard: a sample that goes NaN or infinite is dropped and counted,
//! with the first pixel and material recorded (`RenderStats::nonfinite`). Every other render
//! test asserts the count is zero (`render_common::Renderer::render`); this one shows the
//! counter sees a failure when there is one.
//!
//! The failure is made on purpose: the sphere's diffuse reflectance is uploaded as NaN
//! (bypassing the schema's validation, as a bug upstream would). At max depth 2 every camera
//! ray that hits the sphere evaluates that BSDF for next-event estimation, so its sample goes
//! NaN; a ray that misses sees the constant environment and stays finite. Hence, exactly,
//! covered·spp ≤ count ≤ (covered + mixed)·spp, with the covered and mixed pixel counts from
//! CPU ray casts of each pixel's footprint (`coverage`). Dropped samples add zero: a fully
//! covered pixel is exactly 0, a background pixel exactly L.

mod render_common;

use render_common::{Renderer, context, coverage, furnace_scene, settings};
use specula_brdf::MaterialDesc;
use specula_brdf::gpu_layout::GpuMaterial;

const L: f32 = 0.5;
const W: u32 = 24;
const H: u32 = 24;
const SPP: u32 = 4;

#[test]
fn nonfinite_samples_are_counted_and_dropped() {
    let Some(ctx) = context() else { return };
    let json = r#"{"bsdf":"diffuse","reflectance":0.5}"#;
    let scene = furnace_scene(json, L);
    let cover = coverage(&scene, W, H);
    let mut r = Renderer::new(ctx, &scene);
    // Healthy first: zero (asserted by `render`).
    r.render(&settings(W, H, SPP, 2, 1));

    let mut bad = GpuMaterial::from_bsdf(&MaterialDesc::from_json_str(json).unwrap().build());
    bad.reflectance = [f32::NAN; 3];
    r.gpu
        .set_material(&r.ctx, &r.tracer, 0, &bad)
        .expect("same kind");
    let (img, stats) = r.render_with_stats(&settings(W, H, SPP, 2, 1));
    let nf = stats.nonfinite;
    let covered = cover.iter().filter(|c| **c == Some(true)).count() as u32;
    let mixed = cover.iter().filter(|c| c.is_none()).count() as u32;
    println!("{nf:?}; covered {covered}, mixed {mixed}");
    assert!(covered > 50, "the sphere fills part of the image");
    assert!(
        (covered * SPP..=(covered + mixed) * SPP).contains(&nf.count),
        "count {} outside [{}, {}]",
        nf.count,
        covered * SPP,
        (covered + mixed) * SPP
    );
    assert_eq!(nf.first_material, Some(0), "the sphere's material");
    let (x, y) = nf.first_pixel.expect("a pixel");
    assert_ne!(
        cover[(y * W + x) as usize],
        Some(false),
        "the first pixel sees the sphere"
    );
    let mean = img.mean();
    for (c, m) in cover.iter().zip(&mean) {
        assert!(m.iter().all(|v| v.is_finite()), "dropped, not accumulated");
        match c {
            Some(true) => assert_eq!(*m, [0.0; 3], "sphere pixel: every sample dropped"),
            Some(false) => assert_eq!(*m, [L; 3], "background pixel: exactly L"),
            None => {}
        }
    }
}
