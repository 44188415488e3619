//! The split-sum DFG table (Karis 2013, "Real Shading in Unreal Engine 4", eqs. 4–8), integrated
//! from `specula-brdf`'s own microfacet lobes, one table per (distribution, masking).
//!
//! For a microfacet reflection lobe f = F(wo·m) D G / (4 cos θo cos θi) with Schlick's Fresnel
//! F(c) = F0 + (1 − F0)(1 − c)⁵ = F0 (1 − (1 − c)⁵) + (1 − c)⁵, the directional albedo splits as
//!
//! ```text
//! ∫ f cos θi dωi = F0 · A(μo, α) + B(μo, α),
//! A = ∫ f₁ (1 − (1 − wo·m)⁵) cos θi dωi,   B = ∫ f₁ (1 − wo·m)⁵ cos θi dωi,
//! ```
//!
//! with f₁ the lobe at F = 1. Their sum E = A + B is the single-scattering albedo at F = 1, the
//! quantity of the multiple-scattering compensation (Kulla & Conty 2017; Turquin 2019, eq. 5):
//! the energy a lobe misses is 1 − E, and a compensated conductor adds F_ms (1 − E(μo)).
//!
//! **Integration.** B is [`specula_brdf::multiscatter::lobe_albedo`] with the weight (1 − c)⁵
//! (the crate's bounded-weight estimator: Smith visible normals, or the V-cavity visible
//! normals for V-cavity masking and Blinn–Phong, 32 × 32 strata). E is the crate's own
//! multiscatter table (the same estimator and strata with F = 1), and A = E − B, so that A + B
//! equals the E the path tracer's compensated conductors use, to f32 rounding.
//!
//! **Grid.** The multiscatter grid: 32 × 32 nodes, μ = x², α = 2 y² on uniform x, y ∈ [0, 1]
//! (E changes fastest at grazing and small α). Between nodes the table is bilinear in (x, y),
//! which is exactly what a GPU texture sampler does when the texel centres are the nodes.
//! Λ is the exact Smith Λ (a material with Walter's Λ uses the same table).

use rayon::prelude::*;
use specula_brdf::masking::Masking;
use specula_brdf::microfacet::{DistributionKind, LambdaMode, Microfacet};
use specula_brdf::multiscatter::{
    ALPHA_NODES, ALPHA_TABLE_MAX, ENERGY_NODES, EnergyCurve, energy_table, lobe_albedo,
};
use std::sync::OnceLock;

/// μ nodes (x = √μ) of the table.
pub const MU_NODES: usize = ENERGY_NODES;
/// α nodes (y = √(α / α_max)) of the table.
pub const DFG_ALPHA_NODES: usize = ALPHA_NODES;
/// Largest tabulated α (larger α read the last column).
pub const DFG_ALPHA_MAX: f32 = ALPHA_TABLE_MAX;

/// One table: `ab[i * MU_NODES + j] = (A, B)` at α node i, μ node j.
#[derive(Clone, Debug, PartialEq)]
pub struct DfgTable {
    pub kind: DistributionKind,
    pub masking: Masking,
    pub ab: Vec<[f32; 2]>,
}

/// α of node i.
pub fn node_alpha(i: usize) -> f32 {
    let y = i as f32 / (DFG_ALPHA_NODES - 1) as f32;
    DFG_ALPHA_MAX * y * y
}

/// μ of node j.
pub fn node_mu(j: usize) -> f32 {
    EnergyCurve::node_mu(j)
}

impl DfgTable {
    /// Integrates the table (≈ 10⁶ lobe samples; rayon over α columns).
    pub fn compute(kind: DistributionKind, masking: Masking) -> Self {
        let energy = energy_table(kind, masking, LambdaMode::Exact);
        let columns: Vec<Vec<[f32; 2]>> = (0..DFG_ALPHA_NODES)
            .into_par_iter()
            .map(|i| {
                let alpha = node_alpha(i);
                let mf = Microfacet::new(kind, alpha, alpha);
                let e_col = energy.curve(alpha);
                (0..MU_NODES)
                    .map(|j| {
                        let mu = node_mu(j);
                        if mf.effectively_smooth() {
                            // A delta mirror: m = n, wo·m = μ, G = 1.
                            let s = (1.0 - mu.max(1e-4)).powi(5);
                            return [1.0 - s, s];
                        }
                        let b = lobe_albedo(&mf, masking, |c| (1.0 - c).powi(5), mu);
                        let e = e_col.e[j];
                        [(e - b).max(0.0), b.clamp(0.0, e.max(0.0))]
                    })
                    .collect()
            })
            .collect();
        Self {
            kind,
            masking,
            ab: columns.into_iter().flatten().collect(),
        }
    }

    /// (A, B) by bilinear interpolation in (√μ, √(α/α_max)), the GPU sampler's rule.
    pub fn lookup(&self, mu: f32, alpha: f32) -> [f32; 2] {
        let fx = mu.clamp(0.0, 1.0).sqrt() * (MU_NODES - 1) as f32;
        let fy = (alpha / DFG_ALPHA_MAX).clamp(0.0, 1.0).sqrt() * (DFG_ALPHA_NODES - 1) as f32;
        let (j, i) = (
            (fx as usize).min(MU_NODES - 2),
            (fy as usize).min(DFG_ALPHA_NODES - 2),
        );
        let (tx, ty) = (fx - j as f32, fy - i as f32);
        let at = |i: usize, j: usize| self.ab[i * MU_NODES + j];
        let mut out = [0.0; 2];
        for (k, o) in out.iter_mut().enumerate() {
            let top = at(i, j)[k] * (1.0 - tx) + at(i, j + 1)[k] * tx;
            let bot = at(i + 1, j)[k] * (1.0 - tx) + at(i + 1, j + 1)[k] * tx;
            *o = top * (1.0 - ty) + bot * ty;
        }
        out
    }

    /// Single-scattering albedo of the F = 1 lobe, E = A + B.
    pub fn energy(&self, mu: f32, alpha: f32) -> f32 {
        let [a, b] = self.lookup(mu, alpha);
        a + b
    }
}

/// Layer of the GPU texture array holding (distribution, masking): `3 · distribution + masking`
/// with the `gpu_layout` tags.
pub fn layer(kind: DistributionKind, masking: Masking) -> usize {
    let k = crate::DISTRIBUTIONS
        .iter()
        .position(|&d| d == kind)
        .unwrap_or(1);
    let m = crate::MASKINGS
        .iter()
        .position(|&x| x == masking)
        .unwrap_or(0);
    3 * k + m
}

/// The table of one configuration, integrated once per process.
pub fn dfg_table(kind: DistributionKind, masking: Masking) -> &'static DfgTable {
    static TABLES: [OnceLock<DfgTable>; 9] = [const { OnceLock::new() }; 9];
    TABLES[layer(kind, masking)].get_or_init(|| DfgTable::compute(kind, masking))
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_brdf::Bxdf;
    use specula_brdf::MaterialDesc;

    /// At α → 0 the lobe is a mirror: F0·A + B must be Schlick's F(μ) itself.
    #[test]
    fn smooth_limit_is_fresnel() {
        let t = dfg_table(DistributionKind::Ggx, Masking::SmithCorrelated);
        for &mu in &[0.05f32, 0.3, 0.7, 1.0] {
            for &f0 in &[0.04f32, 0.5, 0.95] {
                let [a, b] = t.lookup(mu, 0.0);
                let schlick = f0 + (1.0 - f0) * (1.0 - mu).powi(5);
                // The α = 0 column is the closed form; only f32 rounding remains, and the μ
                // interpolation between nodes (μ = 0.05, 0.3, 0.7 are off-node: the curve
                // (1 − x²)⁵ is smooth, so linear interpolation in x on a 1/31 grid errs by
                // ≤ h²/8 · max|f''| ≈ 1.3·10⁻⁴ · 20).
                assert!(
                    (f0 * a + b - schlick).abs() < 3e-3,
                    "μ {mu} F0 {f0}: {} vs {schlick}",
                    f0 * a + b
                );
            }
        }
    }

    /// A + B is the crate's own multiscatter E, and with F0 = 1 the table gives E ≤ 1; E falls
    /// with α at normal incidence (more energy lost to masking).
    #[test]
    fn sum_is_energy_and_bounded() {
        // One masking mode per distribution keeps the test short; each pair is the same code.
        for (kind, masking) in crate::DISTRIBUTIONS.into_iter().zip(crate::MASKINGS) {
            {
                let t = dfg_table(kind, masking);
                let e_tab = energy_table(kind, masking, LambdaMode::Exact);
                for i in 0..DFG_ALPHA_NODES {
                    let alpha = node_alpha(i);
                    for j in 0..MU_NODES {
                        let [a, b] = t.ab[i * MU_NODES + j];
                        assert!(
                            a >= 0.0 && b >= 0.0 && a + b <= 1.0 + 1e-6,
                            "{kind:?} {masking:?} {i} {j}: {a} {b}"
                        );
                        if i > 0 {
                            let e = e_tab.curve(alpha).e[j];
                            assert!(
                                (a + b - e).abs() < 1e-5,
                                "{kind:?} {masking:?}: {} vs {e}",
                                a + b
                            );
                        }
                    }
                }
                let e_lo = t.energy(1.0, 0.05);
                let e_hi = t.energy(1.0, 1.0);
                assert!(
                    e_hi < e_lo,
                    "{kind:?} {masking:?}: E(1, 1) {e_hi} ≥ E(1, 0.05) {e_lo}"
                );
            }
        }
    }

    /// F0·A + B against a direct Monte Carlo albedo of the crate's Schlick conductor (its own
    /// sampler): independent estimators of the same integral. 4096 samples of a weight
    /// bounded by 1 have a standard error ≤ 0.5/64 ≈ 0.008; the bound 0.03 is ~4 SE, plus
    /// the table's bilinear interpolation off the nodes.
    #[test]
    fn matches_schlick_conductor_albedo() {
        for (json, f0) in [
            (
                r#"{"bsdf":"conductor","fresnel":"schlick","reflectance":0.6,"alpha":0.3}"#,
                0.6f32,
            ),
            (
                r#"{"bsdf":"conductor","fresnel":"schlick","reflectance":0.9,"alpha":0.6,"distribution":"beckmann"}"#,
                0.9,
            ),
        ] {
            let desc = MaterialDesc::from_json_str(json).unwrap();
            let bsdf = desc.build();
            let mf = desc.microfacet();
            let t = dfg_table(mf.kind, Masking::SmithCorrelated);
            for &mu in &[0.2f32, 0.5, 0.9] {
                let wo = glam::Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
                let n = 64;
                let mut s = 0.0f64;
                for a in 0..n {
                    for b in 0..n {
                        let u = glam::Vec2::new(
                            (a as f32 + 0.5) / n as f32,
                            (b as f32 + 0.5) / n as f32,
                        );
                        if let Some(smp) = bsdf.sample(wo, 0.5, u) {
                            s += f64::from(smp.weight.x);
                        }
                    }
                }
                let mc = (s / f64::from(n * n)) as f32;
                let [a, b] = t.lookup(mu, mf.alpha_x);
                assert!(
                    (f0 * a + b - mc).abs() < 0.03,
                    "{json} μ {mu}: table {} vs MC {mc}",
                    f0 * a + b
                );
            }
        }
    }
}
