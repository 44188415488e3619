//! The [`Scene`] both renderers read, and the [`SceneBuilder`] that assembles it (used by the
//! glTF loader, the synthetic generators and tests).
//!
//! ## GPU byte budget per triangle
//! Everything the GPU needs to trace and shade geometry, for an indexed mesh with V vertices and
//! T triangles (a closed or grid-like mesh has V ≈ T/2):
//!
//! | array               | bytes        | ≈ per triangle (V = T/2) |
//! |---------------------|--------------|--------------------------|
//! | positions `[f32;3]` | 12 V         | 6                        |
//! | normals `[f32;3]`   | 12 V         | 6                        |
//! | uvs `[f32;2]`       | 8 V          | 4                        |
//! | tangents `[f32;4]`  | 16 V, only with normal maps | (8)       |
//! | indices `[u32;3]`   | 12 T         | 12                       |
//! | material id `u32`   | 4 T          | 4                        |
//! | BVH nodes (32 B)    | 32 × nodes   | 32 (≈ 1 node per triangle: the SAH costs below give leaves of ~2) |
//!
//! so ≈ 64 B per triangle (≈ 72 with tangents), under the 100-byte target; measured 64.1 B on
//! the 1M-triangle grid and 64.7 B on the showcase. A triangle soup (V = 3T, no shared
//! vertices) costs ≈ 144 B per triangle: weld vertices before export.
//! Emitters (16 + 8 B per emissive triangle), materials, textures and the environment are
//! counted separately by [`Scene::gpu_bytes`]. Arrays are tightly packed: in WGSL read
//! positions and normals as `array<f32>` with index `3 i` (an `array<vec3<f32>>` has a 16-byte
//! stride).

use crate::bvh::{Bvh, BvhStats, Hit};
use crate::camera::Camera;
use crate::emitter::Emitters;
use crate::environment::{Environment, luminance};
use crate::geometry::{area_vector, generate_normals, generate_tangents, triangle_area};
use crate::light::PunctualLight;
use crate::material::SceneMaterial;
use crate::texture::Texture;
use glam::Vec3;
use std::time::Duration;

/// Largest accepted triangle count (after instancing).
pub const MAX_TRIANGLES: u64 = 1 << 25;
/// Largest accepted vertex count (after instancing).
pub const MAX_VERTICES: u64 = 1 << 26;

/// What the loader did besides loading: dropped or skipped input, clamped values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadReport {
    /// Human-readable notes (skipped primitives, clamped material values, …).
    pub warnings: Vec<String>,
    /// Zero-area triangles (repeated index or collinear vertices) that were dropped.
    pub degenerate_triangles: usize,
    /// Point and line primitives that were skipped.
    pub skipped_primitives: usize,
    /// Time to read and convert the files (excluding the BVH build).
    pub load_time: Duration,
}

/// Bytes the scene occupies on the GPU, per array (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpuBytes {
    pub positions: u64,
    pub normals: u64,
    pub uvs: u64,
    pub tangents: u64,
    pub indices: u64,
    pub material_ids: u64,
    pub bvh_nodes: u64,
    pub emitters: u64,
    pub materials: u64,
    pub textures: u64,
    pub environment: u64,
}

impl GpuBytes {
    /// Geometry + BVH: the part that scales with the triangle count.
    pub fn geometry(&self) -> u64 {
        self.positions
            + self.normals
            + self.uvs
            + self.tangents
            + self.indices
            + self.material_ids
            + self.bvh_nodes
    }

    /// Everything.
    pub fn total(&self) -> u64 {
        self.geometry() + self.emitters + self.materials + self.textures + self.environment
    }
}

/// A loaded scene: flat arrays in BVH leaf order, ready for both renderers.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// File name or generator name.
    pub name: String,
    /// World-space vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// World-space unit shading normals (generated when the file has none).
    pub normals: Vec<[f32; 3]>,
    /// TEXCOORD_0 (zeros when the file has none).
    pub uvs: Vec<[f32; 2]>,
    /// TEXCOORD_1, per vertex; empty unless some mesh has it (zeros for meshes without it).
    /// `SceneMaterial::*_uv.tex_coord` says which set each texture samples.
    pub uvs1: Vec<[f32; 2]>,
    /// Linear RGBA vertex colour (glTF `COLOR_0`, multiplies the base colour factor and
    /// texture); empty unless some mesh has it (opaque white for meshes without it).
    pub colors: Vec<[f32; 4]>,
    /// World-space tangents with handedness in `w`; empty unless a material has a normal map.
    pub tangents: Vec<[f32; 4]>,
    /// Triangles, counter-clockwise seen from the front, in BVH leaf order.
    pub indices: Vec<[u32; 3]>,
    /// Per-triangle index into `materials`.
    pub material_ids: Vec<u32>,
    pub materials: Vec<SceneMaterial>,
    pub textures: Vec<Texture>,
    pub emitters: Emitters,
    pub lights: Vec<PunctualLight>,
    pub camera: Camera,
    pub environment: Environment,
    pub bvh: Bvh,
    pub report: LoadReport,
}

struct MeshRange {
    first_vertex: usize,
    end_vertex: usize,
    first_triangle: usize,
    end_triangle: usize,
}

/// Collects meshes, materials and the rest, then builds normals, tangents, the BVH and the
/// emitter table in [`SceneBuilder::build`].
pub struct SceneBuilder {
    pub name: String,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    uvs1: Vec<[f32; 2]>,
    colors: Vec<[f32; 4]>,
    tangents: Vec<[f32; 4]>,
    tangent_missing: Vec<MeshRange>,
    any_tangents: bool,
    indices: Vec<[u32; 3]>,
    material_ids: Vec<u32>,
    pub materials: Vec<SceneMaterial>,
    pub textures: Vec<Texture>,
    pub lights: Vec<PunctualLight>,
    pub camera: Option<Camera>,
    pub environment: Environment,
    pub report: LoadReport,
}

/// A mesh handed to [`SceneBuilder::add_mesh`], already in world space.
#[derive(Clone, Debug, Default)]
pub struct MeshInput {
    pub positions: Vec<[f32; 3]>,
    pub normals: Option<Vec<[f32; 3]>>,
    pub uvs: Option<Vec<[f32; 2]>>,
    /// TEXCOORD_1.
    pub uvs1: Option<Vec<[f32; 2]>>,
    /// Linear RGBA vertex colours (COLOR_0; RGB inputs get alpha 1).
    pub colors: Option<Vec<[f32; 4]>>,
    pub tangents: Option<Vec<[f32; 4]>>,
    pub indices: Vec<[u32; 3]>,
    pub material: u32,
}

impl SceneBuilder {
    /// An empty scene with a black environment.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            positions: Vec::new(),
            normals: Vec::new(),
            uvs: Vec::new(),
            uvs1: Vec::new(),
            colors: Vec::new(),
            tangents: Vec::new(),
            tangent_missing: Vec::new(),
            any_tangents: false,
            indices: Vec::new(),
            material_ids: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
            lights: Vec::new(),
            camera: None,
            environment: Environment::black(),
            report: LoadReport::default(),
        }
    }

    /// Adds a material; returns its id.
    pub fn add_material(&mut self, m: SceneMaterial) -> u32 {
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }

    /// Triangles so far.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Adds a world-space mesh. Checks every index and position; drops zero-area triangles
    /// (counted in the report); generates missing normals (area-weighted). Tangents are kept when
    /// given and generated at [`Self::build`] when the material has a normal map. The error
    /// message names the offending vertex or triangle.
    pub fn add_mesh(&mut self, mesh: MeshInput) -> Result<(), String> {
        let nv = mesh.positions.len();
        if (self.positions.len() + nv) as u64 > MAX_VERTICES {
            return Err(format!("the scene exceeds {MAX_VERTICES} vertices"));
        }
        if (self.indices.len() + mesh.indices.len()) as u64 > MAX_TRIANGLES {
            return Err(format!("the scene exceeds {MAX_TRIANGLES} triangles"));
        }
        if mesh.material as usize >= self.materials.len() {
            return Err(format!(
                "material id {} out of range ({} materials)",
                mesh.material,
                self.materials.len()
            ));
        }
        if let Some((i, p)) = mesh
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|c| !c.is_finite()))
        {
            return Err(format!(
                "vertex {i} has a non-finite position ({}, {}, {})",
                p[0], p[1], p[2]
            ));
        }
        let check_len = |what: &str, len: usize| {
            if len == nv {
                Ok(())
            } else {
                Err(format!("{what} has {len} entries but POSITION has {nv}"))
            }
        };
        if let Some(n) = &mesh.normals {
            check_len("NORMAL", n.len())?;
        }
        if let Some(u) = &mesh.uvs {
            check_len("TEXCOORD_0", u.len())?;
        }
        if let Some(t) = &mesh.tangents {
            check_len("TANGENT", t.len())?;
        }
        if let Some(u) = &mesh.uvs1 {
            check_len("TEXCOORD_1", u.len())?;
        }
        if let Some(c) = &mesh.colors {
            check_len("COLOR_0", c.len())?;
        }
        let mut tris = Vec::with_capacity(mesh.indices.len());
        for (t, tri) in mesh.indices.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| i as usize >= nv) {
                return Err(format!(
                    "triangle {t} uses vertex index {bad}, but there are only {nv} vertices"
                ));
            }
            let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
            let n = area_vector(a, b, c);
            if n == [0.0; 3] {
                self.report.degenerate_triangles += 1;
                continue;
            }
            tris.push(*tri);
        }
        let base = self.positions.len() as u32;
        let normals = match mesh.normals {
            Some(n) => n
                .into_iter()
                .map(|n| {
                    let v = Vec3::from_array(n);
                    if v.is_finite() {
                        v.try_normalize().unwrap_or(Vec3::Z).to_array()
                    } else {
                        [0.0, 0.0, 1.0]
                    }
                })
                .collect(),
            None => generate_normals(&mesh.positions, &tris),
        };
        let range = MeshRange {
            first_vertex: self.positions.len(),
            end_vertex: self.positions.len() + nv,
            first_triangle: self.indices.len(),
            end_triangle: self.indices.len() + tris.len(),
        };
        self.positions.extend_from_slice(&mesh.positions);
        self.normals.extend(normals);
        match mesh.uvs {
            Some(u) => self.uvs.extend(u.into_iter().map(|u| {
                if u[0].is_finite() && u[1].is_finite() {
                    u
                } else {
                    [0.0; 2]
                }
            })),
            None => self.uvs.resize(self.positions.len(), [0.0; 2]),
        }
        let finite_or = |v: &mut [f32], d: f32| {
            if v.iter().any(|x| !x.is_finite()) {
                v.fill(d);
            }
        };
        match mesh.uvs1 {
            Some(mut u) => {
                self.uvs1.resize(range.first_vertex, [0.0; 2]);
                u.iter_mut().for_each(|u| finite_or(u, 0.0));
                self.uvs1.extend(u);
            }
            None if !self.uvs1.is_empty() => self.uvs1.resize(range.end_vertex, [0.0; 2]),
            None => {}
        }
        match mesh.colors {
            Some(mut c) => {
                self.colors.resize(range.first_vertex, [1.0; 4]);
                c.iter_mut().for_each(|c| {
                    finite_or(c, 1.0);
                    c.iter_mut().for_each(|x| *x = x.clamp(0.0, 1.0));
                });
                self.colors.extend(c);
            }
            None if !self.colors.is_empty() => self.colors.resize(range.end_vertex, [1.0; 4]),
            None => {}
        }
        let needs = self.materials[mesh.material as usize]
            .normal_texture
            .is_some();
        match mesh.tangents {
            Some(t) => {
                if !self.any_tangents {
                    self.tangents.resize(range.first_vertex, [0.0; 4]);
                    self.any_tangents = true;
                }
                self.tangents.extend(t);
            }
            None => {
                if needs && !self.any_tangents {
                    self.tangents.resize(range.first_vertex, [0.0; 4]);
                    self.any_tangents = true;
                }
                if self.any_tangents {
                    self.tangents.resize(range.end_vertex, [0.0; 4]);
                }
                self.tangent_missing.push(range);
            }
        }
        self.indices
            .extend(tris.iter().map(|t| t.map(|i| i + base)));
        self.material_ids.resize(self.indices.len(), mesh.material);
        Ok(())
    }

    /// Builds the BVH (reordering triangles to leaf order), the tangents, the emitter table and,
    /// if none was set, the framing camera.
    pub fn build(mut self) -> Scene {
        if self.any_tangents {
            self.tangents.resize(self.positions.len(), [0.0; 4]);
            for r in std::mem::take(&mut self.tangent_missing) {
                let v0 = r.first_vertex as u32;
                let local: Vec<[u32; 3]> = self.indices[r.first_triangle..r.end_triangle]
                    .iter()
                    .map(|t| t.map(|i| i - v0))
                    .collect();
                let vs = r.first_vertex..r.end_vertex;
                let t = generate_tangents(
                    &self.positions[vs.clone()],
                    &self.normals[vs.clone()],
                    &self.uvs[vs.clone()],
                    &local,
                );
                self.tangents[vs].copy_from_slice(&t);
            }
        } else {
            self.tangents = Vec::new();
        }
        let (bvh, order) = Bvh::build(&self.positions, &self.indices);
        let indices: Vec<[u32; 3]> = order.iter().map(|&i| self.indices[i as usize]).collect();
        let material_ids: Vec<u32> = order
            .iter()
            .map(|&i| self.material_ids[i as usize])
            .collect();
        drop(order);
        let mean_tex: Vec<Option<[f32; 3]>> = self
            .materials
            .iter()
            .map(|m| {
                m.emissive_texture
                    .and_then(|t| self.textures.get(t as usize))
                    .map(Texture::mean_linear_rgb)
            })
            .collect();
        let mut items = Vec::new();
        for (t, (tri, &m)) in indices.iter().zip(&material_ids).enumerate() {
            let mat = &self.materials[m as usize];
            if !mat.is_emissive() {
                continue;
            }
            let mut e = mat.emission;
            if let Some(mean) = mean_tex[m as usize] {
                e = [e[0] * mean[0], e[1] * mean[1], e[2] * mean[2]];
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            let area = triangle_area(a, b, c);
            items.push((t as u32, area, std::f32::consts::PI * area * luminance(e)));
        }
        let emitters = Emitters::new(items);
        let camera = self.camera.unwrap_or_else(|| {
            let (lo, hi) = bounds(&self.positions);
            Camera::framing(lo, hi)
        });
        Scene {
            name: self.name,
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            uvs1: self.uvs1,
            colors: self.colors,
            tangents: self.tangents,
            indices,
            material_ids,
            materials: self.materials,
            textures: self.textures,
            emitters,
            lights: self.lights,
            camera,
            environment: self.environment,
            bvh,
            report: self.report,
        }
    }
}

/// Bounds of a point set (min > max when empty).
pub fn bounds(positions: &[[f32; 3]]) -> (Vec3, Vec3) {
    positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(-f32::MAX)),
        |(lo, hi), p| {
            let p = Vec3::from_array(*p);
            (lo.min(p), hi.max(p))
        },
    )
}

impl Scene {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// World bounds of the geometry (min > max when empty).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        bounds(&self.positions)
    }

    /// BVH build figures.
    pub fn bvh_stats(&self) -> BvhStats {
        self.bvh.stats
    }

    /// Closest hit of the ray `o + t d` with `0 < t < t_max`.
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<Hit> {
        self.bvh
            .intersect(&self.positions, &self.indices, o, d, t_max)
    }

    /// Bytes on the GPU per array (see the module docs for the per-triangle budget).
    pub fn gpu_bytes(&self) -> GpuBytes {
        let n = |len: usize, size: usize| (len * size) as u64;
        GpuBytes {
            positions: n(self.positions.len(), 12),
            normals: n(self.normals.len(), 12),
            uvs: n(self.uvs.len(), 8),
            tangents: n(self.tangents.len(), 16),
            indices: n(self.indices.len(), 12),
            material_ids: n(self.material_ids.len(), 4),
            bvh_nodes: n(
                self.bvh.nodes.len(),
                std::mem::size_of::<crate::bvh::BvhNode>(),
            ),
            emitters: n(self.emitters.emitters.len(), 16) + n(self.emitters.alias.len(), 8),
            materials: n(
                self.materials.len(),
                std::mem::size_of::<crate::material::GpuMaterialTextures>(),
            ),
            textures: self.textures.iter().map(Texture::gpu_bytes).sum(),
            environment: self.environment.gpu_bytes(),
        }
    }

    /// The per-material GPU records (texture ids + factors), in material id order.
    pub fn gpu_material_textures(&self) -> Vec<crate::material::GpuMaterialTextures> {
        self.materials
            .iter()
            .map(SceneMaterial::gpu_textures)
            .collect()
    }

    /// Geometry + BVH GPU bytes per triangle (0 for an empty scene).
    pub fn gpu_bytes_per_triangle(&self) -> f64 {
        let t = self.indices.len();
        if t == 0 {
            0.0
        } else {
            self.gpu_bytes().geometry() as f64 / t as f64
        }
    }

    /// A height-field grid of exactly `n_triangles` triangles (a rippled 2 × 2 sheet, shared
    /// vertices, one grey diffuse material), for memory and BVH tests and benchmarks.
    pub fn synthetic_grid(n_triangles: usize) -> Result<Scene, String> {
        let n = n_triangles as u64;
        if n > MAX_TRIANGLES {
            return Err(format!(
                "synthetic grid: {n} triangles exceeds the limit of {MAX_TRIANGLES}"
            ));
        }
        let quads = n_triangles.div_ceil(2).max(1);
        let w = (quads as f64).sqrt().ceil() as usize;
        let h = quads.div_ceil(w);
        let mut positions = Vec::with_capacity((w + 1) * (h + 1));
        for j in 0..=h {
            for i in 0..=w {
                let (x, z) = (
                    2.0 * i as f32 / w as f32 - 1.0,
                    2.0 * j as f32 / h as f32 - 1.0,
                );
                let y = 0.05 * ((7.0 * x).sin() + (5.0 * z).cos());
                positions.push([x, y, z]);
            }
        }
        let mut indices = Vec::with_capacity(n_triangles);
        'grid: for j in 0..h {
            for i in 0..w {
                let v = (j * (w + 1) + i) as u32;
                let row = (w + 1) as u32;
                for tri in [[v, v + row, v + 1], [v + 1, v + row, v + row + 1]] {
                    if indices.len() == n_triangles {
                        break 'grid;
                    }
                    indices.push(tri);
                }
            }
        }
        let mut b = SceneBuilder::new(format!("synthetic grid ({n_triangles} triangles)"));
        let m = b.add_material(SceneMaterial::default_material());
        b.add_mesh(MeshInput {
            positions,
            indices,
            material: m,
            ..Default::default()
        })?;
        b.environment = Environment::constant([1.0; 3]);
        Ok(b.build())
    }
}
