//! The rasterizer against the path tracer (both on lavapipe, the same `Scene`, the same
//! `bsdf_eval`):
//!
//! 1. `point_light_matches_path_tracer`: direct light from one point light, no occlusion, every
//!    model and distribution. The path tracer (max depth 2 = direct light) cannot see a point
//!    light, so its scene holds a small emissive sphere at the light's position with radiance L;
//!    its intensity toward ω is L·A⊥(ω), A⊥ the emitter mesh's exact projected area, and the
//!    raster's point light of intensity I is scaled by L·A⊥(ω_k)/I per target sphere k. The
//!    emitter's finite size changes the result by O((r/d)²) ≈ 10⁻⁴ (r = 0.03, d ≈ 3).
//!    Per-block Z-test (blocks of 16 lit interior pixels of one sphere):
//!    z = (R − P) / √(SE_P² + (ε P)²) with SE_P from the path tracer's per-pixel sample
//!    variances and ε = 3·10⁻³ for the raster's own rounding (Rgba16Float output, relative step
//!    2⁻¹¹, and the residual of the raster's 8 × 8 centre samples per pixel against the
//!    footprint the path tracer averages).
//!    Every |z| < 4.5: a two-sided 4.5σ bound has a per-block false alarm of 7·10⁻⁶, so over
//!    the ≈ 200 blocks the family-wise rate stays below 2·10⁻³.
//! 2. `ibl_split_sum_error_is_bounded`: one sphere under a smooth environment map, per model,
//!    distribution and α: the relative error of the raster's mean radiance over the sphere
//!    against the single-bounce path tracer (the split-sum approximation's error), bounded per
//!    model by the figures measured in `docs/raster-accuracy.md`.
//! 3. `area_light_error_is_bounded`: a quad area light over a plane and over a sphere (no
//!    occlusion), the raster's LTC integration (exact for Lambert) against the path tracer's NEE.
//!
//! `SPECULA_RASTER_REPORT=<dir>` writes the measured tables (CSV) there; `docs/raster-accuracy.md`
//! says how the charts are made from them.

mod render_common;

use glam::Vec3;
use render_common::{context, material, quad, settings};
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{GpuScene, KernelSpec, PathTracer, RenderImage, luminance};
use specula_gpu::raster::{RasterSettings, Rasterizer};
use specula_scene::mesh::uv_sphere;
use specula_scene::{
    Camera, Environment, LightKind, MeshInput, PunctualLight, Scene, SceneBuilder,
};

/// Projected area ½ Σ A_f |n_f · ω| of a closed mesh.
fn projected_area(m: &MeshInput, w: Vec3) -> f32 {
    m.indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vec3::from_array(m.positions[i as usize]));
            0.25 * (b - a).cross(c - a).dot(w).abs()
        })
        .sum()
}

/// The models of the point-light test: every kind, every distribution, α = 0.3.
fn all_models() -> Vec<(String, String)> {
    let mut v = vec![
        (
            "diffuse".into(),
            r#"{"bsdf":"diffuse","reflectance":0.6}"#.into(),
        ),
        (
            "oren_nayar".into(),
            r#"{"bsdf":"oren_nayar","reflectance":0.6,"sigma":0.3}"#.into(),
        ),
    ];
    for d in ["ggx", "beckmann", "blinn"] {
        v.push((
            format!("conductor {d}"),
            format!(r#"{{"bsdf":"conductor","metal":"Au","alpha":0.3,"distribution":"{d}"}}"#),
        ));
        v.push((
            format!("dielectric {d}"),
            format!(r#"{{"bsdf":"dielectric","int_ior":1.5,"alpha":0.3,"distribution":"{d}"}}"#),
        ));
        v.push((
            format!("plastic {d}"),
            format!(r#"{{"bsdf":"plastic","reflectance":0.5,"alpha":0.3,"distribution":"{d}"}}"#),
        ));
    }
    v
}

struct Pixel {
    /// Which sphere the pixel centre's ray hits.
    sphere: usize,
    index: usize,
}

/// Interior pixels of each sphere (|n·v| > 0.25) that the light at `light` reaches above the
/// local horizon (n·l > 0.1), by analytic ray–sphere casts through pixel centres.
fn lit_pixels(
    cam: &Camera,
    w: u32,
    h: u32,
    centers: &[Vec3],
    r: f32,
    light: Option<Vec3>,
) -> Vec<Pixel> {
    let mut out = Vec::new();
    let aspect = w as f32 / h as f32;
    for y in 0..h {
        for x in 0..w {
            let ndc_x = 2.0 * (x as f32 + 0.5) / w as f32 - 1.0;
            let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
            let d = cam.ray_dir(ndc_x, ndc_y, aspect);
            let mut best: Option<(f32, usize)> = None;
            for (k, c) in centers.iter().enumerate() {
                let oc = cam.position - *c;
                let b = oc.dot(d);
                let disc = b * b - (oc.length_squared() - r * r);
                if disc > 0.0 {
                    let t = -b - disc.sqrt();
                    if t > 0.0 && best.is_none_or(|(bt, _)| t < bt) {
                        best = Some((t, k));
                    }
                }
            }
            let Some((t, k)) = best else { continue };
            let p = cam.position + d * t;
            let n = (p - centers[k]) / r;
            let lit = light.is_none_or(|l| n.dot((l - p).normalize()) > 0.1);
            if -n.dot(d) > 0.25 && lit {
                out.push(Pixel {
                    sphere: k,
                    index: (y * w + x) as usize,
                });
            }
        }
    }
    out
}

/// Path-traced (generic pipeline) image of `scene` at max depth 2.
fn path_trace(
    ctx: &GpuContext,
    tracer: &PathTracer,
    scene: &Scene,
    w: u32,
    h: u32,
    spp: u32,
) -> RenderImage {
    let gpu = GpuScene::new(ctx, scene).expect("upload");
    tracer
        .render(ctx, &gpu, &settings(w, h, spp, 2, 7), |_| {})
        .expect("path trace")
        .0
}

fn raster_settings(w: u32, h: u32) -> RasterSettings {
    RasterSettings {
        width: w,
        height: h,
        msaa: 1,
        shadow_size: 0,
        background: false,
        ibl_transmission: false,
        emission: false,
        generic: true,
        ..RasterSettings::default()
    }
}

fn report(name: &str, header: &str, rows: &[String]) {
    if let Ok(dir) = std::env::var("SPECULA_RASTER_REPORT") {
        let path = std::path::Path::new(&dir).join(name);
        let text = format!("{header}\n{}\n", rows.join("\n"));
        std::fs::write(&path, text).expect("writing the report");
        println!("wrote {}", path.display());
    }
}

/// Raster samples per pixel and axis of `point_light_matches_path_tracer`.
const SUPERSAMPLE: u32 = 8;

/// The k × k box filter of `img` (width and height multiples of k), row-major.
fn box_downsample(img: &specula_gpu::raster::HdrImage, k: u32) -> Vec<[f32; 3]> {
    let (w, h) = (img.width / k, img.height / k);
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f64; 3];
            for sy in 0..k {
                for sx in 0..k {
                    let p = img.pixels[((y * k + sy) * img.width + x * k + sx) as usize];
                    for c in 0..3 {
                        acc[c] += f64::from(p[c]);
                    }
                }
            }
            let n = f64::from(k * k);
            out.push(acc.map(|a| (a / n) as f32));
        }
    }
    out
}

#[test]
fn point_light_matches_path_tracer() {
    let Some(ctx) = context() else { return };
    let models = all_models();
    let (w, h) = (96u32, 72u32);
    let r = 0.4;
    let centers: Vec<Vec3> = (0..models.len())
        .map(|k| Vec3::new((k % 4) as f32 - 1.5, 1.0 - (k / 4) as f32, 0.0))
        .collect();
    let light_pos = Vec3::new(0.0, 2.2, 3.0);
    let cam = Camera::look_at(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, Vec3::Y, 0.75);
    let build = |emitter: Option<&MeshInput>| {
        let mut b = SceneBuilder::new("point light test");
        for (k, (_, json)) in models.iter().enumerate() {
            let m = b.add_material(material(json));
            b.add_mesh(uv_sphere(centers[k], r, 24, 48, m))
                .expect("sphere");
        }
        if let Some(e) = emitter {
            let mut light = material(r#"{"bsdf":"diffuse","reflectance":0.0}"#);
            light.emission = [1000.0; 3];
            let m = b.add_material(light);
            let mut e = e.clone();
            e.material = m;
            b.add_mesh(e).expect("emitter");
        }
        b.environment = Environment::black();
        b.camera = Some(cam);
        b
    };
    let emitter = uv_sphere(light_pos, 0.03, 24, 48, 0);
    let pt_scene = build(Some(&emitter)).build();
    let intensity = 1000.0 * std::f32::consts::PI * 0.03 * 0.03;
    let mut rb = build(None);
    rb.lights.push(PunctualLight {
        name: "point".into(),
        kind: LightKind::Point,
        position: light_pos,
        direction: Vec3::NEG_Z,
        color: [1.0; 3],
        intensity,
        range: None,
    });
    let raster_scene = rb.build();

    let tracer = PathTracer::new(&ctx, KernelSpec::GENERIC).expect("path tracer");
    let pt = path_trace(&ctx, &tracer, &pt_scene, w, h, 256);
    // The raster shades pixel centres, the path tracer averages each pixel's footprint: on
    // these ≈ 13 px spheres an α = 0.3 Beckmann or Blinn highlight falls by ×5–×30 from one
    // pixel to the next (exponential tails, unlike GGX's power law), so one centre sample
    // misses the footprint mean by up to 40 % (measured: conductor beckmann block 0.00036 vs
    // 0.00050, z = −4.8). The raster therefore renders SUPERSAMPLE² centres per pixel and is
    // box-filtered like the path tracer's footprint.
    let mut raster = Rasterizer::new(
        &ctx,
        &raster_scene,
        raster_settings(w * SUPERSAMPLE, h * SUPERSAMPLE),
    )
    .expect("raster");
    let ras = box_downsample(
        &raster.render_hdr(&ctx).expect("raster render"),
        SUPERSAMPLE,
    );

    let pixels = lit_pixels(&cam, w, h, &centers, r, Some(light_pos));
    let (mean, var) = (pt.mean(), pt.luminance_variance());
    let n = f64::from(pt.spp);
    let mut rows = Vec::new();
    let mut worst = 0.0f64;
    for (k, (name, _)) in models.iter().enumerate() {
        let scale = f64::from(
            1000.0 * projected_area(&emitter, (centers[k] - light_pos).normalize()) / intensity,
        );
        let px: Vec<&Pixel> = pixels.iter().filter(|p| p.sphere == k).collect();
        assert!(px.len() >= 32, "{name}: only {} lit pixels", px.len());
        let (mut zmax, mut sum_r, mut sum_p) = (0.0f64, 0.0, 0.0);
        for block in px.chunks(16).filter(|b| b.len() == 16) {
            let (mut rr, mut pp, mut se2) = (0.0f64, 0.0f64, 0.0f64);
            for p in block {
                rr += f64::from(luminance(ras[p.index])) * scale;
                pp += f64::from(luminance(mean[p.index]));
                se2 += f64::from(var[p.index]) / n;
            }
            let m = block.len() as f64;
            let (rr, pp, se2) = (rr / m, pp / m, se2 / (m * m));
            let z = (rr - pp) / (se2 + (3e-3 * pp).powi(2)).sqrt().max(1e-12);
            zmax = zmax.max(z.abs());
            sum_r += rr;
            sum_p += pp;
            assert!(
                z.abs() < 4.5,
                "{name}: block raster {rr:.5} vs path tracer {pp:.5}, z = {z:+.2}"
            );
        }
        let rel = (sum_r - sum_p) / sum_p.max(1e-12);
        println!("{name:>20}: max |z| {zmax:.2}, sphere mean relative difference {rel:+.4}");
        rows.push(format!("{name},{zmax:.3},{rel:.5}"));
        worst = worst.max(zmax);
    }
    report(
        "raster-point.csv",
        "model,max_abs_z,relative_difference",
        &rows,
    );
    println!("worst |z| = {worst:.2}");
}

/// A smooth sky for the IBL test (128 × 64): a vertical gradient, a warm broad lobe and a
/// darker ground, every texel ≤ 3 so the path tracer's noise stays small.
fn test_sky() -> Environment {
    let (w, h) = (128usize, 64usize);
    let s = Vec3::new(0.6, 0.6, 0.5).normalize();
    let mut texels = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let uv = glam::Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let d = specula_scene::environment::uv_to_dir(uv);
            let sky = Vec3::new(0.35, 0.5, 0.8) * (0.4 + 0.6 * d.y.max(0.0));
            let ground = Vec3::new(0.25, 0.2, 0.15) * (1.0 + d.y.min(0.0));
            let lobe = Vec3::new(2.0, 1.7, 1.2) * d.dot(s).max(0.0).powi(6);
            texels.push(
                (sky * f32::from(d.y > 0.0) + ground * f32::from(d.y <= 0.0) + lobe).to_array(),
            );
        }
    }
    Environment::from_texels("test sky", w, h, texels).expect("sky")
}

/// Relative errors of the raster's mean luminance over `mask` against the path tracer's, and
/// the path tracer's own relative standard error of that mean.
fn mean_error(ras: &[[f32; 3]], pt: &RenderImage, mask: &[usize]) -> (f64, f64) {
    let (mean, var) = (pt.mean(), pt.luminance_variance());
    let n = f64::from(pt.spp);
    let (mut r, mut p, mut se2) = (0.0f64, 0.0f64, 0.0f64);
    for &i in mask {
        r += f64::from(luminance(ras[i]));
        p += f64::from(luminance(mean[i]));
        se2 += f64::from(var[i]) / n;
    }
    let m = mask.len().max(1) as f64;
    let p = (p / m).max(1e-12);
    ((r / m - p) / p, (se2.sqrt() / m) / p)
}

/// Split-sum error bounds per model family (|relative error of the sphere's mean|). Measured
/// on lavapipe (Mesa 25.0.7, this test, 64 spp; docs/raster-accuracy.md) over every
/// distribution and α ∈ {0.1, 0.3, 0.6, 1}, the worst |error| per family was: diffuse 0.003
/// (SH9 band limit), Oren–Nayar 0.058 (its σ shape is not captured), conductor 0.081 (Blinn
/// α 1; 0.072 when its albedo was Schlick's F0·A + B, whose excess for gold offset part of the
/// prefilter's lobe-shape deficit), dielectric 0.078 (Beckmann α 0.3; 0.109 before its reflection used its own
/// exact-Fresnel albedo instead of Schlick's F0·A + B), plastic 0.013. These are the split-sum's own bias
/// (the prefilter's n = v = r and the radiance/BSDF separation, which grow with α), not noise:
/// the path tracer's SE is ≤ 0.017 and is allowed separately (4.5 SE). Each bound is the worst
/// measured value plus 0.01 (the raster's Rgba16Float output, 2⁻¹¹ relative, and a margin for
/// the measurement's own noise: the path tracer at its seed), rounded up to the next 0.01.
fn ibl_bound(model: &str) -> f64 {
    match model {
        "diffuse" => 0.02,
        "oren_nayar" => 0.07,
        m if m.starts_with("conductor") => 0.09,
        m if m.starts_with("dielectric") => 0.09,
        _ => 0.03,
    }
}

#[test]
fn ibl_split_sum_error_is_bounded() {
    let Some(ctx) = context() else { return };
    let (w, h) = (40u32, 40u32);
    let cam = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 0.6);
    let build = |json: &str| {
        let mut b = SceneBuilder::new("ibl test");
        let m = b.add_material(material(json));
        b.add_mesh(uv_sphere(Vec3::ZERO, 1.0, 32, 64, m))
            .expect("sphere");
        b.environment = test_sky();
        b.camera = Some(cam);
        b.build()
    };
    let mut cases: Vec<(String, f32, String)> = vec![
        (
            "diffuse".into(),
            0.0,
            r#"{"bsdf":"diffuse","reflectance":0.6}"#.into(),
        ),
        (
            "oren_nayar".into(),
            0.0,
            r#"{"bsdf":"oren_nayar","reflectance":0.6,"sigma":0.3}"#.into(),
        ),
    ];
    for alpha in [0.1f32, 0.3, 0.6, 1.0] {
        for d in ["ggx", "beckmann", "blinn"] {
            cases.push((
                format!("conductor {d}"),
                alpha,
                format!(
                    r#"{{"bsdf":"conductor","metal":"Au","alpha":{alpha},"distribution":"{d}"}}"#
                ),
            ));
            cases.push((
                format!("dielectric {d}"),
                alpha,
                format!(
                    r#"{{"bsdf":"dielectric","int_ior":1.5,"alpha":{alpha},"distribution":"{d}"}}"#
                ),
            ));
            cases.push((
                format!("plastic {d}"),
                alpha,
                format!(
                    r#"{{"bsdf":"plastic","reflectance":0.5,"alpha":{alpha},"distribution":"{d}"}}"#
                ),
            ));
        }
    }
    let first = build(&cases[0].2);
    let mask: Vec<usize> = lit_pixels(&cam, w, h, &[Vec3::ZERO], 1.0, None)
        .iter()
        .map(|p| p.index)
        .collect();
    let tracer = PathTracer::new(&ctx, KernelSpec::GENERIC).expect("path tracer");
    let mut raster = Rasterizer::new(
        &ctx,
        &first,
        RasterSettings {
            ibl: true,
            ..raster_settings(w, h)
        },
    )
    .expect("raster");
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for (name, alpha, json) in &cases {
        let scene = build(json);
        let pt = path_trace(&ctx, &tracer, &scene, w, h, 64);
        raster
            .set_material(&ctx, 0, &scene.materials[0].desc)
            .expect("set_material");
        let ras = raster.render_hdr(&ctx).expect("raster render");
        let (e, se) = mean_error(&ras.pixels, &pt, &mask);
        println!(
            "{name:>20} α {alpha:<4}: split-sum relative error {e:+.4} (path tracer SE {se:.4})"
        );
        rows.push(format!("{name},{alpha},{e:.5},{se:.5}"));
        // The bound plus 4.5 standard errors of the reference's noise.
        if e.abs() > ibl_bound(name) + 4.5 * se {
            failures.push(format!("{name} α {alpha}: {e:+.4}"));
        }
    }
    report(
        "raster-ibl.csv",
        "model,alpha,relative_error,path_tracer_se",
        &rows,
    );
    assert!(
        failures.is_empty(),
        "split-sum error over the bound: {failures:?}"
    );
}

/// Area-light error bound (|relative error of the mean|), every model and α, derived in
/// docs/raster-accuracy.md §3: Lambertian receivers are integrated exactly, so their error is
/// the pixel-centre shading against the path tracer's pixel footprint (+0.8 % on the sphere at
/// this resolution, +0.1 % at 3× it); the glossy lobes add the LTC fit's error integrated over
/// the light, measured worst −4.5 % (dielectric GGX α 0.3 sphere, whose Fresnel is taken at one
/// half vector per light polygon: −3.8 % when the quad was two triangles, each with its own;
/// −3.4 % conductor GGX α 0.3 sphere, −3.1 % Beckmann α 0.3 plane). The bound is that worst
/// case rounded up, 0.05; the
/// path tracer's noise is allowed separately (4.5 SE). (The former midpoint quadrature needed
/// 0.15 below α 0.2: −17.8 % on the α 0.1 sphere; the dielectric with the lobe-average Fresnel
/// E_R(μo) instead of F at the light's half vector was +19 % on the plane.)
const AREA_BOUND: f64 = 0.05;

#[test]
fn area_light_error_is_bounded() {
    let Some(ctx) = context() else { return };
    let (w, h) = (96u32, 72u32);
    let materials: Vec<(&str, f32, &str)> = vec![
        ("diffuse", 1.0, r#"{"bsdf":"diffuse","reflectance":0.6}"#),
        (
            "conductor ggx",
            0.1,
            r#"{"bsdf":"conductor","fresnel":"none","alpha":0.1}"#,
        ),
        (
            "conductor ggx",
            0.3,
            r#"{"bsdf":"conductor","fresnel":"none","alpha":0.3}"#,
        ),
        (
            "conductor ggx",
            0.6,
            r#"{"bsdf":"conductor","fresnel":"none","alpha":0.6}"#,
        ),
        (
            "conductor beckmann",
            0.3,
            r#"{"bsdf":"conductor","fresnel":"none","distribution":"beckmann","alpha":0.3}"#,
        ),
        (
            "plastic ggx",
            0.3,
            r#"{"bsdf":"plastic","reflectance":0.5,"alpha":0.3}"#,
        ),
        (
            "dielectric ggx",
            0.3,
            r#"{"bsdf":"dielectric","int_ior":1.5,"alpha":0.3}"#,
        ),
        (
            "oren_nayar",
            1.0,
            r#"{"bsdf":"oren_nayar","reflectance":0.6,"sigma":0.5}"#,
        ),
    ];
    let cam = Camera::look_at(
        Vec3::new(0.0, 2.5, 3.0),
        Vec3::new(0.0, 0.2, 0.0),
        Vec3::Y,
        0.9,
    );
    let build = |json: &str, plane: bool| {
        let mut b = SceneBuilder::new("area light test");
        let m = b.add_material(material(json));
        let mut light = material(r#"{"bsdf":"diffuse","reflectance":0.0}"#);
        light.emission = [6.0; 3];
        let l = b.add_material(light);
        if plane {
            b.add_mesh(quad(
                [-2.0, 0.0, 2.0],
                [2.0, 0.0, 2.0],
                [2.0, 0.0, -2.0],
                [-2.0, 0.0, -2.0],
                m,
            ))
            .expect("plane");
        } else {
            b.add_mesh(uv_sphere(Vec3::new(0.0, 0.5, 0.0), 0.5, 32, 64, m))
                .expect("sphere");
        }
        // Faces down (counter-clockwise seen from below: (b − a) × (c − a) = −Y; both
        // renderers' emitters are one-sided), 1 above the sphere's top and over the plane's
        // centre, so that it lights what the camera sees. The camera (y = 2.5) sees only its
        // back, and it hides no visible point of the plane or the sphere: every camera ray to
        // them crosses y = 2 at z ≥ 1.9 > 0.5.
        b.add_mesh(quad(
            [-0.5, 2.0, 0.5],
            [-0.5, 2.0, -0.5],
            [0.5, 2.0, -0.5],
            [0.5, 2.0, 0.5],
            l,
        ))
        .expect("light");
        b.environment = Environment::black();
        b.camera = Some(cam);
        b.build()
    };
    let interior: std::collections::HashSet<usize> =
        lit_pixels(&cam, w, h, &[Vec3::new(0.0, 0.5, 0.0)], 0.5, None)
            .iter()
            .map(|p| p.index)
            .collect();
    let tracer = PathTracer::new(&ctx, KernelSpec::GENERIC).expect("path tracer");
    let mut raster: Option<Rasterizer> = None;
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for plane in [true, false] {
        for (name, alpha, json) in &materials {
            let scene = build(json, plane);
            let pt = path_trace(&ctx, &tracer, &scene, w, h, 256);
            // A fresh rasterizer per geometry (the area lights are part of the scene).
            if raster.is_none() || *name == "diffuse" {
                raster = Some(
                    Rasterizer::new(
                        &ctx,
                        &scene,
                        RasterSettings {
                            ibl: false,
                            ..raster_settings(w, h)
                        },
                    )
                    .expect("raster"),
                );
            }
            let r = raster.as_mut().expect("raster");
            r.set_material(&ctx, 0, &scene.materials[0].desc)
                .expect("set_material");
            let ras = r.render_hdr(&ctx).expect("raster render");
            let mean = pt.mean();
            // Lit pixels; on the sphere only its interior (|n·v| > 0.25): a silhouette pixel is
            // partly covered, which the path tracer averages over its footprint and the
            // raster shades at its centre, an error of the pixel, not of the quadrature.
            let mask: Vec<usize> = (0..mean.len())
                .filter(|&i| luminance(mean[i]) > 1e-3 && luminance(ras.pixels[i]) > 1e-3)
                .filter(|i| plane || interior.contains(i))
                .collect();
            let (e, se) = mean_error(&ras.pixels, &pt, &mask);
            let what = if plane { "plane" } else { "sphere" };
            println!(
                "{what:>6} {name:>18} α {alpha:<4}: LTC relative error {e:+.4} (path tracer SE {se:.4}, {} px)",
                mask.len()
            );
            rows.push(format!("{what},{name},{alpha},{e:.5},{se:.5}"));
            if e.abs() > AREA_BOUND + 4.5 * se {
                failures.push(format!("{what} {name} α {alpha}: {e:+.4}"));
            }
        }
    }
    report(
        "raster-area.csv",
        "geometry,model,alpha,relative_error,path_tracer_se",
        &rows,
    );
    assert!(
        failures.is_empty(),
        "area-light error over the bound: {failures:?}"
    );
}
