//! GPU records of the rasterizer and their packing from a [`Scene`]. Keep in sync with the
//! structs of the same names in `shaders/raster.wgsl` and `shaders/raster/ibl.wgsl` (the
//! tests below pin the sizes and offsets WGSL's layout rules give them).
//!
//! Geometry: one vertex buffer of [`RasterVertex`] (position, normal, material id) and one
//! index buffer. The scene stores the material per triangle; a vertex shared by triangles of
//! two materials is duplicated so the material can be a flat per-vertex attribute.

use bytemuck::{Pod, Zeroable};
use glam::camera::rh::proj::directx;
use glam::camera::rh::view::look_to_mat4;
use glam::{Mat4, Vec3};
use specula_scene::{LightKind, Scene};
use std::collections::HashMap;

/// `RasterFrame::flags`: image-based lighting on.
pub const FLAG_IBL: u32 = 1;
/// `RasterFrame::flags`: the dielectric's thin-slab IBL transmission on.
pub const FLAG_IBL_TRANSMISSION: u32 = 2;
/// `RasterFrame::flags`: shadow maps on.
pub const FLAG_SHADOWS: u32 = 4;
/// `RasterFrame::flags`: draw the environment as background (else black).
pub const FLAG_BACKGROUND: u32 = 8;
/// `RasterFrame::flags`: emissive surfaces show their emission.
pub const FLAG_EMISSION: u32 = 16;

/// `RasterLight::kind` tags.
pub const LIGHT_POINT: u32 = 0;
pub const LIGHT_SPOT: u32 = 1;
pub const LIGHT_DIRECTIONAL: u32 = 2;
/// `RasterLight::shadow_layer` when the light casts no shadow.
pub const NO_SHADOW: u32 = u32::MAX;

/// The per-frame uniform (`struct RasterFrame`, 320 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct RasterFrame {
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    pub cam_pos: [f32; 3],
    pub light_count: u32,
    pub area_count: u32,
    pub pad_area: u32,
    pub prefilter_levels: f32,
    pub flags: u32,
    pub background_lod: f32,
    pub pad: [f32; 3],
    /// SH9 irradiance coefficients (`specula_lighting::sh`), RGB + pad.
    pub sh: [[f32; 4]; 9],
}

/// One punctual light (`struct RasterLight`, 64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RasterLight {
    pub position: [f32; 3],
    pub kind: u32,
    /// Unit direction the light shines toward.
    pub direction: [f32; 3],
    /// glTF range (0: infinite).
    pub range: f32,
    /// colour × intensity (W/sr, or W/m² for directional lights).
    pub radiance: [f32; 3],
    /// First layer of its shadow map(s) or [`NO_SHADOW`].
    pub shadow_layer: u32,
    pub cos_inner: f32,
    pub cos_outer: f32,
    /// World offset along the normal per unit distance (per unit for directional lights).
    pub normal_offset: f32,
    /// Depth bias in NDC depth.
    pub depth_bias: f32,
}

/// One vertex of the draw (28 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RasterVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub material: u32,
}

/// The vertex attributes of [`RasterVertex`] (locations 0, 1, 2 of `raster_vs`).
pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Uint32];

/// Vertices (with per-vertex material) and triangle indices of the scene, and for each packed
/// vertex the scene vertex it copies (for [`super::surface::pack_surface_vertices`]).
pub fn pack_geometry(scene: &Scene) -> (Vec<RasterVertex>, Vec<u32>, Vec<u32>) {
    let mut vertices: Vec<RasterVertex> = scene
        .positions
        .iter()
        .zip(&scene.normals)
        .map(|(p, n)| RasterVertex {
            position: *p,
            normal: *n,
            material: u32::MAX,
        })
        .collect();
    let mut sources: Vec<u32> = (0..vertices.len() as u32).collect();
    let mut copies: HashMap<(u32, u32), u32> = HashMap::new();
    let mut indices = Vec::with_capacity(3 * scene.indices.len());
    for (tri, &m) in scene.indices.iter().zip(&scene.material_ids) {
        for &i in tri {
            let v = &mut vertices[i as usize];
            let index = if v.material == u32::MAX || v.material == m {
                v.material = m;
                i
            } else {
                *copies.entry((i, m)).or_insert_with(|| {
                    let mut c = vertices[i as usize];
                    c.material = m;
                    vertices.push(c);
                    sources.push(i);
                    (vertices.len() - 1) as u32
                })
            };
            indices.push(index);
        }
    }
    for v in &mut vertices {
        if v.material == u32::MAX {
            v.material = 0;
        }
    }
    (vertices, indices, sources)
}

/// One draw of the main pass: a run of consecutive triangles of one material in the index
/// buffer (indices `first .. first + count`), with the bounding sphere of its vertices for the
/// front-to-back order ([`sort_front_to_back`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawRun {
    pub first: u32,
    pub count: u32,
    /// The material of every triangle of the run (`u32::MAX`: mixed, see [`MAX_RUNS`]).
    pub material: u32,
    pub center: Vec3,
    pub radius: f32,
}

/// At most this many draws per frame: a scene whose materials alternate more often than this
/// along the index buffer is drawn as one run in its own order (no front-to-back sorting).
pub const MAX_RUNS: usize = 256;

/// The runs of consecutive same-material triangles of `indices` (materials and positions
/// from `vertices`), in index-buffer order; one mixed run when there are more than
/// [`MAX_RUNS`]. Empty for an empty index buffer.
pub fn draw_runs(vertices: &[RasterVertex], indices: &[u32]) -> Vec<DrawRun> {
    let material = |t: usize| vertices[indices[3 * t] as usize].material;
    let tris = indices.len() / 3;
    let mut bounds: Vec<(u32, u32, u32)> = Vec::new();
    let mut t = 0;
    while t < tris {
        let m = material(t);
        let start = t;
        while t < tris && material(t) == m {
            t += 1;
        }
        bounds.push((3 * start as u32, 3 * (t - start) as u32, m));
    }
    if bounds.len() > MAX_RUNS {
        bounds = vec![(0, indices.len() as u32, u32::MAX)];
    }
    bounds
        .into_iter()
        .map(|(first, count, material)| {
            let range = &indices[first as usize..(first + count) as usize];
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for &i in range {
                let p = Vec3::from_array(vertices[i as usize].position);
                lo = lo.min(p);
                hi = hi.max(p);
            }
            let (center, radius) = if lo.cmple(hi).all() && (hi - lo).is_finite() {
                ((lo + hi) * 0.5, (hi - lo).length() * 0.5)
            } else {
                (Vec3::ZERO, 0.0)
            };
            DrawRun {
                first,
                count,
                material,
                center,
                radius,
            }
        })
        .collect()
}

/// Orders `runs` front to back for a camera at `eye`: by the distance to the centre of each
/// run's bounding sphere, nearest first (stable, so equal distances keep the index-buffer
/// order). A heuristic (a large run behind small ones can have the nearer centre); the depth
/// pre-pass is what makes every sample shade once regardless of the order.
pub fn sort_front_to_back(runs: &mut [DrawRun], eye: Vec3) {
    runs.sort_by(|a, b| {
        let (da, db) = (
            a.center.distance_squared(eye),
            b.center.distance_squared(eye),
        );
        da.total_cmp(&db)
    });
}

/// Per-material emission (RGB, pad), the colour emissive surfaces show.
pub fn pack_emission(scene: &Scene) -> Vec<[f32; 4]> {
    let mut v: Vec<[f32; 4]> = scene
        .materials
        .iter()
        .map(|m| [m.emission[0], m.emission[1], m.emission[2], 0.0])
        .collect();
    if v.is_empty() {
        v.push([0.0; 4]);
    }
    v
}

/// Scene bounding sphere (centre, radius ≥ 10⁻³).
pub fn bounding_sphere(scene: &Scene) -> (Vec3, f32) {
    let (lo, hi) = scene.bounds();
    if lo.cmple(hi).all() {
        ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1e-3))
    } else {
        (Vec3::ZERO, 1.0)
    }
}

/// Shadow-map layers a light needs.
fn shadow_layers(kind: LightKind) -> u32 {
    match kind {
        LightKind::Point => 6,
        _ => 1,
    }
}

/// An up vector not parallel to `dir`.
fn up_for(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.99 { Vec3::X } else { Vec3::Y }
}

/// The lights and the view-projection of every shadow-map layer (point lights: +X, −X, +Y,
/// −Y, +Z, −Z faces, the order `shadow_factor` selects by the major axis). `shadow_size` is
/// the map resolution, for the normal offset (two texels).
pub fn pack_lights(
    scene: &Scene,
    shadows: bool,
    shadow_size: u32,
) -> (Vec<RasterLight>, Vec<Mat4>) {
    let (center, radius) = bounding_sphere(scene);
    let texels = shadow_size.max(1) as f32;
    let mut mats = Vec::new();
    let mut lights = Vec::new();
    for l in &scene.lights {
        let color = Vec3::from_array(l.color) * l.intensity;
        let dir = l.direction.try_normalize().unwrap_or(Vec3::NEG_Z);
        let mut rec = RasterLight {
            position: l.position.to_array(),
            direction: dir.to_array(),
            range: l.range.unwrap_or(0.0),
            radiance: color.to_array(),
            shadow_layer: NO_SHADOW,
            cos_inner: 1.0,
            cos_outer: -1.0,
            ..Default::default()
        };
        let layer = mats.len() as u32;
        match l.kind {
            LightKind::Point => {
                rec.kind = LIGHT_POINT;
                let far = (l.position - center).length() + radius;
                let near = (far * 1e-3).max(1e-4);
                let proj = directx::perspective(std::f32::consts::FRAC_PI_2, 1.0, near, far);
                for (d, up) in [
                    (Vec3::X, Vec3::NEG_Y),
                    (Vec3::NEG_X, Vec3::NEG_Y),
                    (Vec3::Y, Vec3::Z),
                    (Vec3::NEG_Y, Vec3::NEG_Z),
                    (Vec3::Z, Vec3::NEG_Y),
                    (Vec3::NEG_Z, Vec3::NEG_Y),
                ] {
                    mats.push(proj * look_to_mat4(l.position, d, up));
                }
                rec.normal_offset = 2.0 * 2.0 / texels;
            }
            LightKind::Spot {
                inner_cone,
                outer_cone,
            } => {
                rec.kind = LIGHT_SPOT;
                rec.cos_inner = inner_cone.cos();
                rec.cos_outer = outer_cone.cos().min(rec.cos_inner - 1e-4);
                let far = (l.position - center).length() + radius;
                let near = (far * 1e-3).max(1e-4);
                let fov = (2.0 * outer_cone).clamp(1e-3, 3.0);
                mats.push(
                    directx::perspective(fov, 1.0, near, far)
                        * look_to_mat4(l.position, dir, up_for(dir)),
                );
                rec.normal_offset = 2.0 * 2.0 * (0.5 * fov).tan() / texels;
            }
            LightKind::Directional => {
                rec.kind = LIGHT_DIRECTIONAL;
                let eye = center - dir * (2.0 * radius);
                mats.push(
                    directx::orthographic(-radius, radius, -radius, radius, 0.0, 4.0 * radius)
                        * look_to_mat4(eye, dir, up_for(dir)),
                );
                rec.normal_offset = 2.0 * 2.0 * radius / texels;
                rec.depth_bias = 1e-4;
            }
        }
        if shadows {
            rec.shadow_layer = layer;
        } else {
            mats.truncate(layer as usize);
        }
        debug_assert_eq!(
            mats.len() as u32,
            if shadows {
                layer + shadow_layers(l.kind)
            } else {
                0
            }
        );
        lights.push(rec);
    }
    (lights, mats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    fn vertex(x: f32, material: u32) -> RasterVertex {
        RasterVertex {
            position: [x, 0.0, 0.0],
            material,
            ..Default::default()
        }
    }

    /// Runs follow the material changes along the index buffer (a material seen again later
    /// is a new run), cover every index once, and bound their own vertices; the sort puts the
    /// nearest centre first.
    #[test]
    fn draw_runs_split_at_material_changes() {
        let v = [
            vertex(0.0, 0),
            vertex(1.0, 0),
            vertex(2.0, 0),
            vertex(10.0, 1),
            vertex(11.0, 1),
            vertex(12.0, 1),
        ];
        let idx = [0, 1, 2, 0, 2, 1, 3, 4, 5, 2, 1, 0];
        let mut runs = draw_runs(&v, &idx);
        let spans: Vec<(u32, u32, u32)> = runs
            .iter()
            .map(|r| (r.first, r.count, r.material))
            .collect();
        assert_eq!(spans, [(0, 6, 0), (6, 3, 1), (9, 3, 0)]);
        assert_eq!(runs[1].center, Vec3::new(11.0, 0.0, 0.0));
        assert_eq!(runs[1].radius, 1.0);
        sort_front_to_back(&mut runs, Vec3::new(20.0, 0.0, 0.0));
        assert_eq!(runs[0].material, 1);
        assert!(draw_runs(&v, &[]).is_empty());
        // More runs than MAX_RUNS: one mixed run over everything.
        let many: Vec<u32> = (0..=MAX_RUNS)
            .flat_map(|k| if k % 2 == 0 { [0, 1, 2] } else { [3, 4, 5] })
            .collect();
        let one = draw_runs(&v, &many);
        assert_eq!(one.len(), 1);
        assert_eq!(
            (one[0].first, one[0].count, one[0].material),
            (0, many.len() as u32, u32::MAX)
        );
    }

    #[test]
    fn layouts_match_wgsl() {
        assert_eq!(size_of::<RasterFrame>(), 320);
        assert_eq!(offset_of!(RasterFrame, cam_pos), 128);
        assert_eq!(offset_of!(RasterFrame, light_count), 140);
        assert_eq!(offset_of!(RasterFrame, flags), 156);
        assert_eq!(offset_of!(RasterFrame, background_lod), 160);
        assert_eq!(offset_of!(RasterFrame, sh), 176);
        assert_eq!(size_of::<RasterLight>(), 64);
        assert_eq!(offset_of!(RasterLight, radiance), 32);
        assert_eq!(offset_of!(RasterLight, cos_inner), 48);
        assert_eq!(size_of::<RasterVertex>(), 28);
    }
}
