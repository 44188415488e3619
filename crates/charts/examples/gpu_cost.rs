//! Prints the GPU cost per eval of a few materials (the approximation chart's GPU axis):
//! `cargo run --release -p specula-charts --example gpu_cost`.

use specula_brdf::material::MaterialDesc;
use specula_charts::gpu_cost::{GpuTimer, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ctx = specula_gpu::GpuContext::new()?;
    println!("{} (timestamps: {})", ctx.describe(), ctx.timestamps);
    let mut timer = GpuTimer::new(&ctx, Settings::default())?;
    for json in [
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.1}"#,
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.1,"fresnel":"schlick"}"#,
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.1,"distribution":"beckmann"}"#,
        r#"{"bsdf":"diffuse","reflectance":0.8}"#,
        r#"{"bsdf":"conductor","metal":"Au","alpha":0.1,"multiscatter":true}"#,
    ] {
        let b = MaterialDesc::from_json_str(json)?.build();
        let c = timer.measure(&b)?;
        println!(
            "{json}: {:.1} ns/eval (dispatch {:.1}, copy {:.1}, spread {:.2}, {:?})",
            c.ns_per_eval, c.ns_eval_dispatch, c.ns_copy, c.spread, c.source
        );
    }
    Ok(())
}
