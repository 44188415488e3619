//! The GPU records of a material, owned here together: the packed BSDF [`GpuMaterial`] and the
//! per-material texture record [`GpuMaterialTextures`], both `#[repr(C)]`.
//! Twin: `shaders/brdf/gpu_layout.wgsl` (the test `gpu_material_layout` pins every Rust offset;
//! `specula-gpu`'s `records_match_naga_layout` checks the WGSL structs field by field). Everything the
//! WGSL twin needs and cannot cheaply recompute is precomputed here: the α already clamped by
//! [`Microfacet::new`], the conductor's Kulla–Conty F_ms (Kulla & Conty 2017) and the 32-node
//! [`EnergyCurve`] with its E_avg (conductor multiscatter and the plastic coupling).
//!
//! | offset | field                                              |
//! |-------:|----------------------------------------------------|
//! |      0 | kind, distribution, masking, fresnel (u32 tags)    |
//! |     16 | lambda_mode, sampling, multiscatter, pad           |
//! |     32 | alpha_x, alpha_y, eta, sigma                       |
//! |     48 | reflectance.rgb, e_avg                             |
//! |     64 | cond_eta.rgb, pad                                  |
//! |     80 | cond_k.rgb, pad                                    |
//! |     96 | f0.rgb (Schlick conductor), pad                    |
//! |    112 | fms.rgb, pad                                       |
//! |    128 | scale.rgb (Oren–Nayar energy scale), pad           |
//! |    144 | energy\[32\] (E(μ) at μ = (j/31)²)                   |
//! |    272 | (size)                                             |

use crate::bsdf::Bsdf;
use crate::conductor::ConductorFresnel;
use crate::fresnel::FresnelMode;
use crate::masking::Masking;
use crate::material::BsdfKind;
use crate::microfacet::{DistributionKind, LambdaMode, Microfacet, SamplingMode};
use crate::multiscatter::{ENERGY_NODES, EnergyCurve};
use bytemuck::{Pod, Zeroable};

/// `kind` tag of [`Bsdf::Diffuse`].
pub const KIND_DIFFUSE: u32 = BsdfKind::Diffuse as u32;
/// `kind` tag of [`Bsdf::OrenNayar`].
pub const KIND_OREN_NAYAR: u32 = BsdfKind::OrenNayar as u32;
/// `kind` tag of [`Bsdf::Conductor`].
pub const KIND_CONDUCTOR: u32 = BsdfKind::Conductor as u32;
/// `kind` tag of [`Bsdf::Dielectric`].
pub const KIND_DIELECTRIC: u32 = BsdfKind::Dielectric as u32;
/// `kind` tag of [`Bsdf::Plastic`].
pub const KIND_PLASTIC: u32 = BsdfKind::Plastic as u32;

/// The enums whose `#[repr(u32)]` discriminant is the tag the GPU reads (one definition: the
/// WGSL constants are checked against these values through naga by `specula-gpu`'s tests).
macro_rules! gpu_tags {
    ($($ty:ty => [$($v:ident),+];)+) => {$(
        impl $ty {
            /// Every value, in tag order.
            pub const ALL: &'static [Self] = &[$(Self::$v),+];
            /// The GPU tag (the `#[repr(u32)]` discriminant).
            pub const fn tag(self) -> u32 {
                self as u32
            }
            /// The value of a GPU tag.
            pub fn from_tag(tag: u32) -> Option<Self> {
                Self::ALL.iter().copied().find(|v| v.tag() == tag)
            }
        }
    )+};
}

gpu_tags! {
    BsdfKind => [Diffuse, OrenNayar, Conductor, Dielectric, Plastic];
    DistributionKind => [Beckmann, Ggx, Blinn];
    Masking => [SmithCorrelated, SmithSeparable, VCavity];
    FresnelMode => [Exact, Schlick, None];
    LambdaMode => [Exact, Walter];
    SamplingMode => [Visible, Full];
}

/// A material packed for the GPU (`struct GpuMaterial` of `shaders/brdf/gpu_layout.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// `KIND_*`.
    pub kind: u32,
    /// [`DistributionKind`] tag: Beckmann 0, GGX 1, Blinn 2.
    pub distribution: u32,
    /// [`Masking`] tag: Smith correlated 0, Smith separable 1, V-cavity 2.
    pub masking: u32,
    /// [`FresnelMode`] tag: exact 0, Schlick 1, none 2.
    pub fresnel: u32,
    /// [`LambdaMode`] tag: exact 0, Walter 1.
    pub lambda_mode: u32,
    /// [`SamplingMode`] tag: visible 0, full 1.
    pub sampling: u32,
    /// 1 when the conductor carries Kulla–Conty compensation.
    pub multiscatter: u32,
    pub pad0: u32,
    /// αx after [`Microfacet::new`]'s clamp.
    pub alpha_x: f32,
    /// αy after [`Microfacet::new`]'s clamp.
    pub alpha_y: f32,
    /// Relative IOR of a dielectric or of a plastic coating.
    pub eta: f32,
    /// Oren–Nayar σ (radians).
    pub sigma: f32,
    /// Diffuse reflectance ρ (Lambert, Oren–Nayar, plastic base).
    pub reflectance: [f32; 3],
    /// E_avg of `energy`.
    pub e_avg: f32,
    /// Conductor η per channel (exact Fresnel).
    pub cond_eta: [f32; 3],
    pub pad1: f32,
    /// Conductor k per channel (exact Fresnel).
    pub cond_k: [f32; 3],
    pub pad2: f32,
    /// Conductor Schlick F0.
    pub f0: [f32; 3],
    pub pad3: f32,
    /// Kulla–Conty F_ms of a compensated conductor.
    pub fms: [f32; 3],
    pub pad4: f32,
    /// Oren–Nayar per-channel energy scale (1 for every other model).
    pub scale: [f32; 3],
    pub pad5: f32,
    /// E(μ) at the [`ENERGY_NODES`] nodes (conductor compensation or plastic coating).
    pub energy: [f32; ENERGY_NODES],
}

/// Size of [`GpuMaterial`] in bytes (the WGSL struct's size).
pub const GPU_MATERIAL_SIZE: usize = 272;

/// "No texture" in a [`GpuMaterialTextures`] slot.
pub const NO_TEXTURE: u32 = u32::MAX;
/// [`GpuMaterialTextures::flags`]: textures modulate the BSDF parameters (glTF-mapped materials).
pub const MATERIAL_FLAG_TEXTURED_BSDF: u32 = 1;
/// [`GpuMaterialTextures::flags`]: the glTF material is double-sided (informative: the BSDFs are
/// two-sided already; emission stays one-sided).
pub const MATERIAL_FLAG_DOUBLE_SIDED: u32 = 2;

/// The per-material record the GPU reads beside the packed BSDF (64 bytes; `struct
/// GpuMaterialTextures` of `shaders/brdf/gpu_layout.wgsl`): glTF factors, emission and texture
/// slots ([`NO_TEXTURE`] when absent). Filled by `specula_scene::SceneMaterial::gpu_textures`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMaterialTextures {
    pub base_color_factor: [f32; 4],
    pub emission: [f32; 3],
    pub normal_scale: f32,
    pub metallic_factor: f32,
    pub roughness_factor: f32,
    /// `MATERIAL_FLAG_*` bits.
    pub flags: u32,
    pub base_color_texture: u32,
    pub metallic_roughness_texture: u32,
    pub normal_texture: u32,
    pub emissive_texture: u32,
    pub _pad: u32,
}

/// Size of [`GpuMaterialTextures`] in bytes.
pub const GPU_MATERIAL_TEXTURES_SIZE: usize = 64;

impl GpuMaterial {
    fn with_microfacet(mut self, mf: &Microfacet, masking: Masking) -> Self {
        self.distribution = mf.kind.tag();
        self.masking = masking.tag();
        self.lambda_mode = mf.lambda_mode.tag();
        self.sampling = mf.sampling.tag();
        self.alpha_x = mf.alpha_x;
        self.alpha_y = mf.alpha_y;
        self
    }

    fn with_curve(mut self, curve: &EnergyCurve) -> Self {
        self.energy = curve.e;
        self.e_avg = curve.e_avg;
        self
    }

    /// Packs a built BSDF (all precomputation — α clamps, energy curves, F_ms — is taken from
    /// the CPU model as is, so both sides evaluate the very same parameters).
    pub fn from_bsdf(bsdf: &Bsdf) -> Self {
        let base = Self {
            distribution: DistributionKind::Ggx.tag(),
            energy: EnergyCurve::ONE.e,
            e_avg: EnergyCurve::ONE.e_avg,
            eta: 1.0,
            scale: [1.0; 3],
            ..Self::zeroed()
        };
        match bsdf {
            Bsdf::Diffuse(b) => Self {
                kind: KIND_DIFFUSE,
                reflectance: b.reflectance.to_array(),
                ..base
            },
            Bsdf::OrenNayar(b) => Self {
                kind: KIND_OREN_NAYAR,
                reflectance: b.reflectance.to_array(),
                sigma: b.sigma,
                scale: b.scale.to_array(),
                ..base
            },
            Bsdf::Conductor(b) => {
                let mut g = Self {
                    kind: KIND_CONDUCTOR,
                    fresnel: b.fresnel.mode().tag(),
                    ..base
                }
                .with_microfacet(&b.mf, b.masking);
                match b.fresnel {
                    ConductorFresnel::Exact { eta, k } => {
                        g.cond_eta = eta.to_array();
                        g.cond_k = k.to_array();
                    }
                    ConductorFresnel::Schlick { f0 } => g.f0 = f0.to_array(),
                    ConductorFresnel::None => {}
                }
                if let Some(ms) = &b.ms {
                    g = g.with_curve(&ms.curve);
                    g.multiscatter = 1;
                    g.fms = ms.fms.to_array();
                }
                g
            }
            Bsdf::Dielectric(b) => Self {
                kind: KIND_DIELECTRIC,
                fresnel: b.fresnel.tag(),
                eta: b.eta,
                ..base
            }
            .with_microfacet(&b.mf, b.masking),
            Bsdf::Plastic(b) => Self {
                kind: KIND_PLASTIC,
                fresnel: b.fresnel.tag(),
                eta: b.eta,
                reflectance: b.reflectance.to_array(),
                ..base
            }
            .with_microfacet(&b.mf, b.masking)
            .with_curve(&b.curve),
        }
    }
}

impl From<&Bsdf> for GpuMaterial {
    fn from(b: &Bsdf) -> Self {
        Self::from_bsdf(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialDesc;
    use std::mem::{offset_of, size_of};

    #[test]
    fn gpu_material_layout() {
        assert_eq!(size_of::<GpuMaterial>(), GPU_MATERIAL_SIZE);
        assert_eq!(std::mem::align_of::<GpuMaterial>(), 4);
        assert_eq!(offset_of!(GpuMaterial, kind), 0);
        assert_eq!(offset_of!(GpuMaterial, fresnel), 12);
        assert_eq!(offset_of!(GpuMaterial, lambda_mode), 16);
        assert_eq!(offset_of!(GpuMaterial, multiscatter), 24);
        assert_eq!(offset_of!(GpuMaterial, alpha_x), 32);
        assert_eq!(offset_of!(GpuMaterial, sigma), 44);
        assert_eq!(offset_of!(GpuMaterial, reflectance), 48);
        assert_eq!(offset_of!(GpuMaterial, e_avg), 60);
        assert_eq!(offset_of!(GpuMaterial, cond_eta), 64);
        assert_eq!(offset_of!(GpuMaterial, cond_k), 80);
        assert_eq!(offset_of!(GpuMaterial, f0), 96);
        assert_eq!(offset_of!(GpuMaterial, fms), 112);
        assert_eq!(offset_of!(GpuMaterial, scale), 128);
        assert_eq!(offset_of!(GpuMaterial, energy), 144);
        assert_eq!(size_of::<GpuMaterialTextures>(), GPU_MATERIAL_TEXTURES_SIZE);
        assert_eq!(offset_of!(GpuMaterialTextures, emission), 16);
        assert_eq!(offset_of!(GpuMaterialTextures, flags), 40);
    }

    #[test]
    fn packs_precomputed_values() {
        let d = MaterialDesc::from_json_str(
            r#"{"bsdf":"conductor","metal":"Au","alpha":0.3,"multiscatter":true}"#,
        )
        .unwrap();
        let g = GpuMaterial::from_bsdf(&d.build());
        assert_eq!(g.kind, KIND_CONDUCTOR);
        assert_eq!(g.multiscatter, 1);
        assert!(g.e_avg > 0.0 && g.e_avg < 1.0);
        assert!(g.fms.iter().all(|&x| x > 0.0));
        let p = MaterialDesc::from_json_str(r#"{"bsdf":"plastic","alpha":0.0}"#).unwrap();
        let g = GpuMaterial::from_bsdf(&p.build());
        assert_eq!(g.kind, KIND_PLASTIC);
        assert!(
            g.energy[31] > 0.03 && g.energy[31] < 0.05,
            "{}",
            g.energy[31]
        );
    }
}
