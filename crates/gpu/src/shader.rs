//! The WGSL shader library and its composition.
//!
//! ## How the shaders are assembled
//! The files under `shaders/` are the single source of truth. They are embedded into this crate
//! with `include_str!` and composed by **fixed concatenation** — no preprocessor, no `#import`:
//!
//! 1. the BRDF library, `shaders/brdf/*.wgsl` in the order of [`BRDF_FILES`]
//!    (frame, special, fresnel, microfacet, masking, reflection, sampling, multiscatter,
//!    lambert, oren_nayar, conductor, dielectric, plastic, bsdf), each preceded by a
//!    `// ---- shaders/brdf/<topic>.wgsl ----` marker line;
//! 2. then one kernel file (e.g. `shaders/conformance.wgsl`) that declares bindings and the
//!    entry point and calls the library (`bsdf_eval`, `bsdf_sample`, `bsdf_pdf`).
//!
//! WGSL module-scope declarations are order independent, so the order only fixes line numbers
//! in diagnostics. Library files therefore declare no bindings and no entry points; kernels
//! declare nothing the library declares. Rust method `Type::name` of `specula-brdf` is the
//! WGSL function `type_name(value, …)`; free functions keep their names.
//!
//! Every composed module is parsed and validated with naga (the unit tests below), so a broken
//! shader fails `cargo test` before any device is involved.
//!
//! ## Specialisation
//! `shaders/brdf/bsdf.wgsl` declares the pipeline-overridable constants `DISTRIBUTION`,
//! `MASKING` and `FRESNEL_MODE`, default [`DYNAMIC`] (read the material). A pipeline built with
//! [`Specialization`] set to a tag uses that tag for every material instead, and the driver
//! folds the other branches away.

use crate::error::GpuError;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::masking::Masking;
use specula_brdf::microfacet::DistributionKind;

macro_rules! wgsl {
    ($path:literal) => {
        ($path, include_str!(concat!("../../../shaders/", $path)))
    };
}

/// The BRDF library files in concatenation order: (path under `shaders/`, source).
pub const BRDF_FILES: [(&str, &str); 14] = [
    wgsl!("brdf/frame.wgsl"),
    wgsl!("brdf/special.wgsl"),
    wgsl!("brdf/fresnel.wgsl"),
    wgsl!("brdf/microfacet.wgsl"),
    wgsl!("brdf/masking.wgsl"),
    wgsl!("brdf/reflection.wgsl"),
    wgsl!("brdf/sampling.wgsl"),
    wgsl!("brdf/multiscatter.wgsl"),
    wgsl!("brdf/lambert.wgsl"),
    wgsl!("brdf/oren_nayar.wgsl"),
    wgsl!("brdf/conductor.wgsl"),
    wgsl!("brdf/dielectric.wgsl"),
    wgsl!("brdf/plastic.wgsl"),
    wgsl!("brdf/bsdf.wgsl"),
];

/// The conformance kernel.
pub const CONFORMANCE_KERNEL: (&str, &str) = wgsl!("conformance.wgsl");

/// The megakernel path tracer (driven by [`crate::pathtrace`]).
pub const PATHTRACE_KERNEL: (&str, &str) = wgsl!("pathtrace.wgsl");

/// The rasterizer's library files after the BRDF library (no bindings, no entry points).
pub const RASTER_LIBRARY: [(&str, &str); 1] = [wgsl!("raster/ibl.wgsl")];

/// The rasterizer's main pass (scene draw + background), driven by [`crate::raster`].
pub const RASTER_KERNEL: (&str, &str) = wgsl!("raster.wgsl");

/// The rasterizer's shadow-map depth pass (standalone: positions only).
pub const RASTER_SHADOW: (&str, &str) = wgsl!("raster_shadow.wgsl");

/// The display transform (twin of `specula_lighting::tonemap`).
pub const TONEMAP_LIBRARY: (&str, &str) = wgsl!("common/tonemap.wgsl");

/// The rasterizer's display pass (exposure, tonemap, sRGB into the caller's texture).
pub const RASTER_DISPLAY: (&str, &str) = wgsl!("raster_display.wgsl");

/// Entry point of [`PATHTRACE_KERNEL`].
pub const PATHTRACE_ENTRY: &str = "pathtrace_main";

/// Entry point of [`CONFORMANCE_KERNEL`].
pub const CONFORMANCE_ENTRY: &str = "conformance_main";

/// Workgroup size of the conformance kernel (`@workgroup_size` in `conformance.wgsl`).
pub const CONFORMANCE_WORKGROUP: u32 = 64;

/// Override value meaning "read the field from the material".
pub const DYNAMIC: u32 = u32::MAX;

/// The BRDF library alone (no bindings, no entry point).
pub fn brdf_library() -> String {
    let mut s = String::new();
    for (path, src) in BRDF_FILES {
        s.push_str("// ---- shaders/");
        s.push_str(path);
        s.push_str(" ----\n");
        s.push_str(src);
        s.push('\n');
    }
    s
}

/// The library followed by one kernel file.
pub fn compose(kernel: (&str, &str)) -> String {
    let mut s = brdf_library();
    s.push_str("// ---- shaders/");
    s.push_str(kernel.0);
    s.push_str(" ----\n");
    s.push_str(kernel.1);
    s
}

/// Files concatenated in order, each after its marker line.
pub fn concat(files: &[(&str, &str)]) -> String {
    let mut s = String::new();
    for (path, src) in files {
        s.push_str("// ---- shaders/");
        s.push_str(path);
        s.push_str(" ----\n");
        s.push_str(src);
        s.push('\n');
    }
    s
}

/// The rasterizer's main-pass module: the BRDF library, [`RASTER_LIBRARY`], [`RASTER_KERNEL`].
pub fn compose_raster() -> String {
    let mut s = brdf_library();
    s.push_str(&concat(&RASTER_LIBRARY));
    s.push_str(&concat(&[RASTER_KERNEL]));
    s
}

/// The display-pass module: the tonemap library, then [`RASTER_DISPLAY`].
pub fn compose_display() -> String {
    concat(&[TONEMAP_LIBRARY, RASTER_DISPLAY])
}

/// Parses and validates a composed module with naga; diagnostics carry line numbers of the
/// composed text (each file starts after its marker line).
pub fn validate(name: &str, source: &str) -> Result<naga::Module, GpuError> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| GpuError::ShaderParse {
        name: name.to_string(),
        message: e.emit_to_string(source),
    })?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| GpuError::ShaderValidation {
        name: name.to_string(),
        message: e.emit_to_string(source),
    })?;
    Ok(module)
}

/// Per-pipeline specialisation: `None` keeps the material's own choice.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Specialization {
    pub distribution: Option<DistributionKind>,
    pub masking: Option<Masking>,
    pub fresnel: Option<FresnelMode>,
}

impl Specialization {
    /// The pipeline-overridable constants for `PipelineCompilationOptions::constants`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let d = self.distribution.map_or(DYNAMIC, |k| match k {
            DistributionKind::Beckmann => 0,
            DistributionKind::Ggx => 1,
            DistributionKind::Blinn => 2,
        });
        let m = self.masking.map_or(DYNAMIC, |m| match m {
            Masking::SmithCorrelated => 0,
            Masking::SmithSeparable => 1,
            Masking::VCavity => 2,
        });
        let f = self.fresnel.map_or(DYNAMIC, |f| match f {
            FresnelMode::Exact => 0,
            FresnelMode::Schlick => 1,
            FresnelMode::None => 2,
        });
        vec![
            ("DISTRIBUTION", f64::from(d)),
            ("MASKING", f64::from(m)),
            ("FRESNEL_MODE", f64::from(f)),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_library_file_names_its_twin() {
        for (path, src) in BRDF_FILES {
            let topic = path.trim_start_matches("brdf/").trim_end_matches(".wgsl");
            let twin = format!("Twin: crates/brdf/src/{topic}.rs");
            assert!(src.contains(&twin), "{path} must name its twin ({twin})");
        }
    }

    #[test]
    fn brdf_library_validates() {
        if let Err(e) = validate("brdf library", &brdf_library()) {
            panic!("{e}");
        }
    }

    #[test]
    fn pathtrace_kernel_validates() {
        let module = match validate("pathtrace", &compose(PATHTRACE_KERNEL)) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        assert!(
            module
                .entry_points
                .iter()
                .any(|e| e.name == PATHTRACE_ENTRY)
        );
    }

    #[test]
    fn raster_modules_validate() {
        for (name, src, entries) in [
            ("raster", compose_raster(), &["raster_vs", "raster_fs", "background_vs", "background_fs"][..]),
            ("raster shadow", concat(&[RASTER_SHADOW]), &["shadow_vs"][..]),
            ("raster display", compose_display(), &["display_vs", "display_fs"][..]),
        ] {
            let module = match validate(name, &src) {
                Ok(m) => m,
                Err(e) => panic!("{e}"),
            };
            for e in entries {
                assert!(module.entry_points.iter().any(|p| p.name == *e), "{name}: {e} missing");
            }
        }
    }

    #[test]
    fn conformance_kernel_validates() {
        let module = match validate("conformance", &compose(CONFORMANCE_KERNEL)) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        assert!(
            module
                .entry_points
                .iter()
                .any(|e| e.name == CONFORMANCE_ENTRY)
        );
        let names: Vec<_> = module
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        for (name, _) in Specialization::default().constants() {
            assert!(names.iter().any(|n| n == name), "override {name} missing");
        }
    }
}
