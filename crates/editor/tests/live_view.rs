//! The path-traced viewport on `LiveRender`: its first image comes from the preview pipeline
//! while the scene's specialised kernel is not compiled, then the specialised kernel takes
//! over and its image is not empty; a material parameter edit keeps the specialised kernel.
//!
//! The order is made certain, not left to a race between compiles: the test holds the
//! compile thread at its start ([`PathTracedViewport::with_compile_gate`]) until it has seen
//! the preview's image, so nothing here depends on how fast anything runs (no timed
//! assertion; the 300 s limit only turns a hang into a failure).
//! GPU test: runs when `CI` is set (`SPECULA_REQUIRE_GPU=1`: a missing adapter fails).

mod common;

use specula_brdf::MaterialDesc;
use specula_editor::path_view::PathTracedViewport;
use specula_editor::viewport::{EnvChoice, Pipeline, ViewImage, ViewJob, Viewport, WorkerViewport};
use std::sync::mpsc::channel;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Polls until an image of job number `job` satisfying `want` arrives.
fn wait_image(v: &mut WorkerViewport, job: u64, want: impl Fn(&ViewImage) -> bool) -> ViewImage {
    let start = Instant::now();
    loop {
        if let Some(e) = v.error() {
            panic!("{e}");
        }
        if let Some(img) = v.poll()
            && img.job == job
            && want(&img)
        {
            return img;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no image of job {job} as wanted"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Mean of the RGB bytes (sRGB-encoded, 0–255).
fn mean_level(img: &ViewImage) -> f64 {
    let rgb: Vec<f64> = img
        .pixels
        .chunks_exact(4)
        .flat_map(|p| p[..3].iter().map(|&c| f64::from(c)))
        .collect();
    rgb.iter().sum::<f64>() / rgb.len().max(1) as f64
}

#[test]
fn preview_first_then_the_specialised_kernel() {
    let Some(adapter) = common::gpu_adapter() else {
        return;
    };
    // The gate: the compile thread waits for one message (or for the sender to go).
    let (open, gate) = channel::<()>();
    let gate = Mutex::new(gate);
    let mut v = PathTracedViewport::with_compile_gate(
        adapter,
        || {},
        Arc::new(move || {
            let _ = gate.lock().map(|g| g.recv());
        }),
    );
    let gold =
        MaterialDesc::from_json_str(r#"{"bsdf":"conductor","metal":"Au","alpha":0.2}"#).unwrap();
    let job = ViewJob {
        material: gold.clone(),
        env: EnvChoice::White,
        width: 32,
        height: 24,
        max_spp: 4,
        ..ViewJob::default()
    };
    v.restart(job.clone());
    // In a white furnace (radiance 1) every surface here reflects a good part of it: the
    // preview's gold stand-in has albedo ≥ 0.3 per channel (normal-incidence Fresnel of Au),
    // the floor 0.35, the sky behind is 1. Through the filmic curve and sRGB that is well
    // above 40 of 255 on average; an empty (black) image is 0.
    let preview = wait_image(&mut v, 1, |_| true);
    assert_eq!(
        preview.pipeline,
        Pipeline::Preview,
        "the first image is the preview's"
    );
    assert!(preview.spp >= 1);
    assert!(mean_level(&preview) > 40.0, "{}", mean_level(&preview));

    // Let the specialised kernel compile: it takes over and restarts the accumulation.
    open.send(()).unwrap();
    let full = wait_image(&mut v, 1, |i| i.pipeline == Pipeline::Final);
    assert!(full.spp >= 1);
    assert!(mean_level(&full) > 40.0, "{}", mean_level(&full));
    assert_eq!((full.width, full.height), (32, 24));

    // A parameter edit (roughness) is served by the same kernel: every image of the edit
    // comes from it, none from the preview.
    let rougher = MaterialDesc {
        alpha: [0.5, 0.5],
        ..gold
    };
    v.restart(ViewJob {
        material: rougher,
        ..job
    });
    let edited = wait_image(&mut v, 2, |_| true);
    assert_eq!(edited.pipeline, Pipeline::Final);
    assert!(mean_level(&edited) > 40.0);
}
