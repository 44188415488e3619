//! Material simplification: each substitution is taken when (and only when) its error against
//! the full model is below TOL, and the error it reports holds up under a finer, independent
//! quadrature.

use specula_brdf::masking::Masking;
use specula_brdf::simplify::{Constraints, STRATA, desc_error, simplify};
use specula_brdf::{Bsdf, MaterialDesc};

/// Every model costs the same: the tests of the error logic must not depend on timings (the
/// cost rule has its own test below).
fn flat(_: &Bsdf) -> f64 {
    1.0
}

fn mat(json: &str) -> MaterialDesc {
    MaterialDesc::from_json_str(json).unwrap()
}

/// The changes `simplify` accepted.
fn accepted(json: &str, tol: f64, c: Constraints) -> (MaterialDesc, Vec<&'static str>) {
    let d = mat(json);
    let s = simplify(&d, tol, &c, STRATA, flat);
    // The final model's error, re-measured with twice the strata per axis (other jitter, 4×
    // the samples): the stratified estimates differ by their quadrature noise, well under 10 %
    // of TOL at these sample counts (the approximation chart's estimates at 96² vs 192² agree
    // to < 2 %), so the re-measured error stays below 1.1 TOL.
    let e = desc_error(&d, &s.desc, 2 * STRATA);
    assert!(
        e.shape < 1.1 * tol && e.albedo < 1.1 * tol,
        "{json} at tol {tol}: simplified to {:?} with error {e:?} (reported {:?})",
        s.desc,
        s.error()
    );
    for d in &s.decisions {
        assert_eq!(d.accepted, d.within(tol) && !d.slower(), "{d:?}");
    }
    let names = s
        .decisions
        .iter()
        .filter(|d| d.accepted)
        .map(|d| d.change)
        .collect();
    (s.desc, names)
}

#[test]
fn oren_nayar_becomes_lambert_only_at_small_sigma() {
    let (d, a) = accepted(
        r#"{"bsdf":"oren_nayar","reflectance":0.8,"sigma":0.05}"#,
        0.05,
        Constraints::default(),
    );
    assert_eq!(a, ["Oren–Nayar → Lambert"]);
    assert_eq!(d.bsdf, specula_brdf::BsdfKind::Diffuse);
    let (d, a) = accepted(
        r#"{"bsdf":"oren_nayar","reflectance":0.8,"sigma":0.5}"#,
        0.05,
        Constraints::default(),
    );
    assert!(a.is_empty(), "σ = 0.5 is far from Lambert: {a:?}");
    assert_eq!(d.bsdf, specula_brdf::BsdfKind::OrenNayar);
}

#[test]
fn a_nearly_smooth_conductor_becomes_a_delta_a_rough_one_does_not() {
    let (d, a) = accepted(
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.003}"#,
        0.02,
        Constraints::default(),
    );
    assert!(a.contains(&"rough lobe → delta (α = 0)"), "{a:?}");
    assert_eq!(d.alpha, [0.0; 2]);
    let (d, a) = accepted(
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.3}"#,
        0.02,
        Constraints::default(),
    );
    assert!(!a.contains(&"rough lobe → delta (α = 0)"), "{a:?}");
    assert_eq!(d.alpha, [0.3; 2]);
    // A roughness texture pins α: no delta even when it would be within TOL.
    let (d, a) = accepted(
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.003}"#,
        0.02,
        Constraints {
            fixed_alpha: true,
            ..Constraints::default()
        },
    );
    assert!(!a.contains(&"rough lobe → delta (α = 0)"), "{a:?}");
    assert_eq!(d.alpha, [0.003; 2]);
}

#[test]
fn schlick_for_glass_depends_on_tol() {
    let json = r#"{"bsdf":"dielectric","alpha":0.2,"int_ior":1.5}"#;
    let (d, a) = accepted(json, 0.05, Constraints::default());
    assert!(a.contains(&"exact Fresnel → Schlick"), "{a:?}");
    assert_eq!(d.fresnel, specula_brdf::fresnel::FresnelMode::Schlick);
    // Schlick's R(θ) misses the exact one by > 10⁻³ near grazing (the albedo changes by
    // ΔR (1 − 1/η²)), so at TOL = 10⁻³ exact Fresnel must stay.
    let (d, a) = accepted(json, 1e-3, Constraints::default());
    assert!(!a.contains(&"exact Fresnel → Schlick"), "{a:?}");
    assert_eq!(d.fresnel, specula_brdf::fresnel::FresnelMode::Exact);
}

#[test]
fn separable_masking_and_single_scattering_at_low_alpha_only() {
    // At α = 0.02 the single-scattering loss is ≈ 2 % at the most grazing view (μo = 1/16,
    // where Λ ≈ 1/(4 (α tan θo)²)), within 5 %.
    let low = r#"{"bsdf":"conductor","metal":"Cu","alpha":0.02,"multiscatter":true}"#;
    let (d, a) = accepted(low, 0.05, Constraints::default());
    assert!(a.contains(&"Smith correlated → separable"), "{a:?}");
    assert!(a.contains(&"multiscatter → single scattering"), "{a:?}");
    assert!(!d.multiscatter);
    // At α = 1 single scattering loses ≈ 40 % of the energy at grazing (Kulla & Conty 2017
    // fig. 2) and separable masking differs by several %: neither is within 1 %.
    let high = r#"{"bsdf":"conductor","metal":"Cu","alpha":1.0,"multiscatter":true}"#;
    let (d, a) = accepted(high, 0.01, Constraints::default());
    assert!(!a.contains(&"multiscatter → single scattering"), "{a:?}");
    assert!(!a.contains(&"Smith correlated → separable"), "{a:?}");
    assert!(d.multiscatter);
}

#[test]
fn a_slower_substitution_is_refused_even_within_tol() {
    // Separable masking within TOL (as above) but made to cost twice as much: refused; the
    // multiscatter drop after it is still taken.
    let d = mat(r#"{"bsdf":"conductor","metal":"Cu","alpha":0.02,"multiscatter":true}"#);
    let cost = |b: &Bsdf| match b {
        Bsdf::Conductor(c) if c.masking == Masking::SmithSeparable => 2.0,
        _ => 1.0,
    };
    let s = simplify(&d, 0.05, &Constraints::default(), STRATA, cost);
    let sep = s
        .decisions
        .iter()
        .find(|x| x.change == "Smith correlated → separable")
        .expect("tried");
    assert!(sep.within(0.05) && sep.slower() && !sep.accepted, "{sep:?}");
    assert_eq!(s.desc.masking, Masking::SmithCorrelated);
    assert!(!s.desc.multiscatter, "{:?}", s.decisions);
}
