//! GPU cost of one BSDF `eval`, for the approximation chart's second cost axis.
//!
//! ## How it is timed
//! `shaders/conformance.wgsl` has two cost entries over the conformance records and results:
//! `eval_cost_main` (load the record and its material, one `bsdf_eval`, store f) and
//! `copy_cost_main` (the same loads and store, no eval). Each material gets the pipeline a scene
//! made of it gets (`Specialization::for_materials`, as the renderers compile it). The records
//! are the CPU timing's [`timing_pairs`] (a 110 kB table the caches hold); each invocation
//! evaluates [`COST_RECORDS`] of them in turn and stores one sum, so the result traffic is
//! 1/16 of a record per eval. One measurement is [`Settings::evals`] evaluations per dispatch,
//! dispatched [`Settings::reps`] times for each entry (after one warm-up dispatch of each), eval
//! and copy alternating so that both see the same load; the cost per eval is
//!
//! median over the repetitions of (eval dispatch − the copy dispatch right after it) /
//! evaluations
//!
//! (paired, so a load change between repetitions cancels too), so the launch, the memory traffic and the scheduling of the dispatch cancel and what is left
//! is the evaluation. Each dispatch is timed by GPU timestamp queries around its compute pass
//! when the device has `TIMESTAMP_QUERY`, else by the host wall clock from submit to
//! completion ([`TimingSource`], stated on the chart). On lavapipe the "GPU" is the CPU's
//! cores (LLVM-compiled SIMD lanes), so under other load the medians still move by several
//! percent: [`GpuCost::spread`] records it.

use crate::ChartError;
use specula_brdf::Bsdf;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::simplify::timing_pairs;
use specula_gpu::GpuContext;
use specula_gpu::buffer::{TimingSource, storage_buffer, uniform_buffer};
use specula_gpu::kernel::{CONFORMANCE_GROUPS, GpuResult, Params, Record};
use specula_gpu::pipeline::ComputeKernel;
use specula_gpu::shader::{CONFORMANCE, CONFORMANCE_WORKGROUP, Specialization};
use std::collections::HashMap;

/// Entry of `shaders/conformance.wgsl` that evaluates one BSDF per record.
pub const EVAL_ENTRY: &str = "eval_cost_main";
/// Entry of `shaders/conformance.wgsl` with the eval's loads and store and no eval.
pub const COPY_ENTRY: &str = "copy_cost_main";
/// Records each invocation of the cost entries evaluates (`COST_RECORDS` of
/// `shaders/conformance.wgsl`; checked by a test).
pub const COST_RECORDS: usize = 16;

/// How much to time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Evaluations per dispatch (rounded up to a multiple of [`COST_RECORDS`]).
    pub evals: usize,
    /// Dispatches of each entry per measurement (the median is taken).
    pub reps: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            evals: 1 << 20,
            reps: 11,
        }
    }
}

/// One measured GPU cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuCost {
    /// Median over the repetitions of (eval dispatch − the copy dispatch after it) /
    /// evaluations, ns; ≤ 0 when the eval costs less than the noise of the copy.
    pub ns_per_eval: f64,
    /// Median eval dispatch / evaluations, ns (with the loads, store and launch).
    pub ns_eval_dispatch: f64,
    /// Median copy dispatch / evaluations, ns.
    pub ns_copy: f64,
    /// (largest − smallest) / median of the eval dispatches.
    pub spread: f64,
    pub source: TimingSource,
}

/// The compiled cost pipelines (one eval pipeline per specialisation) and the device buffers.
pub struct GpuTimer<'a> {
    ctx: &'a GpuContext,
    settings: Settings,
    copy: ComputeKernel,
    evals: HashMap<Specialization, ComputeKernel>,
    /// Costs measured, by the packed material's bytes (a model measured twice, e.g. a
    /// family's reference that is another family's variant, is timed once).
    measured: HashMap<Vec<u8>, GpuCost>,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return 0.0;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn gpu_err(source: specula_gpu::GpuError) -> ChartError {
    ChartError::Gpu {
        what: "the GPU eval cost",
        source,
    }
}

impl<'a> GpuTimer<'a> {
    /// Compiles the copy pipeline.
    pub fn new(ctx: &'a GpuContext, settings: Settings) -> Result<Self, ChartError> {
        let copy = ComputeKernel::new(
            ctx,
            "copy cost",
            &CONFORMANCE,
            COPY_ENTRY,
            &CONFORMANCE_GROUPS,
            &Specialization::GENERIC.constants(),
        )
        .map_err(gpu_err)?;
        Ok(Self {
            ctx,
            settings,
            copy,
            evals: HashMap::new(),
            measured: HashMap::new(),
        })
    }

    /// How the dispatches measured so far were timed: "GPU timestamp queries" when every one
    /// was, else "the host wall clock (submit to completion)".
    pub fn timing_source(&self) -> &'static str {
        if self
            .measured
            .values()
            .all(|c| c.source == TimingSource::Timestamp)
        {
            "GPU timestamp queries"
        } else {
            "the host wall clock (submit to completion)"
        }
    }

    /// The GPU cost of `bsdf`'s eval (module doc); a material measured before returns its
    /// first measurement.
    pub fn measure(&mut self, bsdf: &Bsdf) -> Result<GpuCost, ChartError> {
        let material = GpuMaterial::from_bsdf(bsdf);
        let key = bytemuck::bytes_of(&material).to_vec();
        if let Some(c) = self.measured.get(&key) {
            return Ok(*c);
        }
        let c = self.time(bsdf, material)?;
        self.measured.insert(key, c);
        Ok(c)
    }

    fn time(&mut self, bsdf: &Bsdf, material: GpuMaterial) -> Result<GpuCost, ChartError> {
        let ctx = self.ctx;
        let spec = Specialization::for_materials(std::slice::from_ref(&material));
        let eval = match self.evals.entry(spec) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => e.insert(
                ComputeKernel::new(
                    ctx,
                    "eval cost",
                    &CONFORMANCE,
                    EVAL_ENTRY,
                    &CONFORMANCE_GROUPS,
                    &spec.constants(),
                )
                .map_err(gpu_err)?,
            ),
        };
        let eval = &*eval;

        // The table: the CPU timing's pairs (cache-resident, 2304 × 48 B); every invocation
        // evaluates COST_RECORDS of them in turn.
        let records: Vec<Record> = timing_pairs(bsdf)
            .into_iter()
            .map(|(wo, wi)| Record {
                wo: wo.into(),
                material: 0,
                wi: wi.into(),
                uc: 0.5,
                u: [0.5; 2],
                pad: [0.0; 2],
            })
            .collect();
        let evals = self.settings.evals.max(COST_RECORDS);
        let n = evals.div_ceil(COST_RECORDS);
        let limits = ctx.device.limits();
        let groups = (n as u32).div_ceil(CONFORMANCE_WORKGROUP);
        let gx = groups.min(limits.max_compute_workgroups_per_dimension.max(1));
        let gy = groups.div_ceil(gx);
        let params = Params {
            count: records.len() as u32,
            row_stride: gx * CONFORMANCE_WORKGROUP,
            pad: [0; 2],
        };
        let mat_buf = storage_buffer(ctx, "materials", &[material], false);
        let rec_buf = storage_buffer(ctx, "records", &records, false);
        let words = n * std::mem::size_of::<GpuResult>() / 4;
        let out_buf = storage_buffer(ctx, "results", &vec![0u32; words], true);
        let par_buf = uniform_buffer(ctx, "params", &params);
        let buffers = [
            ("materials", &mat_buf),
            ("records", &rec_buf),
            ("results", &out_buf),
            ("params", &par_buf),
        ];
        let eval_bind = eval.bind_group(ctx, 0, &buffers).map_err(gpu_err)?;
        let copy_bind = self.copy.bind_group(ctx, 0, &buffers).map_err(gpu_err)?;
        let (mut te, mut tc) = (Vec::new(), Vec::new());
        let mut source = TimingSource::Timestamp;
        // One warm-up dispatch of each (first-touch page faults, pipeline upload), then A/B.
        for rep in 0..=self.settings.reps {
            let (de, se) = eval
                .dispatch(ctx, &[&eval_bind], [gx, gy, 1], true)
                .map_err(gpu_err)?;
            let (dc, sc) = self
                .copy
                .dispatch(ctx, &[&copy_bind], [gx, gy, 1], true)
                .map_err(gpu_err)?;
            if rep == 0 {
                continue;
            }
            if se == TimingSource::WallClock || sc == TimingSource::WallClock {
                source = TimingSource::WallClock;
            }
            te.push(de.as_secs_f64() * 1e9);
            tc.push(dc.as_secs_f64() * 1e9);
        }
        let mut diff: Vec<f64> = te.iter().zip(&tc).map(|(e, c)| e - c).collect();
        let md = median(&mut diff);
        let (me, mc) = (median(&mut te), median(&mut tc));
        let spread =
            (te.last().copied().unwrap_or(0.0) - te.first().copied().unwrap_or(0.0)) / me.max(1e-9);
        let nf = (n * COST_RECORDS) as f64;
        Ok(GpuCost {
            ns_per_eval: md / nf,
            ns_eval_dispatch: me / nf,
            ns_copy: mc / nf,
            spread,
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_entries_exist_with_the_conformance_bindings() {
        // The cost entries share the conformance bindings: naga sees both entry points.
        let module = specula_gpu::shader::validate(&CONFORMANCE).unwrap_or_else(|e| panic!("{e}"));
        for entry in [EVAL_ENTRY, COPY_ENTRY] {
            assert!(
                module.entry_points.iter().any(|e| e.name == entry),
                "{entry}"
            );
        }
    }

    #[test]
    fn cost_records_matches_the_shader() {
        let line = format!("const COST_RECORDS: u32 = {COST_RECORDS}u;");
        assert!(CONFORMANCE.text.contains(&line), "{line}");
    }

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
