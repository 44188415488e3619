// Microfacet normal distributions: D, Smith Λ and G1, sampling of the full NDF and of the
// distribution of visible normals, with their pdfs. Twin: crates/brdf/src/microfacet.rs
//
// Rust methods `Microfacet::name` are the functions `microfacet_name(mf, …)` here.
// Sources (see the twin for the full derivations):
// - GGX: Walter et al. 2007 eqs. 33–34; anisotropic product form Heitz 2014 eq. 85,
//   D(m) = 1 / (π αx αy ((mx/αx)² + (my/αy)² + mz²)²); Λ = x / (2(1 + √(1 + x))),
//   x = (αx²ωx² + αy²ωy²)/ωz² (Heitz 2014 eq. 86 without cancellation).
// - Beckmann: Walter et al. 2007 eq. 25; exact Λ = (exp(−a²)/(a√π) − erfc(a))/2 (Heitz 2014
//   eq. 80); Walter's rational fit (eq. 27) as LAMBDA_WALTER.
// - Blinn–Phong: Walter et al. 2007 eq. 30, n = 2/α² − 2; exact Smith Λ by the projected-area
//   identity (Heitz 2014 eq. 17) with a 16-point Gauss–Legendre rule in u = cos^{n+1} θm.
// - VNDF sampling: GGX, Heitz 2018's distribution (JCGT 7(4)) with the spherical-cap mapping of
//   Dupuy & Benyoub 2023 (CGF 42(8)); Beckmann Jakob 2014 with pbrt-v3's
//   BeckmannSample11 inversion. pdf D_ω(m) = G1(ω)|ω·m|D(m)/|cos θ| (Heitz & d'Eon 2014 eq. 2).
// - Full-NDF sampling: Walter et al. 2007 eqs. 28, 29, 35 (pdf D(m) cos θm).

// Below this α (max of αx, αy) a lobe is a delta (pbrt-v4 EffectivelySmooth).
const SMOOTH_ALPHA: f32 = 1e-3;
// Lower clamp of each α of a rough lobe (applied on the CPU when the material is packed).
const MIN_ALPHA: f32 = 1e-4;

// DistributionKind tags (Rust enum order).
const DIST_BECKMANN: u32 = 0u;
const DIST_GGX: u32 = 1u;
const DIST_BLINN: u32 = 2u;
// LambdaMode tags.
const LAMBDA_EXACT: u32 = 0u;
const LAMBDA_WALTER: u32 = 1u;
// SamplingMode tags.
const SAMPLING_VISIBLE: u32 = 0u;
const SAMPLING_FULL: u32 = 1u;

// A microfacet distribution with its (already clamped) widths.
struct Microfacet {
    kind: u32,
    alpha_x: f32,
    alpha_y: f32,
    lambda_mode: u32,
    sampling: u32,
}

// Blinn–Phong exponent n = 2/α² − 2, clamped at 0.
fn blinn_exponent(alpha: f32) -> f32 {
    return max(2.0 / (alpha * alpha) - 2.0, 0.0);
}

// True when the lobe is a delta.
fn microfacet_effectively_smooth(mf: Microfacet) -> bool {
    return max(mf.alpha_x, mf.alpha_y) < SMOOTH_ALPHA;
}

// The normal distribution D(m), even in mz.
fn microfacet_d(mf: Microfacet, m: vec3<f32>) -> f32 {
    let z2 = m.z * m.z;
    if z2 == 0.0 {
        return 0.0;
    }
    let ax = mf.alpha_x;
    let ay = mf.alpha_y;
    switch mf.kind {
        case DIST_GGX: {
            let sx = m.x / ax;
            let sy = m.y / ay;
            let t = sx * sx + sy * sy + z2;
            return 1.0 / (PI * ax * ay * t * t);
        }
        case DIST_BECKMANN: {
            let sx = m.x / ax;
            let sy = m.y / ay;
            let e = (sx * sx + sy * sy) / z2;
            return exp(-e) / (PI * ax * ay * z2 * z2);
        }
        default: {
            let n = blinn_exponent(ax);
            return (n + 2.0) * 0.5 * FRAC_1_PI * exp(blinn_log_cos_pow(n, m.x * m.x + m.y * m.y, z2));
        }
    }
}

// Smith's Λ(ω); +∞ on the horizon.
fn microfacet_lambda(mf: Microfacet, w: vec3<f32>) -> f32 {
    let z2 = w.z * w.z;
    let s2 = mf.alpha_x * mf.alpha_x * w.x * w.x + mf.alpha_y * mf.alpha_y * w.y * w.y;
    if z2 == 0.0 {
        if s2 > 0.0 {
            return f32_infinity();
        }
        return 0.0;
    }
    if mf.kind == DIST_GGX {
        let x = s2 / z2;
        return x / (2.0 * (1.0 + sqrt(1.0 + x)));
    }
    if mf.lambda_mode == LAMBDA_WALTER {
        return walter_lambda(abs(w.z), s2);
    }
    if mf.kind == DIST_BECKMANN {
        return beckmann_lambda(abs(w.z), s2);
    }
    return blinn_lambda(abs(w.z), sin2_theta(w), blinn_exponent(mf.alpha_x));
}

// G1(ω) = 1 / (1 + Λ(ω)).
fn microfacet_g1(mf: Microfacet, w: vec3<f32>) -> f32 {
    return 1.0 / (1.0 + microfacet_lambda(mf, w));
}

// pdf of microfacet_sample_wm for normal m given w (solid-angle measure on m).
fn microfacet_pdf_wm(mf: Microfacet, w: vec3<f32>, m: vec3<f32>) -> f32 {
    if mf.sampling == SAMPLING_VISIBLE {
        return microfacet_d_visible(mf, w, m);
    }
    return microfacet_d(mf, m) * abs(m.z);
}

// D_ω(m) = G1(ω) |ω·m| D(m) / |cos θ|.
fn microfacet_d_visible(mf: Microfacet, w: vec3<f32>, m: vec3<f32>) -> f32 {
    let c = abs(cos_theta(w));
    if c == 0.0 {
        return 0.0;
    }
    return microfacet_g1(mf, w) / c * microfacet_d(mf, m) * abs(dot3(w, m));
}

// Samples a microfacet normal in the upper hemisphere.
fn microfacet_sample_wm(mf: Microfacet, w: vec3<f32>, u: vec2<f32>) -> vec3<f32> {
    if mf.sampling == SAMPLING_VISIBLE {
        return microfacet_sample_visible(mf, w, u);
    }
    return microfacet_sample_full(mf, u);
}

// Samples the full NDF, pdf D(m) cos θm (Walter et al. 2007 eqs. 28, 29, 35); the azimuth of an
// anisotropic width is drawn in the stretched space (Heitz 2014 §5.3).
fn microfacet_sample_full(mf: Microfacet, u: vec2<f32>) -> vec3<f32> {
    let ax = mf.alpha_x;
    let ay = mf.alpha_y;
    let phi_s = 2.0 * PI * u.y;
    let sp = sin(phi_s);
    let cp = cos(phi_s);
    var dir = vec2<f32>(ax * cp, ay * sp);
    let len2 = dir.x * dir.x + dir.y * dir.y;
    let a2 = len2;
    if len2 > 0.0 {
        dir = dir / sqrt(len2);
    } else {
        dir = vec2<f32>(1.0, 0.0);
    }
    var sin_t: f32;
    var cos_t: f32;
    switch mf.kind {
        case DIST_GGX: {
            let t2 = a2 * u.x / max(1.0 - u.x, F32_MIN_POSITIVE);
            let c = 1.0 / sqrt(1.0 + t2);
            sin_t = sqrt(t2) * c;
            cos_t = c;
        }
        case DIST_BECKMANN: {
            let t2 = -a2 * ln_1p(-u.x);
            let c = 1.0 / sqrt(1.0 + t2);
            sin_t = sqrt(t2) * c;
            cos_t = c;
        }
        default: {
            let n = blinn_exponent(ax);
            let e = 2.0 * log(max(u.x, F32_MIN_POSITIVE)) / (n + 2.0);
            let s2 = clamp(-expm1(e), 0.0, 1.0);
            sin_t = sqrt(s2);
            cos_t = sqrt(exp(e));
        }
    }
    return normalize3(vec3<f32>(sin_t * dir.x, sin_t * dir.y, cos_t));
}

// Samples the distribution of visible normals as seen from w.
fn microfacet_sample_visible(mf: Microfacet, w: vec3<f32>, u: vec2<f32>) -> vec3<f32> {
    switch mf.kind {
        case DIST_GGX: {
            return sample_ggx_vndf(w, mf.alpha_x, mf.alpha_y, u);
        }
        case DIST_BECKMANN: {
            return sample_beckmann_vndf(w, mf.alpha_x, mf.alpha_y, u);
        }
        default: {
            return microfacet_sample_full(mf, u);
        }
    }
}

// Exact Beckmann Λ for |cos θ| = c and s2 = αx²ωx² + αy²ωy².
fn beckmann_lambda(c: f32, s2: f32) -> f32 {
    if s2 == 0.0 {
        return 0.0;
    }
    let a = c / sqrt(s2);
    if a > 9.0 {
        return 0.0;
    }
    let l = 0.5 * (exp(-a * a) / (a * sqrt(PI)) - erfc(a));
    return max(l, 0.0);
}

// Walter et al. 2007 eq. 27 as a Λ (pbrt-v3 BeckmannDistribution::Lambda).
fn walter_lambda(c: f32, s2: f32) -> f32 {
    if s2 == 0.0 {
        return 0.0;
    }
    let a = c / sqrt(s2);
    if a >= 1.6 {
        return 0.0;
    }
    return (1.0 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a);
}

// Exact Smith Λ of the isotropic Blinn–Phong distribution (see the twin for the derivation).
fn blinn_lambda(c: f32, s2: f32, n: f32) -> f32 {
    let s = min(sqrt(s2), 1.0);
    if s == 0.0 {
        return 0.0;
    }
    if c == 0.0 {
        return f32_infinity();
    }
    let ln_s2 = log_sin2(c * c, s2);
    let upper = exp(0.5 * (n + 1.0) * ln_s2);
    if upper == 0.0 {
        return 0.0;
    }
    var sum = 0.0;
    for (var i = 0u; i < 16u; i++) {
        let x = GL16_X[i];
        let wgt = GL16_W[i];
        let t = exp(log(x) / (n + 1.0) + 0.5 * ln_s2);
        let sm = sqrt(max(1.0 - t * t, 0.0));
        let r = min(c * t / (s * sm), 1.0);
        let a = FRAC_1_PI * (c * t * acos_accurate(-r) + s * sm * sqrt(max(1.0 - r * r, 0.0)));
        sum += wgt * a;
    }
    let partial = (n + 2.0) / (n + 1.0) * upper * sum;
    return max(partial / c - exp(0.5 * (n + 2.0) * ln_s2), 0.0);
}

// ln sin²θ from cos²θ = c2 and sin²θ = s2 of a (nearly) unit vector, normalised by c2 + s2 and
// taken from the smaller of the two so that it keeps relative precision at both ends.
fn log_sin2(c2: f32, s2: f32) -> f32 {
    let n2 = c2 + s2;
    if s2 < c2 {
        return log(s2 / n2);
    }
    return ln_1p(-c2 / n2);
}

// ln cosⁿθm = (n/2) ln(1 − sin²θm) from the components (sin²θm = s2 / (s2 + z2)), so a large
// exponent does not amplify the rounding of mz near 1; 0 for n = 0.
fn blinn_log_cos_pow(n: f32, s2: f32, z2: f32) -> f32 {
    if n == 0.0 {
        return 0.0;
    }
    return 0.5 * n * log_cos2(z2, s2);
}

// ln cos²θ from cos²θ = c2 and sin²θ = s2 (the mirror of log_sin2).
fn log_cos2(c2: f32, s2: f32) -> f32 {
    let n2 = c2 + s2;
    if c2 < s2 {
        return log(c2 / n2);
    }
    return ln_1p(-s2 / n2);
}

// Visible-normal sampling for GGX: the distribution of Heitz 2018 (JCGT 7(4)) drawn with the
// spherical-cap mapping of Dupuy & Benyoub 2023 (CGF 42(8), listing 3): c uniform on the cap
// c_z ≥ −wh_z of the unit sphere, h = c + wh. Without cancellation (see the twin): z is never
// formed, sin²θ = (1 − z)(1 + z) with 1 − z = u.x (1 + wh_z), 1 + z = (1 − wh_z) + h_z,
// 1 − wh_z = (wh_x² + wh_y²)/(1 + wh_z), h_z = (1 − u.x)(1 + wh_z).
fn sample_ggx_vndf(w: vec3<f32>, ax: f32, ay: f32, u: vec2<f32>) -> vec3<f32> {
    var wh = normalize3(vec3<f32>(ax * w.x, ay * w.y, w.z));
    if wh.z < 0.0 {
        wh = -wh;
    }
    let one_plus_whz = 1.0 + wh.z;
    let one_minus_whz = (wh.x * wh.x + wh.y * wh.y) / one_plus_whz;
    let one_minus_z = u.x * one_plus_whz;
    let hz = (1.0 - u.x) * one_plus_whz;
    let one_plus_z = one_minus_whz + hz;
    let sin_t = sqrt(max(one_minus_z * one_plus_z, 0.0));
    let phi = 2.0 * PI * u.y;
    let sp = sin(phi);
    let cp = cos(phi);
    let h = vec3<f32>(sin_t * cp + wh.x, sin_t * sp + wh.y, hz);
    return normalize3(vec3<f32>(ax * h.x, ay * h.y, max(h.z, 1e-6)));
}

// Jakob 2014 visible-slope sampling for the unit-width Beckmann distribution, with the
// Newton–bisection inversion of pbrt-v3 BeckmannSample11.
fn beckmann_sample11(cos_i: f32, u1: f32, u2: f32) -> vec2<f32> {
    if cos_i > 0.9999 {
        let r = sqrt(-ln_1p(-u1));
        let phi = 2.0 * PI * u2;
        return vec2<f32>(r * cos(phi), r * sin(phi));
    }
    let sin_i = sqrt(max(1.0 - cos_i * cos_i, 0.0));
    let tan_i = sin_i / cos_i;
    let cot_i = 1.0 / tan_i;
    var a = -1.0;
    var c = erf(cot_i);
    let sample_x = max(u1, 1e-6);
    let theta_i = acos_accurate(cos_i);
    let fit = 1.0 + theta_i * (-0.876 + theta_i * (0.4265 - 0.0594 * theta_i));
    var b = c - (1.0 + c) * pow(1.0 - sample_x, fit);
    let inv_sqrt_pi = 1.0 / sqrt(PI);
    let normalization = 1.0 / (1.0 + c + inv_sqrt_pi * tan_i * exp(-cot_i * cot_i));
    for (var it = 0; it < 9; it++) {
        if !(b >= a && b <= c) {
            b = 0.5 * (a + c);
        }
        let inv_erf = erf_inv(b);
        let value = normalization * (1.0 + b + inv_sqrt_pi * tan_i * exp(-inv_erf * inv_erf)) - sample_x;
        let derivative = normalization * (1.0 - inv_erf * tan_i);
        if abs(value) < 1e-5 {
            break;
        }
        if value > 0.0 {
            c = b;
        } else {
            a = b;
        }
        b -= value / derivative;
    }
    return vec2<f32>(erf_inv(b), erf_inv(2.0 * max(u2, 1e-6) - 1.0));
}

// Beckmann visible-normal sampling by stretching (Heitz & d'Eon 2014, §4).
fn sample_beckmann_vndf(w: vec3<f32>, ax: f32, ay: f32, u: vec2<f32>) -> vec3<f32> {
    var ws = normalize3(vec3<f32>(ax * w.x, ay * w.y, w.z));
    if ws.z < 0.0 {
        ws = -ws;
    }
    let s2 = sin2_theta(ws);
    var cos_phi = 1.0;
    var sin_phi = 0.0;
    if s2 > 0.0 {
        let s = sqrt(s2);
        cos_phi = ws.x / s;
        sin_phi = ws.y / s;
    }
    let slope = beckmann_sample11(ws.z, u.x, u.y);
    let sx = cos_phi * slope.x - sin_phi * slope.y;
    let sy = sin_phi * slope.x + cos_phi * slope.y;
    return normalize3(vec3<f32>(-sx * ax, -sy * ay, 1.0));
}
