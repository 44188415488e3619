//! Meshes generated in code (tests, the editor's preview): the one UV sphere.

use crate::scene::MeshInput;
use glam::Vec3;
use std::f32::consts::{PI, TAU};

/// A UV sphere of `radius` around `center`: (`rings` + 1) × (`segments` + 1) shared vertices
/// at θ = π i / rings from +Y and φ = 2π j / segments, n = (sin θ cos φ, cos θ, −sin θ sin φ),
/// with exact normals; two triangles per cell wound outward, minus the degenerate triangle of
/// each cell in the first and last ring (the poles): `2 · rings · segments − 2 · segments`
/// triangles.
pub fn uv_sphere(center: Vec3, radius: f32, rings: u32, segments: u32, material: u32) -> MeshInput {
    let (rings, segments) = (rings.max(1), segments.max(1));
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..=rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = TAU * j as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            positions.push((center + radius * n).to_array());
            normals.push(n.to_array());
        }
    }
    let indices = grid_indices(rings, segments, true);
    MeshInput {
        positions,
        normals: Some(normals),
        indices,
        material,
        ..Default::default()
    }
}

/// Two triangles per cell of a (`rows` + 1) × (`cols` + 1) vertex grid, wound outward for the
/// sphere and torus parametrisations; `poles` drops the degenerate triangle of each cell in
/// the first and last row (a UV sphere's poles).
pub fn grid_indices(rows: u32, cols: u32, poles: bool) -> Vec<[u32; 3]> {
    let row = cols + 1;
    let mut indices = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let a = r * row + c;
            let b = a + row;
            if !(poles && r == 0) {
                indices.push([a, b, a + 1]);
            }
            if !(poles && r == rows - 1) {
                indices.push([a + 1, b, b + 1]);
            }
        }
    }
    indices
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_closed_outward_and_on_its_radius() {
        let c = Vec3::new(1.0, -2.0, 0.5);
        let m = uv_sphere(c, 2.0, 6, 8, 3);
        assert_eq!(m.indices.len(), 2 * 6 * 8 - 2 * 8);
        assert_eq!(m.material, 3);
        for p in &m.positions {
            let r = (Vec3::from_array(*p) - c).length();
            assert!((r - 2.0).abs() < 1e-5, "{r}");
        }
        // Every triangle's winding normal points away from the centre (outward), and the
        // signed volume Σ (p0 · (p1 × p2)) / 6 about the centre is close to 4/3 π r³ from below
        // (an inscribed polyhedron: 6 × 8 cells lose ≈ 30 %, so only > 0.5 × is asserted).
        let mut volume = 0.0;
        for t in &m.indices {
            let [a, b, d] = t.map(|i| Vec3::from_array(m.positions[i as usize]) - c);
            let n = (b - a).cross(d - a);
            assert!(n.dot(a + b + d) > 0.0, "{t:?} wound inward");
            volume += a.dot(b.cross(d)) / 6.0;
        }
        let sphere = 4.0 / 3.0 * PI * 8.0;
        assert!(
            volume < sphere && volume > 0.5 * sphere,
            "{volume} vs {sphere}"
        );
    }
}
