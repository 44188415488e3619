//! Reciprocity: f(wo, wi) = f(wi, wo) for every reflection model, and generalized reciprocity
//! for radiance-mode transmission, f(wo, wi)/η(wo side)² = f(wi, wo)/η(wi side)².
//!
//! Tolerance: both orders evaluate the same f32 expressions with the arguments swapped; the
//! half vector differs by rounding only (|δm| ≲ 4 ulp), which moves D by a relative
//! |∂ln D/∂m|·δm ≤ (2/α²)·5e-7 — at most 1.3e-4 for the smallest α tested here (0.1) — so
//! the bound is 2e-4 relative (plus 1e-6 absolute for values near 0).

mod common;
use common::*;
use glam::Vec3;
use specula_brdf::{Bsdf, Bxdf};

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 2e-4 * a.abs().max(b.abs()) + 1e-6
}

#[test]
fn reflection_models_are_reciprocal() {
    let mut templates: Vec<String> = Vec::new();
    for t in REFLECTION_TEMPLATES {
        for a in [0.1_f32, 0.4, 1.0] {
            templates.push(with_alpha(t, a));
        }
    }
    for t in ANISO_TEMPLATES {
        templates.push(with_aniso(t, 0.15));
    }
    templates.extend(DIFFUSE_MATERIALS.iter().map(|s| s.to_string()));
    let mut r = rng(11);
    for json in &templates {
        let b = material(json);
        for _ in 0..3000 {
            let wo = uniform_sphere(&mut r);
            let mut wi = uniform_sphere(&mut r);
            if wi.z * wo.z < 0.0 {
                wi.z = -wi.z;
            }
            let (a, c) = (b.eval(wo, wi), b.eval(wi, wo));
            for k in 0..3 {
                assert!(
                    close(a[k], c[k]),
                    "{json}: f(wo,wi)={a} f(wi,wo)={c} wo={wo} wi={wi}"
                );
            }
        }
    }
}

#[test]
fn transmission_obeys_generalized_reciprocity() {
    let mut r = rng(12);
    for t in DIELECTRIC_TEMPLATES {
        for a in [0.1_f32, 0.4, 1.0] {
            let json = with_alpha(t, a);
            let b = material(&json);
            let Bsdf::Dielectric(d) = &b else {
                unreachable!()
            };
            // η(side) with the outside (+z) at 1 and the inside at η: only ratios matter.
            let eta_side = |w: Vec3| if w.z > 0.0 { 1.0 } else { d.eta };
            for _ in 0..5000 {
                let wo = uniform_sphere(&mut r);
                let wi = uniform_sphere(&mut r);
                let lhs = b.eval(wo, wi).x / (eta_side(wo) * eta_side(wo));
                let rhs = b.eval(wi, wo).x / (eta_side(wi) * eta_side(wi));
                assert!(close(lhs, rhs), "{json}: {lhs} vs {rhs} wo={wo} wi={wi}");
            }
        }
    }
}

/// f is exactly 0 for a reflection model when wo and wi are on opposite sides.
#[test]
fn reflection_models_do_not_transmit() {
    let mut r = rng(13);
    for t in REFLECTION_TEMPLATES {
        let b = material(&with_alpha(t, 0.3));
        for _ in 0..500 {
            let wo = uniform_sphere(&mut r);
            let mut wi = uniform_sphere(&mut r);
            if wi.z * wo.z > 0.0 {
                wi.z = -wi.z;
            }
            assert_eq!(b.eval(wo, wi), Vec3::ZERO);
            assert_eq!(b.pdf(wo, wi), 0.0);
        }
    }
}
