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
}

/// Lambert's albedo is ρ, estimated from `eval` with uniform hemisphere directions (pdf 1/2π),
/// so neither the cosine sampler nor the sample weight is involved: the mean of
/// 2π f(wo, wi) cos θi over N = 16k samples has SE = ρ·√(Var[2 cos θ])/√N = ρ·√(1/3)/√N
/// (E[(2 cos θ)²] = 4/3 under uniform directions, mean 1). Bound 4.5 SE two-sided (9 cases,
/// false alarm ≤ 6e-5). A ρ/π written as ρ/2π or ρ is off by ≥ 50%, far beyond 4.5 SE ≈ 2%.
#[test]
fn lambert_albedo_from_eval_is_rho() {
    for rho in [0.3_f64, 0.6, 0.9] {
        let b = material(&format!(r#"{{"bsdf":"diffuse","reflectance":{rho}}}"#));
        for (t, th) in [0.0_f32, 50.0, 85.0].iter().enumerate() {
            let wo = dir_deg(*th, 10.0);
            let mut r = rng(7000 + t as u64);
            let mut s = 0.0_f64;
            for _ in 0..N {
                let mut wi = uniform_sphere(&mut r);
                wi.z = wi.z.abs();
                s += f64::from(b.eval(wo, wi).x) * f64::from(wi.z) * std::f64::consts::TAU;
            }
            let m = s / N as f64;
            let se = rho * (1.0_f64 / 3.0).sqrt() / (N as f64).sqrt();
            assert!(
                (m - rho).abs() <= 4.5 * se,
                "ρ {rho} θo {th}: albedo {m} (SE {se})"
            );
        }
    }
}

#[test]
fn dielectrics_conserve_energy() {
    for (k, t) in DIELECTRIC_TEMPLATES.iter().enumerate() {
        for &a in &[0.0, 0.002, 0.05, 0.3, 0.7, 1.0] {
            let json = with_alpha(t, a);
            check_bound(&json, &material(&json), 4000 + k as u64);
        }
    }
}

/// Unpolarised dielectric Fresnel in f64 (Born & Wolf), `eta` = η(far side)/η(near side).
fn fresnel_dielectric_f64(c: f64, eta: f64) -> f64 {
    let st2 = (1.0 - c * c) / (eta * eta);
    if st2 >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - st2).sqrt();
    let rs = (c - eta * ct) / (c + eta * ct);
    let rp = (eta * c - ct) / (eta * c + ct);
    0.5 * (rs * rs + rp * rp)
}

/// A smooth dielectric reflects with probability F(cos θo): the count K of reflections among
/// N = 16k samples is binomial(N, F), so |K/N − F| ≤ 4.5·√(F(1 − F)/N) + 1/N (4.5σ two-sided
/// over 16 cases: false alarm ≤ 1e-4; 1/N for the discreteness of K). F from f64 Fresnel; under
/// TIR (inside, θo past the critical angle) F = 1 and every sample must reflect. A lobe choice
/// using 1 − F for F, Schlick for exact, or the wrong side's η is off by ≫ 4.5σ (σ ≤ 4e-3).
/// Each sample's weight must be 1 for reflection (F/F) and 1/η'² in radiance mode for
/// transmission (η' = η(wi side)/η(wo side)), to f32 rounding.
#[test]
fn smooth_dielectric_reflects_with_fresnel_probability() {
    for (eta_int, eta_ext) in [(1.5_f64, 1.0_f64), (1.33, 1.0)] {
        let b = material(&format!(
            r#"{{"bsdf":"dielectric","alpha":0,"int_ior":{eta_int},"ext_ior":{eta_ext}}}"#
        ));
        let eta = eta_int / eta_ext;
        for (t, th) in [0.0_f32, 40.0, 70.0, 85.0].iter().enumerate() {
            for wo in [dir_deg(*th, 30.0), -dir_deg(*th, 30.0)] {
                let (rel_eta, mu) = if wo.z > 0.0 {
                    (eta, f64::from(wo.z))
                } else {
                    (1.0 / eta, f64::from(-wo.z))
                };
                let f = fresnel_dielectric_f64(mu, rel_eta);
                let mut r = rng(8000 + t as u64);
                let mut k = 0usize;
                for _ in 0..N {
                    let smp = b.sample(wo, u1(&mut r), u2(&mut r)).expect("smooth sample");
                    assert!(smp.is_delta());
                    let w = f64::from(smp.weight.x);
                    if smp.is_transmission() {
                        let want = rel_eta.powi(-2);
                        // A delta weight is a product of a few f32 factors (≲ 10 ulps = 6e-7); 1e-5 relative
                        // leaves a margin and catches any wrong factor (1/η² ≥ 0.18 off from 1).
                        assert!((w - want).abs() <= 1e-5 * want, "T weight {w} vs {want}");
                    } else {
                        k += 1;
                        assert!((w - 1.0).abs() <= 1e-5, "R weight {w}");
                    }
                }
                let frac = k as f64 / N as f64;
                let bound = 4.5 * (f * (1.0 - f) / N as f64).sqrt() + 1.0 / N as f64;
                assert!(
                    (frac - f).abs() <= bound,
                    "η {eta} wo.z {}: reflected fraction {frac} vs F {f} (±{bound})",
                    wo.z
                );
            }
        }
    }
}

/// The smooth conductor's sample weight is F(cos θo) per channel (a mirror: wi = (−x, −y, z)),
/// against the f64 real-valued conductor Fresnel; 1e-5 relative covers f32 rounding of the
/// crate's ~30-operation complex Fresnel (30 · 2⁻²⁴ ≈ 2e-6).
#[test]
fn smooth_conductor_weight_is_fresnel() {
    let eta = [0.143_f64, 0.375, 1.442];
    let k = [3.983_f64, 2.386, 1.603];
    let b = material(&format!(
        r#"{{"bsdf":"conductor","alpha":0,"eta":[{},{},{}],"k":[{},{},{}]}}"#,
        eta[0], eta[1], eta[2], k[0], k[1], k[2]
    ));
    for th in [0.0_f32, 30.0, 60.0, 80.0, 89.0] {
        for wo in [dir_deg(th, 40.0), -dir_deg(th, 40.0)] {
            let smp = b
                .sample(wo, 0.3, glam::Vec2::new(0.2, 0.7))
                .expect("mirror sample");
            assert!(smp.is_delta());
            // The mirror direction is exact up to f32 rounding of the reflection (≲ 4 ulps of 1).
            assert!((smp.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() <= 1e-6);
            for c in 0..3 {
                let want = fresnel_conductor_f64(f64::from(wo.z.abs()), eta[c], k[c]);
                let got = f64::from(smp.weight[c]);
                assert!(
                    (got - want).abs() <= 1e-5 * want,
                    "θo {th} wo.z {} ch {c}: weight {got} vs F {want}",
                    wo.z
                );
            }
        }
    }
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

/// Conductor Fresnel reflectance in f64, real-valued form (pbrt-v3 `FrConductor`, after
/// Born & Wolf): independent of the crate's complex-number evaluation.
fn fresnel_conductor_f64(c: f64, eta: f64, k: f64) -> f64 {
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let t0 = eta * eta - k * k - s2;
    let a2b2 = (t0 * t0 + 4.0 * eta * eta * k * k).sqrt();
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let rs = (a2b2 + c2 - 2.0 * a * c) / (a2b2 + c2 + 2.0 * a * c);
    let t1 = c2 * a2b2 + s2 * s2;
    let t2 = 2.0 * a * c * s2;
    let rp = rs * (t1 - t2) / (t1 + t2);
    0.5 * (rs + rp)
}

/// Single-scattering albedo of isotropic GGX with height-correlated Smith masking at μo, per
/// channel, with Fresnel `fr` (f64, written from Walter et al. 2007 / Heitz 2014, not from the
/// crate): E(μo) = ∫ F(wo·m) G2 (wo·m)/(μo cos θm) · D(m) cos θm dωm over m whose mirror
/// direction is above the horizon (dωi = 4 (wo·m) dωm). The measure D cos θm dωm is uniform in
/// u = tan²θm/(α² + tan²θm) and φ/2π, so a midpoint rule in u (1024 nodes) and a trapezoid in
/// φ (periodic, 128 nodes) integrate a bounded integrand; doubling both moved E(0.5) by
/// ≤ 1.4e-5 (seen at α = 0.2, 0.5, 1).
fn ggx_albedo_f64(alpha: f64, mu_o: f64, fr: &dyn Fn(f64) -> [f64; 3]) -> [f64; 3] {
    let a2 = alpha * alpha;
    let lambda = |z: f64| {
        let t2 = (1.0 - z * z).max(0.0) / (z * z);
        0.5 * ((1.0 + a2 * t2).sqrt() - 1.0)
    };
    let wo = [(1.0 - mu_o * mu_o).max(0.0).sqrt(), 0.0, mu_o];
    let (nu, nphi) = (1024, 128);
    let mut s = [0.0_f64; 3];
    for i in 0..nu {
        let u = (i as f64 + 0.5) / nu as f64;
        let t2 = a2 * u / (1.0 - u);
        let cm = 1.0 / (1.0 + t2).sqrt();
        let sm = (1.0 - cm * cm).max(0.0).sqrt();
        for j in 0..nphi {
            let phi = std::f64::consts::TAU * j as f64 / nphi as f64;
            let m = [sm * phi.cos(), sm * phi.sin(), cm];
            let om = wo[0] * m[0] + wo[2] * m[2];
            let wi_z = 2.0 * om * m[2] - wo[2];
            if om <= 0.0 || wi_z <= 0.0 {
                continue;
            }
            let g2 = 1.0 / (1.0 + lambda(mu_o) + lambda(wi_z));
            let w = g2 * om / (mu_o * cm);
            let f = fr(om);
            for c in 0..3 {
                s[c] += f[c] * w;
            }
        }
    }
    s.map(|x| x / (nu * nphi) as f64)
}

/// 2∫₀¹ g(μ) μ dμ by a 48-node midpoint rule in x = √μ (2μ dμ = 4x³ dx): g is smooth in x
/// and the weight vanishes at 0. Doubling the nodes here and in `ggx_albedo_f64` moved Ē by
/// ≤ 1.5e-4 (seen at α = 0.2, 0.5, 1).
fn cosine_average(g: impl Fn(f64) -> [f64; 3]) -> [f64; 3] {
    let n = 48;
    let mut s = [0.0; 3];
    for i in 0..n {
        let x = (i as f64 + 0.5) / n as f64;
        let v = g(x * x);
        for c in 0..3 {
            s[c] += v[c] * 4.0 * x.powi(3) / n as f64;
        }
    }
    s
}

/// The coloured Kulla–Conty compensation against an independent f64 evaluation (the F = 1
/// white furnace above cannot see the colour term: with F = 1 it is 1 whatever the formula).
/// For a gold-like (η, k), per channel:
/// 1. E_avg of the crate's table vs Ē = 2∫E(μ)μ dμ by the f64 quadrature above: within 3e-3
///    (the table is deterministic; seen ≤ 1.2e-3 at α = 0.2 plus ≤ 1.5e-4 of quadrature error,
///    a margin of 2×; the stated table error is 1%).
/// 2. F_ms = F̄²E_avg/(1 − F̄(1 − E_avg)) with F̄ = 2∫F(μ)μ dμ of the f64 Fresnel (Simpson,
///    2000 panels) and the crate's own E_avg, so only F̄ and the formula are tested: within
///    1e-4 relative (f32 rounding and the crate's 16-point Gauss–Legendre F̄, both ≪ 1e-5;
///    a formula with F̄ instead of F̄², or without E_avg, is off by > 5%).
/// 3. The directional albedo of the compensated conductor (MC, 16k samples) vs the f64
///    E_F(μo) + F_ms (1 − E(μo)) (E_F: single scattering with F; E: with F = 1): within
///    1% + 4.5 SE — the lobe's own albedo is F_ms (1 − E_table(μo)), and the table's E is
///    within 1% of the true E.
#[test]
fn multiscatter_colour_matches_independent_quadrature() {
    let eta = [0.143_f64, 0.375, 1.442];
    let k = [3.983_f64, 2.386, 1.603];
    let fr = |c: f64| [0, 1, 2].map(|i| fresnel_conductor_f64(c, eta[i], k[i]));
    let one = |_: f64| [1.0; 3];
    let f_avg = {
        let n = 2000;
        let h = 1.0 / n as f64;
        let mut s = [0.0; 3];
        for i in 0..=n {
            let mu = i as f64 * h;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let f = fr(mu);
            for c in 0..3 {
                s[c] += w * 2.0 * f[c] * mu * h / 3.0;
            }
        }
        s
    };
    for alpha in [0.2_f64, 0.5, 1.0] {
        let json = format!(
            r#"{{"bsdf":"conductor","distribution":"ggx","masking":"smith_correlated","alpha":{alpha},"eta":[{},{},{}],"k":[{},{},{}],"multiscatter":true}}"#,
            eta[0], eta[1], eta[2], k[0], k[1], k[2]
        );
        let b = material(&json);
        let Bsdf::Conductor(cond) = &b else {
            panic!("{json} is not a conductor")
        };
        let ms = cond.ms.expect("compensation on");
        let e_avg = cosine_average(|mu| ggx_albedo_f64(alpha, mu, &one))[0];
        let e_avg_c = f64::from(ms.curve.e_avg);
        assert!(
            (e_avg_c - e_avg).abs() <= 3e-3,
            "α {alpha}: table E_avg {e_avg_c} vs quadrature {e_avg}"
        );
        for (c, fa) in f_avg.iter().enumerate() {
            let want = fa * fa * e_avg_c / (1.0 - fa * (1.0 - e_avg_c));
            let got = f64::from(ms.fms[c]);
            assert!(
                (got - want).abs() <= 1e-4 * want,
                "α {alpha} ch {c}: F_ms {got} vs F̄²Ē/(1 − F̄(1 − Ē)) = {want}"
            );
        }
        for th in [0.0_f32, 45.0, 75.0, 85.0] {
            let wo = dir_deg(th, 0.0);
            let mu = f64::from(wo.z);
            let (ef, e1) = (
                ggx_albedo_f64(alpha, mu, &fr),
                ggx_albedo_f64(alpha, mu, &one)[0],
            );
            for c in 0..3 {
                let fms = f_avg[c] * f_avg[c] * e_avg / (1.0 - f_avg[c] * (1.0 - e_avg));
                let want = ef[c] + fms * (1.0 - e1);
                let (m, se) = albedo(&b, wo, 6000 + c as u64, c);
                assert!(
                    (m - want).abs() <= 0.01 + 4.5 * se,
                    "α {alpha} θo {th} ch {c}: albedo {m} ± {se} vs {want}"
                );
            }
        }
    }
}
