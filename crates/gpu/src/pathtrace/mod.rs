//! The GPU path tracer: a wgpu compute megakernel (`shaders/pathtrace.wgsl`, composed after
//! the BSDF library) over the scene's flattened BVH.
//!
//! - [`bvh_pack`]: the GPU BVH nodes, each with its children's bounds quantised to 16 bits.
//! - [`gpu_scene`]: packing a `specula_scene::Scene` into the kernel's buffers.
//! - [`renderer`]: the pipeline and the progressive, tiled render loop.
//! - [`progressive`]: the editor's viewport API — ≤ 30 ms slices per frame, restart on a
//!   camera or material change, spp and Msamples/s per frame.
//! - [`live`]: [`LiveRender`], the viewport's cold start — the preview pipeline (every
//!   material as its Lambert stand-in, [`preview`]) renders at once while the scene's own
//!   pipeline compiles on a second device, then takes over.
//! - [`wavefront`]: [`WavefrontTracer`], the same integrator as kernels over queues of paths
//!   (the same image; which is faster per device is in docs/PERFORMANCE-render.md).
//! - [`image`]: the accumulated image and its error measures.
//!
//! The estimator (unidirectional, NEE + MIS with the power heuristic for emissive triangles and
//! the environment, Russian roulette, delta lobes without NEE), the depth convention
//! (Mitsuba's max_depth) and the determinism argument are documented at the top of
//! `shaders/pathtrace.wgsl` and in [`renderer`]. glTF textures (baseColor, metallicRoughness,
//! emissive, normal) are sampled with nearest filtering and the sampler's wrap modes; the
//! packing and the budget are in [`gpu_scene`], what each texture modulates at the top of the
//! shader. Scenes without textures take none of those paths and render as before.
//!
//! ```no_run
//! use specula_gpu::GpuContext;
//! use specula_gpu::pathtrace::{GpuScene, PathTracer, RenderSettings};
//! let ctx = GpuContext::new()?;
//! let scene = specula_scene::Scene::load("assets/showcase.gltf").expect("scene");
//! let gpu = GpuScene::new(&ctx, &scene)?;
//! let (image, stats) = PathTracer::for_scene(&ctx, &gpu)?.render(&ctx, &gpu, &RenderSettings::default(), |_| {})?;
//! println!("{} spp in {:?}", image.spp, stats.elapsed);
//! # Ok::<(), specula_gpu::GpuError>(())
//! ```

pub mod bvh_pack;
pub mod gpu_scene;
pub mod image;
pub mod live;
pub mod preview;
pub mod progressive;
pub mod renderer;
pub mod wavefront;

pub use gpu_scene::{GpuScene, KernelSpec};
pub use image::{RenderImage, luminance};
pub use live::{DeviceFactory, LiveFrame, LiveRender};
pub use progressive::{FrameStats, ProgressiveRender};
pub use renderer::{
    Budget, NonFinite, PathTracer, Progress, RecordFetch, RenderSettings, RenderStats,
};
pub use wavefront::WavefrontTracer;

use crate::device::GpuContext;
use crate::error::GpuError;
use specula_scene::Scene;

/// Uploads `scene` and renders it once (pipeline compiled on the way).
pub fn render_scene(
    ctx: &GpuContext,
    scene: &Scene,
    settings: &RenderSettings,
    progress: impl FnMut(&Progress),
) -> Result<(RenderImage, RenderStats), GpuError> {
    let gpu = GpuScene::new(ctx, scene)?;
    PathTracer::for_scene(ctx, &gpu)?.render(ctx, &gpu, settings, progress)
}
