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

/// A smooth, non-absorbing glass sphere (exact Fresnel, η 1.5) in the furnace, with Russian
/// roulette at every vertex (`rr_depth` 1): the case where the roulette must look at β · Π η²
/// (pbrt-v4's etaScale) and not at β alone.
///
/// Why the values are known: a smooth dielectric picks reflection or transmission by Fresnel, so
/// a sample's weight is 1 for a reflection and 1/η² for a transmission (radiance mode, η =
/// η(wi side)/η(wo side)); a path that leaves the sphere has crossed it in and out, so its β is
/// 1 again, and every pixel sees L. The depth limit of 16 segments cuts only paths with ≥ 14
/// inner reflections (each ≈ 4–10 % likely away from grazing), too few to move the image mean,
/// which is checked to 5 standard errors like every pixel.
///
/// Why the variance bound: β · Π η² is 1 at every vertex, so the roulette survives with
/// q = 0.95 each time, and a sample is L / 0.95^k with probability 0.95^k, else 0 (k = the
/// vertices of its path). So its variance is L² (E[0.95^−k] − 1); a path through the sphere has
/// k = 2 (in, out), one reflected off it k = 1, and inner reflections (≈ 4 % at normal
/// incidence) add a vertex each, so the mean over the sphere's pixels stays well below the
/// bound L² (0.95^−4 − 1) ≈ 0.23 L² (two extra vertices on every path). A roulette on β alone
/// survives inside the glass with q = 1/η² ≈ 0.44 instead, a variance above 1.3 L².
#[test]
fn dielectric_furnace_roulette_sees_through_radiance_scaling() {
    let Some(ctx) = context() else { return };
    let scene = furnace_scene(r#"{"bsdf":"dielectric","alpha":0,"int_ior":1.5}"#, L);
    let cover = coverage(&scene, W, H);
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&specula_gpu::pathtrace::RenderSettings {
        rr_depth: 1,
        ..settings(W, H, SPP, 16, 5)
    });
    let exp: Vec<Option<f32>> = cover.iter().map(|c| c.map(|_| L)).collect();
    assert_check(
        "smooth glass, roulette at every vertex",
        &check(&img, &exp, 0.0),
        0.0,
    );

    let var = img.luminance_variance();
    let inside: Vec<f64> = cover
        .iter()
        .zip(&var)
        .filter(|(c, _)| **c == Some(true))
        .map(|(_, v)| f64::from(*v))
        .collect();
    assert!(inside.len() > 500, "{} sphere pixels", inside.len());
    let mean_var = inside.iter().sum::<f64>() / inside.len() as f64;
    let l2 = f64::from(L) * f64::from(L);
    let bound = l2 * (0.95f64.powi(-4) - 1.0);
    println!(
        "sphere pixels' sample variance {:.4} L² (bound {:.4} L²)",
        mean_var / l2,
        bound / l2
    );
    assert!(
        mean_var <= bound,
        "sample variance {mean_var} above {bound}: the roulette is cutting paths inside the glass"
    );
}
