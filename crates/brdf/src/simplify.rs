//! Material simplification: the cheapest model whose error against the full one stays below a
//! tolerance, and the one error metric every comparison of two models uses (the approximation
//! chart of `specula chart` included).
//!
//! ## The error metric ([`approximation_error`])
//! A fixed quadrature over (θo, wi), accumulated in f64: 8 view directions μo,k = (k + ½)/8
//! (uniform in μo = cos θo), and for each an `n × n` jittered-stratified set ([`stratified`],
//! fixed seed 17 + k) of the defensive mixture p = ½ p_ref + ½ p_cos — the reference's own
//! sampler keeps the estimate good at small α, the cosine half covers the approximant's tails
//! (for a transmitting reference the cosine half is split over both hemispheres: ¼ |cos θi|/π
//! each side). Then
//! - relative L2 of f·cos: √(Σₖ ∫ Σ_c (f_a − f_r)² cos²θi dωi / Σₖ ∫ Σ_c f_r² cos²θi dωi);
//!   delta lobes (smooth interfaces) have no L2 norm, so their part is the same formula over the
//!   lobes' weights, √(Σₖ Σ_lobe (E_a − E_r)² / Σₖ Σ_lobe E_r²), E the lobe's albedo from the
//!   model's own sampler; the reported value is the larger of the two parts;
//! - albedo error: maxₖ |E_a(μo,k) − E_r(μo,k)| of the directional albedo
//!   E = ∫ f |cos θi| dωi + Σ delta weights (channel mean; absolute, and E ≤ 1).
//!
//! Replacing a rough lobe by a delta has no finite L2 error; [`delta_error`] measures it
//! instead by the lobe's angular spread: the albedo-weighted mean angle between the rough
//! lobe's sampled directions and the delta's direction (radians). Under incident radiance whose
//! relative gradient is at most g per radian, the outgoing radiance changes by at most
//! g × spread relative (first-order Taylor expansion of L around the delta direction), so the
//! spread is the relative error at g = 1/rad — a lighting that doubles over a radian; a sharp
//! light (a small emitter, the sun) has a larger g and shows the blur sooner.
//!
//! ## The substitutions ([`simplify`])
//! Applied greedily in this order, each on top of the ones accepted before and measured against
//! the full model (so the final model's error is the one reported last and is below TOL):
//! 1. a rough conductor or dielectric becomes a delta lobe (α → 0) — [`delta_error`];
//! 2. Oren–Nayar becomes Lambert (same reflectance: Oren & Nayar 1994 at σ = 0);
//! 3. exact Fresnel becomes Schlick's approximation (Schlick 1994; conductors take
//!    F0 = F(0°) of their complex IOR);
//! 4. height-correlated Smith masking becomes separable (Heitz 2014 eqs. 98 and 99);
//! 5. Kulla–Conty multiple scattering (Kulla & Conty 2017) is dropped: the energy it restores
//!    is the error;
//! 6. the exact Beckmann Λ becomes Walter's rational fit (Walter et al. 2007 eq. 27).
//!
//! A substitution is accepted when both its relative L2 (or spread) and its albedo error are
//! below TOL and it is not slower: its cost (by default [`measured_cost`], CPU ns per `eval`)
//! is at most (1 + [`COST_MARGIN`]) × the current model's. Which model is fastest depends on
//! the code, not only on the formula (the CPU's SIMD kernel covers GGX with correlated
//! masking, so separable masking is slower there), hence a measurement rather than a rule.
//! [`Constraints`] keeps α fixed for a material whose roughness a texture modulates.

use crate::bsdf::{BSDF_TRANSMISSION, Bsdf, Bxdf, FLAG_TRANSMISSION};
use crate::fresnel::FresnelMode;
use crate::masking::Masking;
use crate::material::{BsdfKind, MaterialDesc};
use crate::microfacet::{DistributionKind, LambdaMode};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::time::Instant;

/// View directions of the quadrature: μo,k = (k + ½)/`MU_NODES`.
pub const MU_NODES: usize = 8;
/// Strata per axis of each hemisphere integral of [`simplify`] (96² = 9216 samples per μo,
/// as the approximation chart).
pub const STRATA: usize = 96;

/// The direction in the xz-plane with cos θ = `mu` (μ ∈ [0, 1]).
pub fn dir_from_mu(mu: f64) -> Vec3 {
    let s = (1.0 - mu * mu).max(0.0).sqrt();
    Vec3::new(s as f32, 0.0, mu as f32)
}

/// `n × n` jittered-stratified points of the unit square, with a lobe-choice number per point
/// (a third stratified coordinate, permuted), from a fixed seed. Points stay inside [0, 1).
pub fn stratified(n: usize, seed: u64) -> Vec<(f32, Vec2)> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut next = move || {
        // xorshift64*: enough for jitter (the strata carry the structure).
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
    };
    let total = n * n;
    let mut out = Vec::with_capacity(total);
    for i in 0..n {
        for j in 0..n {
            let u = Vec2::new(
                ((i as f32 + next()) / n as f32).min(1.0 - f32::EPSILON),
                ((j as f32 + next()) / n as f32).min(1.0 - f32::EPSILON),
            );
            out.push((0.0, u));
        }
    }
    // uc: a stratified third coordinate, assigned through a multiplicative permutation.
    let step = (total as f64 * 0.618_033_988_75) as usize | 1;
    for (k, point) in out.iter_mut().enumerate() {
        let slot = (k * step) % total.max(1);
        point.0 = ((slot as f32 + next()) / total as f32).min(1.0 - f32::EPSILON);
    }
    out
}

/// Nanoseconds per call of `f` over `inputs`, the minimum of `reps` passes (the minimum is
/// the least disturbed by other load on the machine).
pub fn ns_per_call<T, R>(inputs: &[T], reps: usize, mut f: impl FnMut(&T) -> R) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        for x in inputs {
            std::hint::black_box(f(std::hint::black_box(x)));
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    best * 1e9 / inputs.len().max(1) as f64
}

/// The (wo, wi) pairs every eval timing uses (CPU here, GPU in the approximation chart): 48²
/// fixed pairs, wo over 97 values of μo, wi cosine-distributed; for a transmitting model
/// every other wi is mirrored below the surface.
pub fn timing_pairs(bsdf: &Bsdf) -> Vec<(Vec3, Vec3)> {
    let transmits = bsdf.flags() & BSDF_TRANSMISSION != 0;
    stratified(48, 5)
        .iter()
        .enumerate()
        .map(|(i, (_, u))| {
            let wo = dir_from_mu(((i % 97) as f64 + 0.5) / 97.0);
            let mut wi = square_to_cosine_hemisphere(*u);
            if transmits && i % 2 == 1 {
                wi.z = -wi.z;
            }
            (wo, wi)
        })
        .collect()
}

/// CPU nanoseconds per `eval` of `bsdf` (one thread, minimum of `reps` passes over the
/// [`timing_pairs`]).
pub fn ns_per_eval(bsdf: &Bsdf, reps: usize) -> f64 {
    ns_per_call(&timing_pairs(bsdf), reps, |(wo, wi)| bsdf.eval(*wo, *wi))
}

/// Mean of the three channels, in f64.
pub fn avg(v: Vec3) -> f64 {
    (f64::from(v.x) + f64::from(v.y) + f64::from(v.z)) / 3.0
}

/// An approximation's error against a reference (module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ApproxError {
    /// Relative L2 of f·cos; for [`delta_error`], the angular spread (radians).
    pub shape: f64,
    /// Worst absolute directional-albedo difference over the view directions.
    pub albedo: f64,
}

impl ApproxError {
    /// The larger of the two figures (what TOL is compared with).
    pub fn worst(&self) -> f64 {
        self.shape.max(self.albedo)
    }
}

/// Per-lobe albedo of the delta samples (reflection, transmission) from the model's sampler.
fn delta_albedo(b: &Bsdf, wo: Vec3, samples: &[(f32, Vec2)]) -> [f64; 2] {
    let mut e = [0.0; 2];
    for (uc, u) in samples {
        if let Some(s) = b.sample(wo, *uc, *u).filter(|s| s.is_delta()) {
            e[usize::from(s.is_transmission())] += avg(s.weight);
        }
    }
    e.map(|x| x / samples.len().max(1) as f64)
}

/// The error of `approx` against `reference` over the hemisphere (sphere for a transmitting
/// reference), `strata²` samples per view direction (module doc).
pub fn approximation_error(reference: &Bsdf, approx: &Bsdf, strata: usize) -> ApproxError {
    let transmits = reference.flags() & BSDF_TRANSMISSION != 0;
    let sq = |v: Vec3| f64::from(v.x).powi(2) + f64::from(v.y).powi(2) + f64::from(v.z).powi(2);
    let (mut num, mut den, mut dnum, mut dden, mut worst_albedo) = (0.0, 0.0, 0.0, 0.0, 0.0_f64);
    for k in 0..MU_NODES {
        let wo = dir_from_mu((k as f64 + 0.5) / MU_NODES as f64);
        let samples = stratified(strata, 17 + k as u64);
        let n = samples.len() as f64;
        let (mut sn, mut sd, mut ea, mut er) = (0.0, 0.0, 0.0, 0.0);
        for (uc, u) in &samples {
            // Defensive mixture: strata with uc < ½ use the reference's sampler (its uc
            // rescaled), the others the cosine hemisphere (both hemispheres when it transmits).
            let wi = if *uc < 0.5 {
                match reference.sample(wo, 2.0 * uc, *u) {
                    Some(s) if !s.is_delta() => s.wi,
                    _ => continue,
                }
            } else {
                let w = square_to_cosine_hemisphere(*u);
                if transmits && *uc >= 0.75 {
                    Vec3::new(w.x, w.y, -w.z)
                } else {
                    w
                }
            };
            if wi.z == 0.0 || (!transmits && wi.z < 0.0) {
                continue;
            }
            let cos_pdf = f64::from(cosine_hemisphere_pdf(wi.z.abs()));
            let p = 0.5 * f64::from(reference.pdf(wo, wi))
                + if transmits { 0.25 } else { 0.5 } * cos_pdf;
            if p <= 0.0 || !p.is_finite() {
                continue;
            }
            let c = f64::from(wi.z.abs());
            let fr = reference.eval(wo, wi);
            let fa = approx.eval(wo, wi);
            sn += sq(fa - fr) * c * c / p;
            sd += sq(fr) * c * c / p;
            ea += avg(fa) * c / p;
            er += avg(fr) * c / p;
        }
        num += sn / n;
        den += sd / n;
        let (dr, da) = (
            delta_albedo(reference, wo, &samples),
            delta_albedo(approx, wo, &samples),
        );
        for lobe in 0..2 {
            dnum += (da[lobe] - dr[lobe]).powi(2);
            dden += dr[lobe].powi(2);
        }
        let e_a = ea / n + da[0] + da[1];
        let e_r = er / n + dr[0] + dr[1];
        worst_albedo = worst_albedo.max((e_a - e_r).abs());
    }
    let rel = |num: f64, den: f64| {
        if den > 0.0 {
            (num / den).sqrt()
        } else if num > 0.0 {
            1.0
        } else {
            0.0
        }
    };
    ApproxError {
        shape: rel(num, den).max(rel(dnum, dden)),
        albedo: worst_albedo,
    }
}

/// The error of replacing the rough lobe `rough` by the delta lobe `smooth` (same model, α →
/// 0): the albedo-weighted mean angle between `rough`'s sampled directions and `smooth`'s
/// direction of the same lobe (reflection or transmission), and the worst albedo difference
/// (module doc), `strata²` samples per view direction.
pub fn delta_error(rough: &Bsdf, smooth: &Bsdf, strata: usize) -> ApproxError {
    let (mut angle_sum, mut weight_sum, mut worst_albedo) = (0.0, 0.0, 0.0_f64);
    for k in 0..MU_NODES {
        let wo = dir_from_mu((k as f64 + 0.5) / MU_NODES as f64);
        // The delta's directions: sample it with a lobe choice near 0 and near 1.
        let mut target: [Option<Vec3>; 2] = [None; 2];
        for uc in [1e-3, 0.5, 1.0 - 1e-3] {
            if let Some(s) = smooth.sample(wo, uc, Vec2::splat(0.5)) {
                target[usize::from(s.flags & FLAG_TRANSMISSION != 0)] = Some(s.wi);
            }
        }
        let samples = stratified(strata, 17 + k as u64);
        let n = samples.len() as f64;
        let (mut e_rough, mut e_smooth) = (0.0, 0.0);
        for (uc, u) in &samples {
            if let Some(s) = smooth.sample(wo, *uc, *u) {
                e_smooth += avg(s.weight);
            }
            let Some(s) = rough.sample(wo, *uc, *u) else {
                continue;
            };
            let w = avg(s.weight);
            e_rough += w;
            let lobe = usize::from(s.is_transmission());
            // A lobe the delta does not have (total internal reflection) is all error: π/2.
            let angle = target[lobe].map_or(std::f64::consts::FRAC_PI_2, |t| {
                f64::from(s.wi.dot(t).clamp(-1.0, 1.0)).acos()
            });
            angle_sum += w * angle;
            weight_sum += w;
        }
        worst_albedo = worst_albedo.max(((e_rough - e_smooth) / n).abs());
    }
    ApproxError {
        shape: if weight_sum > 0.0 {
            angle_sum / weight_sum
        } else {
            0.0
        },
        albedo: worst_albedo,
    }
}

/// What may not change in a material (a texture modulates it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Constraints {
    /// α is modulated per texel (a roughness texture): no delta substitution, and the other
    /// substitutions are measured at the material's α (the largest a texel can reach, the
    /// texture's G channel being ≤ 1).
    pub fixed_alpha: bool,
    /// The reflectance is modulated per texel: errors are measured at reflectance 1, the worst
    /// case (f and its differences scale linearly with it). A conductor's reflectance (Schlick's
    /// F0) is left as it is.
    pub textured_reflectance: bool,
}

/// A substitution whose cost exceeds the current model's by more than this fraction is
/// refused (the margin absorbs timing noise: the minimum of 9 passes varies by ≈ 1 %).
pub const COST_MARGIN: f64 = 0.03;

/// The default cost of [`simplify`]: CPU ns per `eval` ([`ns_per_eval`], best of 9 passes).
pub fn measured_cost(b: &Bsdf) -> f64 {
    ns_per_eval(b, 9)
}

/// One substitution tried by [`simplify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// What was replaced, e.g. "exact Fresnel → Schlick".
    pub change: &'static str,
    /// The error against the full model with this and every earlier accepted substitution.
    pub error: ApproxError,
    /// Cost of the model before and with this substitution (the cost function's unit).
    pub cost: (f64, f64),
    /// Within TOL and not slower (kept)?
    pub accepted: bool,
}

impl Decision {
    /// Is the error below `tol`?
    pub fn within(&self, tol: f64) -> bool {
        self.error.shape < tol && self.error.albedo < tol
    }

    /// Is the substitution slower than the model it replaces (beyond [`COST_MARGIN`])?
    pub fn slower(&self) -> bool {
        self.cost.1 > self.cost.0 * (1.0 + COST_MARGIN)
    }
}

/// The result of [`simplify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Simplified {
    /// The simplified description (the input when nothing was accepted).
    pub desc: MaterialDesc,
    /// Every substitution that applied to the model, in order.
    pub decisions: Vec<Decision>,
}

impl Simplified {
    /// The error of the final model against the full one (that of the last accepted
    /// substitution; zero when none was).
    pub fn error(&self) -> ApproxError {
        self.decisions
            .iter()
            .rev()
            .find(|d| d.accepted)
            .map_or_else(ApproxError::default, |d| d.error)
    }
}

type Candidate = (
    &'static str,
    fn(&MaterialDesc, &Constraints) -> Option<MaterialDesc>,
);

/// The substitutions in the order tried (module doc); each returns `None` where it does not
/// apply.
const CANDIDATES: &[Candidate] = &[
    ("rough lobe → delta (α = 0)", |d, c| {
        (matches!(d.bsdf, BsdfKind::Conductor | BsdfKind::Dielectric)
            && !c.fixed_alpha
            && d.alpha[0].max(d.alpha[1]) >= crate::microfacet::SMOOTH_ALPHA)
            .then(|| MaterialDesc {
                alpha: [0.0; 2],
                multiscatter: false,
                ..d.clone()
            })
    }),
    ("Oren–Nayar → Lambert", |d, _| {
        (d.bsdf == BsdfKind::OrenNayar).then(|| MaterialDesc {
            bsdf: BsdfKind::Diffuse,
            ..d.clone()
        })
    }),
    ("exact Fresnel → Schlick", |d, _| {
        (d.uses_microfacet() && d.fresnel == FresnelMode::Exact).then(|| MaterialDesc {
            fresnel: FresnelMode::Schlick,
            ..d.clone()
        })
    }),
    ("Smith correlated → separable", |d, _| {
        (d.uses_microfacet()
            && d.masking == Masking::SmithCorrelated
            && d.alpha[0].max(d.alpha[1]) >= crate::microfacet::SMOOTH_ALPHA)
            .then(|| MaterialDesc {
                masking: Masking::SmithSeparable,
                ..d.clone()
            })
    }),
    ("multiscatter → single scattering", |d, _| {
        d.multiscatter.then(|| MaterialDesc {
            multiscatter: false,
            ..d.clone()
        })
    }),
    ("exact Beckmann Λ → Walter fit", |d, _| {
        (d.uses_microfacet()
            && d.distribution == DistributionKind::Beckmann
            && d.lambda == LambdaMode::Exact
            && d.alpha[0].max(d.alpha[1]) >= crate::microfacet::SMOOTH_ALPHA)
            .then(|| MaterialDesc {
                lambda: LambdaMode::Walter,
                ..d.clone()
            })
    }),
];

/// The error of `approx` against `full` by the metric that fits the pair: [`delta_error`] when
/// `approx` turned a rough lobe into a delta, [`approximation_error`] otherwise.
pub fn desc_error(full: &MaterialDesc, approx: &MaterialDesc, strata: usize) -> ApproxError {
    let delta = |d: &MaterialDesc| {
        d.uses_microfacet() && d.alpha[0].max(d.alpha[1]) < crate::microfacet::SMOOTH_ALPHA
    };
    let (f, a) = (full.build(), approx.build());
    if delta(approx) && !delta(full) {
        // The spread of the full lobe around the delta, and the full → delta albedo change;
        // the other substitutions accepted before (Fresnel …) change the albedo, measured on
        // the delta pair (same lobe directions).
        let spread = delta_error(&f, &a, strata);
        let rest = approximation_error(
            &MaterialDesc {
                alpha: [0.0; 2],
                multiscatter: false,
                ..full.clone()
            }
            .build(),
            &a,
            strata,
        );
        ApproxError {
            shape: spread.shape.max(rest.shape),
            albedo: spread.albedo + rest.albedo,
        }
    } else {
        approximation_error(&f, &a, strata)
    }
}

/// The description the errors of `d` are measured on under `c`: reflectance 1 (the worst
/// case) when a texture modulates a non-conductor's reflectance, else `d` itself.
fn measured_desc(d: &MaterialDesc, c: &Constraints) -> MaterialDesc {
    if c.textured_reflectance && d.bsdf != BsdfKind::Conductor {
        MaterialDesc {
            reflectance: Some([1.0; 3]),
            ..d.clone()
        }
    } else {
        d.clone()
    }
}

/// The error of `candidate` against the full description `full` under the constraints `c`
/// (measured as [`simplify`] measures its decisions: [`desc_error`] on the descriptions
/// [`Constraints`] says to measure).
pub fn constrained_error(
    full: &MaterialDesc,
    candidate: &MaterialDesc,
    c: &Constraints,
    strata: usize,
) -> ApproxError {
    desc_error(
        &measured_desc(full, c),
        &measured_desc(candidate, c),
        strata,
    )
}

/// The cheapest model within `tol` of `desc` (module doc), errors measured with `strata²`
/// samples per view direction ([`STRATA`] in the tools), cost by `cost` ([`measured_cost`] in
/// the tools).
pub fn simplify(
    desc: &MaterialDesc,
    tol: f64,
    c: &Constraints,
    strata: usize,
    cost: impl Fn(&Bsdf) -> f64,
) -> Simplified {
    let mut current = desc.clone();
    let mut current_cost = cost(&current.build());
    let mut decisions = Vec::new();
    for (change, substitute) in CANDIDATES {
        let Some(candidate) = substitute(&current, c) else {
            continue;
        };
        let mut d = Decision {
            change,
            error: constrained_error(desc, &candidate, c, strata),
            cost: (current_cost, current_cost),
            accepted: false,
        };
        if d.within(tol) {
            d.cost.1 = cost(&candidate.build());
            d.accepted = !d.slower();
        }
        if d.accepted {
            current = candidate;
            current_cost = d.cost.1;
        }
        decisions.push(d);
    }
    Simplified {
        desc: current,
        decisions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(json: &str) -> MaterialDesc {
        MaterialDesc::from_json_str(json).unwrap()
    }

    #[test]
    fn identical_models_have_zero_error() {
        // Same model on both sides: every difference is exactly 0 (not a tolerance).
        let d = mat(r#"{"bsdf":"dielectric","alpha":0.2}"#);
        let e = approximation_error(&d.build(), &d.build(), 16);
        assert_eq!(e, ApproxError::default());
    }

    #[test]
    fn lambert_reflectance_change_is_measured_exactly() {
        // Lambert ρ = 0.5 against ρ = 0.6: f·cos differs by the factor 1.2 everywhere, so the
        // relative L2 is exactly 0.2 and the albedo error 0.1; the quadrature estimates both
        // numerator and denominator from the same samples, so only f32 rounding remains (1e-5).
        let r = mat(r#"{"bsdf":"diffuse","reflectance":0.5}"#).build();
        let a = mat(r#"{"bsdf":"diffuse","reflectance":0.6}"#).build();
        let e = approximation_error(&r, &a, 32);
        assert!((e.shape - 0.2).abs() < 1e-5, "{e:?}");
        // The albedo is a stratified estimate of ∫ ρ/π cos dω = ρ: the cosine half of the
        // mixture is exact, the other half uses the same pdf, so the estimate is exact too.
        assert!((e.albedo - 0.1).abs() < 1e-5, "{e:?}");
    }

    #[test]
    fn smooth_dielectric_fresnel_uses_the_lobe_weights() {
        // A smooth glass (η = 1.5) has no continuous part: its albedo from outside is
        // R + (1 − R)/η² (radiance mode), so swapping the Fresnel term changes it by
        // ΔR (1 − 1/η²). The lobes are chosen by a stratified uc over N = 32² points, so each
        // lobe fraction is exact to 1/N: the bound 2/N.
        let exact = mat(r#"{"bsdf":"dielectric","alpha":0}"#).build();
        let schlick = mat(r#"{"bsdf":"dielectric","alpha":0,"fresnel":"schlick"}"#).build();
        let e = approximation_error(&exact, &schlick, 32);
        let expected = (0..MU_NODES)
            .map(|k| {
                let mu = ((k as f64 + 0.5) / MU_NODES as f64) as f32;
                let d = crate::fresnel::fresnel_dielectric_mode(FresnelMode::Schlick, mu, 1.5)
                    - crate::fresnel::fresnel_dielectric_mode(FresnelMode::Exact, mu, 1.5);
                f64::from(d.abs()) * (1.0 - 1.0 / 1.5f64.powi(2))
            })
            .fold(0.0, f64::max);
        assert!(expected > 1e-3, "Schlick differs from exact at grazing");
        assert!(
            (e.albedo - expected).abs() < 2.0 / 1024.0,
            "{e:?} vs {expected}"
        );
        assert!(e.shape > 0.0 && e.shape < 0.1, "{e:?}");
    }

    #[test]
    fn delta_spread_shrinks_with_alpha() {
        // The GGX lobe's mean angular deviation scales ∝ α at small α (slopes ∝ α).
        let smooth = mat(r#"{"bsdf":"conductor","alpha":0}"#).build();
        let at = |a: f64| {
            let rough = mat(&format!(r#"{{"bsdf":"conductor","alpha":{a}}}"#)).build();
            delta_error(&rough, &smooth, 24).shape
        };
        let (small, large) = (at(0.005), at(0.05));
        assert!(small < 0.02, "{small}");
        let ratio = large / small;
        assert!(
            (5.0..20.0).contains(&ratio),
            "spread ratio {ratio} for α ×10"
        );
    }
}
