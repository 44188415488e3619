//! The rasterizer's NaN guard (`HdrImage::non_finite`): no pixel of the bundled scenes shades
//! to a non-finite value, and a deliberately bad but loadable input is caught and named.
//!
//! The bad input: a point light of intensity f32::MAX (finite, so glTF's loader accepts it)
//! 0.5 from a sphere: its irradiance I/d² = 3.4·10³⁸ / 0.25 overflows f32 to +∞ on every lit
//! fragment, which the guard must count (and which the shader draws black, never as NaN).

mod render_common;

use glam::Vec3;
use render_common::{context, faceted_sphere, material};
use specula_gpu::raster::{RasterSettings, Rasterizer};
use specula_scene::{Camera, Environment, LightKind, PunctualLight, Scene, SceneBuilder};

fn settings() -> RasterSettings {
    RasterSettings {
        width: 64,
        height: 36,
        shadow_size: 64,
        ..RasterSettings::default()
    }
}

#[test]
fn bundled_scenes_shade_only_finite_values() {
    let Some(ctx) = context() else { return };
    for name in ["showcase.gltf", "cornell.gltf"] {
        let path = format!("{}/../../assets/{name}", env!("CARGO_MANIFEST_DIR"));
        let scene = Scene::load(&path).expect("bundled scene");
        let mut r = Rasterizer::new(&ctx, &scene, settings()).expect("raster");
        let img = r.render_hdr(&ctx).expect("render");
        assert_eq!(img.non_finite.count, 0, "{name}: {:?}", img.non_finite);
        assert!(
            img.pixels
                .iter()
                .flatten()
                .all(|c| c.is_finite() && *c >= 0.0),
            "{name}: a pixel is negative or not finite"
        );
    }
}

#[test]
fn an_overflowing_light_is_counted_and_named() {
    let Some(ctx) = context() else { return };
    let mut b = SceneBuilder::new("overflowing light");
    b.add_material(material(r#"{"bsdf":"diffuse","reflectance":0.5}"#));
    let m = b.add_material(material(r#"{"bsdf":"diffuse","reflectance":0.5}"#));
    let mut sphere = faceted_sphere(Vec3::ZERO, 1.0, 16, 32);
    sphere.material = m;
    b.add_mesh(sphere).expect("sphere");
    b.lights.push(PunctualLight {
        name: "too bright".into(),
        kind: LightKind::Point,
        position: Vec3::new(0.0, 0.0, 1.5),
        direction: Vec3::NEG_Z,
        color: [1.0; 3],
        intensity: f32::MAX,
        range: None,
    });
    b.environment = Environment::black();
    b.camera = Some(Camera::look_at(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        0.8,
    ));
    let scene = b.build();
    let mut r = Rasterizer::new(&ctx, &scene, settings()).expect("raster");
    let img = r.render_hdr(&ctx).expect("render");
    let bad = img.non_finite;
    // The light faces the whole visible hemisphere's centre: dozens of the 64 × 36 pixels.
    assert!(bad.count >= 10, "{bad:?}");
    let (x, y) = bad.first_pixel.expect("first pixel");
    assert!(x < 64 && y < 36);
    // The first pixel in row-major order is on the sphere's upper rim or inside it, so its
    // material is the sphere's (index 1; 0 is an unused decoy) or unknown at an MSAA edge.
    assert!(matches!(bad.first_material, Some(1) | None), "{bad:?}");
    assert!(
        img.pixels.iter().flatten().all(|c| c.is_finite()),
        "the guard draws non-finite fragments black"
    );
}
