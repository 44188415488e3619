//! The camera: a pinhole with a vertical field of view, placed by a rigid world transform.
//! glTF cameras look down their local −Z with +Y up (glTF 2.0 §3.10.1); a scene without one
//! gets a framing camera that sees its whole bounding sphere.

use glam::{Mat4, Vec3};

/// Where the camera came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraSource {
    /// glTF camera `index` (the first perspective camera reachable from the scene's nodes).
    Gltf(usize),
    /// Framing the scene bounds (no perspective camera in the file).
    Framing,
    /// Set by code.
    Custom,
}

/// A perspective pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit up vector, orthogonal to `forward`.
    pub up: Vec3,
    /// Vertical field of view (radians).
    pub yfov: f32,
    /// Width / height from the file, if it gives one; renderers otherwise use the image's.
    pub aspect: Option<f32>,
    pub znear: f32,
    pub source: CameraSource,
}

/// Vertical field of view of the framing camera (40°).
pub const FRAMING_YFOV: f32 = 40.0 * std::f32::consts::PI / 180.0;

impl Camera {
    /// A camera at `eye` looking at `target`; `up` need not be orthogonal to the view.
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, yfov: f32) -> Self {
        let forward = (target - eye).try_normalize().unwrap_or(Vec3::NEG_Z);
        let right = forward
            .cross(up)
            .try_normalize()
            .unwrap_or_else(|| forward.any_orthonormal_vector());
        Self {
            position: eye,
            forward,
            up: right.cross(forward),
            yfov,
            aspect: None,
            znear: 1e-3,
            source: CameraSource::Custom,
        }
    }

    /// From a glTF camera node's world matrix (scale and shear are discarded).
    pub fn from_world(m: Mat4, yfov: f32, aspect: Option<f32>, znear: f32, index: usize) -> Self {
        let position = m.transform_point3(Vec3::ZERO);
        let forward = m
            .transform_vector3(Vec3::NEG_Z)
            .try_normalize()
            .unwrap_or(Vec3::NEG_Z);
        let up_raw = m.transform_vector3(Vec3::Y);
        let mut c = Self::look_at(position, position + forward, up_raw, yfov);
        c.aspect = aspect;
        c.znear = znear;
        c.source = CameraSource::Gltf(index);
        c
    }

    /// Looks at the bounding sphere of `[min, max]` from the front (+Z) and a little above, far
    /// enough that the sphere fits the vertical field of view with 10% margin.
    pub fn framing(min: Vec3, max: Vec3) -> Self {
        let (center, radius) = if min.cmple(max).all() {
            ((min + max) * 0.5, ((max - min).length() * 0.5).max(1e-3))
        } else {
            (Vec3::ZERO, 1.0)
        };
        let dir = Vec3::new(0.0, 0.3, 1.0).normalize();
        let dist = 1.1 * radius / (0.5 * FRAMING_YFOV).sin();
        let mut c = Self::look_at(center + dir * dist, center, Vec3::Y, FRAMING_YFOV);
        c.znear = (dist - radius).max(1e-3) * 1e-2;
        c.source = CameraSource::Framing;
        c
    }

    /// Unit right vector.
    pub fn right(&self) -> Vec3 {
        self.forward.cross(self.up)
    }

    /// Primary ray direction (unit) through normalized device coordinates `ndc ∈ [−1, 1]²`
    /// (x right, y up) for an image of width / height `aspect`.
    pub fn ray_dir(&self, ndc_x: f32, ndc_y: f32, aspect: f32) -> Vec3 {
        let t = (0.5 * self.yfov).tan();
        (self.forward + self.right() * (ndc_x * t * aspect) + self.up * (ndc_y * t)).normalize()
    }
}
