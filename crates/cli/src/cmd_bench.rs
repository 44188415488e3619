//! `specula bench brdf [--threads N] [--json]`: evaluates the same batch of 1M random direction
//! pairs with every model and prints Mevals/s, single-threaded and on N threads (rayon). The
//! batch is generated once (fixed seed, directions uniform on the sphere, wi mirrored to wo's
//! side for reflection models so no evaluation is a trivial zero) and the BSDF is built before
//! the clock starts. `--json` prints one object {"model": Mevals/s on N threads, ...}.

use anyhow::Context;
use glam::Vec3;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use specula_brdf::bench::MODELS;
use specula_brdf::{Bxdf, MaterialDesc};
use std::time::Instant;

#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// Mevals/s of every BSDF model on a batch of random direction pairs.
    Brdf(BrdfArgs),
    /// Msamples/s and time to 1% relative RMSE of the path tracer.
    Render(crate::cmd_render::BenchRenderArgs),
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

/// Mevals/s of `f` over the batch, best of 3 runs.
fn time(pairs: &[(Vec3, Vec3)], run: impl Fn(&[(Vec3, Vec3)]) -> f32) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        std::hint::black_box(run(pairs));
        best = best.min(t.elapsed().as_secs_f64());
    }
    pairs.len() as f64 / best / 1e6
}

pub fn run(cmd: &BenchCommand) -> anyhow::Result<bool> {
    let args = match cmd {
        BenchCommand::Brdf(a) => a,
        BenchCommand::Render(a) => return crate::cmd_render::run_bench(a),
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
    let mut json = serde_json::Map::new();
    if !args.json {
        println!(
            "{:<28} {:>12} {:>14}",
            "model",
            "1 thread",
            format!("{threads} threads")
        );
    }
    for (name, mat) in MODELS {
        let bsdf = MaterialDesc::from_json_str(mat)
            .with_context(|| format!("bench material {name}"))?
            .build();
        let pairs = if name.starts_with("dielectric") {
            &any
        } else {
            &refl
        };
        let eval_sum = |ps: &[(Vec3, Vec3)]| {
            ps.iter()
                .map(|(o, i)| bsdf.eval(*o, *i).x + bsdf.pdf(*o, *i))
                .sum::<f32>()
        };
        let single = time(pairs, eval_sum);
        let multi =
            pool.install(|| time(pairs, |ps| ps.par_chunks(4096).map(eval_sum).sum::<f32>()));
        if args.json {
            json.insert(
                (*name).into(),
                serde_json::json!((multi * 1000.0).round() / 1000.0),
            );
        } else {
            println!("{name:<28} {single:>10.2} M {multi:>12.2} M");
        }
    }
    if args.json {
        println!("{}", serde_json::Value::Object(json));
    } else {
        println!(
            "(Mevals/s; one eval = f(wo, wi) and pdf(wo, wi); {} pairs per model)",
            args.pairs
        );
    }
    Ok(true)
}
