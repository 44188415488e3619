// Smooth and rough dielectrics. Twin: crates/brdf/src/dielectric.rs
//
// Rough: Walter, Marschner, Li & Torrance 2007, reflection eq. 20 and transmission eq. 21 in
// radiance mode (the 1/η'² factor of Veach 1997 §5.2, as pbrt-v4 and Mitsuba 3):
//   f_r = F D G / (4 |cos θo| |cos θi|),                     m = ±normalize(wo + wi)
//   f_t = |wi·m| |wo·m| (1 − F) D G / (|cos θi| |cos θo| (wi·m + wo·m/η')²) / η'²,
//         m = ±normalize(η' wi + wo),  η' = η(wi side)/η(wo side)
// Half vectors flipped up, back-facing facets rejected; lobe chosen with probability F or
// 1 − F; pdf Jacobians 1/(4|wo·m|) and |wi·m|/(wi·m + wo·m/η')² (Walter eqs. 14, 17).
// pbrt-v4 DielectricBxDF. Smooth or index-matched (η = 1) interfaces are delta lobes.

#import brdf/frame
#import brdf/fresnel
#import brdf/masking
#import brdf/microfacet
#import brdf/sample

// A dielectric interface, eta = η_inside / η_outside (inside = −z); `fresnel` is a FRESNEL_* tag.
struct Dielectric {
    mf: Microfacet,
    masking: u32,
    fresnel: u32,
    eta: f32,
}

// Rust's Option<(Vec3, f32, bool)> of half_vector.
struct HalfVector {
    m: vec3<f32>,
    etap: f32,
    reflect: bool,
    valid: bool,
}

// Delta behaviour: smooth or index-matched.
fn dielectric_is_specular(b: Dielectric) -> bool {
    return b.eta == 1.0 || microfacet_effectively_smooth(b.mf);
}

fn dielectric_fresnel(b: Dielectric, cos_i: f32) -> f32 {
    if b.eta == 1.0 {
        return 0.0;
    }
    return fresnel_dielectric_mode(b.fresnel, cos_i, b.eta);
}

// The generalized half vector of (wo, wi), upper hemisphere, and η'.
// η' = η(wi side)/η(wo side) of the pair (cos θo, cos θi): 1 on the same side, η when wo is
// outside (cos θo > 0), else 1/η. Rust: `dielectric::etap`.
fn dielectric_etap(eta: f32, co: f32, ci: f32) -> f32 {
    if same_side(co, ci) {
        return 1.0;
    }
    return select(1.0 / eta, eta, co > 0.0);
}

fn dielectric_half_vector(b: Dielectric, wo: vec3<f32>, wi: vec3<f32>) -> HalfVector {
    let none = HalfVector(vec3<f32>(0.0), 1.0, false, false);
    let co = wo.z;
    let ci = wi.z;
    if on_horizon(co) || on_horizon(ci) {
        return none;
    }
    // Same side by the signs: the product underflows to 0 below |cos| ~ 1e-19.
    let refl = same_side(co, ci);
    let etap = dielectric_etap(b.eta, co, ci);
    let h = wi * etap + wo;
    let len2 = length_squared3(h);
    if len2 == 0.0 {
        return none;
    }
    var m = h / sqrt(len2);
    if m.z < 0.0 {
        m = -m;
    }
    if opposite_sides(dot3(m, wi), ci) || opposite_sides(dot3(m, wo), co) {
        return none;
    }
    return HalfVector(m, etap, refl, true);
}

// (f, pdf) of the rough interface.
fn dielectric_eval_rough(b: Dielectric, wo: vec3<f32>, wi: vec3<f32>) -> vec2<f32> {
    let hv = dielectric_half_vector(b, wo, wi);
    if !hv.valid {
        return vec2<f32>(0.0);
    }
    let m = hv.m;
    let etap = hv.etap;
    let co = wo.z;
    let ci = wi.z;
    let f = dielectric_fresnel(b, dot3(wo, m));
    let d = microfacet_d(b.mf, m);
    let g = g2(b.mf, b.masking, wo, wi, m);
    let pdf_m = microfacet_pdf_wm(b.mf, wo, m);
    let r = f;
    let t = 1.0 - f;
    if r + t <= 0.0 {
        return vec2<f32>(0.0);
    }
    if hv.reflect {
        // Divided one cosine at a time: 4·co·ci underflows to 0 when both are below ~1e-19.
        let v = d * f * (g / abs(4.0 * co)) / abs(ci);
        let pdf = pdf_m / (4.0 * abs(dot3(wo, m))) * r / (r + t);
        return vec2<f32>(v, pdf);
    }
    let im = dot3(wi, m);
    let om = dot3(wo, m);
    // (wi·m + wo·m/η')² = |η' wi + wo|²/η'² exactly (m = ±h/|h|, h = η' wi + wo): the sum
    // cancels when written out, the squared length does not.
    let denom = length_squared3(wi * etap + wo) / (etap * etap);
    if denom == 0.0 {
        return vec2<f32>(0.0);
    }
    // The value uses the transmittance from both facet cosines (full precision near the
    // critical angle, exactly reciprocal); Schlick takes the cosine on the rarer side.
    var tv = t;
    if b.fresnel == FRESNEL_EXACT {
        tv = fresnel_dielectric_transmittance(om, im, etap);
    } else if b.fresnel == FRESNEL_SCHLICK {
        var c = abs(im);
        if etap >= 1.0 {
            c = abs(om);
        }
        tv = 1.0 - fresnel_schlick(vec3<f32>(f0_from_ior(b.eta)), c).x;
    }
    let v = d * tv * g * abs(im * om / (ci * co * denom)) / (etap * etap);
    let pdf = pdf_m * abs(im) / denom * t / (r + t);
    return vec2<f32>(v, pdf);
}

fn dielectric_eval(b: Dielectric, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if dielectric_is_specular(b) {
        return vec3<f32>(0.0);
    }
    return vec3<f32>(dielectric_eval_rough(b, wo, wi).x);
}

fn dielectric_sample(b: Dielectric, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    if on_horizon(wo.z) {
        return sample_none();
    }
    if dielectric_is_specular(b) {
        let r = dielectric_fresnel(b, wo.z);
        let t = 1.0 - r;
        if r + t <= 0.0 {
            return sample_none();
        }
        let pr = r / (r + t);
        if uc < pr {
            let wi = vec3<f32>(-wo.x, -wo.y, wo.z);
            return BsdfSample(wi, vec3<f32>(r / abs(wi.z)), pr, vec3<f32>(r + t), FLAG_REFLECTION | FLAG_DELTA, true);
        }
        // Index-matched: straight through (Snell's law in f32 would report TIR at grazing).
        var rt = Refracted(-wo, 1.0, true);
        if b.eta != 1.0 {
            rt = refract(wo, vec3<f32>(0.0, 0.0, 1.0), b.eta);
        }
        if !rt.valid {
            return sample_none();
        }
        let wi = rt.wt;
        if on_horizon(wi.z) {
            return sample_none();
        }
        let etap = rt.etap;
        let ft = t / abs(wi.z) / (etap * etap);
        return BsdfSample(wi, vec3<f32>(ft), 1.0 - pr, vec3<f32>((r + t) / (etap * etap)), FLAG_TRANSMISSION | FLAG_DELTA, true);
    }
    let m = microfacet_sample_wm(b.mf, wo, u);
    let om = dot3(wo, m);
    if om == 0.0 {
        return sample_none();
    }
    let r = dielectric_fresnel(b, om);
    let t = 1.0 - r;
    var wi: vec3<f32>;
    if uc < r / (r + t) {
        wi = reflect(wo, m);
        if !same_side(wi.z, wo.z) {
            return sample_none();
        }
    } else {
        let rt = refract(wo, m, b.eta);
        if !rt.valid {
            return sample_none();
        }
        wi = rt.wt;
        if !opposite_sides(wi.z, wo.z) {
            return sample_none();
        }
    }
    wi = normalize3(wi);
    let fp = dielectric_eval_rough(b, wo, wi);
    var flags = FLAG_TRANSMISSION;
    if same_side(wi.z, wo.z) {
        flags = FLAG_REFLECTION;
    }
    return sample_new(wi, vec3<f32>(fp.x), fp.y, flags);
}

fn dielectric_pdf(b: Dielectric, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    if dielectric_is_specular(b) {
        return 0.0;
    }
    return dielectric_eval_rough(b, wo, wi).y;
}
