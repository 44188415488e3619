//! CPU–GPU conformance: the same records through `specula-brdf` (the reference) and through
//! `shaders/conformance.wgsl` (the WGSL twin), compared record by record.
//!
//! ## What is compared, and the tolerance
//! For every record (material, wo, wi, uc, u) both sides compute `eval(wo, wi)`, `pdf(wo, wi)`
//! and `sample(wo, uc, u)`.
//! - **Values** (f per channel, pdf, sample f/pdf/weight): the error of a GPU value g against
//!   the CPU value c is |g − c| / max(|c|, [`ZERO_FLOOR`]), and 0 when both |g| and |c| are at
//!   or below [`ZERO_FLOOR`] (1e-20, where the GPU's flush-to-zero may reach the result); it
//!   must be ≤ [`TOLERANCE`]. So lobe tails are compared relatively: a GPU returning 0 for a
//!   CPU value of 1e-9 has error 1 and fails. The count of results must equal the count of
//!   records ([`ModelStats::missing`] = 0).
//! - **Sampled directions**: the angle between the CPU and GPU `wi` must be ≤
//!   [`ANGLE_TOLERANCE`] rad. For a non-delta sample the GPU's f, pdf and weight are compared
//!   with the CPU's `eval`/`pdf` at the GPU's own direction — the CPU sample's f is exactly its
//!   `eval` at its direction, so this separates the direction error (checked by angle) from the
//!   value error (checked at one common direction) and does not charge a sharp lobe's steep
//!   slope times a 1e-7 rad direction difference to the value.
//! - **Decisions**: valid/invalid and the reflection/transmission/delta flags must agree, except
//!   at a *tie*.
//! - **Non-finite**: the GPU must produce no NaN or ±∞ in any output field.
//!
//! ## Ties
//! A decision is a *tie* when the CPU reference itself changes it under a perturbation of its
//! inputs of [`TIE_EPS`]: for a sample, `uc ± 1e-5`, `u.x ± 1e-5` or `u.y ± 1e-5` (each alone,
//! clamped to [0, 1)); for the support of `eval`/`pdf` (zero vs non-zero),
//! `wi` rotated by 1e-5 rad toward ±x, ±y or ±z. So a lobe choice whose `uc` lies within 1e-5
//! of the Fresnel or mixture threshold, or a facet that is back-facing within 1e-5 rad, is a
//! tie; the two sides may round to different sides of it. Support is "non-zero above
//! [`ZERO_FLOOR`]". A tie is counted, not failed, up to [`max_ties`] =
//! ⌈[`MAX_TIE_FRACTION`] · records⌉ per model (the derivation is at [`MAX_TIE_FRACTION`]); more
//! ties fail the model, since they mean the two sides disagree near boundaries far more often
//! than rounding explains.
//!
//! ## Specialisations
//! The dispatch is run exactly as the renderers compile it: every record through the
//! [`Options::specialization`] pipeline (generic by default), then through a sample of the
//! specialisations a scene can produce ([`specializations`]): for each model the one a scene
//! made of that model's materials gets (its kind alone, its modes fixed), plus
//! [`Options::sampled_specializations`] random ones over (kind subset × distribution × masking
//! × Fresnel mode) — the full product is 31 × 4 × 4 × 4 = 1984 pipelines, too many to compile
//! on lavapipe in a test. Each specialised pipeline evaluates up to
//! [`RECORDS_PER_SPECIALIZATION`] records of every material it serves, compared with the same
//! tolerances; records of a kind it does not compile in must return f = 0, pdf = 0 and no
//! sample. The result buffer starts filled with `0xffffffff`, so a record never written fails.
//!
//! The module is split by job: [`cases`] (materials and records), [`compare`](mod@compare) (the metric and
//! the rules), [`report`] (statistics and the table).

pub mod cases;
pub mod compare;
pub mod report;

pub use cases::{MODELS, Model, SWEEP_ALPHAS, SWEEP_COS};
pub use compare::{
    ANGLE_TOLERANCE, MAX_TIE_FRACTION, TAIL, TIE_EPS, TOLERANCE, ZERO_FLOOR, max_ties,
};
pub use report::{Cell, ModelStats, Report, Worst};

use crate::device::GpuContext;
use crate::error::GpuError;
use crate::kernel::{ConformanceKernel, Record};
use crate::shader::Specialization;
use cases::build_batch;
use compare::{CpuOut, compare, compare_excluded, cpu_eval};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::masking::Masking;
use specula_brdf::microfacet::DistributionKind;
use std::time::Instant;

/// Records of each served material's model evaluated per specialised pipeline.
pub const RECORDS_PER_SPECIALIZATION: usize = 2048;

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Random records per model (the stability sweep comes on top).
    pub cases: usize,
    /// Seed of the random records and materials.
    pub seed: u64,
    /// Run the stability sweep over [`SWEEP_ALPHAS`] × [`SWEEP_COS`].
    pub sweep: bool,
    /// Restrict to the models whose name contains this substring.
    pub filter: Option<String>,
    /// Pipeline specialisation of the full run (default: generic).
    pub specialization: Specialization,
    /// Also run each model through the specialisation of a scene made of its materials.
    pub scene_specializations: bool,
    /// Random specialisations (kind subset × modes) run on top (see the module doc).
    pub sampled_specializations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            cases: 100_000,
            seed: 1,
            sweep: true,
            filter: None,
            specialization: Specialization::default(),
            scene_specializations: true,
            sampled_specializations: 6,
        }
    }
}

/// The specialisations checked besides [`Options::specialization`]: per model the one of a
/// scene made of its first material, then `sampled` random ones (seeded by `seed`).
pub fn specializations(
    first_materials: &[specula_brdf::gpu_layout::GpuMaterial],
    sampled: usize,
    seed: u64,
) -> Vec<Specialization> {
    let mut out: Vec<Specialization> = Vec::new();
    for m in first_materials {
        let s = Specialization::for_materials(std::slice::from_ref(m));
        if !out.contains(&s) {
            out.push(s);
        }
    }
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x5bec_1a11);
    let pick = |rng: &mut Pcg64, n: u32| -> Option<u32> {
        let k = rng.gen_range(0..=n);
        (k < n).then_some(k)
    };
    while out.len() < first_materials.len() + sampled {
        let s = Specialization {
            kinds: rng.gen_range(1..=crate::shader::ALL_KINDS),
            distribution: pick(&mut rng, 3).and_then(DistributionKind::from_tag),
            masking: pick(&mut rng, 3).and_then(Masking::from_tag),
            fresnel: pick(&mut rng, 3).and_then(FresnelMode::from_tag),
        };
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Runs the conformance suite on `ctx`.
pub fn run_on(ctx: &GpuContext, opts: &Options) -> Result<Report, GpuError> {
    let kernel = ConformanceKernel::new(ctx, opts.specialization)?;
    let mut models = Vec::new();
    let mut batches = Vec::new();
    for (index, model) in MODELS.iter().enumerate() {
        if opts
            .filter
            .as_ref()
            .is_some_and(|f| !model.name.contains(f.as_str()))
        {
            continue;
        }
        let batch = build_batch(model, opts, index);
        let t0 = Instant::now();
        let cpu: Vec<CpuOut> = batch
            .records
            .par_iter()
            .map(|r| cpu_eval(&batch.bsdfs[r.material as usize], r))
            .collect();
        let cpu_time = t0.elapsed();
        let (gpu, gpu_time, timing) = kernel.run(ctx, &batch.packed, &batch.records)?;
        let n = batch.records.len();
        let mut stats = ModelStats {
            name: model.name.to_string(),
            cases: n,
            cells: vec![[Cell::default(); SWEEP_COS.len()]; SWEEP_ALPHAS.len()],
            timing: Some(timing),
            gpu_mevals: n as f64 / gpu_time.as_secs_f64().max(1e-9) / 1e6,
            cpu_mevals: n as f64 / cpu_time.as_secs_f64().max(1e-9) / 1e6,
            specializations: 1,
            ..ModelStats::default()
        };
        let all: Vec<usize> = (0..n).collect();
        compare(&mut stats, &batch, &cpu, &gpu, &all);
        models.push(stats);
        batches.push((batch, cpu));
    }
    if opts.sampled_specializations > 0 || opts.scene_specializations {
        let firsts: Vec<_> = if opts.scene_specializations {
            batches.iter().map(|(b, _)| b.packed[0]).collect()
        } else {
            Vec::new()
        };
        for spec in specializations(&firsts, opts.sampled_specializations, opts.seed) {
            let kernel = ConformanceKernel::new(ctx, spec)?;
            for ((batch, cpu), stats) in batches.iter().zip(models.iter_mut()) {
                let (served, excluded): (Vec<usize>, Vec<usize>) = (0..batch.records.len())
                    .partition(|&i| {
                        spec.serves_material(&batch.packed[batch.records[i].material as usize])
                    });
                let kind = batch.packed[0].kind;
                let take = |v: Vec<usize>| -> Vec<usize> {
                    let step = (v.len() / RECORDS_PER_SPECIALIZATION).max(1);
                    v.into_iter()
                        .step_by(step)
                        .take(RECORDS_PER_SPECIALIZATION)
                        .collect()
                };
                let served = take(served);
                // Records whose kind is compiled out must come back empty; a kind compiled in
                // with another fixed mode is not checked (the pipeline cannot serve it).
                let excluded: Vec<usize> = if spec.kinds & (1 << kind) == 0 {
                    take(excluded)
                } else {
                    Vec::new()
                };
                let indices: Vec<usize> = served.iter().chain(&excluded).copied().collect();
                if indices.is_empty() {
                    continue;
                }
                let records: Vec<Record> = indices.iter().map(|&i| batch.records[i]).collect();
                let (gpu, _, _) = kernel.run(ctx, &batch.packed, &records)?;
                let (g_served, g_excluded) = gpu.split_at(served.len());
                compare(stats, batch, cpu, g_served, &served);
                compare_excluded(stats, g_excluded, &excluded);
                stats.specializations += 1;
                stats.specialized_records += indices.len();
            }
        }
    }
    Ok(Report {
        adapter: ctx.describe(),
        models,
    })
}

/// Creates a device and runs the conformance suite.
pub fn run(opts: &Options) -> Result<Report, GpuError> {
    let ctx = GpuContext::new()?;
    run_on(&ctx, opts)
}
