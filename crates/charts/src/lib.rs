//! # specula-charts — speed against accuracy, charted
//!
//! `specula chart [--out DIR] [--quick]` calls [`run`], which measures and writes, as SVG,
//! PNG and CSV:
//! - [`approx`]: BRDF approximations, error against CPU cost (`brdf-approximations.*`);
//! - [`samplers`]: sampler variance and efficiency of a directional-albedo estimate
//!   (`samplers.*`);
//! - [`failure`]: where methods fail, heatmaps over (α, cos θo) (`failure-*.*`);
//! - [`renderers`]: path-tracer error against wall time (`renderers.*`, GPU).
//!
//! [`kernels`] measures specialised against generic pipelines (`specula bench kernels`).
//! [`stability`] draws the coarse CPU–GPU chart of `specula conformance --report`.
//! [`figure`] holds what every chart shares (fonts, both output formats, provenance, heatmaps
//! with colour bars, CSV).

pub mod approx;
pub mod error;
pub mod failure;
pub mod figure;
pub mod gpu_cost;
pub mod kernels;
pub mod measure;
pub mod renderers;
pub mod samplers;
pub mod stability;

pub use error::ChartError;

use figure::Provenance;
use std::path::PathBuf;
use std::time::Instant;

/// TOL of the renderer chart's simplified curve.
pub const RENDER_SIMPLIFY_TOL: f64 = 0.05;

/// What `specula chart` does.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Output directory (created if missing).
    pub out: PathBuf,
    /// A smoke run: coarse grids, few samples, no GPU.
    pub quick: bool,
    /// The command line to print on the charts.
    pub command: String,
    /// Only these parts ([`PARTS`]); empty: all.
    pub only: Vec<String>,
}

/// The parts of [`run`], in order, as `--only` names them.
pub const PARTS: [&str; 5] = ["approx", "samplers", "failure", "renderers", "stability"];

/// Resident set size of this process (VmRSS), MiB; 0 where /proc is missing.
pub fn rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmRSS:"))?.to_string();
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// The 1-minute load average (/proc/loadavg), or "n/a".
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "n/a".into())
}

/// What [`run`] wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    pub files: Vec<PathBuf>,
    /// One line per part that was skipped, and why.
    pub skipped: Vec<String>,
}

/// Measures everything and writes the charts; `log` receives one line per finished part.
pub fn run(opts: &Options, mut log: impl FnMut(&str)) -> Result<Summary, ChartError> {
    std::fs::create_dir_all(&opts.out).map_err(|e| ChartError::Io {
        path: opts.out.display().to_string(),
        source: e,
    })?;
    let started = Instant::now();
    let mut summary = Summary::default();
    let needs_gpu = ["approx", "failure", "renderers", "stability"]
        .iter()
        .any(|p| opts.only.is_empty() || opts.only.iter().any(|o| o == p));
    let gpu = if opts.quick {
        Err("skipped in --quick".to_string())
    } else if needs_gpu {
        specula_gpu::GpuContext::new().map_err(|e| e.to_string())
    } else {
        Err("not needed by the parts asked for".to_string())
    };
    let prov = Provenance {
        cpu: format!(
            "{} ({} threads)",
            figure::cpu_name(),
            rayon::current_num_threads()
        ),
        gpu: gpu.as_ref().ok().map(|c| {
            format!(
                "{} ({:?}, driver {} {})",
                c.info.name, c.info.backend, c.info.driver, c.info.driver_info
            )
        }),
        date: figure::utc_now(),
        command: opts.command.clone(),
    };
    if let (true, Err(why)) = (needs_gpu, &gpu) {
        summary.skipped.push(format!("GPU parts: {why}"));
    }

    let want = |part: &str| opts.only.is_empty() || opts.only.iter().any(|o| o == part);
    let mut log = |line: &str| log(&format!("{line} (RSS {:.0} MiB)", rss_mib()));

    if want("approx") {
        let t = Instant::now();
        let settings = if opts.quick {
            approx::Settings {
                params: 3,
                strata: 16,
                reps: 1,
            }
        } else {
            approx::Settings {
                params: 10,
                strata: 96,
                reps: 5,
            }
        };
        let gpu_settings = gpu_cost::Settings::default();
        let mut timer = match &gpu {
            Ok(ctx) => Some(gpu_cost::GpuTimer::new(ctx, gpu_settings)?),
            Err(_) => None,
        };
        let fams = approx::measure(&settings, timer.as_mut())?;
        let gpu_note = match (&timer, &gpu) {
            (Some(t), _) => format!(
                "GPU cost: {} evaluations per dispatch ({} per invocation), pipeline specialised to the material, median over {} of (eval dispatch − copy dispatch without the eval), timed by {}; below {} ns drawn at {} ns",
                gpu_settings.evals,
                gpu_cost::COST_RECORDS,
                gpu_settings.reps,
                t.timing_source(),
                approx::GPU_FLOOR_NS,
                approx::GPU_FLOOR_NS
            ),
            (None, Err(why)) => format!("no GPU cost ({why})"),
            (None, Ok(_)) => String::new(),
        };
        drop(timer);
        let fig = approx::ApproxFigure {
            families: &fams,
            foot: prov.line(true),
            subtitle: format!(
                "Relative L2 of f·cos over the hemisphere (circles, solid) and worst directional-albedo difference (triangles, dashed) against the family's reference, over 8 view directions μo = (k+½)/8; {}² stratified samples each.\n{gpu_note}; load average {}",
                settings.strata,
                load_average()
            ),
        };
        summary
            .files
            .extend(figure::save(&fig, &opts.out, "brdf-approximations")?);
        summary
            .files
            .push(approx::csv(&fams).save(&opts.out, "brdf-approximations")?);
        log(&format!(
            "BRDF approximations: {:.1} s",
            t.elapsed().as_secs_f64()
        ));
    }

    if want("samplers") {
        let t = Instant::now();
        let settings = if opts.quick {
            samplers::Settings {
                alphas: 3,
                strata: 24,
                reps: 1,
            }
        } else {
            samplers::Settings {
                alphas: 12,
                strata: 128,
                reps: 3,
            }
        };
        let pts = samplers::measure(&settings);
        let fig = samplers::SamplerFigure {
            points: &pts,
            foot: prov.line(false),
            subtitle: format!(
                "Conductor lobe, F = 1, Smith correlated masking, cos θo = {}; {} independent samples per point; time per sample includes eval (1 thread); points whose estimate misses the best sampler's by > 4 SE (the lobe never hit) are not drawn",
                samplers::MU_O,
                settings.strata * settings.strata
            ),
        };
        summary
            .files
            .extend(figure::save(&fig, &opts.out, "samplers")?);
        summary
            .files
            .push(samplers::csv(&pts).save(&opts.out, "samplers")?);
        log(&format!("samplers: {:.1} s", t.elapsed().as_secs_f64()));
    }

    if want("failure") {
        let t = Instant::now();
        let settings = if opts.quick {
            failure::Settings {
                cells: 12,
                strata: 6,
                probes: 2,
                f64_reference: false,
            }
        } else {
            failure::Settings {
                cells: 48,
                strata: 12,
                probes: 6,
                f64_reference: true,
            }
        };
        let grids = failure::measure(&settings, gpu.as_ref().map_err(Clone::clone));
        let foot = prov.line(false);
        let gpu_foot = prov.line(true);
        for (stem, fig) in
            failure::figures(&grids, &foot, &gpu_foot, settings.strata * settings.strata)
        {
            summary.files.extend(figure::save(&fig, &opts.out, stem)?);
        }
        summary
            .files
            .push(failure::csv(&grids).save(&opts.out, "failure")?);
        log(&format!(
            "failure heatmaps ({0}×{0} cells): {1:.1} s",
            settings.cells,
            t.elapsed().as_secs_f64()
        ));
    }

    if want("renderers") {
        let t = Instant::now();
        let render_settings = renderers::Settings {
            width: 64,
            height: 48,
            spps: vec![1, 2, 4, 8, 16, 32],
            reference_spp: 256,
            simplify_tol: RENDER_SIMPLIFY_TOL,
            raster_frames: 5,
        };
        let load_before = load_average();
        let curves = match &gpu {
            Ok(ctx) => {
                renderers::measure(ctx, &render_settings, &mut log).map_err(|e| e.to_string())
            }
            Err(why) => Err(why.clone()),
        };
        let load = format!("{load_before} to {}", load_average());
        if let Err(why) = &curves {
            summary.skipped.push(format!("renderer chart: {why}"));
        }
        let fig = renderers::RendererFigure {
            curves: curves.as_deref().map_err(Clone::clone),
            foot: prov.line(true),
            subtitle: format!(
                "GPU path tracer {}×{}, depth 8; reference: MIS at {} spp, full materials, other seed; points at {:?} spp; simplified: --simplify {}; rasterizer: MSAA 4; load average {load} (wall times on a shared CPU)",
                render_settings.width,
                render_settings.height,
                render_settings.reference_spp,
                render_settings.spps,
                render_settings.simplify_tol
            ),
        };
        summary
            .files
            .extend(figure::save(&fig, &opts.out, "renderers")?);
        if let Ok(c) = &curves {
            summary
                .files
                .push(renderers::csv(c).save(&opts.out, "renderers")?);
        }
        log(&format!("renderers: {:.1} s", t.elapsed().as_secs_f64()));
    }

    if let (true, Ok(ctx)) = (want("stability"), &gpu) {
        let t = Instant::now();
        let report = specula_gpu::conformance::run_on(
            ctx,
            &specula_gpu::conformance::Options {
                cases: 20_000,
                ..Default::default()
            },
        )
        .map_err(|source| ChartError::Gpu {
            what: "the conformance sweep",
            source,
        })?;
        summary.files.extend(stability::write_stability(
            &report,
            &opts.out.join("stability.svg"),
            &prov.line(true),
        )?);
        log(&format!(
            "conformance sweep: {:.1} s",
            t.elapsed().as_secs_f64()
        ));
    }
    log(&format!(
        "all charts: {:.1} s",
        started.elapsed().as_secs_f64()
    ));
    Ok(summary)
}
