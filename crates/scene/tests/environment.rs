//! Environment sampling: `sample` and `pdf` agree, the pdf is a density over the sphere, sampled
//! directions follow it, and `.hdr`/`.exr` files load. Seeds are fixed; every tolerance is a
//! multiple of the estimator's standard error, derived beside it.

mod common;

use common::{assets, scratch};
use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use specula_scene::environment::{dir_to_uv, uv_to_dir};
use specula_scene::{Environment, EnvironmentKind};
use std::f32::consts::PI;

fn sky() -> Environment {
    Environment::load(assets().join("sky.hdr")).unwrap()
}

/// A map with a bright spot, a dim band and an all-black lower half (zero-pdf region).
fn spotty() -> Environment {
    let (w, h) = (64, 32);
    let mut t = vec![[0.0f32; 3]; w * h];
    for y in 0..h / 2 {
        for x in 0..w {
            t[y * w + x] = if (x, y) == (40, 5) {
                [500.0, 400.0, 300.0]
            } else {
                [0.2 + 0.01 * x as f32, 0.3, 0.1]
            };
        }
    }
    Environment::from_texels("spotty", w, h, t).unwrap()
}

/// `sample(u).pdf` equals `pdf(sample(u).dir)` and the radiance equals `eval(dir)`, except for
/// directions that round across a texel edge when mapped back (measured: none or a handful in
/// 10⁵; allowed: 0.1%).
fn check_sample_matches_pdf(env: &Environment) {
    let mut rng = Pcg64::seed_from_u64(7);
    let n = 100_000;
    let mut mismatches = 0;
    for _ in 0..n {
        let s = env.sample(Vec2::new(rng.r#gen(), rng.r#gen()));
        // A unit vector from sin/cos in f32: |d| = 1 to ≲ 1e-6.
        assert!((s.dir.length() - 1.0).abs() < 1e-5);
        assert!(s.pdf > 0.0 && s.pdf.is_finite(), "pdf {}", s.pdf);
        let p = env.pdf(s.dir);
        if (p - s.pdf).abs() > 1e-3 * s.pdf || env.eval(s.dir) != s.radiance {
            mismatches += 1;
        }
    }
    assert!(
        mismatches <= n / 1000,
        "{mismatches} of {n} samples disagree with pdf(dir)/eval(dir)"
    );
}

/// ∫ pdf dω = 1, estimated with N stratified uniform directions (z = cos θ and φ jittered on a
/// 1024 × 512 grid): I = 4π · mean(pdf). Its standard error is at most the i.i.d. one,
/// σ = 4π · sd(pdf) / √N (stratification only lowers the variance), so |I − 1| < 5σ fails a
/// correct implementation with probability < 10⁻⁶; 1e-4 absorbs f32 rounding.
fn check_pdf_integrates_to_one(env: &Environment) {
    let mut rng = Pcg64::seed_from_u64(11);
    let (nz, nphi) = (512, 1024);
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for i in 0..nz {
        for j in 0..nphi {
            let z = 1.0 - 2.0 * (i as f32 + rng.r#gen::<f32>()) / nz as f32;
            let phi = 2.0 * PI * (j as f32 + rng.r#gen::<f32>()) / nphi as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let p = f64::from(env.pdf(Vec3::new(r * phi.cos(), z, r * phi.sin())));
            sum += p;
            sum2 += p * p;
        }
    }
    let n = (nz * nphi) as f64;
    let mean = sum / n;
    let var = (sum2 / n - mean * mean).max(0.0);
    let four_pi = 4.0 * std::f64::consts::PI;
    let integral = four_pi * mean;
    let sigma = four_pi * (var / n).sqrt();
    assert!(
        (integral - 1.0).abs() < 5.0 * sigma + 1e-4,
        "∫pdf = {integral}, σ = {sigma}"
    );
}

/// Sampled directions follow the pdf: histogram N samples over a coarse 16 × 8 grid of (u, v)
/// cells and compare each count with N · P(cell), P integrated exactly from the texel pdf. Each
/// count is binomial, sd = √(N P (1 − P)); a cell fails beyond 5 sd (Šidák over 128 cells gives
/// a family-wise false-failure rate < 10⁻⁴). Cells with P = 0 must get no sample at all.
fn check_histogram(env: &Environment) {
    let EnvironmentKind::Map(m) = &env.kind else {
        panic!("map expected")
    };
    let (cw, ch) = (16, 8);
    let mut expected = vec![0.0f64; cw * ch];
    let d = &m.distribution;
    for y in 0..m.height {
        for x in 0..m.width {
            let cell = (y * ch / m.height) * cw + x * cw / m.width;
            expected[cell] += f64::from(d.func[y * m.width + x])
                / (f64::from(d.integral) * (m.width * m.height) as f64);
        }
    }
    let n = 400_000;
    let mut counts = vec![0usize; cw * ch];
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..n {
        let s = env.sample(Vec2::new(rng.r#gen(), rng.r#gen()));
        let uv = dir_to_uv(s.dir);
        let cx = ((uv.x * cw as f32) as usize).min(cw - 1);
        let cy = ((uv.y * ch as f32) as usize).min(ch - 1);
        counts[cy * cw + cx] += 1;
    }
    for (c, (&k, &p)) in counts.iter().zip(&expected).enumerate() {
        let mean = n as f64 * p;
        if p == 0.0 {
            assert_eq!(k, 0, "cell {c} has zero probability but got {k} samples");
            continue;
        }
        let sd = (n as f64 * p * (1.0 - p)).sqrt().max(1.0);
        assert!(
            (k as f64 - mean).abs() < 5.0 * sd,
            "cell {c}: {k} samples, expected {mean:.1} ± {sd:.1}"
        );
    }
}

#[test]
fn sky_sampling_is_consistent() {
    let env = sky();
    check_sample_matches_pdf(&env);
    check_pdf_integrates_to_one(&env);
    check_histogram(&env);
}

#[test]
fn map_with_black_half_never_samples_it() {
    let env = spotty();
    check_sample_matches_pdf(&env);
    check_pdf_integrates_to_one(&env);
    check_histogram(&env);
    assert_eq!(env.pdf(Vec3::NEG_Y), 0.0);
    assert_eq!(env.eval(Vec3::new(0.3, -0.5, 0.2).normalize()), Vec3::ZERO);
    let spot = uv_to_dir(Vec2::new(40.5 / 64.0, 5.5 / 32.0));
    assert_eq!(env.eval(spot), Vec3::new(500.0, 400.0, 300.0));
}

/// E_p[1/pdf] = 4π when the pdf is positive on the whole sphere (the sky has no black
/// texel): the importance-sampling estimate of the sphere's solid angle. Tolerance 5 standard
/// errors of the sample mean.
#[test]
fn importance_sampled_solid_angle_is_four_pi() {
    let env = sky();
    let mut rng = Pcg64::seed_from_u64(5);
    let n = 200_000;
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let s = env.sample(Vec2::new(rng.r#gen(), rng.r#gen()));
        let w = 1.0 / f64::from(s.pdf);
        sum += w;
        sum2 += w * w;
    }
    let mean = sum / n as f64;
    let sigma = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
    let four_pi = 4.0 * std::f64::consts::PI;
    assert!(
        (mean - four_pi).abs() < 5.0 * sigma,
        "{mean} vs 4π, σ = {sigma}"
    );
}

#[test]
fn constant_environment_is_uniform() {
    let env = Environment::constant([0.5, 1.0, 2.0]);
    check_sample_matches_pdf(&env);
    check_pdf_integrates_to_one(&env);
    let mut rng = Pcg64::seed_from_u64(1);
    let n = 100_000;
    let mut mean = Vec3::ZERO;
    for _ in 0..n {
        let s = env.sample(Vec2::new(rng.r#gen(), rng.r#gen()));
        assert_eq!(s.radiance, Vec3::new(0.5, 1.0, 2.0));
        mean += s.dir / n as f32;
    }
    // Each coordinate of a uniform direction has variance 1/3: sd of the mean √(1/3N).
    let sd = (1.0 / (3.0 * n as f32)).sqrt();
    assert!(mean.abs().max_element() < 5.0 * sd, "{mean}");
}

#[test]
fn exr_and_hdr_load_the_same_texels() {
    let dir = scratch("exr");
    let (w, h) = (8usize, 4usize);
    let value = |x: usize, y: usize| {
        (
            x as f32 * 0.5,
            y as f32 * 0.25 + 0.125,
            1.0 + (x * y) as f32,
        )
    };
    exr::prelude::write_rgb_file(dir.join("rgb.exr"), w, h, value).unwrap();
    exr::prelude::write_rgba_file(dir.join("rgba.exr"), w, h, |x, y| {
        let (r, g, b) = value(x, y);
        (r, g, b, 0.5f32)
    })
    .unwrap();
    for f in ["rgb.exr", "rgba.exr"] {
        let env = Environment::load(dir.join(f)).unwrap();
        let EnvironmentKind::Map(m) = &env.kind else {
            panic!("{f}: map expected")
        };
        assert_eq!((m.width, m.height), (w, h));
        for y in 0..h {
            for x in 0..w {
                let (r, g, b) = value(x, y);
                assert_eq!(m.texels[y * w + x], [r, g, b], "{f} ({x}, {y})");
            }
        }
    }
    let px: Vec<image::Rgb<f32>> = (0..w * h)
        .map(|i| image::Rgb([i as f32, 1.0, 0.5]))
        .collect();
    let file = std::fs::File::create(dir.join("t.hdr")).unwrap();
    image::codecs::hdr::HdrEncoder::new(file)
        .encode(&px, w, h)
        .unwrap();
    let env = Environment::parse_arg(dir.join("t.hdr").to_str().unwrap()).unwrap();
    let EnvironmentKind::Map(m) = &env.kind else {
        panic!("map expected")
    };
    // RGBE keeps 8 mantissa bits of the largest component: the texel's shared exponent (from
    // 13 < 16) gives every channel a step of 2^(4−8) = 1/16, so each is within 1/16 < 0.1
    // (0.5 = 8/16 even exactly).
    assert!((m.texels[13][0] - 13.0).abs() < 0.1 && (m.texels[13][2] - 0.5).abs() < 0.1);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn negative_exr_texels_are_clamped() {
    let dir = scratch("exr-neg");
    exr::prelude::write_rgb_file(dir.join("neg.exr"), 2, 2, |x, _| {
        (if x == 0 { -1.0f32 } else { 1.0 }, 0.0f32, 0.0f32)
    })
    .unwrap();
    let env = Environment::load(dir.join("neg.exr")).unwrap();
    let EnvironmentKind::Map(m) = &env.kind else {
        panic!("map expected")
    };
    assert_eq!(m.texels[0], [0.0; 3]);
    assert_eq!(m.texels[1], [1.0, 0.0, 0.0]);
    std::fs::remove_dir_all(dir).ok();
}

/// The bundled studio: a map, neutral (equal RGB in every texel, so it tints no material),
/// lighting from above brighter than from below, and a mean radiance of order 1 (so an
/// unexposed render is neither black nor blown out).
#[test]
fn studio_is_neutral_and_lit_from_above() {
    let env = Environment::studio().unwrap();
    assert_eq!(env.source, specula_scene::environment::STUDIO_NAME);
    let EnvironmentKind::Map(m) = &env.kind else {
        panic!("studio is a map");
    };
    assert!(
        m.texels
            .iter()
            .all(|t| t[0] == t[1] && t[1] == t[2] && t[0] > 0.0)
    );
    let row_mean = |rows: std::ops::Range<usize>| {
        let n = rows.len() * m.width;
        rows.flat_map(|y| m.texels[y * m.width..(y + 1) * m.width].iter())
            .map(|t| f64::from(t[0]))
            .sum::<f64>()
            / n as f64
    };
    let (upper, lower) = (row_mean(0..m.height / 2), row_mean(m.height / 2..m.height));
    // Design properties of the bundled map, not tolerances: "lit from above" taken as the
    // upper half at least 1.5× the lower, "order 1" as a mean radiance in [0.3, 3).
    assert!(upper > 1.5 * lower, "upper {upper} lower {lower}");
    let mean = row_mean(0..m.height);
    assert!((0.3..3.0).contains(&mean), "mean radiance {mean}");
    assert_eq!(Environment::parse_arg("studio").unwrap(), env);
    assert!(Environment::parse_arg("black").unwrap().is_black());
}

/// Only a scene with no emitter, no punctual light and no environment in the file gets the
/// studio; a file's explicit black environment is kept.
#[test]
fn default_environment_only_for_unlit_scenes() {
    let text = std::fs::read_to_string(assets().join("furnace.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let dir = scratch("studio-default");
    let write = |doc: &serde_json::Value, name: &str| {
        let p = dir.join(name);
        std::fs::write(&p, doc.to_string()).unwrap();
        specula_scene::Scene::load(&p).unwrap()
    };
    doc["extras"]["environment"] = serde_json::json!([0.0, 0.0, 0.0]);
    let mut black = write(&doc, "black.gltf");
    assert!(!black.is_unlit());
    assert!(!black.apply_default_environment().unwrap());
    assert!(black.environment.is_black());
    doc.as_object_mut().unwrap().remove("extras");
    let mut unlit = write(&doc, "unlit.gltf");
    assert!(unlit.is_unlit());
    assert!(unlit.apply_default_environment().unwrap());
    assert_eq!(unlit.environment, Environment::studio().unwrap());
    let mut lit = specula_scene::Scene::load(assets().join("cornell.gltf")).unwrap();
    assert!(
        !lit.apply_default_environment().unwrap(),
        "the Cornell box has a light"
    );
}
