//! The material JSON schema: one description for material files, a glTF material's
//! `extras.brdf` and `specula eval`, with validation that names the field and its allowed range.
//!
//! ```json
//! {"bsdf": "diffuse"|"oren_nayar"|"conductor"|"dielectric"|"plastic",
//!  "distribution": "ggx"|"beckmann"|"blinn", "alpha": 0.3 or [ax, ay],
//!  "masking": "smith_correlated"|"smith_separable"|"v_cavity",
//!  "fresnel": "exact"|"schlick"|"none", "eta": [r,g,b], "k": [r,g,b], "metal": "Au",
//!  "int_ior": 1.5, "ext_ior": 1.0, "reflectance": [r,g,b], "sigma": 0.3,
//!  "multiscatter": false, "lambda": "exact"|"walter", "sampling": "visible"|"full"}
//! ```
//!
//! Every field is optional; fields a model does not use are validated and ignored.

use crate::bsdf::Bsdf;
use crate::conductor::{Conductor, ConductorFresnel, METALS, metal};
use crate::dielectric::Dielectric;
use crate::fresnel::FresnelMode;
use crate::lambert::Lambert;
use crate::masking::Masking;
use crate::microfacet::{DistributionKind, LambdaMode, Microfacet, SamplingMode};
use crate::multiscatter::energy_table;
use crate::oren_nayar::OrenNayar;
use crate::plastic::Plastic;
use glam::Vec3;
use serde_json::{Map, Value, json};

/// Largest accepted α.
pub const ALPHA_MAX: f32 = 100.0;
/// Accepted range of every index of refraction (η of conductors, int_ior, ext_ior).
pub const IOR_RANGE: (f32, f32) = (1e-3, 100.0);
/// Largest accepted extinction coefficient k.
pub const K_MAX: f32 = 100.0;
/// Largest accepted Oren–Nayar σ (radians).
pub const SIGMA_MAX: f32 = std::f32::consts::FRAC_PI_2;

/// Why a material description was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MaterialError {
    #[error("material must be a JSON object, got {0}")]
    NotAnObject(String),
    #[error("material: unknown field `{field}` (allowed: {allowed})")]
    UnknownField { field: String, allowed: String },
    #[error("material field `{field}`: expected {expected}, got {got}")]
    WrongType {
        field: &'static str,
        expected: &'static str,
        got: String,
    },
    #[error("material field `{field}`: value {value} is out of range (allowed: {allowed})")]
    OutOfRange {
        field: &'static str,
        value: String,
        allowed: String,
    },
    #[error("material field `{field}`: unknown value \"{value}\" (allowed: {allowed})")]
    UnknownName {
        field: &'static str,
        value: String,
        allowed: String,
    },
    #[error("material field `{field}`: {message}")]
    Invalid {
        field: &'static str,
        message: String,
    },
}

/// The BSDF model a material selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum BsdfKind {
    Diffuse = 0,
    OrenNayar = 1,
    Conductor = 2,
    Dielectric = 3,
    Plastic = 4,
}

/// A validated material description (the parsed JSON).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    pub bsdf: BsdfKind,
    pub distribution: DistributionKind,
    pub alpha: [f32; 2],
    pub masking: Masking,
    pub fresnel: FresnelMode,
    pub eta: Option<[f32; 3]>,
    pub k: Option<[f32; 3]>,
    pub metal: Option<String>,
    pub int_ior: f32,
    pub ext_ior: f32,
    pub reflectance: Option<[f32; 3]>,
    pub sigma: f32,
    pub multiscatter: bool,
    pub lambda: LambdaMode,
    pub sampling: SamplingMode,
}

impl Default for MaterialDesc {
    fn default() -> Self {
        Self {
            bsdf: BsdfKind::Diffuse,
            distribution: DistributionKind::Ggx,
            alpha: [0.1, 0.1],
            masking: Masking::SmithCorrelated,
            fresnel: FresnelMode::Exact,
            eta: None,
            k: None,
            metal: None,
            int_ior: 1.5,
            ext_ior: 1.0,
            reflectance: None,
            sigma: 0.0,
            multiscatter: false,
            lambda: LambdaMode::Exact,
            sampling: SamplingMode::Visible,
        }
    }
}

/// Every field name the material schema accepts (README "Material JSON").
pub const FIELDS: &[&str] = &[
    "bsdf",
    "distribution",
    "alpha",
    "masking",
    "fresnel",
    "eta",
    "k",
    "metal",
    "int_ior",
    "ext_ior",
    "reflectance",
    "sigma",
    "multiscatter",
    "lambda",
    "sampling",
];

/// Default diffuse reflectance when `reflectance` is absent.
pub const DEFAULT_REFLECTANCE: f32 = 0.5;

fn type_name(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("{n}"),
        Value::String(s) => format!("\"{s}\""),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "an object".into(),
    }
}

fn number(field: &'static str, v: &Value) -> Result<f32, MaterialError> {
    let x = v.as_f64().ok_or_else(|| MaterialError::WrongType {
        field,
        expected: "a number",
        got: type_name(v),
    })?;
    Ok(x as f32)
}

fn check_range(
    field: &'static str,
    x: f32,
    lo: f32,
    hi: f32,
    allowed: &str,
) -> Result<f32, MaterialError> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(x)
    } else {
        Err(MaterialError::OutOfRange {
            field,
            value: format!("{x}"),
            allowed: allowed.to_string(),
        })
    }
}

/// A scalar or an `[r, g, b]` triple.
fn rgb(
    field: &'static str,
    v: &Value,
    lo: f32,
    hi: f32,
    allowed: &str,
) -> Result<[f32; 3], MaterialError> {
    let vals: Vec<f32> = match v {
        Value::Array(a) if a.len() == 3 => a
            .iter()
            .map(|x| number(field, x))
            .collect::<Result<_, _>>()?,
        Value::Number(_) => vec![number(field, v)?; 3],
        _ => {
            return Err(MaterialError::WrongType {
                field,
                expected: "a number or an array [r, g, b] of 3 numbers",
                got: type_name(v),
            });
        }
    };
    let mut out = [0.0; 3];
    for (o, x) in out.iter_mut().zip(vals) {
        *o = check_range(field, x, lo, hi, allowed)?;
    }
    Ok(out)
}

fn name<'a>(field: &'static str, v: &'a Value, allowed: &[&str]) -> Result<&'a str, MaterialError> {
    let s = v.as_str().ok_or_else(|| MaterialError::WrongType {
        field,
        expected: "a string",
        got: type_name(v),
    })?;
    if allowed.contains(&s) {
        Ok(s)
    } else {
        Err(MaterialError::UnknownName {
            field,
            value: s.to_string(),
            allowed: allowed
                .iter()
                .map(|a| format!("\"{a}\""))
                .collect::<Vec<_>>()
                .join(", "),
        })
    }
}

impl MaterialDesc {
    /// Parses and validates a material from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, MaterialError> {
        let v: Value = serde_json::from_str(text).map_err(|e| MaterialError::Invalid {
            field: "(document)",
            message: format!("invalid JSON: {e}"),
        })?;
        Self::from_json(&v)
    }

    /// Parses and validates a material from a JSON value.
    pub fn from_json(v: &Value) -> Result<Self, MaterialError> {
        let obj: &Map<String, Value> = v
            .as_object()
            .ok_or_else(|| MaterialError::NotAnObject(type_name(v)))?;
        for key in obj.keys() {
            if !FIELDS.contains(&key.as_str()) {
                return Err(MaterialError::UnknownField {
                    field: key.clone(),
                    allowed: FIELDS.join(", "),
                });
            }
        }
        let mut d = MaterialDesc::default();
        let get = |k: &str| obj.get(k);
        if let Some(v) = get("bsdf") {
            d.bsdf = match name(
                "bsdf",
                v,
                &[
                    "diffuse",
                    "oren_nayar",
                    "conductor",
                    "dielectric",
                    "plastic",
                ],
            )? {
                "diffuse" => BsdfKind::Diffuse,
                "oren_nayar" => BsdfKind::OrenNayar,
                "conductor" => BsdfKind::Conductor,
                "dielectric" => BsdfKind::Dielectric,
                _ => BsdfKind::Plastic,
            };
        }
        if let Some(v) = get("distribution") {
            d.distribution = match name("distribution", v, &["ggx", "beckmann", "blinn"])? {
                "ggx" => DistributionKind::Ggx,
                "beckmann" => DistributionKind::Beckmann,
                _ => DistributionKind::Blinn,
            };
        }
        if let Some(v) = get("alpha") {
            let allowed = format!("0 ≤ alpha ≤ {ALPHA_MAX}, a number or [ax, ay]");
            d.alpha = match v {
                Value::Number(_) => {
                    let a = check_range("alpha", number("alpha", v)?, 0.0, ALPHA_MAX, &allowed)?;
                    [a, a]
                }
                Value::Array(a) if a.len() == 2 => [
                    check_range("alpha", number("alpha", &a[0])?, 0.0, ALPHA_MAX, &allowed)?,
                    check_range("alpha", number("alpha", &a[1])?, 0.0, ALPHA_MAX, &allowed)?,
                ],
                _ => {
                    return Err(MaterialError::WrongType {
                        field: "alpha",
                        expected: "a number or an array [ax, ay] of 2 numbers",
                        got: type_name(v),
                    });
                }
            };
        }
        if let Some(v) = get("masking") {
            d.masking = match name(
                "masking",
                v,
                &["smith_correlated", "smith_separable", "v_cavity"],
            )? {
                "smith_correlated" => Masking::SmithCorrelated,
                "smith_separable" => Masking::SmithSeparable,
                _ => Masking::VCavity,
            };
        }
        if let Some(v) = get("fresnel") {
            d.fresnel = match name("fresnel", v, &["exact", "schlick", "none"])? {
                "exact" => FresnelMode::Exact,
                "schlick" => FresnelMode::Schlick,
                _ => FresnelMode::None,
            };
        }
        let ior_allowed = format!("{} ≤ value ≤ {}", IOR_RANGE.0, IOR_RANGE.1);
        if let Some(v) = get("eta") {
            d.eta = Some(rgb("eta", v, IOR_RANGE.0, IOR_RANGE.1, &ior_allowed)?);
        }
        if let Some(v) = get("k") {
            d.k = Some(rgb("k", v, 0.0, K_MAX, &format!("0 ≤ k ≤ {K_MAX}"))?);
        }
        if let Some(v) = get("metal") {
            let names: Vec<&str> = METALS.iter().map(|m| m.0).collect();
            d.metal = Some(name("metal", v, &names)?.to_string());
        }
        if let Some(v) = get("int_ior") {
            d.int_ior = check_range(
                "int_ior",
                number("int_ior", v)?,
                IOR_RANGE.0,
                IOR_RANGE.1,
                &ior_allowed,
            )?;
        }
        if let Some(v) = get("ext_ior") {
            d.ext_ior = check_range(
                "ext_ior",
                number("ext_ior", v)?,
                IOR_RANGE.0,
                IOR_RANGE.1,
                &ior_allowed,
            )?;
        }
        if let Some(v) = get("reflectance") {
            d.reflectance = Some(rgb("reflectance", v, 0.0, 1.0, "0 ≤ reflectance ≤ 1")?);
        }
        if let Some(v) = get("sigma") {
            d.sigma = check_range(
                "sigma",
                number("sigma", v)?,
                0.0,
                SIGMA_MAX,
                "0 ≤ sigma ≤ π/2 (radians)",
            )?;
        }
        if let Some(v) = get("multiscatter") {
            d.multiscatter = v.as_bool().ok_or_else(|| MaterialError::WrongType {
                field: "multiscatter",
                expected: "true or false",
                got: type_name(v),
            })?;
        }
        if let Some(v) = get("lambda") {
            d.lambda = match name("lambda", v, &["exact", "walter"])? {
                "exact" => LambdaMode::Exact,
                _ => LambdaMode::Walter,
            };
        }
        if let Some(v) = get("sampling") {
            d.sampling = match name("sampling", v, &["visible", "full"])? {
                "visible" => SamplingMode::Visible,
                _ => SamplingMode::Full,
            };
        }
        d.check_combination()?;
        Ok(d)
    }

    /// Cross-field rules.
    fn check_combination(&self) -> Result<(), MaterialError> {
        if self.distribution == DistributionKind::Blinn
            && self.alpha[0] != self.alpha[1]
            && self.uses_microfacet()
        {
            return Err(MaterialError::Invalid {
                field: "alpha",
                message: "the \"blinn\" distribution is isotropic: give one alpha (use \"ggx\" or \"beckmann\" for [ax, ay])".into(),
            });
        }
        if self.bsdf == BsdfKind::Conductor {
            if self.metal.is_some() && (self.eta.is_some() || self.k.is_some()) {
                return Err(MaterialError::Invalid {
                    field: "metal",
                    message: "give either `metal` or `eta` + `k`, not both".into(),
                });
            }
            if self.eta.is_some() != self.k.is_some() {
                return Err(MaterialError::Invalid {
                    field: if self.eta.is_some() { "k" } else { "eta" },
                    message: "a conductor's complex IOR needs both `eta` and `k`".into(),
                });
            }
            if self.fresnel == FresnelMode::Exact
                && self.reflectance.is_some()
                && self.metal.is_none()
                && self.eta.is_none()
            {
                return Err(MaterialError::Invalid {
                    field: "reflectance",
                    message: "a conductor's `reflectance` is Schlick's F0: it needs \"fresnel\": \"schlick\" (exact Fresnel takes `metal` or `eta` + `k`)".into(),
                });
            }
        }
        if self.multiscatter && self.bsdf != BsdfKind::Conductor {
            return Err(MaterialError::Invalid {
                field: "multiscatter",
                message: "energy compensation is implemented for \"conductor\" only".into(),
            });
        }
        Ok(())
    }

    /// Does the model have a microfacet lobe?
    pub fn uses_microfacet(&self) -> bool {
        matches!(
            self.bsdf,
            BsdfKind::Conductor | BsdfKind::Dielectric | BsdfKind::Plastic
        )
    }

    /// The microfacet distribution of the description.
    pub fn microfacet(&self) -> Microfacet {
        Microfacet::new(self.distribution, self.alpha[0], self.alpha[1])
            .with_lambda(self.lambda)
            .with_sampling(self.sampling)
    }

    /// Diffuse reflectance (default 0.5).
    pub fn reflectance_or_default(&self) -> Vec3 {
        self.reflectance
            .map_or(Vec3::splat(DEFAULT_REFLECTANCE), Vec3::from_array)
    }

    /// The conductor's Fresnel term, IORs relative to `ext_ior`. With no `metal`, `eta`/`k` or
    /// Schlick `reflectance` the conductor is the ideal reflector (η + ik = 0 + 1i, F ≡ 1), like
    /// Mitsuba 3's `conductor` default.
    pub fn conductor_fresnel(&self) -> ConductorFresnel {
        let (eta, k) = if let Some(m) = &self.metal {
            metal(m).unwrap_or((Vec3::ZERO, Vec3::ONE))
        } else if let (Some(e), Some(k)) = (self.eta, self.k) {
            (Vec3::from_array(e), Vec3::from_array(k))
        } else {
            (Vec3::ZERO, Vec3::ONE)
        };
        let (eta, k) = (eta / self.ext_ior, k / self.ext_ior);
        match self.fresnel {
            FresnelMode::Exact => ConductorFresnel::Exact { eta, k },
            FresnelMode::Schlick => ConductorFresnel::Schlick {
                f0: self
                    .reflectance
                    .map_or_else(|| crate::fresnel::f0_conductor(eta, k), Vec3::from_array),
            },
            FresnelMode::None => ConductorFresnel::None,
        }
    }

    /// Builds the BSDF.
    pub fn build(&self) -> Bsdf {
        let mf = self.microfacet();
        match self.bsdf {
            BsdfKind::Diffuse => Bsdf::Diffuse(Lambert {
                reflectance: self.reflectance_or_default(),
            }),
            BsdfKind::OrenNayar => {
                Bsdf::OrenNayar(OrenNayar::new(self.reflectance_or_default(), self.sigma))
            }
            BsdfKind::Conductor => {
                let curve = self.multiscatter.then(|| {
                    energy_table(self.distribution, self.masking, self.lambda)
                        .curve((self.alpha[0] * self.alpha[1]).sqrt())
                });
                Bsdf::Conductor(Conductor::new(
                    mf,
                    self.masking,
                    self.conductor_fresnel(),
                    curve,
                ))
            }
            BsdfKind::Dielectric => Bsdf::Dielectric(Dielectric {
                mf,
                masking: self.masking,
                fresnel: self.fresnel,
                eta: self.int_ior / self.ext_ior,
            }),
            BsdfKind::Plastic => Bsdf::Plastic(Plastic::new(
                mf,
                self.masking,
                self.fresnel,
                self.int_ior / self.ext_ior,
                self.reflectance_or_default(),
            )),
        }
    }

    /// The description as JSON (every field written out), parseable by [`Self::from_json`].
    pub fn to_json(&self) -> Value {
        let mut m = json!({
            "bsdf": match self.bsdf {
                BsdfKind::Diffuse => "diffuse",
                BsdfKind::OrenNayar => "oren_nayar",
                BsdfKind::Conductor => "conductor",
                BsdfKind::Dielectric => "dielectric",
                BsdfKind::Plastic => "plastic",
            },
            "distribution": match self.distribution {
                DistributionKind::Ggx => "ggx",
                DistributionKind::Beckmann => "beckmann",
                DistributionKind::Blinn => "blinn",
            },
            "alpha": if self.alpha[0] == self.alpha[1] { json!(self.alpha[0]) } else { json!(self.alpha) },
            "masking": match self.masking {
                Masking::SmithCorrelated => "smith_correlated",
                Masking::SmithSeparable => "smith_separable",
                Masking::VCavity => "v_cavity",
            },
            "fresnel": match self.fresnel {
                FresnelMode::Exact => "exact",
                FresnelMode::Schlick => "schlick",
                FresnelMode::None => "none",
            },
            "int_ior": self.int_ior,
            "ext_ior": self.ext_ior,
            "sigma": self.sigma,
            "multiscatter": self.multiscatter,
            "lambda": match self.lambda { LambdaMode::Exact => "exact", LambdaMode::Walter => "walter" },
            "sampling": match self.sampling { SamplingMode::Visible => "visible", SamplingMode::Full => "full" },
        });
        let obj = m.as_object_mut().expect("object literal");
        if let Some(e) = self.eta {
            obj.insert("eta".into(), json!(e));
        }
        if let Some(k) = self.k {
            obj.insert("k".into(), json!(k));
        }
        if let Some(name) = &self.metal {
            obj.insert("metal".into(), json!(name));
        }
        if let Some(r) = self.reflectance {
            obj.insert("reflectance".into(), json!(r));
        }
        m
    }
}

impl serde::Serialize for MaterialDesc {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_json().serialize(s)
    }
}

impl<'de> serde::Deserialize<'de> for MaterialDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Self::from_json(&v).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        MaterialDesc::from_json_str(text).unwrap_err().to_string()
    }

    #[test]
    fn defaults_and_round_trip() {
        let d =
            MaterialDesc::from_json_str(r#"{"bsdf":"conductor","metal":"Au","alpha":[0.2,0.4]}"#)
                .unwrap();
        assert_eq!(d.distribution, DistributionKind::Ggx);
        assert_eq!(d.masking, Masking::SmithCorrelated);
        assert_eq!(d.fresnel, FresnelMode::Exact);
        let back = MaterialDesc::from_json(&d.to_json()).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn errors_name_field_and_range() {
        let e = err(r#"{"alpha": -1}"#);
        assert!(e.contains("`alpha`") && e.contains("0 ≤ alpha"), "{e}");
        let e = err(r#"{"int_ior": 0}"#);
        assert!(e.contains("`int_ior`") && e.contains("0.001"), "{e}");
        let e = err(r#"{"k": [1, -2, 3]}"#);
        assert!(e.contains("`k`") && e.contains("0 ≤ k"), "{e}");
        let e = err(r#"{"reflectance": [0.5, 1.5, 0.2]}"#);
        assert!(
            e.contains("`reflectance`") && e.contains("0 ≤ reflectance ≤ 1"),
            "{e}"
        );
        let e = err(r#"{"roughness": 0.3}"#);
        assert!(e.contains("unknown field `roughness`"), "{e}");
        let e = err(r#"{"alpha": "rough"}"#);
        assert!(e.contains("`alpha`") && e.contains("expected"), "{e}");
        let e = err(r#"{"bsdf": "glass"}"#);
        assert!(e.contains("`bsdf`") && e.contains("\"dielectric\""), "{e}");
        let e = err(r#"{"metal": "Xx", "bsdf": "conductor"}"#);
        assert!(e.contains("`metal`") && e.contains("\"Au\""), "{e}");
        assert!(err("[1,2]").contains("object"));
        assert!(err(r#"{"eta": [1.0, 2.0]}"#).contains("`eta`"));
        assert!(err(r#"{"bsdf":"conductor","eta":[1,1,1]}"#).contains("`k`"));
        assert!(err(r#"{"bsdf":"plastic","multiscatter":true}"#).contains("`multiscatter`"));
        assert!(
            err(r#"{"bsdf":"conductor","distribution":"blinn","alpha":[0.1,0.3]}"#)
                .contains("isotropic")
        );
    }
}
