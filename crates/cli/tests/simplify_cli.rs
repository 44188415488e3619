//! `specula simplify`: decisions on the bundled showcase, and a bad TOL refused with the flag
//! and its range named (exit code non-zero, nothing on stdout).

use std::process::Command;

fn specula(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_specula"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("run specula")
}

#[test]
fn simplify_prints_each_decision_with_its_error_and_cost() {
    let out = specula(&["simplify", "assets/showcase.gltf", "--tol", "0.02"]);
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8_lossy(&out.stdout);
    // The gold conductor's Schlick Fresnel is within 2 % (rel. L2 1.45e-2) and its error is
    // printed; Oren–Nayar at σ = 0.5 is far from Lambert (rel. L2 0.24) and refused.
    let gold = text.split("material \"gold\"").nth(1).expect("gold listed");
    let line = gold
        .lines()
        .find(|l| l.contains("exact Fresnel → Schlick"))
        .expect("Schlick tried on gold");
    assert!(
        line.contains("rel. L2 1.4") && line.contains("albedo"),
        "{line}"
    );
    assert!(gold.contains("CPU eval:"), "{gold}");
    let on = text
        .split("material \"oren_nayar\"")
        .nth(1)
        .expect("listed");
    let line = on.lines().find(|l| l.contains("Lambert")).expect("tried");
    assert!(line.contains("refused: error > 0.02"), "{line}");
    // The scene pass: the gold's Schlick alone splits the Fresnel axis; Schlick for every
    // material is refused (the glass 3.9e-2, the plastic 5.8e-2 > 0.02), so the gold goes back
    // to exact and the kernel modes after the scene pass have one Fresnel mode.
    let scene = text.split("\nscene:").nth(1).expect("scene pass printed");
    let split = scene
        .lines()
        .find(|l| l.contains("after the per-material pass"))
        .expect("modes after the per-material pass");
    assert!(
        split.contains("Fresnel {Exact, Schlick} (per hit)"),
        "{split}"
    );
    let after = scene
        .lines()
        .find(|l| l.contains("after the scene pass"))
        .expect("modes after the scene pass");
    assert!(after.contains("Fresnel Exact (fixed)"), "{after}");
    assert!(out.stderr.is_empty() || !String::from_utf8_lossy(&out.stderr).contains("error"));
}

#[test]
fn a_bad_tol_is_refused() {
    for tol in ["0", "-1", "1.5", "nan"] {
        let out = specula(&["simplify", "assets/showcase.gltf", "--tol", tol]);
        assert!(!out.status.success(), "--tol {tol} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--tol") && err.contains("0 < TOL ≤ 1"),
            "{err}"
        );
        assert!(out.stdout.is_empty());
    }
}
