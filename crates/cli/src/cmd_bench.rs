//! `specula bench brdf [--threads N] [--json]`: evaluates the same batch of 1M random direction
//! pairs with every model and prints Mevals/s of the fused `eval_pdf` three ways: the scalar
//! call in a loop (one thread), the structure-of-arrays batch path on one thread
//! (`batch::eval_pdf_batch`, SIMD lane kernels where the model has one), and the batch path
//! on N threads (`batch::eval_pdf_batch_par`, rayon). The batch is generated once (fixed
//! seed, directions uniform on the sphere, wi mirrored to wo's side for reflection models so
//! no evaluation is a trivial zero), the BSDF is built and the outputs allocated before the
//! clock starts; each figure is the best of 3 runs. With `--gpu` each model is also evaluated on
//! the GPU adapter (lavapipe here): the fused WGSL `bsdf_eval_pdf` over the same pairs, one
//! invocation per pair, pipeline specialised for the material; the figure is the fastest of
//! `--gpu-reps` dispatches of the whole batch, timed by GPU timestamps around the pass where
//! the device has them, else by the host wall clock from submit to completion (upload and
//! compilation excluded; see `specula_gpu::bench_brdf`). `--json` prints one object
//! {"threads": N, "simd": "...", "pairs": n, "models": {"model": {"scalar": .., "batch_1t": ..,
//! "batch_nt": .., "lanes": bool[, "gpu": ..]}}[, "gpu": {"device": "...", "timing": "...",
//! "repetitions": r}]}.

use anyhow::Context;
use glam::Vec3;
use rand::{Rng, SeedableRng};
use specula_brdf::MaterialDesc;
use specula_brdf::batch::{
    DirBuf, EvalPdfBuf, eval_pdf_batch, eval_pdf_batch_par, has_lane_kernel, simd_target,
};
use specula_brdf::bench::MODELS;
use std::time::Instant;

#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// Mevals/s of every BSDF model on a batch of random direction pairs.
    Brdf(BrdfArgs),
    /// Msamples/s and time to 1% relative RMSE of the path tracer.
    Render(crate::cmd_render::BenchRenderArgs),
    /// Specialised against generic (all-features) pipelines of both renderers: compile time
    /// and speed on the bundled scenes (`specula_charts::kernels`).
    Kernels(crate::cmd_kernels::KernelsArgs),
}

#[derive(Debug, clap::Args)]
pub struct BrdfArgs {
    /// Threads for the parallel figure (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Pairs per model.
    #[arg(long, default_value_t = 1_000_000)]
    pub pairs: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also measure the GPU batch figure (the fused WGSL eval+pdf) on the adapter.
    #[arg(long)]
    pub gpu: bool,
    /// Dispatches of the whole batch per model for the GPU figure (the fastest is reported).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub gpu_reps: u32,
}

fn batch(n: usize, reflection_only: bool) -> Vec<(Vec3, Vec3)> {
    let mut r = rand_pcg::Pcg64::seed_from_u64(7);
    let mut sphere = move || {
        let z: f32 = 1.0 - 2.0 * r.r#gen::<f32>();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * r.r#gen::<f32>();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    };
    (0..n)
        .map(|_| {
            let wo = sphere();
            let mut wi = sphere();
            if reflection_only && wi.z * wo.z < 0.0 {
                wi.z = -wi.z;
            }
            (wo, wi)
        })
        .collect()
}

/// Mevals/s of `run` over `n` pairs: the best run of at least 3 and at least 0.3 s.
fn time(n: usize, mut run: impl FnMut()) -> f64 {
    // At least 3 runs and at least 0.3 s in all (at most 200 runs): a 1M-pair batch of the
    // fastest kernels takes ~1 ms, and best-of-3 of such runs reported thread wake-up and cache
    // warm-up (the 2-thread plastic figure 1.3× the 1-thread one at 1M pairs, 2.0× at 8M).
    let mut best = f64::INFINITY;
    let start = Instant::now();
    let mut runs = 0;
    while runs < 3 || (runs < 200 && start.elapsed().as_secs_f64() < 0.3) {
        let t = Instant::now();
        run();
        best = best.min(t.elapsed().as_secs_f64());
        runs += 1;
    }
    n as f64 / best / 1e6
}

/// The pairs in structure-of-arrays form.
fn soa(pairs: &[(Vec3, Vec3)]) -> (DirBuf, DirBuf) {
    (
        pairs.iter().map(|p| p.0).collect(),
        pairs.iter().map(|p| p.1).collect(),
    )
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

pub fn run(cmd: &BenchCommand) -> anyhow::Result<bool> {
    let args = match cmd {
        BenchCommand::Brdf(a) => a,
        BenchCommand::Render(a) => return crate::cmd_render::run_bench(a),
        BenchCommand::Kernels(a) => return crate::cmd_kernels::run(a),
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("building the thread pool")?;
    let refl = batch(args.pairs, true);
    let any = batch(args.pairs, false);
    let (refl_o, refl_i) = soa(&refl);
    let (any_o, any_i) = soa(&any);
    let mut out = EvalPdfBuf::zeros(args.pairs);
    let mut models = serde_json::Map::new();
    let gpu = if args.gpu {
        Some(specula_gpu::GpuContext::new().context("opening a GPU adapter for --gpu")?)
    } else {
        None
    };
    let mut gpu_timing = None;
    if !args.json {
        println!(
            "{:<28} {:>10} {:>12} {:>14}{}  (SIMD: {})",
            "model",
            "scalar",
            "batch 1 thr",
            format!("batch {threads} thr"),
            if gpu.is_some() { "        GPU" } else { "" },
            simd_target()
        );
    }
    for (name, mat) in MODELS {
        let bsdf = MaterialDesc::from_json_str(mat)
            .with_context(|| format!("bench material {name}"))?
            .build();
        let (pairs, wo, wi) = if name.starts_with("dielectric") {
            (&any, &any_o, &any_i)
        } else {
            (&refl, &refl_o, &refl_i)
        };
        let scalar = time(pairs.len(), || {
            let s: f32 = pairs
                .iter()
                .map(|(o, i)| {
                    let (f, p) = bsdf.eval_pdf(*o, *i);
                    f.x + p
                })
                .sum();
            std::hint::black_box(s);
        });
        let mut batch_err = Ok(());
        let single = time(pairs.len(), || {
            batch_err = batch_err.clone().and(eval_pdf_batch(
                &bsdf,
                wo.as_dirs(),
                wi.as_dirs(),
                out.as_out(),
            ));
            std::hint::black_box(&out);
        });
        let multi = pool.install(|| {
            time(pairs.len(), || {
                batch_err = batch_err.clone().and(eval_pdf_batch_par(
                    &bsdf,
                    wo.as_dirs(),
                    wi.as_dirs(),
                    out.as_out(),
                ));
                std::hint::black_box(&out);
            })
        });
        batch_err.with_context(|| format!("batch of model {name}"))?;
        let lanes = has_lane_kernel(&bsdf);
        let gpu_mevals = match &gpu {
            Some(ctx) => {
                let mat = specula_brdf::gpu_layout::GpuMaterial::from_bsdf(&bsdf);
                let r = specula_gpu::bench_brdf::run(ctx, &mat, pairs, args.gpu_reps as usize)
                    .with_context(|| format!("GPU batch of model {name}"))?;
                gpu_timing = Some(r.timing);
                Some(r.mevals)
            }
            None => None,
        };
        if args.json {
            let mut m = serde_json::json!({
                "scalar": round3(scalar),
                "batch_1t": round3(single),
                "batch_nt": round3(multi),
                "lanes": lanes,
            });
            if let Some(g) = gpu_mevals {
                m["gpu"] = serde_json::json!(round3(g));
            }
            models.insert((*name).into(), m);
        } else {
            let tag = if lanes { "" } else { " (scalar loop)" };
            let g = gpu_mevals.map_or(String::new(), |g| format!(" {g:>9.2} M"));
            println!("{name:<28} {scalar:>8.2} M {single:>10.2} M {multi:>12.2} M{g}{tag}");
        }
    }
    let timing = |t: Option<specula_gpu::buffer::TimingSource>| match t {
        Some(specula_gpu::buffer::TimingSource::Timestamp) => "GPU timestamps around the pass",
        _ => "host wall clock, submit to completion",
    };
    if args.json {
        let mut doc = serde_json::json!({
            "threads": threads,
            "simd": simd_target(),
            "pairs": args.pairs,
            "models": serde_json::Value::Object(models),
        });
        if let Some(ctx) = &gpu {
            doc["gpu"] = serde_json::json!({
                "device": ctx.describe(),
                "timing": timing(gpu_timing),
                "repetitions": args.gpu_reps,
            });
        }
        println!("{doc}");
    } else {
        println!(
            "(Mevals/s; one eval = f(wo, wi) and pdf(wo, wi) fused; {} pairs per model)",
            args.pairs
        );
        if let Some(ctx) = &gpu {
            println!(
                "(GPU: {}; fastest of {} dispatches of the whole batch, {})",
                ctx.describe(),
                args.gpu_reps,
                timing(gpu_timing)
            );
        }
    }
    Ok(true)
}
