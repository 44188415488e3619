//! A 1M-triangle scene: loads and builds within 1 GiB of host memory, fits the GPU budget of
//! < 100 bytes per triangle, and its BVH is valid. Alone in its test binary so the process's
//! peak resident set (Linux `VmHWM`) measures this test only.

use glam::Vec3;
use specula_scene::Scene;

/// Peak resident set of this process in bytes (Linux), if known.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn one_million_triangles() {
    let n = 1_000_000;
    let start = std::time::Instant::now();
    let s = Scene::synthetic_grid(n).unwrap();
    let total = start.elapsed();
    assert_eq!(s.triangle_count(), n);
    let per_tri = s.gpu_bytes_per_triangle();
    let stats = s.bvh_stats();
    let peak = peak_rss();
    println!(
        "1M triangles: {stats}; scene + BVH {:.0} ms; {per_tri:.1} GPU bytes/triangle; peak RSS {:?} MiB",
        total.as_secs_f64() * 1e3,
        peak.map(|p| p / (1 << 20))
    );
    // The design budget (crates/scene/src/scene.rs module doc: ≈ 64 B per triangle measured),
    // not a tolerance.
    assert!(per_tri < 100.0, "{per_tri} bytes per triangle");
    if let Some(p) = peak {
        assert!(p < 1 << 30, "peak resident set {p} bytes exceeds 1 GiB");
    }
    s.bvh.validate(&s.positions, &s.indices).unwrap();
    assert_eq!(stats.triangles, n);
    assert!(stats.max_leaf_size <= specula_scene::bvh::MAX_LEAF_SIZE);

    // Rays straight down hit the sheet at its height y = 0.05 (sin 7x + cos 5z), to within the
    // linear interpolation error of the fine grid: cells of h = 2/708 ≈ 2.8e-3, so the error of
    // the piecewise-linear surface is ≤ h² · max|∇²y| ≈ 7.9e-6 · 0.05 · (49 + 25) ≈ 3e-5,
    // plus f32 rounding of y ≈ 1e-7; 1e-4 is 3× that.
    for k in 0..100 {
        let (x, z) = (-0.95 + 0.019 * k as f32, 0.9 - 0.017 * k as f32);
        let hit = s
            .intersect(Vec3::new(x, 1.0, z), Vec3::NEG_Y, f32::MAX)
            .unwrap();
        let y = 1.0 - hit.t;
        let expect = 0.05 * ((7.0 * x).sin() + (5.0 * z).cos());
        assert!((y - expect).abs() < 1e-4, "({x}, {z}): {y} vs {expect}");
    }
}
