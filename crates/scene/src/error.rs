//! The one error type of the crate. Every message starts with the file it is about (or the
//! command-line argument), then names the object (buffer, accessor, mesh/primitive, material,
//! image) and the problem, so a person can fix the input without a debugger.

use std::path::{Path, PathBuf};

/// Why a scene, an environment map or a texture could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The file could not be opened or read.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The glTF container or JSON is malformed or fails glTF validation.
    #[error("{}: invalid glTF: {message}", .path.display())]
    Gltf { path: PathBuf, message: String },
    /// A glTF 2.0 specification rule is broken (checked as the Khronos glTF-Validator does;
    /// `rule` ends with the validator's issue code in parentheses).
    #[error("{}: {item}: {rule}", .path.display())]
    Rule {
        path: PathBuf,
        /// JSON path of the offending item, e.g. `meshes[2].primitives[0].attributes.NORMAL`.
        item: String,
        rule: String,
    },
    /// A glTF feature this loader does not implement (sparse accessors, required extensions…).
    #[error("{}: unsupported glTF feature: {message}", .path.display())]
    Unsupported { path: PathBuf, message: String },
    /// A buffer is missing, unreadable or shorter than declared.
    #[error("{}: buffer {index}: {message}", .path.display())]
    Buffer {
        path: PathBuf,
        index: usize,
        message: String,
    },
    /// An accessor or its buffer view is out of bounds or has the wrong type.
    #[error("{}: accessor {index} ({semantic}): {message}", .path.display())]
    Accessor {
        path: PathBuf,
        index: usize,
        semantic: String,
        message: String,
    },
    /// A mesh primitive has inconsistent data (index out of range, NaN position, …).
    #[error("{}: mesh {mesh} primitive {primitive}: {message}", .path.display())]
    Primitive {
        path: PathBuf,
        mesh: String,
        primitive: usize,
        message: String,
    },
    /// A node transform or the node hierarchy is invalid.
    #[error("{}: node {node}: {message}", .path.display())]
    Node {
        path: PathBuf,
        node: usize,
        message: String,
    },
    /// A material's `extras.brdf` was rejected by `specula_brdf::MaterialDesc::from_json`.
    #[error("{}: material {index} \"{name}\": extras.brdf: {source}", .path.display())]
    Material {
        path: PathBuf,
        index: usize,
        name: String,
        #[source]
        source: Box<specula_brdf::MaterialError>,
    },
    /// A material value outside what the mapping accepts (non-finite factor, …).
    #[error("{}: material {index} \"{name}\": {message}", .path.display())]
    MaterialValue {
        path: PathBuf,
        index: usize,
        name: String,
        message: String,
    },
    /// A texture image is missing, corrupt, too large or in an unsupported format.
    #[error("{}: image {index}: {message}", .path.display())]
    Image {
        path: PathBuf,
        index: usize,
        message: String,
    },
    /// An environment map is unreadable, corrupt, too large or has non-finite texels.
    #[error("{}: environment map: {message}", .path.display())]
    Environment { path: PathBuf, message: String },
    /// An `--env`-style argument is neither a readable file nor `r,g,b`.
    #[error("environment argument \"{arg}\": {message}")]
    EnvironmentArg { arg: String, message: String },
    /// A file the glTF refers to (e.g. its `extras.environment`) failed to load.
    #[error("{}: {context}: {source}", .path.display())]
    Referenced {
        path: PathBuf,
        context: String,
        #[source]
        source: Box<SceneError>,
    },
    /// A count exceeds the loader's limits (triangles, vertices, texels).
    #[error("{}: {what} count {count} exceeds the limit of {limit}", .path.display())]
    TooLarge {
        path: PathBuf,
        what: &'static str,
        count: u64,
        limit: u64,
    },
}

impl SceneError {
    pub(crate) fn gltf(path: &Path, message: impl Into<String>) -> Self {
        Self::Gltf {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn unsupported(path: &Path, message: impl Into<String>) -> Self {
        Self::Unsupported {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn env(path: &Path, message: impl Into<String>) -> Self {
        Self::Environment {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}
