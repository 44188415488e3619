//! Stability sweep where methods fail: α → 0, grazing angles, directions below the horizon,
//! index-matched interfaces (η = 1), η < 1 and total internal reflection. Every output must be
//! finite and ≥ 0, and every sample must agree with `eval` and `pdf` for the same pair (the
//! models compute a sample's f and pdf with the very functions `eval` and `pdf` use, so the
//! agreement is tested to 1e-6 relative), plus property tests on random inputs.

mod common;
use common::*;
use glam::{Vec2, Vec3};
use proptest::prelude::*;
use specula_brdf::{Bsdf, Bxdf, MaterialDesc};

const ALPHAS: &[f32] = &[0.0, 1e-7, 1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0];
const COSINES: &[f32] = &[0.0, 1e-7, 1e-4, 1e-2, 0.5, 1.0];

fn all_templates() -> Vec<&'static str> {
    REFLECTION_TEMPLATES
        .iter()
        .chain(DIELECTRIC_TEMPLATES)
        .copied()
        .collect()
}

fn dir_from_cos(c: f32, phi: f32) -> Vec3 {
    let s = (1.0 - c * c).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), c)
}

fn finite_nonneg(v: Vec3) -> bool {
    v.is_finite() && v.min_element() >= 0.0
}

/// Checks one (material, wo) against a set of wi and sample draws.
fn check(label: &str, b: &Bsdf, wo: Vec3, wis: &[Vec3], r: &mut impl rand::Rng) {
    for &wi in wis {
        let f = b.eval(wo, wi);
        let p = b.pdf(wo, wi);
        assert!(finite_nonneg(f), "{label}: eval({wo}, {wi}) = {f}");
        assert!(p.is_finite() && p >= 0.0, "{label}: pdf({wo}, {wi}) = {p}");
    }
    for _ in 0..64 {
        let (uc, u) = (u1(r), u2(r));
        if let Some(s) = b.sample(wo, uc, u) {
            assert!(
                finite_nonneg(s.f) && finite_nonneg(s.weight),
                "{label}: sample {s:?}"
            );
            assert!(
                s.pdf.is_finite() && s.pdf > 0.0,
                "{label}: sample pdf {s:?}"
            );
            assert!(
                (s.wi.length() - 1.0).abs() < 1e-4,
                "{label}: |wi| {}",
                s.wi.length()
            );
            if !s.is_delta() {
                let f = b.eval(wo, s.wi);
                let p = b.pdf(wo, s.wi);
                let tol = |a: f32, c: f32| (a - c).abs() <= 1e-6 * a.abs().max(c.abs()) + 1e-30;
                assert!(
                    tol(p, s.pdf),
                    "{label}: sample pdf {} vs pdf() {p} (wo {wo}, wi {})",
                    s.pdf,
                    s.wi
                );
                for k in 0..3 {
                    assert!(tol(f[k], s.f[k]), "{label}: sample f {} vs eval {f}", s.f);
                }
            }
        }
    }
}

#[test]
fn sweep_alpha_and_grazing_angles() {
    let mut r = rng(21);
    let mut wis = Vec::new();
    for &c in COSINES {
        for phi in [0.0_f32, 1.0, std::f32::consts::PI] {
            wis.push(dir_from_cos(c, phi));
            wis.push(dir_from_cos(-c, phi));
        }
    }
    wis.push(Vec3::new(0.0, 0.0, 1.0));
    for t in all_templates() {
        for &a in ALPHAS {
            let json = with_alpha(t, a);
            let b = material(&json);
            for &c in COSINES {
                for sign in [1.0_f32, -1.0] {
                    let wo = dir_from_cos(sign * c, 0.3);
                    check(&json, &b, wo, &wis, &mut r);
                }
            }
        }
    }
    for json in DIFFUSE_MATERIALS {
        let b = material(json);
        for &c in COSINES {
            check(json, &b, dir_from_cos(c, 0.0), &wis, &mut r);
            check(json, &b, dir_from_cos(-c, 0.0), &wis, &mut r);
        }
    }
    // one of αx, αy zero, the other rough
    for json in [
        r#"{"bsdf":"conductor","alpha":[0.0,0.5],"fresnel":"none"}"#,
        r#"{"bsdf":"conductor","distribution":"beckmann","alpha":[0.5,1e-7],"metal":"Ag"}"#,
        r#"{"bsdf":"dielectric","alpha":[0.0,0.3]}"#,
    ] {
        let b = material(json);
        for &c in COSINES {
            check(json, &b, dir_from_cos(c, 0.7), &wis, &mut r);
        }
    }
}

#[test]
fn index_matched_interface_passes_straight_through() {
    for dist in ["ggx", "beckmann", "blinn"] {
        for fresnel in ["exact", "schlick"] {
            for a in [0.0_f32, 0.3] {
                let json = format!(
                    r#"{{"bsdf":"dielectric","distribution":"{dist}","alpha":{a},"int_ior":1.33,"ext_ior":1.33,"fresnel":"{fresnel}"}}"#
                );
                let b = material(&json);
                for c in [1e-4_f32, 0.3, 1.0] {
                    let wo = dir_from_cos(c, 0.4);
                    for uc in [0.0_f32, 0.5, 0.999] {
                        let s = b.sample(wo, uc, Vec2::splat(0.3)).expect("a sample");
                        assert!(s.is_delta() && s.is_transmission(), "{json}");
                        // η = 1: refraction is the identity up to f32 rounding of Snell's law at any cos
                        // (≲ 1e-6 for |w| = 1, 1e-5 leaves margin near grazing); the weight is (1 − F) + F = 1
                        // to ≲ 10 ulps (6e-7).
                        assert!((s.wi + wo).length() < 1e-5, "{json}: wi {} wo {wo}", s.wi);
                        assert!((s.weight - Vec3::ONE).abs().max_element() < 1e-6);
                    }
                    assert_eq!(b.eval(wo, -wo), Vec3::ZERO);
                    assert_eq!(b.eval(wo, Vec3::new(-wo.x, -wo.y, wo.z)), Vec3::ZERO);
                }
            }
        }
    }
}

#[test]
fn total_internal_reflection_reflects_everything() {
    // From inside glass past the critical angle, a smooth interface reflects with weight 1.
    let b = material(r#"{"bsdf":"dielectric","alpha":0,"int_ior":1.5}"#);
    let wo = dir_from_cos(-0.5, 0.0); // 60° > 41.8°
    for uc in [0.0_f32, 0.5, 0.99999] {
        let s = b.sample(wo, uc, Vec2::ZERO).unwrap();
        assert!(!s.is_transmission() && s.is_delta());
        // TIR: the weight F = 1 exactly in exact arithmetic, 1 ± a few ulps in f32.
        assert!((s.weight - Vec3::ONE).abs().max_element() < 1e-6);
    }
    // and η < 1 from outside (ext 1.5, int 1.0) is the same configuration
    let b = material(r#"{"bsdf":"dielectric","alpha":0,"int_ior":1.0,"ext_ior":1.5}"#);
    let s = b.sample(dir_from_cos(0.5, 0.0), 0.99, Vec2::ZERO).unwrap();
    assert!(!s.is_transmission());
}

/// Every model, distribution, masking and Fresnel mode of the schema.
fn arb_modes() -> impl Strategy<Value = (&'static str, &'static str, &'static str, &'static str)> {
    let bsdf = prop_oneof![
        Just("diffuse"),
        Just("oren_nayar"),
        Just("conductor"),
        Just("dielectric"),
        Just("plastic")
    ];
    let dist = prop_oneof![Just("ggx"), Just("beckmann"), Just("blinn")];
    let mask = prop_oneof![
        Just("smith_correlated"),
        Just("smith_separable"),
        Just("v_cavity")
    ];
    let fres = prop_oneof![Just("exact"), Just("schlick"), Just("none")];
    (bsdf, dist, mask, fres)
}

fn arb_material() -> impl Strategy<Value = String> {
    (arb_modes(), 0.0_f32..1.5, 0.0_f32..1.5, 0.2_f32..3.0, 0.0_f32..1.0, 0.0_f32..1.5)
        .prop_map(|((b, d, m, f), ax, ay, ior, rho, sigma)| {
            let alpha = if d == "blinn" { format!("{ax}") } else { format!("[{ax},{ay}]") };
            let fres = if b == "conductor" && f == "schlick" { "exact" } else { f };
            let extra = if b == "conductor" { r#","metal":"Cu""# } else { "" };
            format!(
                r#"{{"bsdf":"{b}","distribution":"{d}","masking":"{m}","fresnel":"{fres}","alpha":{alpha},"int_ior":{ior},"reflectance":{rho},"sigma":{sigma}{extra}}}"#
            )
        })
}

fn arb_dir() -> impl Strategy<Value = Vec3> {
    (-1.0_f32..=1.0, 0.0_f32..std::f32::consts::TAU).prop_map(|(z, phi)| dir_from_cos(z, phi))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn random_inputs_are_finite_and_consistent(
        json in arb_material(), wo in arb_dir(), wi in arb_dir(), uc in 0.0_f32..1.0, ux in 0.0_f32..1.0, uy in 0.0_f32..1.0
    ) {
        let b = MaterialDesc::from_json_str(&json).unwrap().build();
        let mut r = rng(1);
        check(&json, &b, wo, &[wi], &mut r);
        if let Some(s) = b.sample(wo, uc, Vec2::new(ux, uy)) {
            prop_assert!(finite_nonneg(s.weight));
        }
    }

    #[test]
    fn random_reflection_pairs_are_reciprocal(json in arb_material(), wo in arb_dir(), wi in arb_dir()) {
        prop_assume!(!json.contains("dielectric"));
        let b = MaterialDesc::from_json_str(&json).unwrap().build();
        let (a, c) = (b.eval(wo, wi), b.eval(wi, wo));
        let sup = a.abs().max(c.abs());
        // α below 0.01 puts D's relative sensitivity to rounding of m above 1e-3.
        let tol = if json.contains("\"alpha\":0.00") { 1e-2 } else { 2e-3 };
        prop_assert!(((a - c).abs() - sup * tol).max_element() <= 1e-6, "{} vs {}", a, c);
    }
}

/// A value over the schema's whole range, log-spaced so every decade is drawn, plus the range's
/// exact ends (and 0 where the schema allows it).
fn arb_log(lo: f32, hi: f32, zero: bool) -> impl Strategy<Value = f32> {
    let (l, h) = (lo.ln(), hi.ln());
    let ends = if zero {
        vec![0.0, lo, hi]
    } else {
        vec![lo, hi]
    };
    prop_oneof![
        4 => (l..=h).prop_map(f32::exp).prop_map(move |x| x.clamp(lo, hi)),
        1 => proptest::sample::select(ends),
    ]
}

/// Directions including the exact normal (z = ±1), exactly grazing (z = ±0) and near-grazing.
fn arb_dir_edges() -> impl Strategy<Value = Vec3> {
    let z = prop_oneof![
        3 => -1.0_f32..=1.0,
        1 => proptest::sample::select(vec![1.0_f32, -1.0, 0.0, -0.0, 1e-7, -1e-7, 2e-9, -2e-9, 5e-10, 1e-30]),
    ];
    (z, 0.0_f32..std::f32::consts::TAU).prop_map(|(z, phi)| dir_from_cos(z, phi))
}

/// A material anywhere in the schema's accepted ranges (`material.rs`: 0 ≤ α ≤ ALPHA_MAX,
/// every η in IOR_RANGE, 0 ≤ k ≤ K_MAX, 0 ≤ σ ≤ SIGMA_MAX), every model, distribution, masking
/// and Fresnel mode, multiscatter on or off.
fn arb_material_full_range() -> impl Strategy<Value = String> {
    use specula_brdf::material::{ALPHA_MAX, IOR_RANGE, K_MAX, SIGMA_MAX};
    let alpha = (
        arb_log(1e-7, ALPHA_MAX, true),
        arb_log(1e-7, ALPHA_MAX, true),
    );
    let ior = (
        arb_log(IOR_RANGE.0, IOR_RANGE.1, false),
        arb_log(IOR_RANGE.0, IOR_RANGE.1, false),
    );
    let cond = (
        arb_log(IOR_RANGE.0, IOR_RANGE.1, false),
        arb_log(1e-7, K_MAX, true),
    );
    let misc = (0.0_f32..=1.0, 0.0_f32..=SIGMA_MAX, any::<bool>());
    (arb_modes(), alpha, ior, cond, misc).prop_map(
        |((b, d, m, f), (ax, ay), (int, ext), (eta, k), (rho, sigma, ms))| {
            let alpha = if d == "blinn" { format!("{ax}") } else { format!("[{ax},{ay}]") };
            let fres = if b == "conductor" && f == "schlick" { "exact" } else { f };
            // Energy compensation is a conductor option only (the schema refuses it elsewhere).
            let ms = ms && b == "conductor";
            let extra = if b == "conductor" {
                format!(r#","eta":[{eta},{eta},{eta}],"k":[{k},{k},{k}]"#)
            } else {
                String::new()
            };
            format!(
                r#"{{"bsdf":"{b}","distribution":"{d}","masking":"{m}","fresnel":"{fres}","alpha":{alpha},"int_ior":{int},"ext_ior":{ext},"reflectance":{rho},"sigma":{sigma},"multiscatter":{ms}{extra}}}"#
            )
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Issue 12's property over the schema's full parameter space: every accepted material gives
    /// finite, non-negative f and pdf and finite, non-negative sample weights, for any direction
    /// pair including exactly normal and exactly grazing ones. A document the schema refuses
    /// (a combination a model does not take) is skipped, never built.
    #[test]
    fn full_schema_range_is_finite_and_non_negative(
        json in arb_material_full_range(), wo in arb_dir_edges(), wi in arb_dir_edges(),
        uc in 0.0_f32..1.0, ux in 0.0_f32..1.0, uy in 0.0_f32..1.0
    ) {
        let Ok(desc) = MaterialDesc::from_json_str(&json) else {
            return Ok(());
        };
        let b = desc.build();
        let f = b.eval(wo, wi);
        let p = b.pdf(wo, wi);
        prop_assert!(finite_nonneg(f), "{}: eval({}, {}) = {}", json, wo, wi, f);
        prop_assert!(p.is_finite() && p >= 0.0, "{}: pdf({}, {}) = {}", json, wo, wi, p);
        if let Some(s) = b.sample(wo, uc, Vec2::new(ux, uy)) {
            prop_assert!(finite_nonneg(s.f) && finite_nonneg(s.weight), "{}: sample {:?}", json, s);
            prop_assert!(s.pdf.is_finite() && s.pdf > 0.0, "{}: sample pdf {:?}", json, s);
        }
    }
}

/// The property above skips documents the schema refuses; this keeps it from passing vacuously:
/// the generator's documents must nearly all be accepted materials (refusals come only from
/// combinations a model does not take).
#[test]
fn full_range_documents_are_accepted() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = arb_material_full_range();
    let n = 2000;
    let mut refused = Vec::new();
    for _ in 0..n {
        let json = strategy.new_tree(&mut runner).unwrap().current();
        if let Err(e) = MaterialDesc::from_json_str(&json) {
            refused.push(format!("{json}: {e}"));
        }
    }
    let mut reasons: Vec<String> = refused
        .iter()
        .map(|r| r.rsplit(": ").next().unwrap_or("").to_string())
        .collect();
    reasons.sort();
    reasons.dedup();
    eprintln!("{} of {n} refused: {reasons:?}", refused.len());
    assert!(
        refused.len() * 20 <= n,
        "{} of {n} refused, e.g. {:?}",
        refused.len(),
        refused.first()
    );
}

/// Issue 12: the side of a pair is decided by the signs of the cosines, never by their product,
/// which underflows to 0 at small cosines and made Lambert, the two-sided mirroring
/// (`to_upper`) and the microfacet reflection core return 0 instead of the value. Just above
/// the horizon (`frame::COS_HORIZON` = 1e-9), at c = 2e-9 (c² = 4e-18: a product that
/// underflowed at 1e-30), the values are the c → 0 limits of the formulas, derived here:
/// - Lambert: f = ρ/π, pdf = c/π.
/// - GGX, α = 0.5, wo = (1, 0, c), wi = (0, 1, c): h = (1, 1, 2c), so m is horizontal to
///   O(c) and D(m) = 1/(π α² cos⁴θm (1 + tan²θm/α²)²) → α²/π (cos²θm tan²θm → 1);
///   Λ = (−1 + √(1 + α² tan²θ))/2 → α/(2c) − 1/2 for both directions, so G2 = 1/(1 + Λo + Λi)
///   → c/α and G1(wo) → 2c/α; f = D G2/(4c²) → α/(4π c) and the visible-normal pdf
///   D G1(wo)/(4c) → α/(2π).
///
/// The neglected terms are O(c/α) = 4e-9 relative; what is left is f32 rounding of a dozen
/// operations (≲ 1e-6), so the tolerance is 1e-5 relative. Checked through `Bsdf::eval_pdf` and
/// the batch path (16 copies: two full 8-lane blocks), on both sides of the surface.
///
/// The exact mirror pair (h = (0, 0, 2c)) and the Beckmann pairs must be finite and
/// non-negative. On the horizon (c = 5e-10 and c = 1e-30, where products of two cosines
/// underflow and the full-range test found NaN in every microfacet model) every pair is on no
/// side: f = pdf = 0, exactly.
#[test]
fn cosines_near_the_horizon_keep_their_values() {
    check_grazing_pairs(2e-9, false);
    check_grazing_pairs(5e-10, true);
    check_grazing_pairs(1e-30, true);
}

/// The pairs of [`cosines_near_the_horizon_keep_their_values`] at cosine `C`, expecting the
/// limits above, or zeros when `on_horizon`.
fn check_grazing_pairs(c: f32, on_horizon: bool) {
    use specula_brdf::batch::{Dirs, EvalPdfOut, eval_pdf_batch};
    use std::f32::consts::PI;
    #[allow(non_snake_case)]
    let C = c;
    let a: f32 = 0.5;
    let ggx = r#"{"bsdf":"conductor","distribution":"ggx","alpha":0.5,"fresnel":"none"}"#;
    let beckmann = r#"{"bsdf":"conductor","distribution":"beckmann","alpha":0.5,"fresnel":"none"}"#;
    let (x, y, mirror) = (
        Vec3::new(1.0, 0.0, C),
        Vec3::new(0.0, 1.0, C),
        Vec3::new(-1.0, 0.0, C),
    );
    // (material, wo, wi, expected (f, pdf), or None: finite and ≥ 0 only)
    type Case<'a> = (&'a str, Vec3, Vec3, Option<(f32, f32)>);
    let mut cases: [Case; 5] = [
        (
            r#"{"bsdf":"diffuse","reflectance":0.5}"#,
            x,
            Vec3::new(-0.6, 0.8, C),
            Some((0.5 / PI, C / PI)),
        ),
        (ggx, x, y, Some((a / (4.0 * PI * C), a / (2.0 * PI)))),
        (ggx, x, mirror, None),
        (beckmann, x, mirror, None),
        (beckmann, x, y, None),
    ];
    if on_horizon {
        for case in &mut cases {
            case.3 = Some((0.0, 0.0));
        }
    }
    let close = |got: f32, want: f32| (got - want).abs() <= 1e-5 * want.abs();
    let mut problems = Vec::new();
    for (json, wo, wi, want) in cases {
        let b = material(json);
        for side in [1.0_f32, -1.0] {
            let (wo, wi) = (
                Vec3::new(wo.x, wo.y, side * wo.z),
                Vec3::new(wi.x, wi.y, side * wi.z),
            );
            let (f, pdf) = b.eval_pdf(wo, wi);
            let n = 16;
            let col = |v: f32| vec![v; n];
            let (wox, woy, woz, wix, wiy, wiz) = (
                col(wo.x),
                col(wo.y),
                col(wo.z),
                col(wi.x),
                col(wi.y),
                col(wi.z),
            );
            let (mut fr, mut fg, mut fb, mut p) = (col(0.0), col(0.0), col(0.0), col(0.0));
            eval_pdf_batch(
                &b,
                Dirs {
                    x: &wox,
                    y: &woy,
                    z: &woz,
                },
                Dirs {
                    x: &wix,
                    y: &wiy,
                    z: &wiz,
                },
                EvalPdfOut {
                    f: [&mut fr, &mut fg, &mut fb],
                    pdf: &mut p,
                },
            )
            .expect("batch");
            let mut got = vec![("eval_pdf", f, pdf)];
            for k in 0..n {
                got.push(("batch", Vec3::new(fr[k], fg[k], fb[k]), p[k]));
            }
            for (path, f, pdf) in got {
                let ok = match want {
                    Some((f_want, pdf_want)) => {
                        (0..3).all(|c| close(f[c], f_want)) && close(pdf, pdf_want)
                    }
                    None => finite_nonneg(f) && pdf.is_finite() && pdf >= 0.0,
                };
                if !ok {
                    problems.push(format!(
                        "c {C:e} {json} {path} wo {wo:?} wi {wi:?}: f {f} pdf {pdf:e}, expected {want:?}"
                    ));
                }
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}
