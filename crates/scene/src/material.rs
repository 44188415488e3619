//! Scene materials: a validated `specula_brdf::MaterialDesc` plus the glTF texture references
//! and factors the renderers sample.
//!
//! A material's `extras.brdf` (the project's material JSON) wins when present; otherwise glTF
//! metallic–roughness is mapped by [`desc_from_pbr`] (the table is in `README-mapping.md`).
//! Either way the normal map and the emission apply. Textures modulate the BSDF parameters only
//! for mapped materials ([`MATERIAL_FLAG_TEXTURED_BSDF`]; also the loader's default material,
//! glTF's default, so that COLOR_0 multiplies its base colour): base colour × texture × COLOR_0
//! → reflectance, roughness × texture(G) → r, α = r². The metallic channel cannot switch the BSDF model per
//! texel (the BRDF crate has no blend), so the model is chosen from `metallicFactor` alone.

use serde_json::json;
use specula_brdf::MaterialDesc;

/// The GPU record and its flags live with the packed BSDF in `specula_brdf::gpu_layout` (one
/// owner of the GPU records); re-exported here, where [`SceneMaterial::gpu_textures`] fills it.
pub use specula_brdf::gpu_layout::{
    GpuMaterialTextures, MATERIAL_FLAG_DOUBLE_SIDED, MATERIAL_FLAG_TEXTURED_BSDF, NO_TEXTURE,
};

/// `metallicFactor` at or above which a glTF material becomes a conductor.
pub const METALLIC_THRESHOLD: f32 = 0.5;
/// `transmissionFactor` at or above which a non-metal becomes a rough dielectric.
pub const TRANSMISSION_THRESHOLD: f32 = 0.5;
/// IOR when KHR_materials_ior is absent (glTF's default).
pub const DEFAULT_IOR: f32 = 1.5;

/// Where a material's BSDF came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaterialSource {
    /// `extras.brdf`.
    Extras,
    /// Mapped from glTF metallic–roughness.
    MetallicRoughness,
    /// The loader's default for primitives without a material (grey diffuse, reflectance 0.8).
    Default,
}

/// A material as both renderers consume it.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneMaterial {
    pub name: String,
    pub desc: MaterialDesc,
    pub source: MaterialSource,
    /// Linear RGBA base colour factor.
    pub base_color_factor: [f32; 4],
    /// sRGB texture index into `Scene::textures`.
    pub base_color_texture: Option<u32>,
    pub metallic_factor: f32,
    /// Perceptual roughness r (α = r²).
    pub roughness_factor: f32,
    /// Linear; G = roughness, B = metallic.
    pub metallic_roughness_texture: Option<u32>,
    /// Linear tangent-space normal map.
    pub normal_texture: Option<u32>,
    pub normal_scale: f32,
    /// Emitted radiance: emissiveFactor × KHR_materials_emissive_strength (linear RGB).
    pub emission: [f32; 3],
    /// sRGB texture multiplying `emission`.
    pub emissive_texture: Option<u32>,
    pub double_sided: bool,
    /// UV set and KHR_texture_transform of each texture slot.
    pub base_color_uv: UvTransform,
    pub metallic_roughness_uv: UvTransform,
    pub normal_uv: UvTransform,
    pub emissive_uv: UvTransform,
}

/// Which UV set a texture samples and its KHR_texture_transform (identity when absent).
///
/// KHR_texture_transform: `uv' = T · R · S · (u, v, 1)` with T the translation by `offset`,
/// R = [[cos r, sin r], [−sin r, cos r]] for `rotation` r (radians, counter-clockwise in UV
/// space), S the scale by `scale`; `texCoord` in the extension overrides the textureInfo's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// 0 → `Scene::uvs` (TEXCOORD_0), 1 → `Scene::uvs1` (TEXCOORD_1).
    pub tex_coord: u32,
    pub offset: [f32; 2],
    pub rotation: f32,
    pub scale: [f32; 2],
}

impl Default for UvTransform {
    fn default() -> Self {
        Self {
            tex_coord: 0,
            offset: [0.0; 2],
            rotation: 0.0,
            scale: [1.0; 2],
        }
    }
}

impl UvTransform {
    /// No offset, rotation or scale (whatever the UV set).
    pub fn is_identity(&self) -> bool {
        self.offset == [0.0; 2] && self.rotation == 0.0 && self.scale == [1.0; 2]
    }

    /// The two rows of the affine matrix T · R · S (the one definition; both renderers upload
    /// it): `u' = row0 · (u, v, 1)`, `v' = row1 · (u, v, 1)`. R is the extension's `rotation`
    /// matrix read row by row, [[cos r, sin r], [−sin r, cos r]], as its example JSON (the
    /// lower-left quadrant turned 90°), three.js and the Khronos sample viewer read it.
    pub fn matrix(&self) -> [[f32; 3]; 2] {
        let (s, c) = self.rotation.sin_cos();
        let [sx, sy] = self.scale;
        [
            [c * sx, s * sy, self.offset[0]],
            [-s * sx, c * sy, self.offset[1]],
        ]
    }

    /// The transformed UV.
    pub fn apply(&self, uv: [f32; 2]) -> [f32; 2] {
        let m = self.matrix();
        let row = |r: [f32; 3]| r[0] * uv[0] + r[1] * uv[1] + r[2];
        [row(m[0]), row(m[1])]
    }
}

impl SceneMaterial {
    /// The grey diffuse used for primitives without a material.
    pub fn default_material() -> Self {
        let desc = MaterialDesc {
            reflectance: Some([0.8; 3]),
            ..MaterialDesc::default()
        };
        Self::plain("default", desc, MaterialSource::Default)
    }

    /// A material with the given BSDF and no textures or emission.
    pub fn plain(name: &str, desc: MaterialDesc, source: MaterialSource) -> Self {
        Self {
            name: name.to_string(),
            desc,
            source,
            base_color_factor: [1.0; 4],
            base_color_texture: None,
            metallic_factor: 0.0,
            roughness_factor: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emission: [0.0; 3],
            emissive_texture: None,
            double_sided: false,
            base_color_uv: UvTransform::default(),
            metallic_roughness_uv: UvTransform::default(),
            normal_uv: UvTransform::default(),
            emissive_uv: UvTransform::default(),
        }
    }

    /// Does it emit light?
    pub fn is_emissive(&self) -> bool {
        self.emission.iter().any(|&e| e > 0.0)
    }

    /// The GPU record.
    pub fn gpu_textures(&self) -> GpuMaterialTextures {
        let slot = |t: Option<u32>| t.unwrap_or(NO_TEXTURE);
        let mut flags = 0;
        // The loader's default stands for glTF's default material, whose base colour COLOR_0
        // multiplies too (it has no textures).
        if matches!(
            self.source,
            MaterialSource::MetallicRoughness | MaterialSource::Default
        ) {
            flags |= MATERIAL_FLAG_TEXTURED_BSDF;
        }
        if self.double_sided {
            flags |= MATERIAL_FLAG_DOUBLE_SIDED;
        }
        GpuMaterialTextures {
            base_color_factor: self.base_color_factor,
            emission: self.emission,
            normal_scale: self.normal_scale,
            metallic_factor: self.metallic_factor,
            roughness_factor: self.roughness_factor,
            flags,
            base_color_texture: slot(self.base_color_texture),
            metallic_roughness_texture: slot(self.metallic_roughness_texture),
            normal_texture: slot(self.normal_texture),
            emissive_texture: slot(self.emissive_texture),
            _pad: 0,
        }
    }
}

/// The glTF parameters the mapping reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrParams {
    pub base_color: [f32; 4],
    pub metallic: f32,
    /// Perceptual roughness r.
    pub roughness: f32,
    /// KHR_materials_ior (None → 1.5).
    pub ior: Option<f32>,
    /// KHR_materials_transmission factor (0 when absent).
    pub transmission: f32,
    /// KHR_materials_specular `(specularFactor, specularColorFactor)`, if present.
    pub specular: Option<(f32, [f32; 3])>,
}

/// Maps glTF metallic–roughness to a BSDF (see `README-mapping.md`). Returns the description and
/// the warnings for values it had to clamp.
pub fn desc_from_pbr(p: &PbrParams) -> (MaterialDesc, Vec<String>) {
    let mut warnings = Vec::new();
    let clamp01 = |x: f32| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    let r = clamp01(p.roughness);
    let alpha = r * r;
    let rgb = [
        clamp01(p.base_color[0]),
        clamp01(p.base_color[1]),
        clamp01(p.base_color[2]),
    ];
    let ior = match p.ior {
        None => DEFAULT_IOR,
        Some(i) if (1.0..=specula_brdf::material::IOR_RANGE.1).contains(&i) => i,
        Some(i) => {
            warnings.push(format!(
                "KHR_materials_ior ior = {i} is outside [1, 100]; using {DEFAULT_IOR}"
            ));
            DEFAULT_IOR
        }
    };
    let value = if clamp01(p.metallic) >= METALLIC_THRESHOLD {
        json!({"bsdf": "conductor", "fresnel": "schlick", "reflectance": rgb, "alpha": alpha})
    } else if clamp01(p.transmission) >= TRANSMISSION_THRESHOLD {
        json!({"bsdf": "dielectric", "int_ior": ior, "alpha": alpha})
    } else {
        let f0_ior = ((ior - 1.0) / (ior + 1.0)).powi(2);
        let f0 = match p.specular {
            Some((factor, color)) => {
                let c = color.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
                ((f0_ior * (c[0] + c[1] + c[2]) / 3.0).min(1.0) * clamp01(factor)).min(0.99)
            }
            None => f0_ior,
        };
        let s = f0.max(0.0).sqrt();
        let eta = ((1.0 + s) / (1.0 - s)).clamp(1.0, specula_brdf::material::IOR_RANGE.1);
        json!({"bsdf": "plastic", "int_ior": eta, "reflectance": rgb, "alpha": alpha})
    };
    match MaterialDesc::from_json(&value) {
        Ok(d) => (d, warnings),
        Err(e) => {
            warnings.push(format!(
                "mapping produced an invalid material ({e}); using the default diffuse"
            ));
            (MaterialDesc::default(), warnings)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use specula_brdf::BsdfKind;

    fn pbr(metallic: f32, roughness: f32) -> PbrParams {
        PbrParams {
            base_color: [0.8, 0.5, 0.2, 1.0],
            metallic,
            roughness,
            ior: None,
            transmission: 0.0,
            specular: None,
        }
    }

    #[test]
    fn mapping_rules() {
        let (d, _) = desc_from_pbr(&pbr(1.0, 0.5));
        assert_eq!(d.bsdf, BsdfKind::Conductor);
        assert_eq!(d.alpha, [0.25, 0.25]);
        assert_eq!(d.reflectance, Some([0.8, 0.5, 0.2]));
        let (d, _) = desc_from_pbr(&pbr(0.49, 0.1));
        assert_eq!(d.bsdf, BsdfKind::Plastic);
        // η from F0 = ((η−1)/(η+1))² and back through a square root in f32: ≲ 1e-6; 1e-5.
        assert!((d.int_ior - 1.5).abs() < 1e-5);
        let (d, _) = desc_from_pbr(&PbrParams {
            transmission: 1.0,
            ior: Some(1.33),
            ..pbr(0.0, 0.0)
        });
        assert_eq!(d.bsdf, BsdfKind::Dielectric);
        assert_eq!(d.int_ior, 1.33);
        let (d, w) = desc_from_pbr(&PbrParams {
            ior: Some(0.5),
            ..pbr(0.0, 0.3)
        });
        assert!((d.int_ior - 1.5).abs() < 1e-5 && w.len() == 1);
    }

    #[test]
    fn specular_scales_f0() {
        let (d, _) = desc_from_pbr(&PbrParams {
            specular: Some((0.5, [1.0; 3])),
            ..pbr(0.0, 0.3)
        });
        let s = (0.04f32 * 0.5).sqrt();
        assert!(
            (d.int_ior - (1.0 + s) / (1.0 - s)).abs() < 1e-4,
            "{}",
            d.int_ior
        );
        let (d, _) = desc_from_pbr(&PbrParams {
            specular: Some((0.0, [1.0; 3])),
            ..pbr(0.0, 0.3)
        });
        assert_eq!(d.int_ior, 1.0);
    }

    /// The KHR_texture_transform README example: rotation π/2 maps (1, 0) to (0, −1) (the
    /// matrix's second row is (−sin r, cos r)), then scale and offset.
    #[test]
    fn uv_transform_matches_the_extension_matrix() {
        let t = UvTransform {
            rotation: std::f32::consts::FRAC_PI_2,
            ..UvTransform::default()
        };
        let [u, v] = t.apply([1.0, 0.0]);
        // A rotation by π/2 in f32: sin/cos of π/2 round to ≲ 1e-7; ≲ 1e-6 after the transform.
        assert!(u.abs() < 1e-6 && (v + 1.0).abs() < 1e-6, "{u} {v}");
        let t = UvTransform {
            offset: [0.5, 0.25],
            scale: [2.0, 3.0],
            ..UvTransform::default()
        };
        assert_eq!(t.apply([1.0, 1.0]), [2.5, 3.25]);
        assert!(UvTransform::default().is_identity() && !t.is_identity());
    }

    #[test]
    fn gpu_record_is_64_bytes() {
        assert_eq!(std::mem::size_of::<GpuMaterialTextures>(), 64);
        let t = SceneMaterial::default_material().gpu_textures();
        assert_eq!(t.normal_texture, NO_TEXTURE);
    }
}
