//! The raster-vs-path-traced error of the current view.
//!
//! Relative RMSE of the raster image r against the progressive path-traced image p of the same
//! view (same camera, size, material, environment; both linear radiance, before exposure):
//!
//!   e = sqrt( Σ_pixels Σ_rgb (r − p)² / Σ_pixels Σ_rgb p² )
//!
//! (a normalised RMSE, scale-free and not dominated by dark pixels, unlike a per-pixel
//! relative MSE). p is an N-spp Monte Carlo estimate of the converged image μ, so
//! E[e²]·Σp² ≈ Σ(r − μ)² + Σ Var/N: the curve falls as spp grows and levels off at the
//! raster's true (approximation) error, which is the figure of merit of the split-sum IBL and
//! the other raster shortcuts. Non-finite pixels are skipped.

/// Normalised RMSE of `approx` against `reference` (see the module docs); `None` when the
/// sizes differ or the reference is black.
pub fn relative_rmse(approx: &[[f32; 3]], reference: &[[f32; 3]]) -> Option<f64> {
    if approx.len() != reference.len() || approx.is_empty() {
        return None;
    }
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (a, p) in approx.iter().zip(reference) {
        for c in 0..3 {
            let (a, p) = (f64::from(a[c]), f64::from(p[c]));
            if a.is_finite() && p.is_finite() {
                num += (a - p) * (a - p);
                den += p * p;
            }
        }
    }
    (den > 0.0).then(|| (num / den).sqrt())
}

/// One point of the error curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorPoint {
    pub spp: u32,
    /// Path-tracing time of the job so far.
    pub seconds: f64,
    pub error: f64,
}

/// The error curve of the current view; cleared when the view changes. Bounded: one point
/// per path-traced image, at most [`ErrorSeries::LIMIT`] (older points thinned by half).
#[derive(Clone, Debug, Default)]
pub struct ErrorSeries {
    pub points: Vec<ErrorPoint>,
}

impl ErrorSeries {
    pub const LIMIT: usize = 512;

    pub fn clear(&mut self) {
        self.points.clear();
    }

    /// Adds a point if it has more samples than the last one.
    pub fn push(&mut self, p: ErrorPoint) {
        if self.points.last().is_some_and(|l| l.spp >= p.spp) {
            return;
        }
        if self.points.len() >= Self::LIMIT {
            let kept: Vec<ErrorPoint> = self.points.iter().copied().step_by(2).collect();
            self.points = kept;
        }
        self.points.push(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_rmse_of_known_images() {
        // r = 1.1 p everywhere: e = sqrt(Σ(0.1 p)² / Σ p²) = 0.1 exactly (up to f32 → f64).
        let p: Vec<[f32; 3]> = (0..50).map(|i| [i as f32, 0.5, 2.0]).collect();
        let r: Vec<[f32; 3]> = p.iter().map(|v| v.map(|c| 1.1 * c)).collect();
        let e = relative_rmse(&r, &p).unwrap();
        assert!((e - 0.1).abs() < 1e-6, "{e}");
        assert_eq!(relative_rmse(&p, &p), Some(0.0));
        assert_eq!(relative_rmse(&p, &p[1..]), None);
        assert_eq!(relative_rmse(&[[1.0; 3]], &[[0.0; 3]]), None);
        // A NaN pixel is skipped, not propagated.
        let mut q = p.clone();
        q[3] = [f32::NAN; 3];
        assert!(relative_rmse(&q, &p).unwrap().is_finite());
    }

    #[test]
    fn series_is_bounded_and_monotone_in_spp() {
        let mut s = ErrorSeries::default();
        for i in 1..=5000u32 {
            s.push(ErrorPoint {
                spp: 2 * i,
                seconds: f64::from(i),
                error: 1.0 / f64::from(i),
            });
            s.push(ErrorPoint {
                spp: 2 * i,
                seconds: 0.0,
                error: 0.0,
            });
        }
        assert!(s.points.len() <= ErrorSeries::LIMIT);
        assert!(s.points.windows(2).all(|w| w[0].spp < w[1].spp));
        assert_eq!(s.points.last().unwrap().spp, 10_000);
    }
}
