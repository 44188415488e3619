//! Shared pieces of the render tests: the device (`../adapter/mod.rs`: a missing adapter fails
//! when a GPU is expected, else the test prints `SKIPPED` and returns), small analytic scenes,
//! and per-pixel statistics.

#![allow(dead_code, reason = "each test binary uses a subset")]

use glam::Vec3;
use specula_brdf::MaterialDesc;
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{
    Budget, GpuScene, PathTracer, RenderImage, RenderSettings, RenderStats, luminance,
};
use specula_scene::material::{MaterialSource, SceneMaterial};
use specula_scene::{Camera, Environment, MeshInput, Scene, SceneBuilder};

#[path = "../adapter/mod.rs"]
mod adapter;

/// The device, or `None` after a `SKIPPED` line (see `../adapter/mod.rs`). The caller's test
/// name is taken from the test thread's name (libtest names each thread after its test).
pub fn context() -> Option<GpuContext> {
    let name = std::thread::current()
        .name()
        .unwrap_or("GPU render test")
        .to_string();
    adapter::context_for(&name)
}

pub fn material(json: &str) -> SceneMaterial {
    let desc = MaterialDesc::from_json_str(json).expect("material JSON");
    SceneMaterial::plain("test", desc, MaterialSource::Extras)
}

/// A faceted UV sphere (no shared vertices, so the generated normals are the face normals and
/// shading equals geometry: the furnace expectations are then exact).
pub fn faceted_sphere(center: Vec3, radius: f32, rings: u32, segments: u32) -> MeshInput {
    let p = |i: u32, j: u32| {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        let phi = std::f32::consts::TAU * j as f32 / segments as f32;
        (center
            + radius
                * Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                ))
        .to_array()
    };
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let quad = [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)];
            for t in [[0, 1, 2], [0, 2, 3]] {
                let base = positions.len() as u32;
                positions.extend(t.map(|k| quad[k]));
                indices.push([base, base + 1, base + 2]);
            }
        }
    }
    MeshInput {
        positions,
        indices,
        ..Default::default()
    }
}

/// A unit sphere of `json` material at the origin, a camera at +4 Z, constant environment `l`.
pub fn furnace_scene(json: &str, l: f32) -> Scene {
    let mut b = SceneBuilder::new("furnace test");
    let m = b.add_material(material(json));
    let mut sphere = faceted_sphere(Vec3::ZERO, 1.0, 48, 96);
    sphere.material = m;
    b.add_mesh(sphere).expect("sphere");
    b.environment = Environment::constant([l; 3]);
    b.camera = Some(Camera::look_at(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        0.6,
    ));
    b.build()
}

/// A quad (two triangles) with corners a, b, c, d counter-clockwise seen from the front.
pub fn quad(a: [f32; 3], b: [f32; 3], c: [f32; 3], d: [f32; 3], material: u32) -> MeshInput {
    MeshInput {
        positions: vec![a, b, c, d],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Default::default()
    }
}

/// A diffuse floor, a diffuse sphere, a rough conductor sphere, a downward-facing area light
/// and a dim constant environment: both kinds of emitter, diffuse and glossy MIS.
pub fn lit_scene() -> Scene {
    let mut b = SceneBuilder::new("lit test");
    add_floor_and_balls(
        &mut b,
        r#"{"bsdf":"conductor","alpha":0.3,"fresnel":"none"}"#,
    );
    let mut light = material(r#"{"bsdf":"diffuse","reflectance":0.0}"#);
    light.emission = [8.0, 8.0, 8.0];
    let light = b.add_material(light);
    // Seen from below (−Y) the corners run counter-clockwise: the light faces down.
    b.add_mesh(quad(
        [-0.5, 2.0, -0.5],
        [0.5, 2.0, -0.5],
        [0.5, 2.0, 0.5],
        [-0.5, 2.0, 0.5],
        light,
    ))
    .expect("light");
    b.environment = Environment::constant([0.2, 0.25, 0.3]);
    b.build()
}

/// A 6 × 6 diffuse floor (ρ = 0.5) at y = 0, a diffuse ball (ρ = (0.8, 0.4, 0.2)) and a ball of
/// `metal_json`, and the camera that frames them.
pub fn add_floor_and_balls(b: &mut SceneBuilder, metal_json: &str) {
    let floor = b.add_material(material(r#"{"bsdf":"diffuse","reflectance":0.5}"#));
    let ball = b.add_material(material(
        r#"{"bsdf":"diffuse","reflectance":[0.8,0.4,0.2]}"#,
    ));
    let metal = b.add_material(material(metal_json));
    b.add_mesh(quad(
        [-3.0, 0.0, 3.0],
        [3.0, 0.0, 3.0],
        [3.0, 0.0, -3.0],
        [-3.0, 0.0, -3.0],
        floor,
    ))
    .expect("floor");
    let mut s = faceted_sphere(Vec3::new(-0.6, 0.5, 0.0), 0.5, 12, 24);
    s.material = ball;
    b.add_mesh(s).expect("ball");
    let mut s = faceted_sphere(Vec3::new(0.6, 0.5, 0.0), 0.5, 12, 24);
    s.material = metal;
    b.add_mesh(s).expect("metal ball");
    b.camera = Some(Camera::look_at(
        Vec3::new(0.0, 1.2, 4.0),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::Y,
        0.7,
    ));
}

pub struct Renderer {
    pub ctx: GpuContext,
    pub gpu: GpuScene,
    pub tracer: PathTracer,
}

impl Renderer {
    pub fn new(ctx: GpuContext, scene: &Scene) -> Self {
        let gpu = GpuScene::new(&ctx, scene).expect("upload");
        let tracer = PathTracer::new(&ctx, gpu.spec).expect("pipeline");
        Self { ctx, gpu, tracer }
    }

    /// Renders and asserts that no sample went non-finite (the kernel drops and counts them:
    /// any count is a numerical failure, whatever the image looks like).
    pub fn render(&self, settings: &RenderSettings) -> RenderImage {
        let (img, stats) = self.render_with_stats(settings);
        assert_eq!(
            stats.nonfinite.count, 0,
            "non-finite samples: {:?}",
            stats.nonfinite
        );
        img
    }

    /// Renders, returning the statistics (non-finite count included) unchecked.
    pub fn render_with_stats(&self, settings: &RenderSettings) -> (RenderImage, RenderStats) {
        self.tracer
            .render(&self.ctx, &self.gpu, settings, |_| {})
            .expect("render")
    }
}

pub fn settings(w: u32, h: u32, spp: u32, max_depth: u32, seed: u32) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        budget: Budget::Samples(spp),
        max_depth,
        seed,
        ..RenderSettings::default()
    }
}

/// Pixels whose whole footprint (four corners and centre) sees the object (`Some(true)`), sees
/// only the background (`Some(false)`), or is mixed (`None`), by CPU ray casts.
pub fn coverage(scene: &Scene, w: u32, h: u32) -> Vec<Option<bool>> {
    let cam = scene.camera;
    let aspect = w as f32 / h as f32;
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let hits: Vec<bool> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.5)]
                .iter()
                .map(|(dx, dy)| {
                    let nx = 2.0 * (x as f32 + dx) / w as f32 - 1.0;
                    let ny = 1.0 - 2.0 * (y as f32 + dy) / h as f32;
                    let d = cam.ray_dir(nx, ny, aspect);
                    scene.intersect(cam.position, d, f32::MAX).is_some()
                })
                .collect();
            out.push(if hits.iter().all(|&b| b) {
                Some(true)
            } else if hits.iter().all(|&b| !b) {
                Some(false)
            } else {
                None
            });
        }
    }
    out
}

/// Per-pixel furnace statistics (the tolerance rule is in `render_furnace.rs`'s module doc).
pub struct Check {
    pub tested: usize,
    pub passed: usize,
    pub mean: f64,
    pub expected: f64,
    pub se: f64,
}

/// Checks every pixel with `Some(expected)`; returns the counts and the whole-image figures.
pub fn check(img: &RenderImage, expected: &[Option<f32>], bias: f32) -> Check {
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = img.spp as f32;
    let (mut tested, mut passed) = (0, 0);
    let (mut sum, mut sum_e, mut sum_var) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..mean.len() {
        let Some(e) = expected[i] else { continue };
        let m = luminance(mean[i]);
        let se = (var[i] / n).sqrt();
        tested += 1;
        let ok = if var[i] == 0.0 {
            (m - e).abs() <= 1e-5 * e.max(1e-3)
        } else {
            (m - e).abs() <= 5.0 * se + bias
        };
        if ok {
            passed += 1;
        }
        sum += f64::from(m);
        sum_e += f64::from(e);
        sum_var += f64::from(var[i] / n);
    }
    let t = tested.max(1) as f64;
    Check {
        tested,
        passed,
        mean: sum / t,
        expected: sum_e / t,
        se: sum_var.sqrt() / t,
    }
}

pub fn assert_check(name: &str, c: &Check, bias: f64) {
    println!(
        "{name}: {}/{} pixels pass, mean {:.5} expected {:.5} (SE {:.2e})",
        c.passed, c.tested, c.mean, c.expected, c.se
    );
    assert!(c.tested > 100, "{name}: too few pixels tested");
    assert!(
        c.passed as f64 >= 0.99 * c.tested as f64,
        "{name}: only {}/{} pixels within tolerance",
        c.passed,
        c.tested
    );
    assert!(
        (c.mean - c.expected).abs() <= 5.0 * c.se + bias + 1e-6,
        "{name}: image mean {} vs {} (SE {})",
        c.mean,
        c.expected,
        c.se
    );
}
