//! The live viewport render (`LiveRender`): the preview pipeline shows an image before the
//! scene's pipeline is compiled; once swapped, the accumulation is exactly the specialised
//! one-shot render (bit for bit, as `ProgressiveRender`); a material *parameter* edit restarts
//! without compiling; an edit that changes the set of kinds shows the preview at once, compiles
//! in the background, and a pipeline compiled before is taken from the cache.

mod render_common;

use render_common::*;
use specula_brdf::MaterialDesc;
use specula_brdf::gpu_layout::{GpuMaterial, KIND_DIFFUSE, KIND_PLASTIC};
use specula_gpu::GpuContext;
use specula_gpu::pathtrace::{GpuScene, LiveRender};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

const W: u32 = 40;
const H: u32 = 30;
/// The metal ball's material index in `lit_scene` (floor 0, diffuse ball 1, metal 2, light 3).
const METAL: u32 = 2;

fn packed(json: &str) -> (MaterialDesc, GpuMaterial) {
    let desc = MaterialDesc::from_json_str(json).expect("material");
    let g = GpuMaterial::from_bsdf(&desc.build());
    (desc, g)
}

/// Advances (short frames) until the specialised pipeline is shown; fails after 300 s.
fn wait_for_swap(live: &mut LiveRender) {
    let start = Instant::now();
    while live.is_preview() {
        let f = live.advance(Duration::from_millis(2)).expect("advance");
        assert!(f.frame.slices >= 1, "a frame runs at least one slice");
        assert!(
            live.background_error().is_none(),
            "{:?}",
            live.background_error()
        );
        assert!(start.elapsed() < Duration::from_secs(300), "no swap");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Accumulates ≥ `spp` sweeps, then checks every row against one-shot renders of `scene` by
/// `r`'s pipeline (rows the sweep in progress passed hold one sample more).
fn check_against_one_shot(live: &mut LiveRender, r: &Renderer, scene: &GpuScene, spp: u32) {
    while live.spp() < spp {
        let f = live.advance(Duration::from_millis(4)).expect("advance");
        assert!(!f.preview, "the specialised pipeline stays");
    }
    let got = live.image().expect("readback");
    assert_eq!(live.nonfinite().expect("counter").count, 0);
    let (done, ahead) = (live.spp(), live.rows_ahead());
    let full = |n| {
        let (img, stats) = r
            .tracer
            .render(&r.ctx, scene, &settings(W, H, n, 4, 3), |_| {})
            .expect("render");
        assert_eq!(stats.nonfinite.count, 0);
        img
    };
    assert_eq!(
        row_bits(&got, W, ahead..H),
        row_bits(&full(done), W, ahead..H)
    );
    if ahead > 0 {
        assert_eq!(
            row_bits(&got, W, 0..ahead),
            row_bits(&full(done + 1), W, 0..ahead)
        );
    }
}

#[test]
fn preview_first_then_specialised_and_edits_never_recompile_for_parameters() {
    let Some(ctx) = context() else { return };
    let Some(ref_ctx) = context() else { return };
    let scene = lit_scene();
    // The full device is made only once the test opens the gate: the first frame is then the
    // preview's by construction. (Timing alone does not ensure it: with Mesa's shader cache
    // warm from earlier tests, the specialised compile can finish before the preview's.)
    let (open_gate, gate) = mpsc::channel::<()>();
    let gate = Mutex::new(gate);
    let factory = Arc::new(move || {
        // A closed channel (the test ended) opens the gate too.
        let _ = gate.lock().map(|g| g.recv());
        GpuContext::new()
    });
    let mut live = LiveRender::with_device_factory(
        ctx,
        Arc::new(scene.clone()),
        &settings(W, H, 1, 4, 3),
        factory,
    )
    .expect("live render");

    // The first frame is the preview's and it accumulates finite samples.
    let f = live.advance(Duration::from_millis(4)).expect("first frame");
    assert!(f.preview && f.compiling, "{f:?}");
    assert_eq!(live.nonfinite().expect("counter").count, 0);
    let preview = live.image().expect("preview image");
    assert!(preview.sum.iter().flatten().all(|x| x.is_finite()));
    assert!(preview.sum.iter().any(|p| p[0] > 0.0), "the preview is lit");

    open_gate
        .send(())
        .expect("the compile thread waits at the gate");
    wait_for_swap(&mut live);
    assert_eq!(live.compiles(), 1);
    let reference = Renderer::new(ref_ctx, &scene);
    assert_eq!(reference.gpu.spec, live.spec());
    check_against_one_shot(&mut live, &reference, &reference.gpu, 2);

    // A parameter edit (roughness): restart, no compile, the edited scene's image.
    let json = r#"{"bsdf":"conductor","alpha":0.1,"fresnel":"none"}"#;
    let (desc, smoother) = packed(json);
    live.set_material(METAL, &smoother).expect("edit");
    assert!(!live.is_preview() && !live.is_compiling(), "no recompile");
    assert_eq!((live.compiles(), live.spp()), (1, 0));
    let mut edited = scene.clone();
    edited.materials[METAL as usize].desc = desc;
    let edited_gpu = GpuScene::new(&reference.ctx, &edited).expect("upload");
    check_against_one_shot(&mut live, &reference, &edited_gpu, 2);

    // A kind edit (conductor → plastic): the preview at once, a background compile, then the
    // new pipeline; back to the conductor: the cached pipeline, no compile.
    let (_, plastic) = packed(r#"{"bsdf":"plastic","alpha":0.2,"reflectance":[0.1,0.3,0.8]}"#);
    live.set_material(METAL, &plastic).expect("kind edit");
    assert!(live.is_preview() && live.is_compiling());
    assert_eq!(live.compiles(), 2);
    let f = live.advance(Duration::from_millis(4)).expect("frame");
    assert!(
        f.preview,
        "the preview is shown while the new kernel compiles"
    );
    wait_for_swap(&mut live);
    assert_eq!(
        live.spec().kinds,
        (1 << KIND_DIFFUSE) | (1 << KIND_PLASTIC),
        "diffuse + plastic"
    );
    live.set_material(METAL, &smoother).expect("back");
    assert!(
        !live.is_preview() && !live.is_compiling(),
        "cached pipeline"
    );
    assert_eq!(live.compiles(), 2);
    check_against_one_shot(&mut live, &reference, &edited_gpu, 1);
}
