//! The accumulated image and the error measures the tests and the bench use.

/// Per-pixel sums of a render: `sum[i] = (Σ r, Σ g, Σ b, Σ Y²)` over `spp` samples (Y is the
/// Rec. 709 luminance), row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderImage {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub sum: Vec<[f32; 4]>,
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

impl RenderImage {
    /// The pixel estimates (mean over samples), linear RGB.
    pub fn mean(&self) -> Vec<[f32; 3]> {
        let n = self.spp.max(1) as f32;
        self.sum
            .iter()
            .map(|s| [s[0] / n, s[1] / n, s[2] / n])
            .collect()
    }

    /// Per-pixel sample variance of the luminance (unbiased, `spp − 1` in the denominator;
    /// 0 when `spp < 2`).
    pub fn luminance_variance(&self) -> Vec<f32> {
        let n = f64::from(self.spp);
        if self.spp < 2 {
            return vec![0.0; self.sum.len()];
        }
        self.sum
            .iter()
            .map(|s| {
                let m = f64::from(luminance([s[0], s[1], s[2]])) / n;
                let m2 = f64::from(s[3]) / n;
                ((m2 - m * m).max(0.0) * n / (n - 1.0)) as f32
            })
            .collect()
    }

    /// Mean of each channel over the whole image.
    pub fn average(&self) -> [f64; 3] {
        let mut acc = [0.0f64; 3];
        for p in self.mean() {
            for k in 0..3 {
                acc[k] += f64::from(p[k]);
            }
        }
        let n = self.sum.len().max(1) as f64;
        acc.map(|a| a / n)
    }

    /// Root-mean-square error of the luminance against a reference of the same size.
    pub fn rmse(&self, reference: &RenderImage) -> f64 {
        let a = self.mean();
        let b = reference.mean();
        let se: f64 = a
            .iter()
            .zip(&b)
            .map(|(x, y)| f64::from(luminance(*x) - luminance(*y)).powi(2))
            .sum();
        (se / a.len().max(1) as f64).sqrt()
    }

    /// RMSE relative to the reference's mean luminance.
    pub fn relative_rmse(&self, reference: &RenderImage) -> f64 {
        let mean_ref: f64 = reference
            .mean()
            .iter()
            .map(|p| f64::from(luminance(*p)))
            .sum::<f64>()
            / reference.sum.len().max(1) as f64;
        self.rmse(reference) / mean_ref.max(f64::MIN_POSITIVE)
    }
}
