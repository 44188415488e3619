//! Energy conservation: directional albedo ∫ f |cos θi| dωi ≤ 1 for every model on a grid of α
//! and θo, and the white furnace of the Kulla–Conty compensation.
//!
//! Estimator: the mean of N sample weights w = f|cos|/pdf (invalid samples count as 0), whose
//! standard error is SE = s/√N with s the sample standard deviation. The bound tested is
//! albedo ≤ 1 + 4.5·SE + 1e-4: with ~2000 (config, α, θo) cases, a one-sided z of 4.5 keeps the
//! family-wise false-alarm rate below 2000 · 3.4e-6 ≈ 0.7% (Šidák/Bonferroni), and 1e-4
//! absorbs f32 rounding of the weights. Transmission is weighed in importance mode (radiance
//! weight × η'², Veach 1997 §5.2), the quantity that conservation of energy bounds.

mod common;
use common::*;
use glam::Vec3;
use specula_brdf::{Bsdf, Bxdf};

const N: usize = 16_000;
const ALPHAS: &[f32] = &[0.002, 0.02, 0.1, 0.3, 0.6, 1.0];
const THETAS: &[f32] = &[0.0, 30.0, 60.0, 80.0, 88.0];

/// (mean, standard error) of the albedo from `wo`.
fn albedo(b: &Bsdf, wo: Vec3, seed: u64, channel: usize) -> (f64, f64) {
    let mut r = rng(seed);
    let (mut s, mut s2) = (0.0_f64, 0.0_f64);
    for _ in 0..N {
        let uc = u1(&mut r);
        let u = u2(&mut r);
        let w = match b.sample(wo, uc, u) {
            Some(smp) => {
                let mut w = smp.weight[channel] as f64;
                if smp.is_transmission() {
                    // importance mode: undo the 1/η'² of radiance transport
                    let etap = if let Bsdf::Dielectric(d) = b {
                        if wo.z > 0.0 { d.eta } else { 1.0 / d.eta }
                    } else {
                        1.0
                    };
                    w *= (etap * etap) as f64;
                }
                assert!(w.is_finite() && w >= 0.0, "bad weight {w}");
                w
            }
            None => 0.0,
        };
        s += w;
        s2 += w * w;
    }
    let mean = s / N as f64;
    let var = (s2 / N as f64 - mean * mean).max(0.0);
    (mean, (var / N as f64).sqrt())
}

fn check_bound(label: &str, b: &Bsdf, seed: u64) -> f64 {
    let mut worst = 0.0_f64;
    for (i, &t) in THETAS.iter().enumerate() {
        for wo in [dir_deg(t, 20.0), -dir_deg(t, 20.0)] {
            for ch in 0..3 {
                let (m, se) = albedo(b, wo, seed + i as u64 * 7 + ch as u64, ch);
                assert!(
                    m <= 1.0 + 4.5 * se + 1e-4,
                    "{label} θo={t} wo.z={} ch {ch}: albedo {m} ± {se}",
                    wo.z
                );
                worst = worst.max(m);
            }
        }
    }
    worst
}

#[test]
fn reflection_models_conserve_energy() {
    for (k, t) in REFLECTION_TEMPLATES.iter().enumerate() {
        for &a in ALPHAS {
            let json = with_alpha(t, a);
            check_bound(&json, &material(&json), 1000 + k as u64);
        }
    }
    for (k, t) in ANISO_TEMPLATES.iter().enumerate() {
        for &a in &ALPHAS[1..5] {
            let json = with_aniso(t, a);
            check_bound(&json, &material(&json), 2000 + k as u64);
        }
    }
}

#[test]
fn diffuse_models_conserve_energy() {
    for (k, json) in DIFFUSE_MATERIALS.iter().enumerate() {
        check_bound(json, &material(json), 3000 + k as u64);
    }
    // Lambert with ρ = 1 is exactly 1 (every weight is ρ).
    let (m, _) = albedo(&material(DIFFUSE_MATERIALS[0]), dir_deg(40.0, 0.0), 1, 0);
    assert!((m - 1.0).abs() < 1e-6);
}

#[test]
fn dielectrics_conserve_energy() {
    for (k, t) in DIELECTRIC_TEMPLATES.iter().enumerate() {
        for &a in &[0.0, 0.002, 0.05, 0.3, 0.7, 1.0] {
            let json = with_alpha(t, a);
            check_bound(&json, &material(&json), 4000 + k as u64);
        }
    }
    // smooth: R + T = 1 exactly in importance mode
    let smooth = material(&with_alpha(DIELECTRIC_TEMPLATES[0], 0.0));
    let (m, _) = albedo(&smooth, dir_deg(50.0, 0.0), 9, 0);
    assert!((m - 1.0).abs() < 1e-5, "{m}");
}

/// White furnace: conductor with F = 1 and multiscatter on closes to 1 within 1% for every
/// α ≤ 1 and θo (the issue's bound; the mean is tested against 1 ± (1% + 4.5 SE)).
#[test]
fn multiscatter_white_furnace_is_one() {
    for dist in ["ggx", "beckmann", "blinn"] {
        for masking in ["smith_correlated", "smith_separable", "v_cavity"] {
            for &a in &[0.05_f32, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0] {
                let json = format!(
                    r#"{{"bsdf":"conductor","distribution":"{dist}","masking":"{masking}","alpha":{a},"fresnel":"none","multiscatter":true}}"#
                );
                let b = material(&json);
                for &t in &[0.0_f32, 20.0, 45.0, 60.0, 75.0, 85.0, 89.0] {
                    let (m, se) = albedo(&b, dir_deg(t, 0.0), 77, 0);
                    assert!(
                        (m - 1.0).abs() <= 0.01 + 4.5 * se,
                        "{json} θo={t}: furnace {m} ± {se}"
                    );
                }
            }
        }
    }
}

/// Two-sided white furnace of plastic: with ρ = 1 no energy is absorbed, so the albedo is
/// E(μo) + (1 − E(μo))·T_int/(1 − (1 − T_int)) = 1 up to the difference between the coating's
/// true single-scatter albedo and its integrated 32-node curve E(μo) (the same construction as
/// the multiscatter table, whose stated error is 1%; for a smooth coat E = F exactly and the
/// bias is 0). Bound: |albedo − 1| ≤ 1% + 4.5 SE (4.5σ two-sided over the ~500 cases below: a
/// family-wise false alarm ≤ 500 · 6.8e-6 ≈ 0.3%). Unlike the one-sided `≤ 1` bound above,
/// this catches a diffuse lobe too dark (or bright) by a constant factor of ≳ 2%, e.g. a lost
/// 1/η² or a wrong T_int: at θo ≤ 60° the diffuse share of the albedo is ≥ 0.9 and SE < 2e-3
/// (seen: SE reaches 1.3e-2 only at θo ≥ 88° under V-cavity masking, where the coat's weights
/// are heavy-tailed).
#[test]
fn plastic_white_furnace_is_one() {
    let coats = [
        r#"{"bsdf":"plastic","distribution":"ggx","alpha":{a},"reflectance":1}"#,
        r#"{"bsdf":"plastic","distribution":"beckmann","alpha":{a},"reflectance":1,"masking":"v_cavity"}"#,
        r#"{"bsdf":"plastic","distribution":"blinn","alpha":{a},"reflectance":1,"int_ior":2.0}"#,
        r#"{"bsdf":"plastic","distribution":"ggx","alpha":{a},"reflectance":1,"int_ior":1.33,"masking":"smith_separable"}"#,
    ];
    let (mut worst, mut worst_se) = (0.0_f64, 0.0_f64);
    for (k, t) in coats.iter().enumerate() {
        for &a in &[0.0_f32, 0.002, 0.02, 0.1, 0.3, 0.6, 1.0] {
            let json = with_alpha(t, a);
            let b = material(&json);
            for &th in &[0.0_f32, 30.0, 60.0, 80.0, 88.0, 89.5] {
                for wo in [dir_deg(th, 20.0), -dir_deg(th, 20.0)] {
                    let (m, se) = albedo(&b, wo, 5000 + k as u64, 0);
                    worst = worst.max((m - 1.0).abs());
                    worst_se = worst_se.max(se);
                    assert!(
                        (m - 1.0).abs() <= 0.01 + 4.5 * se,
                        "{json} θo={th} wo.z={}: furnace {m} ± {se}",
                        wo.z
                    );
                }
            }
        }
    }
    println!("plastic furnace: worst |albedo − 1| {worst:.2e}, largest SE {worst_se:.2e}");
}
