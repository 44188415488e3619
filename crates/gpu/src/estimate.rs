//! Noise and time-to-error estimates of a renderer, for `specula bench render` and the editor.
//!
//! Time to a relative RMSE ε: a reference is rendered at n_ref spp with another seed and the
//! luminance RMSE relative to the reference's mean, r(n), is measured at a few sample counts n.
//! The mean squared error of an n-sample render is modelled as c · n^(−s): s = 1 for
//! independent samples (Monte Carlo, r ∝ 1/√n), larger for a low-discrepancy sampler on a
//! smooth enough integrand (Owen-scrambled Sobol reaches s up to 3 for smooth integrands, Owen
//! 1997; discontinuities pull it back toward 1). With the reference independent of the level
//! (another scramble seed) and converging at the same rate, E[r²(n)] = c (n^(−s) + n_ref^(−s)),
//! which also removes the reference's own noise. [`fit_convergence`] fits c and s to the two
//! largest sample counts measured (least squares in log r², s searched on a grid, c in closed
//! form for each s; with two points the fit is exact): a scrambled-Sobol rate falls with n as
//! discontinuities take over (measured on the showcase: s ≈ 1.8 from 4 to 16 spp, 1.3 from 16
//! to 64, `specula bench render --width 90 --height 60 --ref-spp 256 --levels 4,16,64`), so the
//! largest levels give the rate nearest the extrapolation's. With a single
//! level s = 1 is assumed. Then n_ε = (c/ε²)^(1/s), and its time n_ε × (seconds per spp of a
//! throughput run). That is an extrapolation from the measured points along the measured slope.

/// The relative RMSE measured at one sample count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    pub spp: u32,
    pub relative_rmse: f64,
}

/// The fitted error model: relative MSE(n) = `c` · n^(−`exponent`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// c: the relative MSE of a one-sample render (the relative variance of one sample when
    /// `exponent` = 1).
    pub c: f64,
    /// s: the MSE's decay exponent (1 for independent samples).
    pub exponent: f64,
    /// True when `exponent` was measured (≥ 2 distinct levels), false when it was assumed 1.
    pub measured: bool,
}

/// The extrapolated cost of reaching a target error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeToError {
    /// The fitted model.
    pub model: Convergence,
    /// Samples per pixel reaching the target.
    pub spp: f64,
    /// Seconds at the measured throughput.
    pub seconds: f64,
}

/// Smallest and largest exponent searched, and the grid step (s is reported to 3 decimals).
const EXPONENT_RANGE: (f64, f64, f64) = (0.25, 4.0, 1e-3);

/// c for a given s (the least-squares optimum of log r² − log(c(n^−s + n_ref^−s)), i.e. the
/// geometric mean of r²/(n^−s + n_ref^−s)), and the sum of squared log residuals.
fn fit_c(levels: &[(f64, f64)], n_ref: f64, s: f64) -> (f64, f64) {
    let basis = |n: f64| n.powf(-s) + n_ref.powf(-s);
    let logs: Vec<f64> = levels
        .iter()
        .map(|&(n, r2)| r2.ln() - basis(n).ln())
        .collect();
    let log_c = logs.iter().sum::<f64>() / logs.len() as f64;
    let residual = logs.iter().map(|l| (l - log_c).powi(2)).sum();
    (log_c.exp(), residual)
}

/// Fits the error model to the levels against a reference of `reference_spp` samples (c = 0
/// when no level has a positive error).
pub fn fit_convergence(levels: &[Level], reference_spp: u32) -> Convergence {
    let n_ref = f64::from(reference_spp.max(1));
    let mut pts: Vec<(f64, f64)> = levels
        .iter()
        .filter(|l| l.relative_rmse > 0.0 && l.relative_rmse.is_finite())
        .map(|l| (f64::from(l.spp.max(1)), l.relative_rmse * l.relative_rmse))
        .collect();
    // The levels at the two largest sample counts (every level at those counts).
    let mut counts: Vec<f64> = pts.iter().map(|p| p.0).collect();
    counts.sort_by(f64::total_cmp);
    counts.dedup();
    if let Some(&second) = counts.iter().rev().nth(1) {
        pts.retain(|p| p.0 >= second);
    }
    if pts.is_empty() {
        return Convergence {
            c: 0.0,
            exponent: 1.0,
            measured: false,
        };
    }
    let distinct = pts.iter().any(|p| p.0 != pts[0].0);
    if !distinct {
        return Convergence {
            c: fit_c(&pts, n_ref, 1.0).0,
            exponent: 1.0,
            measured: false,
        };
    }
    let (lo, hi, step) = EXPONENT_RANGE;
    let steps = ((hi - lo) / step).round() as u32;
    let (mut best_s, mut best) = (1.0, f64::INFINITY);
    for k in 0..=steps {
        let s = lo + f64::from(k) * step;
        let (_, residual) = fit_c(&pts, n_ref, s);
        if residual < best {
            (best_s, best) = (s, residual);
        }
    }
    Convergence {
        c: fit_c(&pts, n_ref, best_s).0,
        exponent: best_s,
        measured: true,
    }
}

/// The spp and time to reach relative RMSE `target`, at `seconds_per_spp`.
pub fn time_to_error(
    levels: &[Level],
    reference_spp: u32,
    seconds_per_spp: f64,
    target: f64,
) -> TimeToError {
    let model = fit_convergence(levels, reference_spp);
    let spp = (model.c / (target * target)).powf(1.0 / model.exponent);
    TimeToError {
        model,
        spp,
        seconds: spp * seconds_per_spp,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn levels(c: f64, s: f64, n_ref: u32, at: &[u32]) -> Vec<Level> {
        let nr = f64::from(n_ref);
        at.iter()
            .map(|&n| Level {
                spp: n,
                relative_rmse: (c * (f64::from(n).powf(-s) + nr.powf(-s))).sqrt(),
            })
            .collect()
    }

    #[test]
    fn exact_one_over_sqrt_n_levels_give_sigma() {
        // r²(n) = σ²(1/n + 1/n_ref) exactly ⇒ s = 1 is on the grid and its residual is 0 to
        // rounding; σ² recovered, n₁ = σ²/ε² = 400.
        let (sigma2, n_ref) = (0.04, 512);
        let t = time_to_error(&levels(sigma2, 1.0, n_ref, &[1, 4, 16]), n_ref, 0.5, 0.01);
        assert!(t.model.measured);
        // The grid step is 1e-3 and s = 1 lies on it: the fit lands on it exactly.
        assert!((t.model.exponent - 1.0).abs() < 1e-9, "{t:?}");
        // f64 arithmetic on exact inputs: rounding ≲ 1e-15 relative; the bounds are loose
        // multiples of that for the values' magnitudes (σ² ~ 1e-2, spp 400, seconds 200).
        assert!((t.model.c - sigma2).abs() < 1e-12, "{t:?}");
        assert!((t.spp - 400.0).abs() < 1e-6, "{t:?}");
        assert!((t.seconds - 200.0).abs() < 1e-6, "{t:?}");
    }

    #[test]
    fn faster_than_monte_carlo_levels_give_their_exponent() {
        // MSE = 0.3 n^−1.5 (a low-discrepancy rate; 1.5 is on the grid): n_ε = (0.3/1e-4)^(1/1.5)
        // = 3000^(2/3) ≈ 208.0; a 1/√n extrapolation would say ≈ 1e4 spp.
        let t = time_to_error(&levels(0.3, 1.5, 256, &[4, 16, 64]), 256, 1.0, 0.01);
        assert!((t.model.exponent - 1.5).abs() < 1e-9, "{t:?}");
        let want = 3000f64.powf(1.0 / 1.5);
        assert!((t.spp - want).abs() < 1e-6 * want, "{t:?} vs {want}");
    }

    #[test]
    fn the_two_largest_levels_set_the_rate() {
        // A steep start (MSE 0.1 n^−2 at n = 1) does not count: the levels at 16 and 64 follow
        // 0.3 n^−1.25 exactly, and that is the fit (1.25 is on the grid).
        let mut l = levels(0.3, 1.25, 1 << 20, &[16, 64]);
        l.insert(
            0,
            Level {
                spp: 1,
                relative_rmse: 0.1f64.sqrt(),
            },
        );
        let m = fit_convergence(&l, 1 << 20);
        assert!(
            (m.exponent - 1.25).abs() < 1e-9 && (m.c - 0.3).abs() < 1e-9,
            "{m:?}"
        );
    }

    #[test]
    fn one_level_or_none_assumes_monte_carlo() {
        let one = fit_convergence(&levels(0.04, 1.0, 512, &[16]), 512);
        assert!(!one.measured && one.exponent == 1.0);
        assert!((one.c - 0.04).abs() < 1e-12);
        assert_eq!(fit_convergence(&[], 4).c, 0.0);
    }
}
