//! Furnace tests of the path tracer's other paths: smooth and rough glass (transmission, TIR,
//! delta lobes without NEE), white plastic, and a closed emitting box that only Russian
//! roulette can finish; and NEE + MIS against BSDF-only sampling under a non-constant
//! environment map, per colour channel.
//!
//! ## Tolerances
//! As in `render_furnace.rs`: a pixel passes when |m − E| ≤ 5 s/√n + b (s from the kernel's
//! Σ Y, Σ Y², n samples, b the bias the model is allowed), 99% of the tested pixels must pass
//! (s is itself estimated, so z has t-like tails), and the image mean must lie within 5 of its
//! standard errors √(Σ s²/n)/N (+ b) of the expectation. A pixel whose samples all agree must
//! equal E to 1e-5 relative (f32 rounding of a sum of 64 equal values).

mod render_common;

use glam::Vec3;
use render_common::{
    Renderer, assert_check, check, context, coverage, furnace_scene, material, quad, settings,
};
use specula_gpu::pathtrace::{RenderImage, RenderSettings, luminance};
use specula_scene::{Camera, Environment, Scene, SceneBuilder};

const L: f32 = 0.5;
const W: u32 = 32;
const H: u32 = 32;
const SPP: u32 = 64;

/// A smooth glass sphere (η = 1.5) under a constant environment L: a lossless dielectric in
/// radiance mode returns exactly L along every path (the 1/η² on entering and η² on leaving
/// cancel), through refraction, internal reflection and TIR, all delta lobes (no NEE).
/// Truncation: paths still inside after 64 segments lose their energy; with Fresnel
/// reflectance ≤ 0.2 inside except within a few degrees of grazing, P(> 64 segments) is
/// ≪ 1e-6 for all but the rim pixels, which the 99% rule covers. Roulette after segment 5
/// must be unbiased (a missing 1/q darkens every glass pixel by ≫ 5 SE).
#[test]
fn smooth_glass_furnace_is_l() {
    let Some(ctx) = context() else { return };
    let scene = furnace_scene(r#"{"bsdf":"dielectric","alpha":0,"int_ior":1.5}"#, L);
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&settings(W, H, SPP, 64, 21));
    let all: Vec<Option<f32>> = (0..W * H).map(|_| Some(L)).collect();
    assert_check("smooth glass", &check(&img, &all, 0.0), 0.0);
}

/// Rough glass (GGX α = 0.3, η = 1.5) has no closed form: single-scattering microfacet
/// reflection and transmission lose energy at every interaction. The expectation is computed
/// here by an independent estimator: a CPU random walk through the same faceted sphere (the
/// scene's CPU BVH, the `specula-brdf` dielectric, BSDF sampling only — no NEE, no MIS, no
/// roulette — 64 segments as on the GPU, f64 accumulators), [`CPU_PATHS`] paths per tested
/// pixel, jittered in the pixel as the GPU's camera rays are. Asserted: the GPU image mean over
/// the pixels fully on the sphere equals the CPU walk's mean within 5 combined standard errors
/// √(SE_gpu² + SE_cpu²) (the two estimators are independent), and no pixel is brighter than L
/// beyond noise (the 99% rule on the one-sided test m ≤ L + 5 SE). This catches a lost
/// transmission lobe, a wrong 1/η² (radiance vs importance), a missing 1/q in roulette or a
/// biased NEE/MIS weight for rough transmission, each a change of the mean ≫ 5 SE.
///
/// The ≈ 0.74·L the sphere keeps is right: measured 2026-12-15 (lavapipe, Mesa 25.0.7), mean
/// over the 500 pixels fully on the sphere, L = 0.5, 256 spp: GPU 0.37170, CPU walk 0.37154
/// (SE 5e-4). With separable Smith masking (Mitsuba 3's `roughdielectric` G) the GPU gives
/// 0.36983, the CPU walk 0.36981 and Mitsuba 3.9.1 (`scalar_rgb`, `path`, 2048 spp, the same
/// faceted mesh: `python3 tests/reference/mitsuba_rough_glass.py 2048`) 0.37006; over the
/// whole image (what the script prints) GPU 0.42319, Mitsuba 0.42333.
#[test]
fn rough_glass_furnace_matches_a_cpu_random_walk() {
    let Some(ctx) = context() else { return };
    let json = r#"{"bsdf":"dielectric","distribution":"ggx","alpha":0.3,"int_ior":1.5}"#;
    let bsdf = specula_brdf::MaterialDesc::from_json_str(json)
        .expect("material")
        .build();
    let scene = furnace_scene(json, L);
    let cover = coverage(&scene, W, H);
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&settings(W, H, SPP, 64, 22));
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = img.spp as f32;
    let (mut tested, mut high) = (0usize, 0usize);
    let (mut sum, mut sum_var) = (0.0f64, 0.0f64);
    let mut pixels = Vec::new();
    for i in 0..mean.len() {
        if cover[i] != Some(true) {
            continue;
        }
        pixels.push(i);
        let m = luminance(mean[i]);
        tested += 1;
        if m > L + 5.0 * (var[i] / n).sqrt() + 1e-5 {
            high += 1;
        }
        sum += f64::from(m);
        sum_var += f64::from(var[i] / n);
    }
    let (m, se) = (sum / tested as f64, sum_var.sqrt() / tested as f64);
    let (mc, sec) = cpu_walk_mean(&scene, &bsdf, &pixels, 64);
    let bound = 5.0 * (se * se + sec * sec).sqrt();
    println!(
        "rough glass: {high}/{tested} pixels above L; GPU mean {m:.5} (SE {se:.1e}), CPU walk \
         {mc:.5} (SE {sec:.1e}), |Δ| {:.1e} ≤ {bound:.1e}",
        (m - mc).abs()
    );
    assert!(tested > 100);
    assert!(
        high as f64 <= 0.01 * tested as f64,
        "{high}/{tested} pixels gain energy"
    );
    assert!(
        (m - mc).abs() <= bound,
        "GPU mean {m} vs CPU random walk {mc} (bound {bound})"
    );
}

/// Paths per tested pixel of the CPU random walk (SE of the mean ≈ 0.3·L/√(500·256) ≈ 4e-4·L).
const CPU_PATHS: u32 = 256;

/// Mean over `pixels` of the CPU random-walk estimate of the furnace radiance (environment L
/// everywhere) through `scene` with every surface `bsdf`, at most `max_segments` segments, and
/// its standard error (paths are independent: SE = √(Var/N)).
fn cpu_walk_mean(
    scene: &Scene,
    bsdf: &specula_brdf::Bsdf,
    pixels: &[usize],
    max_segments: u32,
) -> (f64, f64) {
    use rand::{Rng, SeedableRng};
    use rayon::prelude::*;
    use specula_brdf::Bxdf;
    use specula_brdf::frame::Frame;
    let cam = scene.camera;
    let aspect = W as f32 / H as f32;
    let (s, s2) = pixels
        .par_iter()
        .map(|&i| {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5eed ^ i as u64);
            let (x, y) = ((i as u32 % W) as f32, (i as u32 / W) as f32);
            let (mut s, mut s2) = (0.0f64, 0.0f64);
            for _ in 0..CPU_PATHS {
                let nx = 2.0 * (x + rng.r#gen::<f32>()) / W as f32 - 1.0;
                let ny = 1.0 - 2.0 * (y + rng.r#gen::<f32>()) / H as f32;
                let (mut o, mut d) = (cam.position, cam.ray_dir(nx, ny, aspect));
                let mut throughput = 1.0f64;
                let mut value = 0.0f64;
                for _ in 0..max_segments {
                    let Some(hit) = scene.intersect(o, d, f32::MAX) else {
                        value = throughput * f64::from(L);
                        break;
                    };
                    let [a, b, c] = scene.indices[hit.triangle as usize]
                        .map(|k| Vec3::from_array(scene.positions[k as usize]));
                    let p = o + d * hit.t;
                    // The winding normal, outward (the sphere is centred at the origin).
                    let mut ng = (b - a).cross(c - a).normalize();
                    if ng.dot(p) < 0.0 {
                        ng = -ng;
                    }
                    let frame = Frame::from_normal(ng);
                    let wo = frame.to_local(-d);
                    let u = glam::Vec2::new(rng.r#gen(), rng.r#gen());
                    let Some(smp) = bsdf.sample(wo, rng.r#gen(), u) else {
                        break;
                    };
                    throughput *= f64::from(smp.weight.x);
                    if throughput == 0.0 {
                        break;
                    }
                    d = frame.to_world(smp.wi).normalize();
                    let scale = 2e-5 * (1.0 + p.abs().max_element());
                    o = p + ng * if d.dot(ng) > 0.0 { scale } else { -scale };
                }
                s += value;
                s2 += value * value;
            }
            (s, s2)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let n = (pixels.len() as f64) * f64::from(CPU_PATHS);
    let m = s / n;
    (m, ((s2 / n - m * m).max(0.0) / n).sqrt())
}

/// White plastic (ρ = 1) absorbs nothing: a smooth coat returns exactly L (its E = F), a
/// rough coat (GGX α = 0.3) L within the coat table's stated 1% per interaction (b = 1%·L,
/// the accuracy the brdf crate's two-sided plastic furnace grants it; convex sphere, so a
/// path meets the sphere once).
#[test]
fn white_plastic_furnace_is_l() {
    let Some(mut ctx) = context() else { return };
    for (json, bias, seed) in [
        (r#"{"bsdf":"plastic","alpha":0,"reflectance":1}"#, 0.0, 23),
        (
            r#"{"bsdf":"plastic","distribution":"ggx","alpha":0.3,"reflectance":1}"#,
            0.01 * L,
            24,
        ),
    ] {
        let scene = furnace_scene(json, L);
        let r = Renderer::new(ctx, &scene);
        let img = r.render(&settings(W, H, SPP, 16, seed));
        let all: Vec<Option<f32>> = (0..W * H).map(|_| Some(L)).collect();
        assert_check(json, &check(&img, &all, bias), f64::from(bias));
        ctx = r.ctx;
    }
}

/// A closed box, camera inside, every wall Lambertian ρ = 0.8 emitting E = 0.1: the radiance
/// everywhere solves L = E + ρL, so every pixel is E/(1 − ρ) = 0.5 exactly. Paths never
/// escape: only Russian roulette ends them before max_depth (here 200: truncation leaves
/// ρ^199 ≈ 5e-20 of L). A roulette without its 1/q, or one that starts too early and drops
/// energy, moves every pixel by ≫ 5 SE.
#[test]
fn closed_white_box_needs_roulette() {
    let Some(ctx) = context() else { return };
    let scene = closed_box(0.8, 0.1);
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&settings(W, H, SPP, 200, 25));
    let all: Vec<Option<f32>> = (0..W * H).map(|_| Some(0.5)).collect();
    assert_check("closed box ρ 0.8, E 0.1", &check(&img, &all, 0.0), 0.0);
}

/// An axis-aligned box [−1, 1]³ whose six walls face inward, camera at the centre.
fn closed_box(rho: f32, e: f32) -> Scene {
    let mut b = SceneBuilder::new("closed box");
    let mut m = material(&format!(r#"{{"bsdf":"diffuse","reflectance":{rho}}}"#));
    m.emission = [e; 3];
    let m = b.add_material(m);
    let c = |x: f32, y: f32, z: f32| [x, y, z];
    // Each quad counter-clockwise seen from inside (the origin).
    let walls = [
        [
            c(-1., -1., -1.),
            c(1., -1., -1.),
            c(1., 1., -1.),
            c(-1., 1., -1.),
        ], // z = −1
        [
            c(-1., -1., 1.),
            c(-1., 1., 1.),
            c(1., 1., 1.),
            c(1., -1., 1.),
        ], // z = +1
        [
            c(-1., -1., -1.),
            c(-1., 1., -1.),
            c(-1., 1., 1.),
            c(-1., -1., 1.),
        ], // x = −1
        [
            c(1., -1., -1.),
            c(1., -1., 1.),
            c(1., 1., 1.),
            c(1., 1., -1.),
        ], // x = +1
        [
            c(-1., -1., -1.),
            c(-1., -1., 1.),
            c(1., -1., 1.),
            c(1., -1., -1.),
        ], // y = −1
        [
            c(-1., 1., -1.),
            c(1., 1., -1.),
            c(1., 1., 1.),
            c(-1., 1., 1.),
        ], // y = +1
    ];
    for [p0, p1, p2, p3] in walls {
        b.add_mesh(quad(p0, p1, p2, p3, m)).expect("wall");
    }
    b.environment = Environment::constant([0.0; 3]);
    b.camera = Some(Camera::look_at(
        Vec3::new(0.0, 0.0, 0.3),
        Vec3::new(0.2, 0.1, -1.0),
        Vec3::Y,
        1.2,
    ));
    b.build()
}

/// A floor, a diffuse ball and a rough conductor ball under a coloured, non-constant
/// environment map (a blue upper sky, a bright orange sun patch, a green ground): NEE + MIS
/// (environment importance sampling) and BSDF-only sampling must agree per channel.
/// The kernel gives per-pixel variance of luminance only, so each channel's uncertainty comes
/// from R = 6 independent renders per estimator: per 8×8 block and channel, the Welch
/// statistic t = (m̄A − m̄B)/√(sA²/R + sB²/R) of the R block means has ≈ 10 degrees of freedom;
/// |t| < 7 has a false-alarm rate of 3.7e-5 per test, so 48 tests (16 blocks × 3 channels)
/// stay below 2e-3 family-wise. A wrong environment pdf (e.g. without the sin θ of the
/// lat-long map), a MIS weight that double counts, or a channel swapped in the map lookup
/// shifts blocks by many standard errors.
#[test]
fn nee_matches_bsdf_sampling_per_channel_under_an_env_map() {
    let Some(ctx) = context() else { return };
    let scene = env_map_scene();
    let r = Renderer::new(ctx, &scene);
    const R: usize = 6;
    let blocks = |nee: bool, spp: u32, seed0: u32| -> Vec<Vec<[f64; 3]>> {
        (0..R)
            .map(|k| {
                let img = r.render(&RenderSettings {
                    nee,
                    ..settings(W, H, spp, 4, seed0 + k as u32)
                });
                block_means(&img)
            })
            .collect()
    };
    let a = blocks(true, 16, 100);
    let b = blocks(false, 64, 200);
    let mut worst = 0.0_f64;
    for blk in 0..a[0].len() {
        for ch in 0..3 {
            let stats = |runs: &Vec<Vec<[f64; 3]>>| {
                let v: Vec<f64> = runs.iter().map(|r| r[blk][ch]).collect();
                let m = v.iter().sum::<f64>() / R as f64;
                let s2 = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (R - 1) as f64;
                (m, s2 / R as f64)
            };
            let ((ma, va), (mb, vb)) = (stats(&a), stats(&b));
            // Blocks whose samples all agree (sky only) have no scatter between runs; there the
            // means may differ only by f32 rounding of the sums (≤ 128 additions of ½ ulp:
            // 1e-5 relative), the floor of the standard error.
            let se = (va + vb)
                .sqrt()
                .max(1e-5 * ma.abs().max(mb.abs()))
                .max(1e-12);
            let t = (ma - mb) / se;
            worst = worst.max(t.abs());
            assert!(
                t.abs() < 7.0,
                "block {blk} channel {ch}: NEE {ma:.5} vs BSDF {mb:.5}, t = {t:.2}"
            );
        }
    }
    println!(
        "NEE vs BSDF-only under an env map: worst |t| {worst:.2} over {} blocks × 3",
        a[0].len()
    );
}

fn block_means(img: &RenderImage) -> Vec<[f64; 3]> {
    let mean = img.mean();
    let mut out = Vec::new();
    for by in 0..img.height / 8 {
        for bx in 0..img.width / 8 {
            let mut m = [0.0; 3];
            for y in 0..8 {
                for x in 0..8 {
                    let p = mean[((by * 8 + y) * img.width + bx * 8 + x) as usize];
                    for c in 0..3 {
                        m[c] += f64::from(p[c]) / 64.0;
                    }
                }
            }
            out.push(m);
        }
    }
    out
}

fn env_map_scene() -> Scene {
    let (w, h) = (32usize, 16usize);
    let mut texels = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let t = if (4..7).contains(&x) && (3..5).contains(&y) {
                [20.0, 8.0, 1.0] // the sun patch
            } else if y < h / 2 {
                [0.2, 0.35, 0.8]
            } else {
                [0.1, 0.3, 0.05]
            };
            texels.push(t);
        }
    }
    let mut b = SceneBuilder::new("env map test");
    render_common::add_floor_and_balls(&mut b, r#"{"bsdf":"conductor","alpha":0.3,"metal":"Au"}"#);
    b.environment = Environment::from_texels("test sky", w, h, texels).expect("env map");
    b.build()
}
