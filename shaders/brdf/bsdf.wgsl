// The sample record, the packed material and the closed set of BSDFs.
// Twin: crates/brdf/src/bsdf.rs (dispatch, Sample, to_upper, flip_z) and
// crates/brdf/src/gpu_layout.rs (GpuMaterial: keep the two layouts in sync).
//
// Pipeline-overridable constants specialise a pipeline to one distribution, masking term or
// Fresnel mode: a value other than DYNAMIC replaces the field read from the material, so the
// driver folds the other branches away. The defaults are DYNAMIC: read the material.

// Sample flags (Rust FLAG_*).
const FLAG_REFLECTION: u32 = 1u;
const FLAG_TRANSMISSION: u32 = 2u;
const FLAG_DELTA: u32 = 4u;

// BSDF kinds (Rust BsdfKind / gpu_layout KIND_* order).
const KIND_DIFFUSE: u32 = 0u;
const KIND_OREN_NAYAR: u32 = 1u;
const KIND_CONDUCTOR: u32 = 2u;
const KIND_DIELECTRIC: u32 = 3u;
const KIND_PLASTIC: u32 = 4u;

// "Read it from the material" for the override constants below.
const DYNAMIC: u32 = 0xffffffffu;
override DISTRIBUTION: u32 = 0xffffffffu;
override MASKING: u32 = 0xffffffffu;
override FRESNEL_MODE: u32 = 0xffffffffu;

// One BSDF sample (Rust's Sample; `valid` = false stands for None).
struct BsdfSample {
    wi: vec3<f32>,
    f: vec3<f32>,
    pdf: f32,
    weight: vec3<f32>,
    flags: u32,
    valid: bool,
}

// No sample (Rust's None).
fn sample_none() -> BsdfSample {
    return BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, vec3<f32>(0.0), 0u, false);
}

// A non-delta sample; the weight is f|cos|/pdf (Rust's Sample::new).
fn sample_new(wi: vec3<f32>, f: vec3<f32>, pdf: f32, flags: u32) -> BsdfSample {
    if !is_finite_f32(pdf) || pdf <= 0.0 {
        return sample_none();
    }
    let weight = f * (abs(wi.z) / pdf);
    if !is_finite_vec3(weight) {
        return sample_none();
    }
    return BsdfSample(wi, f, pdf, weight, flags, true);
}

// A direction pair mirrored to the upper hemisphere (Rust's Option<(Vec3, Vec3)>).
struct UpperPair {
    wo: vec3<f32>,
    wi: vec3<f32>,
    valid: bool,
}

// Reflection-only models are two-sided: both directions on one side, mirrored up.
fn to_upper(wo: vec3<f32>, wi: vec3<f32>) -> UpperPair {
    if wo.z * wi.z <= 0.0 {
        return UpperPair(wo, wi, false);
    }
    if wo.z < 0.0 {
        return UpperPair(flip_z(wo), flip_z(wi), true);
    }
    return UpperPair(wo, wi, true);
}

// Mirror a direction through the tangent plane.
fn flip_z(w: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(w.x, w.y, -w.z);
}

// The packed material. Keep in sync with crates/brdf/src/gpu_layout.rs (272 bytes; the Rust
// test `gpu_material_layout` pins every offset).
struct GpuMaterial {
    kind: u32,
    distribution: u32,
    masking: u32,
    fresnel: u32,
    lambda_mode: u32,
    sampling: u32,
    multiscatter: u32,
    pad0: u32,
    alpha_x: f32,
    alpha_y: f32,
    eta: f32,
    sigma: f32,
    reflectance: vec3<f32>,
    e_avg: f32,
    cond_eta: vec3<f32>,
    pad1: f32,
    cond_k: vec3<f32>,
    pad2: f32,
    f0: vec3<f32>,
    pad3: f32,
    fms: vec3<f32>,
    pad4: f32,
    scale: vec3<f32>,
    pad5: f32,
    energy: array<f32, 32>,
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

// BSDF value f(wo, wi) without the cosine; 0 for delta lobes.
fn bsdf_eval(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    switch mat.kind {
        case KIND_DIFFUSE: {
            return lambert_eval(material_lambert(mat), wo, wi);
        }
        case KIND_OREN_NAYAR: {
            return oren_nayar_eval(material_oren_nayar(mat), wo, wi);
        }
        case KIND_CONDUCTOR: {
            return conductor_eval(material_conductor(mat), wo, wi);
        }
        case KIND_DIELECTRIC: {
            return dielectric_eval(material_dielectric(mat), wo, wi);
        }
        default: {
            return plastic_eval(material_plastic(mat), wo, wi);
        }
    }
}

// Draws wi given wo from uc (lobe choice) and u (direction).
fn bsdf_sample(mat: GpuMaterial, wo: vec3<f32>, uc: f32, u: vec2<f32>) -> BsdfSample {
    switch mat.kind {
        case KIND_DIFFUSE: {
            return lambert_sample(material_lambert(mat), wo, uc, u);
        }
        case KIND_OREN_NAYAR: {
            return oren_nayar_sample(material_oren_nayar(mat), wo, uc, u);
        }
        case KIND_CONDUCTOR: {
            return conductor_sample(material_conductor(mat), wo, uc, u);
        }
        case KIND_DIELECTRIC: {
            return dielectric_sample(material_dielectric(mat), wo, uc, u);
        }
        default: {
            return plastic_sample(material_plastic(mat), wo, uc, u);
        }
    }
}

// Solid-angle pdf of bsdf_sample producing wi; 0 for delta lobes.
fn bsdf_pdf(mat: GpuMaterial, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    switch mat.kind {
        case KIND_DIFFUSE: {
            return lambert_pdf(material_lambert(mat), wo, wi);
        }
        case KIND_OREN_NAYAR: {
            return oren_nayar_pdf(material_oren_nayar(mat), wo, wi);
        }
        case KIND_CONDUCTOR: {
            return conductor_pdf(material_conductor(mat), wo, wi);
        }
        case KIND_DIELECTRIC: {
            return dielectric_pdf(material_dielectric(mat), wo, wi);
        }
        default: {
            return plastic_pdf(material_plastic(mat), wo, wi);
        }
    }
}
