//! glTF features both renderers must read (`crates/scene/tests/data/good/quad_*.gltf`, written
//! by `cargo run -p specula-scene --example make_good_corpus`): COLOR_0 as normalized u8 RGBA
//! and as float RGB, a base-colour texture on TEXCOORD_1, and a KHR_texture_transform with
//! offset, rotation, scale and a texCoord override. Each file is a 2 × 2 quad in z = 0 facing
//! +Z that exactly fills the view of its camera at z = 4 (tan(yfov/2) · 4 = 1, so pixel (i, j)
//! of a W × W image sees the quad point x = 2(i + ½)/W − 1, y = 1 − 2(j + ½)/W), under a
//! constant white environment L = 1, with a glTF-mapped Lambertian (metallic 0, roughness 1,
//! specularFactor 0: the plastic with η = 1, f = ρ/π, ρ the base colour).
//!
//! ## Expectations (computed here from the files' parameters, not from the renderers)
//! The radiance leaving a Lambertian of albedo ρ lit by a constant L = 1 over its upper
//! hemisphere is ρ · (1/π) · ∫ cos θ dω = ρ, whatever the view direction. ρ at (x, y):
//! - COLOR_0: baseColorFactor × the corners' colours interpolated bilinearly (the corners are
//!   planar, so this is also each triangle's barycentric interpolation); u8 as c / 255.
//! - textures: TEXCOORD_1 is ((x + 1)/2, (1 − y)/2) (TEXCOORD_0 is one constant texel, what a
//!   renderer ignoring the slot's set shows); the transform quad maps it through the
//!   extension's T · R · S written out below in f64; nearest texel with the sampler's wrap; the
//!   sRGB texel decoded by the sRGB formula in f64.
//!   Only pixels whose footprint grown by one pixel lies inside one texel are compared (the
//!   four corners of that square map into one texel cell, a convex parallelogram).
//!
//! ## Tolerances
//! - Path tracer, level: per region (every clean pixel of a texel, or 4 × 4 pixel blocks for
//!   the colour gradients), the mean luminance within 5 standard errors of the expectation (s²
//!   per pixel from the kernel's Σ Y, Σ Y²; at most ~64 regions per file, two-sided 5σ:
//!   family-wise false alarm < 4·10⁻⁵). The colour quads' ρ varies inside a pixel, but the
//!   sample weight w of a Lambertian under a constant sky does not depend on the point in the
//!   pixel, so E[ρ(x) w] = ρ(pixel centre) for a linear ρ.
//! - Path tracer, colour: every sample of a pixel inside one texel carries ρ times one scalar
//!   weight (NEE and BSDF sampling of a Lambertian under a white sky do not depend on ρ's
//!   hue), so each pixel's channels are ρ_c · Y_pixel / Y(ρ) up to f32 rounding of 64-term
//!   sums of per-channel products (≲ 64 · 2⁻²⁴ ≈ 4·10⁻⁶ relative); checked at 10⁻⁴ of the
//!   pixel's largest channel. A texel off by one, a wrong UV set or an undecoded sRGB value
//!   changes a ratio by more than 0.05.
//! - Rasterizer: the constant sky's SH9 irradiance is π L, so each pixel is ρ(pixel centre);
//!   the Rgba16Float target rounds to 2⁻¹¹ = 4.9·10⁻⁴ relative, and the SH9 projection of the
//!   constant sky by quadrature over the environment pyramid adds its own error (the worst
//!   relative error measured over the four files, printed by the test, is 9.3·10⁻⁴): checked
//!   at 2·10⁻³ relative + 10⁻⁴ absolute per channel, about twice what was seen.
//! - Emissive slot: the transform quad's texture moved to the emissive slot (emission 1, with
//!   the slot's TEXCOORD_1 and transform), seen directly (path tracer max depth 1; raster
//!   without IBL): every sample of a clean pixel is the texel, so the path tracer must give it
//!   to f32 rounding of the 64-sample mean (10⁻⁵ relative), the raster to its 2·10⁻³.
//! - Raster normal map (the path tracer's is tested in `render_texture_material.rs`): a glTF-
//!   mapped Lambertian ρ = 1 with a 2 × 2 tangent-space normal map (T = +X, B = +Y, N = +Z,
//!   given tangents) under one directional light of irradiance E from ω_l, no IBL: each pixel
//!   inside a texel is E/π · max(0, n·ω_l), n = normalize(2 · texel/255 − 1) computed here in
//!   f64; 2·10⁻³ relative (the f16 target's 2⁻¹¹ and f32 normalisations) + 10⁻⁵.
//! - Raster = path tracer for the textured diffuse quad: per texel region, each channel's PT
//!   mean within 5 standard errors (the luminance error scaled by ρ_c / Y(ρ), exact for a
//!   scalar weight as above) plus the raster's 2·10⁻³ of the raster value.

mod render_common;

use render_common::{context, settings};
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{GpuScene, PathTracer, RenderImage, luminance};
use specula_gpu::raster::{RasterSettings, Rasterizer};
use specula_scene::{EnvironmentKind, Scene};
use std::path::Path;

#[path = "../../scene/tests/common/quad_params.rs"]
mod corpus;

const W: u32 = 32;
const SPP: u32 = 64;

fn load(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scene/tests/data/good")
        .join(name);
    let s = Scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        s.report.warnings.is_empty(),
        "{name}: {:?}",
        s.report.warnings
    );
    assert!(
        matches!(s.environment.kind, EnvironmentKind::Constant(c) if c == [1.0; 3]),
        "{name}: the white sky"
    );
    s
}

fn srgb_decode(c: u8) -> f64 {
    let c = f64::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Nearest texel index of coordinate t over n texels: repeat or clamp-to-edge.
fn texel_index(t: f64, n: usize, repeat: bool) -> usize {
    let f = if repeat {
        t - t.floor()
    } else {
        t.clamp(0.0, 1.0)
    };
    ((f * n as f64).floor() as usize).min(n - 1)
}

/// The expected ρ at quad point (x, y) and, for textures, the texel it reads.
type Albedo = fn(f64, f64) -> ([f64; 3], Option<usize>);

fn colors_u8(x: f64, y: f64) -> ([f64; 3], Option<usize>) {
    let c = corpus::QUAD_COLORS_U8.map(|c| c.map(|v| f64::from(v) / 255.0));
    (bilinear(&c.map(|c| [c[0], c[1], c[2]]), x, y), None)
}

fn colors_f32(x: f64, y: f64) -> ([f64; 3], Option<usize>) {
    let c = corpus::QUAD_COLORS_F32.map(|c| c.map(f64::from));
    (bilinear(&c, x, y), None)
}

/// baseColorFactor × the corner colours (−1,−1), (1,−1), (1,1), (−1,1) interpolated at (x, y).
fn bilinear(c: &[[f64; 3]; 4], x: f64, y: f64) -> [f64; 3] {
    let (s, t) = ((x + 1.0) / 2.0, (y + 1.0) / 2.0);
    std::array::from_fn(|k| {
        let v = (1.0 - s) * (1.0 - t) * c[0][k]
            + s * (1.0 - t) * c[1][k]
            + s * t * c[2][k]
            + (1.0 - s) * t * c[3][k];
        f64::from(corpus::QUAD_COLOR_FACTOR[k]) * v
    })
}

/// TEXCOORD_1 at quad point (x, y).
fn uv1(x: f64, y: f64) -> (f64, f64) {
    ((x + 1.0) / 2.0, (1.0 - y) / 2.0)
}

fn texcoord1(x: f64, y: f64) -> ([f64; 3], Option<usize>) {
    let (u, v) = uv1(x, y);
    let k = texel_index(v, 2, false) * 2 + texel_index(u, 2, false);
    (corpus::QUAD_TEXELS_2X2[k].map(srgb_decode), Some(k))
}

fn transform(x: f64, y: f64) -> ([f64; 3], Option<usize>) {
    let (u, v) = uv1(x, y);
    let (o, r, s) = corpus::QUAD_TRANSFORM;
    let (r, sx, sy) = (f64::from(r), f64::from(s[0]), f64::from(s[1]));
    // KHR_texture_transform: uv' = T(offset) · R(rotation) · S(scale) · (u, v, 1), R read row
    // by row as [[cos r, sin r], [−sin r, cos r]] (the extension's README, its example of the
    // lower-left quadrant turned 90°, three.js and the Khronos sample viewer).
    let (su, sv) = (sx * u, sy * v);
    let tu = f64::from(o[0]) + r.cos() * su + r.sin() * sv;
    let tv = f64::from(o[1]) - r.sin() * su + r.cos() * sv;
    let k = texel_index(tv, 4, true) * 4 + texel_index(tu, 4, true);
    (corpus::quad_texels_4x4()[k].map(srgb_decode), Some(k))
}

/// Quad point seen by the centre of pixel (i, j), and half a pixel in quad units.
fn pixel_point(i: u32, j: u32) -> (f64, f64) {
    let px = 2.0 / f64::from(W);
    (
        -1.0 + px * (f64::from(i) + 0.5),
        1.0 - px * (f64::from(j) + 0.5),
    )
}

/// Per pixel: the expected ρ at its centre, and the texel when its footprint grown by one
/// pixel lies inside one texel (`None` for the texture files' seam pixels).
fn expectations(albedo: Albedo) -> Vec<Option<([f64; 3], Option<usize>)>> {
    let grown = 1.5 * 2.0 / f64::from(W);
    let mut out = Vec::new();
    for j in 0..W {
        for i in 0..W {
            let (x, y) = pixel_point(i, j);
            let (rho, texel) = albedo(x, y);
            let clean = texel.is_none()
                || [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .all(|(a, b)| albedo(x + a * grown, y + b * grown).1 == texel);
            out.push(clean.then_some((rho, texel)));
        }
    }
    out
}

fn lum(c: [f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// Regions of clean pixels: per texel for textures, 4 × 4 pixel blocks for colour gradients.
fn regions(exp: &[Option<([f64; 3], Option<usize>)>]) -> Vec<Vec<usize>> {
    let mut map: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (p, e) in exp.iter().enumerate() {
        if let Some((_, texel)) = e {
            let (i, j) = (p as u32 % W, p as u32 / W);
            let key = texel.unwrap_or((j / 4 * (W / 4) + i / 4) as usize);
            map.entry(key).or_default().push(p);
        }
    }
    map.into_values().collect()
}

/// Per region: (expected mean ρ, PT mean RGB, PT standard error of the luminance mean).
fn region_stats(
    img: &RenderImage,
    exp: &[Option<([f64; 3], Option<usize>)>],
    px: &[usize],
) -> ([f64; 3], [f64; 3], f64) {
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = px.len() as f64;
    let mut want = [0.0; 3];
    let mut got = [0.0; 3];
    let mut v = 0.0;
    for &p in px {
        let (rho, _) = exp[p].expect("clean pixel");
        for k in 0..3 {
            want[k] += rho[k] / n;
            got[k] += f64::from(mean[p][k]) / n;
        }
        v += f64::from(var[p]) / f64::from(img.spp);
    }
    (want, got, v.sqrt() / n)
}

fn path_trace(ctx: &GpuContext, tracer: &PathTracer, scene: &Scene) -> RenderImage {
    let gpu = GpuScene::new(ctx, scene).expect("upload");
    assert!(tracer.serves_scene(&gpu));
    let (img, stats) = tracer
        .render(ctx, &gpu, &settings(W, W, SPP, 2, 7), |_| {})
        .expect("render");
    assert_eq!(stats.nonfinite.count, 0, "{:?}", stats.nonfinite);
    img
}

fn rasterize(ctx: &GpuContext, scene: &Scene) -> Vec<[f32; 3]> {
    rasterize_with(ctx, scene, true)
}

fn rasterize_with(ctx: &GpuContext, scene: &Scene, ibl: bool) -> Vec<[f32; 3]> {
    let s = RasterSettings {
        ibl,
        emission: !ibl,
        width: W,
        height: W,
        msaa: 1,
        shadow_size: 0,
        background: false,
        ibl_transmission: false,
        ..RasterSettings::default()
    };
    let mut r = Rasterizer::new(ctx, scene, s).expect("rasterizer");
    let img = r.render_hdr(ctx).expect("raster frame");
    assert_eq!(img.non_finite.count, 0, "{:?}", img.non_finite);
    img.pixels
}

/// Checks one file with both renderers; returns the PT image and the raster pixels.
fn check_file(
    ctx: &GpuContext,
    tracer: &PathTracer,
    name: &str,
    albedo: Albedo,
) -> (RenderImage, Vec<[f32; 3]>) {
    let scene = load(name);
    let exp = expectations(albedo);
    let regions = regions(&exp);
    assert!(regions.len() >= 4, "{name}: {} regions", regions.len());
    let img = path_trace(ctx, tracer, &scene);
    let mean = img.mean();
    for px in &regions {
        let (want, got, se) = region_stats(&img, &exp, px);
        let (yw, yg) = (lum(want), lum(got));
        assert!(
            (yg - yw).abs() <= 5.0 * se,
            "{name}: PT region of {} pixels (first {}): Y {yg:.4} vs {yw:.4} (5σ = {:.4}); RGB {got:?} vs {want:?}",
            px.len(),
            px[0],
            5.0 * se
        );
    }
    for (p, e) in exp.iter().enumerate() {
        let Some((rho, Some(_))) = e else { continue };
        let c = mean[p];
        let y = f64::from(luminance(c));
        let top = c.iter().fold(0.0f32, |a, &b| a.max(b)) as f64;
        for k in 0..3 {
            let want = rho[k] * y / lum(*rho);
            assert!(
                (f64::from(c[k]) - want).abs() <= 1e-4 * top,
                "{name}: PT pixel {p} channel {k}: {} vs ρ_c Y/Y(ρ) = {want} (ρ {rho:?})",
                c[k]
            );
        }
    }
    let ras = rasterize(ctx, &scene);
    let mut worst = 0.0f64;
    for (p, e) in exp.iter().enumerate() {
        let Some((rho, _)) = e else { continue };
        for k in 0..3 {
            let got = f64::from(ras[p][k]);
            worst = worst.max((got - rho[k]).abs() / rho[k].max(1e-3));
            assert!(
                (got - rho[k]).abs() <= 2e-3 * rho[k] + 1e-4,
                "{name}: raster pixel {p} channel {k}: {got} vs ρ {}",
                rho[k]
            );
        }
    }
    println!("{name}: raster worst relative error {worst:.2e}");
    (img, ras)
}

#[test]
fn vertex_colors_texcoord1_and_texture_transform_in_both_renderers() {
    let Some(ctx) = context() else { return };
    // One path-tracing pipeline serves the four files: their one material kind, and every
    // texture path compiled in (`PathTracer::new`).
    let first = GpuScene::new(&ctx, &load("quad_colors_u8.gltf")).expect("upload");
    let tracer = PathTracer::new(&ctx, first.spec).expect("pipeline");
    let files: [(&str, Albedo); 4] = [
        ("quad_colors_u8.gltf", colors_u8),
        ("quad_colors_float.gltf", colors_f32),
        ("quad_texcoord1.gltf", texcoord1),
        ("quad_transform.gltf", transform),
    ];
    for (name, albedo) in files {
        let (img, ras) = check_file(&ctx, &tracer, name, albedo);
        if name == "quad_texcoord1.gltf" {
            // Raster = path tracer, per texel region and channel.
            let exp = expectations(albedo);
            for px in regions(&exp) {
                let (want, got, se) = region_stats(&img, &exp, &px);
                let n = px.len() as f64;
                for k in 0..3 {
                    let r: f64 = px.iter().map(|&p| f64::from(ras[p][k])).sum::<f64>() / n;
                    let tol = 5.0 * se * want[k] / lum(want) + 2e-3 * r;
                    assert!(
                        (got[k] - r).abs() <= tol,
                        "raster {r} vs PT {} (channel {k}, tolerance {tol})",
                        got[k]
                    );
                }
            }
        }
    }
}

#[test]
fn emissive_texture_through_its_transform_in_both_renderers() {
    let Some(ctx) = context() else { return };
    let mut scene = load("quad_transform.gltf");
    let m = &mut scene.materials[0];
    m.emissive_texture = m.base_color_texture.take();
    m.emissive_uv = m.base_color_uv;
    m.emission = [1.0; 3];
    let gpu = GpuScene::new(&ctx, &scene).expect("upload");
    let tracer = PathTracer::for_scene(&ctx, &gpu).expect("pipeline");
    let (img, stats) = tracer
        .render(&ctx, &gpu, &settings(W, W, SPP, 1, 7), |_| {})
        .expect("render");
    assert_eq!(stats.nonfinite.count, 0, "{:?}", stats.nonfinite);
    let pt = img.mean();
    let ras = rasterize_with(&ctx, &scene, false);
    let mut compared = 0;
    for (p, e) in expectations(transform).iter().enumerate() {
        let Some((texel, Some(_))) = e else { continue };
        compared += 1;
        for k in 0..3 {
            let (a, b) = (f64::from(pt[p][k]), f64::from(ras[p][k]));
            assert!(
                (a - texel[k]).abs() <= 1e-5 * texel[k] + 1e-7,
                "PT pixel {p} channel {k}: {a} vs texel {}",
                texel[k]
            );
            assert!(
                (b - texel[k]).abs() <= 2e-3 * texel[k] + 1e-4,
                "raster pixel {p} channel {k}: {b} vs texel {}",
                texel[k]
            );
        }
    }
    assert!(compared >= W * W / 8, "{compared} clean pixels");
}

#[test]
fn raster_normal_map_bends_the_shading_normal() {
    use render_common::TexturedQuad;
    use specula_scene::material::{MaterialSource, SceneMaterial};
    use specula_scene::{Environment, LightKind, PunctualLight, Texture, TextureData, Wrap};
    let Some(ctx) = context() else { return };
    let enc = |v: f64| ((v + 1.0) * 0.5 * 255.0).round() as u8;
    let tilt = |x: f64, y: f64| {
        let z = (1.0 - x * x - y * y).sqrt();
        [enc(x), enc(y), enc(z), 255]
    };
    let s40 = 40f64.to_radians().sin();
    let texels = [
        tilt(0.0, 0.0),
        tilt(s40, 0.0),
        tilt(0.0, s40),
        tilt(0.0, -s40),
    ];
    let desc = specula_brdf::MaterialDesc::from_json_str(r#"{"bsdf":"diffuse","reflectance":1}"#)
        .expect("material");
    let mut m = SceneMaterial::plain("normal mapped", desc, MaterialSource::MetallicRoughness);
    m.normal_texture = Some(0);
    m.normal_scale = 1.0;
    let tex = Texture {
        name: "normals".into(),
        width: 2,
        height: 2,
        srgb: false,
        wrap: [Wrap::ClampToEdge; 2],
        data: TextureData::Rgba8(texels.to_vec()),
    };
    let mut q = TexturedQuad::new(m, vec![tex], 0.9, (0.0, 1.0), 0.0);
    q.tangent = Some([1.0, 0.0, 0.0, 1.0]);
    q.environment = Environment::constant([0.0; 3]);
    let mut scene = q.scene();
    let wl = glam::Vec3::new(0.3, 0.5, 1.0).normalize();
    let e = 2.0f32;
    scene.lights.push(PunctualLight {
        name: "sun".into(),
        kind: LightKind::Directional,
        position: glam::Vec3::ZERO,
        direction: -wl,
        color: [1.0; 3],
        intensity: e,
        range: None,
    });
    let s = RasterSettings {
        width: W,
        height: W,
        msaa: 1,
        shadow_size: 0,
        ibl: false,
        background: false,
        emission: false,
        ..RasterSettings::default()
    };
    let mut r = Rasterizer::new(&ctx, &scene, s).expect("rasterizer");
    let img = r.render_hdr(&ctx).expect("frame");
    assert_eq!(img.non_finite.count, 0, "{:?}", img.non_finite);
    // Pixel (i, j) sees z = 0 at ±QUAD_VIEW_HALF; u along +X, v along −Y over the half-size 0.9.
    let view = f64::from(render_common::QUAD_VIEW_HALF);
    let (half, px) = (0.9, 2.0 * view / f64::from(W));
    let texel_at = |x: f64, y: f64| {
        let (u, v) = ((x + half) / (2.0 * half), (half - y) / (2.0 * half));
        ((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v))
            .then(|| usize::from(v >= 0.5) * 2 + usize::from(u >= 0.5))
    };
    let wl = [f64::from(wl.x), f64::from(wl.y), f64::from(wl.z)];
    let mut per_texel = [0usize; 4];
    for j in 0..W {
        for i in 0..W {
            let x = (2.0 * (f64::from(i) + 0.5) / f64::from(W) - 1.0) * view;
            let y = (1.0 - 2.0 * (f64::from(j) + 0.5) / f64::from(W)) * view;
            let k = texel_at(x, y);
            let clean = k.is_some()
                && [(-1.5, -1.5), (1.5, -1.5), (1.5, 1.5), (-1.5, 1.5)]
                    .iter()
                    .all(|(a, b)| texel_at(x + a * px, y + b * px) == k);
            let Some(k) = k.filter(|_| clean) else {
                continue;
            };
            per_texel[k] += 1;
            let d = [0, 1, 2].map(|c| 2.0 * f64::from(texels[k][c]) / 255.0 - 1.0);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let cos = (d[0] * wl[0] + d[1] * wl[1] + d[2] * wl[2]) / len;
            let want = f64::from(e) / std::f64::consts::PI * cos.max(0.0);
            let got = img.pixels[(j * W + i) as usize];
            for (c, g) in got.iter().enumerate() {
                assert!(
                    (f64::from(*g) - want).abs() <= 2e-3 * want + 1e-5,
                    "texel {k} pixel ({i}, {j}) channel {c}: {g} vs {want}"
                );
            }
        }
    }
    assert!(per_texel.iter().all(|&n| n >= 16), "{per_texel:?}");
}
