//! Prints the directional albedo of a material at a few θo (a debugging aid).
use glam::{Vec2, Vec3};
use specula_brdf::{Bxdf, MaterialDesc};

fn main() {
    let json = std::env::args()
        .nth(1)
        .unwrap_or_else(|| r#"{"bsdf":"diffuse"}"#.into());
    let b = match MaterialDesc::from_json_str(&json) {
        Ok(d) => d.build(),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    for t in [0.0f32, 30.0, 60.0, 70.0, 80.0, 85.0, 87.0, 88.0, 89.0, 89.9] {
        let r = t.to_radians();
        let wo = Vec3::new(r.sin(), 0.0, r.cos());
        let n = 256;
        let mut s = [0.0f64; 3];
        for a in 0..n {
            for c in 0..n {
                let u = Vec2::new((a as f32 + 0.5) / n as f32, (c as f32 + 0.5) / n as f32);
                let uc = ((a * 7 + c * 13) % 97) as f32 / 97.0;
                if let Some(smp) = b.sample(wo, uc, u) {
                    for (k, sk) in s.iter_mut().enumerate() {
                        *sk += smp.weight[k] as f64;
                    }
                }
            }
        }
        let m = (n * n) as f64;
        println!(
            "θo {t:5.1}: albedo {:.5} {:.5} {:.5}",
            s[0] / m,
            s[1] / m,
            s[2] / m
        );
    }
}
