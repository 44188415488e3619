//! The progressive viewport API (`ProgressiveRender`): what it accumulates is exactly what a
//! one-shot render of the same sample count gives (bit for bit: each sample's random numbers
//! depend only on pixel, sample index and seed, and every pixel adds its samples in order),
//! and a camera or material change restarts it on the changed scene.

mod render_common;

use glam::Vec3;
use render_common::*;
use specula_brdf::MaterialDesc;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_gpu::pathtrace::{GpuScene, PathTracer, ProgressiveRender};
use specula_scene::Camera;
use std::time::Duration;

const W: u32 = 40;
const H: u32 = 30;

/// Advances with 1 ms slices until at least `spp` sweeps are done, then checks every row
/// against one-shot renders: rows the sweep in progress has passed hold spp + 1 samples, the
/// others spp.
fn check_against_one_shot(
    r: &Renderer,
    tracer: &PathTracer,
    gpu: &GpuScene,
    view: &mut ProgressiveRender,
    spp: u32,
) {
    let mut frames = 0;
    while view.spp() < spp {
        let f = view
            .advance(&r.ctx, tracer, Duration::from_millis(4))
            .expect("advance");
        assert!(f.slices >= 1, "a frame runs at least one slice");
        frames += 1;
        assert!(frames < 100_000, "no progress");
    }
    let got = view.image(&r.ctx).expect("readback");
    let nonfinite = view.nonfinite(&r.ctx).expect("non-finite counter");
    assert_eq!(nonfinite.count, 0, "non-finite samples: {nonfinite:?}");
    let done = view.spp();
    let ahead = view.rows_ahead();
    let full = |n| {
        let (img, stats) = tracer
            .render(&r.ctx, gpu, &settings(W, H, n, 4, 3), |_| {})
            .expect("render");
        assert_eq!(
            stats.nonfinite.count, 0,
            "non-finite: {:?}",
            stats.nonfinite
        );
        img
    };
    assert_eq!(
        row_bits(&got, W, ahead..H),
        row_bits(&full(done), W, ahead..H),
        "rows with {done} spp differ"
    );
    if ahead > 0 {
        assert_eq!(
            row_bits(&got, W, 0..ahead),
            row_bits(&full(done + 1), W, 0..ahead),
            "rows ahead differ"
        );
    }
}

#[test]
fn progressive_equals_one_shot_and_restarts_on_edits() {
    let Some(ctx) = context() else { return };
    let scene = lit_scene();
    let r = Renderer::new(ctx, &scene);
    let mut view = ProgressiveRender::new(&r.ctx, &r.tracer, &r.gpu, &settings(W, H, 1, 4, 3))
        .expect("progressive");
    view.slice_target = Duration::from_millis(1);
    check_against_one_shot(&r, &r.tracer, &r.gpu, &mut view, 3);

    // Camera change: restart, then the accumulation is the moved camera's render.
    let cam = Camera::look_at(
        Vec3::new(1.0, 1.5, 3.5),
        Vec3::new(0.0, 0.4, 0.0),
        Vec3::Y,
        0.8,
    );
    let g0 = view.generation();
    view.set_camera(&r.ctx, &cam);
    assert_eq!(
        (view.spp(), view.generation()),
        (0, g0 + 1),
        "camera change restarts"
    );
    let mut moved = GpuScene::new(&r.ctx, &scene).expect("upload");
    moved.camera = cam;
    check_against_one_shot(&r, &r.tracer, &moved, &mut view, 2);

    // Material change (ball → blue, same kind: no recompile): restart on the edited scene.
    let json = r#"{"bsdf":"diffuse","reflectance":[0.1,0.2,0.9]}"#;
    let desc = MaterialDesc::from_json_str(json).expect("material");
    let blue = GpuMaterial::from_bsdf(&desc.build());
    let mut gpu = GpuScene::new(&r.ctx, &scene).expect("upload");
    let mut view = ProgressiveRender::new(&r.ctx, &r.tracer, &gpu, &settings(W, H, 1, 4, 3))
        .expect("progressive");
    view.advance(&r.ctx, &r.tracer, Duration::from_millis(20))
        .expect("advance");
    view.set_material(&r.ctx, &r.tracer, &mut gpu, 1, &blue)
        .expect("same kind");
    assert_eq!(view.spp(), 0, "material change restarts");
    let mut edited = scene.clone();
    edited.materials[1].desc = desc;
    let reference = GpuScene::new(&r.ctx, &edited).expect("upload");
    view.slice_target = Duration::from_millis(1);
    check_against_one_shot(&r, &r.tracer, &reference, &mut view, 2);

    // A kind the pipeline was not compiled for is refused, and nothing changes.
    let glass = MaterialDesc::from_json_str(r#"{"bsdf":"dielectric","alpha":0.2}"#).expect("glass");
    let err = view.set_material(
        &r.ctx,
        &r.tracer,
        &mut gpu,
        1,
        &GpuMaterial::from_bsdf(&glass.build()),
    );
    assert!(err.is_err(), "a dielectric needs another pipeline");
    assert!(view.spp() >= 2, "a refused edit does not restart");
}
