//! Texture sampling in the GPU path tracer: a quad facing the camera, filling the image, with a
//! 2×1 sRGB baseColor texture (left texel black, right texel white) on a glTF-mapped diffuse
//! material of reflectance ρ, under a constant environment L, max depth 2 (direct lighting).
//!
//! ## Expectations and tolerances
//! The texture is sampled with nearest filtering, so a hit with u < 0.5 (the left half of the
//! quad, which the camera centres) has reflectance exactly 0 and one with u ≥ 0.5 has ρ
//! (sRGB 255 decodes to 1). Nothing occludes the front hemisphere and the back hemisphere
//! carries no light (the light-leak rule), so the pixel expectation is ρ·L on the right, and
//! 0 on the left — exactly 0 for every sample there (f = 0 and the path stops), so the left
//! pixels are checked to be 0. On the right each pixel mean m_i of n samples has standard error
//! s_i/√n from the kernel's Σ Y, Σ Y²; as in `render_furnace.rs` a pixel passes when
//! |m_i − ρL| ≤ 5 s_i/√n (a pixel whose samples all agree must equal ρL to f32 rounding), 99%
//! must pass (s_i is itself estimated from n samples, so the z-scores have heavier tails than a
//! normal), and the mean over the tested right pixels must lie within 5 standard errors
//! √(Σ s_i²/n)/N of ρL. The two columns next to the centre line are not tested (their footprint
//! can touch the seam).

mod render_common;

use render_common::{Renderer, TexturedQuad, context, settings};
use specula_brdf::MaterialDesc;
use specula_gpu::pathtrace::gpu_scene::pack_textures;
use specula_gpu::pathtrace::luminance;
use specula_scene::material::{MaterialSource, SceneMaterial};
use specula_scene::{Environment, Scene, Texture, TextureData, Wrap};

const RHO: f32 = 0.5;
const L: f32 = 0.5;
const W: u32 = 32;
const H: u32 = 24;
const SPP: u32 = 64;

fn two_texel_texture() -> Texture {
    Texture {
        name: "black|white".into(),
        width: 2,
        height: 1,
        srgb: true,
        wrap: [Wrap::Repeat; 2],
        data: TextureData::Rgba8(vec![[0, 0, 0, 255], [255, 255, 255, 255]]),
    }
}

fn textured_quad_scene() -> Scene {
    let desc = MaterialDesc::from_json_str(&format!(r#"{{"bsdf":"diffuse","reflectance":{RHO}}}"#))
        .expect("material JSON");
    let mut m = SceneMaterial::plain("textured", desc, MaterialSource::MetallicRoughness);
    m.base_color_texture = Some(0);
    TexturedQuad::new(m, vec![two_texel_texture()], 2.0, (0.0, 1.0), L).scene()
}

#[test]
fn base_color_texture_modulates_reflectance() {
    let Some(ctx) = context() else { return };
    let scene = textured_quad_scene();
    let r = Renderer::new(ctx, &scene);
    assert!(r.gpu.warnings.is_empty(), "{:?}", r.gpu.warnings);
    let img = r.render(&settings(W, H, SPP, 2, 7));
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = img.spp as f32;
    let expected = RHO * L;
    let (mut tested, mut passed, mut left_bad) = (0usize, 0usize, 0usize);
    let (mut sum, mut sum_var) = (0.0f64, 0.0f64);
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let m = luminance(mean[i]);
            if x + 1 < W / 2 {
                if m.abs() > 1e-6 {
                    left_bad += 1;
                }
            } else if x > W / 2 {
                let se = (var[i] / n).sqrt();
                tested += 1;
                let ok = if var[i] == 0.0 {
                    (m - expected).abs() <= 1e-5
                } else {
                    (m - expected).abs() <= 5.0 * se
                };
                passed += usize::from(ok);
                sum += f64::from(m);
                sum_var += f64::from(var[i] / n);
            }
        }
    }
    let t = tested as f64;
    let (m, se) = (sum / t, sum_var.sqrt() / t);
    println!(
        "left: {left_bad} non-zero pixels; right: {passed}/{tested} pass, mean {m:.5} expected {expected:.5} (SE {se:.2e})"
    );
    assert_eq!(left_bad, 0, "black texel half is not black");
    assert!(tested > 100);
    assert!(
        passed as f64 >= 0.99 * t,
        "only {passed}/{tested} right pixels within tolerance"
    );
    assert!(
        (m - f64::from(expected)).abs() <= 5.0 * se,
        "right-half mean {m} vs {expected} (SE {se})"
    );
}

/// The emissive texture multiplies the emission: the same quad, black environment, emission E,
/// max depth 1 (emitters seen directly). Every sample of a pixel is then exactly E·texel (0 or
/// E), so the halves must be 0 and E to f32 rounding.
#[test]
fn emissive_texture_modulates_emission() {
    let Some(ctx) = context() else { return };
    let mut scene = textured_quad_scene();
    scene.environment = Environment::constant([0.0; 3]);
    let m = &mut scene.materials[0];
    m.base_color_texture = None;
    m.emission = [2.0; 3];
    m.emissive_texture = Some(0);
    let r = Renderer::new(ctx, &scene);
    let img = r.render(&settings(W, H, 4, 1, 7));
    let mean = img.mean();
    for y in 0..H {
        for x in (0..W).filter(|&x| x + 1 < W / 2 || x > W / 2) {
            let m = mean[(y * W + x) as usize];
            let e = if x < W / 2 { 0.0 } else { 2.0 };
            assert!(
                m.iter().all(|&c| (c - e).abs() <= 1e-5),
                "pixel ({x}, {y}) = {m:?}, expected {e}"
            );
        }
    }
}

/// Textures over the budget are skipped (header width 0) with a warning; no GPU needed.
#[test]
fn oversized_textures_are_skipped() {
    let mut scene = textured_quad_scene();
    scene.textures.push(two_texel_texture());
    // Room for the two headers and the first texture's two words only.
    let (words, warnings) = pack_textures(&scene, 4 * (8 + 2));
    assert_eq!(words.len(), 10);
    assert_eq!(&words[0..4], &[8, 2, 1, 1]);
    assert_eq!(&words[4..8], &[0, 0, 0, 0]);
    assert_eq!(words[9], u32::from_le_bytes([255; 4]));
    assert_eq!(warnings.len(), 1, "{warnings:?}");
}
