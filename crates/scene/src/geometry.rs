//! Vertex attribute generation.
//!
//! - Normals (when a primitive has none): area-weighted — each triangle adds its unnormalized
//!   geometric normal `(p1 − p0) × (p2 − p0)`, whose length is twice its area, to its three
//!   vertices (Max 1999 compares weightings; area weighting is the glTF-viewer norm). Shared
//!   vertices get smooth normals, unshared ones flat normals.
//! - Tangents (when a material has a normal map and the primitive has none): per-triangle UV
//!   derivatives accumulated per vertex, Gram–Schmidt-orthogonalized against the normal, the sign
//!   in `w` giving the bitangent `w · (n × t)` (Lengyel 2001, "Computing Tangent Space Basis
//!   Vectors for an Arbitrary Mesh"). The bitangent points *up the image*, along −∂p/∂v: glTF
//!   normal maps have +Y up (glTF 2.0 §3.9.3) while glTF's v runs down the image (UV (0, 0) is
//!   the top left), so Lengyel's +∂p/∂v, written for v up, is negated (the flip the Khronos
//!   NormalTangentTest model shows, glTF-Sample-Models issue 174; B = n × t for an unmirrored
//!   mapping, as the Khronos sample viewer's generated frame). This is not MikkTSpace: normal maps baked against
//!   MikkTSpace can differ slightly across UV seams. Without UVs the tangent is any unit vector
//!   orthogonal to the normal (Duff et al. 2017).

use glam::{Vec2, Vec3};

/// Twice the area vector of a triangle, in f64 so that a zero result really means degenerate.
pub fn area_vector(p0: [f32; 3], p1: [f32; 3], p2: [f32; 3]) -> [f64; 3] {
    let a = [0, 1, 2].map(|k| f64::from(p1[k]) - f64::from(p0[k]));
    let b = [0, 1, 2].map(|k| f64::from(p2[k]) - f64::from(p0[k]));
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Triangle area.
pub fn triangle_area(p0: [f32; 3], p1: [f32; 3], p2: [f32; 3]) -> f32 {
    let c = area_vector(p0, p1, p2);
    (0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()) as f32
}

/// Area-weighted vertex normals for `positions` (triangles `indices` index into it). A vertex
/// no triangle touches gets +Z.
pub fn generate_normals(positions: &[[f32; 3]], indices: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut acc = vec![[0.0f64; 3]; positions.len()];
    for tri in indices {
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        let n = area_vector(a, b, c);
        for &i in tri {
            for k in 0..3 {
                acc[i as usize][k] += n[k];
            }
        }
    }
    acc.iter()
        .map(|n| {
            let v = Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32);
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len > 0.0 && len.is_finite() {
                [
                    (n[0] / len) as f32,
                    (n[1] / len) as f32,
                    (n[2] / len) as f32,
                ]
            } else {
                v.try_normalize().unwrap_or(Vec3::Z).to_array()
            }
        })
        .collect()
}

/// Per-vertex tangents `[tx, ty, tz, w]` from UVs (Lengyel 2001); see the module docs.
pub fn generate_tangents(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    uvs: &[[f32; 2]],
    indices: &[[u32; 3]],
) -> Vec<[f32; 4]> {
    let n = positions.len();
    let mut tan = vec![Vec3::ZERO; n];
    let mut bit = vec![Vec3::ZERO; n];
    if uvs.len() == n {
        for tri in indices {
            let [i0, i1, i2] = tri.map(|i| i as usize);
            let [p0, p1, p2] = [i0, i1, i2].map(|i| Vec3::from_array(positions[i]));
            let [w0, w1, w2] = [i0, i1, i2].map(|i| Vec2::from_array(uvs[i]));
            let (e1, e2) = (p1 - p0, p2 - p0);
            let (d1, d2) = (w1 - w0, w2 - w0);
            let det = d1.x * d2.y - d2.x * d1.y;
            if det == 0.0 || !det.is_finite() {
                continue;
            }
            let r = 1.0 / det;
            let t = (e1 * d2.y - e2 * d1.y) * r;
            let b = (e2 * d1.x - e1 * d2.x) * r;
            if !(t.is_finite() && b.is_finite()) {
                continue;
            }
            for i in [i0, i1, i2] {
                tan[i] += t;
                bit[i] += b;
            }
        }
    }
    (0..n)
        .map(|i| {
            let nrm = Vec3::from_array(normals[i]);
            let t = (tan[i] - nrm * nrm.dot(tan[i]))
                .try_normalize()
                .unwrap_or_else(|| nrm.any_orthonormal_vector());
            // B must follow −∂p/∂v (up the image; see the module doc).
            let w = if nrm.cross(t).dot(bit[i]) > 0.0 {
                -1.0
            } else {
                1.0
            };
            [t.x, t.y, t.z, w]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_are_area_weighted() {
        // Two triangles sharing vertex 0: a big one in the XY plane (normal +Z) and a small one
        // in the XZ plane (normal +Y, area 1/100 of the big one).
        let p = [
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ];
        let n = generate_normals(&p, &[[0, 1, 2], [0, 3, 4]]);
        let expect = Vec3::new(0.0, 1.0, 100.0).normalize();
        assert!(
            (Vec3::from_array(n[0]) - expect).length() < 1e-6,
            "{:?}",
            n[0]
        );
        assert_eq!(n[2], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn tangents_follow_u() {
        let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        let n = [[0.0, 0.0, 1.0]; 3];
        // An image laid the usual way (v down the image, along −Y): B = n × t = +Y, up.
        let uv = [[0.0, 1.0], [1.0, 1.0], [0.0, 0.0]];
        let t = generate_tangents(&p, &n, &uv, &[[0, 1, 2]]);
        assert_eq!(t[0], [1.0, 0.0, 0.0, 1.0]);
        // v up the geometry (the image upside down): the bitangent −∂p/∂v is −Y, w = −1.
        let t = generate_tangents(&p, &n, &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], &[[0, 1, 2]]);
        assert_eq!(
            t[1],
            [1.0, 0.0, 0.0, -1.0],
            "mirrored V gives a negative handedness"
        );
    }
}
