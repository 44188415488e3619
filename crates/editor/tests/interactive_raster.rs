//! The raster viewport's interactive rasterizer (1× MSAA, half size, while the view changes)
//! follows a change of material *model* (a new pipeline specialisation), not only parameter
//! edits: after a run of interactive frames of gold, an interactive job with a blue diffuse
//! material comes back at the interactive size showing the blue material, the same picture as
//! the still frame of that material.
//!
//! Nothing is timed: the test waits for the interactive rasterizer to be ready (it is made on
//! a helper thread after the first still frame) by sending interactive jobs until one comes
//! back at the interactive size; the 300 s limit only turns a hang into a failure.
//! GPU test: runs when `CI` is set (`SPECULA_REQUIRE_GPU=1`: a missing adapter fails).

mod common;

use specula_brdf::MaterialDesc;
use specula_editor::raster_view::RasterViewport;
use specula_editor::viewport::{EnvChoice, ViewImage, ViewJob, Viewport, WorkerViewport};
use std::time::{Duration, Instant};

const W: u32 = 64;
const H: u32 = 48;

/// Sends `job` as the next job (`n` counts them) and waits for its image.
fn render(v: &mut WorkerViewport, n: &mut u64, job: &ViewJob, start: Instant) -> ViewImage {
    v.restart(job.clone());
    *n += 1;
    loop {
        if let Some(e) = v.error() {
            panic!("{e}");
        }
        if let Some(img) = v.poll()
            && img.job == *n
        {
            return img;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no image of job {n}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The still image box-filtered 2 × 2 to the interactive size (RGB bytes).
fn half(img: &ViewImage) -> Vec<f64> {
    let (w, h) = (img.width as usize, img.height as usize);
    let mut out = Vec::with_capacity(w / 2 * h / 2 * 3);
    for y in 0..h / 2 {
        for x in 0..w / 2 {
            for c in 0..3 {
                let at = |dx: usize, dy: usize| {
                    f64::from(img.pixels[((2 * y + dy) * w + 2 * x + dx) * 4 + c])
                };
                out.push((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) / 4.0);
            }
        }
    }
    out
}

/// Mean absolute difference of an interactive image's RGB bytes from `reference`.
fn distance(img: &ViewImage, reference: &[f64]) -> f64 {
    let rgb = img
        .pixels
        .chunks_exact(4)
        .flat_map(|p| p[..3].iter().map(|&b| f64::from(b)));
    rgb.zip(reference).map(|(a, b)| (a - b).abs()).sum::<f64>() / reference.len() as f64
}

#[test]
fn a_model_change_reaches_the_interactive_rasterizer() {
    let Some(adapter) = common::gpu_adapter() else {
        return;
    };
    let start = Instant::now();
    let mut v = RasterViewport::new(adapter, || {});
    let mut n = 0;
    let gold =
        MaterialDesc::from_json_str(r#"{"bsdf":"conductor","metal":"Au","alpha":0.2}"#).unwrap();
    let blue =
        MaterialDesc::from_json_str(r#"{"bsdf":"diffuse","reflectance":[0.05,0.1,0.8]}"#).unwrap();
    let job = ViewJob {
        material: gold,
        env: EnvChoice::White,
        width: W,
        height: H,
        ..ViewJob::default()
    };
    let first = render(&mut v, &mut n, &job, start);
    assert_eq!((first.width, first.height), (W, H));
    let moving = ViewJob {
        interactive: true,
        ..job.clone()
    };
    // Until the interactive rasterizer is ready, interactive jobs are drawn as still frames.
    let gold_moving = loop {
        let img = render(&mut v, &mut n, &moving, start);
        if (img.width, img.height) == (W / 2, H / 2) {
            break img;
        }
        assert_eq!((img.width, img.height), (W, H));
    };
    // The model changes during the interactive run: a new specialisation for both rasterizers.
    let blue_moving = render(
        &mut v,
        &mut n,
        &ViewJob {
            material: blue.clone(),
            ..moving
        },
        start,
    );
    assert_eq!(
        (blue_moving.width, blue_moving.height),
        (W / 2, H / 2),
        "drawn by the interactive rasterizer"
    );
    let blue_still = half(&render(
        &mut v,
        &mut n,
        &ViewJob {
            material: blue,
            ..job
        },
        start,
    ));
    // The interactive frame differs from the still one only where 1× and 4× MSAA and the
    // pixel footprints differ (edges); the material's colour over the sphere is the same. The
    // gold frame differs over the whole sphere, so its distance is several times larger
    // (measured on lavapipe: 2.0 against 24.0 of 255; with the model change withheld from the
    // interactive rasterizer both are 24.0 and the test fails).
    let same = distance(&blue_moving, &blue_still);
    let other = distance(&gold_moving, &blue_still);
    assert!(other > 5.0, "gold and blue barely differ: {other}");
    assert!(
        same < other / 3.0,
        "interactive blue {same} against gold {other}"
    );
}
