//! Issue 12's full-range property on the GPU twins (`shaders/brdf/*.wgsl`), the GPU side of
//! `crates/brdf/tests/stability.rs`'s `full_schema_range_is_finite_and_non_negative`: for
//! materials anywhere in the schema's accepted ranges (0 ≤ α ≤ 100 log-spaced with the exact
//! ends, anisotropic; every η, int and ext, in [10⁻³, 100]; conductor η and k per channel in
//! [10⁻³, 100] and [0, 100], or a named metal, or Schlick's F0; ρ ∈ [0, 1]; σ ∈ [0, π/2]) of
//! every model, distribution, masking, Fresnel, Λ and sampling mode (energy compensation on or
//! off for conductors), and direction pairs including exactly normal (z = ±1), exactly grazing
//! (z = ±0), near-grazing (±10⁻⁷, ±10⁻¹⁹, ±10⁻³⁰), the lower hemisphere, the exact mirror,
//! straight-through and retro-reflected pairs, the GPU's `bsdf_eval`, `bsdf_pdf` and
//! `bsdf_sample` (through `shaders/conformance.wgsl`, the generic pipeline) must give finite,
//! non-negative f and pdf, and every sample a finite direction, f, weight ≥ 0 and pdf > 0.
//!
//! All records of all models go to the GPU in one dispatch (`RECORDS_PER_MODEL` per model);
//! the same records run through the CPU reference under the same property, so a failure names
//! the side that broke. Each failure is printed with its material (JSON), directions, sampler
//! inputs and both sides' outputs. The property is exact (no tolerance): a NaN, an infinity or
//! a negative value anywhere fails.
//!
//! Seeds: `SPECULA_FULL_RANGE_SEEDS=N` runs seeds 1..=N (default 1) for a longer search.

mod adapter;

use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::masking::Masking;
use specula_brdf::material::{ALPHA_MAX, BsdfKind, IOR_RANGE, K_MAX, MaterialDesc, SIGMA_MAX};
use specula_brdf::microfacet::{DistributionKind, LambdaMode, SamplingMode};
use specula_brdf::{Bsdf, Bxdf};
use specula_gpu::conformance::MODELS;
use specula_gpu::kernel::{ConformanceKernel, GpuResult, Record};
use specula_gpu::shader::Specialization;

/// Materials drawn per model, and records per material.
const MATERIALS_PER_MODEL: usize = 128;
const RECORDS_PER_MATERIAL: usize = 64;
const RECORDS_PER_MODEL: usize = MATERIALS_PER_MODEL * RECORDS_PER_MATERIAL;

/// Log-uniform in [lo, hi] (every decade drawn), one time in five an exact end of the range or
/// (when `zero`) 0.
fn log_range(rng: &mut Pcg64, lo: f32, hi: f32, zero: bool) -> f32 {
    if rng.gen_bool(0.2) {
        let ends = [lo, hi, 0.0];
        return ends[rng.gen_range(0..if zero { 3 } else { 2 })];
    }
    rng.gen_range(lo.ln()..=hi.ln()).exp().clamp(lo, hi)
}

/// Uniform in [0, 1] with its ends drawn one time in five.
fn unit(rng: &mut Pcg64) -> f32 {
    if rng.gen_bool(0.2) {
        [0.0, 1.0][rng.gen_range(0..2)]
    } else {
        rng.r#gen()
    }
}

/// A material of `model`'s family anywhere in the schema's ranges, every mode.
fn random_desc(rng: &mut Pcg64, bsdf: BsdfKind, distribution: DistributionKind) -> MaterialDesc {
    let ax = log_range(rng, 1e-7, ALPHA_MAX, true);
    let ay = if distribution == DistributionKind::Blinn || rng.gen_bool(0.5) {
        ax
    } else {
        log_range(rng, 1e-7, ALPHA_MAX, true)
    };
    let rgb = |rng: &mut Pcg64| [unit(rng), unit(rng), unit(rng)];
    let mut d = MaterialDesc {
        bsdf,
        distribution,
        alpha: [ax, ay],
        masking: [
            Masking::SmithCorrelated,
            Masking::SmithSeparable,
            Masking::VCavity,
        ][rng.gen_range(0..3)],
        fresnel: [FresnelMode::Exact, FresnelMode::Schlick, FresnelMode::None][rng.gen_range(0..3)],
        lambda: [LambdaMode::Exact, LambdaMode::Walter][rng.gen_range(0..2)],
        sampling: [SamplingMode::Visible, SamplingMode::Full][rng.gen_range(0..2)],
        int_ior: log_range(rng, IOR_RANGE.0, IOR_RANGE.1, false),
        ext_ior: log_range(rng, IOR_RANGE.0, IOR_RANGE.1, false),
        reflectance: Some(rgb(rng)),
        sigma: rng.gen_range(0.0..=SIGMA_MAX),
        ..MaterialDesc::default()
    };
    if bsdf == BsdfKind::Conductor {
        d.multiscatter = rng.gen_bool(0.5);
        d.reflectance = None;
        match rng.gen_range(0..3) {
            0 => {
                let names = ["Ag", "Al", "Au", "Cr", "Cu", "Fe", "Ni", "Ti", "W"];
                d.metal = Some(names[rng.gen_range(0..names.len())].to_string());
            }
            1 => {
                let mut c = |zero| {
                    let lo = if zero { 1e-7 } else { IOR_RANGE.0 };
                    let hi = if zero { K_MAX } else { IOR_RANGE.1 };
                    [0; 3].map(|_| log_range(rng, lo, hi, zero))
                };
                d.eta = Some(c(false));
                d.k = Some(c(true));
            }
            _ => {
                // Schlick's F0 (the schema takes `reflectance` only with Schlick).
                d.fresnel = FresnelMode::Schlick;
                d.reflectance = Some(rgb(rng));
            }
        }
    }
    d
}

/// cos θ values drawn one time in three: exactly normal and grazing (both signs of zero),
/// near-grazing down to 10⁻³⁰ (whose products underflow), either side of the horizon band
/// (`frame::COS_HORIZON` = 1e-9: 2e-9 is evaluated, 5e-10 is on no side), and just off the
/// normal.
const EDGE_COS: [f32; 17] = [
    2e-9,
    -2e-9,
    5e-10,
    1.0,
    -1.0,
    0.0,
    -0.0,
    1e-7,
    -1e-7,
    1e-19,
    -1e-19,
    1e-30,
    -1e-30,
    0.999_999_9,
    -0.999_999_9,
    1e-3,
    -1e-3,
];

/// A unit direction with cos θ = `c` and azimuth φ (f64 trigonometry).
fn dir(c: f32, phi: f64) -> Vec3 {
    let c = f64::from(c);
    let s = (1.0 - c * c).max(0.0).sqrt();
    Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32)
}

fn edge_dir(rng: &mut Pcg64) -> Vec3 {
    let c = if rng.gen_bool(1.0 / 3.0) {
        EDGE_COS[rng.gen_range(0..EDGE_COS.len())]
    } else {
        rng.gen_range(-1.0..=1.0)
    };
    // Azimuth 0 one time in eight: directions in the x–z plane, wo and wi exactly coplanar.
    let phi = if rng.gen_bool(0.125) {
        0.0
    } else {
        rng.gen_range(0.0..std::f64::consts::TAU)
    };
    dir(c, phi)
}

/// A second direction for `wo`: independent, or exactly the mirror, straight through, retro,
/// the refraction through the macro-normal, or the mirror jittered by up to `alpha`.
fn partner(rng: &mut Pcg64, wo: Vec3, d: &MaterialDesc) -> Vec3 {
    let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
    match rng.gen_range(0..8) {
        0 => mirror,
        1 => -wo,
        2 => wo,
        3 => specula_brdf::frame::refract(wo, Vec3::Z, d.int_ior / d.ext_ior)
            .map_or(mirror, |(wt, _)| wt),
        4 => {
            let spread = d.alpha[0].min(1.0) * rng.gen_range(0.0..2.0_f32);
            let w = mirror + edge_dir(rng) * spread;
            if w.length_squared() > 0.0 {
                w.normalize()
            } else {
                mirror
            }
        }
        _ => edge_dir(rng),
    }
}

/// A sampler input in [0, 1) with its edges (0, ½, the largest f32 below 1) drawn one time in
/// five.
fn sampler_u(rng: &mut Pcg64) -> f32 {
    if rng.gen_bool(0.2) {
        [0.0, 0.5, 1.0 - f32::EPSILON / 2.0][rng.gen_range(0..3)]
    } else {
        rng.r#gen::<f32>().min(1.0 - f32::EPSILON / 2.0)
    }
}

struct Batch {
    /// (model name, JSON) per material.
    names: Vec<(&'static str, String)>,
    bsdfs: Vec<Bsdf>,
    packed: Vec<GpuMaterial>,
    records: Vec<Record>,
    /// Documents the schema refused (re-parsed from `to_json`), per model.
    refused: usize,
}

fn build(seed: u64) -> Batch {
    let mut rng = Pcg64::seed_from_u64(seed ^ 0xf011_2a46);
    let mut b = Batch {
        names: Vec::new(),
        bsdfs: Vec::new(),
        packed: Vec::new(),
        records: Vec::new(),
        refused: 0,
    };
    for model in MODELS {
        let mut made = 0;
        while made < MATERIALS_PER_MODEL {
            let d = random_desc(&mut rng, model.bsdf, model.distribution);
            // Through the schema, as a user's document would be: only accepted materials run.
            let json = d.to_json();
            let Ok(d) = MaterialDesc::from_json(&json) else {
                b.refused += 1;
                continue;
            };
            made += 1;
            let bsdf = d.build();
            let mi = b.bsdfs.len() as u32;
            b.packed.push(GpuMaterial::from_bsdf(&bsdf));
            b.bsdfs.push(bsdf);
            b.names.push((model.name, json.to_string()));
            for _ in 0..RECORDS_PER_MATERIAL {
                let wo = edge_dir(&mut rng);
                let wi = partner(&mut rng, wo, &d);
                b.records.push(Record {
                    wo: wo.to_array(),
                    material: mi,
                    wi: wi.to_array(),
                    uc: sampler_u(&mut rng),
                    u: [sampler_u(&mut rng), sampler_u(&mut rng)],
                    pad: [0.0; 2],
                });
            }
        }
    }
    b
}

fn finite_nonneg(v: [f32; 3]) -> bool {
    v.iter().all(|x| x.is_finite() && *x >= 0.0)
}

/// What breaks the property in one GPU result, if anything.
fn gpu_problem(g: &GpuResult) -> Option<&'static str> {
    if g.s_valid > 1 {
        return Some("record not written");
    }
    if !finite_nonneg(g.f) {
        return Some("f not finite and ≥ 0");
    }
    if !(g.pdf.is_finite() && g.pdf >= 0.0) {
        return Some("pdf not finite and ≥ 0");
    }
    if g.s_valid == 1 {
        let wi = Vec3::from_array(g.s_wi);
        // A unit vector in f32 arithmetic: |wi| = 1 within a few ulps; 1e-3 flags only a
        // direction that is not normalised at all.
        if !(wi.is_finite() && (wi.length() - 1.0).abs() < 1e-3) {
            return Some("sample wi not a finite unit vector");
        }
        if !finite_nonneg(g.s_f) || !finite_nonneg(g.s_weight) {
            return Some("sample f or weight not finite and ≥ 0");
        }
        if !(g.s_pdf.is_finite() && g.s_pdf > 0.0) {
            return Some("sample pdf not finite and > 0");
        }
    }
    None
}

/// The CPU outputs of a record, and what breaks the property in them, if anything.
fn cpu_check(b: &Bsdf, r: &Record) -> (String, Option<&'static str>) {
    let (wo, wi) = (Vec3::from_array(r.wo), Vec3::from_array(r.wi));
    let f = b.eval(wo, wi);
    let pdf = b.pdf(wo, wi);
    let s = b.sample(wo, r.uc, Vec2::from_array(r.u));
    let text = format!("f {f} pdf {pdf:e} sample {s:?}");
    let problem = if !finite_nonneg(f.to_array()) {
        Some("f not finite and ≥ 0")
    } else if !(pdf.is_finite() && pdf >= 0.0) {
        Some("pdf not finite and ≥ 0")
    } else if let Some(s) = s {
        if !(s.wi.is_finite() && (s.wi.length() - 1.0).abs() < 1e-3) {
            Some("sample wi not a finite unit vector")
        } else if !finite_nonneg(s.f.to_array()) || !finite_nonneg(s.weight.to_array()) {
            Some("sample f or weight not finite and ≥ 0")
        } else if !(s.pdf.is_finite() && s.pdf > 0.0) {
            Some("sample pdf not finite and > 0")
        } else {
            None
        }
    } else {
        None
    };
    (text, problem)
}

// It found, on its first run (seed 1, lavapipe, Mesa 25.0.7), 1 869 of 90 112 records breaking
// the property on the GPU and 1 707 on the CPU reference: cosines of 1e-19 and 1e-30 (products
// underflowing; now on the horizon, `frame::COS_HORIZON`) in conductors, dielectrics and
// plastics, and plastics with a channel of ρ = 1 under a coat with T_int below an ulp of 1
// (`plastic::diffuse_factor`). `SPECULA_FULL_RANGE_SEEDS=12` passed after the fixes.
#[test]
fn gpu_full_schema_range_is_finite_and_non_negative() {
    let Some(ctx) = adapter::context_for("gpu_full_schema_range_is_finite_and_non_negative") else {
        return;
    };
    let seeds: u64 = std::env::var("SPECULA_FULL_RANGE_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let kernel =
        ConformanceKernel::new(&ctx, Specialization::default()).expect("conformance kernel");
    let mut failures = Vec::new();
    let mut per_model = std::collections::BTreeMap::<(&str, &str), usize>::new();
    for seed in 1..=seeds {
        let b = build(seed);
        // The schema accepts nearly every document the generator writes (the only refusals
        // are cross-field rules), so the property is not vacuous.
        assert!(
            b.refused * 20 <= b.bsdfs.len(),
            "seed {seed}: {} of {} documents refused",
            b.refused,
            b.bsdfs.len() + b.refused
        );
        assert_eq!(b.records.len(), MODELS.len() * RECORDS_PER_MODEL);
        let (gpu, _, _) = kernel
            .run(&ctx, &b.packed, &b.records)
            .expect("one dispatch of every record");
        assert_eq!(gpu.len(), b.records.len(), "a result per record");
        for (i, (r, g)) in b.records.iter().zip(&gpu).enumerate() {
            let m = r.material as usize;
            let (cpu_text, cpu_bad) = cpu_check(&b.bsdfs[m], r);
            let gpu_bad = gpu_problem(g);
            for (side, bad) in [("GPU", gpu_bad), ("CPU", cpu_bad)] {
                let Some(what) = bad else { continue };
                *per_model.entry((b.names[m].0, side)).or_default() += 1;
                if failures.len() < 40 {
                    failures.push(format!(
                        "seed {seed} record {i} [{}] {side}: {what}\n  material {}\n  wo {:?} wi {:?} uc {:e} u {:?}\n  GPU {g:?}\n  CPU {cpu_text}",
                        b.names[m].0, b.names[m].1, r.wo, r.wi, r.uc, r.u
                    ));
                }
            }
        }
    }
    assert!(
        per_model.is_empty(),
        "failures per (model, side): {per_model:?}\n{}",
        failures.join("\n")
    );
}
