// Special functions with stated accuracy. Twin: crates/brdf/src/special.rs
//
// - erfc: Chebyshev fit of Press et al., Numerical Recipes (2nd ed., §6.2, erfcc), fractional
//   error < 1.2e-7. erf = 1 − erfc.
// - erf_inv: Giles 2010, "Approximating the erfinv function" (GPU Computing Gems Jade, ch. 10),
//   single-precision branch; erf_inv_1p(β) = erf⁻¹(β − 1) takes 1 + x directly.
// - expm1: eˣ − 1 and ln_1p: ln(1 + x) (WGSL has neither; ln_1p stands in for Rust's
//   f32::ln_1p), both with full relative precision near 0 (see below).
// - 16-point Gauss–Legendre rule on [0, 1], the same f32 nodes, weights and node logarithms as
//   the Rust twin.
//
// GPU stand-ins for Rust std functions (WGSL builtins may be far less accurate than Rust's
// libm — on lavapipe atan2 and acos err by ~1e-4 relative, and exp/log near 1 lose the
// relative precision that Kahan's tricks need):
// - expm1 and ln_1p never call exp/log near 1: a Taylor series of eˣ − 1 for |x| < 1/2, the
//   atanh series of ln(1 + x) for 1 + x in (1/√2, √2) (Kahan's tricks need a log that is
//   relative-accurate near 1, which lavapipe's is not: 7e-6 relative error of ln(1 − 0.0106)
//   made a 1e-4 error of a Blinn–Phong D with n = 2600).
// - atan_accurate / atan2_accurate: Cephes atanf (S. Moshier, Cephes Math Library, atanf.c:
//   range reduction at tan(π/8), tan(3π/8), degree-9 odd polynomial, peak relative error
//   1.9e-7); acos_accurate(x) = atan2(√((1 − x)(1 + x)), x).

#import common/math
#import brdf/frame

const GL16_X = array<f32, 16>(
    0.0052995325, 0.027712488, 0.067184399, 0.122297796,
    0.191061878, 0.270991611, 0.359198225, 0.452493745,
    0.547506255, 0.640801775, 0.729008389, 0.808938122,
    0.877702204, 0.932815601, 0.972287512, 0.994700467,
);

const GL16_W = array<f32, 16>(
    0.01357623, 0.031126762, 0.047579256, 0.062314486,
    0.074797994, 0.08457826, 0.091301708, 0.094725305,
    0.094725305, 0.091301708, 0.08457826, 0.074797994,
    0.062314486, 0.047579256, 0.031126762, 0.01357623,
);

// ln of the f32 nodes GL16_X (computed in f64, rounded to f32): no logarithm near 1 on the GPU.
const GL16_LN_X = array<f32, 16>(
    -5.2401366, -3.5858722, -2.7003143, -2.1012962,
    -1.6551579, -1.3056674, -1.023881, -0.7929813,
    -0.60238135, -0.4450351, -0.31607005, -0.21203282,
    -0.13044795, -0.06954773, -0.0281037, -0.005313601,
);

// Complementary error function (Numerical Recipes erfcc).
fn erfc(x: f32) -> f32 {
    let z = abs(x);
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.2655122
        + t * (1.0000237
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398
                                + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let ans = t * exp(poly);
    if x >= 0.0 {
        return ans;
    }
    return 2.0 - ans;
}

// h(a) = 1 − √π a erfcx(a), erfcx(a) = exp(a²) erfc(a), for a ∈ [0, 9]: the bracket of
// Beckmann's exact Λ = exp(−a²) h(a)/(2√π a). Rational fit P₄(a)/Q₆(a) with positive
// coefficients (tests/reference/fit_erfcx_deficit.py), relative error < 6e-7 in f32. Twin of
// Rust `erfcx_deficit`.
fn erfcx_deficit(a: f32) -> f32 {
    let p = 1.0 + a * (0.95212233 + a * (0.46483564 + a * (0.12485485 + a * 0.016019808)));
    let q = 1.0
        + a * (2.7245758
            + a * (3.294028
                + a * (2.2866116 + a * (0.97696805 + a * (0.24975345 + a * 0.03203851)))));
    return p / q;
}

// Error function, 1 − erfc(x).
fn erf(x: f32) -> f32 {
    return 1.0 - erfc(x);
}

// Inverse error function (Giles 2010, single precision); x clamped to (−1, 1).
fn erf_inv(x_in: f32) -> f32 {
    let x = clamp(x_in, -0.9999999, 0.9999999);
    return erf_inv_parts(x, (1.0 - x) * (1.0 + x));
}

// erf⁻¹(β − 1) from β = 1 + x itself (relative precision of 1 + x near x = −1); β clamped to
// [ε, 2 − ε], ε = 2⁻²³; 1 − x² = β (2 − β).
fn erf_inv_1p(beta_in: f32) -> f32 {
    let beta = clamp(beta_in, F32_EPSILON, 2.0 - F32_EPSILON);
    return erf_inv_parts(beta - 1.0, beta * (2.0 - beta));
}

// Giles' single-precision erf⁻¹(x) given x and 1 − x² (> 0).
fn erf_inv_parts(x: f32, one_minus_x2: f32) -> f32 {
    var w = -log(one_minus_x2);
    var p: f32;
    if w < 5.0 {
        w -= 2.5;
        var q = 2.81022636e-08;
        q = 3.43273939e-07 + q * w;
        q = -3.5233877e-06 + q * w;
        q = -4.39150654e-06 + q * w;
        q = 0.00021858087 + q * w;
        q = -0.00125372503 + q * w;
        q = -0.00417768164 + q * w;
        q = 0.246640727 + q * w;
        q = 1.50140941 + q * w;
        p = q;
    } else {
        w = sqrt(w) - 3.0;
        var q = -0.000200214257;
        q = 0.000100950558 + q * w;
        q = 0.00134934322 + q * w;
        q = -0.00367342844 + q * w;
        q = 0.00573950773 + q * w;
        q = -0.0076224613 + q * w;
        q = 0.00943887047 + q * w;
        q = 1.00167406 + q * w;
        q = 2.83297682 + q * w;
        p = q;
    }
    return p * x;
}

// eˣ − 1 with full relative precision: Taylor series in Horner form below |x| = 1/2 (10 terms,
// truncation < |x|¹¹/11! < 2.5e-11 relative), exp(x) − 1 above (which keeps exp's relative
// precision to within a factor 1/(1 − e^{−1/2}) < 2.6).
fn expm1(x: f32) -> f32 {
    if abs(x) < 0.5 {
        return x * (1.0 + x / 2.0 * (1.0 + x / 3.0 * (1.0 + x / 4.0 * (1.0 + x / 5.0 * (1.0 + x / 6.0
            * (1.0 + x / 7.0 * (1.0 + x / 8.0 * (1.0 + x / 9.0 * (1.0 + x / 10.0)))))))));
    }
    return exp(x) - 1.0;
}

// ln(1 + x) with full relative precision: for 1 + x in (1/√2, √2), 2 atanh(y) with
// y = x/(2 + x) (|y| < 0.1716), series 2(y + y³/3 + … + y¹¹/11) (truncation < y¹²/13 < 5e-11
// relative); log(1 + x) outside, where |ln(1 + x)| > 0.34 so log's absolute error stays small
// relative to the result. −∞ at x ≤ −1.
fn ln_1p(x: f32) -> f32 {
    if x > -0.29289322 && x < 0.41421356 {
        let y = x / (2.0 + x);
        let y2 = y * y;
        return 2.0 * y * (1.0 + y2 * (1.0 / 3.0 + y2 * (1.0 / 5.0 + y2 * (1.0 / 7.0 + y2 * (1.0 / 9.0
            + y2 * (1.0 / 11.0))))));
    }
    let u = 1.0 + x;
    if u <= 0.0 {
        return -f32_infinity();
    }
    return log(u);
}

// atan on [0, ∞) (Cephes atanf).
fn atan_positive(ax: f32) -> f32 {
    var y0 = 0.0;
    var z = ax;
    if ax > 2.414213562373095 {
        y0 = FRAC_PI_2;
        z = -1.0 / ax;
    } else if ax > 0.4142135623730950 {
        y0 = FRAC_PI_4;
        z = (ax - 1.0) / (ax + 1.0);
    }
    let z2 = z * z;
    let p = (((8.05374449538e-2 * z2 - 1.38776856032e-1) * z2 + 1.99777106478e-1) * z2 - 3.33329491539e-1) * z2 * z + z;
    return y0 + p;
}

// atan(x), Cephes accuracy.
fn atan_accurate(x: f32) -> f32 {
    return copysign(atan_positive(abs(x)), x);
}

// atan2(y, x) with Rust's quadrant conventions, Cephes accuracy (the ratio is taken with the
// smaller magnitude on top, so it never overflows).
fn atan2_accurate(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    if ax == 0.0 && ay == 0.0 {
        if bitcast<u32>(x) >= 0x80000000u {
            return copysign(PI, y);
        }
        return copysign(0.0, y);
    }
    var r: f32;
    if ay <= ax {
        r = atan_positive(ay / ax);
    } else {
        r = FRAC_PI_2 - atan_positive(ax / ay);
    }
    if x < 0.0 {
        r = PI - r;
    }
    return copysign(r, y);
}

// acos(x) for x in [−1, 1] as atan2(√((1 − x)(1 + x)), x).
fn acos_accurate(x: f32) -> f32 {
    let c = clamp(x, -1.0, 1.0);
    return atan2_accurate(sqrt(max((1.0 - c) * (1.0 + c), 0.0)), c);
}
