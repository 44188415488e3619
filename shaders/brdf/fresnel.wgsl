// Fresnel reflectance. Twin: crates/brdf/src/fresnel.rs
//
// - Exact unpolarized dielectric reflectance from either side, with total internal reflection
//   (Born & Wolf, Principles of Optics, §1.5.2; pbrt-v4 FrDielectric, §9.3.1).
// - Exact unpolarized conductor reflectance for a complex relative IOR η + ik, in Mitsuba 3's
//   real form (2 sqrt + 2 div per channel; the equations of pbrt-v4 FrComplex, §9.3.6), per
//   RGB channel.
// - Schlick 1994, eq. 15: F ≈ F0 + (1 − F0)(1 − cos θ)⁵; from the denser side the transmitted
//   cosine is used and TIR returns 1.

#import brdf/frame

// FresnelMode tags (Rust enum order).
const FRESNEL_EXACT: u32 = 0u;
const FRESNEL_SCHLICK: u32 = 1u;
const FRESNEL_NONE: u32 = 2u;

// (|r_s|², |r_p|²) of a dielectric interface; cos_i < 0 arrives from inside,
// eta = η_inside / η_outside. (1, 1) under total internal reflection.
fn fresnel_dielectric_polarized(cos_i_in: f32, eta_in: f32) -> vec2<f32> {
    var cos_i = clamp(cos_i_in, -1.0, 1.0);
    var eta = eta_in;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = max(1.0 - cos_i * cos_i, 0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return vec2<f32>(1.0, 1.0);
    }
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return vec2<f32>(r_perp * r_perp, r_parl * r_parl);
}

// Unpolarized dielectric Fresnel reflectance, (|r_s|² + |r_p|²) / 2.
fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let r = fresnel_dielectric_polarized(cos_i, eta);
    return 0.5 * (r.x + r.y);
}

// Exact unpolarized transmittance 1 − F from both |cosines| (Born & Wolf §1.5.3:
// t_s = 4 ηi ci ηt ct / (ηi ci + ηt ct)², t_p = 4 ηi ci ηt ct / (ηt ci + ηi ct)², T = (t_s + t_p)/2),
// eta = ηt / ηi; no cancellation near the critical angle, symmetric under swapping the sides.
fn fresnel_dielectric_transmittance(cos_i: f32, cos_t: f32, eta: f32) -> f32 {
    let ci = abs(cos_i);
    let ct = abs(cos_t);
    let a = ci + eta * ct;
    let b = eta * ci + ct;
    if a <= 0.0 || b <= 0.0 {
        return 0.0;
    }
    let num = 4.0 * eta * ci * ct;
    return clamp(0.5 * (num / (a * a) + num / (b * b)), 0.0, 1.0);
}

// Normal-incidence reflectance ((η − 1)/(η + 1))².
fn f0_from_ior(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    return r * r;
}

// Schlick's approximation for a given normal-incidence reflectance.
fn fresnel_schlick(f0: vec3<f32>, cos_i: f32) -> vec3<f32> {
    let m = clamp(1.0 - abs(cos_i), 0.0, 1.0);
    let m2 = m * m;
    return f0 + (vec3<f32>(1.0) - f0) * (m2 * m2 * m);
}

// Schlick for a dielectric from either side (eta = η_inside / η_outside).
fn fresnel_schlick_dielectric(cos_i: f32, eta: f32) -> f32 {
    let f0 = f0_from_ior(eta);
    var c = clamp(cos_i, -1.0, 1.0);
    var e = eta;
    if c < 0.0 {
        e = 1.0 / e;
        c = -c;
    }
    if e < 1.0 {
        let sin2_t = max(1.0 - c * c, 0.0) / (e * e);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        c = sqrt(1.0 - sin2_t);
    }
    return fresnel_schlick(vec3<f32>(f0), c).x;
}

// Dielectric Fresnel in the requested mode.
fn fresnel_dielectric_mode(mode: u32, cos_i: f32, eta: f32) -> f32 {
    switch mode {
        case FRESNEL_EXACT: {
            return fresnel_dielectric(cos_i, eta);
        }
        case FRESNEL_SCHLICK: {
            return fresnel_schlick_dielectric(cos_i, eta);
        }
        default: {
            return 1.0;
        }
    }
}

// Per-channel constants of fresnel_conductor_real: (η² − k², 4η²k²).
fn conductor_fresnel_consts(eta: f32, k: f32) -> vec2<f32> {
    let e2 = eta * eta;
    let k2 = k * k;
    return vec2<f32>(e2 - k2, 4.0 * e2 * k2);
}

// Exact unpolarized conductor reflectance in real arithmetic (Mitsuba 3 fresnel_conductor;
// Lagarde 2013, "Memo on Fresnel equations"): c = cos θi, s² = 1 − c², t = η² − k² − s²,
// a²+b² = √(t² + 4η²k²), a = √((a²+b² + t)/2),
// Rs = (a²+b² + c² − 2ac)/(a²+b² + c² + 2ac),
// Rp = Rs (c²(a²+b²) + s⁴ − 2ac s²)/(c²(a²+b²) + s⁴ + 2ac s²), F = (Rs + Rp)/2.
// A ratio with a zero denominator (0 + 0i at normal incidence, 1 + 0i at grazing) is 1.
fn fresnel_conductor_real(cos_i: f32, a_re: f32, b4: f32) -> f32 {
    let c = clamp(cos_i, 0.0, 1.0);
    return fresnel_conductor_real_c2(c * c, a_re, b4);
}

// fresnel_conductor_real from c² = cos²θi (clamped to [0, 1]): c enters only as
// 2ac = √(2c²(a²+b² + t)). F = (Rs + Rp)/2 = Rs t3/dp = (t1 − t2) t3/(ds dp); ds = 0 or
// dp = 0 only where the limit is F = 1 (grazing; the ideal reflector at normal incidence).
fn fresnel_conductor_real_c2(c2_in: f32, a_re: f32, b4: f32) -> f32 {
    let c2 = clamp(c2_in, 0.0, 1.0);
    let s2 = 1.0 - c2;
    let t = a_re - s2;
    let a2b2 = sqrt(t * t + b4);
    let t1 = a2b2 + c2;
    let t2 = sqrt(2.0 * c2 * max(a2b2 + t, 0.0));
    let den_s = t1 + t2;
    let t3 = a2b2 * c2 + s2 * s2;
    let den_p = t3 + t2 * s2;
    let den = den_s * den_p;
    return clamp(select(1.0, (t1 - t2) * t3 / den, den > 0.0), 0.0, 1.0);
}

// Exact conductor reflectance for one channel (fresnel_conductor_real); 0 + 0i is the ideal
// reflector.
fn fresnel_complex(cos_i: f32, eta: f32, k: f32) -> f32 {
    let ab = conductor_fresnel_consts(eta, k);
    return fresnel_conductor_real(cos_i, ab.x, ab.y);
}

// Exact conductor reflectance per RGB channel.
fn fresnel_conductor(cos_i: f32, eta: vec3<f32>, k: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        fresnel_complex(cos_i, eta.x, k.x),
        fresnel_complex(cos_i, eta.y, k.y),
        fresnel_complex(cos_i, eta.z, k.z),
    );
}

// Normal-incidence conductor reflectance ((η − 1)² + k²) / ((η + 1)² + k²).
fn f0_conductor(eta: vec3<f32>, k: vec3<f32>) -> vec3<f32> {
    let k2 = k * k;
    let num = (eta - vec3<f32>(1.0)) * (eta - vec3<f32>(1.0)) + k2;
    let den = (eta + vec3<f32>(1.0)) * (eta + vec3<f32>(1.0)) + k2;
    return num / den;
}
