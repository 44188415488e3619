//! The scene's emissive triangles as the rasterizer's area lights (`struct AreaPolygon` of
//! `shaders/raster.wgsl`), with the two triangles of a quad merged into one polygon.
//!
//! Why merge: the main pass integrates every polygon in closed form per fragment (the LTC
//! integral and the vector form factor of `shaders/raster/ltc.wgsl`, one clipped edge each), and
//! a glTF quad light is two triangles: 2 × (3 edges + the horizon segment) become 4 + 1 edges,
//! and one facing test instead of two. The integral is linear in the polygon, so the merged quad
//! gives the same I_LTC and Ω⊥ as its two triangles (up to f32 rounding); the directions the
//! shader evaluates the near-constant lobes at (the form factor's ωc, the dielectric's half
//! vector) become the quad's instead of each half's.
//!
//! Merged: two triangles of the same emission that share an edge traversed in opposite
//! directions (one consistent winding: one emitting side), coplanar within 10⁻⁵ of the quad's
//! size, whose union is a convex quad (a plane then cuts its boundary at most twice, which the
//! shader's clip relies on). Everything else stays a triangle (`e3 = e2`: a zero-length fourth
//! edge, which adds nothing). Emissive textures are not applied (the material's emission).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use specula_scene::Scene;
use std::collections::HashMap;

/// One convex emissive polygon (`struct AreaPolygon`, 80 bytes): `p0`, `p0 + e1`, `p0 + e2`,
/// `p0 + e3` in boundary order (a triangle has `e3 = e2`); it emits toward −(e1 × e2).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AreaPolygon {
    pub p0: [f32; 3],
    /// World-space area (informative: the shader does not read it).
    pub area: f32,
    pub e1: [f32; 3],
    pub pad0: f32,
    pub e2: [f32; 3],
    pub pad1: f32,
    pub e3: [f32; 3],
    pub pad2: f32,
    pub emission: [f32; 3],
    pub pad3: f32,
}

/// An emissive triangle of the scene before merging.
#[derive(Clone, Copy, Debug)]
struct Tri {
    v: [Vec3; 3],
    emission: [f32; 3],
    /// (b − a) × (c − a): twice the area, along the side opposite to the emission.
    n: Vec3,
}

/// The scene's emitters as area polygons, quads merged (module doc).
pub fn pack_area_lights(scene: &Scene) -> Vec<AreaPolygon> {
    let tris: Vec<Tri> = scene
        .emitters
        .emitters
        .iter()
        .filter_map(|e| {
            let t = e.triangle as usize;
            let idx = scene.indices.get(t)?;
            let m = scene.materials.get(*scene.material_ids.get(t)? as usize)?;
            let v = idx.map(|i| Vec3::from_array(scene.positions[i as usize]));
            let n = (v[1] - v[0]).cross(v[2] - v[0]);
            (n.length() > 0.0 && n.is_finite()).then_some(Tri {
                v,
                emission: m.emission,
                n,
            })
        })
        .collect();
    merge_quads(&tris)
}

/// The exact bits of a position, so an edge is found again in a neighbour whether the mesh
/// shares its vertices by index or repeats them.
fn key(p: Vec3) -> [u32; 3] {
    p.to_array().map(f32::to_bits)
}

fn merge_quads(tris: &[Tri]) -> Vec<AreaPolygon> {
    // Directed edge (from, to) → (triangle, index of its `from` vertex).
    let mut edges: HashMap<([u32; 3], [u32; 3]), (usize, usize)> = HashMap::new();
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            edges
                .entry((key(t.v[k]), key(t.v[(k + 1) % 3])))
                .or_insert((i, k));
        }
    }
    let mut used = vec![false; tris.len()];
    let mut out = Vec::with_capacity(tris.len());
    for (i, t) in tris.iter().enumerate() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let mut quad = None;
        for k in 0..3 {
            let (x, y) = (t.v[k], t.v[(k + 1) % 3]);
            // The neighbour with the same winding runs the shared edge backwards.
            let Some(&(j, kj)) = edges.get(&(key(y), key(x))) else {
                continue;
            };
            if used[j] || tris[j].emission != t.emission {
                continue;
            }
            // Its vertex off the shared edge (kj is y's index there, kj + 1 is x's).
            let d = tris[j].v[(kj + 2) % 3];
            // Boundary order: t's vertices with d inserted between x and y.
            let q = [t.v[k], d, t.v[(k + 1) % 3], t.v[(k + 2) % 3]];
            if convex_coplanar(&q, t.n) {
                used[j] = true;
                quad = Some((q, 0.5 * (t.n.length() + tris[j].n.length())));
                break;
            }
        }
        out.push(match quad {
            // Start at y so that (p0, p0 + e1, p0 + e2) = (y, z, x) is t itself, with its
            // winding and a non-zero area for the shader's facing test: [x, d, y, z] →
            // [y, z, x, d].
            Some((q, area)) => polygon([q[2], q[3], q[0], q[1]], area, t.emission),
            None => polygon(
                [t.v[0], t.v[1], t.v[2], t.v[2]],
                0.5 * t.n.length(),
                t.emission,
            ),
        });
    }
    out
}

/// The four points lie in one plane (within 10⁻⁵ of the quad's extent) and turn the same way
/// as `n` at every corner (collinear corners allowed).
fn convex_coplanar(q: &[Vec3; 4], n: Vec3) -> bool {
    let nu = n.normalize();
    let extent = (0..4)
        .map(|k| (q[(k + 1) % 4] - q[k]).length())
        .sum::<f32>();
    if (q[1] - q[0]).dot(nu).abs() > 1e-5 * extent {
        return false;
    }
    (0..4).all(|k| {
        let (a, b, c) = (q[k], q[(k + 1) % 4], q[(k + 2) % 4]);
        (b - a).cross(c - b).dot(nu) >= -1e-6 * extent * extent
    })
}

fn polygon(v: [Vec3; 4], area: f32, emission: [f32; 3]) -> AreaPolygon {
    AreaPolygon {
        p0: v[0].to_array(),
        area,
        e1: (v[1] - v[0]).to_array(),
        e2: (v[2] - v[0]).to_array(),
        e3: (v[3] - v[0]).to_array(),
        emission,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3], emission: f32) -> Tri {
        let v = [a, b, c].map(Vec3::from_array);
        Tri {
            v,
            emission: [emission; 3],
            n: (v[1] - v[0]).cross(v[2] - v[0]),
        }
    }

    fn vertices(p: &AreaPolygon) -> [Vec3; 4] {
        let p0 = Vec3::from_array(p.p0);
        [Vec3::ZERO, p.e1.into(), p.e2.into(), p.e3.into()].map(|e: Vec3| p0 + e)
    }

    #[test]
    fn layout_matches_wgsl() {
        assert_eq!(size_of::<AreaPolygon>(), 80);
        assert_eq!(offset_of!(AreaPolygon, e3), 48);
        assert_eq!(offset_of!(AreaPolygon, emission), 64);
    }

    /// A glTF quad (0, 1, 2), (0, 2, 3) becomes one polygon of its four corners in boundary
    /// order with the first triangle's winding and the summed area, in either triangle order.
    #[test]
    fn a_quad_of_two_triangles_is_one_polygon() {
        let (a, b, c, d) = (
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
        );
        for tris in [
            [tri(a, b, c, 5.0), tri(a, c, d, 5.0)],
            [tri(a, c, d, 5.0), tri(a, b, c, 5.0)],
        ] {
            let out = merge_quads(&tris);
            assert_eq!(out.len(), 1);
            let p = out[0];
            assert!((p.area - 1.0).abs() < 1e-6);
            let v = vertices(&p);
            let n = (v[1] - v[0]).cross(v[2] - v[0]);
            assert!(
                n.normalize().dot(tris[0].n.normalize()) > 0.999,
                "winding kept"
            );
            // The four corners, each once, and every boundary edge a side of the square.
            for corner in [a, b, c, d].map(Vec3::from_array) {
                assert_eq!(v.iter().filter(|&&x| x == corner).count(), 1);
            }
            for k in 0..4 {
                assert!(((v[(k + 1) % 4] - v[k]).length() - 1.0).abs() < 1e-6);
            }
        }
    }

    /// Not merged: a different emission, opposite windings (two emitting sides), a fold
    /// (not coplanar), a non-convex union; a lone triangle repeats its last vertex.
    #[test]
    fn only_coplanar_convex_same_emission_pairs_merge() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0]);
        let cases = [
            [tri(a, b, c, 5.0), tri(a, c, [0.0, 0.0, 1.0], 4.0)],
            [tri(a, b, c, 5.0), tri(a, [0.0, 0.0, 1.0], c, 5.0)],
            [tri(a, b, c, 5.0), tri(a, c, [0.0, 0.5, 1.0], 5.0)],
            // Same winding and plane, but the corner at a is reflex.
            [tri(a, b, c, 5.0), tri(a, c, [-1.0, 0.0, -0.5], 5.0)],
        ];
        for tris in cases {
            let out = merge_quads(&tris);
            assert_eq!(out.len(), 2, "{tris:?}");
            for p in &out {
                assert_eq!(p.e3, p.e2);
            }
        }
    }
}
