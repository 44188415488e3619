//! CPU–GPU conformance: the same records through `specula-brdf` (the reference) and through
//! `shaders/conformance.wgsl` (the WGSL twin), compared record by record.
//!
//! ## What is compared, and the tolerance
//! For every record (material, wo, wi, uc, u) both sides compute `eval(wo, wi)`, `pdf(wo, wi)`
//! and `sample(wo, uc, u)`.
//! - **Values** (f per channel, pdf, sample f/pdf/weight): the error of a GPU value g against
//!   the CPU value c is |g − c| / |c| where |c| > [`VALUE_FLOOR`] and |g − c| otherwise
//!   (relative above the floor, absolute below); it must be ≤ [`TOLERANCE`].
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
//! tie; the two sides may round to different sides of it. A tie is counted, not failed.

use crate::buffer::TimingSource;
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::kernel::{ConformanceKernel, GpuResult, Record};
use crate::shader::Specialization;
use glam::{DVec3, Vec2, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::masking::Masking;
use specula_brdf::material::{BsdfKind, MaterialDesc};
use specula_brdf::microfacet::{DistributionKind, LambdaMode, SamplingMode};
use specula_brdf::{Bsdf, Bxdf, FLAG_DELTA, Sample};
use std::time::Instant;

/// Relative tolerance of values above [`VALUE_FLOOR`] (absolute below).
pub const TOLERANCE: f64 = 1e-4;
/// Magnitude below which values are compared absolutely.
pub const VALUE_FLOOR: f64 = 1e-4;
/// Largest angle between CPU and GPU sampled directions, radians.
pub const ANGLE_TOLERANCE: f64 = 1e-4;
/// Input perturbation that defines a tie (see the module doc).
pub const TIE_EPS: f32 = 1e-5;

/// The α values of the stability sweep.
pub const SWEEP_ALPHAS: [f32; 9] = [0.0, 1e-7, 1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0];
/// The |cos θo| values of the stability sweep.
pub const SWEEP_COS: [f32; 6] = [0.0, 1e-7, 1e-4, 1e-2, 0.5, 1.0];

/// A material family: one row of the table and one heatmap of the chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Model {
    pub name: &'static str,
    pub bsdf: BsdfKind,
    pub distribution: DistributionKind,
}

/// The models checked by [`run`].
pub const MODELS: [Model; 11] = [
    Model {
        name: "diffuse",
        bsdf: BsdfKind::Diffuse,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "oren_nayar",
        bsdf: BsdfKind::OrenNayar,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "conductor/ggx",
        bsdf: BsdfKind::Conductor,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "conductor/beckmann",
        bsdf: BsdfKind::Conductor,
        distribution: DistributionKind::Beckmann,
    },
    Model {
        name: "conductor/blinn",
        bsdf: BsdfKind::Conductor,
        distribution: DistributionKind::Blinn,
    },
    Model {
        name: "dielectric/ggx",
        bsdf: BsdfKind::Dielectric,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "dielectric/beckmann",
        bsdf: BsdfKind::Dielectric,
        distribution: DistributionKind::Beckmann,
    },
    Model {
        name: "dielectric/blinn",
        bsdf: BsdfKind::Dielectric,
        distribution: DistributionKind::Blinn,
    },
    Model {
        name: "plastic/ggx",
        bsdf: BsdfKind::Plastic,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "plastic/beckmann",
        bsdf: BsdfKind::Plastic,
        distribution: DistributionKind::Beckmann,
    },
    Model {
        name: "plastic/blinn",
        bsdf: BsdfKind::Plastic,
        distribution: DistributionKind::Blinn,
    },
];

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
    /// Pipeline specialisation (default: dynamic).
    pub specialization: Specialization,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            cases: 100_000,
            seed: 1,
            sweep: true,
            filter: None,
            specialization: Specialization::default(),
        }
    }
}

/// The worst record of a model, for diagnosis.
#[derive(Clone, Debug, Default)]
pub struct Worst {
    pub error: f64,
    pub what: String,
}

/// One stability-sweep cell (α index, cos θo index).
#[derive(Clone, Copy, Debug, Default)]
pub struct Cell {
    /// Worst value error in the cell (angles in units of [`ANGLE_TOLERANCE`]·[`TOLERANCE`]).
    pub worst: f64,
    /// Non-finite GPU outputs in the cell.
    pub nonfinite: u32,
    /// Records in the cell.
    pub records: u32,
}

/// Per-model results.
#[derive(Clone, Debug, Default)]
pub struct ModelStats {
    pub name: String,
    pub cases: usize,
    /// Largest relative error of f over values with |f| > [`VALUE_FLOOR`].
    pub max_rel_f: f64,
    /// Largest absolute error of f.
    pub max_abs_f: f64,
    pub max_rel_pdf: f64,
    pub max_abs_pdf: f64,
    /// Largest tolerance metric (relative above the floor, absolute below) of any value.
    pub max_err: f64,
    /// Largest angle between sampled directions, radians.
    pub max_angle: f64,
    /// Decisions (valid / flags / support) that differ away from ties.
    pub decision_mismatches: usize,
    /// Decisions that differ at a tie (excused).
    pub ties: usize,
    pub nonfinite_gpu: usize,
    pub nonfinite_cpu: usize,
    /// Records per second, millions (one record = eval + pdf + sample).
    pub gpu_mevals: f64,
    pub cpu_mevals: f64,
    pub timing: Option<TimingSource>,
    pub worst: Worst,
    /// Stability sweep cells, `[alpha][cos]`.
    pub cells: Vec<[Cell; SWEEP_COS.len()]>,
}

impl ModelStats {
    /// True when every tolerance holds.
    pub fn passed(&self) -> bool {
        self.max_err <= TOLERANCE
            && self.max_angle <= ANGLE_TOLERANCE
            && self.decision_mismatches == 0
            && self.nonfinite_gpu == 0
    }
}

/// A full conformance run.
#[derive(Clone, Debug)]
pub struct Report {
    pub adapter: String,
    pub models: Vec<ModelStats>,
}

impl Report {
    /// True when every model passed.
    pub fn passed(&self) -> bool {
        self.models.iter().all(ModelStats::passed)
    }

    /// The per-model table as fixed-width text.
    pub fn table(&self) -> String {
        let mut s = format!("conformance on {}\n", self.adapter);
        s.push_str(&format!(
            "{:<20} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>5} {:>5} {:>7} {:>7} {:>8} {:>8}  {}\n",
            "model",
            "cases",
            "rel f",
            "abs f",
            "rel pdf",
            "abs pdf",
            "angle",
            "dec",
            "ties",
            "nf gpu",
            "nf cpu",
            "GPU Me/s",
            "CPU Me/s",
            "result"
        ));
        for m in &self.models {
            s.push_str(&format!(
                "{:<20} {:>8} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>5} {:>5} {:>7} {:>7} {:>8.2} {:>8.2}  {}\n",
                m.name,
                m.cases,
                m.max_rel_f,
                m.max_abs_f,
                m.max_rel_pdf,
                m.max_abs_pdf,
                m.max_angle,
                m.decision_mismatches,
                m.ties,
                m.nonfinite_gpu,
                m.nonfinite_cpu,
                m.gpu_mevals,
                m.cpu_mevals,
                if m.passed() { "ok".to_string() } else { format!("FAIL (worst: {})", m.worst.what) }
            ));
        }
        s.push_str(&format!(
            "tolerances: value {TOLERANCE:e} (relative where |c| > {VALUE_FLOOR:e}, else absolute), \
             direction {ANGLE_TOLERANCE:e} rad, ties at ±{TIE_EPS:e}; dec = decision mismatches, \
             nf = non-finite outputs\n"
        ));
        s
    }
}

/// The CPU outputs of one record.
#[derive(Clone, Copy, Debug)]
struct CpuOut {
    f: Vec3,
    pdf: f32,
    sample: Option<Sample>,
}

fn cpu_eval(bsdf: &Bsdf, r: &Record) -> CpuOut {
    let wo = Vec3::from_array(r.wo);
    let wi = Vec3::from_array(r.wi);
    CpuOut {
        f: bsdf.eval(wo, wi),
        pdf: bsdf.pdf(wo, wi),
        sample: bsdf.sample(wo, r.uc, Vec2::from_array(r.u)),
    }
}

fn log_uniform(rng: &mut Pcg64, lo: f32, hi: f32) -> f32 {
    (rng.gen_range(lo.ln()..hi.ln())).exp()
}

/// A random material of the model's family.
fn random_desc(model: &Model, rng: &mut Pcg64, alpha: Option<f32>) -> MaterialDesc {
    let mut d = MaterialDesc {
        bsdf: model.bsdf,
        distribution: model.distribution,
        ..MaterialDesc::default()
    };
    let a = alpha.unwrap_or_else(|| {
        if rng.gen_bool(0.15) {
            SWEEP_ALPHAS[rng.gen_range(0..SWEEP_ALPHAS.len())]
        } else {
            log_uniform(rng, 1e-3, 2.0)
        }
    });
    let ay =
        if alpha.is_none() && model.distribution != DistributionKind::Blinn && rng.gen_bool(0.3) {
            log_uniform(rng, 1e-5, 2.0)
        } else {
            a
        };
    d.alpha = [a, ay];
    d.masking = [
        Masking::SmithCorrelated,
        Masking::SmithSeparable,
        Masking::VCavity,
    ][rng.gen_range(0..3)];
    d.fresnel = [FresnelMode::Exact, FresnelMode::Schlick, FresnelMode::None][rng.gen_range(0..3)];
    d.lambda = if rng.gen_bool(0.3) {
        LambdaMode::Walter
    } else {
        LambdaMode::Exact
    };
    d.sampling = if rng.gen_bool(0.3) {
        SamplingMode::Full
    } else {
        SamplingMode::Visible
    };
    let rgb = |rng: &mut Pcg64| {
        [
            rng.gen_range(0.0..1.0),
            rng.gen_range(0.0..1.0),
            rng.gen_range(0.0..1.0),
        ]
    };
    match model.bsdf {
        BsdfKind::Diffuse => d.reflectance = Some(rgb(rng)),
        BsdfKind::OrenNayar => {
            d.reflectance = Some(rgb(rng));
            d.sigma = alpha.map_or_else(
                || rng.gen_range(0.0..1.5),
                |a| a.min(specula_brdf::material::SIGMA_MAX),
            );
        }
        BsdfKind::Conductor => {
            match rng.gen_range(0..3) {
                0 => {
                    let names = ["Ag", "Al", "Au", "Cr", "Cu", "Fe", "Ni", "Ti", "W"];
                    d.metal = Some(names[rng.gen_range(0..names.len())].to_string());
                }
                1 => {
                    d.eta = Some([
                        rng.gen_range(0.05..4.0),
                        rng.gen_range(0.05..4.0),
                        rng.gen_range(0.05..4.0),
                    ]);
                    d.k = Some([
                        rng.gen_range(0.0..8.0),
                        rng.gen_range(0.0..8.0),
                        rng.gen_range(0.0..8.0),
                    ]);
                }
                _ => {}
            }
            if d.fresnel == FresnelMode::Schlick && d.metal.is_none() && d.eta.is_none() {
                d.reflectance = Some(rgb(rng));
            }
            d.multiscatter = rng.gen_bool(0.4);
        }
        BsdfKind::Dielectric => {
            let (int, ext) = match rng.gen_range(0..6) {
                0 => (1.0, 1.0),
                1 => (1.5, 1.0),
                2 => (1.0, 1.5),
                3 => (1.33, 1.0),
                4 => (2.4, 1.0),
                _ => (rng.gen_range(1.0..3.0), rng.gen_range(1.0..3.0)),
            };
            d.int_ior = int;
            d.ext_ior = ext;
        }
        BsdfKind::Plastic => {
            d.reflectance = Some(rgb(rng));
            d.int_ior = rng.gen_range(1.1..2.5);
        }
    }
    d
}

/// A unit direction with the given cos θ and a random azimuth (computed in f64).
fn dir_with_cos(rng: &mut Pcg64, c: f64) -> [f32; 3] {
    let phi = rng.gen_range(0.0..std::f64::consts::TAU);
    let s = (1.0 - c * c).max(0.0).sqrt();
    [(s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32]
}

fn special_dir(rng: &mut Pcg64) -> [f32; 3] {
    let c = SPECIAL_COS[rng.gen_range(0..SPECIAL_COS.len())];
    dir_with_cos(rng, c)
}

fn uniform_dir(rng: &mut Pcg64) -> [f32; 3] {
    let c = rng.gen_range(-1.0..1.0);
    dir_with_cos(rng, c)
}

/// A direction near the mirror or the refracted direction of wo (so sharp lobes are hit),
/// spread by about `alpha`.
fn near_lobe(rng: &mut Pcg64, wo: [f32; 3], alpha: f32, eta: f32) -> [f32; 3] {
    let wo = Vec3::from_array(wo);
    let base = if rng.gen_bool(0.5) {
        Vec3::new(-wo.x, -wo.y, wo.z)
    } else {
        match specula_brdf::frame::refract(wo, Vec3::Z, eta) {
            Some((wt, _)) => wt,
            None => Vec3::new(-wo.x, -wo.y, wo.z),
        }
    };
    let spread = (alpha.max(1e-4) * rng.gen_range(0.0..3.0_f32)).min(1.0);
    let jitter = Vec3::from_array(uniform_dir(rng)) * spread;
    let w = (base + jitter).as_dvec3();
    if w.length_squared() == 0.0 {
        return uniform_dir(rng);
    }
    w.normalize().as_vec3().to_array()
}

/// Records of one model: random cases and the sweep. Returns the materials (CPU and packed),
/// the records and each record's sweep cell.
struct Batch {
    bsdfs: Vec<Bsdf>,
    packed: Vec<GpuMaterial>,
    records: Vec<Record>,
    cells: Vec<Option<(usize, usize)>>,
}

const SPECIAL_COS: [f64; 11] = [
    0.0, 1e-7, -1e-7, 1e-4, -1e-4, 1e-2, -1e-2, 0.5, -0.5, 1.0, -1.0,
];

fn build_batch(model: &Model, opts: &Options, model_index: usize) -> Batch {
    let mut rng = Pcg64::seed_from_u64(
        opts.seed ^ (0x9e37_79b9_7f4a_7c15_u64.wrapping_mul(model_index as u64 + 1)),
    );
    let mut descs: Vec<MaterialDesc> = (0..48)
        .map(|_| random_desc(model, &mut rng, None))
        .collect();
    let random_materials = descs.len();
    let mut sweep_mats = Vec::new();
    if opts.sweep {
        for (ai, &a) in SWEEP_ALPHAS.iter().enumerate() {
            // For dielectrics three interfaces per α: η = 1, η = 1.5 (TIR from inside), η < 1.
            let variants = if model.bsdf == BsdfKind::Dielectric {
                3
            } else {
                1
            };
            for v in 0..variants {
                let mut d = random_desc(model, &mut rng, Some(a));
                d.masking = Masking::SmithCorrelated;
                d.fresnel = FresnelMode::Exact;
                d.lambda = LambdaMode::Exact;
                d.sampling = SamplingMode::Visible;
                if model.bsdf == BsdfKind::Dielectric {
                    (d.int_ior, d.ext_ior) = [(1.0, 1.0), (1.5, 1.0), (1.0, 1.5)][v];
                }
                sweep_mats.push((ai, descs.len()));
                descs.push(d);
            }
        }
    }
    let bsdfs: Vec<Bsdf> = descs.par_iter().map(MaterialDesc::build).collect();
    let packed: Vec<GpuMaterial> = bsdfs.iter().map(GpuMaterial::from_bsdf).collect();
    let eta_of = |i: usize| descs[i].int_ior / descs[i].ext_ior;
    let alpha_of = |i: usize| descs[i].alpha[0];

    let mut records = Vec::with_capacity(opts.cases + 20_000);
    let mut cells = Vec::with_capacity(records.capacity());
    for _ in 0..opts.cases {
        let mi = rng.gen_range(0..random_materials);
        let wo = if rng.gen_bool(0.1) {
            special_dir(&mut rng)
        } else {
            uniform_dir(&mut rng)
        };
        let wi = if rng.gen_bool(0.4) {
            near_lobe(&mut rng, wo, alpha_of(mi), eta_of(mi))
        } else {
            uniform_dir(&mut rng)
        };
        records.push(Record {
            wo,
            material: mi as u32,
            wi,
            uc: rng.r#gen(),
            u: [rng.r#gen(), rng.r#gen()],
            pad: [0.0; 2],
        });
        cells.push(None);
    }
    const PER_CELL: usize = 256;
    for (ci, &c) in SWEEP_COS.iter().enumerate() {
        for &(ai, mi) in &sweep_mats {
            let per_material = PER_CELL
                / if model.bsdf == BsdfKind::Dielectric {
                    3
                } else {
                    1
                };
            for k in 0..per_material {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let wo = dir_with_cos(&mut rng, sign * f64::from(c));
                let wi = match k % 4 {
                    0 | 1 => near_lobe(&mut rng, wo, alpha_of(mi), eta_of(mi)),
                    2 => special_dir(&mut rng),
                    _ => uniform_dir(&mut rng),
                };
                records.push(Record {
                    wo,
                    material: mi as u32,
                    wi,
                    uc: rng.r#gen(),
                    u: [rng.r#gen(), rng.r#gen()],
                    pad: [0.0; 2],
                });
                cells.push(Some((ai, ci)));
            }
        }
    }
    Batch {
        bsdfs,
        packed,
        records,
        cells,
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

fn compare(stats: &mut ModelStats, batch: &Batch, cpu: &[CpuOut], gpu: &[GpuResult]) {
    let mut acc = Acc { stats };
    for (i, ((r, c), g)) in batch.records.iter().zip(cpu).zip(gpu).enumerate() {
        let cell = batch.cells[i];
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

/// Runs the conformance suite on `ctx`.
pub fn run_on(ctx: &GpuContext, opts: &Options) -> Result<Report, GpuError> {
    let kernel = ConformanceKernel::new(ctx, opts.specialization)?;
    let mut models = Vec::new();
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
            ..ModelStats::default()
        };
        compare(&mut stats, &batch, &cpu, &gpu);
        models.push(stats);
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
