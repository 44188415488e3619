//! Chi-square goodness of fit of every sampler against its pdf, in the style of pbrt-v4's
//! `bsdfs_test.cpp` and Mitsuba 3's `chi2.py`.
//!
//! For each (material, wo): N samples are binned on a 128 × 128 (θ, φ) grid of the sphere (finer
//! grids change nothing; 48 × 96 under-resolved grazing transmission pdfs); the expected
//! count of a cell is N ∫cell pdf dω (8 × 8 Gauss–Legendre per cell, in f64). Cells expecting
//! fewer than 5 samples are pooled into one bin; a sample in a cell whose expected count is
//! below 1e-9 fails at once (the sampler produced a direction the pdf says is impossible).
//! Delta samples and failed draws are not binned; the pdf then integrates to the binned
//! fraction, which is tested too (|∫pdf − fraction| ≤ 4.5 binomial SE + 3e-3 for the
//! quadrature). The test fails if the chi² p-value is below the Šidák-corrected level
//! 1 − (1 − 0.01)^{1/K} for K tests in this file (family-wise significance 1%; K = 150 ≥ the
//! 135 tests run). Seeds are fixed.
//!
//! The general suite (200k samples, 128 × 128) checks the shape of every sampler; it has no
//! power against a small error in α (≈ 0 for 1.02·α). `alpha_samplers_catch_a_two_percent_alpha_error`
//! covers that on a coarser grid with more samples, near-normal to near-grazing θo, and
//! computes its own power (≥ 0.99 asserted).

mod common;
use common::*;
use glam::Vec3;
use specula_brdf::{Bsdf, Bxdf};
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::f64::consts::PI;

const N: usize = 200_000;
const NT: usize = 128;
const NP: usize = 128;
/// Number of chi² tests in this file (for the Šidák correction).
const K_TESTS: f64 = 150.0;

/// 8-point Gauss–Legendre on [0, 1].
fn gl8() -> ([f64; 8], [f64; 8]) {
    let x = [
        0.019_855_071_751_231_9,
        0.101_666_761_293_186_6,
        0.237_233_795_041_835_5,
        0.408_282_678_752_175_1,
        0.591_717_321_247_825,
        0.762_766_204_958_164_5,
        0.898_333_238_706_813_4,
        0.980_144_928_248_768_1,
    ];
    let w = [
        0.050_614_268_145_188_1,
        0.111_190_517_226_687_2,
        0.156_853_322_938_943_6,
        0.181_341_891_689_180_9,
        0.181_341_891_689_180_9,
        0.156_853_322_938_943_6,
        0.111_190_517_226_687_2,
        0.050_614_268_145_188_1,
    ];
    (x, w)
}

/// A (θ, φ) grid over the sphere: `nt` bands of θ ∈ [0, π] and `np` sectors of φ.
#[derive(Clone, Copy)]
struct Grid {
    nt: usize,
    np: usize,
    /// Quadrature panels per cell side.
    sub: usize,
    /// Panels per cell side in the two bands touching the horizon, where a grazing lobe is
    /// squeezed against θ = 90° and narrow in φ: at θo = 89°, α = 0.15 on 32 × 32 cells,
    /// ∫pdf was 0.9839 with 2 panels, 0.99591 with 8, 0.996108 with 16 and 0.996111 with 32.
    horizon_sub: usize,
}

/// The grid of the general suite.
const FINE: Grid = Grid {
    nt: NT,
    np: NP,
    sub: 1,
    horizon_sub: 1,
};

/// The grid of the α-power tests at near-grazing θo.
const COARSE_GRAZING: Grid = Grid {
    horizon_sub: 16,
    ..COARSE
};

/// The grid of the α-power tests (see `alpha_samplers_catch_a_two_percent_alpha_error`).
const COARSE: Grid = Grid {
    nt: 32,
    np: 32,
    sub: 2,
    horizon_sub: 2,
};

fn cell_of(g: Grid, w: Vec3) -> usize {
    let theta = (w.z as f64).clamp(-1.0, 1.0).acos();
    let mut phi = (w.y as f64).atan2(w.x as f64);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let t = ((theta / PI * g.nt as f64) as usize).min(g.nt - 1);
    let p = ((phi / (2.0 * PI) * g.np as f64) as usize).min(g.np - 1);
    t * g.np + p
}

/// Expected counts n ∫cell pdf dω in f64: each cell split into `g.sub` × `g.sub` panels,
/// 8 × 8 Gauss–Legendre per panel.
fn expected(g: Grid, b: &Bsdf, wo: Vec3, n: usize) -> Vec<f64> {
    let (gx, gw) = gl8();
    let (dt, dp) = (PI / g.nt as f64, 2.0 * PI / g.np as f64);
    let mut e = vec![0.0; g.nt * g.np];
    for t in 0..g.nt {
        let near_horizon = t + 1 == g.nt / 2 || t == g.nt / 2;
        let sub = if near_horizon { g.horizon_sub } else { g.sub };
        let h = 1.0 / sub as f64;
        for p in 0..g.np {
            let mut s = 0.0;
            for i in 0..sub {
                for (xa, wa) in gx.iter().zip(gw) {
                    let theta = (t as f64 + (i as f64 + xa) * h) * dt;
                    let (st, ct) = theta.sin_cos();
                    for j in 0..sub {
                        for (xb, wb) in gx.iter().zip(gw) {
                            let phi = (p as f64 + (j as f64 + xb) * h) * dp;
                            let wi = Vec3::new(
                                (st * phi.cos()) as f32,
                                (st * phi.sin()) as f32,
                                ct as f32,
                            );
                            s += wa * wb * b.pdf(wo, wi) as f64 * st;
                        }
                    }
                }
            }
            e[t * g.np + p] = s * dt * dp * h * h * n as f64;
        }
    }
    e
}

/// Pearson's statistic of `obs` against `exp` with the pooling rule of the module doc, and its
/// number of bins. `on_impossible(o, e)` is called for an observed count in a cell of
/// expected count below 1e-9.
fn pearson(obs: &[f64], exp: &[f64], mut on_impossible: impl FnMut(f64, f64)) -> (f64, usize) {
    let (mut chi2, mut bins) = (0.0, 0usize);
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for (o, e) in obs.iter().zip(exp) {
        if *e < 1e-9 {
            if *o != 0.0 {
                on_impossible(*o, *e);
            }
        } else if *e < 5.0 {
            pool_o += o;
            pool_e += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            bins += 1;
        }
    }
    if pool_e > 0.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        bins += 1;
    }
    (chi2, bins)
}

/// The Šidák-corrected significance level of one test.
fn level() -> f64 {
    1.0 - (1.0 - 0.01_f64).powf(1.0 / K_TESTS)
}

fn chi2_test(label: &str, b: &Bsdf, wo: Vec3, seed: u64, g: Grid, n: usize) {
    let mut r = rng(seed);
    let mut obs = vec![0.0_f64; g.nt * g.np];
    let mut binned = 0usize;
    for _ in 0..n {
        if let Some(s) = b.sample(wo, u1(&mut r), u2(&mut r))
            && !s.is_delta()
        {
            obs[cell_of(g, s.wi)] += 1.0;
            binned += 1;
        }
    }
    let exp = expected(g, b, wo, n);
    let total: f64 = exp.iter().sum();
    let frac = binned as f64 / n as f64;
    let se = (frac * (1.0 - frac) / n as f64).sqrt();
    assert!(
        (total / n as f64 - frac).abs() <= 4.5 * se + 3e-3,
        "{label}: ∫pdf = {} but {frac} of the samples were binned",
        total / n as f64
    );
    if binned == 0 {
        return;
    }
    let (chi2, bins) = pearson(&obs, &exp, |o, e| {
        panic!("{label}: {o} samples in a cell of expected count {e}")
    });
    if bins < 2 {
        return;
    }
    let dof = (bins - 1) as f64;
    let p = ChiSquared::new(dof).expect("dof > 0").sf(chi2);
    let level = level();
    assert!(
        p >= level,
        "{label}: chi² = {chi2:.1} with {dof} dof, p = {p:.3e} < {level:.3e}"
    );
}

/// Power of the test against a sampler whose draws follow `q` (expected counts) while the pdf
/// gives `p`: Pearson's statistic is then approximately non-central χ² with k = bins − 1
/// degrees of freedom and non-centrality λ = Σ (q − p)²/p over the bins (Cochran 1952;
/// Patnaik's approximation: χ'²(k, λ) ≈ c·χ²(ν), c = (k + 2λ)/(k + λ), ν = (k + λ)²/(k + 2λ)).
/// Returns (k, λ, power) at the file's Šidák level.
fn power(p: &[f64], q: &[f64]) -> (f64, f64, f64) {
    let (lambda, bins) = pearson(q, p, |_, _| {});
    let k = (bins.max(2) - 1) as f64;
    let crit = ChiSquared::new(k)
        .expect("k > 0")
        .inverse_cdf(1.0 - level());
    let c = (k + 2.0 * lambda) / (k + lambda);
    let nu = (k + lambda).powi(2) / (k + 2.0 * lambda);
    (k, lambda, ChiSquared::new(nu).expect("ν > 0").sf(crit / c))
}

fn run(templates: &[String], thetas: &[f32], inside_too: bool, seed: u64) {
    for (k, json) in templates.iter().enumerate() {
        let b = material(json);
        for (i, &t) in thetas.iter().enumerate() {
            let wo = dir_deg(t, 30.0);
            chi2_test(
                &format!("{json} θo={t}"),
                &b,
                wo,
                seed + (k * 10 + i) as u64,
                FINE,
                N,
            );
            if inside_too {
                chi2_test(
                    &format!("{json} θo={t} (inside)"),
                    &b,
                    -wo,
                    seed + 500 + (k * 10 + i) as u64,
                    FINE,
                    N,
                );
            }
        }
    }
}

#[test]
fn conductor_samplers_match_their_pdfs() {
    let mut t: Vec<String> = Vec::new();
    for d in ["ggx", "beckmann", "blinn"] {
        for a in ["0.15", "0.6"] {
            t.push(format!(
                r#"{{"bsdf":"conductor","distribution":"{d}","alpha":{a},"metal":"Au"}}"#
            ));
        }
    }
    t.push(r#"{"bsdf":"conductor","distribution":"ggx","alpha":0.3,"sampling":"full","fresnel":"none"}"#.into());
    t.push(r#"{"bsdf":"conductor","distribution":"beckmann","alpha":0.3,"sampling":"full","fresnel":"none"}"#.into());
    t.push(
        r#"{"bsdf":"conductor","distribution":"ggx","alpha":[0.1,0.35],"fresnel":"none"}"#.into(),
    );
    t.push(
        r#"{"bsdf":"conductor","distribution":"beckmann","alpha":[0.35,0.1],"fresnel":"none"}"#
            .into(),
    );
    t.push(r#"{"bsdf":"conductor","distribution":"ggx","alpha":0.4,"fresnel":"none","multiscatter":true}"#.into());
    run(&t, &[10.0, 50.0, 80.0], false, 100);
}

#[test]
fn dielectric_samplers_match_their_pdfs() {
    let mut t: Vec<String> = Vec::new();
    for d in ["ggx", "beckmann", "blinn"] {
        for a in ["0.2", "0.5"] {
            t.push(format!(
                r#"{{"bsdf":"dielectric","distribution":"{d}","alpha":{a},"int_ior":1.5}}"#
            ));
        }
    }
    t.push(
        r#"{"bsdf":"dielectric","distribution":"ggx","alpha":[0.15,0.4],"int_ior":1.33}"#.into(),
    );
    run(&t, &[10.0, 50.0, 80.0], true, 200);
}

#[test]
fn diffuse_and_plastic_samplers_match_their_pdfs() {
    let t: Vec<String> = [
        r#"{"bsdf":"diffuse","reflectance":0.7}"#,
        r#"{"bsdf":"oren_nayar","reflectance":0.7,"sigma":0.5}"#,
        r#"{"bsdf":"plastic","distribution":"ggx","alpha":0.3,"reflectance":0.6}"#,
        r#"{"bsdf":"plastic","distribution":"blinn","alpha":0.5,"reflectance":0.3}"#,
        r#"{"bsdf":"plastic","alpha":0,"reflectance":0.5}"#,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    run(&t, &[10.0, 50.0, 80.0], true, 300);
}

/// Samples per α-power test; see below.
const N_POWER: usize = 1_200_000;

/// The α-dependent samplers (GGX, Beckmann, Blinn–Phong; reflection and transmission) at a
/// near-normal, a middle and a near-grazing θo, with enough power to see a sampler that draws
/// from 1.02·α while the pdf says α.
///
/// Power computation (executed here, not only stated): with q the expected counts of the
/// 1.02·α material and p those of the α material, Pearson's statistic of draws from q against
/// p is ≈ non-central χ²(k, λ), λ = Σ (q − p)²/p (see [`power`]). On the general suite's
/// 128 × 128 grid λ/N is 2.8e-4…5e-4 for GGX but k ≈ 8000 cells, so 200k samples gave power
/// ≈ 0 and even 1M gave 0.06–0.7. A 32 × 32 grid keeps almost all of λ (the 2% change in
/// width is a smooth change across the lobe: λ/N ≥ 2.5e-4 in every case below; seen) while k
/// drops to ≈ 500–800; at the Šidák level (~6.7e-5) that needs λ ≈ 270, i.e. N ≈ 1.1M.
/// N = 1.2M, and the test asserts the computed power ≥ 0.99 for every case before sampling.
/// Each cell is integrated with 2 × 2 panels of 8 × 8 Gauss–Legendre, because a 32 × 32 cell
/// (5.6° × 11°) is as wide as an α = 0.15 lobe and expected counts reach 1e5 (relative
/// quadrature error must stay ≪ 1/√1e5 ≈ 3e-3); at θo = 89° the two bands at the horizon get
/// 16 × 16 panels (see [`Grid::horizon_sub`]).
#[test]
fn alpha_samplers_catch_a_two_percent_alpha_error() {
    let templates = [
        r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none"}"#,
        r#"{"bsdf":"conductor","distribution":"beckmann","alpha":{a},"fresnel":"none"}"#,
        r#"{"bsdf":"conductor","distribution":"blinn","alpha":{a},"fresnel":"none"}"#,
        r#"{"bsdf":"dielectric","distribution":"ggx","alpha":{a},"int_ior":1.5}"#,
        r#"{"bsdf":"dielectric","distribution":"beckmann","alpha":{a},"int_ior":1.5}"#,
    ];
    let mut worst = 1.0_f64;
    for (k, t) in templates.iter().enumerate() {
        for (ia, a) in [0.15_f32, 0.6].iter().enumerate() {
            let json = with_alpha(t, *a);
            let b = material(&json);
            let wrong = material(&with_alpha(t, 1.02 * a));
            for (i, th) in [1.0_f32, 45.0, 89.0].iter().enumerate() {
                let wo = dir_deg(*th, 30.0);
                let g = if *th > 85.0 { COARSE_GRAZING } else { COARSE };
                let p = expected(g, &b, wo, N_POWER);
                let q = expected(g, &wrong, wo, N_POWER);
                let (dof, lambda, pw) = power(&p, &q);
                worst = worst.min(pw);
                assert!(
                    pw >= 0.99,
                    "{json} θo={th}: power {pw:.4} against 1.02·α (k {dof}, λ {lambda:.0})"
                );
                chi2_test(
                    &format!("{json} θo={th} (coarse)"),
                    &b,
                    wo,
                    900 + (k * 100 + ia * 10 + i) as u64,
                    g,
                    N_POWER,
                );
            }
        }
    }
    println!("lowest power against a 2% α error: {worst:.4}");
}

/// The test of the test: a sampler drawing from 1.02·α (the 1.02·α material's sampler)
/// binned against the α pdf fails the χ² test (power ≥ 0.99 by the computation above; the
/// seed is fixed, so this is deterministic).
#[test]
#[should_panic(expected = "chi²")]
fn a_two_percent_alpha_error_is_rejected() {
    let t = r#"{"bsdf":"conductor","distribution":"ggx","alpha":{a},"fresnel":"none"}"#;
    let b = material(&with_alpha(t, 0.15));
    let wrong = material(&with_alpha(t, 0.153));
    let wo = dir_deg(45.0, 30.0);
    let mut r = rng(4242);
    let mut obs = vec![0.0_f64; COARSE.nt * COARSE.np];
    for _ in 0..N_POWER {
        if let Some(s) = wrong.sample(wo, u1(&mut r), u2(&mut r)) {
            obs[cell_of(COARSE, s.wi)] += 1.0;
        }
    }
    let exp = expected(COARSE, &b, wo, N_POWER);
    let (chi2, bins) = pearson(&obs, &exp, |_, _| {});
    let dof = (bins - 1) as f64;
    let p = ChiSquared::new(dof).expect("dof > 0").sf(chi2);
    assert!(p >= level(), "chi² = {chi2:.1} with {dof} dof, p = {p:.3e}");
}
