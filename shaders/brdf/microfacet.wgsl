// Microfacet normal distributions: D, Smith Λ and G1, sampling of the full NDF and of the
// distribution of visible normals, with their pdfs. Twin: crates/brdf/src/microfacet.rs
//
// Rust methods `Microfacet::name` are the functions `microfacet_name(mf, …)` here.
// Sources (see the twin for the full derivations):
// - GGX: Walter et al. 2007 eqs. 33–34; anisotropic product form Heitz 2014 eq. 85,
//   D(m) = 1 / (π αx αy ((mx/αx)² + (my/αy)² + mz²)²); Λ = x / (2(1 + √(1 + x))),
//   x = (αx²ωx² + αy²ωy²)/ωz² (Heitz 2014 eq. 86 without cancellation).
// - Beckmann: Walter et al. 2007 eq. 25; exact Λ = (exp(−a²)/(a√π) − erfc(a))/2 (Heitz 2014
//   eq. 80) = exp(−a²) h(a)/(2√π a), h = 1 − √π a erfcx(a) (erfcx_deficit); Walter's rational fit (eq. 27) as LAMBDA_WALTER.
// - Blinn–Phong: Walter et al. 2007 eq. 30, n = 2/α² − 2; exact Smith Λ by the projected-area
//   identity (Heitz 2014 eq. 17) with a 16-point Gauss–Legendre rule in u = cos^{n+1} θm,
//   integrating Λ's excess over ω·m directly (no subtraction).
// - VNDF sampling: GGX, Heitz 2018's distribution (JCGT 7(4)) with the spherical-cap mapping of
//   Dupuy & Benyoub 2023 (CGF 42(8)); Beckmann Jakob 2014 with pbrt-v3's
//   BeckmannSample11 inversion. pdf D_ω(m) = G1(ω)|ω·m|D(m)/|cos θ| (Heitz & d'Eon 2014 eq. 2).
// - Full-NDF sampling: Walter et al. 2007 eqs. 28, 29, 35 (pdf D(m) cos θm).

#import common/math
#import brdf/frame
#import brdf/special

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

// GGX D(m) for m = h/|h| from the unnormalised h and len2 = |h|² (Heitz 2014 eq. 85, the
// normalisation folded in): D = d_norm (|h|²/t)², t = (hx/αx)² + (hy/αy)² + hz², with
// d_norm = 1/(π αx αy), inv_ax = 1/αx, inv_ay = 1/αy. Twin of Rust `ggx_d_h`.
fn ggx_d_h(inv_ax: f32, inv_ay: f32, d_norm: f32, h: vec3<f32>, len2: f32) -> f32 {
    let sx = h.x * inv_ax;
    let sy = h.y * inv_ay;
    let r = len2 / (sx * sx + sy * sy + h.z * h.z);
    return d_norm * r * r;
}

// Beckmann D(m) for m = h/|h| from the unnormalised h and len2 = |h|² (Walter et al. 2007
// eq. 25 in h): e = ((hx/αx)² + (hy/αy)²)/hz², r = |h|²/hz², D = d_norm exp(−e) r²; 0 where
// hz = 0 or r overflows. Twin of Rust `beckmann_d_h`.
fn beckmann_d_h(inv_ax: f32, inv_ay: f32, d_norm: f32, h: vec3<f32>, len2: f32) -> f32 {
    let sx = h.x * inv_ax;
    let sy = h.y * inv_ay;
    let z2 = h.z * h.z;
    if !(z2 > 0.0) {
        return 0.0;
    }
    let e = (sx * sx + sy * sy) / z2;
    let r = len2 / z2;
    if !(r < f32_infinity()) {
        return 0.0;
    }
    return d_norm * (exp(-e) * r) * r;
}

// ℓ(ω) = √(αx²ωx² + αy²ωy² + ωz²): the GGX Smith terms in product form (Heitz 2014 eq. 86),
// G1 = 2|ωz|/(|ωz| + ℓ), G2/(4 cos θo cos θi) = 1/(2(ℓo |cos θi| + ℓi |cos θo|)).
// Twin of Rust `ggx_lambda_len`.
fn ggx_lambda_len(ax2: f32, ay2: f32, w: vec3<f32>) -> f32 {
    return sqrt(ax2 * w.x * w.x + ay2 * w.y * w.y + w.z * w.z);
}

// Does the distribution have the fused form (Rust `Microfacet::lanes` is Some): a rough lobe
// sampling visible normals, GGX or Beckmann with the exact Λ.
fn microfacet_has_fused(mf: Microfacet) -> bool {
    if mf.sampling != SAMPLING_VISIBLE || microfacet_effectively_smooth(mf) {
        return false;
    }
    return mf.kind == DIST_GGX || mf.kind == DIST_BECKMANN;
}

// D(h/|h|) from h and |h|² for a distribution with the fused form (Rust `LaneNdf::d`).
fn microfacet_d_h(mf: Microfacet, h: vec3<f32>, len2: f32) -> f32 {
    let ax = mf.alpha_x;
    let ay = mf.alpha_y;
    let d_norm = FRAC_1_PI / (ax * ay);
    if mf.kind == DIST_GGX {
        return ggx_d_h(1.0 / ax, 1.0 / ay, d_norm, h, len2);
    }
    return beckmann_d_h(1.0 / ax, 1.0 / ay, d_norm, h, len2);
}

// (Vd, Pd) with 1/Vd = G2(wo, wi)/(4 c_o c_i) and 1/Pd = G1(wo)/(4 c_o), for wo, wi with
// z = c_o, c_i ≥ 0 (Rust `LaneNdf::vis_pdf_den`; Heitz 2014 eqs. 98–99): GGX
// Vd = 2(ℓo c_i + ℓi c_o), Pd = 2(c_o + ℓo); Beckmann Vd = 4 c_o c_i (1 + Λo + Λi),
// Pd = 4 c_o (1 + Λo), Λ exact or Walter's by the material's mode.
fn microfacet_vis_pdf_den(mf: Microfacet, wo: vec3<f32>, wi: vec3<f32>) -> vec2<f32> {
    let ax2 = mf.alpha_x * mf.alpha_x;
    let ay2 = mf.alpha_y * mf.alpha_y;
    if mf.kind == DIST_GGX {
        let lo = ggx_lambda_len(ax2, ay2, wo);
        let li = ggx_lambda_len(ax2, ay2, wi);
        return vec2<f32>(2.0 * (lo * wi.z + li * wo.z), 2.0 * (wo.z + lo));
    }
    let so = ax2 * wo.x * wo.x + ay2 * wo.y * wo.y;
    let si = ax2 * wi.x * wi.x + ay2 * wi.y * wi.y;
    var lo: f32;
    var li: f32;
    if mf.lambda_mode == LAMBDA_WALTER {
        lo = walter_lambda(wo.z, so);
        li = walter_lambda(wi.z, si);
    } else {
        lo = beckmann_lambda(wo.z, so);
        li = beckmann_lambda(wi.z, si);
    }
    let four_co = 4.0 * wo.z;
    return vec2<f32>(four_co * wi.z * (1.0 + lo + li), four_co * (1.0 + lo));
}

// The fused microfacet reflection core (Rust `reflection_lanes`).
struct ReflectionFused {
    // Both directions on one side.
    valid: bool,
    // D/Vd = D G2/(4 c_o c_i).
    dv: f32,
    // D/Pd = D G1(wo)/(4 c_o), already 0 unless valid and wo·h > 0.
    pdf: f32,
    // wo·h and |h|², from which the Fresnel cosine wo·m = wo·h/|h| (reflection_cos) or its
    // square (reflection_cos2_front) is taken (Rust `HalfCos`).
    oh: f32,
    len2: f32,
}

// wo·m = wo·h/|h| (Rust `HalfCos::cos`).
fn reflection_cos(r: ReflectionFused) -> f32 {
    return r.oh / sqrt(r.len2);
}

// max(wo·m, 0)² = (wo·h)²/|h|² where wo·h > 0, else 0 (Rust `HalfCos::cos2_front`).
fn reflection_cos2_front(r: ReflectionFused) -> f32 {
    return select(0.0, r.oh * r.oh / r.len2, r.oh > 0.0);
}

// For a pair mirrored to the upper hemisphere, h = wo + wi unnormalised (Walter et al. 2007
// eqs. 14 and 20; Heitz 2018 eq. 3 for the visible-normal pdf). `mf` must have the fused form.
fn reflection_fused(mf: Microfacet, wo: vec3<f32>, wi: vec3<f32>) -> ReflectionFused {
    let co = abs(wo.z);
    let ci = abs(wi.z);
    let h = vec3<f32>(wo.x + wi.x, wo.y + wi.y, co + ci);
    let len2 = h.x * h.x + h.y * h.y + h.z * h.z;
    let oh = wo.x * h.x + wo.y * h.y + co * h.z;
    // One side by the signs; |h|² a normal f32 and Vd > 0 (both fail only when both cosines
    // are below ~1e-19: then f = pdf = 0, not 0/0). Twin of Rust reflection_lanes.
    if !same_side(wo.z, wi.z) || len2 < F32_MIN_POSITIVE {
        return ReflectionFused(false, 0.0, 0.0, 0.0, 1.0);
    }
    let d = microfacet_d_h(mf, h, len2);
    let den = microfacet_vis_pdf_den(mf, vec3<f32>(wo.x, wo.y, co), vec3<f32>(wi.x, wi.y, ci));
    if !(den.x > 0.0) {
        return ReflectionFused(false, 0.0, 0.0, 0.0, 1.0);
    }
    let pdf = select(0.0, d / den.y, oh > 0.0);
    return ReflectionFused(true, d / den.x, pdf, oh, len2);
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
            return ggx_d_h(1.0 / ax, 1.0 / ay, FRAC_1_PI / (ax * ay), m, 1.0);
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

// Exact Beckmann Λ for |cos θ| = c and s2 = αx²ωx² + αy²ωy²: (exp(−a²)/(a√π) − erfc(a))/2
// = exp(−a²) h(a)/(2√π a), a = c/√s2, h = erfcx_deficit (one exponential, no cancellation).
// Not the CPU twin's form: Rust takes L(a)/a with L = aΛ a piecewise quintic whose
// coefficients each lane looks up by a register permute; here a dynamically indexed table
// lives in per-invocation memory, and on lavapipe that form ran the fused Beckmann conductor at
// 56–85 Mevals/s against 130 for this one (docs/PERFORMANCE.md, session 8). Both are exact to
// ~1e-6 (Rust's `gpu_form_of_beckmann_lambda_agrees`; GPU = CPU in `conformance`).
fn beckmann_lambda(c: f32, s2: f32) -> f32 {
    if s2 == 0.0 {
        return 0.0;
    }
    let a = c / sqrt(s2);
    if a > 9.0 {
        return 0.0;
    }
    return exp(-a * a) * erfcx_deficit(a) / (a * (2.0 * sqrt(PI)));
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

// Exact Smith Λ of the isotropic Blinn–Phong distribution (see the twin for the derivation),
// integrated as the excess over ω·m so there is no subtraction:
// Λ = (n+2)/(n+1) sⁿ⁺¹ (s/π) Σ wᵢ sm g(r) / c with q = 1 − t/s = −expm1(ln xᵢ/(n+1)),
// sm² = c² + s² q(2 − q), 1 − r = s q(2 − q)(c² + s²) / (sm (s sm + c t)).
fn blinn_lambda(c: f32, s2: f32, n: f32) -> f32 {
    let s = min(sqrt(s2), 1.0);
    if s == 0.0 {
        return 0.0;
    }
    if c == 0.0 {
        return f32_infinity();
    }
    let c2 = c * c;
    let ln_s2 = log_sin2(c2, s2);
    let upper = exp(0.5 * (n + 1.0) * ln_s2);
    if upper == 0.0 {
        return 0.0;
    }
    var sum = 0.0;
    for (var i = 0u; i < 16u; i++) {
        let wgt = GL16_W[i];
        let q = -expm1(GL16_LN_X[i] / (n + 1.0));
        let q2 = q * (2.0 - q);
        let t = s * (1.0 - q);
        let sm = sqrt(c2 + s2 * q2);
        let d = min(s * q2 * (c2 + s2) / (sm * (s * sm + c * t)), 1.0);
        sum += wgt * sm * blinn_masked_excess(d);
    }
    return (n + 2.0) / (n + 1.0) * upper * (s * FRAC_1_PI) * sum / c;
}

// g(r) = √(1 − r²) − r acos r = sin ψ − ψ cos ψ from d = 1 − r, ψ = atan2(√(d(2 − d)), 1 − d);
// the Taylor series Σₖ (−1)^{k+1} 2k ψ^{2k+1}/(2k+1)! (6 terms) below ψ = 1, where the direct
// form cancels.
fn blinn_masked_excess(d_in: f32) -> f32 {
    let d = clamp(d_in, 0.0, 1.0);
    let sin_psi = sqrt(d * (2.0 - d));
    let cos_psi = 1.0 - d;
    let psi = atan2_accurate(sin_psi, cos_psi);
    if psi < 1.0 {
        let p2 = psi * psi;
        let series = 1.0 / 3.0
            + p2 * (-1.0 / 30.0
                + p2 * (1.0 / 840.0
                    + p2 * (-1.0 / 45360.0 + p2 * (1.0 / 3991680.0 - p2 / 518918400.0))));
        return psi * p2 * series;
    }
    return sin_psi - psi * cos_psi;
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

// Relative CDF residual at which the Newton–bisection of beckmann_sample11 stops.
const BECKMANN_SAMPLE_TOLERANCE: f32 = 1e-5;

// Jakob 2014 visible-slope sampling for the unit-width Beckmann distribution, with pbrt-v3's
// BeckmannSample11 Newton–bisection reformulated (see the twin): the unknown is β = 1 + erf(x_m)
// below u = C(β = 1) = N (1 + k) and γ = erfc(x_m) above, C = N (β + k exp(−x²)),
// 1 − C = N ((γ − γc) + k exp(−x²) expm1((x − cot θ)(x + cot θ))), derivative N (1 − x tanθ),
// initial guesses β = −(1 + c)·expm1(fit·ln(1 − u)), γ = γc + (1 + c)(1 − u)^fit, stop at a
// relative residual 1e-5 of u or of 1 − u.
fn beckmann_sample11(cos_i: f32, u1: f32, u2: f32) -> vec2<f32> {
    if cos_i > 0.9999 {
        let r = sqrt(-ln_1p(-u1));
        let phi = 2.0 * PI * u2;
        return vec2<f32>(r * cos(phi), r * sin(phi));
    }
    let sin_i = sqrt(max(1.0 - cos_i * cos_i, 0.0));
    let tan_i = sin_i / cos_i;
    let cot_i = 1.0 / tan_i;
    let gamma_c = erfc(cot_i);
    let beta_c = 2.0 - gamma_c;
    let k = tan_i / sqrt(PI);
    let normalization = 1.0 / (beta_c + k * exp(-cot_i * cot_i));
    let sample_x = max(u1, 1e-6);
    let theta_i = acos_accurate(cos_i);
    let fit = 1.0 + theta_i * (-0.876 + theta_i * (0.4265 - 0.0594 * theta_i));
    let upper = sample_x > normalization * (1.0 + k);
    var goal = sample_x;
    var lo = 0.0;
    var hi = 1.0;
    var v: f32;
    if upper {
        goal = 1.0 - sample_x;
        lo = gamma_c;
        v = gamma_c + beta_c * pow(goal, fit);
    } else {
        v = -beta_c * expm1(fit * ln_1p(-sample_x));
    }
    for (var it = 0; it < 9; it++) {
        if !(v >= lo && v <= hi) {
            v = 0.5 * (lo + hi);
        }
        let r = beckmann_cdf_residual(v, upper, goal, k, cot_i, gamma_c, normalization);
        if abs(r.y) < BECKMANN_SAMPLE_TOLERANCE * goal {
            break;
        }
        if r.y > 0.0 {
            hi = v;
        } else {
            lo = v;
        }
        v -= r.y / (normalization * (1.0 - r.x * tan_i));
    }
    var x = erf_inv_1p(v);
    if upper {
        x = -x;
    }
    return vec2<f32>(x, erf_inv(2.0 * max(u2, 1e-6) - 1.0));
}

// The slope x and the residual of beckmann_sample11's CDF for the unknown v (β for the lower
// half, γ for the upper): C(β) − u or (1 − C(γ)) − (1 − u), as (x, residual).
fn beckmann_cdf_residual(
    v: f32,
    upper: bool,
    goal: f32,
    k: f32,
    cot_i: f32,
    gamma_c: f32,
    normalization: f32,
) -> vec2<f32> {
    if upper {
        let x = -erf_inv_1p(v);
        let tail = k * exp(-x * x) * expm1((x - cot_i) * (x + cot_i));
        return vec2<f32>(x, normalization * ((v - gamma_c) + tail) - goal);
    }
    let x = erf_inv_1p(v);
    return vec2<f32>(x, normalization * (v + k * exp(-x * x)) - goal);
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
