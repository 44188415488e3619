//! Estimator tests on a scene with an area light, a constant environment, a diffuse floor and
//! ball and a rough conductor ball: NEE + MIS against BSDF sampling only and against light
//! sampling only, convergence rate, determinism.

mod render_common;

use render_common::{Renderer, context, lit_scene, settings};
use specula_gpu::pathtrace::{RenderImage, RenderSettings, luminance};
use std::time::Duration;

const W: u32 = 32;
const H: u32 = 24;

/// Per-block (8×8 pixels) luminance means and their squared standard errors, from the
/// per-pixel sample variances: SE²_block = Σ_i s_i²/n / P² over the block's P pixels.
fn blocks(img: &RenderImage) -> Vec<(f64, f64)> {
    let mean = img.mean();
    let var = img.luminance_variance();
    let n = f64::from(img.spp);
    let mut out = Vec::new();
    for by in 0..img.height / 8 {
        for bx in 0..img.width / 8 {
            let (mut m, mut v) = (0.0, 0.0);
            for y in 0..8 {
                for x in 0..8 {
                    let i = ((by * 8 + y) * img.width + bx * 8 + x) as usize;
                    m += f64::from(luminance(mean[i]));
                    v += f64::from(var[i]) / n;
                }
            }
            out.push((m / 64.0, v / (64.0 * 64.0)));
        }
    }
    out
}

/// NEE + MIS and BSDF-only sampling estimate the same integral: per 8×8 block the two means
/// differ by less than 4.5 combined standard errors (12 blocks; a two-sided 4.5σ bound has a
/// per-block false alarm of 7e-6, so the family-wise rate stays below 1e-4 even allowing for
/// the t-like tails of estimated variances), and the image means per channel agree within
/// 4.5 SE of the difference (image SE from the summed pixel variances).
#[test]
fn nee_mis_matches_bsdf_sampling() {
    let Some(ctx) = context() else { return };
    let r = Renderer::new(ctx, &lit_scene());
    let nee = r.render(&settings(W, H, 256, 6, 11));
    let bsdf = r.render(&RenderSettings {
        nee: false,
        ..settings(W, H, 1024, 6, 12)
    });
    let (a, b) = (blocks(&nee), blocks(&bsdf));
    for (k, ((ma, va), (mb, vb))) in a.iter().zip(&b).enumerate() {
        let z = (ma - mb) / (va + vb).sqrt().max(1e-12);
        println!("block {k}: NEE {ma:.4} BSDF {mb:.4} z {z:+.2}");
        // 4.5σ two-sided per block (see the doc comment above: family-wise < 1e-4).
        assert!(z.abs() < 4.5, "block {k}: NEE {ma} vs BSDF {mb}, z = {z}");
    }
    let se2 = |img: &RenderImage| {
        img.luminance_variance()
            .iter()
            .map(|v| f64::from(*v))
            .sum::<f64>()
            / f64::from(img.spp)
            / (img.sum.len() as f64).powi(2)
    };
    let (ya, yb) = (
        blocks(&nee).iter().map(|b| b.0).sum::<f64>(),
        blocks(&bsdf).iter().map(|b| b.0).sum::<f64>(),
    );
    let se = (se2(&nee) + se2(&bsdf)).sqrt() * a.len() as f64;
    println!("image luminance sum over blocks: NEE {ya:.4} BSDF {yb:.4} (SE {se:.4})");
    assert!((ya - yb).abs() < 4.5 * se, "image: NEE {ya} vs BSDF {yb}");
    // NEE must also reduce the noise per sample on this scene (the point of it): compare the
    // mean per-sample variance (SE² × spp).
    let per_sample = |img: &RenderImage| se2(img) * f64::from(img.spp);
    assert!(
        per_sample(&nee) < per_sample(&bsdf),
        "NEE variance {} ≥ BSDF-only {}",
        per_sample(&nee),
        per_sample(&bsdf)
    );

    // Light sampling only (no MIS weights: emitters reached by a BSDF sample count 0) is a
    // third unbiased estimator of the same image: per block it must agree with MIS and with
    // BSDF-only sampling by the same 4.5σ bound (24 more comparisons; family-wise < 2e-4).
    let light = r.render(&RenderSettings {
        light_only: true,
        ..settings(W, H, 256, 6, 13)
    });
    let c = blocks(&light);
    for (k, (mc, vc)) in c.iter().enumerate() {
        for (name, (m, v)) in [("MIS", a[k]), ("BSDF", b[k])] {
            let z = (mc - m) / (vc + v).sqrt().max(1e-12);
            println!("block {k}: light-only {mc:.4} {name} {m:.4} z {z:+.2}");
            assert!(
                z.abs() < 4.5,
                "block {k}: light-only {mc} vs {name} {m}, z = {z}"
            );
        }
    }
    // And the flag reaches the kernel: with the same seed the two strategies draw the same
    // random numbers and trace the same paths, so only the weights can make them differ.
    let same_seed = |light_only| {
        r.render(&RenderSettings {
            light_only,
            ..settings(W, H, 16, 6, 11)
        })
        .sum
    };
    assert_ne!(
        same_seed(true),
        same_seed(false),
        "light-only rendered the MIS image"
    );
}

/// RMSE against a high-spp reference falls as 1/√spp. The reference (2048 spp, another seed)
/// has its own noise, known per pixel (s_i²/n_ref), which is subtracted from each MSE:
/// E[MSE(n)] = σ̄²/n + σ̄²_ref/n_ref. The slope of log RMSE against log spp over 8…512 spp
/// (a factor 64; below 8 spp the rare bright paths off the glossy ball make the RMSE
/// heavier-tailed than the 1/√n regime) must lie in [−0.6, −0.4]: each MSE is a mean over 768
/// pixels, whose relative standard error (heavy-tailed pixels included) is ≲ 10%, i.e. ≲ 5% on
/// the RMSE, and a 5% error at either end of a ln 64 = 4.16 baseline moves the slope by
/// ≤ 0.05/4.16·√2 ≈ 0.02; ±0.1 leaves a margin of about 5 such errors.
///
/// The 1/√n premise holds for independent samples, so the reference and the slope renders use
/// `independent: true` (the kernel's estimator with the pcg4d hash alone). The default
/// Owen-scrambled Sobol sampler converges faster (slope ≈ −0.7 here, measured), so it is held
/// to "never worse than independent sampling": at each level its RMSE against the same
/// reference must be ≤ 1.2 × the independent render's — two RMSEs with ≲ 5% relative error
/// each differ by ≲ 7% (1σ), so 1.2 is ≈ 3σ; a sampler whose draws were correlated or biased
/// (an error floor) would exceed it by 512 spp.
#[test]
fn rmse_falls_as_inverse_sqrt_spp() {
    let Some(ctx) = context() else { return };
    let r = Renderer::new(ctx, &lit_scene());
    let mc = |spp, seed| RenderSettings {
        independent: true,
        ..settings(W, H, spp, 6, seed)
    };
    let reference = r.render(&mc(2048, 99));
    let ref_noise: f64 = reference
        .luminance_variance()
        .iter()
        .map(|v| f64::from(*v) / f64::from(reference.spp))
        .sum::<f64>()
        / reference.sum.len() as f64;
    let mut pts = Vec::new();
    for spp in [8u32, 32, 128, 512] {
        let img = r.render(&mc(spp, 5));
        let mse = img.rmse(&reference).powi(2) - ref_noise;
        let sobol = r.render(&settings(W, H, spp, 6, 5)).rmse(&reference);
        println!(
            "{spp:>4} spp: RMSE {:.5} (corrected {:.5}), Sobol {sobol:.5}",
            img.rmse(&reference),
            mse.max(0.0).sqrt()
        );
        assert!(
            sobol <= 1.2 * img.rmse(&reference),
            "{spp} spp: Sobol RMSE {sobol} above independent {}",
            img.rmse(&reference)
        );
        assert!(mse > 0.0, "{spp} spp: MSE below the reference noise");
        pts.push((f64::from(spp).ln(), 0.5 * mse.ln()));
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("log-log slope {slope:.3}");
    assert!((-0.6..=-0.4).contains(&slope), "slope {slope}");
}

/// Same seed and spp → the same image bit for bit, whatever the dispatch batching (a 1 ms
/// target splits the image into one-row tiles of one sample; a 10 s target renders all
/// samples of the whole image in one dispatch); another seed gives another image.
#[test]
fn renders_are_deterministic() {
    let Some(ctx) = context() else { return };
    let r = Renderer::new(ctx, &lit_scene());
    let base = settings(W, H, 8, 8, 7);
    let a = r.render(&base);
    let b = r.render(&RenderSettings {
        dispatch_target: Duration::from_millis(1),
        ..base
    });
    let c = r.render(&RenderSettings {
        dispatch_target: Duration::from_secs(10),
        ..base
    });
    let bits =
        |img: &RenderImage| -> Vec<u32> { img.sum.iter().flatten().map(|x| x.to_bits()).collect() };
    assert_eq!(bits(&a), bits(&b), "batching changed the image");
    assert_eq!(bits(&a), bits(&c), "batching changed the image");
    let d = r.render(&RenderSettings { seed: 8, ..base });
    let differing = bits(&a)
        .iter()
        .zip(bits(&d))
        .filter(|(x, y)| **x != *y)
        .count();
    assert!(
        differing > a.sum.len(),
        "another seed changed only {differing} values"
    );
}

/// Sobol direction numbers v_1 … v_32 (32-bit fixed point) of the primitive polynomial of
/// degree `s` with inner coefficients `a` (bit s−1−i = a_i) and initial `m` (Bratley & Fox
/// 1988: m_k = 2 a_1 m_{k−1} ⊕ … ⊕ 2^{s−1} a_{s−1} m_{k−s+1} ⊕ 2^s m_{k−s} ⊕ m_{k−s},
/// v_k = m_k · 2^{32−k}).
fn sobol_directions(s: usize, a: u32, m0: &[u32]) -> [u32; 32] {
    let mut m: Vec<u64> = m0.iter().map(|&x| u64::from(x)).collect();
    for k in s..32 {
        let mut v = m[k - s] ^ (m[k - s] << s);
        for i in 1..s {
            if (a >> (s - 1 - i)) & 1 == 1 {
                v ^= m[k - i] << i;
            }
        }
        m.push(v);
    }
    std::array::from_fn(|k| ((m[k] << (31 - k)) & 0xffff_ffff) as u32)
}

/// `SOBOL_NIBBLES` in shaders/common/rng.wgsl is exactly the XOR table of the Joe & Kuo
/// direction numbers it documents (dimensions 1–3: x + 1, x² + x + 1, x³ + x + 1), so the
/// nibble lookup gives the same Sobol points as a loop over the index bits. Exact (integers).
#[test]
fn sobol_nibble_table_matches_direction_numbers() {
    let src = include_str!("../../../shaders/common/rng.wgsl");
    let start = src.find("var<private> SOBOL_NIBBLES").expect("table");
    let body = &src[start..];
    let body = &body[body.find("= array").expect("init")..body.find(");").expect("end")];
    let words: Vec<u32> = body
        .split("0x")
        .skip(1)
        .map(|w| u32::from_str_radix(&w[..8], 16).expect("hex"))
        .collect();
    assert_eq!(words.len(), 3 * 128);
    let dims = [
        sobol_directions(1, 0, &[1]),
        sobol_directions(2, 1, &[1, 3]),
        sobol_directions(3, 1, &[1, 3, 1]),
    ];
    // The first numbers of dimension 1 as Joe & Kuo list them (a check of the recurrence).
    assert_eq!(
        &dims[0][..4],
        &[0x8000_0000, 0xc000_0000, 0xa000_0000, 0xf000_0000]
    );
    for j in 0..8 {
        for m in 0..16 {
            for (d, dirs) in dims.iter().enumerate() {
                let want = (0..4)
                    .filter(|b| (m >> b) & 1 == 1)
                    .fold(0u32, |x, b| x ^ dirs[4 * j + b]);
                assert_eq!(
                    words[3 * (16 * j + m) + d],
                    want,
                    "nibble {j}, mask {m}, dim {}",
                    d + 1
                );
            }
        }
    }
}
