//! `--simplify TOL` end to end on the GPU: the simplified render differs from the full one by no
//! more than TOL predicts.
//!
//! Scene: the bundled furnace (a convex sphere under a constant environment L = 1) with an
//! Oren–Nayar material, σ = 0.15, ρ = 0.8. Simplified at TOL = 0.05, the material becomes
//! Lambert (asserted). A convex object under a constant environment shows L·E(μo) at each
//! pixel, E the directional albedo (every bounce off it escapes to the environment), so the
//! two images differ per pixel by L·|E_full(μo) − E_simple(μo)| ≤ L·TOL: the albedo error is
//! what `simplify` bounds by TOL (its reported albedo error is the maximum over 8 view
//! directions; the bound used here is TOL itself, which exceeds it).
//!
//! Noise bound, per 4×4-pixel block (64 blocks): each render's block mean has variance
//! Σᵢ sᵢ²/(n·16²) from the per-pixel luminance sample variances sᵢ² (n spp); the two renders'
//! noise is treated as independent (same seed, so it is in fact positively correlated and the
//! bound conservative), SE = √(SE_full² + SE_simple²). A block passes when
//! |mean_full − mean_simple| ≤ TOL·L + 4 SE: a 4σ two-sided bound misses with probability
//! 6·10⁻⁵ per block, 4·10⁻³ over the 64 blocks.
//!
//! A negative control: at σ = 0.6 `simplify` must keep Oren–Nayar (its albedo differs from
//! Lambert's by more than TOL), so no substitution can slip through untested.

#[path = "../../gpu/tests/adapter/mod.rs"]
mod adapter;

use specula_brdf::{BsdfKind, MaterialDesc};
use specula_gpu::pathtrace::{
    Budget, GpuScene, PathTracer, RenderImage, RenderSettings, luminance,
};
use specula_scene::Scene;
use specula_scene::simplify::simplify_materials;

const FURNACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/furnace.gltf");
const TOL: f64 = 0.05;
const W: u32 = 32;
const H: u32 = 32;
const SPP: u32 = 16;
const BLOCK: u32 = 4;

fn furnace(sigma: f32) -> Scene {
    let mut scene = Scene::load(FURNACE).expect("bundled furnace scene");
    for m in &mut scene.materials {
        m.desc = MaterialDesc {
            bsdf: BsdfKind::OrenNayar,
            reflectance: Some([0.8; 3]),
            sigma,
            ..MaterialDesc::default()
        };
    }
    scene
}

fn render(ctx: &specula_gpu::GpuContext, scene: &Scene) -> RenderImage {
    let gpu = GpuScene::new(ctx, scene).expect("upload");
    let tracer = PathTracer::new(ctx, gpu.spec).expect("compile");
    let settings = RenderSettings {
        width: W,
        height: H,
        budget: Budget::Samples(SPP),
        seed: 3,
        ..RenderSettings::default()
    };
    tracer
        .render(ctx, &gpu, &settings, |_| {})
        .expect("render")
        .0
}

/// (block mean luminance, variance of that mean) per block, row-major.
fn blocks(img: &RenderImage) -> Vec<(f64, f64)> {
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = f64::from(img.spp);
    let per = f64::from(BLOCK * BLOCK);
    let mut out = Vec::new();
    for by in 0..H / BLOCK {
        for bx in 0..W / BLOCK {
            let (mut m, mut v) = (0.0, 0.0);
            for y in by * BLOCK..(by + 1) * BLOCK {
                for x in bx * BLOCK..(bx + 1) * BLOCK {
                    let i = (y * W + x) as usize;
                    m += f64::from(luminance(mean[i]));
                    v += f64::from(var[i]);
                }
            }
            out.push((m / per, v / (n * per * per)));
        }
    }
    out
}

#[test]
fn simplified_render_stays_within_tol() {
    // The negative control needs no GPU.
    let mut rough = furnace(0.6);
    let kept = simplify_materials(&mut rough, TOL).materials;
    assert!(
        kept.iter()
            .all(|r| r.result.desc.bsdf == BsdfKind::OrenNayar),
        "σ = 0.6 must stay Oren–Nayar at TOL {TOL}: {kept:?}"
    );

    let full = furnace(0.15);
    let mut simple = full.clone();
    let report = simplify_materials(&mut simple, TOL);
    assert!(
        simple
            .materials
            .iter()
            .all(|m| m.desc.bsdf == BsdfKind::Diffuse),
        "σ = 0.15 becomes Lambert at TOL {TOL}: {report:?}"
    );

    let Some(ctx) = adapter::context_for("simplified_render_stays_within_tol") else {
        return;
    };
    let (a, b) = (render(&ctx, &full), render(&ctx, &simple));
    let (ba, bb) = (blocks(&a), blocks(&b));
    let mut worst = 0.0_f64;
    let mut failed = Vec::new();
    for (i, ((ma, va), (mb, vb))) in ba.iter().zip(&bb).enumerate() {
        let bound = TOL + 4.0 * (va + vb).sqrt();
        let d = (ma - mb).abs();
        worst = worst.max(d);
        if d > bound {
            failed.push(format!(
                "block {i}: |{ma:.4} − {mb:.4}| = {d:.4} > {bound:.4}"
            ));
        }
    }
    eprintln!("worst block difference {worst:.4} (allowed: TOL = {TOL} + 4 SE per block)");
    assert!(failed.is_empty(), "{}", failed.join("\n"));
    // The renders must differ (the substitution reached the GPU), by about the albedo error.
    assert!(worst > 1e-4, "the two renders are identical: {worst}");
}
