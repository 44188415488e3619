//! Noise and time-to-error estimates of a renderer, for `specula bench render` and the editor.
//!
//! Time to a relative RMSE ε: a reference is rendered at n_ref spp with another seed and the
//! luminance RMSE relative to the reference's mean, r(n), is measured at a few sample counts n.
//! For independent renders E[r²(n)] = σ²/n + σ²/n_ref, so each level gives
//! σ² ≈ r²(n) / (1/n + 1/n_ref) (this removes the reference's own noise); the estimate is their
//! mean. The spp reaching ε is n_ε = σ²/ε², and its time n_ε × (seconds per spp of a throughput
//! run). That is an extrapolation along r ∝ 1/√spp from the measured points.

/// The relative RMSE measured at one sample count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    pub spp: u32,
    pub relative_rmse: f64,
}

/// The extrapolated cost of reaching a target error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeToError {
    /// σ², the relative variance of one sample.
    pub sigma2: f64,
    /// Samples per pixel reaching the target.
    pub spp: f64,
    /// Seconds at the measured throughput.
    pub seconds: f64,
}

/// σ² from the measured levels against a reference of `reference_spp` samples (0 when there
/// is no level).
pub fn relative_variance(levels: &[Level], reference_spp: u32) -> f64 {
    if levels.is_empty() {
        return 0.0;
    }
    let n_ref = f64::from(reference_spp.max(1));
    let sum: f64 = levels
        .iter()
        .map(|l| {
            let n = f64::from(l.spp.max(1));
            l.relative_rmse * l.relative_rmse / (1.0 / n + 1.0 / n_ref)
        })
        .sum();
    sum / levels.len() as f64
}

/// The spp and time to reach relative RMSE `target`, at `seconds_per_spp`.
pub fn time_to_error(
    levels: &[Level],
    reference_spp: u32,
    seconds_per_spp: f64,
    target: f64,
) -> TimeToError {
    let sigma2 = relative_variance(levels, reference_spp);
    let spp = sigma2 / (target * target);
    TimeToError {
        sigma2,
        spp,
        seconds: spp * seconds_per_spp,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_one_over_sqrt_n_levels_give_sigma() {
        // r²(n) = σ²(1/n + 1/n_ref) exactly ⇒ σ² recovered to rounding, n₁ = σ²/ε².
        let (sigma2, n_ref) = (0.04, 512);
        let levels: Vec<Level> = [1u32, 4, 16]
            .iter()
            .map(|&n| Level {
                spp: n,
                relative_rmse: (sigma2 * (1.0 / f64::from(n) + 1.0 / f64::from(n_ref))).sqrt(),
            })
            .collect();
        let t = time_to_error(&levels, n_ref, 0.5, 0.01);
        // f64 arithmetic on exact inputs: rounding ≲ 1e-15 relative; the bounds are loose
        // multiples of that for the values' magnitudes (σ² ~ 1e-2, spp 400, seconds 200).
        assert!((t.sigma2 - sigma2).abs() < 1e-12, "{t:?}");
        assert!((t.spp - 400.0).abs() < 1e-6, "{t:?}");
        assert!((t.seconds - 200.0).abs() < 1e-6, "{t:?}");
        assert_eq!(relative_variance(&[], 4), 0.0);
    }
}
