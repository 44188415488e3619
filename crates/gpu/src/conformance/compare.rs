//! Conformance comparison: the tolerance metric, ties, decisions and non-finite outputs, per
//! record, accumulated into a model's [`ModelStats`] (the rules are in the module doc of
//! [`super`]).

use super::cases::Batch;
use super::report::{ModelStats, Worst};
use crate::kernel::{GpuResult, Record, SENTINEL};
use glam::{DVec3, Vec2, Vec3};
use specula_brdf::{Bsdf, Bxdf, FLAG_DELTA, Sample};

/// Relative tolerance of every value pair not both at or below [`ZERO_FLOOR`].
pub const TOLERANCE: f64 = 1e-4;
/// Magnitude at or below which a value counts as zero. f32 results this small are built from
/// intermediates the GPU may flush to zero (FTZ below 1.2e-38: a 1e-20 value times the largest
/// scale factors of the sweep, 1/α² = 1e14 at α = 1e-7 and 1/cos⁴ up to 1e4 near grazing, is
/// reached through 1e-38 intermediates), so below it the two sides may legitimately disagree on
/// zero vs tiny. Everything above it — lobe tails included — is compared relatively.
pub const ZERO_FLOOR: f64 = 1e-20;
/// Largest fraction of compared records allowed to be ties (see the module doc): a tie needs
/// the two sides' rounding (a few f32 ulps, ≈ 1e-6 relative) to fall on opposite sides of a
/// decision boundary, so an input within ≈ 1e-6 of one; with three sampler coordinates and at
/// most two boundaries crossing each, the chance is ≲ 6 · 2e-6 ≈ 1.2e-5 per record. The bound
/// is ten times that (≈ 12 per 100 000 records; measured: 0 on lavapipe, Mesa 25.0.7).
pub const MAX_TIE_FRACTION: f64 = 1.2e-4;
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

/// Ties a model may have among `compared` records: ⌈[`MAX_TIE_FRACTION`] · compared⌉.
pub fn max_ties(compared: usize) -> usize {
    (MAX_TIE_FRACTION * compared as f64).ceil() as usize
}

/// Is the value above [`ZERO_FLOOR`] (non-zero for the comparison)?
fn nonzero(v: f32) -> bool {
    f64::from(v).abs() > ZERO_FLOOR
}

/// The tolerance metric of one value pair: |g − c| / max(|c|, [`ZERO_FLOOR`]), or 0 when both
/// are at or below the floor. A GPU that returns 0 for a CPU value of 1e-9 scores 1.
fn value_error(gpu: f32, cpu: f32) -> f64 {
    let (g, c) = (f64::from(gpu), f64::from(cpu));
    let d = (g - c).abs();
    if !d.is_finite() {
        return f64::INFINITY;
    }
    if !nonzero(gpu) && !nonzero(cpu) {
        return 0.0;
    }
    d / c.abs().max(ZERO_FLOOR)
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
    let support = |w: Vec3| {
        (
            bsdf.eval(wo, w).to_array().into_iter().any(nonzero),
            nonzero(bsdf.pdf(wo, w)),
        )
    };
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

/// Upper end of the "tail" values whose relative error the report shows separately
/// ([`ModelStats::max_rel_tail`]): values the old absolute-below-1e-4 rule did not check.
pub const TAIL: f64 = 1e-4;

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
            self.stats.max_rel_pdf = self.stats.max_rel_pdf.max(e);
        } else {
            self.stats.max_abs_f = self.stats.max_abs_f.max(d);
            self.stats.max_rel_f = self.stats.max_rel_f.max(e);
        }
        if nonzero(c) && f64::from(c).abs() <= TAIL {
            self.stats.tail_values += 1;
            self.stats.max_rel_tail = self.stats.max_rel_tail.max(e);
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
    if gpu.len() != indices.len() {
        acc.stats.missing += indices.len().abs_diff(gpu.len());
        acc.error(f64::INFINITY, None, || {
            format!("{} GPU results for {} records", gpu.len(), indices.len())
        });
    }
    for (&i, g) in indices.iter().zip(gpu) {
        let (r, c) = (&batch.records[i], &cpu[i]);
        let cell = batch.cells[i];
        acc.stats.compared += 1;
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
        // Support = non-zero above ZERO_FLOOR (below it the GPU may flush to zero, FTZ).
        let support_differs = (cf.into_iter().any(nonzero) != g.f.into_iter().any(nonzero))
            || (nonzero(c.pdf) != nonzero(g.pdf));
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
    if gpu.len() != indices.len() {
        stats.missing += indices.len().abs_diff(gpu.len());
    }
    for (&i, g) in indices.iter().zip(gpu) {
        stats.compared += 1;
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

/// The comparison rules applied to fake GPU results built from the CPU outputs: a faithful
/// copy passes, and each deliberately wrong vector (a zeroed lobe tail, a short result vector,
/// a flipped decision away from a boundary, too many ties) is rejected.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::cases::Batch;
    use specula_brdf::MaterialDesc;
    use specula_brdf::gpu_layout::GpuMaterial;

    /// A Beckmann conductor (α = 0.1, F = 1: its tail falls as exp(−tan²θh/α²)) and a smooth
    /// glass (η = 1.5).
    fn batch(records: Vec<Record>) -> Batch {
        let bsdfs: Vec<Bsdf> = [
            r#"{"bsdf":"conductor","distribution":"beckmann","alpha":0.1,"fresnel":"none"}"#,
            r#"{"bsdf":"dielectric","alpha":0,"int_ior":1.5}"#,
        ]
        .iter()
        .map(|j| MaterialDesc::from_json_str(j).expect("material").build())
        .collect();
        let packed = bsdfs.iter().map(GpuMaterial::from_bsdf).collect();
        let cells = vec![None; records.len()];
        Batch {
            bsdfs,
            packed,
            records,
            cells,
        }
    }

    fn dir(theta: f32, phi: f32) -> [f32; 3] {
        [
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ]
    }

    fn rec(material: u32, wo: [f32; 3], wi: [f32; 3], uc: f32, u: [f32; 2]) -> Record {
        Record {
            wo,
            material,
            wi,
            uc,
            u,
            pad: [0.0; 2],
        }
    }

    /// What a faithful GPU would return: the CPU outputs themselves.
    fn faithful(c: &CpuOut) -> GpuResult {
        let s = c.sample;
        GpuResult {
            f: c.f.to_array(),
            pdf: c.pdf,
            s_wi: s.map_or([0.0; 3], |s| s.wi.to_array()),
            s_pdf: s.map_or(0.0, |s| s.pdf),
            s_f: s.map_or([0.0; 3], |s| s.f.to_array()),
            s_flags: s.map_or(0, |s| s.flags),
            s_weight: s.map_or([0.0; 3], |s| s.weight.to_array()),
            s_valid: u32::from(s.is_some()),
        }
    }

    fn run(b: &Batch, gpu: &[GpuResult]) -> ModelStats {
        let cpu: Vec<CpuOut> = b
            .records
            .iter()
            .map(|r| cpu_eval(&b.bsdfs[r.material as usize], r))
            .collect();
        let mut stats = ModelStats::default();
        let all: Vec<usize> = (0..b.records.len()).collect();
        compare(&mut stats, b, &cpu, gpu, &all);
        stats
    }

    fn cpu_of(b: &Batch) -> Vec<CpuOut> {
        b.records
            .iter()
            .map(|r| cpu_eval(&b.bsdfs[r.material as usize], r))
            .collect()
    }

    /// Conductor records at wo = 30° and wi from the mirror direction out to 80° away, so f
    /// spans the peak (≈ 1e2) down to a tail far below 1e-4.
    fn tail_records() -> Vec<Record> {
        (0..40)
            .map(|k| {
                let t = -0.5 + 1.8 * k as f32 / 39.0;
                rec(
                    0,
                    dir(0.5, 0.0),
                    dir(t.abs(), if t < 0.0 { 0.0 } else { std::f32::consts::PI }),
                    0.3,
                    [0.4, 0.6],
                )
            })
            .collect()
    }

    #[test]
    fn faithful_results_pass() {
        let b = batch(tail_records());
        let gpu: Vec<GpuResult> = cpu_of(&b).iter().map(faithful).collect();
        let s = run(&b, &gpu);
        assert!(s.passed(), "{s:?}");
        assert_eq!(s.compared, b.records.len());
        assert!(s.tail_values > 0, "the records reach the tail");
    }

    /// The old rule (absolute below 1e-4) accepted a GPU that returns 0 for every value below
    /// 1e-4; the relative rule rejects it.
    #[test]
    fn zeroed_tail_is_rejected() {
        let b = batch(tail_records());
        let cpu = cpu_of(&b);
        let mut zeroed = 0;
        let gpu: Vec<GpuResult> = cpu
            .iter()
            .map(|c| {
                let mut g = faithful(c);
                for v in &mut g.f {
                    if nonzero(*v) && f64::from(*v) < TAIL {
                        *v = 0.0;
                        zeroed += 1;
                    }
                }
                g
            })
            .collect();
        assert!(zeroed > 0, "the records reach the tail");
        let s = run(&b, &gpu);
        assert!(!s.passed(), "a zeroed tail passed: {s:?}");
        assert!(s.max_err >= 1.0, "{}", s.max_err);
    }

    /// A tail value off by 1% (far above f32 rounding) is rejected too, though its absolute
    /// error is below 1e-6.
    #[test]
    fn tail_off_by_one_percent_is_rejected() {
        let b = batch(tail_records());
        let gpu: Vec<GpuResult> = cpu_of(&b)
            .iter()
            .map(|c| {
                let mut g = faithful(c);
                for v in &mut g.f {
                    if f64::from(*v) < 1e-6 {
                        *v *= 1.01;
                    }
                }
                g
            })
            .collect();
        let s = run(&b, &gpu);
        assert!(!s.passed(), "{s:?}");
        assert!(
            s.max_abs_f < 1e-6,
            "the error is absolute-small: {}",
            s.max_abs_f
        );
    }

    /// A result vector shorter than the records fails even if every result present is right.
    #[test]
    fn short_result_vector_is_rejected() {
        let b = batch(tail_records());
        let mut gpu: Vec<GpuResult> = cpu_of(&b).iter().map(faithful).collect();
        gpu.pop();
        let s = run(&b, &gpu);
        assert_eq!(s.missing, 1);
        assert!(!s.passed());
    }

    /// The uc at which the smooth glass's sample switches from reflection to transmission for
    /// `wo`, by bisection on the CPU decision (no knowledge of how the threshold is computed).
    fn lobe_threshold(b: &Batch, wo: [f32; 3]) -> f32 {
        let bsdf = &b.bsdfs[1];
        let d = |uc: f32| decision(&bsdf.sample(Vec3::from_array(wo), uc, Vec2::splat(0.5)));
        let (mut lo, mut hi) = (0.0f32, 1.0 - f32::EPSILON);
        assert_ne!(d(lo), d(hi), "both lobes are reachable");
        while hi - lo > f32::EPSILON {
            let mid = 0.5 * (lo + hi);
            if d(mid) == d(lo) { lo = mid } else { hi = mid }
        }
        hi
    }

    /// A flipped reflect/transmit decision far from the Fresnel threshold is a mismatch; at
    /// the threshold it is a tie (shown by the perturbation), and ties beyond [`max_ties`] fail.
    #[test]
    fn decisions_and_ties() {
        let wo = dir(0.7, 0.2);
        let probe = batch(vec![]);
        let t = lobe_threshold(&probe, wo);
        let flip = |c: &CpuOut| {
            let mut g = faithful(c);
            g.s_flags ^= specula_brdf::FLAG_REFLECTION | specula_brdf::FLAG_TRANSMISSION;
            g
        };
        // Far from the threshold: a mismatch.
        let far = batch(vec![rec(1, wo, wo, (t + 0.3) % 1.0, [0.5, 0.5])]);
        let s = run(&far, &cpu_of(&far).iter().map(flip).collect::<Vec<_>>());
        assert_eq!((s.decision_mismatches, s.ties), (1, 0));
        assert!(!s.passed());
        // At the threshold, among enough faithful records that one tie is allowed: a tie.
        let n = (1.0 / MAX_TIE_FRACTION).floor() as usize;
        let mut records = vec![rec(1, wo, wo, t, [0.5, 0.5])];
        records.extend((1..n).map(|_| rec(0, wo, wo, 0.3, [0.4, 0.6])));
        let near = batch(records);
        let cpu = cpu_of(&near);
        let mut gpu: Vec<GpuResult> = cpu.iter().map(faithful).collect();
        gpu[0] = flip(&cpu[0]);
        let s = run(&near, &gpu);
        assert_eq!((s.decision_mismatches, s.ties), (0, 1));
        assert_eq!(max_ties(s.compared), 1);
        assert!(s.passed(), "{s:?}");
        // Two ties among the same number of records exceed the bound.
        let mut records = near.records.clone();
        records[1] = records[0];
        let two = batch(records);
        let cpu = cpu_of(&two);
        let mut gpu: Vec<GpuResult> = cpu.iter().map(faithful).collect();
        gpu[0] = flip(&cpu[0]);
        gpu[1] = flip(&cpu[1]);
        let s = run(&two, &gpu);
        assert_eq!(s.ties, 2);
        assert!(!s.passed(), "ties beyond the bound passed");
    }

    /// A support difference (GPU f = 0 where the CPU's is non-zero, well inside the lobe) is a
    /// mismatch, not a tie.
    #[test]
    fn support_difference_inside_the_lobe_is_rejected() {
        let b = batch(vec![rec(
            0,
            dir(0.5, 0.0),
            dir(0.5, std::f32::consts::PI),
            0.3,
            [0.4, 0.6],
        )]);
        let cpu = cpu_of(&b);
        assert!(cpu[0].f.x > 1.0, "the record is at the lobe's peak");
        let mut g = faithful(&cpu[0]);
        g.f = [0.0; 3];
        let s = run(&b, &[g]);
        assert_eq!((s.decision_mismatches, s.ties), (1, 0));
        assert!(!s.passed());
    }
}
