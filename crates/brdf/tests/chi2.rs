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
//! 1 − (1 − 0.01)^{1/K} for K tests in this file (family-wise significance 1%). Seeds are fixed.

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
const K_TESTS: f64 = 120.0;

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

fn cell_of(w: Vec3) -> usize {
    let theta = (w.z as f64).clamp(-1.0, 1.0).acos();
    let mut phi = (w.y as f64).atan2(w.x as f64);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let t = ((theta / PI * NT as f64) as usize).min(NT - 1);
    let p = ((phi / (2.0 * PI) * NP as f64) as usize).min(NP - 1);
    t * NP + p
}

fn expected(b: &Bsdf, wo: Vec3) -> Vec<f64> {
    let (gx, gw) = gl8();
    let (dt, dp) = (PI / NT as f64, 2.0 * PI / NP as f64);
    let mut e = vec![0.0; NT * NP];
    for t in 0..NT {
        for p in 0..NP {
            let mut s = 0.0;
            for (xa, wa) in gx.iter().zip(gw) {
                let theta = (t as f64 + xa) * dt;
                let (st, ct) = theta.sin_cos();
                for (xb, wb) in gx.iter().zip(gw) {
                    let phi = (p as f64 + xb) * dp;
                    let wi = Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32);
                    s += wa * wb * b.pdf(wo, wi) as f64 * st;
                }
            }
            e[t * NP + p] = s * dt * dp * N as f64;
        }
    }
    e
}

fn chi2_test(label: &str, b: &Bsdf, wo: Vec3, seed: u64) {
    let mut r = rng(seed);
    let mut obs = vec![0.0_f64; NT * NP];
    let mut binned = 0usize;
    for _ in 0..N {
        if let Some(s) = b.sample(wo, u1(&mut r), u2(&mut r))
            && !s.is_delta()
        {
            obs[cell_of(s.wi)] += 1.0;
            binned += 1;
        }
    }
    let exp = expected(b, wo);
    let total: f64 = exp.iter().sum();
    let frac = binned as f64 / N as f64;
    let se = (frac * (1.0 - frac) / N as f64).sqrt();
    assert!(
        (total / N as f64 - frac).abs() <= 4.5 * se + 3e-3,
        "{label}: ∫pdf = {} but {frac} of the samples were binned",
        total / N as f64
    );
    if binned == 0 {
        return;
    }
    let (mut chi2, mut bins) = (0.0, 0usize);
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for (o, e) in obs.iter().zip(&exp) {
        if *e < 1e-9 {
            assert!(
                *o == 0.0,
                "{label}: {o} samples in a cell of expected count {e}"
            );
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
    if bins < 2 {
        return;
    }
    let dof = (bins - 1) as f64;
    let p = ChiSquared::new(dof).expect("dof > 0").sf(chi2);
    let level = 1.0 - (1.0 - 0.01_f64).powf(1.0 / K_TESTS);
    assert!(
        p >= level,
        "{label}: chi² = {chi2:.1} with {dof} dof, p = {p:.3e} < {level:.3e}"
    );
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
            );
            if inside_too {
                chi2_test(
                    &format!("{json} θo={t} (inside)"),
                    &b,
                    -wo,
                    seed + 500 + (k * 10 + i) as u64,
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
