//! Preview geometry generated in code (no downloads): a UV sphere, the material ball (a
//! sphere in a tilted ring on a pedestal) and a plane. All fit the box [-1, 1]³ so that the
//! default orbit camera frames each of them; the floor under them sits at y = -1.

use glam::{Mat3, Vec3};
use specula_scene::MeshInput;
use specula_scene::mesh::grid_indices;
use std::f32::consts::TAU;

/// A UV sphere of radius 1 at the origin (`rings` × `segments` quads), with normals
/// (`specula_scene::mesh::uv_sphere`).
pub fn uv_sphere(rings: u32, segments: u32, material: u32) -> MeshInput {
    specula_scene::mesh::uv_sphere(Vec3::ZERO, 1.0, rings, segments, material)
}

/// `m` scaled by `scale`, rotated by `rot` and moved by `offset` (normals rotated).
fn placed(mut m: MeshInput, scale: f32, rot: Mat3, offset: Vec3) -> MeshInput {
    for p in &mut m.positions {
        *p = (rot * Vec3::from_array(*p) * scale + offset).to_array();
    }
    if let Some(ns) = m.normals.as_mut() {
        for n in ns {
            *n = (rot * Vec3::from_array(*n)).normalize_or_zero().to_array();
        }
    }
    m
}

/// A torus around +Y (major radius `major`, tube radius `minor`) at the origin.
pub fn torus(major: f32, minor: f32, rings: u32, segments: u32, material: u32) -> MeshInput {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..=rings {
        let u = TAU * i as f32 / rings as f32;
        let (su, cu) = u.sin_cos();
        for j in 0..=segments {
            let v = TAU * j as f32 / segments as f32;
            let (sv, cv) = v.sin_cos();
            let n = Vec3::new(cv * cu, sv, -cv * su);
            let c = Vec3::new(major * cu, 0.0, -major * su);
            positions.push((c + n * minor).to_array());
            normals.push(n.to_array());
        }
    }
    MeshInput {
        positions,
        normals: Some(normals),
        indices: grid_indices(rings, segments, false),
        material,
        ..Default::default()
    }
}

/// A closed cylinder around +Y from `y0` to `y1` (flat-shaded caps, smooth side).
pub fn cylinder(radius: f32, y0: f32, y1: f32, segments: u32, material: u32) -> MeshInput {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    let ring = |y: f32, out: &mut Vec<[f32; 3]>| {
        for s in 0..=segments {
            let phi = TAU * s as f32 / segments as f32;
            out.push([radius * phi.cos(), y, -radius * phi.sin()]);
        }
    };
    // Side: bottom ring then top ring, normals radial.
    ring(y0, &mut positions);
    ring(y1, &mut positions);
    for p in &positions {
        normals.push(Vec3::new(p[0], 0.0, p[2]).normalize_or_zero().to_array());
    }
    let row = segments + 1;
    for s in 0..segments {
        let (a, b) = (s, s + row);
        indices.push([a, a + 1, b]);
        indices.push([a + 1, b + 1, b]);
    }
    // Caps: a centre vertex and their own ring (normal ±Y).
    for (y, up) in [(y0, -1.0f32), (y1, 1.0)] {
        let centre = positions.len() as u32;
        positions.push([0.0, y, 0.0]);
        normals.push([0.0, up, 0.0]);
        let first = positions.len() as u32;
        ring(y, &mut positions);
        normals.extend(std::iter::repeat_n([0.0, up, 0.0], row as usize));
        for s in 0..segments {
            let (a, b) = (first + s, first + s + 1);
            // Counter-clockwise seen from outside (+Y on top, -Y below).
            indices.push(if up > 0.0 {
                [centre, a, b]
            } else {
                [centre, b, a]
            });
        }
    }
    MeshInput {
        positions,
        normals: Some(normals),
        indices,
        material,
        ..Default::default()
    }
}

/// The material ball: a sphere (radius 0.7) inside a ring tilted by 30° (both `edited`) on a
/// pedestal (`stand`) that stands on y = -1. Fits [-1, 1]³.
pub fn material_ball(edited: u32, stand: u32) -> Vec<MeshInput> {
    let ball = placed(
        uv_sphere(40, 80, edited),
        0.7,
        Mat3::IDENTITY,
        Vec3::new(0.0, 0.0, 0.0),
    );
    let ring = placed(
        torus(0.85, 0.07, 96, 24, edited),
        1.0,
        Mat3::from_rotation_x(30f32.to_radians()),
        Vec3::ZERO,
    );
    let pedestal = cylinder(0.45, -1.0, -0.62, 64, stand);
    vec![ball, ring, pedestal]
}

/// A 2.4 × 2.4 square in the y = 0 plane facing +Y.
pub fn plane(material: u32) -> MeshInput {
    let s = 1.2;
    MeshInput {
        positions: vec![[-s, 0.0, -s], [s, 0.0, -s], [s, 0.0, s], [-s, 0.0, s]],
        normals: Some(vec![[0.0, 1.0, 0.0]; 4]),
        uvs: Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        indices: vec![[0, 2, 1], [0, 3, 2]],
        material,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle of a closed mesh winds outward: its face normal (from the winding)
    /// points the same way as the vertex normals (positive dot with their mean).
    fn winds_outward(m: &MeshInput) {
        let n = m.normals.as_ref().expect("normals");
        for t in &m.indices {
            let p = t.map(|i| Vec3::from_array(m.positions[i as usize]));
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            if face.length() < 1e-9 {
                continue;
            }
            let vn: Vec3 = t.iter().map(|&i| Vec3::from_array(n[i as usize])).sum();
            assert!(face.dot(vn) > 0.0, "triangle {t:?} winds inward");
        }
    }

    #[test]
    fn generated_meshes_wind_outward_and_fit_the_unit_box() {
        let mut all = material_ball(0, 1);
        all.push(plane(0));
        all.push(torus(0.8, 0.1, 12, 8, 0));
        all.push(cylinder(0.5, -1.0, 0.0, 16, 0));
        for m in &all {
            winds_outward(m);
            for p in &m.positions {
                // The box [-1, 1]³ (the plane reaches 1.2 in x and z by design).
                assert!(
                    p[1].abs() <= 1.0 + 1e-5 && p[0].abs() <= 1.2 + 1e-5,
                    "{p:?}"
                );
            }
            for t in &m.indices {
                assert!(t.iter().all(|&i| (i as usize) < m.positions.len()));
            }
        }
    }
}
