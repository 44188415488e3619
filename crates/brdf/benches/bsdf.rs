//! ns per `eval`, per fused `eval_pdf` and per `sample` for every model (criterion). Run:
//! `cargo bench -p specula-brdf`.
//! Figures are recorded in docs/PERFORMANCE.md.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use specula_brdf::bench::MODELS;
use specula_brdf::{Bxdf, MaterialDesc};
use std::hint::black_box;

/// 256 fixed direction pairs (a golden-ratio spiral; no RNG in the timed loop).
fn pairs() -> Vec<(Vec3, Vec3, Vec2)> {
    (0..256)
        .map(|i| {
            let f = i as f32;
            let z = 0.05 + 0.9 * ((f * 0.618_034) % 1.0);
            let phi = f * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            let wo = Vec3::new(s * phi.cos(), s * phi.sin(), z);
            let wi = Vec3::new(
                -s * (phi * 1.3).cos(),
                s * (phi * 1.3).sin(),
                (z * 1.7) % 1.0 + 0.01,
            )
            .normalize();
            (
                wo,
                wi,
                Vec2::new((f * 0.754_877) % 1.0, (f * 0.569_840) % 1.0),
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let ps = pairs();
    let mut eval = c.benchmark_group("eval");
    for (name, json) in MODELS {
        let b = MaterialDesc::from_json_str(json)
            .expect("bench material")
            .build();
        eval.bench_with_input(BenchmarkId::from_parameter(name), &b, |bn, b| {
            let mut i = 0;
            bn.iter(|| {
                let (wo, wi, _) = ps[i & 255];
                i += 1;
                black_box(b.eval(black_box(wo), black_box(wi)))
            })
        });
    }
    eval.finish();
    let mut eval_pdf = c.benchmark_group("eval_pdf");
    for (name, json) in MODELS {
        let b = MaterialDesc::from_json_str(json)
            .expect("bench material")
            .build();
        eval_pdf.bench_with_input(BenchmarkId::from_parameter(name), &b, |bn, b| {
            let mut i = 0;
            bn.iter(|| {
                let (wo, wi, _) = ps[i & 255];
                i += 1;
                black_box(b.eval_pdf(black_box(wo), black_box(wi)))
            })
        });
    }
    eval_pdf.finish();
    let mut sample = c.benchmark_group("sample");
    for (name, json) in MODELS {
        let b = MaterialDesc::from_json_str(json)
            .expect("bench material")
            .build();
        sample.bench_with_input(BenchmarkId::from_parameter(name), &b, |bn, b| {
            let mut i = 0;
            bn.iter(|| {
                let (wo, _, u) = ps[i & 255];
                i += 1;
                black_box(b.sample(black_box(wo), 0.5, black_box(u)))
            })
        });
    }
    sample.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
