//! KHR_lights_punctual lights, placed in world space.
//!
//! Units: the extension gives point and spot intensities in candela and directional ones in
//! lux. Specula is radiometric and takes them 1:1 as radiant intensity (W/sr) and irradiance
//! (W/m²), times `color` (linear RGB) — no 683 lm/W factor, so a light of intensity 1 and colour
//! white delivers irradiance 1 at unit distance, head-on.

use glam::Vec3;

/// The kind of a punctual light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Point,
    /// Cone angles in radians from the axis; smooth falloff between them.
    Spot {
        inner_cone: f32,
        outer_cone: f32,
    },
    Directional,
}

/// A point, spot or directional light.
#[derive(Clone, Debug, PartialEq)]
pub struct PunctualLight {
    pub name: String,
    pub kind: LightKind,
    /// World position (unused for directional lights).
    pub position: Vec3,
    /// Unit direction the light shines toward (the node's −Z); unused for point lights.
    pub direction: Vec3,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// Radiant intensity (W/sr) or, for directional lights, irradiance (W/m²).
    pub intensity: f32,
    /// Range beyond which the light is cut off (glTF: a hint), if given.
    pub range: Option<f32>,
}
