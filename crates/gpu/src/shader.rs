//! The WGSL shader library, composed at build time, and its specialisation.
//!
//! ## How the shaders are assembled
//! The files under `shaders/` are the single source of truth, one module per job:
//! `common/` (math, colour, rng), `brdf/` (the twins of `specula-brdf`, `bsdf.wgsl` the one
//! dispatch), `scene/` (bindings, records, geometry, BVH, environment, emitters, textures),
//! `material/surface.wgsl` (the textured material), and the entry shaders `shaders/*.wgsl`
//! (`pathtrace`, `conformance`, …). A module names what it needs with `#import dir/name` lines;
//! `build.rs` composes every entry (imports first, each module once: [`crate::compose`]),
//! validates it with naga and fails the build with the WGSL file and line of the source. The
//! composed texts are embedded as [`ComposedShader`]s ([`PATHTRACE`], [`CONFORMANCE`], every one
//! in [`ENTRIES`]); [`ComposedShader::source_line`] maps a line of a composed text (as naga or
//! the driver reports it) back to its file.
//!
//! ## Specialisation
//! `shaders/brdf/bsdf.wgsl` declares the pipeline-overridable constants `BSDF_KINDS`,
//! `DISTRIBUTION`, `MASKING` and `FRESNEL_MODE`; [`Specialization`] is their one typed form,
//! used by the path tracer (one per scene: [`Specialization::for_materials`]) and by the
//! conformance kernel, which runs the dispatch exactly as the renderers compile it.

use crate::error::GpuError;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::gpu_layout::{GpuMaterial, KIND_CONDUCTOR, KIND_DIELECTRIC, KIND_PLASTIC};
use specula_brdf::masking::Masking;
use specula_brdf::material::BsdfKind;
use specula_brdf::microfacet::DistributionKind;

/// An entry shader composed with its imports by `build.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ComposedShader {
    /// The entry file under `shaders/`, e.g. `pathtrace.wgsl`.
    pub name: &'static str,
    /// The composed WGSL.
    pub text: &'static str,
    /// (file under `shaders/`, first line in `text`, line count) per composed file.
    pub chunks: &'static [(&'static str, usize, usize)],
}

impl ComposedShader {
    /// The (file under `shaders/`, 1-based line) of a 1-based line of [`Self::text`].
    pub fn source_line(&self, line: usize) -> Option<(&'static str, usize)> {
        self.chunks
            .iter()
            .find(|(_, first, n)| line >= *first && line < first + n)
            .map(|(path, first, _)| (*path, line - first + 1))
    }

    /// `shaders/<file>:<line>` of a byte offset into [`Self::text`].
    fn location(&self, offset: usize) -> String {
        let line = crate::compose::line_of_offset(self.text, offset);
        match self.source_line(line) {
            Some((path, l)) => format!("shaders/{path}:{l}"),
            None => format!("{} (composed) line {line}", self.name),
        }
    }

    /// The files composed into this entry, imports first.
    pub fn files(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.chunks.iter().map(|c| c.0)
    }
}

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// Entry point of [`PATHTRACE`].
pub const PATHTRACE_ENTRY: &str = "pathtrace_main";

/// Entry point of [`CONFORMANCE`].
pub const CONFORMANCE_ENTRY: &str = "conformance_main";

/// Workgroup size of the conformance kernel (`@workgroup_size` in `conformance.wgsl`).
pub const CONFORMANCE_WORKGROUP: u32 = 64;

/// Override value meaning "read the field from the material".
pub const DYNAMIC: u32 = u32::MAX;

/// Every BSDF kind (the `BSDF_KINDS` bit set of a generic pipeline).
pub const ALL_KINDS: u32 = (1 << BsdfKind::ALL.len()) - 1;

/// Parses and validates a composed shader with naga (build.rs did it already; this is for
/// tests and tools). Diagnostics name the source file and line.
pub fn validate(shader: &ComposedShader) -> Result<naga::Module, GpuError> {
    // The message followed by one `shaders/<file>:<line>: label` line per span.
    let located = |message: String, spans: Vec<(naga::Span, String)>| {
        spans.into_iter().fold(message, |mut m, (span, label)| {
            let at = shader.location(span.to_range().map_or(0, |r| r.start));
            m.push_str(&format!("\n  {at}: {label}"));
            m
        })
    };
    let module = naga::front::wgsl::parse_str(shader.text).map_err(|e| GpuError::ShaderParse {
        name: shader.name.to_string(),
        message: located(
            e.message().to_string(),
            e.labels().map(|(s, l)| (s, l.to_string())).collect(),
        ),
    })?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| GpuError::ShaderValidation {
        name: shader.name.to_string(),
        message: located(e.as_inner().to_string(), e.spans().cloned().collect()),
    })?;
    Ok(module)
}

/// The one specialisation of the BSDF dispatch (`shaders/brdf/bsdf.wgsl`'s override
/// constants): which kinds are compiled in, and per-pipeline modes (`None` keeps the material's
/// own choice).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Specialization {
    /// Bit k set: kind k ([`BsdfKind::tag`]) is compiled in (`BSDF_KINDS`).
    pub kinds: u32,
    /// `DISTRIBUTION`.
    pub distribution: Option<DistributionKind>,
    /// `MASKING`.
    pub masking: Option<Masking>,
    /// `FRESNEL_MODE`.
    pub fresnel: Option<FresnelMode>,
}

impl Default for Specialization {
    fn default() -> Self {
        Self::GENERIC
    }
}

impl Specialization {
    /// Every kind, nothing specialised: serves every material.
    pub const GENERIC: Self = Self {
        kinds: ALL_KINDS,
        distribution: None,
        masking: None,
        fresnel: None,
    };

    /// The bit of one kind in [`Self::kinds`].
    pub const fn kind_bit(kind: BsdfKind) -> u32 {
        1 << kind.tag()
    }

    /// The specialisation that serves exactly `materials`: the kinds present and, where every
    /// microfacet material (conductor, dielectric, plastic) agrees, its distribution, masking
    /// and Fresnel mode (any fixed value when there is none: the code is unreachable then).
    pub fn for_materials(materials: &[GpuMaterial]) -> Self {
        let kinds = materials
            .iter()
            .fold(0, |m, g| m | (1u32.checked_shl(g.kind).unwrap_or(0)));
        let micro: Vec<&GpuMaterial> = materials
            .iter()
            .filter(|g| [KIND_CONDUCTOR, KIND_DIELECTRIC, KIND_PLASTIC].contains(&g.kind))
            .collect();
        let common = |f: fn(&GpuMaterial) -> u32, fallback: u32| match micro.first() {
            None => Some(fallback),
            Some(first) => micro.iter().all(|g| f(g) == f(first)).then(|| f(first)),
        };
        Self {
            kinds,
            distribution: common(|g| g.distribution, DistributionKind::Ggx.tag())
                .and_then(DistributionKind::from_tag),
            masking: common(|g| g.masking, Masking::SmithCorrelated.tag())
                .and_then(Masking::from_tag),
            fresnel: common(|g| g.fresnel, FresnelMode::Exact.tag())
                .and_then(FresnelMode::from_tag),
        }
    }

    /// Can a pipeline specialised to `self` render materials that need `need`?
    pub fn serves(&self, need: &Self) -> bool {
        fn agrees<T: PartialEq>(have: Option<T>, need: Option<T>) -> bool {
            have.is_none() || have == need
        }
        need.kinds & !self.kinds == 0
            && agrees(self.distribution, need.distribution)
            && agrees(self.masking, need.masking)
            && agrees(self.fresnel, need.fresnel)
    }

    /// Does this pipeline evaluate `material` (its kind compiled in and every fixed mode its
    /// own)? A microfacet mode only matters to a microfacet material.
    pub fn serves_material(&self, material: &GpuMaterial) -> bool {
        let need = Self::for_materials(std::slice::from_ref(material));
        let micro = [KIND_CONDUCTOR, KIND_DIELECTRIC, KIND_PLASTIC].contains(&material.kind);
        if micro {
            self.serves(&need)
        } else {
            need.kinds & !self.kinds == 0
        }
    }

    /// The pipeline-overridable constants for `PipelineCompilationOptions::constants`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let tag = |t: Option<u32>| f64::from(t.unwrap_or(DYNAMIC));
        vec![
            ("BSDF_KINDS", f64::from(self.kinds)),
            (
                "DISTRIBUTION",
                tag(self.distribution.map(DistributionKind::tag)),
            ),
            ("MASKING", tag(self.masking.map(Masking::tag))),
            ("FRESNEL_MODE", tag(self.fresnel.map(FresnelMode::tag))),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_brdf_module_names_its_twin() {
        let mut seen = 0;
        for shader in ENTRIES {
            for path in shader.files().filter(|p| p.starts_with("brdf/")) {
                let topic = path.trim_start_matches("brdf/").trim_end_matches(".wgsl");
                let (_, first, n) = shader.chunks.iter().find(|c| c.0 == path).unwrap();
                let src: String = shader.text.lines().skip(first - 1).take(*n).collect();
                let twin = format!("Twin: crates/brdf/src/{topic}.rs");
                assert!(src.contains(&twin), "{path} must name its twin ({twin})");
                seen += 1;
            }
        }
        assert!(seen >= 16, "the brdf modules are composed ({seen})");
    }

    #[test]
    fn every_entry_validates_and_has_its_entry_point_and_overrides() {
        for (shader, entry) in [
            (PATHTRACE, PATHTRACE_ENTRY),
            (PATHTRACE_NARROW, PATHTRACE_ENTRY),
            (CONFORMANCE, CONFORMANCE_ENTRY),
            (BENCH_BRDF, crate::bench_brdf::BENCH_BRDF_ENTRY),
            (PATHTRACE_WAVEFRONT, "wf_shade"),
            (PATHTRACE_WAVEFRONT_NARROW, "wf_shade"),
        ] {
            let module = validate(&shader).unwrap_or_else(|e| panic!("{e}"));
            assert!(module.entry_points.iter().any(|e| e.name == entry));
            let names: Vec<_> = module
                .overrides
                .iter()
                .filter_map(|(_, o)| o.name.clone())
                .collect();
            for (name, _) in Specialization::GENERIC.constants() {
                assert!(
                    names.iter().any(|n| n == name),
                    "{}: override {name}",
                    shader.name
                );
            }
        }
        for (shader, entries) in [
            (
                RASTER,
                &["raster_vs", "raster_fs", "background_vs", "background_fs"][..],
            ),
            (RASTER_SHADOW, &["shadow_vs"][..]),
            (RASTER_DISPLAY, &["display_vs", "display_fs"][..]),
            (RASTER_FXAA, &["fxaa_vs", "fxaa_fs"][..]),
        ] {
            let module = validate(&shader).unwrap_or_else(|e| panic!("{e}"));
            for e in entries {
                assert!(
                    module.entry_points.iter().any(|p| p.name == *e),
                    "{}: {e}",
                    shader.name
                );
            }
        }
        let module = validate(&PATHTRACE_WAVEFRONT).unwrap_or_else(|e| panic!("{e}"));
        for (e, _) in crate::pathtrace::wavefront::WAVEFRONT_ENTRIES {
            assert!(module.entry_points.iter().any(|p| p.name == e), "{e}");
        }
        assert_eq!(ENTRIES.len(), 10, "a new entry shader gets a line above");
    }

    #[test]
    fn composed_lines_map_back_to_their_files() {
        let line = PATHTRACE
            .text
            .lines()
            .position(|l| l.starts_with("fn power_heuristic("))
            .expect("power_heuristic")
            + 1;
        let (path, n) = PATHTRACE.source_line(line).expect("mapped");
        assert_eq!(path, "integrator/path.wgsl");
        let src = include_str!("../../../shaders/integrator/path.wgsl");
        assert!(
            src.lines()
                .nth(n - 1)
                .unwrap()
                .starts_with("fn power_heuristic(")
        );
    }

    #[test]
    fn specialization_for_materials_and_serves() {
        use specula_brdf::MaterialDesc;
        let pack = |json: &str| {
            GpuMaterial::from_bsdf(&MaterialDesc::from_json_str(json).unwrap().build())
        };
        let diffuse = pack(r#"{"bsdf":"diffuse"}"#);
        let cond = pack(r#"{"bsdf":"conductor","distribution":"beckmann"}"#);
        let s = Specialization::for_materials(&[diffuse, cond]);
        assert_eq!(
            s.kinds,
            Specialization::kind_bit(BsdfKind::Diffuse)
                | Specialization::kind_bit(BsdfKind::Conductor)
        );
        assert_eq!(s.distribution, Some(DistributionKind::Beckmann));
        assert!(Specialization::GENERIC.serves(&s));
        assert!(s.serves_material(&diffuse) && s.serves_material(&cond));
        assert!(!s.serves_material(&pack(r#"{"bsdf":"conductor","distribution":"ggx"}"#)));
        assert!(!s.serves_material(&pack(r#"{"bsdf":"plastic","distribution":"beckmann"}"#)));
        let c = s.constants();
        assert_eq!(c[0], ("BSDF_KINDS", 5.0));
        assert_eq!(c[1], ("DISTRIBUTION", 0.0));
    }
}
