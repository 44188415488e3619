//! Piecewise-constant 1D and 2D distributions on [0, 1) and [0, 1)², after pbrt-v4's
//! `PiecewiseConstant1D` / `PiecewiseConstant2D` (Pharr, Jakob, Humphreys, *Physically Based
//! Rendering*, 4th ed., §A.4.2 and §A.4.3 — the marginal–conditional construction).
//!
//! The tables are stored flat so the GPU can binary-search them unchanged:
//! `cdf` has `n + 1` entries, `cdf[0] = 0`, `cdf[n] = 1`; a bin `i` covers `[i/n, (i+1)/n)` and has
//! density `func[i] / integral`. A function whose integral is 0 (or not finite) is replaced by the
//! constant 1, so sampling never fails and the pdf stays a density (pbrt returns pdf 0 there).

/// Index of the bin containing `u`: the largest `i < n` with `cdf[i] ≤ u` (pbrt's `FindInterval`).
/// Zero-width bins are never returned for `u < 1`.
pub fn find_interval(cdf: &[f32], u: f32) -> usize {
    let n = cdf.len().saturating_sub(1).max(1);
    cdf.partition_point(|&c| c <= u)
        .saturating_sub(1)
        .min(n - 1)
}

/// A guide table for [`find_interval`] over `cdf` (the cutpoint method of Chen & Asau 1974,
/// Devroye 1986 §III.2.4): `2^bits + 1` entries, entry `j` the largest `i ≤ n` with
/// `cdf[i] ≤ j / 2^bits`, `bits` the smallest with `2^bits ≥ n / 2` (so a cell spans about two
/// bins where the function is flat). [`find_interval_guided`] searches only between two
/// consecutive entries and returns what [`find_interval`] returns. `j / 2^bits` is exact in
/// f32, so the GPU (`shaders/scene/environment.wgsl` `find_interval`) computes the same cell.
pub fn guide_table(cdf: &[f32]) -> (u32, Vec<u32>) {
    let bits = guide_bits(cdf.len().saturating_sub(1));
    let g = 1usize << bits;
    let guide = (0..=g)
        .map(|j| {
            let x = j as f32 / g as f32;
            cdf.partition_point(|&c| c <= x).saturating_sub(1) as u32
        })
        .collect();
    (bits, guide)
}

/// The size exponent of [`guide_table`] for a CDF of `n` bins: the smallest `bits` with
/// `2^bits ≥ n / 2`.
pub fn guide_bits(n: usize) -> u32 {
    n.max(1).div_ceil(2).next_power_of_two().trailing_zeros()
}

/// [`find_interval`] narrowed by a [`guide_table`] `(bits, guide)` of the same `cdf`: the
/// GPU's algorithm, which the test `guided_search_finds_the_same_bin` holds to the plain one.
/// With `u ∈ [0, 1)` in cell `j = ⌊u 2^bits⌋`: `cdf[guide[j]] ≤ j / 2^bits ≤ u`, and every index
/// above `guide[j + 1]` has `cdf > (j + 1) / 2^bits > u`, so the bisection between them ends at
/// the largest `i` with `cdf[i] ≤ u`, as the full one does.
pub fn find_interval_guided(cdf: &[f32], bits: u32, guide: &[u32], u: f32) -> usize {
    let n = cdf.len().saturating_sub(1).max(1);
    let u = u.clamp(0.0, ONE_MINUS_EPSILON);
    let j = (u * (1u32 << bits) as f32) as usize;
    let mut lo = guide[j] as usize;
    let mut hi = guide[j + 1] as usize + 1;
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if cdf[mid] <= u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo.min(n - 1)
}

/// Builds the normalized CDF (`n + 1` entries) of non-negative `func` over [0, 1); returns the
/// integral `Σ func / n`. Computed in f64 so the last entry is exactly 1 and the table is monotone.
fn build_cdf(func: &[f32], cdf: &mut Vec<f32>) -> f32 {
    let n = func.len().max(1);
    let total: f64 = func.iter().map(|&f| f64::from(f)).sum::<f64>() / n as f64;
    let uniform = !(total.is_finite() && total > 0.0);
    cdf.push(0.0);
    let mut acc = 0.0f64;
    for &f in func {
        acc += if uniform { 1.0 } else { f64::from(f) };
        cdf.push(acc as f32);
    }
    let norm = acc;
    let start = cdf.len() - func.len();
    for c in &mut cdf[start..] {
        *c = (f64::from(*c) / norm) as f32;
    }
    if let Some(last) = cdf.last_mut() {
        *last = 1.0;
    }
    if uniform { 1.0 } else { total as f32 }
}

/// A piecewise-constant density on [0, 1) with `n` bins.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    /// Bin values (non-negative; replaced by 1 when they integrate to 0).
    pub func: Vec<f32>,
    /// Normalized CDF, `func.len() + 1` entries.
    pub cdf: Vec<f32>,
    /// `Σ func / n`.
    pub integral: f32,
}

impl Distribution1D {
    /// Builds the distribution. Negative or non-finite values are treated as 0.
    pub fn new(func: &[f32]) -> Self {
        let mut func: Vec<f32> = func
            .iter()
            .map(|&f| if f.is_finite() && f > 0.0 { f } else { 0.0 })
            .collect();
        if func.is_empty() {
            func.push(1.0);
        }
        let mut cdf = Vec::with_capacity(func.len() + 1);
        let integral = build_cdf(&func, &mut cdf);
        if integral == 1.0 && func.iter().all(|&f| f == 0.0) {
            func.iter_mut().for_each(|f| *f = 1.0);
        }
        Self {
            func,
            cdf,
            integral,
        }
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// Always false: an empty input becomes one bin.
    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// Maps `u ∈ [0, 1)` to `(x, pdf, bin)` with `x ∈ [0, 1)` distributed by the density.
    pub fn sample(&self, u: f32) -> (f32, f32, usize) {
        sample_1d(&self.func, &self.cdf, self.integral, u)
    }

    /// Density at `x ∈ [0, 1)`.
    pub fn pdf(&self, x: f32) -> f32 {
        let n = self.func.len();
        let i = ((x * n as f32) as usize).min(n - 1);
        self.func[i] / self.integral
    }
}

/// Shared sampling routine over flat slices (the exact GPU algorithm).
fn sample_1d(func: &[f32], cdf: &[f32], integral: f32, u: f32) -> (f32, f32, usize) {
    let n = func.len();
    let u = u.clamp(0.0, ONE_MINUS_EPSILON);
    let i = find_interval(cdf, u);
    let width = cdf[i + 1] - cdf[i];
    let du = if width > 0.0 {
        (u - cdf[i]) / width
    } else {
        0.0
    };
    let x = ((i as f32 + du) / n as f32).min(ONE_MINUS_EPSILON);
    (x, func[i] / integral, i)
}

/// The largest f32 below 1.
pub const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A piecewise-constant density on [0, 1)² over a `width × height` grid, sampled as the
/// marginal in v (rows) then the conditional in u (columns) of that row.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    pub width: usize,
    pub height: usize,
    /// Row-major `height × width` bin values (row 0 is v ∈ [0, 1/height)).
    pub func: Vec<f32>,
    /// Row-major `height × (width + 1)` conditional CDFs, one per row.
    pub conditional_cdf: Vec<f32>,
    /// Per-row integrals `Σ_u func / width` (the marginal's bin values).
    pub row_integral: Vec<f32>,
    /// Marginal CDF over rows, `height + 1` entries.
    pub marginal_cdf: Vec<f32>,
    /// Integral of the whole function over [0, 1)².
    pub integral: f32,
}

impl Distribution2D {
    /// Builds the tables from row-major values (`func.len() == width * height`, both ≥ 1;
    /// other inputs give a 1×1 uniform distribution).
    pub fn new(func: &[f32], width: usize, height: usize) -> Self {
        let (width, height, func): (usize, usize, Vec<f32>) =
            if width >= 1 && height >= 1 && func.len() == width * height {
                (
                    width,
                    height,
                    func.iter()
                        .map(|&f| if f.is_finite() && f > 0.0 { f } else { 0.0 })
                        .collect(),
                )
            } else {
                (1, 1, vec![1.0])
            };
        let mut conditional_cdf = Vec::with_capacity(height * (width + 1));
        let mut row_integral = Vec::with_capacity(height);
        for row in func.chunks_exact(width) {
            let integral = build_cdf(row, &mut conditional_cdf);
            let zero = row.iter().all(|&f| f == 0.0);
            row_integral.push(if zero { 0.0 } else { integral });
        }
        let mut marginal_cdf = Vec::with_capacity(height + 1);
        let integral = build_cdf(&row_integral, &mut marginal_cdf);
        let mut d = Self {
            width,
            height,
            func,
            conditional_cdf,
            row_integral,
            marginal_cdf,
            integral,
        };
        if d.row_integral.iter().all(|&r| r == 0.0) {
            d.func.iter_mut().for_each(|f| *f = 1.0);
            d.row_integral.iter_mut().for_each(|r| *r = 1.0);
            d.integral = 1.0;
        }
        d
    }

    /// Maps `u ∈ [0, 1)²` to a point of [0, 1)², its density (w.r.t. area in [0, 1)²) and its
    /// bin `(column, row)`.
    pub fn sample(&self, u: [f32; 2]) -> ([f32; 2], f32, [usize; 2]) {
        let (v, _, row) = sample_1d(&self.row_integral, &self.marginal_cdf, self.integral, u[1]);
        let w1 = self.width + 1;
        let cdf = &self.conditional_cdf[row * w1..(row + 1) * w1];
        let func = &self.func[row * self.width..(row + 1) * self.width];
        let (x, _, col) = sample_1d(
            func,
            cdf,
            self.row_integral[row].max(f32::MIN_POSITIVE),
            u[0],
        );
        ([x, v], func[col] / self.integral, [col, row])
    }

    /// Density at `p ∈ [0, 1)²`.
    pub fn pdf(&self, p: [f32; 2]) -> f32 {
        let col = ((p[0] * self.width as f32).max(0.0) as usize).min(self.width - 1);
        let row = ((p[1] * self.height as f32).max(0.0) as usize).min(self.height - 1);
        self.func[row * self.width + col] / self.integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_d_inverts_cdf() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0]);
        assert_eq!(d.cdf, vec![0.0, 0.25, 0.25, 1.0]);
        let (x, pdf, i) = d.sample(0.5);
        assert_eq!(i, 2);
        // f32 rounding: O(1) values through a few operations, ε = 6e-8 each (≲ 10 ulps of
        // values ≤ 3).
        assert!((pdf - 3.0 / (4.0 / 3.0)).abs() < 1e-6);
        assert!((x - (2.0 + 1.0 / 3.0) / 3.0).abs() < 1e-6);
        assert_eq!(d.sample(0.25).2, 2, "zero-width bin is skipped");
        assert!((d.pdf(x) - pdf).abs() < 1e-6);
    }

    /// Exhaustive over the cells' edges and their neighbouring floats, and random u, on
    /// functions with zero runs, one dominant bin (a sun) and 1 to 300 bins: the guided
    /// search must give the plain search's bin exactly (the GPU then renders the same bits).
    #[test]
    fn guided_search_finds_the_same_bin() {
        let mut state = 0x2545f491u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        for n in (1usize..40).chain([63, 64, 65, 127, 128, 129, 300]) {
            for shape in 0..4 {
                let func: Vec<f32> = (0..n)
                    .map(|i| match shape {
                        0 => 1.0,
                        1 => (next() % 4) as f32,
                        2 => {
                            if i == n / 3 {
                                1e6
                            } else {
                                (next() % 3) as f32 * 1e-3
                            }
                        }
                        _ => {
                            if i % 5 == 0 {
                                0.0
                            } else {
                                (next() % 1000) as f32
                            }
                        }
                    })
                    .collect();
                let d = Distribution1D::new(&func);
                let (bits, guide) = guide_table(&d.cdf);
                assert_eq!(guide.len(), (1 << bits) + 1);
                assert!(1usize << bits >= n.div_ceil(2), "n {n}: 2^{bits} cells");
                let g = (1u32 << bits) as f32;
                let mut us: Vec<f32> = (0..=(1u32 << bits))
                    .flat_map(|j| {
                        let x = j as f32 / g;
                        [
                            x,
                            f32::from_bits(x.to_bits().saturating_sub(1)),
                            f32::from_bits(x.to_bits() + 1),
                        ]
                    })
                    .chain(
                        d.cdf
                            .iter()
                            .flat_map(|&c| [c, f32::from_bits(c.to_bits() + 1)]),
                    )
                    .collect();
                us.extend((0..2000).map(|_| (next() >> 8) as f32 / (1u32 << 24) as f32));
                us.extend([0.0, ONE_MINUS_EPSILON, 1.0]);
                for u in us {
                    let uc = u.clamp(0.0, ONE_MINUS_EPSILON);
                    assert_eq!(
                        find_interval_guided(&d.cdf, bits, &guide, u),
                        find_interval(&d.cdf, uc),
                        "n {n}, shape {shape}, u {u:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn zero_function_is_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!(d.pdf(0.3), 1.0);
        let d2 = Distribution2D::new(&[0.0; 6], 3, 2);
        assert_eq!(d2.pdf([0.1, 0.9]), 1.0);
        let (_, pdf, _) = d2.sample([0.7, 0.2]);
        assert_eq!(pdf, 1.0);
    }

    #[test]
    fn two_d_pdf_matches_sample() {
        let f = [1.0, 2.0, 0.0, 4.0, 0.5, 0.0];
        let d = Distribution2D::new(&f, 3, 2);
        for k in 0..100 {
            let u = [(k as f32 * 0.618).fract(), (k as f32 * 0.377).fract()];
            let (p, pdf, [c, r]) = d.sample(u);
            assert!(f[r * 3 + c] > 0.0);
            // The pdf returned by sample() and by pdf() are two f32 evaluations of the same product
            // (marginal × conditional): ≲ 10 ulps relative; 1e-5 leaves margin.
            assert!((d.pdf(p) - pdf).abs() <= 1e-5 * pdf);
        }
    }
}
