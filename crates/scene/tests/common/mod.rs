//! Helpers shared by the integration tests: paths to the bundled assets and a tiny glTF writer
//! (buffers as `data:` URIs) for hand-made cases.

#![allow(dead_code, reason = "each test binary uses a different subset")]

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

pub fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("specula-scene-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Standard base64 with padding (RFC 4648 §4), for data URIs.
pub fn base64(data: &[u8]) -> String {
    ::base64::encode(data)
}

/// Builds a glTF document: call `floats`/`indices` to add accessors, then `doc`.
#[derive(Default)]
pub struct Doc {
    pub bin: Vec<u8>,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
}

impl Doc {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.views
            .push(json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()}));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    pub fn floats<const N: usize>(&mut self, v: &[[f32; N]]) -> usize {
        let bytes: Vec<u8> = v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let kind = ["SCALAR", "VEC2", "VEC3", "VEC4"][N - 1];
        let mut acc =
            json!({"bufferView": view, "componentType": 5126, "count": v.len(), "type": kind});
        if N == 3 {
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

    pub fn indices(&mut self, idx: &[u32]) -> usize {
        let bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessors.push(json!({"bufferView": view, "componentType": 5125, "count": idx.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }

    /// Completes the document with `rest` (nodes, meshes, materials, …) merged in.
    pub fn doc(&self, rest: Value) -> Value {
        let mut d = json!({
            "asset": {"version": "2.0"},
            "buffers": [{"uri": format!("data:application/octet-stream;base64,{}", base64(&self.bin)), "byteLength": self.bin.len()}],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        for (k, v) in rest.as_object().unwrap() {
            d[k] = v.clone();
        }
        d
    }
}

/// Writes `doc` as `name` in `dir` and returns the path.
pub fn write(dir: &Path, name: &str, doc: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_vec_pretty(doc).unwrap()).unwrap();
    p
}

/// A one-primitive scene: the mesh at node 0 with `node` fields (transform), `prim` fields
/// merged into the primitive (mode, material), `extra` merged into the root.
pub fn one_mesh(
    doc: &Doc,
    attributes: Value,
    indices: Option<usize>,
    node: Value,
    prim: Value,
    extra: Value,
) -> Value {
    let mut p = json!({"attributes": attributes});
    if let Some(i) = indices {
        p["indices"] = json!(i);
    }
    for (k, v) in prim.as_object().unwrap() {
        p[k] = v.clone();
    }
    let mut n = json!({"mesh": 0});
    for (k, v) in node.as_object().unwrap() {
        n[k] = v.clone();
    }
    let mut rest =
        json!({"scenes": [{"nodes": [0]}], "nodes": [n], "meshes": [{"primitives": [p]}]});
    for (k, v) in extra.as_object().unwrap() {
        rest[k] = v.clone();
    }
    doc.doc(rest)
}
