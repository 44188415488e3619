// The one BSDF dispatch over the closed set of models, specialised per pipeline.
// Twin: crates/brdf/src/bsdf.rs (Bsdf, Bxdf, flags) with the tags of crates/brdf/src/gpu_layout.rs.
//
// ## Specialisation (pipeline-overridable constants; Rust: specula_gpu::shader::Specialization)
// - BSDF_KINDS: bit k set = models of kind k are compiled in. A material of a kind outside the
//   set (or an unknown kind) evaluates to f = 0, pdf = 0 and no sample. lavapipe predicates
//   divergent branches, so a model the scene does not use costs its full evaluation at every
//   call unless it is compiled out.
// - DISTRIBUTION, MASKING, FRESNEL_MODE: a value other than DYNAMIC replaces the field read from
//   the material, so the driver folds the other branches away. The defaults are DYNAMIC.
//
// ## Entry points (what a renderer calls; it never tests a kind itself)
// bsdf_flags (BSDF_TWO_SIDED, BSDF_TRANSMISSION), bsdf_eval, bsdf_pdf, bsdf_eval_pdf (both at
// one (wo, wi), as renderers need them at each NEE vertex), bsdf_sample.

#import brdf/sample
#import brdf/gpu_layout
#import brdf/microfacet
#import brdf/multiscatter
#import brdf/lambert
#import brdf/oren_nayar
#import brdf/conductor
#import brdf/dielectric
#import brdf/plastic

// f(wo, wi) and the pdf of sampling wi, together (Rust Bsdf::eval_pdf).
struct BsdfEval {
    f: vec3<f32>,
    pdf: f32,
}

// BSDF kinds (Rust BsdfKind, #[repr(u32)]).
const KIND_DIFFUSE: u32 = 0u;
const KIND_OREN_NAYAR: u32 = 1u;
const KIND_CONDUCTOR: u32 = 2u;
const KIND_DIELECTRIC: u32 = 3u;
const KIND_PLASTIC: u32 = 4u;

// bsdf_flags bits (Rust BSDF_TWO_SIDED, BSDF_TRANSMISSION).
// Reflection only, the same on both sides (both directions mirrored to the upper hemisphere).
const BSDF_TWO_SIDED: u32 = 1u;
// Transmits: wo.z < 0 means wo is inside (the renderer keeps the normal's orientation).
const BSDF_TRANSMISSION: u32 = 2u;

// "Read it from the material" for the override constants below.
const DYNAMIC: u32 = 0xffffffffu;
override BSDF_KINDS: u32 = 0x1fu;
override DISTRIBUTION: u32 = 0xffffffffu;
override MASKING: u32 = 0xffffffffu;
override FRESNEL_MODE: u32 = 0xffffffffu;

// Is kind compiled into this pipeline?
fn has_kind(kind: u32) -> bool {
    return kind < 32u && (BSDF_KINDS & (1u << kind)) != 0u;
}

// The pipeline's value when it is specialised, else the material's.
fn specialized(material_value: u32, pipeline_value: u32) -> u32 {
    return select(material_value, pipeline_value, pipeline_value != DYNAMIC);
}

fn material_microfacet(mat: GpuMaterial) -> Microfacet {
    return Microfacet(specialized(mat.distribution, DISTRIBUTION), mat.alpha_x, mat.alpha_y, mat.lambda_mode, mat.sampling);
}

fn material_masking(mat: GpuMaterial) -> u32 {
    return specialized(mat.masking, MASKING);
}

fn material_fresnel(mat: GpuMaterial) -> u32 {
    return specialized(mat.fresnel, FRESNEL_MODE);
}

fn material_energy_curve(mat: GpuMaterial) -> EnergyCurve {
    return EnergyCurve(mat.energy, mat.e_avg);
}

fn material_lambert(mat: GpuMaterial) -> Lambert {
    return Lambert(mat.reflectance);
}

fn material_oren_nayar(mat: GpuMaterial) -> OrenNayar {
    return OrenNayar(mat.reflectance, mat.sigma, mat.scale);
}

fn material_conductor(mat: GpuMaterial) -> Conductor {
    let cf = ConductorFresnel(material_fresnel(mat), mat.cond_eta, mat.cond_k, mat.f0);
    let ms = Compensation(mat.multiscatter != 0u, material_energy_curve(mat), mat.fms);
    return Conductor(material_microfacet(mat), material_masking(mat), cf, ms);
}

fn material_dielectric(mat: GpuMaterial) -> Dielectric {
    return Dielectric(material_microfacet(mat), material_masking(mat), material_fresnel(mat), mat.eta);
}

fn material_plastic(mat: GpuMaterial) -> Plastic {
    return Plastic(material_microfacet(mat), material_masking(mat), material_fresnel(mat), mat.eta, mat.reflectance, material_energy_curve(mat));
}

// BSDF_* bits of the material's model (Rust Bsdf::flags); 0 for an unknown kind.
fn bsdf_flags(mat: GpuMaterial) -> u32 {
    switch mat.kind {
        case KIND_DIFFUSE, KIND_OREN_NAYAR, KIND_CONDUCTOR, KIND_PLASTIC: {
            return BSDF_TWO_SIDED;
        }
        case KIND_DIELECTRIC: {
            return BSDF_TRANSMISSION;
        }
        default: {
            return 0u;
        }
    }
}

// ## Two-sidedness (written once; Rust: the blanket `impl<T: UpperBxdf> Bxdf for T`)
// For a BSDF_TWO_SIDED kind both directions must be on one side; a configuration below the
// surface is mirrored to the upper hemisphere, the model's *_upper form is evaluated there, and
// a sampled direction is mirrored back (Mitsuba 3's `twosided`).

// f of a two-sided kind at an upper-hemisphere pair.
fn two_sided_eval_upper(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    var f = vec3<f32>(0.0);
    if has_kind(KIND_DIFFUSE) && mat.kind == KIND_DIFFUSE {
        f = lambert_eval_upper(material_lambert(mat), wo, wi);
    }
    if has_kind(KIND_OREN_NAYAR) && mat.kind == KIND_OREN_NAYAR {
        f = oren_nayar_eval_upper(material_oren_nayar(mat), wo, wi);
    }
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        f = conductor_eval_upper(material_conductor(mat), wo, wi);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        f = plastic_eval_upper(material_plastic(mat), wo, wi);
    }
    return f;
}

// pdf of a two-sided kind at an upper-hemisphere pair.
fn two_sided_pdf_upper(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    var p = 0.0;
    if has_kind(KIND_DIFFUSE) && mat.kind == KIND_DIFFUSE {
        p = lambert_pdf_upper(material_lambert(mat), wo, wi);
    }
    if has_kind(KIND_OREN_NAYAR) && mat.kind == KIND_OREN_NAYAR {
        p = oren_nayar_pdf_upper(material_oren_nayar(mat), wo, wi);
    }
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        p = conductor_pdf_upper(material_conductor(mat), wo, wi);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        p = plastic_pdf_upper(material_plastic(mat), wo, wi);
    }
    return p;
}

// f and pdf of a two-sided kind at an upper-hemisphere pair, together: the conductor and the
// plastic run their fused kernels once (conductor_eval_pdf_upper, plastic_eval_pdf_upper),
// the other kinds their eval and pdf.
fn two_sided_eval_pdf_upper(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> BsdfEval {
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        let e = conductor_eval_pdf_upper(material_conductor(mat), wo, wi);
        return BsdfEval(e.xyz, e.w);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        let e = plastic_eval_pdf_upper(material_plastic(mat), wo, wi);
        return BsdfEval(e.xyz, e.w);
    }
    return BsdfEval(two_sided_eval_upper(mat, wo, wi), two_sided_pdf_upper(mat, wo, wi));
}

// A sample of a two-sided kind for an upper-hemisphere wo.
fn two_sided_sample_upper(mat: GpuMaterial, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    var s = sample_none();
    if has_kind(KIND_DIFFUSE) && mat.kind == KIND_DIFFUSE {
        s = lambert_sample_upper(material_lambert(mat), wo, uc, u);
    }
    if has_kind(KIND_OREN_NAYAR) && mat.kind == KIND_OREN_NAYAR {
        s = oren_nayar_sample_upper(material_oren_nayar(mat), wo, uc, u);
    }
    if has_kind(KIND_CONDUCTOR) && mat.kind == KIND_CONDUCTOR {
        s = conductor_sample_upper(material_conductor(mat), wo, uc, u);
    }
    if has_kind(KIND_PLASTIC) && mat.kind == KIND_PLASTIC {
        s = plastic_sample_upper(material_plastic(mat), wo, uc, u);
    }
    return s;
}

// Is the material's model two-sided (reflection only)?
fn is_two_sided(mat: GpuMaterial) -> bool {
    return (bsdf_flags(mat) & BSDF_TWO_SIDED) != 0u;
}

// Is the material a dielectric compiled in?
fn is_dielectric(mat: GpuMaterial) -> bool {
    return has_kind(KIND_DIELECTRIC) && mat.kind == KIND_DIELECTRIC;
}

// BSDF value f(wo, wi) without the cosine; 0 for delta lobes.
fn bsdf_eval(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if is_dielectric(mat) {
        return dielectric_eval(material_dielectric(mat), wo, wi);
    }
    let up = to_upper(wo, wi);
    if is_two_sided(mat) && up.valid {
        return two_sided_eval_upper(mat, up.wo, up.wi);
    }
    return vec3<f32>(0.0);
}

// Draws wi given wo from uc (lobe choice) and u (direction).
fn bsdf_sample(mat: GpuMaterial, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    if is_dielectric(mat) {
        return dielectric_sample(material_dielectric(mat), wo, uc, u);
    }
    if !is_two_sided(mat) || on_horizon(wo.z) {
        return sample_none();
    }
    let below = wo.z < 0.0;
    var s = two_sided_sample_upper(mat, select(wo, flip_z(wo), below), uc, u);
    // bsdf_eval and bsdf_pdf are 0 there (to_upper), so neither is a sample.
    if on_horizon(s.wi.z) {
        return sample_none();
    }
    if below {
        s.wi = flip_z(s.wi);
    }
    return s;
}

// Solid-angle pdf of bsdf_sample producing wi; 0 for delta lobes.
fn bsdf_pdf(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    if is_dielectric(mat) {
        return dielectric_pdf(material_dielectric(mat), wo, wi);
    }
    let up = to_upper(wo, wi);
    if is_two_sided(mat) && up.valid {
        return two_sided_pdf_upper(mat, up.wo, up.wi);
    }
    return 0.0;
}

// bsdf_eval and bsdf_pdf at one direction pair, the mirroring and the dispatch done once.
fn bsdf_eval_pdf(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> BsdfEval {
    if is_dielectric(mat) {
        let b = material_dielectric(mat);
        return BsdfEval(dielectric_eval(b, wo, wi), dielectric_pdf(b, wo, wi));
    }
    let up = to_upper(wo, wi);
    if is_two_sided(mat) && up.valid {
        return two_sided_eval_pdf_upper(mat, up.wo, up.wi);
    }
    return BsdfEval(vec3<f32>(0.0), 0.0);
}
