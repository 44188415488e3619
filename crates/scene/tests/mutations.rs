//! Robustness: valid files with random byte flips, insertions and truncations (fixed seed) must
//! load or fail with an error — never panic. Covers the GLB container and JSON, data-URI
//! buffers, embedded PNG textures, Radiance `.hdr` and OpenEXR environment maps.

mod common;

use common::{assets, scratch};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use specula_scene::{Environment, Scene};
use std::path::Path;

/// A small GLB with a PNG texture in a buffer view.
fn textured_glb() -> Vec<u8> {
    let img = image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([(x * 60) as u8, (y * 60) as u8, 9, 255])
    });
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut bin: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    bin.extend(
        [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0]
            .iter()
            .flat_map(|x| x.to_le_bytes()),
    );
    let png_off = bin.len();
    bin.extend(&png);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}, "normalTexture": {"index": 0}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": 2, "mimeType": "image/png"}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
            {"buffer": 0, "byteOffset": png_off, "byteLength": png.len()}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}
        ]
    });
    let mut j = serde_json::to_vec(&json).unwrap();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + j.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&j);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&bin);
    out
}

fn mutate(rng: &mut Pcg64, data: &[u8]) -> Vec<u8> {
    let mut d = data.to_vec();
    match rng.gen_range(0..4) {
        0 => d.truncate(rng.gen_range(0..d.len().max(1))),
        1 => {
            for _ in 0..rng.gen_range(1..8) {
                let i = rng.gen_range(0..d.len().max(1));
                if let Some(b) = d.get_mut(i) {
                    *b = rng.r#gen();
                }
            }
        }
        2 => {
            let i = rng.gen_range(0..d.len().max(1));
            let junk: Vec<u8> = (0..rng.gen_range(1..16)).map(|_| rng.r#gen()).collect();
            d.splice(i.min(d.len())..i.min(d.len()), junk);
        }
        _ => {
            // Overwrite a 4-byte field with an extreme value (lengths, counts, sizes).
            let i = rng.gen_range(0..d.len().saturating_sub(4).max(1));
            let v: u32 = [0, 1, u32::MAX, 0x7fff_ffff, 0x8000_0000][rng.gen_range(0..5)];
            if i + 4 <= d.len() {
                d[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
    }
    d
}

/// Loads `n` mutations of `original` written as `name`; returns how many loaded.
fn run(dir: &Path, name: &str, original: &[u8], n: usize, seed: u64) -> usize {
    let mut rng = Pcg64::seed_from_u64(seed);
    let path = dir.join(name);
    let mut ok = 0;
    for k in 0..n {
        let bytes = mutate(&mut rng, original);
        std::fs::write(&path, &bytes).unwrap();
        let is_scene = name.ends_with(".gltf") || name.ends_with(".glb");
        let result = std::panic::catch_unwind(|| {
            if is_scene {
                Scene::load(&path).map(drop).map_err(|e| e.to_string())
            } else {
                Environment::load(&path)
                    .map(drop)
                    .map_err(|e| e.to_string())
            }
        });
        match result {
            Ok(Ok(())) => ok += 1,
            Ok(Err(msg)) => assert!(
                msg.contains(name),
                "{name} mutation {k}: message does not name the file: {msg}"
            ),
            Err(_) => {
                let keep = dir.join(format!("panic-{k}-{name}"));
                std::fs::write(&keep, &bytes).unwrap();
                panic!(
                    "{name} mutation {k} panicked; input kept at {}",
                    keep.display()
                );
            }
        }
    }
    ok
}

#[test]
fn mutated_scenes_never_panic() {
    let dir = scratch("mutations-scene");
    run(&dir, "textured.glb", &textured_glb(), 1000, 1);
    run(
        &dir,
        "furnace.gltf",
        &std::fs::read(assets().join("furnace.gltf")).unwrap(),
        150,
        2,
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn mutated_environment_maps_never_panic() {
    let dir = scratch("mutations-env");
    run(
        &dir,
        "sky.hdr",
        &std::fs::read(assets().join("sky.hdr")).unwrap(),
        400,
        3,
    );
    let exr_path = dir.join("source.exr");
    exr::prelude::write_rgb_file(&exr_path, 16, 8, |x, y| (x as f32, y as f32, 0.5f32)).unwrap();
    run(&dir, "map.exr", &std::fs::read(&exr_path).unwrap(), 1000, 4);
    std::fs::remove_dir_all(dir).ok();
}

/// Seconds for each time-bounded fuzz target: `SPECULA_FUZZ_SECS` (default 5).
fn budget() -> std::time::Duration {
    let secs = std::env::var("SPECULA_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(5.0);
    std::time::Duration::from_secs_f64(secs)
}

/// Every number, string, array and object position in `v`, as JSON pointers.
fn pointers(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                pointers(
                    x,
                    format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")),
                    out,
                );
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                pointers(x, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// One structural mutation of a glTF document: a value replaced by an extreme number, another
/// type, or a copy of a sibling; a key removed; an array element duplicated or dropped.
fn mutate_json(rng: &mut Pcg64, doc: &serde_json::Value) -> serde_json::Value {
    use serde_json::{Value, json};
    let mut d = doc.clone();
    let mut ptrs = Vec::new();
    pointers(&d, String::new(), &mut ptrs);
    for _ in 0..rng.gen_range(1..4) {
        let p = &ptrs[rng.gen_range(1..ptrs.len())];
        let extremes = [
            json!(-1),
            json!(0),
            json!(1),
            json!(2),
            json!(3),
            json!(255),
            json!(65535),
            json!(2_147_483_648u64),
            json!(4_294_967_295u64),
            json!(1e39),
            json!(-1e39),
            json!(0.5),
            json!(-0.0),
            json!(5126),
            json!(5121),
            json!(5120),
            json!("VEC4"),
            json!("SCALAR"),
            json!("MAT4"),
            json!(""),
            json!(null),
            json!([]),
            json!({}),
            json!([0, 0, 0]),
            json!(true),
        ];
        let (parent, key) = p.rsplit_once('/').expect("a child pointer");
        let choice = rng.gen_range(0..10);
        let Some(parent_v) = d.pointer_mut(parent) else {
            continue;
        };
        match (parent_v, choice) {
            (Value::Object(m), 0) => {
                m.remove(&key.replace("~1", "/").replace("~0", "~"));
            }
            (Value::Array(a), 1) => {
                if let Ok(i) = key.parse::<usize>() {
                    if i < a.len() {
                        let x = a[i].clone();
                        a.insert(i, x);
                    }
                }
            }
            (Value::Array(a), 2) => {
                if let Ok(i) = key.parse::<usize>() {
                    if i < a.len() {
                        a.remove(i);
                    }
                }
            }
            _ => {
                if let Some(x) = d.pointer_mut(p) {
                    *x = extremes[rng.gen_range(0..extremes.len())].clone();
                }
            }
        }
    }
    d
}

/// Structure-aware fuzzing of glTF → Scene: the good corpus (sparse, colours, morph targets,
/// UV sets, quantization) and the bundled scenes, mutated at the JSON level so most mutants
/// get past the parser and into validation and the loader. Each must load or fail with a
/// message naming the file; never panic. Time-bounded (`SPECULA_FUZZ_SECS`), seeded per
/// iteration; a panic keeps the input and names it.
#[test]
fn mutated_gltf_json_never_panics() {
    let dir = scratch("mutations-json");
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good");
    let mut seeds: Vec<serde_json::Value> = std::fs::read_dir(&good)
        .unwrap()
        .map(|e| serde_json::from_slice(&std::fs::read(e.unwrap().path()).unwrap()).unwrap())
        .collect();
    seeds.push(
        serde_json::from_slice(&std::fs::read(assets().join("furnace.gltf")).unwrap()).unwrap(),
    );
    seeds.sort_by_key(|v| v.to_string());
    let start = std::time::Instant::now();
    let path = dir.join("mutant.gltf");
    let (mut n, mut loaded) = (0u64, 0u64);
    while start.elapsed() < budget() || n < 500 {
        let mut rng = Pcg64::seed_from_u64(1_000_000 + n);
        let doc = mutate_json(&mut rng, &seeds[n as usize % seeds.len()]);
        let bytes = serde_json::to_vec(&doc).unwrap();
        std::fs::write(&path, &bytes).unwrap();
        match std::panic::catch_unwind(|| Scene::load(&path).map(drop).map_err(|e| e.to_string())) {
            Ok(Ok(())) => loaded += 1,
            Ok(Err(msg)) => assert!(msg.contains("mutant.gltf"), "mutant {n}: {msg}"),
            Err(_) => {
                let keep = dir.join(format!("panic-json-{n}.gltf"));
                std::fs::write(&keep, &bytes).unwrap();
                panic!("JSON mutant {n} panicked; input kept at {}", keep.display());
            }
        }
        n += 1;
    }
    eprintln!(
        "glTF JSON fuzz: {n} mutants, {loaded} loaded, {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(
        loaded > 0 && loaded < n,
        "the mutator must reach both outcomes ({loaded}/{n})"
    );
    std::fs::remove_dir_all(dir).ok();
}
