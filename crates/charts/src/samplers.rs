//! Chart 2, samplers: the variance of a one-sample directional-albedo estimate and its
//! efficiency 1 / (variance × time per sample), per distribution and α.
//!
//! The estimand is E(μo) = ∫ f(wo, wi) cos θi dωi of a conductor lobe with F = 1 (Smith
//! height-correlated masking) at μo = 0.5. Samplers, with the weight w = f cos θi / p:
//! - uniform hemisphere, p = 1/(2π);
//! - cosine hemisphere, p = cos θi/π (Malley's method);
//! - the full NDF, p = D(m) cos θm / (4 |wo·m|) (Walter et al. 2007 eqs. 28, 35, 29);
//! - visible normals, p = D_wo(m) / (4 |wo·m|) (Heitz 2018 for GGX, Jakob 2014 for Beckmann;
//!   Blinn–Phong has none in the crate and is left out).
//!
//! The variance is the sample variance of w over N independent samples (f64); the time per
//! sample covers drawing the direction, evaluating f and forming w, single thread (minimum of
//! a few passes).

use crate::figure::{
    Csv, DrawResult, Field, Figure, de, frame, legend, log_log, series_colour,
};
use crate::measure::{avg, dir_from_mu, log_space, square_to_uniform_hemisphere, stratified};
use glam::{Vec2, Vec3};
use plotters::coord::Shift;
use plotters::prelude::*;
use specula_brdf::Bxdf;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::material::{BsdfKind, MaterialDesc};
use specula_brdf::microfacet::{DistributionKind, SamplingMode};
use specula_brdf::sampling::square_to_cosine_hemisphere;
use std::f32::consts::PI;
use std::time::Instant;

/// The samplers compared.
pub const SAMPLERS: [&str; 4] = ["uniform", "cosine", "full NDF", "visible normals"];
/// The distributions compared.
pub const DISTRIBUTIONS: [(&str, DistributionKind); 3] = [
    ("GGX", DistributionKind::Ggx),
    ("Beckmann", DistributionKind::Beckmann),
    ("Blinn–Phong", DistributionKind::Blinn),
];
/// cos θo of the estimate.
pub const MU_O: f64 = 0.5;

/// One measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub distribution: &'static str,
    pub sampler: &'static str,
    pub alpha: f64,
    pub mean: f64,
    pub variance: f64,
    pub ns_per_sample: f64,
    /// The estimate agrees with the best NDF-based sampler's within 4 standard errors. A
    /// sampler that never hits a sharp lobe reports a tiny mean and a tiny sample variance:
    /// its "efficiency" would be meaningless, so such points are flagged and not drawn.
    pub reliable: bool,
}

impl Point {
    /// 1 / (variance × seconds per sample).
    pub fn efficiency(&self) -> f64 {
        1.0 / (self.variance * self.ns_per_sample * 1e-9)
    }
}

/// How much to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub alphas: usize,
    /// Samples per estimate: `strata²`. The variance pass draws them independently (the
    /// per-sample variance of a one-sample estimator); the timing pass reuses a stratified set.
    pub strata: usize,
    pub reps: usize,
}

fn weight(sampler: usize, lobe: &specula_brdf::Bsdf, wo: Vec3, uc: f32, u: Vec2) -> f64 {
    match sampler {
        0 => {
            let wi = square_to_uniform_hemisphere(u);
            avg(lobe.eval(wo, wi)) * f64::from(wi.z) * 2.0 * f64::from(PI)
        }
        1 => {
            let wi = square_to_cosine_hemisphere(u);
            avg(lobe.eval(wo, wi)) * f64::from(PI)
        }
        _ => lobe.sample(wo, uc, u).map_or(0.0, |s| avg(s.weight)),
    }
}

/// Measures every (distribution, sampler, α).
pub fn measure(s: &Settings) -> Vec<Point> {
    let wo = dir_from_mu(MU_O);
    let mut out = Vec::new();
    for &(dname, kind) in &DISTRIBUTIONS {
        for alpha in log_space(0.01, 1.0, s.alphas) {
            for (si, &sname) in SAMPLERS.iter().enumerate() {
                if kind == DistributionKind::Blinn && si == 3 {
                    continue;
                }
                let desc = MaterialDesc {
                    bsdf: BsdfKind::Conductor,
                    distribution: kind,
                    alpha: [alpha as f32; 2],
                    fresnel: FresnelMode::None,
                    sampling: if si == 2 {
                        SamplingMode::Full
                    } else {
                        SamplingMode::Visible
                    },
                    ..MaterialDesc::default()
                };
                let lobe = desc.build();
                // Variance from independent uniform points (xorshift64*, fixed seed).
                let pts = stratified(s.strata, 1000 + si as u64);
                let mut rng = 0x853c_49e6_748f_ea9b_u64 ^ (si as u64 + 1);
                let mut next = move || {
                    rng ^= rng >> 12;
                    rng ^= rng << 25;
                    rng ^= rng >> 27;
                    (rng.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
                };
                let (mut m1, mut m2) = (0.0, 0.0);
                let n = pts.len();
                for _ in 0..n {
                    let w = weight(si, &lobe, wo, next(), Vec2::new(next(), next()));
                    m1 += w;
                    m2 += w * w;
                }
                let mean = m1 / n as f64;
                let variance =
                    ((m2 / n as f64 - mean * mean) * n as f64 / (n as f64 - 1.0)).max(0.0);
                let mut best = f64::INFINITY;
                for _ in 0..s.reps.max(1) {
                    let t = Instant::now();
                    for (uc, u) in &pts {
                        std::hint::black_box(weight(si, &lobe, wo, *uc, std::hint::black_box(*u)));
                    }
                    best = best.min(t.elapsed().as_secs_f64());
                }
                out.push(Point {
                    distribution: dname,
                    sampler: sname,
                    alpha,
                    mean,
                    variance,
                    ns_per_sample: best * 1e9 / n as f64,
                    reliable: true,
                });
            }
            flag_unreliable(&mut out, dname, alpha, s.strata * s.strata);
        }
    }
    out
}

/// Marks the points of (distribution, α) whose mean is off the lowest-variance NDF-based
/// estimate (full NDF or visible normals: they always reach the lobe) by more than 4 combined
/// standard errors √(var_a/N + var_b/N).
fn flag_unreliable(points: &mut [Point], dname: &str, alpha: f64, n: usize) {
    let group = |p: &Point| p.distribution == dname && p.alpha == alpha;
    let Some(best) = points
        .iter()
        .filter(|p| {
            group(p) && p.mean > 0.0 && (p.sampler == SAMPLERS[2] || p.sampler == SAMPLERS[3])
        })
        .min_by(|a, b| a.variance.total_cmp(&b.variance))
        .cloned()
    else {
        return;
    };
    for p in points.iter_mut().filter(|p| group(p)) {
        let se = ((p.variance + best.variance) / n as f64).sqrt();
        p.reliable = (p.mean - best.mean).abs() <= 4.0 * se + 1e-6;
    }
}

/// The CSV of [`measure`]'s result.
pub fn csv(points: &[Point]) -> Csv {
    let mut t = Csv::new(&[
        "distribution",
        "sampler",
        "alpha",
        "albedo_estimate",
        "variance",
        "ns_per_sample",
        "efficiency_per_s",
        "reliable",
    ]);
    for p in points {
        t.row(&[
            Field::S(p.distribution.into()),
            Field::S(p.sampler.into()),
            Field::F(p.alpha),
            Field::F(p.mean),
            Field::F(p.variance),
            Field::F(p.ns_per_sample),
            Field::F(p.efficiency()),
            Field::U(u64::from(p.reliable)),
        ]);
    }
    t
}

/// Efficiency (top row) and variance (bottom row) against α, one column per distribution.
pub struct SamplerFigure<'a> {
    pub points: &'a [Point],
    pub foot: String,
    pub subtitle: String,
}

impl Figure for SamplerFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1500, 52 + 22 + 2 * 400)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = frame(
            root,
            "Samplers: efficiency 1/(variance × time) and variance of a directional-albedo estimate",
            &self.subtitle,
            &self.foot,
        )?;
        let areas = body.split_evenly((2, 3));
        for (col, &(dname, _)) in DISTRIBUTIONS.iter().enumerate() {
            for row in 0..2 {
                let pts: Vec<&Point> = self
                    .points
                    .iter()
                    .filter(|p| p.distribution == dname && p.variance > 0.0 && p.reliable)
                    .collect();
                draw_panel(&areas[row * 3 + col], dname, &pts, row == 0)?;
            }
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    dname: &str,
    pts: &[&Point],
    efficiency: bool,
) -> DrawResult {
    let y = |p: &Point| {
        if efficiency {
            p.efficiency()
        } else {
            p.variance
        }
    };
    let ymin = pts.iter().map(|p| y(p)).fold(f64::INFINITY, f64::min) / 2.0;
    let ymax = pts.iter().map(|p| y(p)).fold(0.0, f64::max) * 2.0;
    if pts.is_empty() || !(ymin > 0.0 && ymax > ymin) {
        return crate::figure::text_panel(
            area,
            &format!("{dname}: no sampler with non-zero variance"),
        );
    }
    let xmin = pts.iter().map(|p| p.alpha).fold(f64::INFINITY, f64::min);
    let xmax = pts.iter().map(|p| p.alpha).fold(0.0, f64::max);
    let mut chart = log_log(
        area,
        &if efficiency {
            format!("{dname}: efficiency")
        } else {
            format!("{dname}: variance of the weight")
        },
        (xmin / 1.1)..(xmax * 1.1),
        ymin..ymax,
        (
            "α (log)",
            if efficiency {
                "1 / (variance × s per sample)"
            } else {
                "variance per sample"
            },
        ),
        (&|v| format!("{v:.2}"), &|v| format!("{v:.0e}")),
    )?;
    for (i, &sname) in SAMPLERS.iter().enumerate() {
        let line: Vec<(f64, f64)> = pts
            .iter()
            .filter(|p| p.sampler == sname)
            .map(|p| (p.alpha, y(p)))
            .collect();
        if line.is_empty() {
            continue;
        }
        let c = series_colour(i);
        // The label carries the mean time per sample (a property of the sampler).
        let ns: Vec<f64> = pts
            .iter()
            .filter(|p| p.sampler == sname)
            .map(|p| p.ns_per_sample)
            .collect();
        let mean_ns = ns.iter().sum::<f64>() / ns.len() as f64;
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))
            .map_err(de)?
            .label(format!("{sname} ({mean_ns:.0} ns/sample)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
        chart
            .draw_series(line.iter().map(|&p| Circle::new(p, 3, c.filled())))
            .map_err(de)?;
    }
    legend(
        &mut chart,
        if efficiency {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperLeft
        },
    )?;
    Ok(())
}
