// Special functions with stated accuracy. Twin: crates/brdf/src/special.rs
//
// - erfc: Chebyshev fit of Press et al., Numerical Recipes (2nd ed., §6.2, erfcc), fractional
//   error < 1.2e-7. erf = 1 − erfc.
// - erf_inv: Giles 2010, "Approximating the erfinv function" (GPU Computing Gems Jade, ch. 10),
//   single-precision branch.
// - expm1: eˣ − 1 by Kahan's trick (eˣ − 1)·x / ln(eˣ).
// - ln_1p: ln(1 + x) by Kahan's trick x·ln(1 + x)/((1 + x) − 1) (Goldberg 1991, "What every
//   computer scientist should know about floating-point arithmetic", Theorem 4). WGSL has no
//   log1p: this stands in for Rust's f32::ln_1p and keeps relative precision for small x.
// - 16-point Gauss–Legendre rule on [0, 1], the same f32 nodes and weights as the Rust twin.
//
// GPU stand-ins for Rust std functions (WGSL builtins may be far less accurate than Rust's
// libm — on lavapipe atan2 and acos err by ~1e-4 relative, and exp/log near 1 lose the
// relative precision that Kahan's tricks need):
// - expm1 and ln_1p switch to their Taylor series for |x| < 1e-2 (5 terms; truncation error
//   < |x|⁶ < 1e-12 relative), Kahan's trick above.
// - atan_accurate / atan2_accurate: Cephes atanf (S. Moshier, Cephes Math Library, atanf.c:
//   range reduction at tan(π/8), tan(3π/8), degree-9 odd polynomial, peak relative error
//   1.9e-7); acos_accurate(x) = atan2(√((1 − x)(1 + x)), x).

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

// Error function, 1 − erfc(x).
fn erf(x: f32) -> f32 {
    return 1.0 - erfc(x);
}

// Inverse error function (Giles 2010, single precision); x clamped to (−1, 1).
fn erf_inv(x_in: f32) -> f32 {
    let x = clamp(x_in, -0.9999999, 0.9999999);
    var w = -log((1.0 - x) * (1.0 + x));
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

// eˣ − 1 with full relative precision near 0 (series below 1e-2, Kahan's trick above).
fn expm1(x: f32) -> f32 {
    if abs(x) < 1e-2 {
        return x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x * (1.0 / 120.0)))));
    }
    let u = exp(x);
    if u == 1.0 {
        return x;
    }
    let um1 = u - 1.0;
    if um1 == -1.0 {
        return -1.0;
    }
    return um1 * x / log(u);
}

// ln(1 + x) with full relative precision near 0 (series below 1e-2, Kahan's trick above);
// −∞ at x = −1.
fn ln_1p(x: f32) -> f32 {
    if abs(x) < 1e-2 {
        return x * (1.0 - x * (0.5 - x * (1.0 / 3.0 - x * (0.25 - x * 0.2))));
    }
    let u = 1.0 + x;
    if u == 1.0 {
        return x;
    }
    if u <= 0.0 {
        return -f32_infinity();
    }
    return log(u) * x / (u - 1.0);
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
