//! The batch API computes the scalar functions' values.
//!
//! Tolerance: 0 ulp. The lane kernels are the scalar kernels instantiated on 16 lanes (the
//! AVX-512 clone) or 8 (the others; 1 003 pairs leave a padded tail for both), every
//! lane operation is one correctly rounded IEEE-754 operation in the same order (no FMA
//! contraction, min/max/select with the same rule on both types), whatever instruction set
//! multiversion picked; a scalar-loop model calls the very same function. So each f channel
//! and the pdf must agree bit for bit (compared with `to_bits`, NaN included — none is
//! expected, and a NaN would also fail the finiteness check).

use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use specula_brdf::batch::{
    DirBuf, EvalPdfBuf, SampleIn, eval_pdf_batch, eval_pdf_batch_par, has_lane_kernel,
    sample_batch, sample_batch_par,
};
use specula_brdf::bench::MODELS;
use specula_brdf::{Bsdf, Bxdf, MaterialDesc};

/// Extra cases for the lane kernels: anisotropic, tiny α (clamped to MIN_ALPHA on one axis),
/// F = 1, IORs at the bottom of the schema range and η = 1 + 0i, a smooth lobe (zeros), and
/// plastics (Beckmann coat with coloured base, anisotropic coat over ρ = 0, a Schlick coat that
/// has no lane kernel).
const EXTRA: &[&str] = &[
    r#"{"bsdf":"conductor","alpha":[0.05,0.6],"metal":"Cu"}"#,
    r#"{"bsdf":"conductor","alpha":[0.002,0.0],"metal":"Ag"}"#,
    r#"{"bsdf":"conductor","alpha":0.9,"fresnel":"none"}"#,
    r#"{"bsdf":"conductor","alpha":0.2,"eta":[1.0,0.001,1.5],"k":[0,0,0.001]}"#,
    r#"{"bsdf":"conductor","alpha":0.0,"metal":"Au"}"#,
    r#"{"bsdf":"diffuse","reflectance":[0.2,0.5,0.9]}"#,
    r#"{"bsdf":"conductor","distribution":"beckmann","alpha":[0.02,0.8],"metal":"Cu"}"#,
    r#"{"bsdf":"dielectric","alpha":[0.05,0.5],"int_ior":1.33}"#,
    r#"{"bsdf":"dielectric","distribution":"beckmann","alpha":0.002,"int_ior":1.0,"ext_ior":1.5}"#,
    r#"{"bsdf":"dielectric","alpha":0.4,"int_ior":1.0001}"#,
    r#"{"bsdf":"plastic","distribution":"beckmann","alpha":0.5,"reflectance":[0.1,0.6,1.0]}"#,
    r#"{"bsdf":"plastic","alpha":[0.02,0.7],"reflectance":0.0,"int_ior":1.9}"#,
    r#"{"bsdf":"plastic","alpha":0.3,"reflectance":0.5,"fresnel":"schlick"}"#,
];

fn bsdfs() -> Vec<(String, Bsdf)> {
    MODELS
        .iter()
        .map(|(_, j)| *j)
        .chain(EXTRA.iter().copied())
        .map(|j| {
            let d = MaterialDesc::from_json_str(j).unwrap_or_else(|e| panic!("{j}: {e}"));
            (j.to_string(), d.build())
        })
        .collect()
}

/// Directions uniform on the sphere plus exact poles, horizon and coincident pairs; 1003
/// pairs (not a multiple of 8, so the padded tail is exercised).
fn pairs() -> (DirBuf, DirBuf) {
    let mut r = rand_pcg::Pcg64::seed_from_u64(13);
    let mut sphere = move || {
        let z: f32 = 1.0 - 2.0 * r.r#gen::<f32>();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * r.r#gen::<f32>();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    };
    let mut wo = DirBuf::default();
    let mut wi = DirBuf::default();
    let special = [
        (Vec3::Z, Vec3::Z),
        (Vec3::Z, -Vec3::Z),
        (Vec3::X, Vec3::Z),
        (Vec3::new(0.6, 0.0, 0.8), Vec3::new(-0.6, 0.0, 0.8)),
        (Vec3::new(0.6, 0.0, -0.8), Vec3::new(0.6, 0.0, -0.8)),
    ];
    for (a, b) in special {
        wo.push(a);
        wi.push(b);
    }
    for _ in 0..998 {
        wo.push(sphere());
        wi.push(sphere());
    }
    (wo, wi)
}

#[test]
fn eval_pdf_batch_equals_scalar_bit_for_bit() {
    let all = bsdfs();
    assert!(all.iter().filter(|(_, b)| has_lane_kernel(b)).count() >= 16);
    let (wo, wi) = pairs();
    let n = wo.len();
    for (name, b) in &all {
        let mut one = EvalPdfBuf::zeros(n);
        eval_pdf_batch(b, wo.as_dirs(), wi.as_dirs(), one.as_out()).unwrap();
        let mut par = EvalPdfBuf::zeros(n);
        eval_pdf_batch_par(b, wo.as_dirs(), wi.as_dirs(), par.as_out()).unwrap();
        assert_eq!(one, par, "{name}: parallel differs from one thread");
        for j in 0..n {
            let (o, i) = (
                Vec3::new(wo.x[j], wo.y[j], wo.z[j]),
                Vec3::new(wi.x[j], wi.y[j], wi.z[j]),
            );
            let (f, p) = b.eval_pdf(o, i);
            let (bf, bp) = one.get(j);
            assert!(
                bf.is_finite() && bp.is_finite() && bp >= 0.0,
                "{name} {o} {i}"
            );
            assert!(bf.min_element() >= 0.0, "{name} {o} {i}: {bf}");
            for c in 0..3 {
                assert_eq!(
                    bf[c].to_bits(),
                    f[c].to_bits(),
                    "{name} {o} {i}: f {bf} vs {f}"
                );
            }
            assert_eq!(bp.to_bits(), p.to_bits(), "{name} {o} {i}: pdf {bp} vs {p}");
            // And the fused call is exactly eval and pdf.
            assert_eq!(b.eval(o, i), f, "{name}");
            assert_eq!(b.pdf(o, i).to_bits(), p.to_bits(), "{name}");
        }
    }
}

#[test]
fn sample_batch_equals_scalar() {
    let (wo, _) = pairs();
    let n = wo.len();
    let mut r = rand_pcg::Pcg64::seed_from_u64(5);
    let uc: Vec<f32> = (0..n).map(|_| r.r#gen()).collect();
    let u0: Vec<f32> = (0..n).map(|_| r.r#gen()).collect();
    let u1: Vec<f32> = (0..n).map(|_| r.r#gen()).collect();
    let inp = SampleIn {
        wo: wo.as_dirs(),
        uc: &uc,
        u0: &u0,
        u1: &u1,
    };
    for (name, b) in bsdfs() {
        let one = sample_batch(&b, inp).unwrap();
        assert_eq!(one, sample_batch_par(&b, inp).unwrap(), "{name}");
        for j in 0..n {
            let o = Vec3::new(wo.x[j], wo.y[j], wo.z[j]);
            let want = b.sample(o, uc[j], Vec2::new(u0[j], u1[j]));
            assert_eq!(one.get(j), want, "{name} element {j}");
        }
    }
}
