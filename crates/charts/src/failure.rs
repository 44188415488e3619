//! Chart 3, where methods fail: heatmaps over (α, cos θo), both log-spaced, per model.
//!
//! Models: conductor (Au), dielectric (η = 1.5, viewed from outside) and plastic (ρ = 0.5,
//! η = 1.5), each with GGX, Beckmann and Blinn–Phong, Smith height-correlated masking, exact
//! Fresnel and the default sampler. α spans 10⁻⁴ … 2 (below `SMOOTH_ALPHA` = 10⁻³ the lobe is a
//! delta), cos θo spans 10⁻⁶ … 1. Per cell, from `strata²` stratified samples of the model's
//! sampler at wo = (sin θo, 0, cos θo):
//! - **bad outputs**: non-finite or negative f, pdf or weight, from `sample`, from `eval`/`pdf`
//!   at each sampled direction and at 6 fixed directions (poles, horizon, mirror, grazing);
//! - **energy**: the directional albedo E = mean weight; a cell gains energy when
//!   E > 1 + 3 SE + 10⁻⁴ (SE = √(var/N) of the weights, an overestimate for stratified points,
//!   so the test is conservative; 10⁻⁴ covers the f32 rounding of the weights);
//! - **weight variance**: the sample variance of the weight (channel mean);
//! - **f32 vs f64**: worst |f32 − f64| / max(|f64|, 10⁻⁴) of f (per channel) and pdf at 4–8
//!   sampled directions against the independent f64 reference `tests/reference/brdf_f64.py`
//!   (run with python3; models it lacks — plastic — and Blinn–Phong, whose Λ the reference
//!   integrates with a coarse Simpson rule, are left out and say so);
//! - **CPU vs GPU**: the same records through the conformance kernel (`shaders/conformance.wgsl`
//!   on the adapter), worst |GPU − CPU| / max(|CPU|, 10⁻⁴) of f, pdf and the sample weight.

use crate::figure::{
    Csv, DrawResult, Field, Figure, Heatmap, Scale, draw_heatmap, frame, text_panel,
};
use crate::measure::{avg, dir_from_mu, stratified};
use glam::{Vec2, Vec3};
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::material::{BsdfKind, MaterialDesc};
use specula_brdf::microfacet::DistributionKind;
use specula_brdf::{Bsdf, Bxdf};
use specula_gpu::GpuContext;
use specula_gpu::kernel::{ConformanceKernel, Record};
use std::io::Write as _;
use std::process::{Command, Stdio};

/// Relative errors are taken against max(|reference|, this) (the floor of the conformance
/// suite: below it values are compared absolutely).
pub const VALUE_FLOOR: f64 = 1e-4;
/// The α range of the grid (cell edges, log-spaced).
pub const ALPHA_RANGE: (f64, f64) = (1e-4, 2.0);
/// The cos θo range of the grid (cell edges, log-spaced).
pub const COS_RANGE: (f64, f64) = (1e-6, 1.0);

/// The models of the heatmaps.
pub fn models() -> Vec<(String, MaterialDesc)> {
    let mut out = Vec::new();
    for (bname, bsdf) in [
        ("conductor", BsdfKind::Conductor),
        ("dielectric", BsdfKind::Dielectric),
        ("plastic", BsdfKind::Plastic),
    ] {
        for (dname, distribution) in [
            ("ggx", DistributionKind::Ggx),
            ("beckmann", DistributionKind::Beckmann),
            ("blinn", DistributionKind::Blinn),
        ] {
            out.push((
                format!("{bname}/{dname}"),
                MaterialDesc {
                    bsdf,
                    distribution,
                    metal: (bsdf == BsdfKind::Conductor).then(|| "Au".to_string()),
                    reflectance: (bsdf == BsdfKind::Plastic).then_some([0.5; 3]),
                    int_ior: 1.5,
                    ..MaterialDesc::default()
                },
            ));
        }
    }
    out
}

/// How much to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Cells per axis.
    pub cells: usize,
    /// Samples per cell: `strata²`.
    pub strata: usize,
    /// Directions per cell sent to the f64 reference and the GPU.
    pub probes: usize,
    /// Run the f64 reference.
    pub f64_reference: bool,
}

/// The measured grid of one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelGrid {
    pub name: String,
    /// `[iα][icos]`.
    pub cells: Vec<Vec<CellStats>>,
    /// Why the f64 comparison is absent, if it is.
    pub f64_absent: Option<String>,
    /// Why the GPU comparison is absent, if it is.
    pub gpu_absent: Option<String>,
    /// The worst CPU–GPU probe of the grid: which value, its inputs and both results.
    pub gpu_worst: Option<String>,
}

/// The figures of one cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellStats {
    pub alpha: f64,
    pub cos_o: f64,
    pub bad: u32,
    pub outputs: u32,
    pub albedo: f64,
    pub albedo_se: f64,
    pub weight_var: f64,
    pub f64_err: f64,
    pub gpu_err: f64,
}

impl CellStats {
    /// E > 1 + 3 SE + 10⁻⁴ (see the module doc).
    pub fn gains_energy(&self) -> bool {
        self.albedo > 1.0 + 3.0 * self.albedo_se + 1e-4
    }
}

/// log₁₀ cell edges and geometric centres.
fn axis(range: (f64, f64), n: usize) -> (Vec<f64>, Vec<f64>) {
    let (a, b) = (range.0.log10(), range.1.log10());
    let edges: Vec<f64> = (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect();
    let centres = edges
        .windows(2)
        .map(|w| 10f64.powf(0.5 * (w[0] + w[1])))
        .collect();
    (edges, centres)
}

fn bad(v: f32) -> bool {
    !v.is_finite() || v < 0.0
}

fn bad3(v: Vec3) -> bool {
    bad(v.x) || bad(v.y) || bad(v.z)
}

/// A probe: the inputs of one conformance record.
#[derive(Clone, Copy, Debug)]
struct Probe {
    wo: Vec3,
    wi: Vec3,
    uc: f32,
    u: Vec2,
}

fn cell(bsdf: &Bsdf, alpha: f64, cos_o: f64, s: &Settings) -> (CellStats, Vec<Probe>) {
    let wo = dir_from_mu(cos_o);
    let pts = stratified(s.strata, 3);
    let mut st = CellStats {
        alpha,
        cos_o,
        bad: 0,
        outputs: 0,
        albedo: 0.0,
        albedo_se: 0.0,
        weight_var: 0.0,
        f64_err: f64::NAN,
        gpu_err: f64::NAN,
    };
    let check = |st: &mut CellStats, f: Vec3, p: f32| {
        st.outputs += 2;
        st.bad += u32::from(bad3(f)) + u32::from(bad(p));
    };
    let fixed = [
        Vec3::Z,
        -Vec3::Z,
        Vec3::X,
        Vec3::new(-wo.x, -wo.y, wo.z),
        Vec3::new(-wo.x, 0.0, -wo.z),
        Vec3::new(1.0, 0.0, 1e-7).normalize(),
    ];
    for wi in fixed {
        check(&mut st, bsdf.eval(wo, wi), bsdf.pdf(wo, wi));
    }
    let (mut m1, mut m2) = (0.0, 0.0);
    let mut probes = Vec::new();
    for (uc, u) in &pts {
        let Some(smp) = bsdf.sample(wo, *uc, *u) else {
            continue;
        };
        st.outputs += 1;
        st.bad += u32::from(bad3(smp.weight) || bad3(smp.f) || bad(smp.pdf));
        let w = avg(smp.weight);
        if w.is_finite() {
            m1 += w;
            m2 += w * w;
        }
        if !smp.is_delta() {
            check(&mut st, bsdf.eval(wo, smp.wi), bsdf.pdf(wo, smp.wi));
            if probes.len() < s.probes {
                probes.push(Probe {
                    wo,
                    wi: smp.wi,
                    uc: *uc,
                    u: *u,
                });
            }
        }
    }
    let n = pts.len() as f64;
    st.albedo = m1 / n;
    st.weight_var = ((m2 / n - st.albedo * st.albedo) * n / (n - 1.0)).max(0.0);
    st.albedo_se = (st.weight_var / n).sqrt();
    // Cells where every sample is a delta or below the horizon still get probes for the
    // comparisons: the mirror and a grazing direction.
    if probes.is_empty() {
        for wi in [fixed[3], fixed[5]] {
            probes.push(Probe {
                wo,
                wi,
                uc: 0.5,
                u: Vec2::splat(0.5),
            });
        }
    }
    (st, probes)
}

fn rel(a: f64, reference: f64) -> f64 {
    if !a.is_finite() || !reference.is_finite() {
        return f64::INFINITY;
    }
    (a - reference).abs() / reference.abs().max(VALUE_FLOOR)
}

/// The f64 reference script, baked at compile time so the command works from anywhere in the
/// repository.
const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/reference/brdf_f64.py"
);

/// Runs the f64 reference on (material, wo, wi) lines; `Err` says why it could not.
fn reference_f64(lines: String) -> Result<Vec<(Vec<f64>, f64)>, String> {
    let mut child = Command::new("python3")
        .arg(REFERENCE)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    let mut stdin = child.stdin.take().ok_or("no stdin")?;
    // Feed from a thread: the script writes while it reads.
    let feeder = std::thread::spawn(move || stdin.write_all(lines.as_bytes()));
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let _ = feeder.join();
    if !out.status.success() {
        return Err(format!(
            "the f64 reference failed: {}",
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        ));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).map_err(|e| e.to_string())?;
            let f = v["f"]
                .as_array()
                .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
                .unwrap_or_default();
            Ok((f, v["pdf"].as_f64().unwrap_or(f64::NAN)))
        })
        .collect()
}

fn f64_supported(desc: &MaterialDesc) -> Result<(), String> {
    if desc.bsdf == BsdfKind::Plastic {
        return Err("no f64 reference for plastic (tests/reference/brdf_f64.py)".into());
    }
    if desc.distribution == DistributionKind::Blinn {
        return Err(
            "not compared with f64: the reference's Blinn–Phong Λ is a coarse Simpson rule".into(),
        );
    }
    Ok(())
}

/// Measures every model; `gpu` adds the CPU–GPU comparison.
pub fn measure(s: &Settings, gpu: Result<&GpuContext, String>) -> Vec<ModelGrid> {
    let (_, alphas) = axis(ALPHA_RANGE, s.cells);
    let (_, coss) = axis(COS_RANGE, s.cells);
    let (alphas, coss) = (&alphas, &coss);
    let kernel = gpu.and_then(|ctx| {
        ConformanceKernel::new(ctx, specula_gpu::shader::Specialization::default())
            .map(|k| (ctx, k))
            .map_err(|e| e.to_string())
    });
    models()
        .into_iter()
        .map(|(name, base)| {
            let descs: Vec<MaterialDesc> = alphas
                .iter()
                .map(|&a| MaterialDesc {
                    alpha: [a as f32; 2],
                    ..base.clone()
                })
                .collect();
            let bsdfs: Vec<Bsdf> = descs.iter().map(MaterialDesc::build).collect();
            let results: Vec<(usize, usize, CellStats, Vec<Probe>)> = (0..alphas.len())
                .into_par_iter()
                .flat_map_iter(|ia| {
                    let b = &bsdfs[ia];
                    coss.iter().enumerate().map(move |(ic, &c)| {
                        let (st, p) = cell(b, alphas[ia], c, s);
                        (ia, ic, st, p)
                    })
                })
                .collect();
            let mut cells = vec![Vec::with_capacity(coss.len()); alphas.len()];
            let mut probes = Vec::new();
            for (ia, ic, st, p) in results {
                cells[ia].push(st);
                probes.push((ia, ic, p));
            }
            let mut f64_absent = None;
            if !s.f64_reference {
                f64_absent = Some("f32 vs f64: skipped in --quick".to_string());
            } else if let Err(why) = f64_supported(&base) {
                f64_absent = Some(why);
            } else {
                let mut lines = String::new();
                for (ia, _, ps) in &probes {
                    let m = descs[*ia].to_json();
                    for p in ps {
                        lines += &serde_json::json!({"material": m, "wo": p.wo.to_array(), "wi": p.wi.to_array()}).to_string();
                        lines.push('\n');
                    }
                }
                match reference_f64(lines) {
                    Ok(refs) => {
                        let mut it = refs.into_iter();
                        for (ia, ic, ps) in &probes {
                            let mut worst: f64 = 0.0;
                            for p in ps {
                                let Some((f, pdf)) = it.next() else { break };
                                let cf = bsdfs[*ia].eval(p.wo, p.wi);
                                let cp = bsdfs[*ia].pdf(p.wo, p.wi);
                                for (k, r) in f.iter().enumerate().take(3) {
                                    worst = worst.max(rel(f64::from(cf[k]), *r));
                                }
                                worst = worst.max(rel(f64::from(cp), pdf));
                            }
                            cells[*ia][*ic].f64_err = worst;
                        }
                    }
                    Err(why) => f64_absent = Some(why),
                }
            }
            let (gpu_absent, gpu_worst) = match &kernel {
                Err(why) => (Some(why.clone()), None),
                Ok((ctx, k)) => match gpu_compare(ctx, k, &bsdfs, &probes, &mut cells) {
                    Ok(w) => (None, w),
                    Err(e) => (Some(e), None),
                },
            };
            ModelGrid {
                name,
                cells,
                f64_absent,
                gpu_absent,
                gpu_worst,
            }
        })
        .collect()
}

type Probes = [(usize, usize, Vec<Probe>)];

/// Compares the GPU's results with the CPU's at every probe; returns the worst probe of the
/// grid described (which value, the inputs, both results).
fn gpu_compare(
    ctx: &GpuContext,
    kernel: &ConformanceKernel,
    bsdfs: &[Bsdf],
    probes: &Probes,
    cells: &mut [Vec<CellStats>],
) -> Result<Option<String>, String> {
    let materials: Vec<GpuMaterial> = bsdfs.iter().map(GpuMaterial::from_bsdf).collect();
    let mut records = Vec::new();
    for (ia, _, ps) in probes {
        for p in ps {
            records.push(Record {
                wo: p.wo.to_array(),
                material: *ia as u32,
                wi: p.wi.to_array(),
                uc: p.uc,
                u: p.u.to_array(),
                pad: [0.0; 2],
            });
        }
    }
    let (out, _, _) = kernel
        .run(ctx, &materials, &records)
        .map_err(|e| format!("CPU vs GPU: {e}"))?;
    let mut k = 0;
    let mut grid_worst: (f64, Option<String>) = (0.0, None);
    for (ia, ic, ps) in probes {
        let b = &bsdfs[*ia];
        let mut worst: f64 = 0.0;
        for p in ps {
            let g = &out[k];
            k += 1;
            // (relative error, what, CPU, GPU) of each compared value.
            let mut diffs: Vec<(f64, String, f64, f64)> = Vec::new();
            let f = b.eval(p.wo, p.wi);
            for c in 0..3 {
                let (cpu, gpu) = (f64::from(f[c]), f64::from(g.f[c]));
                diffs.push((rel(gpu, cpu), format!("f[{c}]"), cpu, gpu));
            }
            let (cpu, gpu) = (f64::from(b.pdf(p.wo, p.wi)), f64::from(g.pdf));
            diffs.push((rel(gpu, cpu), "pdf".into(), cpu, gpu));
            match (b.sample(p.wo, p.uc, p.u), g.s_valid != 0) {
                (Some(s), true) => {
                    for c in 0..3 {
                        let (cpu, gpu) = (f64::from(s.weight[c]), f64::from(g.s_weight[c]));
                        diffs.push((rel(gpu, cpu), format!("sample weight[{c}]"), cpu, gpu));
                    }
                }
                (None, false) => {}
                // One side found a sample and the other did not: a decision mismatch.
                (cpu, _) => diffs.push((
                    1.0,
                    "sample found on one side only".into(),
                    f64::from(u8::from(cpu.is_some())),
                    f64::from(g.s_valid),
                )),
            }
            for (e, what, cpu, gpu) in diffs {
                worst = worst.max(e);
                if e > grid_worst.0 {
                    grid_worst = (
                        e,
                        Some(format!(
                            "{e:.2e} in {what} at α = {:.4}, wo = {:?}, wi = {:?}, uc = {}, u = {:?}: CPU {cpu:e}, GPU {gpu:e}",
                            cells[*ia][*ic].alpha, p.wo, p.wi, p.uc, p.u
                        )),
                    );
                }
            }
        }
        cells[*ia][*ic].gpu_err = worst;
    }
    Ok(grid_worst.1)
}

/// The CSV of every cell of every model.
pub fn csv(grids: &[ModelGrid]) -> Csv {
    let mut t = Csv::new(&[
        "model",
        "alpha",
        "cos_theta_o",
        "bad_outputs",
        "outputs",
        "albedo",
        "albedo_se",
        "energy_gain",
        "weight_variance",
        "f32_vs_f64_rel_err",
        "cpu_vs_gpu_rel_err",
    ]);
    for g in grids {
        for c in g.cells.iter().flatten() {
            t.row(&[
                Field::S(g.name.clone()),
                Field::F(c.alpha),
                Field::F(c.cos_o),
                Field::U(u64::from(c.bad)),
                Field::U(u64::from(c.outputs)),
                Field::F(c.albedo),
                Field::F(c.albedo_se),
                Field::U(u64::from(c.gains_energy())),
                Field::F(c.weight_var),
                Field::F(c.f64_err),
                Field::F(c.gpu_err),
            ]);
        }
    }
    t
}

/// One panel of a failure figure.
#[derive(Clone, Debug)]
pub enum Panel {
    /// Nothing to plot: one line of text instead.
    Text(String),
    Map(Box<(Heatmap, Scale)>),
}

impl Panel {
    /// A heatmap panel.
    pub fn map(map: Heatmap, scale: Scale) -> Self {
        Panel::Map(Box::new((map, scale)))
    }
}

/// A family of panels (one per model) with text lines above the heatmaps.
pub struct FailureFigure {
    pub title: String,
    pub subtitle: String,
    pub foot: String,
    pub panels: Vec<Panel>,
}

const COLS: usize = 3;
const TEXT_LINE: u32 = 22;
const MAP_ROW: u32 = 330;

impl FailureFigure {
    fn counts(&self) -> (usize, usize) {
        let texts = self
            .panels
            .iter()
            .filter(|p| matches!(p, Panel::Text(_)))
            .count();
        (texts, self.panels.len() - texts)
    }
}

impl Figure for FailureFigure {
    fn size(&self) -> (u32, u32) {
        let (texts, maps) = self.counts();
        let rows = maps.div_ceil(COLS) as u32;
        (
            1500,
            52 + 22 + 10 + TEXT_LINE * texts as u32 + MAP_ROW * rows,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = frame(root, &self.title, &self.subtitle, &self.foot)?;
        let (texts, maps) = self.counts();
        let (mut top, grid) = body.split_vertically(TEXT_LINE * texts as u32 + 10);
        for p in &self.panels {
            if let Panel::Text(t) = p {
                let (line, rest) = top.split_vertically(TEXT_LINE);
                text_panel(&line, t)?;
                top = rest;
            }
        }
        if maps > 0 {
            let areas = grid.split_evenly((maps.div_ceil(COLS), COLS));
            let mut i = 0;
            for p in &self.panels {
                if let Panel::Map(b) = p {
                    let (m, s) = &**b;
                    draw_heatmap(&areas[i], m, s)?;
                    i += 1;
                }
            }
        }
        Ok(())
    }
}

/// The heatmap of `value` over a model's grid.
fn heatmap(g: &ModelGrid, title: String, value: impl Fn(&CellStats) -> f64) -> Heatmap {
    let n = g.cells.len();
    let m = g.cells.first().map_or(0, Vec::len);
    Heatmap {
        title,
        x_desc: "cos θo (log)".into(),
        y_desc: "α (log)".into(),
        x_edges: axis(COS_RANGE, m).0,
        y_edges: axis(ALPHA_RANGE, n).0,
        values: g
            .cells
            .iter()
            .map(|row| row.iter().map(&value).collect())
            .collect(),
        ticks: None,
    }
}

/// The five failure figures: (file stem, figure).
pub fn figures(
    grids: &[ModelGrid],
    foot: &str,
    gpu_foot: &str,
    samples: usize,
) -> Vec<(&'static str, FailureFigure)> {
    let mut out = Vec::new();
    // 1. Non-finite or negative outputs.
    let panels = grids
        .iter()
        .map(|g| {
            let bad: u64 = g.cells.iter().flatten().map(|c| u64::from(c.bad)).sum();
            let all: u64 = g.cells.iter().flatten().map(|c| u64::from(c.outputs)).sum();
            if bad == 0 {
                Panel::Text(format!(
                    "{}: 0 non-finite or negative values in {all} outputs",
                    g.name
                ))
            } else {
                Panel::map(
                    heatmap(g, format!("{}: {bad} bad of {all}", g.name), |c| {
                        f64::from(c.bad)
                    }),
                    Scale {
                        lo: 0.0,
                        hi: grids
                            .iter()
                            .flat_map(|g| g.cells.iter().flatten())
                            .map(|c| f64::from(c.bad))
                            .fold(1.0, f64::max),
                        log: false,
                        label: "bad / cell".into(),
                        over: None,
                        over_label: String::new(),
                    },
                )
            }
        })
        .collect();
    out.push((
        "failure-nonfinite",
        FailureFigure {
            title: "Where methods fail: non-finite or negative outputs".into(),
            subtitle: format!(
                "Per (α, cos θo) cell: f, pdf and weight of {samples} samples, eval/pdf at each sampled and 6 fixed directions (CPU, f32)"
            ),
            foot: foot.to_string(),
            panels,
        },
    ));
    // 2. Energy.
    let energy = Scale {
        lo: 0.0,
        hi: 1.0,
        log: false,
        label: "albedo E".into(),
        over: Some(1.0),
        over_label: "E > 1 + 3 SE".into(),
    };
    let panels = grids
        .iter()
        .map(|g| {
            let gains = g
                .cells
                .iter()
                .flatten()
                .filter(|c| c.gains_energy())
                .count();
            Panel::map(
                heatmap(g, format!("{}: {gains} cells gain energy", g.name), |c| {
                    if c.gains_energy() {
                        c.albedo
                    } else {
                        c.albedo.min(1.0)
                    }
                }),
                energy.clone(),
            )
        })
        .collect();
    out.push((
        "failure-energy",
        FailureFigure {
            title: "Where methods fail: energy gain (directional albedo E > 1)".into(),
            subtitle: format!(
                "E(cos θo) = mean sample weight of {samples} stratified samples (CPU); magenta: E > 1 + 3 standard errors + 1e-4"
            ),
            foot: foot.to_string(),
            panels,
        },
    ));
    // 3. Weight variance.
    let var = Scale {
        lo: 1e-6,
        hi: 10.0,
        log: true,
        label: "variance".into(),
        over: None,
        over_label: String::new(),
    };
    let panels = grids
        .iter()
        .map(|g| {
            let worst = g
                .cells
                .iter()
                .flatten()
                .map(|c| c.weight_var)
                .fold(0.0, f64::max);
            Panel::map(
                heatmap(g, format!("{}: max {worst:.2e}", g.name), |c| c.weight_var),
                var.clone(),
            )
        })
        .collect();
    out.push((
        "failure-weight-variance",
        FailureFigure {
            title: "Where methods fail: variance of the sampler's weight f·cos/pdf".into(),
            subtitle: format!(
                "Sample variance of the weight (channel mean) over {samples} samples of the model's default sampler (CPU); 0 (delta lobes, perfect importance sampling) takes the bottom colour"
            ),
            foot: foot.to_string(),
            panels,
        },
    ));
    // 4 and 5. Relative errors.
    let err = |label: &str| Scale {
        lo: 1e-8,
        hi: 1e-2,
        log: true,
        label: label.into(),
        over: Some(1e-3),
        over_label: "> 1e-3".into(),
    };
    for (stem, title, subtitle, pick, absent, ft) in [
        (
            "failure-f32-vs-f64",
            "Where methods fail: f32 (specula-brdf) against an independent f64 reference",
            "Worst |f32 − f64| / max(|f64|, 1e-4) of f (per channel) and pdf at the sampled directions of each cell; f64: tests/reference/brdf_f64.py (Python floats)",
            (|c: &CellStats| c.f64_err) as fn(&CellStats) -> f64,
            (|g: &ModelGrid| g.f64_absent.clone()) as fn(&ModelGrid) -> Option<String>,
            foot,
        ),
        (
            "failure-cpu-vs-gpu",
            "Where methods fail: CPU (specula-brdf) against GPU (shaders/brdf via the conformance kernel)",
            "Worst |GPU − CPU| / max(|CPU|, 1e-4) of f, pdf and sample weight at the sampled directions of each cell; a sample found on one side only counts as 1",
            |c: &CellStats| c.gpu_err,
            |g: &ModelGrid| g.gpu_absent.clone(),
            gpu_foot,
        ),
    ] {
        let panels = grids
            .iter()
            .map(|g| match absent(g) {
                Some(why) => Panel::Text(format!("{}: {why}", g.name)),
                None => {
                    let worst = g.cells.iter().flatten().map(pick).fold(0.0, f64::max);
                    Panel::map(
                        heatmap(g, format!("{}: worst {worst:.1e}", g.name), pick),
                        err("rel. error"),
                    )
                }
            })
            .collect();
        out.push((
            stem,
            FailureFigure {
                title: title.into(),
                subtitle: subtitle.into(),
                foot: ft.to_string(),
                panels,
            },
        ));
    }
    out
}
