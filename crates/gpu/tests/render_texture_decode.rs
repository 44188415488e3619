//! Texture decoding and addressing in the path tracer, on the quad of `render_texture.rs`
//! (diffuse ρ = 1 facing the camera, constant environment L, max depth 2: a pixel expects
//! ρ·texel·L, exactly, since nothing occludes the front hemisphere and the back carries no
//! light). A 2 × 2 sRGB texture with four different grey levels, one per quadrant, checks the
//! sRGB decode of mid-tones (8-bit 64, 128, 188, 255: a linear read of 128 gives 0.50 instead of
//! 0.216) and the orientation (glTF UV (0, 0) is the image's top-left texel: a vertical flip
//! swaps the top and bottom quadrants, a horizontal one left and right). The same quad with UVs
//! over [−1, 2] and each wrap mode checks Repeat, ClampToEdge and MirroredRepeat.
//!
//! Tolerance: per region, the mean over the pixels whose footprint lies inside it (a pixel
//! on a seam can see two texels) must be within 5 standard errors
//! √(Σ s²/n)/N of ρ·texel·L (s² per pixel from the kernel's Σ Y, Σ Y²; 4 + 3 × 36 regions,
//! two-sided 5σ: family-wise false alarm < 1e-4). The levels decode to 0.051, 0.216, 0.503
//! and 1 (×L): neighbours differ by ≥ 0.08·L, and the printed SEs are far smaller, so a wrong
//! decode, a flip or a wrong wrap is many SE away.

mod render_common;

use render_common::{Renderer, TexturedQuad, context, luminance_stats, quad_region, settings};
use specula_brdf::MaterialDesc;
use specula_gpu::pathtrace::RenderImage;
use specula_scene::material::{MaterialSource, SceneMaterial};
use specula_scene::texture::srgb_to_linear;
use specula_scene::{Scene, Texture, TextureData, Wrap};

const L: f32 = 0.5;
const W: u32 = 32;
const H: u32 = 32;

/// Row-major from the top: top-left 64, top-right 128, bottom-left 188, bottom-right 255.
const LEVELS: [u8; 4] = [64, 128, 188, 255];

fn scene(uv_lo: f32, uv_hi: f32, wrap: Wrap) -> Scene {
    let tex = Texture {
        name: "four greys".into(),
        width: 2,
        height: 2,
        srgb: true,
        wrap: [wrap; 2],
        data: TextureData::Rgba8(LEVELS.iter().map(|&v| [v, v, v, 255]).collect()),
    };
    let desc = MaterialDesc::from_json_str(r#"{"bsdf":"diffuse","reflectance":1}"#)
        .expect("material JSON");
    let mut m = SceneMaterial::plain("textured", desc, MaterialSource::MetallicRoughness);
    m.base_color_texture = Some(0);
    // The quad fills the view (half-width 0.93 at z = 0): glTF UV (u_lo, v_lo) at the top left.
    TexturedQuad::new(m, vec![tex], 0.9, (uv_lo, uv_hi), L).scene()
}

/// Mean and SE of the luminance over the pixels of the quad (half-size 0.9, UV over [lo, hi])
/// whose footprint lies in the UV rectangle `r` ([`render_common::quad_region`]).
fn region(img: &RenderImage, lo: f32, hi: f32, r: (f32, f32, f32, f32)) -> (f64, f64, usize) {
    let px = quad_region(img, 0.9, (lo, hi), r);
    let (m, se) = luminance_stats(img, &px);
    (m, se, px.len())
}

fn expect(level: u8) -> f64 {
    f64::from(srgb_to_linear(f32::from(level) / 255.0) * L)
}

fn assert_region(
    what: &str,
    img: &RenderImage,
    lo: f32,
    hi: f32,
    r: (f32, f32, f32, f32),
    level: u8,
) {
    let (m, se, k) = region(img, lo, hi, r);
    let e = expect(level);
    println!("{what}: {k} px, mean {m:.5} expected {e:.5} (texel {level}, SE {se:.1e})");
    assert!(k >= 4, "{what}: only {k} pixels");
    assert!(
        (m - e).abs() <= 5.0 * se + 1e-6,
        "{what}: mean {m} vs {e} (SE {se})"
    );
}

#[test]
fn srgb_decode_and_orientation() {
    let Some(ctx) = context() else { return };
    let r = Renderer::new(ctx, &scene(0.0, 1.0, Wrap::Repeat));
    let img = r.render(&settings(W, H, 64, 2, 31));
    let quads = [
        ("top-left", (0.0, 0.5, 0.0, 0.5)),
        ("top-right", (0.5, 1.0, 0.0, 0.5)),
        ("bottom-left", (0.0, 0.5, 0.5, 1.0)),
        ("bottom-right", (0.5, 1.0, 0.5, 1.0)),
    ];
    for ((name, rg), level) in quads.iter().zip(LEVELS) {
        assert_region(name, &img, 0.0, 1.0, *rg, level);
    }
}

/// UVs over [−1, 2]: the texel column (and row) read at the centres of the six half-unit
/// bands, u ∈ {−0.75, −0.25, 0.25, 0.75, 1.25, 1.75}, per wrap mode (texel 0 for u mod 1 <
/// 0.5): Repeat → 0, 1, 0, 1, 0, 1; ClampToEdge → 0, 0, 0, 1, 1, 1; MirroredRepeat (reflected
/// about every integer) → 1, 0, 0, 1, 1, 0. The three patterns differ, so each mode is told
/// from the others (and from a mode that is ignored).
#[test]
fn wrap_modes() {
    let Some(mut ctx) = context() else { return };
    for (wrap, cols) in [
        (Wrap::Repeat, [0usize, 1, 0, 1, 0, 1]),
        (Wrap::ClampToEdge, [0, 0, 0, 1, 1, 1]),
        (Wrap::MirroredRepeat, [1, 0, 0, 1, 1, 0]),
    ] {
        let r = Renderer::new(ctx, &scene(-1.0, 2.0, wrap));
        let img = r.render(&settings(48, 48, 32, 2, 32));
        for (i, &ci) in cols.iter().enumerate() {
            for (j, &rj) in cols.iter().enumerate() {
                let (u0, v0) = (-1.0 + 0.5 * i as f32, -1.0 + 0.5 * j as f32);
                assert_region(
                    &format!("{wrap:?} band ({i}, {j})"),
                    &img,
                    -1.0,
                    2.0,
                    (u0, u0 + 0.5, v0, v0 + 0.5),
                    LEVELS[rj * 2 + ci],
                );
            }
        }
        ctx = r.ctx;
    }
}
