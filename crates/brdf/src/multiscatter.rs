//! Multiple-scattering energy compensation (Kulla & Conty 2017, "Revisiting Physically Based
//! Shading at Imageworks", SIGGRAPH course, §"Energy compensation"; Turquin 2019). Twin:
//! `shaders/brdf/multiscatter.wgsl`.
//!
//! The single-scattering directional albedo with F = 1, E(μ) = ∫ f_ss(μ, ωi) cos θi dωi, and
//! its cosine-weighted average E_avg = 2∫₀¹ E(μ) μ dμ are computed here by integration (no
//! table is copied from elsewhere): a 32 × 32 table per (distribution, masking, Λ mode), each
//! entry a 32 × 32 estimate of [`lobe_albedo`].
//! Nodes are quadratic, μ = x² and α = 2y² on uniform x, y ∈ [0, 1], because E changes fastest
//! at grazing and at small α (a uniform μ grid missed the grazing drop by 3% at α = 0.05).
//! The compensation lobe is
//!
//! ```text
//! f_ms(wo, wi) = F_ms (1 − E(μo)) (1 − E(μi)) / (π (1 − E_avg)),
//! F_ms = F_avg² E_avg / (1 − F_avg (1 − E_avg)),  F_avg = 2∫₀¹ F(μ) μ dμ,
//! ```
//!
//! so that with F = 1 the albedo E(μo) + (1 − E(μo)) = 1 exactly for the tabulated E. E between
//! nodes is piecewise linear in x = √μ and y = √(α/2); E_avg is the exact integral of that
//! interpolant, so the white furnace closes up to the table's own error. Anisotropic widths use
//! α = √(αx αy).

use crate::frame::reflect;
use crate::lane::{Lane, floor_nonneg};
use crate::masking::{Masking, g2};
use crate::microfacet::{DistributionKind, LambdaMode, Microfacet};
use glam::{Vec2, Vec3};
use std::sync::OnceLock;

/// Number of μ nodes of an energy curve (node j at μ = (j/(N−1))²).
pub const ENERGY_NODES: usize = 32;
/// Number of α nodes of the global table (node i at α = ALPHA_TABLE_MAX·(i/(N−1))²).
pub const ALPHA_NODES: usize = 32;
/// Largest tabulated α; larger α use the last column.
pub const ALPHA_TABLE_MAX: f32 = 2.0;
/// μ at which node 0 is integrated (μ = 0 itself has zero projected area).
const MU_FLOOR: f32 = 1e-4;
/// Strata per axis of each albedo estimate.
const STRATA: usize = 32;

/// E(μ) at the μ nodes for one material, and E_avg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyCurve {
    pub e: [f32; ENERGY_NODES],
    pub e_avg: f32,
}

impl EnergyCurve {
    /// A lossless curve (E ≡ 1), used for smooth lobes.
    pub const ONE: Self = Self {
        e: [1.0; ENERGY_NODES],
        e_avg: 1.0,
    };

    /// Builds a curve from node values; E_avg is the exact integral of the interpolant.
    pub fn from_nodes(e: [f32; ENERGY_NODES]) -> Self {
        Self {
            e,
            e_avg: average_of_linear(&e),
        }
    }

    /// μ of node j.
    #[inline]
    pub fn node_mu(j: usize) -> f32 {
        let x = j as f32 / (ENERGY_NODES - 1) as f32;
        x * x
    }

    /// E(μ) by linear interpolation in √μ between nodes (μ clamped to [0, 1], NaN to 0).
    #[inline]
    pub fn eval(&self, mu: f32) -> f32 {
        self.eval_lanes(mu)
    }

    /// [`Self::eval`] on lanes (the one definition): x = √μ · (N − 1), i = min(⌊x⌋, N − 2),
    /// E = e\[i\] (1 − t) + e\[i + 1\] t with t = x − i.
    #[inline(always)]
    pub fn eval_lanes<L: Lane>(&self, mu: L) -> L {
        let x = mu.clamp(0.0, 1.0).sqrt() * L::splat((ENERGY_NODES - 1) as f32);
        let i = floor_nonneg(x).min(L::splat((ENERGY_NODES - 2) as f32));
        let t = x - i;
        let e0 = i.lookup(&self.e);
        let e1 = (i + L::splat(1.0)).lookup(&self.e);
        e0 * (L::splat(1.0) - t) + e1 * t
    }
}

/// 2∫₀¹ E(μ) μ dμ of the interpolant, piecewise linear in x = √μ (so 2μ dμ = 4x³ dx), in f64.
fn average_of_linear(e: &[f32; ENERGY_NODES]) -> f32 {
    let h = 1.0 / (ENERGY_NODES - 1) as f64;
    let mut s = 0.0_f64;
    for j in 0..ENERGY_NODES - 1 {
        let (x0, x1) = (j as f64 * h, (j + 1) as f64 * h);
        let (e0, e1) = (e[j] as f64, e[j + 1] as f64);
        let slope = (e1 - e0) / h;
        // ∫ (e0 + slope (x − x0)) 4x³ dx over [x0, x1]
        let p4 = x1.powi(4) - x0.powi(4);
        s += e0 * p4 + slope * (0.8 * (x1.powi(5) - x0.powi(5)) - x0 * p4);
    }
    s as f32
}

/// Single-scattering albedo E(μ) = ∫ F(wo·m) D G / (4 cos θo cos θi) cos θi dωi of a
/// microfacet reflection lobe at μ = cos θo.
///
/// The estimator is chosen so that its weights stay bounded, on a 32 × 32 midpoint grid:
/// - Smith masking with GGX or Beckmann: Smith visible normals, weight F G2 / G1(wo) ≤ 1.
/// - otherwise (V-cavity masking, Blinn–Phong): the V-cavity distribution of visible normals
///   (Heitz & d'Eon 2014, §4: draw m from D(m) cos θm, then keep m or its mirror
///   m' = (−mx, −my, mz) in proportion to ⟨wo·m⟩ : ⟨wo·m'⟩), Rao–Blackwellised over the pair. Its
///   density is p(m) = 2 D(m) cos θm ⟨wo·m⟩ / (⟨wo·m⟩ + ⟨wo·m'⟩), so each candidate weighs
///   F G2 (⟨wo·m⟩ + ⟨wo·m'⟩) / (2 cos θo cos θm), ≤ 1 under V-cavity masking.
///
/// (Smith-VNDF weights under V-cavity masking have a heavy tail that left the grid 5% low at
/// μ = 10⁻³; the mirror sampler under GGX's heavy-tailed D was 5% low at α = 0.05, μ = 0.017.)
pub fn lobe_albedo(
    mf: &Microfacet,
    masking: Masking,
    fresnel: impl Fn(f32) -> f32,
    mu: f32,
) -> f32 {
    let mu = mu.max(MU_FLOOR);
    let wo = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let smith_vndf = masking != Masking::VCavity && mf.kind != DistributionKind::Blinn;
    let mut sum = 0.0_f64;
    for i in 0..STRATA {
        for j in 0..STRATA {
            let u = Vec2::new(
                (i as f32 + 0.5) / STRATA as f32,
                (j as f32 + 0.5) / STRATA as f32,
            );
            if smith_vndf {
                let m = mf.sample_visible(wo, u);
                let om = wo.dot(m);
                let wi = reflect(wo, m);
                if om > 0.0 && wi.z > 0.0 {
                    sum += (fresnel(om) * g2(mf, masking, wo, wi, m) / mf.g1(wo)) as f64;
                }
                continue;
            }
            let m = mf.sample_full(u);
            let mirror = Vec3::new(-m.x, -m.y, m.z);
            let (a, b) = (wo.dot(m).max(0.0), wo.dot(mirror).max(0.0));
            let total = a + b;
            if total <= 0.0 || m.z <= 0.0 {
                continue;
            }
            for (c, ac) in [(m, a), (mirror, b)] {
                if ac <= 0.0 {
                    continue;
                }
                let wi = reflect(wo, c);
                if wi.z <= 0.0 {
                    continue;
                }
                let w = fresnel(ac) * g2(mf, masking, wo, wi, c) * total / (2.0 * mu * c.z);
                sum += (ac / total * w) as f64;
            }
        }
    }
    (sum / (STRATA * STRATA) as f64) as f32
}

/// The global E(μ, α) table of one (distribution, masking, Λ mode), α-major.
pub struct EnergyTable {
    columns: Vec<EnergyCurve>,
}

impl EnergyTable {
    fn compute(kind: DistributionKind, masking: Masking, lambda: LambdaMode) -> Self {
        let columns = (0..ALPHA_NODES)
            .map(|i| {
                let y = i as f32 / (ALPHA_NODES - 1) as f32;
                let alpha = ALPHA_TABLE_MAX * y * y;
                let mf = Microfacet::new(kind, alpha, alpha).with_lambda(lambda);
                if mf.effectively_smooth() {
                    return EnergyCurve::ONE;
                }
                let mut e = [0.0; ENERGY_NODES];
                for (j, ej) in e.iter_mut().enumerate() {
                    *ej = lobe_albedo(&mf, masking, |_| 1.0, EnergyCurve::node_mu(j)).min(1.0);
                }
                EnergyCurve::from_nodes(e)
            })
            .collect();
        Self { columns }
    }

    /// The curve at width α: node columns interpolated linearly in y = √(α/2) (so evaluating
    /// it in μ is bilinear interpolation of the table, and its E_avg is the interpolated E_avg).
    pub fn curve(&self, alpha: f32) -> EnergyCurve {
        let x = (alpha / ALPHA_TABLE_MAX).clamp(0.0, 1.0).sqrt() * (ALPHA_NODES - 1) as f32;
        let i = (x as usize).min(ALPHA_NODES - 2);
        let t = x - i as f32;
        let (a, b) = (&self.columns[i], &self.columns[i + 1]);
        let mut e = [0.0; ENERGY_NODES];
        for (j, ej) in e.iter_mut().enumerate() {
            *ej = a.e[j] * (1.0 - t) + b.e[j] * t;
        }
        EnergyCurve {
            e,
            e_avg: a.e_avg * (1.0 - t) + b.e_avg * t,
        }
    }
}

/// The lazily computed table for a lobe configuration (computed once per process).
pub fn energy_table(
    kind: DistributionKind,
    masking: Masking,
    lambda: LambdaMode,
) -> &'static EnergyTable {
    static TABLES: [OnceLock<EnergyTable>; 18] = [const { OnceLock::new() }; 18];
    let k = match kind {
        DistributionKind::Beckmann => 0,
        DistributionKind::Ggx => 1,
        DistributionKind::Blinn => 2,
    };
    let m = match masking {
        Masking::SmithCorrelated => 0,
        Masking::SmithSeparable => 1,
        Masking::VCavity => 2,
    };
    let l = match lambda {
        LambdaMode::Exact => 0,
        LambdaMode::Walter => 1,
    };
    TABLES[(k * 3 + m) * 2 + l].get_or_init(|| EnergyTable::compute(kind, masking, lambda))
}

/// Kulla–Conty Fresnel colour of the multiple-scattering lobe from F_avg and E_avg.
#[inline]
pub fn f_ms(f_avg: Vec3, e_avg: f32) -> Vec3 {
    f_avg * f_avg * e_avg / (Vec3::ONE - f_avg * (1.0 - e_avg))
}

/// The compensation lobe value (cosine excluded) for μo, μi > 0.
#[inline]
pub fn multiscatter_eval(curve: &EnergyCurve, fms: Vec3, mu_o: f32, mu_i: f32) -> Vec3 {
    let denom = std::f32::consts::PI * (1.0 - curve.e_avg);
    if denom <= 0.0 {
        return Vec3::ZERO;
    }
    fms * ((1.0 - curve.eval(mu_o)) * (1.0 - curve.eval(mu_i)) / denom)
}

/// Cosine-weighted average 2∫₀¹ F(μ) μ dμ of a Fresnel function, 16-point Gauss–Legendre.
pub fn fresnel_average(f: impl Fn(f32) -> Vec3) -> Vec3 {
    let mut s = Vec3::ZERO;
    for (x, w) in crate::special::GL16_X
        .iter()
        .zip(crate::special::GL16_W.iter())
    {
        s += f(*x) * (2.0 * x * w);
    }
    s
}
