//! Stored-reference regression test of the bundled Cornell box (`assets/cornell.gltf`): a
//! 64 × 64, 64 spp render is compared per 16 × 16-pixel block with `tests/reference/cornell_64.exr`
//! (Specula, 1024 spp, seed 11; regenerate with the command in docs/PERFORMANCE-render.md, "Cornell
//! box regression reference"; the reference itself was checked against Mitsuba 3, figures there).
//!
//! Per block b: M_b is the mean Rec. 709 luminance of the block's pixels. Its variance in the
//! test render is V_b = Σ_p v_p / (n P²) (v_p the pixel's sample variance, n = 64 spp, P = 256
//! pixels), and the reference, the same estimator at n_ref = 1024 spp, adds V_b · n / n_ref.
//! z_b = (M_b − M_ref,b) / √(V_b (1 + n / n_ref)) is ≈ N(0, 1) when nothing changed (16 384
//! samples per block). Bounds: with 16 blocks, P(|z| > 3) = 0.27% each, so more than one such
//! block has probability ≈ C(16,2)·0.0027² ≈ 9·10⁻⁴; any |z| > 5 (p ≈ 6·10⁻⁷ per block) fails.
//! Why not smaller blocks or fewer samples: at 16 spp and 8 × 8 blocks the light's caustics
//! through the rough glass make the per-block distribution heavy-tailed — the sample variance
//! misses the rare bright paths, and 8 of 64 blocks reached |z| > 3 (max 4.99) between two
//! renders of the same binary. The test also checks that the comparison has power: the same
//! render scaled by 0.9 (a 10% energy loss) must fail it.

mod render_common;

use render_common::*;
use specula_gpu::pathtrace::{RenderImage, luminance};

const N: u32 = 64;
const BLOCK: u32 = 16;
const SPP: u32 = 64;
const REF_SPP: f64 = 1024.0;

fn reference() -> Vec<[f32; 3]> {
    use exr::prelude::*;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/reference/cornell_64.exr"
    );
    let img = read_first_rgba_layer_from_file(
        path,
        |res, _| vec![[0.0f32; 3]; res.width() * res.height()],
        |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * N as usize + pos.x()] = [r, g, b];
        },
    )
    .expect("tests/reference/cornell_64.exr");
    img.layer_data.channel_data.pixels
}

/// (|z| > 3 count, max |z|) of `img` (its luminance scaled by `scale`) against the reference.
fn z_test(img: &RenderImage, reference: &[[f32; 3]], scale: f64) -> (usize, f64) {
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = f64::from(img.spp);
    let p = f64::from(BLOCK * BLOCK);
    let (mut over3, mut worst) = (0, 0.0f64);
    for by in 0..N / BLOCK {
        for bx in 0..N / BLOCK {
            let (mut m, mut r, mut v) = (0.0, 0.0, 0.0);
            for y in by * BLOCK..(by + 1) * BLOCK {
                for x in bx * BLOCK..(bx + 1) * BLOCK {
                    let i = (y * N + x) as usize;
                    m += f64::from(luminance(mean[i])) * scale;
                    r += f64::from(luminance(reference[i]));
                    v += f64::from(var[i]) * scale * scale;
                }
            }
            let (m, r) = (m / p, r / p);
            let vb = v / (n * p * p) * (1.0 + n / REF_SPP);
            let z = (m - r) / vb.max(1e-30).sqrt();
            if z.abs() > 3.0 {
                over3 += 1;
            }
            worst = worst.max(z.abs());
        }
    }
    (over3, worst)
}

#[test]
fn cornell_box_matches_stored_reference() {
    let Some(ctx) = context() else { return };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/cornell.gltf");
    let scene = specula_scene::Scene::load(path).expect("cornell.gltf");
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&settings(N, N, SPP, 8, 0));
    let reference = reference();
    let (over3, worst) = z_test(&img, &reference, 1.0);
    println!("blocks with |z| > 3: {over3}, max |z| {worst:.2}");
    if over3 > 1 || worst > 5.0 {
        let out = std::env::temp_dir().join("cornell-actual.exr");
        let px = img.mean();
        let _ = exr::prelude::write_rgb_file(&out, N as usize, N as usize, |x, y| {
            let p = px[y * N as usize + x];
            (p[0], p[1], p[2])
        });
        panic!(
            "Cornell box differs from the reference: {over3} blocks |z| > 3, max |z| {worst:.2} (render written to {})",
            out.display()
        );
    }
    let (over3, worst) = z_test(&img, &reference, 0.9);
    println!("scaled by 0.9: blocks with |z| > 3: {over3}, max |z| {worst:.2}");
    assert!(
        over3 > 1 || worst > 5.0,
        "a 10% darker image passes: the test has no power"
    );
}

/// The two record fetches (`shaders/scene/fetch.wgsl` with 64-bit words, `fetch_narrow.wgsl`
/// with 32-bit ones) read the same bytes, so their images are bit-identical — on the Cornell
/// box (meshes, an area light, conductor and dielectric) and the showcase (environment,
/// textures). Skipped where the device has no 64-bit integers (only the narrow form runs).
#[test]
fn wide_and_narrow_record_fetch_render_the_same_bits() {
    use specula_gpu::pathtrace::{GpuScene, PathTracer, RecordFetch};
    let Some(ctx) = context() else { return };
    if RecordFetch::for_device(&ctx) == RecordFetch::Narrow {
        println!("no SHADER_INT64: only the narrow fetch exists here");
        return;
    }
    for name in ["cornell.gltf", "showcase.gltf"] {
        let path = format!("{}/../../assets/{name}", env!("CARGO_MANIFEST_DIR"));
        let scene = specula_scene::Scene::load(&path).expect("scene");
        let gpu = GpuScene::new(&ctx, &scene).expect("upload");
        let render = |fetch| {
            let tracer = PathTracer::for_scene_with(&ctx, &gpu, fetch).expect("pipeline");
            let (img, stats) = tracer
                .render(&ctx, &gpu, &settings(24, 16, 4, 8, 3), |_| {})
                .expect("render");
            assert_eq!(stats.nonfinite.count, 0, "{name} {fetch:?}");
            img
        };
        let (wide, narrow) = (render(RecordFetch::Wide), render(RecordFetch::Narrow));
        let bits = |img: &RenderImage| -> Vec<u32> {
            img.sum.iter().flatten().map(|v| v.to_bits()).collect()
        };
        assert!(
            wide.sum.iter().flatten().any(|&v| v > 0.0),
            "{name}: a black image"
        );
        assert_eq!(bits(&wide), bits(&narrow), "{name}: the two fetches differ");
    }
}

/// The wavefront kernels (`shaders/pathtrace_wavefront.wgsl`) run the megakernel's integrator
/// on the same random numbers, adding each pixel's samples in the same order, so the two images
/// are bit-identical: on the Cornell box (area light, conductor, dielectric) and the showcase
/// (environment, textures), with a pool of 5 rows so the 16 rows render in 4 tiles (the last
/// one partial), the whole image in one pass per sample, and 3 samples per pass (4 spp: a
/// partial last pass).
#[test]
fn wavefront_matches_megakernel() {
    use specula_gpu::pathtrace::{GpuScene, PathTracer, WavefrontTracer};
    let Some(ctx) = context() else { return };
    let bits =
        |img: &RenderImage| -> Vec<u32> { img.sum.iter().flatten().map(|v| v.to_bits()).collect() };
    for name in ["cornell.gltf", "showcase.gltf"] {
        let path = format!("{}/../../assets/{name}", env!("CARGO_MANIFEST_DIR"));
        let scene = specula_scene::Scene::load(&path).expect("scene");
        let gpu = GpuScene::new(&ctx, &scene).expect("upload");
        let s = settings(24, 16, 4, 8, 3);
        let (mega, _) = PathTracer::for_scene(&ctx, &gpu)
            .expect("pipeline")
            .render(&ctx, &gpu, &s, |_| {})
            .expect("render");
        assert!(
            mega.sum.iter().flatten().any(|&v| v > 0.0),
            "{name}: a black image"
        );
        let wave = WavefrontTracer::for_scene(&ctx, &gpu).expect("wavefront pipelines");
        for pool in [24 * 5, 24 * 16, 24 * 16 * 3] {
            let (img, stats) = wave
                .render_pooled(&ctx, &gpu, &s, pool, |_| {})
                .expect("wavefront render");
            assert_eq!(stats.nonfinite.count, 0, "{name}");
            assert_eq!(img.spp, 4);
            assert_eq!(
                bits(&img),
                bits(&mega),
                "{name}, pool {pool}: wavefront ≠ megakernel"
            );
        }
    }
}
