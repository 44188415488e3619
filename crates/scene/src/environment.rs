//! The environment: a constant radiance or an equirectangular (latitude–longitude) map, with
//! importance sampling by luminance × sin θ through a marginal–conditional piecewise-constant
//! distribution (pbrt-v3 `InfiniteAreaLight`, pbrt-v4 `PiecewiseConstant2D`).
//!
//! ## Mapping (world +Y up, as glTF)
//! ```text
//! u = 0.5 + atan2(d.x, −d.z) / 2π          φ = 2π (u − 0.5)
//! v = acos(d.y) / π                        θ = π v
//! d = (sin θ sin φ, cos θ, −sin θ cos φ)
//! ```
//! The image centre (u = 0.5) looks down −Z (the default glTF camera direction), u = 0.75 is +X,
//! row 0 is the zenith. Radiance lookup is nearest-texel (box filter), the same piecewise-constant
//! function the sampling tables describe, so `pdf > 0` wherever the radiance is non-zero.
//!
//! ## Densities
//! The (u, v) density of the 2D table becomes a solid-angle density through the Jacobian
//! dω = 2π² sin θ du dv: `pdf_ω = pdf_uv / (2π² sin θ)` (pbrt-v3 §14.2.4). A constant
//! environment is sampled uniformly over the sphere, `pdf_ω = 1 / 4π`.

use crate::distribution::Distribution2D;
use crate::error::SceneError;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use std::path::Path;

/// Largest accepted environment map, in texels (64 Mi texels = 768 MiB of RGB f32 is refused).
pub const MAX_ENV_TEXELS: u64 = 1 << 25;

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// An equirectangular radiance map with its sampling tables.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    pub width: usize,
    pub height: usize,
    /// Row-major linear RGB radiance, row 0 at the zenith.
    pub texels: Vec<[f32; 3]>,
    /// Sampling tables over luminance × sin θ (texel centre).
    pub distribution: Distribution2D,
}

impl EnvMap {
    /// Texels padded to RGBA f32 (alpha 1) for a GPU texture or storage buffer.
    pub fn rgba_texels(&self) -> Vec<[f32; 4]> {
        self.texels
            .iter()
            .map(|t| [t[0], t[1], t[2], 1.0])
            .collect()
    }
}

/// What the environment is.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum EnvironmentKind {
    /// Same radiance from every direction.
    Constant([f32; 3]),
    /// An equirectangular map.
    Map(EnvMap),
}

/// The radiance arriving from infinitely far away, with its sampling routine.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Where it came from: a path or `constant r,g,b`.
    pub source: String,
    pub kind: EnvironmentKind,
}

/// A sampled environment direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample {
    /// Unit direction toward the environment.
    pub dir: Vec3,
    /// Radiance arriving from `dir`.
    pub radiance: Vec3,
    /// Solid-angle density of `dir` (0 only at the poles of a map).
    pub pdf: f32,
}

/// Direction → equirectangular (u, v) ∈ [0, 1]².
pub fn dir_to_uv(d: Vec3) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u, v)
}

/// Equirectangular (u, v) → unit direction.
pub fn uv_to_dir(uv: Vec2) -> Vec3 {
    let (sin_t, cos_t) = (PI * uv.y).sin_cos();
    let (sin_p, cos_p) = (2.0 * PI * (uv.x - 0.5)).sin_cos();
    Vec3::new(sin_t * sin_p, cos_t, -sin_t * cos_p)
}

fn parse_rgb(arg: &str) -> Option<[f32; 3]> {
    let parts: Vec<&str> = arg.split(',').map(str::trim).collect();
    let vals: Vec<f32> = parts
        .iter()
        .map(|p| p.parse::<f32>())
        .collect::<Result<_, _>>()
        .ok()?;
    match vals.as_slice() {
        [v] => Some([*v; 3]),
        [r, g, b] => Some([*r, *g, *b]),
        _ => None,
    }
}

fn texel_error(path: &Path, x: usize, y: usize, c: [f32; 3]) -> SceneError {
    SceneError::env(
        path,
        format!(
            "texel ({x}, {y}) is not finite: ({}, {}, {})",
            c[0], c[1], c[2]
        ),
    )
}

impl Environment {
    /// A constant environment. Negative or non-finite components become 0.
    pub fn constant(rgb: [f32; 3]) -> Self {
        let rgb = rgb.map(|c| if c.is_finite() && c > 0.0 { c } else { 0.0 });
        Self {
            source: format!("constant {},{},{}", rgb[0], rgb[1], rgb[2]),
            kind: EnvironmentKind::Constant(rgb),
        }
    }

    /// Black: no environment light.
    pub fn black() -> Self {
        Self::constant([0.0; 3])
    }

    /// The bundled neutral studio environment (`assets/studio.hdr`, embedded in the library;
    /// written by `cargo run -p specula-scene --example make_default_scene`): a grey room with
    /// a large soft key light, a fill and a rim strip, as the glTF Sample Viewer's and
    /// Blender's material-preview lighting. What a scene with no light and no environment is
    /// rendered under ([`crate::Scene::apply_default_environment`]).
    pub fn studio() -> Result<Self, SceneError> {
        let name = Path::new(STUDIO_NAME);
        let (width, height, texels) = decode_hdr(name, std::io::Cursor::new(STUDIO_HDR))?;
        let mut env = Self::from_texels(name, width, height, texels)?;
        env.source = STUDIO_NAME.to_string();
        Ok(env)
    }

    /// True when no light comes from the environment (a black constant).
    pub fn is_black(&self) -> bool {
        matches!(self.kind, EnvironmentKind::Constant(c) if c == [0.0; 3])
    }

    /// Parses a command-line value: `black` (no environment light), `studio` (the bundled
    /// [`Environment::studio`]), `r,g,b` (or one number) for a constant, else a file path.
    pub fn parse_arg(arg: &str) -> Result<Self, SceneError> {
        match arg {
            "black" => return Ok(Self::black()),
            "studio" => return Self::studio(),
            _ => {}
        }
        if let Some(rgb) = parse_rgb(arg) {
            if rgb.iter().any(|c| !c.is_finite() || *c < 0.0) {
                return Err(SceneError::EnvironmentArg {
                    arg: arg.to_string(),
                    message: "constant radiance components must be finite and ≥ 0".into(),
                });
            }
            return Ok(Self::constant(rgb));
        }
        let path = Path::new(arg);
        if !path.exists() {
            return Err(SceneError::EnvironmentArg {
                arg: arg.to_string(),
                message: "expected `black`, `studio`, a constant `r,g,b` (e.g. 1,1,1) or an existing .exr/.hdr file"
                    .into(),
            });
        }
        Self::load(path)
    }

    /// Loads an equirectangular `.exr` (first RGB(A) layer, via the `exr` crate) or `.hdr`
    /// (Radiance RGBE, via the `image` crate). Negative texels are clamped to 0 (out-of-gamut
    /// EXR values carry no light here); NaN/Inf texels are an error.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, SceneError> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        // A zero-byte file would otherwise read as a decoder's "missing bytes".
        if std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() == 0) {
            return Err(SceneError::env(path, "the file is empty (0 bytes)"));
        }
        let (width, height, texels) = match ext.as_str() {
            "exr" => read_exr(path)?,
            "hdr" => read_hdr(path)?,
            _ => {
                return Err(SceneError::env(
                    path,
                    format!("unsupported extension \"{ext}\" (expected .exr or .hdr)"),
                ));
            }
        };
        Self::from_texels(path, width, height, texels)
    }

    /// Builds a map environment from row-major linear RGB texels; `name` is used in messages.
    pub fn from_texels(
        name: impl AsRef<Path>,
        width: usize,
        height: usize,
        mut texels: Vec<[f32; 3]>,
    ) -> Result<Self, SceneError> {
        let path = name.as_ref();
        if width == 0 || height == 0 {
            return Err(SceneError::env(
                path,
                format!("empty image ({width}×{height})"),
            ));
        }
        if (width as u64) * (height as u64) > MAX_ENV_TEXELS {
            return Err(SceneError::TooLarge {
                path: path.to_path_buf(),
                what: "environment texel",
                count: width as u64 * height as u64,
                limit: MAX_ENV_TEXELS,
            });
        }
        if texels.len() != width * height {
            return Err(SceneError::env(
                path,
                format!("{} texels given for a {width}×{height} image", texels.len()),
            ));
        }
        let mut func = Vec::with_capacity(width * height);
        for y in 0..height {
            let sin_t = (PI * (y as f32 + 0.5) / height as f32).sin();
            for x in 0..width {
                let t = &mut texels[y * width + x];
                if t.iter().any(|c| !c.is_finite()) {
                    return Err(texel_error(path, x, y, *t));
                }
                *t = t.map(|c| c.max(0.0));
                func.push(luminance(*t) * sin_t);
            }
        }
        let distribution = Distribution2D::new(&func, width, height);
        Ok(Self {
            source: path.display().to_string(),
            kind: EnvironmentKind::Map(EnvMap {
                width,
                height,
                texels,
                distribution,
            }),
        })
    }

    /// Radiance arriving from direction `d` (unit length).
    pub fn eval(&self, d: Vec3) -> Vec3 {
        match &self.kind {
            EnvironmentKind::Constant(c) => Vec3::from_array(*c),
            EnvironmentKind::Map(m) => {
                let uv = dir_to_uv(d);
                let x = ((uv.x * m.width as f32).max(0.0) as usize).min(m.width - 1);
                let y = ((uv.y * m.height as f32).max(0.0) as usize).min(m.height - 1);
                Vec3::from_array(m.texels[y * m.width + x])
            }
        }
    }

    /// Samples a direction from `u ∈ [0, 1)²`.
    pub fn sample(&self, u: Vec2) -> EnvSample {
        match &self.kind {
            EnvironmentKind::Constant(c) => {
                let z = 1.0 - 2.0 * u.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let (s, co) = (2.0 * PI * u.y).sin_cos();
                EnvSample {
                    dir: Vec3::new(r * co, z, r * s),
                    radiance: Vec3::from_array(*c),
                    pdf: 1.0 / (4.0 * PI),
                }
            }
            EnvironmentKind::Map(m) => {
                let (p, pdf_uv, [col, row]) = m.distribution.sample([u.x, u.y]);
                let dir = uv_to_dir(Vec2::new(p[0], p[1]));
                let sin_t = (PI * p[1]).sin();
                let pdf = if sin_t > 0.0 {
                    pdf_uv / (2.0 * PI * PI * sin_t)
                } else {
                    0.0
                };
                EnvSample {
                    dir,
                    radiance: Vec3::from_array(m.texels[row * m.width + col]),
                    pdf,
                }
            }
        }
    }

    /// Solid-angle density with which [`Self::sample`] produces direction `d` (unit length).
    pub fn pdf(&self, d: Vec3) -> f32 {
        match &self.kind {
            EnvironmentKind::Constant(_) => 1.0 / (4.0 * PI),
            EnvironmentKind::Map(m) => {
                let uv = dir_to_uv(d);
                let sin_t = (1.0 - d.y * d.y).max(0.0).sqrt();
                if sin_t <= 0.0 {
                    return 0.0;
                }
                m.distribution.pdf([uv.x, uv.y]) / (2.0 * PI * PI * sin_t)
            }
        }
    }

    /// Bytes the environment occupies on the GPU as laid out here (RGB f32 texels as RGBA f32,
    /// plus the sampling tables).
    pub fn gpu_bytes(&self) -> u64 {
        match &self.kind {
            EnvironmentKind::Constant(_) => 16,
            EnvironmentKind::Map(m) => {
                let d = &m.distribution;
                let floats = d.func.len()
                    + d.conditional_cdf.len()
                    + d.row_integral.len()
                    + d.marginal_cdf.len();
                (m.texels.len() * 16 + floats * 4) as u64
            }
        }
    }
}

/// Name of the bundled studio environment in messages and `Environment::source`.
pub const STUDIO_NAME: &str = "bundled studio.hdr";

/// `assets/studio.hdr`, embedded so the default works from any directory.
const STUDIO_HDR: &[u8] = include_bytes!("../../../assets/studio.hdr");

fn read_hdr(path: &Path) -> Result<(usize, usize, Vec<[f32; 3]>), SceneError> {
    let file = std::fs::File::open(path).map_err(|e| SceneError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    decode_hdr(path, std::io::BufReader::new(file))
}

fn decode_hdr(
    path: &Path,
    reader: impl std::io::BufRead,
) -> Result<(usize, usize, Vec<[f32; 3]>), SceneError> {
    let decoder = image::codecs::hdr::HdrDecoder::new(reader)
        .map_err(|e| SceneError::env(path, format!("not a valid Radiance .hdr file: {e}")))?;
    let meta = decoder.metadata();
    let (w, h) = (meta.width as usize, meta.height as usize);
    if (w as u64) * (h as u64) > MAX_ENV_TEXELS {
        return Err(SceneError::TooLarge {
            path: path.to_path_buf(),
            what: "environment texel",
            count: w as u64 * h as u64,
            limit: MAX_ENV_TEXELS,
        });
    }
    let img = image::DynamicImage::from_decoder(decoder)
        .map_err(|e| SceneError::env(path, format!("corrupt Radiance .hdr data: {e}")))?;
    let rgb = img.into_rgb32f();
    let texels = rgb.pixels().map(|p| p.0).collect();
    Ok((w, h, texels))
}

fn read_exr(path: &Path) -> Result<(usize, usize, Vec<[f32; 3]>), SceneError> {
    use exr::prelude::*;
    let bad =
        |e: exr::error::Error| SceneError::env(path, format!("not a valid OpenEXR file: {e}"));
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(bad)?;
    let header = meta
        .headers
        .first()
        .ok_or_else(|| SceneError::env(path, "OpenEXR file has no layer"))?;
    let size = header.layer_size;
    if (size.width() as u64) * (size.height() as u64) > MAX_ENV_TEXELS {
        return Err(SceneError::TooLarge {
            path: path.to_path_buf(),
            what: "environment texel",
            count: size.width() as u64 * size.height() as u64,
            limit: MAX_ENV_TEXELS,
        });
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |res, _| (res.width(), vec![[0.0f32; 3]; res.width() * res.height()]),
            |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                if let Some(t) = px.get_mut(pos.y() * *w + pos.x()) {
                    *t = [r, g, b];
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| SceneError::env(path, format!("cannot decode OpenEXR RGB layer: {e}")))?;
    let (w, texels) = image.layer_data.channel_data.pixels;
    let h = texels.len().checked_div(w).unwrap_or(0);
    Ok((w, h, texels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uv_round_trip() {
        for &d in &[
            Vec3::new(0.3, 0.5, -0.8),
            Vec3::new(-0.9, -0.1, 0.2),
            Vec3::new(0.0, 0.2, 1.0),
        ] {
            let d = d.normalize();
            let back = uv_to_dir(dir_to_uv(d));
            // dir → uv → dir through atan2/acos/sin/cos in f32: ≲ 1e-6 near the equator, up to
            // ~1e-5 near the poles where acos is ill-conditioned; exact uv of the axes to ≲ 1e-6.
            assert!((back - d).length() < 1e-5, "{d} -> {back}");
        }
        assert!((dir_to_uv(Vec3::NEG_Z) - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!((dir_to_uv(Vec3::X).x - 0.75).abs() < 1e-6);
    }

    #[test]
    fn parse_arg_constant_and_errors() {
        let e = Environment::parse_arg("0.5, 1, 2").unwrap();
        assert_eq!(e.kind, EnvironmentKind::Constant([0.5, 1.0, 2.0]));
        assert_eq!(
            Environment::parse_arg("3").unwrap().kind,
            EnvironmentKind::Constant([3.0; 3])
        );
        let msg = Environment::parse_arg("1,-1,1").unwrap_err().to_string();
        assert!(msg.contains("≥ 0"), "{msg}");
        let msg = Environment::parse_arg("no/such/sky.hdr")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("no/such/sky.hdr") && msg.contains("r,g,b"),
            "{msg}"
        );
    }

    #[test]
    fn non_finite_texel_is_an_error() {
        let msg = Environment::from_texels("t.exr", 2, 1, vec![[1.0; 3], [f32::NAN, 0.0, 0.0]])
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("t.exr") && msg.contains("(1, 0)") && msg.contains("not finite"),
            "{msg}"
        );
    }
}
