//! Writes the bundled scenes into `assets/` (or the directory given as the first argument):
//!
//! - `showcase.gltf` + `showcase.bin`: one UV sphere per BSDF model (diffuse, oren_nayar, gold
//!   conductor, glass dielectric, plastic; each with `extras.brdf` and a glTF metallic–roughness
//!   fallback for other viewers) on a ground plane, an emissive quad area light, a camera, and
//!   root `extras.environment = "sky.hdr"`;
//! - `sky.hdr`: a 128 × 64 procedural sky (zenith-to-horizon gradient, dim ground, a small sun);
//! - `furnace.gltf`: a single Lambert sphere of albedo 1 with its buffer in a `data:` URI, no
//!   light, a camera, and `extras.environment = [1, 1, 1]` (the white furnace);
//! - `studio.hdr`: a 256 × 128 neutral studio (grey room, soft key, fill and rim lights), the
//!   environment a scene with no light and no environment is rendered under;
//! - `cornell.gltf` + `cornell.bin`: the classic Cornell box (2 × 2 × 2, open at +Z), a ceiling
//!   area light, diffuse white/red/green walls, a rough copper sphere (conductor, GGX α 0.1) and
//!   a rough glass sphere (dielectric, GGX α 0.1), every vertex in world space (no node
//!   transforms), so `bench/mitsuba_compare.py` hands Mitsuba the very same triangles.
//!
//! Run: `cargo run -p specula-scene --example make_default_scene --release`. The output is
//! deterministic, so re-running it reproduces the committed files byte for byte.

use serde_json::{Value, json};
use std::f32::consts::PI;
use std::path::{Path, PathBuf};

/// Accumulates the binary buffer, buffer views and accessors of one glTF file.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

impl Bin {
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while self.data.len() % 4 != 0 {
            self.data.push(0);
        }
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        self.views.push(
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}),
        );
        self.views.len() - 1
    }

    fn floats<const N: usize>(&mut self, v: &[[f32; N]], with_bounds: bool) -> usize {
        let bytes: Vec<u8> = v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, ARRAY_BUFFER);
        let kind = ["SCALAR", "VEC2", "VEC3", "VEC4"][N - 1];
        let mut acc =
            json!({"bufferView": view, "componentType": FLOAT, "count": v.len(), "type": kind});
        if with_bounds {
            let lo: Vec<f32> = (0..N)
                .map(|k| v.iter().map(|p| p[k]).fold(f32::MAX, f32::min))
                .collect();
            let hi: Vec<f32> = (0..N)
                .map(|k| v.iter().map(|p| p[k]).fold(-f32::MAX, f32::max))
                .collect();
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn indices(&mut self, tris: &[[u32; 3]], wide: bool) -> usize {
        let bytes: Vec<u8> = if wide {
            tris.iter()
                .flatten()
                .flat_map(|i| i.to_le_bytes())
                .collect()
        } else {
            tris.iter()
                .flatten()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect()
        };
        let view = self.view(&bytes, ELEMENT_ARRAY_BUFFER);
        let ct = if wide { UNSIGNED_INT } else { UNSIGNED_SHORT };
        self.accessors.push(json!({"bufferView": view, "componentType": ct, "count": tris.len() * 3, "type": "SCALAR"}));
        self.accessors.len() - 1
    }

    /// Adds a mesh's arrays; returns the primitive attributes and indices accessor.
    fn mesh(&mut self, m: &Mesh, wide: bool) -> (Value, usize) {
        let p = self.floats(&m.positions, true);
        let n = self.floats(&m.normals, false);
        let t = self.floats(&m.uvs, false);
        let i = self.indices(&m.tris, wide);
        (json!({"POSITION": p, "NORMAL": n, "TEXCOORD_0": t}), i)
    }
}

struct Mesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    tris: Vec<[u32; 3]>,
}

/// Unit UV sphere, counter-clockwise seen from outside; the zero-area triangles at the poles
/// are left out.
fn uv_sphere(segments: u32, rings: u32) -> Mesh {
    let (mut positions, mut normals, mut uvs, mut tris) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in 0..=rings {
        let theta = PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = 2.0 * PI * s as f32 / segments as f32;
            let p = [
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ];
            positions.push(p);
            normals.push(p);
            uvs.push([s as f32 / segments as f32, r as f32 / rings as f32]);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let (b, c, d) = (a + row, a + 1, a + row + 1);
            if r != 0 {
                tris.push([a, b, c]);
            }
            if r != rings - 1 {
                tris.push([c, b, d]);
            }
        }
    }
    Mesh {
        positions,
        normals,
        uvs,
        tris,
    }
}

/// The square [−1, 1]² in the XZ plane, facing +Y.
fn quad() -> Mesh {
    Mesh {
        positions: vec![
            [-1.0, 0.0, -1.0],
            [-1.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 0.0, -1.0],
        ],
        normals: vec![[0.0, 1.0, 0.0]; 4],
        uvs: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],
        tris: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn material(name: &str, base: [f32; 3], metallic: f32, roughness: f32, brdf: Value) -> Value {
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [base[0], base[1], base[2], 1.0],
            "metallicFactor": metallic,
            "roughnessFactor": roughness
        },
        "extras": {"brdf": brdf}
    })
}

/// Camera node at `eye` looking at `target` (rotation about X only: eye and target share x).
fn camera_node(eye: [f32; 3], target: [f32; 3]) -> Value {
    let pitch = (target[1] - eye[1]).atan2(eye[2] - target[2]);
    let (s, c) = (0.5 * pitch).sin_cos();
    json!({"name": "camera", "camera": 0, "translation": eye, "rotation": [s, 0.0, 0.0, c]})
}

fn sky(d: [f32; 3]) -> [f32; 3] {
    let sun = {
        let s = [0.45f32, 0.6, 0.66];
        let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        [s[0] / n, s[1] / n, s[2] / n]
    };
    let cos_sun = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
    let sun_radiance = if cos_sun > (4.0f32).to_radians().cos() {
        150.0
    } else {
        0.0
    };
    let base = if d[1] >= 0.0 {
        let t = d[1].sqrt();
        let horizon = [1.0, 0.95, 0.9];
        let zenith = [0.25, 0.45, 0.95];
        [0, 1, 2].map(|k| horizon[k] * (1.0 - t) + zenith[k] * t)
    } else {
        [0.25, 0.22, 0.2]
    };
    [0, 1, 2].map(|k| base[k] + sun_radiance * [1.0, 0.95, 0.85][k])
}

fn write_sky(path: &Path) {
    write_hdr(path, 128, 64, sky);
}

/// Soft-edged disc light: 1 inside `radius_deg` of `centre`, 0 beyond `radius_deg + soft_deg`.
fn soft_disc(d: [f32; 3], centre: [f32; 3], radius_deg: f32, soft_deg: f32) -> f32 {
    let n = (centre[0] * centre[0] + centre[1] * centre[1] + centre[2] * centre[2]).sqrt();
    let c = (d[0] * centre[0] + d[1] * centre[1] + d[2] * centre[2]) / n;
    let angle = c.clamp(-1.0, 1.0).acos().to_degrees();
    let t = ((angle - radius_deg) / soft_deg).clamp(0.0, 1.0);
    1.0 - t * t * (3.0 - 2.0 * t)
}

/// The neutral studio: grey walls brighter toward the horizon, a darker floor, a large soft key
/// light front-left-above the default glTF camera (which looks down −Z), a dimmer fill on the
/// right and a rim light behind the subject. Grey (equal RGB) everywhere, so it tints nothing.
fn studio(d: [f32; 3]) -> [f32; 3] {
    let room = if d[1] >= 0.0 {
        0.35 + 0.25 * (1.0 - d[1])
    } else {
        0.18 + 0.12 * (1.0 + d[1])
    };
    let key = 6.0 * soft_disc(d, [-0.55, 0.6, 0.6], 18.0, 8.0);
    let fill = 2.0 * soft_disc(d, [0.8, 0.25, 0.55], 16.0, 10.0);
    let rim = 4.0 * soft_disc(d, [0.2, 0.45, -0.85], 10.0, 6.0);
    [room + key + fill + rim; 3]
}

fn write_studio(path: &Path) {
    write_hdr(path, 256, 128, studio);
}

/// Writes an equirectangular Radiance `.hdr` of `f(direction)`, 2 × 2 supersampled per texel.
fn write_hdr(path: &Path, w: usize, h: usize, f: fn([f32; 3]) -> [f32; 3]) {
    let mut px = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for (sx, sy) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
                let u = (x as f32 + sx) / w as f32;
                let v = (y as f32 + sy) / h as f32;
                let d = specula_scene::environment::uv_to_dir(glam::Vec2::new(u, v));
                let c = f(d.to_array());
                acc = [0, 1, 2].map(|k| acc[k] + 0.25 * c[k]);
            }
            px.push(image::Rgb(acc));
        }
    }
    let file = std::fs::File::create(path).expect("create the .hdr");
    image::codecs::hdr::HdrEncoder::new(std::io::BufWriter::new(file))
        .encode(&px, w, h)
        .expect("write the .hdr");
}

/// Standard base64 with padding (RFC 4648 §4), for data URIs.
fn base64(data: &[u8]) -> String {
    ::base64::encode(data)
}

fn write_json(path: &Path, v: &Value) {
    let text = serde_json::to_string_pretty(v).expect("serialize");
    std::fs::write(path, text + "\n").expect("write glTF");
}

/// A glTF document with one scene of all `nodes`, one camera, root `extras.environment` and
/// the buffer `<name>.bin` holding `bin`.
fn document(
    name: &str,
    environment: Value,
    camera: Value,
    nodes: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    bin: &Bin,
) -> Value {
    json!({
        "asset": {"version": "2.0", "generator": "specula-scene make_default_scene"},
        "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_emissive_strength"],
        "extras": {"environment": environment},
        "scene": 0,
        "scenes": [{"name": name, "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "cameras": [camera],
        "meshes": meshes,
        "materials": materials,
        "buffers": [{"uri": format!("{name}.bin"), "byteLength": bin.data.len()}],
        "bufferViews": bin.views,
        "accessors": bin.accessors,
    })
}

pub fn showcase(dir: &Path) {
    let mut bin = Bin::default();
    let (sphere_attr, sphere_idx) = bin.mesh(&uv_sphere(48, 24), false);
    let (quad_attr, quad_idx) = bin.mesh(&quad(), false);
    let materials = vec![
        material(
            "diffuse",
            [0.8, 0.25, 0.2],
            0.0,
            1.0,
            json!({"bsdf": "diffuse", "reflectance": [0.8, 0.25, 0.2]}),
        ),
        material(
            "oren_nayar",
            [0.75, 0.6, 0.45],
            0.0,
            1.0,
            json!({"bsdf": "oren_nayar", "reflectance": [0.75, 0.6, 0.45], "sigma": 0.5}),
        ),
        material(
            "gold",
            [1.0, 0.78, 0.34],
            1.0,
            0.3,
            json!({"bsdf": "conductor", "metal": "Au", "alpha": 0.09}),
        ),
        {
            let mut m = material(
                "glass",
                [1.0, 1.0, 1.0],
                0.0,
                0.0,
                json!({"bsdf": "dielectric", "int_ior": 1.5, "alpha": 0.0}),
            );
            m["extensions"] = json!({"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.5}});
            m
        },
        material(
            "plastic",
            [0.1, 0.3, 0.8],
            0.0,
            0.3,
            json!({"bsdf": "plastic", "reflectance": [0.1, 0.3, 0.8], "int_ior": 1.5, "alpha": 0.09}),
        ),
        material(
            "ground",
            [0.5, 0.5, 0.5],
            0.0,
            1.0,
            json!({"bsdf": "diffuse", "reflectance": [0.5, 0.5, 0.5]}),
        ),
        {
            let mut m = material(
                "light",
                [0.0, 0.0, 0.0],
                0.0,
                1.0,
                json!({"bsdf": "diffuse", "reflectance": [0.0, 0.0, 0.0]}),
            );
            m["emissiveFactor"] = json!([1.0, 0.95, 0.9]);
            m["extensions"] =
                json!({"KHR_materials_emissive_strength": {"emissiveStrength": 10.0}});
            m
        },
    ];
    let names = [
        "diffuse",
        "oren_nayar",
        "gold",
        "glass",
        "plastic",
        "ground",
        "light",
    ];
    let meshes: Vec<Value> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let (attr, idx) = if i < 5 { (&sphere_attr, sphere_idx) } else { (&quad_attr, quad_idx) };
            json!({"name": name, "primitives": [{"attributes": attr, "indices": idx, "material": i, "mode": 4}]})
        })
        .collect();
    let mut nodes: Vec<Value> = (0..5)
        .map(|i| {
            json!({
                "name": names[i],
                "mesh": i,
                "translation": [-2.4 + 1.2 * i as f32, 0.5, 0.0],
                "scale": [0.5, 0.5, 0.5]
            })
        })
        .collect();
    nodes.push(json!({"name": "ground", "mesh": 5, "scale": [20.0, 1.0, 20.0]}));
    nodes.push(json!({
        "name": "area light",
        "mesh": 6,
        "translation": [0.0, 3.2, 0.8],
        "rotation": [1.0, 0.0, 0.0, 0.0],
        "scale": [0.6, 1.0, 0.6]
    }));
    nodes.push(camera_node([0.0, 1.8, 7.5], [0.0, 0.5, 0.0]));
    let camera = json!({"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.5, "znear": 0.01}});
    let doc = document(
        "showcase",
        json!("sky.hdr"),
        camera,
        nodes,
        meshes,
        materials,
        &bin,
    );
    std::fs::write(dir.join("showcase.bin"), &bin.data).expect("write showcase.bin");
    write_json(&dir.join("showcase.gltf"), &doc);
    write_sky(&dir.join("sky.hdr"));
}

pub fn furnace(dir: &Path) {
    let mut bin = Bin::default();
    let (attr, idx) = bin.mesh(&uv_sphere(32, 16), true);
    let doc = json!({
        "asset": {"version": "2.0", "generator": "specula-scene make_default_scene"},
        "extras": {"environment": [1.0, 1.0, 1.0]},
        "scene": 0,
        "scenes": [{"name": "furnace", "nodes": [0, 1]}],
        "nodes": [
            {"name": "sphere", "mesh": 0},
            {"name": "camera", "camera": 0, "translation": [0.0, 0.0, 4.0]}
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.6, "znear": 0.01}}],
        "meshes": [{"name": "sphere", "primitives": [{"attributes": attr, "indices": idx, "material": 0}]}],
        "materials": [material("white lambert", [1.0, 1.0, 1.0], 0.0, 1.0, json!({"bsdf": "diffuse", "reflectance": [1.0, 1.0, 1.0]}))],
        "buffers": [{
            "uri": format!("data:application/octet-stream;base64,{}", base64(&bin.data)),
            "byteLength": bin.data.len()
        }],
        "bufferViews": bin.views,
        "accessors": bin.accessors,
    });
    write_json(&dir.join("furnace.gltf"), &doc);
}

/// `m` moved to world space: scaled by `scale`, then translated by `offset` (normals unchanged
/// for the uniform scales used here).
fn placed(m: &Mesh, scale: [f32; 3], offset: [f32; 3]) -> Mesh {
    Mesh {
        positions: m
            .positions
            .iter()
            .map(|p| [0, 1, 2].map(|k| p[k] * scale[k] + offset[k]))
            .collect(),
        normals: m.normals.clone(),
        uvs: m.uvs.clone(),
        tris: m.tris.clone(),
    }
}

/// An axis-aligned rectangle with corners `a`, `b`, `c`, `a + c − b` (counter-clockwise seen
/// from the side `normal` points to).
fn rect(a: [f32; 3], b: [f32; 3], c: [f32; 3], normal: [f32; 3]) -> Mesh {
    let d = [0, 1, 2].map(|k| a[k] + c[k] - b[k]);
    Mesh {
        positions: vec![a, b, c, d],
        normals: vec![normal; 4],
        uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        tris: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// The Cornell box (see the module doc). Wall colours are the classic measured reflectances
/// as used by Mitsuba's and pbrt's `cornell-box` scenes; the light is the classic 130 × 105
/// of 555 units, radiance (17, 12, 4).
pub fn cornell(dir: &Path) {
    let mut bin = Bin::default();
    let white = [0.725, 0.71, 0.68];
    let red = [0.63, 0.065, 0.05];
    let green = [0.14, 0.45, 0.091];
    let (lx, lz) = (130.0 / 555.0, 105.0 / 555.0);
    let ly = 1.99;
    let parts: Vec<(&str, Mesh, Value)> = vec![
        (
            "floor",
            rect(
                [-1.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
                [1.0, 0.0, -1.0],
                [0.0, 1.0, 0.0],
            ),
            json!({"bsdf": "diffuse", "reflectance": white}),
        ),
        (
            "ceiling",
            rect(
                [-1.0, 2.0, -1.0],
                [1.0, 2.0, -1.0],
                [1.0, 2.0, 1.0],
                [0.0, -1.0, 0.0],
            ),
            json!({"bsdf": "diffuse", "reflectance": white}),
        ),
        (
            "back wall",
            rect(
                [-1.0, 0.0, -1.0],
                [1.0, 0.0, -1.0],
                [1.0, 2.0, -1.0],
                [0.0, 0.0, 1.0],
            ),
            json!({"bsdf": "diffuse", "reflectance": white}),
        ),
        (
            "left wall",
            rect(
                [-1.0, 0.0, 1.0],
                [-1.0, 0.0, -1.0],
                [-1.0, 2.0, -1.0],
                [1.0, 0.0, 0.0],
            ),
            json!({"bsdf": "diffuse", "reflectance": red}),
        ),
        (
            "right wall",
            rect(
                [1.0, 0.0, -1.0],
                [1.0, 0.0, 1.0],
                [1.0, 2.0, 1.0],
                [-1.0, 0.0, 0.0],
            ),
            json!({"bsdf": "diffuse", "reflectance": green}),
        ),
        (
            "copper sphere",
            placed(&uv_sphere(64, 32), [0.4; 3], [-0.45, 0.4, -0.3]),
            json!({"bsdf": "conductor", "metal": "Cu", "alpha": 0.1}),
        ),
        (
            "glass sphere",
            placed(&uv_sphere(64, 32), [0.35; 3], [0.45, 0.35, 0.35]),
            json!({"bsdf": "dielectric", "int_ior": 1.5, "alpha": 0.1}),
        ),
        (
            "light",
            rect(
                [-lx, ly, -lz],
                [lx, ly, -lz],
                [lx, ly, lz],
                [0.0, -1.0, 0.0],
            ),
            json!({"bsdf": "diffuse", "reflectance": [0.0, 0.0, 0.0]}),
        ),
    ];
    let mut materials = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for (i, (name, mesh, brdf)) in parts.iter().enumerate() {
        let (attr, idx) = bin.mesh(mesh, false);
        let base = brdf["reflectance"].as_array().map_or([1.0, 1.0, 1.0], |a| {
            [0, 1, 2].map(|k| a[k].as_f64().unwrap_or(1.0) as f32)
        });
        let metallic = if brdf["bsdf"] == "conductor" {
            1.0
        } else {
            0.0
        };
        let mut m = material(name, base, metallic, 0.1f32.sqrt(), brdf.clone());
        if *name == "light" {
            // Radiance (17, 12, 4) = emissiveFactor (1, 12/17, 4/17) × strength 17.
            m["emissiveFactor"] = json!([1.0, 12.0 / 17.0, 4.0 / 17.0]);
            m["extensions"] =
                json!({"KHR_materials_emissive_strength": {"emissiveStrength": 17.0}});
        }
        if *name == "glass sphere" {
            m["extensions"] = json!({"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.5}});
        }
        materials.push(m);
        meshes.push(json!({"name": name, "primitives": [{"attributes": attr, "indices": idx, "material": i, "mode": 4}]}));
        nodes.push(json!({"name": name, "mesh": i}));
    }
    nodes.push(json!({"name": "camera", "camera": 0, "translation": [0.0, 1.0, 3.9]}));
    let camera = json!({"type": "perspective", "perspective": {"yfov": 39.3077f32.to_radians(), "aspectRatio": 1.0, "znear": 0.01}});
    let doc = document(
        "cornell",
        json!([0.0, 0.0, 0.0]),
        camera,
        nodes,
        meshes,
        materials,
        &bin,
    );
    std::fs::write(dir.join("cornell.bin"), &bin.data).expect("write cornell.bin");
    write_json(&dir.join("cornell.gltf"), &doc);
}

fn main() {
    let dir = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&dir).expect("create the output directory");
    showcase(&dir);
    furnace(&dir);
    write_studio(&dir.join("studio.hdr"));
    cornell(&dir);
    println!(
        "wrote showcase.gltf, showcase.bin, sky.hdr, furnace.gltf, studio.hdr, cornell.gltf, cornell.bin to {}",
        dir.display()
    );
}
