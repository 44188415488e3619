//! Device loss: each viewport renderer, its device destroyed mid-session (`Device::destroy`,
//! what a driver reset does), reports the loss and renders the next job on a new device.
//! GPU test: runs when `CI` is set (`SPECULA_REQUIRE_GPU=1`: a missing adapter fails).

mod common;

use specula_editor::path_view::PathTracedViewport;
use specula_editor::raster_view::RasterViewport;
use specula_editor::viewport::{EnvChoice, ViewImage, ViewJob, Viewport, WorkerViewport};
use std::time::{Duration, Instant};

/// Polls until an image of job number `job` arrives (pipeline compiles on lavapipe take
/// seconds; 180 s allows for a loaded machine), collecting the notices on the way.
fn wait_image(v: &mut WorkerViewport, job: u64, notices: &mut Vec<String>) -> ViewImage {
    let start = Instant::now();
    loop {
        notices.extend(v.take_notices());
        if let Some(e) = v.error() {
            panic!("{}: {e}", v.name());
        }
        if let Some(img) = v.poll()
            && img.job == job
        {
            notices.extend(v.take_notices());
            return img;
        }
        assert!(
            start.elapsed() < Duration::from_secs(180),
            "{}: no image of job {job}",
            v.name()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn renderers_report_a_lost_device_and_recover() {
    let Some(adapter) = common::gpu_adapter() else {
        return;
    };
    let job = ViewJob {
        env: EnvChoice::White,
        width: 24,
        height: 16,
        max_spp: 2,
        ..ViewJob::default()
    };
    let viewports: [(&str, WorkerViewport); 2] = [
        ("raster", RasterViewport::new(adapter.clone(), || {})),
        ("path traced", PathTracedViewport::new(adapter, || {})),
    ];
    for (name, mut v) in viewports {
        let mut notices = Vec::new();
        v.restart(job.clone());
        let first = wait_image(&mut v, 1, &mut notices);
        assert!(notices.is_empty(), "{name}: {notices:?}");
        v.lose_device();
        // The next job's GPU work finds the device destroyed: the worker reports it, makes a
        // new device and renderer and renders this job on it.
        let next = ViewJob {
            exposure: 1.0,
            ..job.clone()
        };
        v.restart(next);
        let after = wait_image(&mut v, 2, &mut notices);
        assert_eq!(notices.len(), 1, "{name}: {notices:?}");
        assert!(notices[0].contains("device lost"), "{name}: {}", notices[0]);
        assert!(v.error().is_none(), "{name}: {:?}", v.error());
        assert_eq!((after.width, after.height), (first.width, first.height));
        // A real image of the furnace (not black): one stop more exposure, brighter.
        let mean = |i: &ViewImage| i.pixels.iter().map(|&b| f64::from(b)).sum::<f64>();
        assert!(mean(&after) > mean(&first), "{name}: image after recovery");
    }
}
