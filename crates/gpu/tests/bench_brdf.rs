//! The GPU figure of `specula bench brdf --gpu` evaluates what it claims: the kernel's f and pdf
//! (the fused WGSL `bsdf_eval_pdf`) agree with the CPU `Bsdf::eval_pdf` on every bench model.
//!
//! Tolerance: the conformance suite's, [`TOLERANCE`] relative on every value above
//! [`ZERO_FLOOR`] (both twins are f32 implementations of the same formulas; the conformance
//! suite's derivation and its 100 000-record runs on lavapipe bound their difference there).

mod adapter;

use glam::Vec3;
use rand::{Rng, SeedableRng};
use specula_brdf::MaterialDesc;
use specula_brdf::bench::MODELS;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_gpu::conformance::{TOLERANCE, ZERO_FLOOR};

#[test]
fn gpu_bench_kernel_matches_cpu_eval_pdf() {
    let Some(ctx) = adapter::context_for("gpu_bench_kernel_matches_cpu_eval_pdf") else {
        return;
    };
    let mut r = rand_pcg::Pcg64::seed_from_u64(5);
    let mut sphere = move || {
        let z: f32 = 1.0 - 2.0 * r.r#gen::<f32>();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * r.r#gen::<f32>();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    };
    let pairs: Vec<(Vec3, Vec3)> = (0..3001).map(|_| (sphere(), sphere())).collect();
    for (name, json) in MODELS {
        let bsdf = MaterialDesc::from_json_str(json).expect(name).build();
        let mat = GpuMaterial::from_bsdf(&bsdf);
        let run = specula_gpu::bench_brdf::run(&ctx, &mat, &pairs, 1).expect(name);
        assert_eq!(run.results.len(), pairs.len());
        assert!(run.mevals > 0.0 && run.mevals.is_finite(), "{name}");
        let mut worst = 0.0_f64;
        for ((wo, wi), g) in pairs.iter().zip(&run.results) {
            let (f, p) = bsdf.eval_pdf(*wo, *wi);
            for (c, g) in [f.x, f.y, f.z, p].iter().zip(g) {
                let (c, g) = (f64::from(*c), f64::from(*g));
                assert!(g.is_finite() && g >= 0.0, "{name}: GPU value {g}");
                let m = c.abs().max(g.abs());
                if m > ZERO_FLOOR {
                    worst = worst.max((c - g).abs() / m);
                }
            }
        }
        assert!(
            worst <= TOLERANCE,
            "{name}: worst relative difference {worst:.3e}"
        );
    }
}
