//! Special functions with stated accuracy, shared by the models. Twin: `shaders/brdf/special.wgsl`.
//!
//! - `exp`: Cephes `expf` on lanes (≤ 1 ulp), the one exponential of the lane kernels.
//!   `exp_in_range` is the same operations without the range checks (the core of `exp`), for
//!   arguments bounded by construction (CPU lanes only: the WGSL twin uses the builtin `exp`).
//! - `erfc`: Chebyshev fit of Press et al., *Numerical Recipes* (2nd ed., §6.2, `erfcc`),
//!   fractional error < 1.2·10⁻⁷ everywhere. `erf = 1 − erfc`.
//! - `beckmann_al`: L(a) = a Λ(a) for Beckmann's exact Smith Λ, piecewise quintic on [0, 4)
//!   (16 intervals, coefficients looked up per lane), made for this crate
//!   (`tests/reference/fit_beckmann_lambda.py`): error of 1 + Λ < 2·10⁻⁷ in f32; the lane
//!   kernels' Λ.
//! - `erfcx_deficit`: h(a) = 1 − √π a erfcx(a) (erfcx(a) = exp(a²) erfc(a), the scaled
//!   complementary error function) on [0, 9], a rational fit P₄/Q₆ made for Beckmann's Λ
//!   (`tests/reference/fit_erfcx_deficit.py`), relative error < 6·10⁻⁷ in f32: the GPU twin's
//!   Λ = exp(−a²) h(a)/(2√π a), one exponential and no table.
//! - `erf_inv`: Giles 2010, "Approximating the erfinv function" (GPU Computing Gems Jade,
//!   ch. 10), single-precision branch, relative error ≈ 4·10⁻⁷ on (−1, 1) except within 10⁻⁶ of ±1.
//!   `erf_inv_1p(β)` = erf⁻¹(β − 1) takes 1 + x directly (same series), for arguments near −1.
//! - `expm1`: eˣ − 1 without cancellation for small |x| (series below 10⁻⁵… 1e-2, exact
//!   identity above): used where 1 − uᵖ must keep relative precision.
//! - A 16-point Gauss–Legendre rule on [0, 1] (nodes and weights computed in f64 by Newton
//!   iteration on P₁₆ and rounded to f32), exact for polynomials of degree ≤ 31, and the
//!   logarithms of its nodes.
//!
//! Published coefficients are written as the shortest decimal that rounds to the same f32
//! (clippy's `excessive_precision`); the values, and those of the WGSL twin, are unchanged.

use crate::lane::{Lane, TWO23};

/// 16-point Gauss–Legendre nodes on [0, 1].
pub const GL16_X: [f32; 16] = [
    0.005_299_532_5,
    0.027_712_488,
    0.067_184_399,
    0.122_297_79,
    0.191_061_88,
    0.270_991_62,
    0.359_198_2,
    0.452_493_76,
    0.547_506_3,
    0.640_801_8,
    0.729_008_4,
    0.808_938_15,
    0.877_702_2,
    0.932_815_6,
    0.972_287_54,
    0.994_700_5,
];

/// 16-point Gauss–Legendre weights on [0, 1] (they sum to 1).
pub const GL16_W: [f32; 16] = [
    0.013_576_23,
    0.031_126_762,
    0.047_579_256,
    0.062_314_486,
    0.074_797_994,
    0.084_578_26,
    0.091_301_71,
    0.094_725_3,
    0.094_725_3,
    0.091_301_71,
    0.084_578_26,
    0.074_797_994,
    0.062_314_486,
    0.047_579_256,
    0.031_126_762,
    0.013_576_23,
];

/// ln of the f32 nodes [`GL16_X`] (computed in f64, rounded to f32), so that no twin has to
/// evaluate a logarithm near 1 (lavapipe's loses relative precision there).
pub const GL16_LN_X: [f32; 16] = [
    -5.240_136_6,
    -3.585_872_2,
    -2.700_314_3,
    -2.101_296_2,
    -1.655_157_9,
    -1.305_667_4,
    -1.023_881,
    -0.792_981_3,
    -0.602_381_35,
    -0.445_035_1,
    -0.316_070_05,
    -0.212_032_82,
    -0.130_447_95,
    -0.069_547_73,
    -0.028_103_7,
    -0.005_313_601,
];

/// eˣ on lanes (Cephes `expf`, S. L. Moshier: Cody–Waite reduction x = n ln 2 + r with
/// |r| ≤ ln 2 / 2, ln 2 split as C1 + C2 so that n·C1 is exact, then a degree-5 minimax
/// polynomial for (eʳ − 1 − r)/r² and the scaling 2ⁿ from the exponent bits). n is rounded to
/// nearest with the 1.5·2²³ shifter, so every step is one correctly rounded +, −, × and the
/// result is bit-identical on `f32` and on every lane of `F32s`.
///
/// Accuracy (tested against f64 in `exp_relative_error`): relative error < 1.2·10⁻⁷ = 2⁻²³
/// (≤ 1 ulp; 8.0·10⁻⁸ measured on a 200k-point grid) on [−87.3, 88.3]; below −87.3 the result is 0 (the true value < 1.2·10⁻³⁸, the smallest
/// normal f32), above 88.3 it is +∞ (the true value > 2·10³⁸, within 1.7× of `f32::MAX`).
/// NaN gives NaN.
#[inline(always)]
pub fn exp<L: Lane>(x: L) -> L {
    let e = exp_in_range(x.clamp(EXP_LO, EXP_HI));
    let e = L::select(x.lt(L::splat(EXP_LO)), L::splat(0.0), e);
    let e = L::select(x.gt(L::splat(EXP_HI)), L::splat(f32::INFINITY), e);
    // NaN: every compare is false and the clamp maps NaN to LO; give NaN back.
    L::select(x.ne(x), x, e)
}

/// [`exp`] for x ≤ 0 (the Beckmann D's exp(−e), e ≥ 0): only the lower end is checked (one
/// max and one select instead of two clamps and three selects), the same bits as [`exp`] on
/// x ≤ 0 (tested); meaningless but finite for x > 0 or NaN (the callers mask those lanes).
#[inline(always)]
pub fn exp_nonpositive<L: Lane>(x: L) -> L {
    let e = exp_in_range(x.max(L::splat(EXP_LO)));
    L::select(x.lt(L::splat(EXP_LO)), L::splat(0.0), e)
}

/// Lower end of the range of [`exp_in_range`].
pub const EXP_LO: f32 = -87.3;
/// Upper end of the range of [`exp_in_range`].
pub const EXP_HI: f32 = 88.3;

/// [`exp`] for an argument the caller knows to lie in [[`EXP_LO`], [`EXP_HI`]] (not NaN): the
/// same operations without the range clamp and the three selects, so the same bits there
/// (outside that range the result is meaningless): the core of [`exp`] and
/// [`exp_nonpositive`], and for lane kernels whose arguments are bounded by construction.
#[inline(always)]
pub fn exp_in_range<L: Lane>(xc: L) -> L {
    const SHIFT: f32 = 12_582_912.0; // 1.5·2²³: adding it rounds to an integer.
    let t = xc * L::splat(std::f32::consts::LOG2_E) + L::splat(SHIFT);
    let n = t - L::splat(SHIFT);
    // ln 2 = C1 + C2 with C1 = 355/512 (9 bits, so n·C1 is exact for |n| ≤ 2¹⁵).
    let r = xc - n * L::splat(355.0 / 512.0) - n * L::splat(-2.121_944_4e-4);
    let mut p = L::splat(1.987_569_1e-4);
    p = p * r + L::splat(1.398_2e-3);
    p = p * r + L::splat(8.333_452e-3);
    p = p * r + L::splat(4.166_579_6e-2);
    p = p * r + L::splat(0.166_666_65);
    p = p * r + L::splat(0.5);
    let y = p * (r * r) + r + L::splat(1.0);
    y * n.pow2i()
}

/// Complementary error function (Numerical Recipes `erfcc`, fractional error < 1.2e-7), on
/// lanes; the exponential is [`exp`] (≤ 1 ulp, so the fit's bound still dominates).
#[inline(always)]
pub fn erfc<L: Lane>(x: L) -> L {
    let z = x.abs();
    // The Numerical Recipes fit t·exp(−z² + P(t)), t = 1/(1 + z/2).
    let t = L::splat(1.0) / (L::splat(1.0) + L::splat(0.5) * z);
    let c = |v: f32| L::splat(v);
    let poly = -z * z - c(1.265_512_2)
        + t * (c(1.000_023_7)
            + t * (c(0.374_091_96)
                + t * (c(0.096_784_18)
                    + t * (c(-0.186_288_06)
                        + t * (c(0.278_868_07)
                            + t * (c(-1.135_204)
                                + t * (c(1.488_515_9)
                                    + t * (c(-0.822_152_23) + t * c(0.170_872_77)))))))));
    let ans = t * exp(poly);
    L::select(x.ge(L::splat(0.0)), ans, L::splat(2.0) - ans)
}

/// L(a) = a Λ(a) for Beckmann's exact Smith Λ = (exp(−a²)/(a√π) − erfc(a))/2 (Heitz 2014,
/// eq. 80), a ≥ 0, so that Λ = L(a)/a. L = (a (erf a − 1) + exp(−a²)/√π)/2 is entire and bounded
/// (L(0) = 1/(2√π), L' = −erfc(a)/2, L'' = exp(−a²)/√π) where Λ has its pole, so it is taken
/// piecewise: on [0, 4) in 16 intervals of width ¼, a quintic in t = 4a − i ∈ [0, 1) whose six
/// coefficients are [`BECKMANN_AL`]`[k][i]`, looked up per lane ([`Lane::lookup_biased`]: a
/// register permute on the SIMD lanes). No exponential, no division. Fitted by
/// `tests/reference/fit_beckmann_lambda.py` for the error of 1 + Λ (what G1 = 1/(1 + Λ) and
/// G2 = 1/(1 + Λo + Λi) see), evaluated by Estrin's scheme: |δ(1 + Λ)|/(1 + Λ) < 2·10⁻⁷ in f32
/// on [0, 4] (tested in `beckmann_al_error`), relative error of Λ < 7·10⁻⁷ where Λ > 10⁻⁴.
/// For a ≥ 4 (Λ < 2.3·10⁻¹⁰, below half an ulp of 1 + Λ) the result is meaningless: callers
/// take Λ = 0 there. CPU only: the WGSL
/// twin of Beckmann's Λ takes [`erfcx_deficit`] (a table is per-invocation memory on a GPU).
#[inline(always)]
pub fn beckmann_al<L: Lane>(a: L) -> L {
    let x = a * L::splat(4.0);
    // i = round(max(x − ½, 0)) + 2²³, exact (x − ½ is exact for x ≥ ¼; the max keeps the sum
    // ≥ 2²³, where the f32 spacing is 1): ⌊x⌋, except at an integer x, where a tie to even
    // can give x − 1 and t = 1, the end of the interval below (inside the fit's closed
    // interval). For a ∈ [0, 4) (the callers' range), i ∈ [0, 15]: the lookups need no clamp.
    let biased = (x - L::splat(0.5)).max(L::splat(0.0)) + L::splat(TWO23);
    let t = x - (biased - L::splat(TWO23));
    let k = &BECKMANN_AL;
    // Estrin's scheme: three independent pairs, then two steps in t² (a shorter dependency
    // chain than Horner's five steps: the lane kernels are latency-bound here).
    let t2 = t * t;
    let p01 = biased.lookup_biased(&k[0]) + biased.lookup_biased(&k[1]) * t;
    let p23 = biased.lookup_biased(&k[2]) + biased.lookup_biased(&k[3]) * t;
    let p45 = biased.lookup_biased(&k[4]) + biased.lookup_biased(&k[5]) * t;
    p01 + (p23 + p45 * t2) * t2
}

/// The coefficients of [`beckmann_al`]: `BECKMANN_AL[k][i]` multiplies tᵏ on interval i
/// (generated by `tests/reference/fit_beckmann_lambda.py`; do not edit by hand).
pub const BECKMANN_AL: [[f32; 16]; 6] = [
    [
        0.28209478,
        0.17454433,
        0.099820614,
        0.05241613,
        0.025127271,
        0.010942861,
        0.004311432,
        0.0015314611,
        0.00048901123,
        0.00014002352,
        3.5880996e-05,
        8.214152e-06,
        1.677512e-06,
        3.0523816e-07,
        4.9434163e-08,
        7.119363e-09,
    ],
    [
        -0.12499993,
        -0.090459175,
        -0.059937533,
        -0.036105588,
        -0.019662442,
        -0.009637505,
        -0.0042368583,
        -0.0016660334,
        -0.0005847083,
        -0.00018283377,
        -5.086604e-05,
        -1.2576526e-05,
        -2.7608999e-06,
        -5.377294e-07,
        -9.2858535e-08,
        -1.4209894e-08,
    ],
    [
        0.01763013,
        0.016562346,
        0.013731167,
        0.010046317,
        0.006486547,
        0.0036958992,
        0.0018583125,
        0.00082452,
        0.00032281983,
        0.000111529116,
        3.399996e-05,
        9.145855e-06,
        2.1708017e-06,
        4.5463278e-07,
        8.401205e-08,
        1.36980445e-08,
    ],
    [
        3.535945e-06,
        -0.0006883841,
        -0.0011449938,
        -0.0012579586,
        -0.0010831713,
        -0.0007710773,
        -0.00046471437,
        -0.00024013536,
        -0.00010719927,
        -4.154406e-05,
        -1.4023445e-05,
        -4.132985e-06,
        -1.0653756e-06,
        -2.4052264e-07,
        -4.7608054e-08,
        -8.268756e-09,
    ],
    [
        -0.00019074163,
        -0.00015461935,
        -7.028102e-05,
        1.7378921e-05,
        7.18562e-05,
        8.416776e-05,
        6.811046e-05,
        4.33199e-05,
        2.2682174e-05,
        9.998175e-06,
        3.757672e-06,
        1.2138224e-06,
        3.3882696e-07,
        8.204615e-08,
        1.7283568e-08,
        3.1742975e-09,
    ],
    [
        6.5492145e-06,
        1.611123e-05,
        1.7155973e-05,
        1.0993426e-05,
        2.7999927e-06,
        -2.91318e-06,
        -4.820903e-06,
        -4.1211133e-06,
        -2.5822205e-06,
        -1.2920342e-06,
        -5.350173e-07,
        -1.8681885e-07,
        -5.5631624e-08,
        -1.4232249e-08,
        -3.1441834e-09,
        -6.020737e-10,
    ],
];

/// h(a) = 1 − √π a erfcx(a) for a ∈ [0, 9], erfcx(a) = exp(a²) erfc(a): the bracket of
/// Beckmann's exact Smith Λ = (exp(−a²)/(a√π) − erfc(a))/2 = exp(−a²) h(a)/(2√π a) (Heitz 2014,
/// eq. 80), so that Λ takes one exponential and no difference of nearly equal terms (erfc(a) ≈
/// exp(−a²)/(a√π)·(1 − 1/(2a²)) for large a: the difference form loses ≈ log₂(2a²) bits).
///
/// A rational fit P₄(a)/Q₆(a), Q(0) = 1, all coefficients positive (so Horner's sums have no
/// cancellation), made for this crate by `tests/reference/fit_erfcx_deficit.py` (linearised
/// least squares with Lawson's weights against f64 `erfc`): h(0) = 1 and h(a) → 1/(2a²) like
/// the function. Relative error of the fit 3.5·10⁻⁹ on [0, 9]; in f32 (coefficients rounded,
/// ten Horner steps of ≤ ½ ulp each and the division) < 6·10⁻⁷, tested against an f64
/// reference in `erfcx_deficit_relative_error`. Positive and finite on [0, 9]. The GPU's form
/// of Beckmann's Λ (`beckmann_lambda` in `shaders/brdf/microfacet.wgsl`, with the builtin exp;
/// its twin `erfcx_deficit` in `shaders/brdf/special.wgsl`): the lane kernels take
/// [`beckmann_al`] instead, a table look-up that costs a register permute on CPU lanes but
/// per-invocation memory on a GPU. `gpu_form_of_beckmann_lambda_agrees` checks the two forms
/// against each other.
#[inline(always)]
pub fn erfcx_deficit<L: Lane>(a: L) -> L {
    let c = |v: f32| L::splat(v);
    let p = c(1.0)
        + a * (c(0.952_122_33)
            + a * (c(0.464_835_64) + a * (c(0.124_854_85) + a * c(0.016_019_808))));
    let q = c(1.0)
        + a * (c(2.724_575_8)
            + a * (c(3.294_028)
                + a * (c(2.286_611_6)
                    + a * (c(0.976_968_05) + a * (c(0.249_753_45) + a * c(0.032_038_51))))));
    p / q
}

/// Error function, 1 − erfc(x) (absolute error < 1.2e-7).
#[inline]
pub fn erf(x: f32) -> f32 {
    1.0 - erfc(x)
}

/// Inverse error function (Giles 2010, single-precision branch). `x` is clamped to
/// (−1, 1) so the result stays finite (|result| ≤ ~3.9 in f32).
#[inline]
pub fn erf_inv(x: f32) -> f32 {
    let x = x.clamp(-0.999_999_9, 0.999_999_9);
    erf_inv_parts(x, (1.0 - x) * (1.0 + x))
}

/// erf⁻¹(β − 1) from β = 1 + x itself, so that 1 + x keeps its relative precision near x = −1,
/// where erf⁻¹ is steep (d erf⁻¹/dx = (√π/2) exp(erf⁻¹(x)²)): an absolute error of one ulp of
/// x ≈ −1 (6·10⁻⁸) would move erf⁻¹(−1 + 10⁻⁶) by 0.3%. β is clamped to [ε, 2 − ε] (ε = 2⁻²³,
/// the clamp of [`erf_inv`]); the series is Giles' with 1 − x² = β (2 − β).
#[inline]
pub fn erf_inv_1p(beta: f32) -> f32 {
    let beta = beta.clamp(f32::EPSILON, 2.0 - f32::EPSILON);
    erf_inv_parts(beta - 1.0, beta * (2.0 - beta))
}

/// Giles' single-precision erf⁻¹(x) given x and 1 − x² (> 0).
#[inline]
fn erf_inv_parts(x: f32, one_minus_x2: f32) -> f32 {
    let mut w = -one_minus_x2.ln();
    let p;
    if w < 5.0 {
        w -= 2.5;
        let mut q = 2.8102264e-08;
        q = 3.4327394e-07 + q * w;
        q = -3.523_387_7e-06 + q * w;
        q = -4.3915065e-06 + q * w;
        q = 0.000_218_580_87 + q * w;
        q = -0.001_253_725 + q * w;
        q = -0.004_177_681_6 + q * w;
        q = 0.246_640_73 + q * w;
        q = 1.501_409_4 + q * w;
        p = q;
    } else {
        w = w.sqrt() - 3.0;
        let mut q = -0.000_200_214_26;
        q = 0.000_100_950_56 + q * w;
        q = 0.001_349_343_2 + q * w;
        q = -0.003_673_428_4 + q * w;
        q = 0.005_739_507_7 + q * w;
        q = -0.007_622_461_3 + q * w;
        q = 0.009_438_870_5 + q * w;
        q = 1.001_674 + q * w;
        q = 2.832_976_8 + q * w;
        p = q;
    }
    p * x
}

/// eˣ − 1 with full relative precision near 0 (Kahan's trick: (eˣ − 1)·x / ln(eˣ)).
#[inline]
pub fn expm1(x: f32) -> f32 {
    let u = x.exp();
    if u == 1.0 {
        return x;
    }
    let um1 = u - 1.0;
    if um1 == -1.0 {
        return -1.0;
    }
    um1 * x / u.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn erf64(x: f64) -> f64 {
        // Abramowitz–Stegun 7.1.26 is too coarse here; integrate e^{-t²} with Simpson instead.
        let n = 20_000;
        let h = x / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let t = i as f64 * h;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * (-t * t).exp();
        }
        s * h / 3.0 * 2.0 / std::f64::consts::PI.sqrt()
    }

    #[test]
    fn erfc_relative_error_is_small() {
        // Up to x = 3.5, 1 − erf64 keeps ~1e-10 relative precision in f64; the bound is the
        // fit's 1.2e-7 plus f32 rounding of an exponent of magnitude ≤ 13 (13 · 2⁻²⁴ ≈ 8e-7).
        for i in 0..=35 {
            let x = i as f64 * 0.1;
            let exact = 1.0 - erf64(x);
            let got = erfc(x as f32) as f64;
            assert!(
                ((got - exact) / exact).abs() < 3e-6,
                "x {x}: {got} vs {exact}"
            );
            let neg = erfc(-x as f32) as f64;
            assert!((neg - (2.0 - exact)).abs() < 3e-6, "x -{x}");
        }
    }

    #[test]
    fn exp_relative_error() {
        // The doc's bound 2⁻²³ (one ulp at the coarsest relative spacing: Cephes' reduction and
        // polynomial add < 0.5 ulp to the rounding of the result; 8.0e-8 was measured) on
        // [−87.3, 88.3], against f64 on a 200k-point grid; the flush to 0 below, +∞ above, NaN.
        let n = 200_000;
        let mut worst = 0.0_f64;
        for i in 0..=n {
            let x = -87.3 + (88.3 + 87.3) * i as f32 / n as f32;
            let exact = (x as f64).exp();
            let got = exp(x) as f64;
            worst = worst.max(((got - exact) / exact).abs());
            // The lanes compute the same bits.
            let l = exp(<crate::lane::F32s>::splat(x));
            assert_eq!(l.0[3].to_bits(), exp(x).to_bits());
        }
        assert!(worst < 1.2e-7, "worst relative error {worst}");
        assert_eq!(exp(-87.4_f32), 0.0);
        assert_eq!(exp(f32::NEG_INFINITY), 0.0);
        assert_eq!(exp(88.4_f32), f32::INFINITY);
        assert!(exp(f32::NAN).is_nan());
        assert_eq!(exp(0.0_f32), 1.0);
    }

    #[test]
    fn unchecked_forms_give_the_same_bits_in_their_range() {
        // Their doc's claim: inside the range the checks are identities, so 0 ulp.
        for i in 0..=20_000 {
            let x = EXP_LO + (EXP_HI - EXP_LO) * i as f32 / 20_000.0;
            assert_eq!(exp_in_range(x).to_bits(), exp(x).to_bits(), "x {x}");
        }
        for i in 0..=20_000 {
            let x = -100.0 * i as f32 / 20_000.0;
            assert_eq!(exp_nonpositive(x).to_bits(), exp(x).to_bits(), "x {x}");
        }
        assert_eq!(exp_nonpositive(f32::NEG_INFINITY), 0.0);
    }

    /// erfc(x) in f64 with full relative precision: the Maclaurin series of erf below 2
    /// (terms ≤ 2²ⁿ/n!, so 1 − erf keeps ≈ 13 digits: erfc(2) = 4.7e-3), and for x ≥ 2 the
    /// continued fraction erfc(x) = exp(−x²)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …)))),
    /// evaluated bottom-up with 200 terms (converged to < 1e-15 there).
    fn erfc64(x: f64) -> f64 {
        if x < 2.0 {
            let (mut term, mut sum) = (x, x);
            for n in 1..200 {
                term *= -x * x / n as f64;
                sum += term / (2 * n + 1) as f64;
            }
            1.0 - sum * 2.0 / std::f64::consts::PI.sqrt()
        } else {
            let mut f = x;
            for k in (1..200).rev() {
                f = x + (k as f64 / 2.0) / f;
            }
            (-x * x).exp() / std::f64::consts::PI.sqrt() / f
        }
    }

    #[test]
    fn erfc64_reference_is_consistent() {
        // The two branches of the reference meet at 2 (series vs continued fraction), and
        // erfc(1) = 0.157299207050285… (Abramowitz & Stegun table 7.1).
        let (lo, hi) = (erfc64(2.0 - 1e-12), erfc64(2.0));
        assert!(((lo - hi) / hi).abs() < 1e-11, "{lo} vs {hi}");
        assert!((erfc64(1.0) - 0.157_299_207_050_285).abs() < 1e-14);
    }

    #[test]
    fn erfcx_deficit_relative_error() {
        // The doc's bound: fit 3.5e-9 plus the f32 evaluation (ten Horner steps and one
        // division, ≤ ½ ulp = 6e-8 each, and the rounding of the coefficients): < 6e-7,
        // against 1 − √π a exp(a²) erfc(a) in f64 (which loses ≤ 3 of 16 digits at a = 9).
        let mut worst = 0.0_f64;
        for i in 0..=90_000 {
            let a = i as f32 / 10_000.0;
            let x = f64::from(a);
            let want = 1.0 - std::f64::consts::PI.sqrt() * x * (x * x).exp() * erfc64(x);
            let got = f64::from(erfcx_deficit(a));
            worst = worst.max((got / want - 1.0).abs());
            let l = erfcx_deficit(<crate::lane::F32s>::splat(a));
            assert_eq!(l.0[2].to_bits(), erfcx_deficit(a).to_bits());
        }
        assert!(worst < 6e-7, "worst relative error {worst}");
    }

    #[test]
    fn gpu_form_of_beckmann_lambda_agrees() {
        // The GPU's Λ = exp(−a²) h(a)/(2√π a) (h = erfcx_deficit, relative error < 6e-7, and
        // exp ≤ 1 ulp) against the lane kernels' L(a)/a (beckmann_al: < 7e-7 relative where
        // Λ > 1e-4, < 2e-7 of 1 + Λ): relative difference < 1.5e-6 where Λ > 1e-4 (the sum of
        // the two bounds, the exponent's rounding 1.2e-7 a² and the final operations), and
        // < 3e-7 of 1 + Λ everywhere on (0, 4).
        let (mut worst, mut worst_rel) = (0.0_f64, 0.0_f64);
        for i in 1..400_000 {
            let a = i as f32 / 100_000.0;
            let gpu =
                f64::from(exp(-a * a) * erfcx_deficit(a) / (a * 2.0 * std::f32::consts::PI.sqrt()));
            let cpu = f64::from(beckmann_al(a) / a);
            worst = worst.max((gpu - cpu).abs() / (1.0 + cpu));
            if cpu > 1e-4 {
                worst_rel = worst_rel.max((gpu / cpu - 1.0).abs());
            }
        }
        assert!(worst < 3e-7, "difference of 1 + Λ {worst}");
        assert!(worst_rel < 1.5e-6, "relative difference of Λ {worst_rel}");
    }

    #[test]
    fn beckmann_al_error() {
        // The doc's bounds, against L(a) = (exp(−a²)/√π − a erfc(a))/2 in f64 (the difference
        // loses ≤ log₁₀(2a²) ≈ 1.5 of 16 digits at a = 4): |δΛ|/(1 + Λ) < 2e-7 on (0, 4) (the
        // fit's 1e-8 plus the f32 rounding of a, t, Estrin's five steps and L/a, each ≤ ½ ulp),
        // and relative error of Λ < 7e-7 where Λ > 1e-4 (the fit was weighted for 1 + Λ; below
        // 1e-4 the absolute error of L dominates, which 1 + Λ does not see). 1 + Λ at Λ(4) is 1
        // to f32: the kernels' cut to Λ = 0 beyond 4 costs nothing.
        let (mut worst, mut worst_rel) = (0.0_f64, 0.0_f64);
        for i in 1..400_000 {
            let a = i as f32 / 100_000.0;
            let x = f64::from(a);
            let l64 = ((-x * x).exp() / std::f64::consts::PI.sqrt() - x * erfc64(x)) / 2.0;
            let (want, got) = (l64 / x, f64::from(beckmann_al(a)) / x);
            worst = worst.max((got - want).abs() / (1.0 + want));
            if want > 1e-4 {
                worst_rel = worst_rel.max((got / want - 1.0).abs());
            }
            let l = beckmann_al(<crate::lane::F32s>::splat(a));
            assert_eq!(l.0[2].to_bits(), beckmann_al(a).to_bits());
        }
        assert!(worst < 2e-7, "worst error of 1 + Λ {worst}");
        assert!(worst_rel < 7e-7, "worst relative error of Λ {worst_rel}");
        let at4 =
            (((-16.0_f64).exp() / std::f64::consts::PI.sqrt() - 4.0 * erfc64(4.0)) / 8.0) as f32;
        assert!(at4 > 0.0 && 1.0 + at4 == 1.0, "Λ(4) = {at4}");
    }

    #[test]
    fn erf_inv_inverts_erf() {
        for i in -99..100 {
            let y = i as f32 / 100.0;
            let x = erf_inv(y);
            assert!((erf(x) - y).abs() < 2e-6, "y {y}: erf(erfinv) = {}", erf(x));
        }
    }

    #[test]
    fn expm1_small_arguments() {
        for x in [1e-10_f32, -1e-7, 1e-4, -0.3, 2.0] {
            let exact = (x as f64).exp_m1();
            assert!(((expm1(x) as f64 - exact) / exact).abs() < 1e-6, "x {x}");
        }
    }

    #[test]
    fn gauss_legendre_log_nodes() {
        for (x, lx) in GL16_X.iter().zip(GL16_LN_X) {
            assert_eq!(f64::from(*x).ln() as f32, lx);
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let s: f32 = GL16_X.iter().zip(GL16_W).map(|(x, w)| w * x.powi(7)).sum();
        // f32 rounding: O(1) values through a few operations, ε = 6e-8 each (≲ 10 ulps).
        assert!((s - 1.0 / 8.0).abs() < 1e-6);
    }
}
