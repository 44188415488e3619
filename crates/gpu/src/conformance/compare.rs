//! Conformance comparison: the tolerance metric, ties, decisions and non-finite outputs, per
//! record, accumulated into a model's [`ModelStats`] (the rules are in the module doc of
//! [`super`]).

use super::cases::Batch;
use super::report::{ModelStats, Worst};
use crate::kernel::{GpuResult, Record, SENTINEL};
use glam::{DVec3, Vec2, Vec3};
use specula_brdf::{Bsdf, Bxdf, FLAG_DELTA, Sample};

/// Relative tolerance of values above [`VALUE_FLOOR`] (absolute below).
pub const TOLERANCE: f64 = 1e-4;
/// Magnitude below which values are compared absolutely.
pub const VALUE_FLOOR: f64 = 1e-4;
/// Largest angle between CPU and GPU sampled directions, radians.
pub const ANGLE_TOLERANCE: f64 = 1e-4;
/// Input perturbation that defines a tie (see the module doc).
pub const TIE_EPS: f32 = 1e-5;

/// The CPU outputs of one record.
#[derive(Clone, Copy, Debug)]
pub struct CpuOut {
    f: Vec3,
    pdf: f32,
    sample: Option<Sample>,
}

pub fn cpu_eval(bsdf: &Bsdf, r: &Record) -> CpuOut {
    let wo = Vec3::from_array(r.wo);
    let wi = Vec3::from_array(r.wi);
    CpuOut {
        f: bsdf.eval(wo, wi),
        pdf: bsdf.pdf(wo, wi),
        sample: bsdf.sample(wo, r.uc, Vec2::from_array(r.u)),
    }
}

/// The tolerance metric of one value pair.
fn value_error(gpu: f32, cpu: f32) -> f64 {
    let (g, c) = (f64::from(gpu), f64::from(cpu));
    let d = (g - c).abs();
    if !d.is_finite() {
        return f64::INFINITY;
    }
    if c.abs() > VALUE_FLOOR {
        d / c.abs()
    } else {
        d
    }
}

fn angle(a: [f32; 3], b: Vec3) -> f64 {
    let a = DVec3::from_array(a.map(f64::from));
    let b = b.as_dvec3();
    a.cross(b).length().atan2(a.dot(b))
}

fn finite3(v: [f32; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn gpu_nonfinite(r: &GpuResult) -> bool {
    !(finite3(r.f) && r.pdf.is_finite())
        || (r.s_valid != 0
            && !(finite3(r.s_wi) && finite3(r.s_f) && finite3(r.s_weight) && r.s_pdf.is_finite()))
}

fn cpu_nonfinite(c: &CpuOut) -> bool {
    !(c.f.is_finite() && c.pdf.is_finite())
        || c.sample.is_some_and(|s| {
            !(s.wi.is_finite() && s.f.is_finite() && s.weight.is_finite() && s.pdf.is_finite())
        })
}

fn decision(s: &Option<Sample>) -> (bool, u32) {
    s.map_or((false, 0), |s| (true, s.flags))
}

/// Is the CPU's sample decision a tie (see the module doc)?
fn sample_tie(bsdf: &Bsdf, r: &Record) -> bool {
    let wo = Vec3::from_array(r.wo);
    let base = decision(&bsdf.sample(wo, r.uc, Vec2::from_array(r.u)));
    let clamp = |x: f32| x.clamp(0.0, 1.0 - f32::EPSILON / 2.0);
    let mut probes = Vec::with_capacity(6);
    for s in [-TIE_EPS, TIE_EPS] {
        probes.push((clamp(r.uc + s), Vec2::new(r.u[0], r.u[1])));
        probes.push((r.uc, Vec2::new(clamp(r.u[0] + s), r.u[1])));
        probes.push((r.uc, Vec2::new(r.u[0], clamp(r.u[1] + s))));
    }
    probes
        .into_iter()
        .any(|(uc, u)| decision(&bsdf.sample(wo, uc, u)) != base)
}

/// Is the support of eval/pdf (zero vs non-zero) at this record a tie?
fn support_tie(bsdf: &Bsdf, r: &Record) -> bool {
    let wo = Vec3::from_array(r.wo);
    let wi = Vec3::from_array(r.wi).as_dvec3();
    let support = |w: Vec3| (bsdf.eval(wo, w) != Vec3::ZERO, bsdf.pdf(wo, w) != 0.0);
    let base = support(wi.as_vec3());
    [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ]
    .iter()
    .any(|axis| {
        let w = (wi + *axis * f64::from(TIE_EPS)).normalize();
        support(w.as_vec3()) != base
    })
}

struct Acc<'a> {
    stats: &'a mut ModelStats,
}

impl Acc<'_> {
    fn value(&mut self, g: f32, c: f32, kind: &str, record: usize, cell: Option<(usize, usize)>) {
        let e = value_error(g, c);
        let d = (f64::from(g) - f64::from(c)).abs();
        let is_pdf = kind.contains("pdf");
        if is_pdf {
            self.stats.max_abs_pdf = self.stats.max_abs_pdf.max(d);
            if f64::from(c).abs() > VALUE_FLOOR {
                self.stats.max_rel_pdf = self.stats.max_rel_pdf.max(e);
            }
        } else {
            self.stats.max_abs_f = self.stats.max_abs_f.max(d);
            if f64::from(c).abs() > VALUE_FLOOR {
                self.stats.max_rel_f = self.stats.max_rel_f.max(e);
            }
        }
        self.error(e, cell, || {
            format!("record {record}: {kind} gpu {g:e} cpu {c:e}")
        });
    }

    fn error(&mut self, e: f64, cell: Option<(usize, usize)>, what: impl FnOnce() -> String) {
        if e > self.stats.max_err || e.is_nan() {
            self.stats.max_err = if e.is_nan() { f64::INFINITY } else { e };
            if e > TOLERANCE || e.is_nan() {
                self.stats.worst = Worst {
                    error: e,
                    what: what(),
                };
            }
        }
        if let Some((a, c)) = cell {
            let w = &mut self.stats.cells[a][c].worst;
            *w = w.max(if e.is_nan() { f64::INFINITY } else { e });
        }
    }
}

/// Was the record written by the kernel? (The result buffer starts as [`SENTINEL`] words and
/// the kernel writes `s_valid` as 0 or 1.)
fn written(g: &GpuResult) -> bool {
    g.s_valid <= 1
}

/// Compares the records `indices` of `batch` (`gpu[k]` is the result of record `indices[k]`).
pub fn compare(
    stats: &mut ModelStats,
    batch: &Batch,
    cpu: &[CpuOut],
    gpu: &[GpuResult],
    indices: &[usize],
) {
    let mut acc = Acc { stats };
    for (&i, g) in indices.iter().zip(gpu) {
        let (r, c) = (&batch.records[i], &cpu[i]);
        let cell = batch.cells[i];
        if !written(g) {
            acc.stats.unwritten += 1;
            acc.error(f64::INFINITY, cell, || {
                format!(
                    "record {i}: never written by the kernel (s_valid {:#x})",
                    g.s_valid
                )
            });
            continue;
        }
        let bsdf = &batch.bsdfs[r.material as usize];
        if let Some((a, k)) = cell {
            acc.stats.cells[a][k].records += 1;
        }
        if cpu_nonfinite(c) {
            acc.stats.nonfinite_cpu += 1;
        }
        if gpu_nonfinite(g) {
            acc.stats.nonfinite_gpu += 1;
            if let Some((a, k)) = cell {
                acc.stats.cells[a][k].nonfinite += 1;
            }
            if acc.stats.worst.error.is_finite() {
                acc.stats.worst = Worst {
                    error: f64::INFINITY,
                    what: format!("record {i}: non-finite GPU output {g:?}"),
                };
            }
            continue;
        }
        // eval and pdf at (wo, wi)
        let cf = c.f.to_array();
        // A support difference matters only above the value floor: the GPU flushes subnormal
        // results to zero (FTZ), which the absolute comparison below already accepts.
        let big = |v: f32| f64::from(v).abs() > VALUE_FLOOR;
        let f_big = cf.iter().chain(g.f.iter()).any(|&v| big(v));
        let support_differs = (f_big && ((cf != [0.0; 3]) != (g.f != [0.0; 3])))
            || ((big(c.pdf) || big(g.pdf)) && ((c.pdf != 0.0) != (g.pdf != 0.0)));
        if support_differs && support_tie(bsdf, r) {
            acc.stats.ties += 1;
        } else {
            if support_differs {
                acc.stats.decision_mismatches += 1;
                acc.error(f64::INFINITY, cell, || {
                    format!(
                        "record {i}: eval support differs, gpu {:?}/{} cpu {cf:?}/{}",
                        g.f, g.pdf, c.pdf
                    )
                });
            }
            for (gv, cv) in g.f.iter().zip(cf) {
                acc.value(*gv, cv, "f", i, cell);
            }
            acc.value(g.pdf, c.pdf, "pdf", i, cell);
        }
        // the sample
        let gd = (g.s_valid != 0, if g.s_valid != 0 { g.s_flags } else { 0 });
        let cd = decision(&c.sample);
        if gd != cd {
            if sample_tie(bsdf, r) {
                acc.stats.ties += 1;
            } else {
                acc.stats.decision_mismatches += 1;
                acc.error(f64::INFINITY, cell, || {
                    format!("record {i}: sample decision gpu {gd:?} cpu {cd:?} ({r:?})")
                });
            }
            continue;
        }
        let Some(s) = c.sample else { continue };
        let ang = angle(g.s_wi, s.wi);
        acc.stats.max_angle = acc.stats.max_angle.max(ang);
        let ang_metric = ang / ANGLE_TOLERANCE * TOLERANCE;
        acc.error(ang_metric, cell, || {
            format!("record {i}: sampled direction off by {ang:e} rad ({r:?})")
        });
        let (rf, rpdf, rweight) = if s.flags & FLAG_DELTA != 0 {
            (s.f, s.pdf, s.weight)
        } else {
            let wo = Vec3::from_array(r.wo);
            let wi = Vec3::from_array(g.s_wi);
            let f = bsdf.eval(wo, wi);
            let pdf = bsdf.pdf(wo, wi);
            let weight = if pdf > 0.0 {
                f * (wi.z.abs() / pdf)
            } else {
                Vec3::ZERO
            };
            (f, pdf, weight)
        };
        for ch in 0..3 {
            acc.value(g.s_f[ch], rf[ch], "sample f", i, cell);
            acc.value(g.s_weight[ch], rweight[ch], "sample weight", i, cell);
        }
        acc.value(g.s_pdf, rpdf, "sample pdf", i, cell);
    }
}

/// Checks that a pipeline without the record's kind compiled in returned exactly nothing:
/// f = 0, pdf = 0, no sample (and wrote the record).
pub fn compare_excluded(stats: &mut ModelStats, gpu: &[GpuResult], indices: &[usize]) {
    for (&i, g) in indices.iter().zip(gpu) {
        if !written(g) {
            stats.unwritten += 1;
        } else if g.f != [0.0; 3] || g.pdf != 0.0 || g.s_valid != 0 {
            stats.excluded_mismatches += 1;
            if stats.worst.error.is_finite() {
                stats.worst = Worst {
                    error: f64::INFINITY,
                    what: format!("record {i}: a kind compiled out returned {g:?}"),
                };
            }
        }
    }
    let _ = SENTINEL;
}
