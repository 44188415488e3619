//! Linearly transformed cosines (Heitz, Dupuy, Hill & Neubelt 2016, "Real-Time Polygonal-Light
//! Shading with Linearly Transformed Cosines"), fitted by this project from `specula-brdf`'s own
//! microfacet lobes; the rasterizer's glossy area lights (`shaders/raster/ltc.wgsl`).
//!
//! **The distribution** (paper §3, eqs. 1–3). A clamped cosine D_o(ω_o) = max(ω_o.z, 0)/π
//! transformed by a 3 × 3 matrix M has the density
//!
//! ```text
//! D(ω) = D_o(M⁻¹ω / |M⁻¹ω|) · |det M⁻¹| / |M⁻¹ω|³,
//! ```
//!
//! and its integral over a polygon P is the clamped-cosine integral of the polygon M⁻¹P, which
//! Lambert's formula gives in closed form after clipping M⁻¹P to the horizon (paper §4):
//! ∫_P D = (1/2π) |Σ_edges θ_e (ẑ · ĉ_e)|.
//!
//! **What is fitted.** For an isotropic lobe seen from ωo = (sin θo, 0, cos θo) the BRDF is even
//! in y, and so is M⁻¹ (paper §5.1):
//!
//! ```text
//!        | a  0  b |
//! M⁻¹ =  | 0  1  0 |      (normalised by its m₁₁, which scale does not change: D is
//!        | c  0  d |       invariant under M⁻¹ → kM⁻¹)
//! ```
//!
//! so four free parameters (a, b, c, d) per cell. The fitted target is the normalised lobe
//! f cos θi / E(μo) at F = 1 and Smith height-correlated masking,
//! f = D(m) G₂(ωo, ωi) / (4 cos θo cos θi), E(μo) = ∫ f cos θi dωi; the magnitude with Fresnel
//! and the masking mode is applied at shading time from the tables that already hold it (the DFG
//! table's F0·A + B, a material's own reflection albedo, see `reflection_albedo`), so each
//! albedo has one definition. The other maskings and Blinn–Phong read these shapes (Blinn–Phong
//! the Beckmann one): they change the magnitude far more than the shape.
//!
//! **Error** (Heitz's fitLTC `computeError`): with 24 × 24 stratified samples drawn from the lobe
//! (Smith visible normals, Heitz 2018) and as many from the LTC, combined by the balance
//! heuristic,
//!
//! ```text
//! ε(a, b, c, d) = ∫ |f cos θi − E · D(ωi)|³ dωi,
//! ```
//!
//! minimised by Nelder–Mead (Nelder & Mead 1965; Heitz's fitter does the same) from the
//! neighbouring cell's solution. E is estimated with the same lobe samples
//! (mean of G₂/G₁(ωo), the weight of Smith-VNDF sampling).
//!
//! **Grid** (as Heitz's table): x = √α ∈ [0, 1] (α = max(x², [`LTC_MIN_ALPHA`])) by
//! y = √(1 − cos θo) ∈ [0, 1] (θo ≤ 1.57), [`LTC_SIZE`]² nodes per distribution; bilinear
//! between nodes ([`LtcTable::lookup`], the shader's rule). Fitted per column y from α = 1 down
//! to the smallest α, each cell starting from its larger-α neighbour.
//!
//! The committed table is `ltc_table.rs`, written by
//! `cargo run --release -p specula-lighting --example ltc_fit` (≈ minutes; never at startup);
//! a test refits cells and checks they match.

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use specula_brdf::frame::reflect;
use specula_brdf::masking::{Masking, g2};
use specula_brdf::microfacet::{DistributionKind, Microfacet};
use specula_brdf::sampling::square_to_cosine_hemisphere;

/// Nodes per axis of one distribution's table.
pub const LTC_SIZE: usize = 32;
/// Smallest fitted α (the x = 0 row; below it the lobe is a mirror for any light the raster sees).
pub const LTC_MIN_ALPHA: f32 = 1e-3;
/// Largest fitted θo (radians): cos θo stays ≥ 8·10⁻⁴.
pub const LTC_MAX_THETA: f32 = 1.57;
/// Stratified samples per axis and per technique in the fit's error.
pub const FIT_SAMPLES: usize = 24;
/// The fitted distributions, in table order (layer 0 Beckmann, 1 GGX).
pub const LTC_DISTRIBUTIONS: [DistributionKind; 2] =
    [DistributionKind::Beckmann, DistributionKind::Ggx];

/// M⁻¹ of one cell as (a, b, c, d) (layout at the top).
pub type LtcParams = [f32; 4];

/// α of row i (x = i / (N − 1), α = max(x², LTC_MIN_ALPHA)).
pub fn node_alpha(i: usize) -> f32 {
    let x = i as f32 / (LTC_SIZE - 1) as f32;
    (x * x).max(LTC_MIN_ALPHA)
}

/// cos θo of column j (y = j / (N − 1), cos θo = 1 − y², θo ≤ [`LTC_MAX_THETA`]).
pub fn node_mu(j: usize) -> f32 {
    let y = j as f32 / (LTC_SIZE - 1) as f32;
    (1.0 - y * y).max(LTC_MAX_THETA.cos())
}

/// Table layer of a distribution (Blinn–Phong reads Beckmann's).
pub fn layer(kind: DistributionKind) -> usize {
    match kind {
        DistributionKind::Ggx => 1,
        DistributionKind::Beckmann | DistributionKind::Blinn => 0,
    }
}

/// A linearly transformed cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ltc {
    pub p: LtcParams,
}

impl Ltc {
    /// det M⁻¹ = a d − b c.
    pub fn det_inv(&self) -> f32 {
        let [a, b, c, d] = self.p;
        a * d - b * c
    }

    /// M⁻¹ ω.
    pub fn to_cosine(&self, w: Vec3) -> Vec3 {
        let [a, b, c, d] = self.p;
        Vec3::new(a * w.x + b * w.z, w.y, c * w.x + d * w.z)
    }

    /// M ω_o (M⁻¹ inverted: its xz block [[a, b], [c, d]] and 1 on y).
    pub fn from_cosine(&self, wo: Vec3) -> Vec3 {
        let [a, b, c, d] = self.p;
        let det = self.det_inv();
        Vec3::new(
            (d * wo.x - b * wo.z) / det,
            wo.y,
            (-c * wo.x + a * wo.z) / det,
        )
    }

    /// The density D(ω) (formula at the top; 0 below the transformed horizon).
    pub fn eval(&self, w: Vec3) -> f32 {
        let v = self.to_cosine(w);
        let l2 = v.length_squared();
        if v.z <= 0.0 || l2 <= 0.0 {
            return 0.0;
        }
        let l = l2.sqrt();
        let det = self.det_inv().abs();
        (v.z / l) * std::f32::consts::FRAC_1_PI * det / (l2 * l)
    }

    /// A direction distributed as D: a cosine sample mapped by M.
    pub fn sample(&self, u: Vec2) -> Vec3 {
        self.from_cosine(square_to_cosine_hemisphere(u))
            .normalize_or_zero()
    }

    /// True when M⁻¹ is invertible with a positive determinant and finite entries.
    pub fn valid(&self) -> bool {
        let det = self.det_inv();
        self.p.iter().all(|x| x.is_finite()) && det > 1e-12 && det.is_finite()
    }
}

/// The lobe being fitted: f cos θi at F = 1, Smith height-correlated masking, ωo in the xz plane.
struct Lobe {
    mf: Microfacet,
    wo: Vec3,
    /// E(μo), estimated with the lobe samples.
    energy: f64,
    /// The lobe's stratified samples with (f cos θi, pdf).
    samples: Vec<(Vec3, f32, f32)>,
}

impl Lobe {
    fn new(kind: DistributionKind, alpha: f32, mu: f32) -> Self {
        let mf = Microfacet::new(kind, alpha, alpha);
        let wo = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
        let mut lobe = Self {
            mf,
            wo,
            energy: 0.0,
            samples: Vec::with_capacity(FIT_SAMPLES * FIT_SAMPLES),
        };
        let mut sum = 0.0_f64;
        for u in strata() {
            let m = mf.sample_visible(wo, u);
            let wi = reflect(wo, m);
            if wo.dot(m) <= 0.0 || wi.z <= 0.0 {
                continue;
            }
            let (f, pdf) = lobe.eval(wi);
            if pdf > 0.0 && f.is_finite() {
                sum += (f / pdf) as f64;
                lobe.samples.push((wi, f, pdf));
            }
        }
        lobe.energy = sum / (FIT_SAMPLES * FIT_SAMPLES) as f64;
        lobe
    }

    /// (f cos θi, pdf of Smith-VNDF reflection sampling): D G₂ / (4 μo) and G₁(ωo) D / (4 μo).
    fn eval(&self, wi: Vec3) -> (f32, f32) {
        if wi.z <= 0.0 {
            return (0.0, 0.0);
        }
        let h = self.wo + wi;
        if h.length_squared() <= 0.0 {
            return (0.0, 0.0);
        }
        let m = h.normalize();
        let d = self.mf.d(m);
        let mu = self.wo.z;
        let g = g2(&self.mf, Masking::SmithCorrelated, self.wo, wi, m);
        (d * g / (4.0 * mu), self.mf.g1(self.wo) * d / (4.0 * mu))
    }

    /// ∫ |f cos θi − E D|^k dωi by the two sample sets and the balance heuristic
    /// (k = 3 for the fit's ε; k = 1 for the reported L1 error).
    fn error(&self, ltc: &Ltc, k: i32) -> f64 {
        if !ltc.valid() {
            return f64::INFINITY;
        }
        let e = self.energy;
        let mut sum = 0.0_f64;
        for u in strata() {
            let wi = ltc.sample(u);
            let d = ltc.eval(wi) as f64;
            if d > 0.0 {
                let (f, pdf) = self.eval(wi);
                sum += (f as f64 - e * d).abs().powi(k) / (d + pdf as f64);
            }
        }
        for &(wi, f, pdf) in &self.samples {
            let d = ltc.eval(wi) as f64;
            sum += (f as f64 - e * d).abs().powi(k) / (d + pdf as f64);
        }
        sum / (FIT_SAMPLES * FIT_SAMPLES) as f64
    }
}

fn strata() -> impl Iterator<Item = Vec2> {
    (0..FIT_SAMPLES * FIT_SAMPLES).map(|s| {
        let (i, j) = (s % FIT_SAMPLES, s / FIT_SAMPLES);
        Vec2::new(
            (i as f32 + 0.5) / FIT_SAMPLES as f32,
            (j as f32 + 0.5) / FIT_SAMPLES as f32,
        )
    })
}

/// Nelder–Mead minimisation of `f` over R⁴ from `start` (standard coefficients: reflection 1,
/// expansion 2, contraction ½, shrink ½), steps `step` per coordinate; stops after `max_iter`
/// iterations or when the simplex's values agree to `tol` relative.
pub fn nelder_mead(
    f: impl Fn(&[f64; 4]) -> f64,
    start: [f64; 4],
    step: [f64; 4],
    max_iter: usize,
    tol: f64,
) -> ([f64; 4], f64) {
    let mut pts: Vec<[f64; 4]> = vec![start; 5];
    for i in 0..4 {
        pts[i + 1][i] += step[i];
    }
    let mut vals: Vec<f64> = pts.iter().map(&f).collect();
    for _ in 0..max_iter {
        let mut order: Vec<usize> = (0..5).collect();
        order.sort_by(|&x, &y| vals[x].total_cmp(&vals[y]));
        pts = order.iter().map(|&i| pts[i]).collect();
        vals = order.iter().map(|&i| vals[i]).collect();
        let (best, worst) = (vals[0], vals[4]);
        if (worst - best).abs() <= tol * (best.abs() + worst.abs()).max(1e-300) {
            break;
        }
        let mut centroid = [0.0; 4];
        for p in &pts[..4] {
            for k in 0..4 {
                centroid[k] += p[k] / 4.0;
            }
        }
        let along = |t: f64| {
            let mut q = [0.0; 4];
            for k in 0..4 {
                q[k] = centroid[k] + t * (pts[4][k] - centroid[k]);
            }
            q
        };
        let r = along(-1.0);
        let fr = f(&r);
        if fr < vals[0] {
            let e = along(-2.0);
            let fe = f(&e);
            (pts[4], vals[4]) = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < vals[3] {
            (pts[4], vals[4]) = (r, fr);
        } else {
            let c = if fr < vals[4] {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&c);
            if fc < vals[4].min(fr) {
                (pts[4], vals[4]) = (c, fc);
            } else {
                let best = pts[0];
                for (p, v) in pts.iter_mut().zip(vals.iter_mut()).skip(1) {
                    for (x, b) in p.iter_mut().zip(best) {
                        *x = b + 0.5 * (*x - b);
                    }
                    *v = f(p);
                }
            }
        }
    }
    let best = (0..5)
        .min_by(|&x, &y| vals[x].total_cmp(&vals[y]))
        .unwrap_or(0);
    (pts[best], vals[best])
}

/// One fitted cell: M⁻¹, the fit's ε and the L1 error ∫|f cos θi − E D| / E (0: exact; 2: disjoint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellFit {
    pub params: LtcParams,
    pub error: f64,
    pub l1: f64,
}

/// Fits the cell (α, μ) of `kind` from the starting M⁻¹ `start`.
pub fn fit_cell(kind: DistributionKind, alpha: f32, mu: f32, start: LtcParams) -> CellFit {
    let lobe = Lobe::new(kind, alpha, mu);
    let to_ltc = |p: &[f64; 4]| Ltc {
        p: [p[0] as f32, p[1] as f32, p[2] as f32, p[3] as f32],
    };
    let s: [f64; 4] = start.map(f64::from);
    let scale = s[0].abs().max(s[3].abs());
    let step = s.map(|x| 0.1 * x.abs().max(0.05 * scale));
    let mut best = (s, lobe.error(&to_ltc(&s), 3));
    // Two restarts from the optimum (Nelder–Mead can stall on a flat simplex).
    for _ in 0..3 {
        let st = best.0;
        let scale = st[0].abs().max(st[3].abs());
        let step = if best.0 == s {
            step
        } else {
            st.map(|x| 0.05 * x.abs().max(0.05 * scale))
        };
        let r = nelder_mead(|p| lobe.error(&to_ltc(p), 3), st, step, 200, 1e-7);
        if r.1 <= best.1 {
            best = r;
        }
    }
    let ltc = to_ltc(&best.0);
    CellFit {
        params: ltc.p,
        error: best.1,
        l1: lobe.error(&ltc, 1) / lobe.energy.max(1e-30),
    }
}

/// The identity M⁻¹ (a cosine lobe): the start of the α = 1, θo = 0 cell.
pub const IDENTITY: LtcParams = [1.0, 0.0, 0.0, 1.0];

/// Fits a whole table of `kind`: row α = 1 along θo first (each cell from its left
/// neighbour), then every column from α = 1 down (rayon over columns). Returns the cells
/// indexed `i * LTC_SIZE + j` (i the α row, j the θo column).
pub fn fit_table(kind: DistributionKind) -> Vec<CellFit> {
    let top = LTC_SIZE - 1;
    let mut first_row = Vec::with_capacity(LTC_SIZE);
    let mut start = IDENTITY;
    for j in 0..LTC_SIZE {
        let c = fit_cell(kind, node_alpha(top), node_mu(j), start);
        start = c.params;
        first_row.push(c);
    }
    let columns: Vec<Vec<CellFit>> = (0..LTC_SIZE)
        .into_par_iter()
        .map(|j| {
            let mut col = vec![first_row[j]; LTC_SIZE];
            for i in (0..top).rev() {
                col[i] = fit_cell(kind, node_alpha(i), node_mu(j), col[i + 1].params);
            }
            col
        })
        .collect();
    let mut cells = Vec::with_capacity(LTC_SIZE * LTC_SIZE);
    for i in 0..LTC_SIZE {
        for col in &columns {
            cells.push(col[i]);
        }
    }
    cells
}

/// One distribution's committed table.
#[derive(Clone, Copy, Debug)]
pub struct LtcTable {
    pub kind: DistributionKind,
    pub params: &'static [LtcParams; LTC_SIZE * LTC_SIZE],
}

impl LtcTable {
    /// The committed table of `kind` (Blinn–Phong: Beckmann's).
    pub fn committed(kind: DistributionKind) -> Self {
        Self {
            kind,
            params: &crate::ltc_table::LTC_PARAMS[layer(kind)],
        }
    }

    /// M⁻¹ at (α, μ) by bilinear interpolation in (√α, √(1 − μ)), the shader's rule.
    pub fn lookup(&self, alpha: f32, mu: f32) -> Ltc {
        let n = (LTC_SIZE - 1) as f32;
        let fx = alpha.clamp(0.0, 1.0).sqrt() * n;
        let fy = (1.0 - mu.clamp(0.0, 1.0)).sqrt() * n;
        let (i, j) = (
            (fx as usize).min(LTC_SIZE - 2),
            (fy as usize).min(LTC_SIZE - 2),
        );
        let (tx, ty) = (fx - i as f32, fy - j as f32);
        let at = |i: usize, j: usize| self.params[i * LTC_SIZE + j];
        let mut p = [0.0; 4];
        for (k, o) in p.iter_mut().enumerate() {
            let lo = at(i, j)[k] * (1.0 - ty) + at(i, j + 1)[k] * ty;
            let hi = at(i + 1, j)[k] * (1.0 - ty) + at(i + 1, j + 1)[k] * ty;
            *o = lo * (1.0 - tx) + hi * tx;
        }
        Ltc { p }
    }
}

/// Every committed table, flattened for the GPU: layer-major, then `i * LTC_SIZE + j`.
pub fn gpu_table() -> Vec<[f32; 4]> {
    crate::ltc_table::LTC_PARAMS
        .iter()
        .flat_map(|t| t.iter().copied())
        .collect()
}

/// The source text of `ltc_table.rs` for fitted tables (one per [`LTC_DISTRIBUTIONS`] entry).
pub fn table_source(tables: &[Vec<CellFit>]) -> String {
    let mut s = String::new();
    s.push_str(
        "//! Fitted LTC tables (M⁻¹ = (a, b, c, d), layout and fit in `ltc.rs`). GENERATED by\n\
         //! `cargo run --release -p specula-lighting --example ltc_fit`; do not edit.\n\n",
    );
    s.push_str(&format!(
        "/// `LTC_PARAMS[layer][i * {n} + j]`: layer 0 Beckmann, 1 GGX; row i = √α, column j = √(1 − μ).\n\
         #[rustfmt::skip]\n\
         pub static LTC_PARAMS: [[[f32; 4]; {n} * {n}]; {l}] = [\n",
        n = LTC_SIZE,
        l = tables.len()
    ));
    for t in tables {
        s.push_str("    [\n");
        for c in t {
            let [a, b, cc, d] = c.params;
            s.push_str(&format!("        [{a:?}, {b:?}, {cc:?}, {d:?}],\n"));
        }
        s.push_str("    ],\n");
    }
    s.push_str("];\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The LTC is a density: ∫ D dω = 1 (M⁻¹ maps the sphere onto itself; Heitz 2016 eq. 2).
    /// Midpoint rule on a 256 × 512 (θ, φ) grid of the sphere for a strongly sheared M⁻¹; its
    /// error for this smooth integrand is far below the 2·10⁻³ allowed.
    #[test]
    fn ltc_integrates_to_one() {
        let ltc = Ltc {
            p: [0.4, -0.3, 0.1, 0.25],
        };
        let (nt, np) = (256, 512);
        let mut sum = 0.0_f64;
        for i in 0..nt {
            let t = (i as f64 + 0.5) / nt as f64 * PI;
            for j in 0..np {
                let p = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                let w = Vec3::new(
                    (t.sin() * p.cos()) as f32,
                    (t.sin() * p.sin()) as f32,
                    t.cos() as f32,
                );
                sum += ltc.eval(w) as f64 * t.sin() * (PI / nt as f64) * (2.0 * PI / np as f64);
            }
        }
        assert!((sum - 1.0).abs() < 2e-3, "{sum}");
    }

    /// Cells refitted from their committed larger-α neighbour (the chain the generator runs)
    /// reproduce the committed cell: its fit error ε within 2 % (the same deterministic
    /// Nelder–Mead; only f32 libm rounding could perturb its path) and its L1 error within
    /// 0.01 absolute.
    #[test]
    fn refit_matches_committed_table() {
        for kind in LTC_DISTRIBUTIONS {
            let table = LtcTable::committed(kind);
            for (i, j) in [(3, 5), (10, 20), (20, 28)] {
                let start = table.params[(i + 1) * LTC_SIZE + j];
                let refit = fit_cell(kind, node_alpha(i), node_mu(j), start);
                let lobe = Lobe::new(kind, node_alpha(i), node_mu(j));
                let committed = Ltc {
                    p: table.params[i * LTC_SIZE + j],
                };
                let e = lobe.error(&committed, 3);
                let l1 = lobe.error(&committed, 1) / lobe.energy;
                assert!(
                    (refit.error - e).abs() <= 0.02 * e.max(refit.error),
                    "{kind:?} ({i}, {j}): refit ε {} committed {e}",
                    refit.error
                );
                assert!(
                    (refit.l1 - l1).abs() <= 0.01,
                    "{kind:?} ({i}, {j}): refit L1 {} committed {l1}",
                    refit.l1
                );
            }
        }
    }

    /// The committed table fits its lobes: the L1 distance ∫|f cos θi / E − D| dωi between the
    /// normalised lobe and the LTC (0 exact, 2 disjoint), at every node, stays below the worst
    /// value the generator measured (rounded up by 0.01; `L1_BOUNDS`), over the whole table and
    /// where the view is within 60° of the normal (μ ≥ 0.5), where most pixels are. It fails if
    /// a regenerated table or a changed lobe fits worse. (Not a rendering error: the rendered
    /// error is that of ∫ over a light, measured in docs/raster-accuracy.md.)
    #[test]
    fn committed_table_fits_the_lobes() {
        for (kind, (all_bound, front_bound)) in LTC_DISTRIBUTIONS.into_iter().zip(L1_BOUNDS) {
            let table = LtcTable::committed(kind);
            let (mut all, mut front): (f64, f64) = (0.0, 0.0);
            for i in 0..LTC_SIZE {
                for j in 0..LTC_SIZE {
                    let lobe = Lobe::new(kind, node_alpha(i), node_mu(j));
                    let ltc = Ltc {
                        p: table.params[i * LTC_SIZE + j],
                    };
                    let l1 = lobe.error(&ltc, 1) / lobe.energy;
                    all = all.max(l1);
                    if node_mu(j) >= 0.5 {
                        front = front.max(l1);
                    }
                }
            }
            println!("{kind:?}: worst node L1 {all:.4}, for μ ≥ 0.5 {front:.4}");
            assert!(
                all < all_bound && front < front_bound,
                "{kind:?}: worst node L1 {all}, μ ≥ 0.5: {front}"
            );
        }
    }

    /// Per distribution (Beckmann, GGX): (whole table, μ ≥ 0.5) L1 bounds.
    const L1_BOUNDS: [(f64, f64); 2] = [(0.665, 0.392), (0.945, 0.148)];
}
