// Masking–shadowing G(wo, wi, m). Twin: crates/brdf/src/masking.rs
//
// - Smith height-correlated: G2 = 1 / (1 + Λ(wo) + Λ(wi)) (Heitz 2014, eq. 99).
// - Smith separable: G2 = G1(wo) G1(wi) (Heitz 2014, eq. 98).
// - Cook–Torrance V-cavity: min(1, 2|n·m||n·wo|/|wo·m|, 2|n·m||n·wi|/|wi·m|) (Cook & Torrance
//   1982; Walter et al. 2007 §5.1 for transmission).
// All three are even in the sign of each direction's z.

#import brdf/frame
#import brdf/microfacet

// Masking tags (Rust enum order).
const MASKING_SMITH_CORRELATED: u32 = 0u;
const MASKING_SMITH_SEPARABLE: u32 = 1u;
const MASKING_V_CAVITY: u32 = 2u;

// G(wo, wi) for microfacet normal m.
fn g2(mf: Microfacet, masking: u32, wo: vec3<f32>, wi: vec3<f32>, m: vec3<f32>) -> f32 {
    switch masking {
        case MASKING_SMITH_CORRELATED: {
            return 1.0 / (1.0 + microfacet_lambda(mf, wo) + microfacet_lambda(mf, wi));
        }
        case MASKING_SMITH_SEPARABLE: {
            return microfacet_g1(mf, wo) * microfacet_g1(mf, wi);
        }
        default: {
            return v_cavity(wo, wi, m);
        }
    }
}

// Cook–Torrance V-cavity masking–shadowing.
fn v_cavity(wo: vec3<f32>, wi: vec3<f32>, m: vec3<f32>) -> f32 {
    let nm = abs(m.z);
    let om = abs(dot3(wo, m));
    let im = abs(dot3(wi, m));
    if om == 0.0 || im == 0.0 {
        return 0.0;
    }
    let go = 2.0 * nm * abs(wo.z) / om;
    let gi = 2.0 * nm * abs(wi.z) / im;
    return min(min(go, gi), 1.0);
}
