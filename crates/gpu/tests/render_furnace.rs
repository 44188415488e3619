//! Furnace tests of the GPU path tracer: closed spheres under a constant environment L, where
//! the expected pixel values are known exactly.
//!
//! ## Tolerances
//! Each pixel i estimates its expectation E_i with n samples; the kernel accumulates Σ Y and
//! Σ Y² (Y = luminance), so the per-pixel sample variance s_i² is known and the standard error
//! of the pixel mean is s_i / √n. A pixel passes when |m_i − E_i| ≤ 5 s_i/√n + b, with b the
//! model bias allowed (0 for the Lambert cases, 1% · L for the compensated conductor, the
//! accuracy the brdf crate's energy tests grant it). With s_i itself estimated from n = 64
//! samples the z-scores are Student-t-like with heavier tails, so we require 99% of the pixels
//! to pass rather than all (Mitsuba's render tests use the same idea at 99.75%). The whole-image
//! mean over the N tested pixels has standard error √(Σ s_i²/n)/N and must lie within 5 of
//! them (+ b). Pixels whose samples all agree (s_i = 0: background, exactly L) must equal E_i
//! to f32 rounding. The sphere is faceted (face normals) so shading equals geometry and the
//! expectations are exact; L = 0.5 so that sums of L are exact in f32.

mod render_common;

use render_common::{Renderer, assert_check, check, context, coverage, furnace_scene, settings};

const L: f32 = 0.5;
const W: u32 = 48;
const H: u32 = 48;
const SPP: u32 = 64;

#[test]
fn lambert_furnace() {
    let Some(ctx) = context() else { return };
    let white = furnace_scene(r#"{"bsdf":"diffuse","reflectance":1.0}"#, L);
    let grey = furnace_scene(r#"{"bsdf":"diffuse","reflectance":0.5}"#, L);
    let cover = coverage(&white, W, H);
    let r = Renderer::new(ctx, &white);
    // Albedo 1, full depth: every pixel (sphere or background) sees exactly L.
    let img = r.render(&settings(W, H, SPP, 8, 1));
    let all: Vec<Option<f32>> = cover.iter().map(|_| Some(L)).collect();
    assert_check("albedo 1, depth 8", &check(&img, &all, 0.0), 0.0);

    // Albedo ρ, max depth 2 (direct only): a convex object under a constant environment
    // reflects ρ·L (the whole hemisphere sees the environment); mixed edge pixels are skipped.
    let r = Renderer::new(r.ctx, &grey);
    let img = r.render(&settings(W, H, SPP, 2, 2));
    let exp: Vec<Option<f32>> = cover
        .iter()
        .map(|c| c.map(|inside| if inside { 0.5 * L } else { L }))
        .collect();
    assert_check("albedo 0.5, depth 2", &check(&img, &exp, 0.0), 0.0);

    // Max depth 1: emitters seen directly only — the sphere is black, the background L.
    let img = r.render(&settings(W, H, 4, 1, 3));
    let exp: Vec<Option<f32>> = cover
        .iter()
        .map(|c| c.map(|inside| if inside { 0.0 } else { L }))
        .collect();
    let c = check(&img, &exp, 0.0);
    assert_eq!(c.passed, c.tested, "depth 1: {}/{}", c.passed, c.tested);
}

#[test]
fn conductor_furnace() {
    let Some(ctx) = context() else { return };
    let scene = furnace_scene(
        r#"{"bsdf":"conductor","alpha":0.5,"fresnel":"none","multiscatter":true}"#,
        L,
    );
    let cover = coverage(&scene, W, H);
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&settings(W, H, SPP, 8, 4));
    let exp: Vec<Option<f32>> = cover.iter().map(|c| c.map(|_| L)).collect();
    let bias = 0.01 * L;
    assert_check(
        "conductor fresnel none + multiscatter",
        &check(&img, &exp, bias),
        f64::from(bias),
    );
}
