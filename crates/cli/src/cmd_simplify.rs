//! `specula simplify [SCENE] --tol TOL`: replaces each material of the scene by the cheapest
//! model within TOL of it (`specula_brdf::simplify`: the error metric and the substitutions;
//! `specula_scene::simplify`: the per-scene rules) and prints each decision with its measured
//! error and the CPU cost per `eval` it was decided by (a substitution that is slower is
//! refused), then each material's cost before and after, re-measured (one thread, best of 9
//! passes over 48² direction pairs: `specula_brdf::simplify::measured_cost`). Then the scene
//! pass (`specula_scene::simplify::unify_modes`): each kernel mode axis the materials split is
//! made uniform where every material stays within TOL, and the kernel modes of the full scene,
//! after the per-material pass and after the scene pass are printed.
//!
//! `specula render --simplify TOL` and `specula raster --simplify TOL` call [`apply`].

use crate::cmd_render::{load_scene, scene_path};
use anyhow::bail;
use specula_brdf::simplify::measured_cost;
use specula_scene::Scene;
use specula_scene::simplify::{MaterialSimplification, simplify_materials};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct SimplifyArgs {
    /// glTF scene (.gltf/.glb); default: the bundled assets/showcase.gltf.
    pub scene: Option<PathBuf>,
    /// Largest accepted error (relative L2 of f·cos, angular spread in radians for a delta
    /// lobe, and absolute albedo difference), 0 < TOL ≤ 1.
    #[arg(long, allow_negative_numbers = true)]
    pub tol: f64,
}

fn check_tol(flag: &str, tol: f64) -> anyhow::Result<()> {
    if !(tol.is_finite() && tol > 0.0 && tol <= 1.0) {
        bail!("{flag} {tol}: allowed range 0 < TOL ≤ 1");
    }
    Ok(())
}

/// `--simplify TOL` of `render` and `raster`: simplifies the scene's materials in place and
/// prints one line on stderr per material that changed.
pub fn apply(scene: &mut Scene, tol: Option<f64>) -> anyhow::Result<()> {
    let Some(tol) = tol else {
        return Ok(());
    };
    check_tol("--simplify", tol)?;
    for r in simplify_materials(scene, tol).materials {
        let kept: Vec<&str> = r
            .result
            .decisions
            .iter()
            .filter(|d| d.accepted)
            .map(|d| d.change)
            .collect();
        if !kept.is_empty() {
            let e = r.result.error();
            eprintln!(
                "simplify: material \"{}\": {} (error {:.2e}, albedo {:.2e})",
                r.name,
                kept.join(", "),
                e.shape,
                e.albedo
            );
        }
    }
    Ok(())
}

fn print_material(r: &MaterialSimplification, tol: f64) {
    println!("material \"{}\" ({:?}):", r.name, r.full.bsdf);
    if r.result.decisions.is_empty() {
        println!("  nothing to simplify");
        return;
    }
    for d in &r.result.decisions {
        let shape = if d.change.contains("delta") {
            format!("spread {:.2e} rad", d.error.shape)
        } else {
            format!("rel. L2 {:.2e}", d.error.shape)
        };
        println!(
            "  {:<34} {shape}, albedo {:.2e}: {}",
            d.change,
            d.error.albedo,
            if d.accepted {
                format!("kept ({:.1} → {:.1} ns)", d.cost.0, d.cost.1)
            } else if d.within(tol) {
                format!("refused: slower ({:.1} → {:.1} ns)", d.cost.0, d.cost.1)
            } else {
                format!("refused: error > {tol}")
            }
        );
    }
    let before = measured_cost(&r.full.build());
    let after = measured_cost(&r.result.desc.build());
    println!(
        "  CPU eval: {before:.1} → {after:.1} ns ({:.2}× the speed)",
        before / after.max(1e-3)
    );
}

/// `specula simplify`.
pub fn run(args: &SimplifyArgs) -> anyhow::Result<bool> {
    check_tol("--tol", args.tol)?;
    let path = scene_path(args.scene.as_deref());
    let mut scene = load_scene(&path, None)?;
    println!(
        "{}: TOL {} (errors against the full model: relative L2 of f·cos, or the angular spread of a lobe made a delta; worst directional-albedo difference)",
        path.display(),
        args.tol
    );
    let s = simplify_materials(&mut scene, args.tol);
    for r in &s.materials {
        print_material(r, args.tol);
    }
    println!("scene:");
    for u in &s.unifications {
        let worst = u
            .changes
            .iter()
            .max_by(|a, b| a.1.worst().total_cmp(&b.1.worst()));
        println!(
            "  {} → {} for every material: {}",
            u.axis,
            u.target,
            match (u.accepted, worst) {
                (true, _) => format!("kept ({} material(s) changed)", u.changes.len()),
                (false, Some((i, e))) => format!(
                    "refused: \"{}\" would reach rel. L2 {:.2e}, albedo {:.2e} > {}",
                    s.materials[*i].name, e.shape, e.albedo, args.tol
                ),
                (false, None) => "refused".into(),
            }
        );
    }
    println!("  kernel modes, full scene:        {}", s.modes_full);
    println!(
        "  after the per-material pass:     {}",
        s.modes_per_material
    );
    println!("  after the scene pass:            {}", s.modes);
    Ok(true)
}
