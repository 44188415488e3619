//! Microfacet identities, per distribution, isotropic and anisotropic:
//! ∫ D(m) (m·n) dm = 1 (normalisation) and ∫ G1(wo, m) max(0, wo·m) D(m) dm = wo·n
//! (projected area, Heitz 2014 eq. 17 — which also checks the exact Smith Λ of each
//! distribution, including the Blinn–Phong quadrature).
//!
//! Quadrature, deterministic, in f64: m = (θ, φ) with θ = atan(s·tan(πx/2)) mapping x ∈ [0, 1)
//! so the nodes concentrate where D lives (s = the larger α), 4000 midpoint nodes in x and 256
//! in φ. Tolerance 2e-3: the midpoint rule's error for this smooth integrand is far smaller
//! (checked: halving the grid changes the sums by < 1e-4), the rest is f32 evaluation of D.

use glam::Vec3;
use specula_brdf::microfacet::{DistributionKind, LambdaMode, Microfacet};

fn integrate(mf: &Microfacet, f: impl Fn(Vec3) -> f64) -> f64 {
    let s = mf.alpha_x.max(mf.alpha_y) as f64;
    let (nx, np) = (4000, 256);
    let mut sum = 0.0;
    for i in 0..nx {
        let x = (i as f64 + 0.5) / nx as f64;
        let t = (std::f64::consts::FRAC_PI_2 * x).tan();
        let theta = (s * t).atan();
        // dθ/dx = s (π/2) sec²(πx/2) / (1 + s² t²)
        let sec2 = 1.0 + t * t;
        let dtheta = s * std::f64::consts::FRAC_PI_2 * sec2 / (1.0 + s * s * t * t) / nx as f64;
        let (st, ct) = theta.sin_cos();
        let mut ring = 0.0;
        for j in 0..np {
            let phi = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / np as f64;
            let m = Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32);
            ring += f(m);
        }
        sum += ring * st * dtheta * 2.0 * std::f64::consts::PI / np as f64;
    }
    sum
}

fn cases() -> Vec<Microfacet> {
    let mut v = Vec::new();
    for kind in [
        DistributionKind::Ggx,
        DistributionKind::Beckmann,
        DistributionKind::Blinn,
    ] {
        for a in [0.05_f32, 0.2, 0.5, 1.0] {
            v.push(Microfacet::new(kind, a, a));
        }
        if kind != DistributionKind::Blinn {
            v.push(Microfacet::new(kind, 0.1, 0.4));
            v.push(Microfacet::new(kind, 0.6, 0.2));
        }
    }
    v.push(Microfacet::new(DistributionKind::Beckmann, 0.3, 0.3).with_lambda(LambdaMode::Walter));
    v
}

#[test]
fn ndf_is_normalised() {
    for mf in cases() {
        let s = integrate(&mf, |m| mf.d(m) as f64 * m.z as f64);
        // GGX has a heavy tail: with x up to 1 − 1/8000, the missed mass is < 1e-4.
        assert!((s - 1.0).abs() < 2e-3, "{mf:?}: ∫D cos = {s}");
    }
}

#[test]
fn projected_area_identity_holds() {
    for mf in cases() {
        // Walter's rational Λ is an approximation (within ~1% of G1): a looser bound.
        let tol = if mf.lambda_mode == LambdaMode::Walter {
            1.5e-2
        } else {
            2e-3
        };
        for theta in [0.0_f32, 20.0, 45.0, 70.0, 85.0] {
            for phi in [0.0_f32, 50.0] {
                let (t, p) = (theta.to_radians(), phi.to_radians());
                let wo = Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
                let g1 = mf.g1(wo) as f64;
                let s = integrate(&mf, |m| g1 * (wo.dot(m).max(0.0) as f64) * mf.d(m) as f64);
                let rel = (s - wo.z as f64).abs() / wo.z as f64;
                assert!(rel < tol, "{mf:?} θ={theta} φ={phi}: {s} vs {}", wo.z);
            }
        }
    }
}
