//! Chart 1, BRDF approximations: what each cheaper model costs and what it loses.
//!
//! Six families, each an approximation (or alternative) against the most complete model of
//! the family, one point per α (σ for Oren–Nayar):
//! exact vs Schlick Fresnel; Smith height-correlated vs separable vs V-cavity masking; GGX vs
//! Beckmann vs Blinn–Phong at matched α (GGX as the reference: a different model, not an
//! approximation, so the "error" is the model difference); Oren–Nayar vs Lambert; Kulla–Conty
//! multiscatter on vs off; exact Beckmann Λ vs Walter's rational fit (Walter et al. 2007 eq. 27).
//!
//! - Cost: CPU nanoseconds per `eval` (`specula_brdf::simplify::ns_per_eval`: single thread,
//!   minimum of several passes over the same direction pairs), and GPU nanoseconds per `eval`
//!   ([`crate::gpu_cost`]: the same direction pairs, 2²⁰ evaluations per dispatch, median of
//!   paired eval − copy dispatches timed by GPU timestamps) when a device is given.
//! - Errors: `specula_brdf::simplify::approximation_error`, the one metric (also what
//!   `specula simplify` decides by):
//! - Relative L2 of f·cos: √(Σₖ ∫ Σ_c (f_a − f_r)² cos²θi dωi / Σₖ ∫ Σ_c f_r² cos²θi dωi)
//!   over 8 view directions μo,k = (k + ½)/8 (uniform in μo), each integral estimated from the
//!   same stratified samples of the defensive mixture ½ p_ref + ½ cos θi/π (the reference's
//!   own sampler keeps the estimate good at small α; the cosine half covers the approximant's
//!   tails), in f64.
//! - Albedo error: maxₖ |E_a(μo,k) − E_r(μo,k)| of the directional albedo E = ∫ f cos θi dωi
//!   (channel mean), same samples.

use crate::ChartError;
use crate::figure::{
    Csv, DrawResult, FONT, Field, Figure, de, frame, legend, log_log, series_colour,
};
use crate::gpu_cost::GpuTimer;
use crate::measure::log_space;
use plotters::coord::Shift;
use plotters::prelude::*;
use specula_brdf::Bsdf;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::masking::Masking;
use specula_brdf::material::{BsdfKind, MaterialDesc};
use specula_brdf::microfacet::{DistributionKind, LambdaMode};
use specula_brdf::simplify::{approximation_error, ns_per_eval};

/// Measured figures of one variant at one parameter value.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub param: f64,
    pub ns_per_eval: f64,
    /// GPU ns per eval ([`crate::gpu_cost::GpuCost::ns_per_eval`]), when measured.
    pub gpu_ns_per_eval: Option<f64>,
    pub rel_l2: f64,
    pub albedo_err: f64,
}

/// One model of a family with its points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<Point>,
}

/// One family: the reference and the variants measured against it.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    pub title: String,
    pub param: &'static str,
    pub reference: Series,
    pub variants: Vec<Series>,
}

type Build = fn(f64) -> MaterialDesc;
/// (title, parameter name, [(model name, builder)]); the first model is the reference.
type FamilySpec = (&'static str, &'static str, Vec<(&'static str, Build)>);

fn conductor(alpha: f64) -> MaterialDesc {
    MaterialDesc {
        bsdf: BsdfKind::Conductor,
        alpha: [alpha as f32; 2],
        metal: Some("Au".into()),
        ..MaterialDesc::default()
    }
}

fn families() -> Vec<FamilySpec> {
    vec![
        (
            "Fresnel (Au conductor, GGX)",
            "α",
            vec![
                ("exact (ref.)", conductor as Build),
                ("Schlick", |a| MaterialDesc {
                    fresnel: FresnelMode::Schlick,
                    ..conductor(a)
                }),
            ],
        ),
        (
            "Masking–shadowing (Au, GGX)",
            "α",
            vec![
                ("Smith correlated (ref.)", conductor as Build),
                ("Smith separable", |a| MaterialDesc {
                    masking: Masking::SmithSeparable,
                    ..conductor(a)
                }),
                ("V-cavity", |a| MaterialDesc {
                    masking: Masking::VCavity,
                    ..conductor(a)
                }),
            ],
        ),
        (
            "Distribution at matched α (Au; vs GGX)",
            "α",
            vec![
                ("GGX (ref.)", conductor as Build),
                ("Beckmann", |a| MaterialDesc {
                    distribution: DistributionKind::Beckmann,
                    ..conductor(a)
                }),
                ("Blinn–Phong", |a| MaterialDesc {
                    distribution: DistributionKind::Blinn,
                    ..conductor(a)
                }),
            ],
        ),
        (
            "Oren–Nayar vs Lambert (ρ = 0.8)",
            "σ",
            vec![
                ("Oren–Nayar (ref.)", |s| MaterialDesc {
                    bsdf: BsdfKind::OrenNayar,
                    reflectance: Some([0.8; 3]),
                    sigma: s as f32,
                    ..MaterialDesc::default()
                }),
                ("Lambert", |_| MaterialDesc {
                    bsdf: BsdfKind::Diffuse,
                    reflectance: Some([0.8; 3]),
                    ..MaterialDesc::default()
                }),
            ],
        ),
        (
            "Multiple scattering (Au, GGX, Kulla–Conty)",
            "α",
            vec![
                ("multiscatter on (ref.)", |a| MaterialDesc {
                    multiscatter: true,
                    ..conductor(a)
                }),
                ("single scattering", conductor as Build),
            ],
        ),
        (
            "Beckmann Smith Λ (Au)",
            "α",
            vec![
                ("exact Λ (ref.)", |a| MaterialDesc {
                    distribution: DistributionKind::Beckmann,
                    ..conductor(a)
                }),
                ("Walter fit", |a| MaterialDesc {
                    distribution: DistributionKind::Beckmann,
                    lambda: LambdaMode::Walter,
                    ..conductor(a)
                }),
            ],
        ),
    ]
}

/// How much to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Parameter values per family.
    pub params: usize,
    /// Strata per axis of each hemisphere integral.
    pub strata: usize,
    /// Timing passes.
    pub reps: usize,
}

/// Measures every family; the GPU cost too when `gpu` is given.
pub fn measure(s: &Settings, mut gpu: Option<&mut GpuTimer>) -> Result<Vec<Family>, ChartError> {
    families()
        .into_iter()
        .map(|(title, param, models)| {
            let values = if param == "σ" {
                log_space(0.05, 1.2, s.params)
            } else {
                log_space(0.02, 1.0, s.params)
            };
            let mut series: Vec<Series> = models
                .iter()
                .map(|(name, _)| Series {
                    name: (*name).to_string(),
                    points: Vec::new(),
                })
                .collect();
            for &v in &values {
                let bsdfs: Vec<Bsdf> = models.iter().map(|(_, b)| b(v).build()).collect();
                for (i, b) in bsdfs.iter().enumerate() {
                    let (rel_l2, albedo_err) = if i == 0 {
                        (0.0, 0.0)
                    } else {
                        {
                            let e = approximation_error(&bsdfs[0], b, s.strata);
                            (e.shape, e.albedo)
                        }
                    };
                    let gpu_ns_per_eval = match gpu.as_deref_mut() {
                        Some(t) => Some(t.measure(b)?.ns_per_eval),
                        None => None,
                    };
                    series[i].points.push(Point {
                        param: v,
                        ns_per_eval: ns_per_eval(b, s.reps),
                        gpu_ns_per_eval,
                        rel_l2,
                        albedo_err,
                    });
                }
            }
            let reference = series.remove(0);
            Ok(Family {
                title: title.to_string(),
                param,
                reference,
                variants: series,
            })
        })
        .collect()
}

/// The CSV of [`measure`]'s result.
pub fn csv(families: &[Family]) -> Csv {
    let mut t = Csv::new(&[
        "family",
        "model",
        "param",
        "value",
        "ns_per_eval",
        "gpu_ns_per_eval",
        "rel_l2_fcos",
        "albedo_error",
    ]);
    for f in families {
        for s in std::iter::once(&f.reference).chain(&f.variants) {
            for p in &s.points {
                t.row(&[
                    Field::S(f.title.replace(',', ";")),
                    Field::S(s.name.clone()),
                    Field::S(f.param.into()),
                    Field::F(p.param),
                    Field::F(p.ns_per_eval),
                    // NaN: not measured (no GPU, e.g. `--quick`).
                    Field::F(p.gpu_ns_per_eval.unwrap_or(f64::NAN)),
                    Field::F(p.rel_l2),
                    Field::F(p.albedo_err),
                ]);
            }
        }
    }
    t
}

/// Errors below this are drawn on the floor of the log axis.
const FLOOR: f64 = 1e-6;

/// The figure: one panel per family, error against cost.
pub struct ApproxFigure<'a> {
    pub families: &'a [Family],
    pub foot: String,
    pub subtitle: String,
}

/// GPU costs below this (an eval cheaper than the copy kernel's noise, e.g. Lambert's) are
/// drawn at it.
pub const GPU_FLOOR_NS: f64 = 1.0;

/// Which cost a panel puts on x.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum CostAxis {
    Cpu,
    Gpu,
}

impl CostAxis {
    fn of(self, p: &Point) -> f64 {
        match self {
            Self::Cpu => p.ns_per_eval,
            Self::Gpu => p.gpu_ns_per_eval.unwrap_or(0.0).max(GPU_FLOOR_NS),
        }
    }
}

impl ApproxFigure<'_> {
    fn has_gpu(&self) -> bool {
        self.families
            .iter()
            .flat_map(|f| std::iter::once(&f.reference).chain(&f.variants))
            .flat_map(|s| &s.points)
            .all(|p| p.gpu_ns_per_eval.is_some())
    }
}

impl Figure for ApproxFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let rows = if self.has_gpu() { 4 } else { 2 };
        (
            1500,
            52 + crate::figure::SUBTITLE_LINE
                * self.subtitle.lines().count().saturating_sub(1) as u32
                + 22
                + rows * 430,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let gpu = self.has_gpu();
        let body = frame(
            root,
            if gpu {
                "BRDF approximations: error against CPU cost (rows 1, 3) and GPU cost (rows 2, 4, same families), one point per α (σ)"
            } else {
                "BRDF approximations: error against CPU cost, one point per α (σ)"
            },
            &self.subtitle,
            &self.foot,
        )?;
        if gpu {
            // Each family's CPU panel with its GPU panel below it.
            let areas = body.split_evenly((4, 3));
            for (i, fam) in self.families.iter().enumerate() {
                let (row, col) = (i / 3 * 2, i % 3);
                draw_family(&areas[row * 3 + col], fam, CostAxis::Cpu)?;
                draw_family(&areas[(row + 1) * 3 + col], fam, CostAxis::Gpu)?;
            }
        } else {
            let areas = body.split_evenly((2, 3));
            for (area, fam) in areas.iter().zip(self.families) {
                draw_family(area, fam, CostAxis::Cpu)?;
            }
        }
        Ok(())
    }
}

fn draw_family<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &Family,
    axis: CostAxis,
) -> DrawResult {
    let all = || {
        std::iter::once(&f.reference)
            .chain(&f.variants)
            .flat_map(|s| &s.points)
    };
    let xmin = all().map(|p| axis.of(p)).fold(f64::INFINITY, f64::min);
    let xmax = all().map(|p| axis.of(p)).fold(0.0, f64::max);
    let errs = || {
        f.variants
            .iter()
            .flat_map(|s| &s.points)
            .flat_map(|p| [p.rel_l2, p.albedo_err])
            .map(|e| e.max(FLOOR))
    };
    let ymin = errs().fold(f64::INFINITY, f64::min) / 2.0;
    let ymax = errs().fold(0.0, f64::max) * 2.0;
    let (title, xdesc) = match axis {
        CostAxis::Cpu => (f.title.clone(), "CPU cost of eval (ns, 1 thread)"),
        CostAxis::Gpu => (
            format!("{} — GPU", f.title),
            "GPU cost of eval (ns/eval on the GPU, eval − copy kernel)",
        ),
    };
    let mut chart = log_log(
        area,
        &title,
        (xmin / 1.25)..(xmax * 1.25),
        ymin..ymax,
        (xdesc, "error vs reference (log)"),
        (&|v| format!("{v:.0}"), &|v| format!("{v:.0e}")),
    )?;
    // The reference's cost range as a grey band (its error is zero by definition).
    let rmin = f
        .reference
        .points
        .iter()
        .map(|p| axis.of(p))
        .fold(f64::INFINITY, f64::min);
    let rmax = f
        .reference
        .points
        .iter()
        .map(|p| axis.of(p))
        .fold(0.0, f64::max);
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(rmin, ymin), (rmax.max(rmin * 1.01), ymax)],
            RGBColor(200, 200, 200).mix(0.5).filled(),
        )))
        .map_err(de)?
        .label(format!("{} cost range", f.reference.name))
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 5), (x + 14, y + 5)],
                RGBColor(200, 200, 200).filled(),
            )
        });
    for (i, s) in f.variants.iter().enumerate() {
        let c = series_colour(i);
        let l2: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (axis.of(p), p.rel_l2.max(FLOOR)))
            .collect();
        let alb: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (axis.of(p), p.albedo_err.max(FLOOR)))
            .collect();
        chart
            .draw_series(LineSeries::new(l2.clone(), c.stroke_width(1)))
            .map_err(de)?;
        chart
            .draw_series(l2.iter().map(|&p| Circle::new(p, 3, c.filled())))
            .map_err(de)?
            .label(format!("{}: rel. L2 of f·cos", s.name))
            .legend(move |(x, y)| Circle::new((x + 7, y), 3, c.filled()));
        chart
            .draw_series(DashedLineSeries::new(alb.clone(), 4, 3, c.stroke_width(1)))
            .map_err(de)?;
        chart
            .draw_series(
                alb.iter()
                    .map(|&p| TriangleMarker::new(p, 4, c.stroke_width(1))),
            )
            .map_err(de)?
            .label(format!("{}: albedo error (abs.)", s.name))
            .legend(move |(x, y)| TriangleMarker::new((x + 7, y), 4, c.stroke_width(1)));
        // Label the first and last parameter values on the L2 curve.
        for p in [s.points.first(), s.points.last()].into_iter().flatten() {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((axis.of(p), p.rel_l2.max(FLOOR)))
                        + Text::new(
                            format!("{} = {:.2}", f.param, p.param),
                            (6, -12),
                            (FONT, 10).into_font().color(&c),
                        ),
                ))
                .map_err(de)?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}
