//! The benchmarked model catalogue, one list shared by `cargo bench -p specula-brdf` and
//! `specula bench brdf` so both report the same models.

/// The benchmarked models: (name, material JSON).
pub const MODELS: &[(&str, &str)] = &[
    ("diffuse", r#"{"bsdf":"diffuse","reflectance":0.8}"#),
    (
        "oren_nayar",
        r#"{"bsdf":"oren_nayar","reflectance":0.8,"sigma":0.4}"#,
    ),
    (
        "conductor_ggx",
        r#"{"bsdf":"conductor","distribution":"ggx","alpha":0.3,"metal":"Au"}"#,
    ),
    (
        "conductor_beckmann",
        r#"{"bsdf":"conductor","distribution":"beckmann","alpha":0.3,"metal":"Au"}"#,
    ),
    (
        "conductor_beckmann_walter",
        r#"{"bsdf":"conductor","distribution":"beckmann","alpha":0.3,"metal":"Au","lambda":"walter"}"#,
    ),
    (
        "conductor_blinn",
        r#"{"bsdf":"conductor","distribution":"blinn","alpha":0.3,"metal":"Au"}"#,
    ),
    (
        "conductor_ggx_vcavity",
        r#"{"bsdf":"conductor","alpha":0.3,"metal":"Au","masking":"v_cavity"}"#,
    ),
    (
        "conductor_ggx_schlick",
        r#"{"bsdf":"conductor","alpha":0.3,"reflectance":[0.9,0.6,0.3],"fresnel":"schlick"}"#,
    ),
    (
        "conductor_ggx_multiscatter",
        r#"{"bsdf":"conductor","alpha":0.3,"metal":"Au","multiscatter":true}"#,
    ),
    (
        "dielectric_ggx",
        r#"{"bsdf":"dielectric","distribution":"ggx","alpha":0.3,"int_ior":1.5}"#,
    ),
    (
        "dielectric_beckmann",
        r#"{"bsdf":"dielectric","distribution":"beckmann","alpha":0.3,"int_ior":1.5}"#,
    ),
    (
        "dielectric_beckmann_walter",
        r#"{"bsdf":"dielectric","distribution":"beckmann","alpha":0.3,"int_ior":1.5,"lambda":"walter"}"#,
    ),
    (
        "plastic_ggx",
        r#"{"bsdf":"plastic","distribution":"ggx","alpha":0.3,"reflectance":0.5}"#,
    ),
];
