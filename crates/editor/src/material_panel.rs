//! The material panel: every field of the material schema, with widget ranges taken from the
//! schema's own constants (`ALPHA_MAX`, `IOR_RANGE`, `K_MAX`, `SIGMA_MAX`), so a value outside
//! the schema cannot be entered. The panel edits a candidate copy; the app accepts it only if
//! [`validate`] (the crate's own parser) accepts it, so cross-field rules have one definition too.

use eframe::egui;
use egui::{ComboBox, DragValue, Slider, Ui};
use serde::{Deserialize, Serialize};
use specula_brdf::conductor::METALS;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::masking::Masking;
use specula_brdf::material::{ALPHA_MAX, IOR_RANGE, K_MAX, SIGMA_MAX};
use specula_brdf::microfacet::{DistributionKind, LambdaMode, SamplingMode};
use specula_brdf::{BsdfKind, MaterialDesc, MaterialError};

/// Runs a candidate through the schema's validation (the same parser as `specula eval`).
pub fn validate(desc: &MaterialDesc) -> Result<MaterialDesc, MaterialError> {
    MaterialDesc::from_json(&desc.to_json())
}

/// Common indices of refraction (at ~589 nm).
pub const IOR_PRESETS: &[(&str, f32)] = &[
    ("Vacuum / air", 1.0),
    ("Water", 1.333),
    ("Acrylic", 1.49),
    ("Glass (crown)", 1.5),
    ("Glass (flint)", 1.62),
    ("Sapphire", 1.77),
    ("Diamond", 2.42),
];

/// How roughness is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RoughnessView {
    /// The microfacet width α.
    #[default]
    Alpha,
    /// glTF perceptual roughness r, α = r².
    Perceptual,
}

/// A conductor's complex IOR source.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ConductorSource {
    Metal,
    Custom,
    Ideal,
}

/// Panel state that persists (view choices, not the material).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct MaterialPanel {
    pub roughness_view: RoughnessView,
}

fn model_name(k: BsdfKind) -> &'static str {
    match k {
        BsdfKind::Diffuse => "Diffuse (Lambert)",
        BsdfKind::OrenNayar => "Oren–Nayar",
        BsdfKind::Conductor => "Conductor",
        BsdfKind::Dielectric => "Dielectric",
        BsdfKind::Plastic => "Plastic",
    }
}

fn distribution_name(k: DistributionKind) -> &'static str {
    match k {
        DistributionKind::Ggx => "GGX",
        DistributionKind::Beckmann => "Beckmann",
        DistributionKind::Blinn => "Blinn–Phong",
    }
}

fn masking_name(m: Masking) -> &'static str {
    match m {
        Masking::SmithCorrelated => "Smith height-correlated",
        Masking::SmithSeparable => "Smith separable",
        Masking::VCavity => "V-cavity",
    }
}

fn fresnel_name(f: FresnelMode) -> &'static str {
    match f {
        FresnelMode::Exact => "Exact",
        FresnelMode::Schlick => "Schlick",
        FresnelMode::None => "None (F = 1)",
    }
}

/// A combo box over a closed set of values.
fn combo<T: Copy + PartialEq>(
    ui: &mut Ui,
    label: &str,
    value: &mut T,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) {
    ComboBox::from_label(label)
        .selected_text(name(*value))
        .show_ui(ui, |ui| {
            for &v in all {
                ui.selectable_value(value, v, name(v));
            }
        });
}

/// An RGB triple of DragValues in `range`, labelled `label`.
fn rgb_drag(ui: &mut Ui, label: &str, v: &mut [f32; 3], lo: f32, hi: f32) {
    ui.horizontal(|ui| {
        let l = ui.label(label);
        for (c, name) in v.iter_mut().zip(["R", "G", "B"]) {
            ui.add(
                DragValue::new(c)
                    .range(lo..=hi)
                    .speed(0.01)
                    .max_decimals(4)
                    .prefix(format!("{name} ")),
            )
            .labelled_by(l.id);
        }
    });
}

impl MaterialPanel {
    /// Draws the panel over a candidate copy of the material.
    pub fn ui(&mut self, ui: &mut Ui, d: &mut MaterialDesc) {
        let before_kind = d.bsdf;
        combo(
            ui,
            "Model",
            &mut d.bsdf,
            &[
                BsdfKind::Diffuse,
                BsdfKind::OrenNayar,
                BsdfKind::Conductor,
                BsdfKind::Dielectric,
                BsdfKind::Plastic,
            ],
            model_name,
        );
        if d.bsdf != before_kind {
            // Keep the candidate valid: energy compensation exists for conductors only.
            if d.bsdf != BsdfKind::Conductor {
                d.multiscatter = false;
            }
            if d.bsdf == BsdfKind::Conductor
                && d.fresnel == FresnelMode::Exact
                && d.metal.is_none()
                && d.eta.is_none()
            {
                d.reflectance = None;
            }
        }
        if d.uses_microfacet() {
            ui.separator();
            self.microfacet_ui(ui, d);
        }
        match d.bsdf {
            BsdfKind::Conductor => {
                ui.separator();
                conductor_ui(ui, d);
            }
            BsdfKind::Dielectric | BsdfKind::Plastic => {
                ui.separator();
                fresnel_combo(ui, d);
                ior_ui(ui, d);
            }
            BsdfKind::Diffuse | BsdfKind::OrenNayar => {}
        }
        if matches!(
            d.bsdf,
            BsdfKind::Diffuse | BsdfKind::OrenNayar | BsdfKind::Plastic
        ) {
            ui.separator();
            base_colour_ui(ui, d, "Base colour");
        }
        if d.bsdf == BsdfKind::OrenNayar {
            ui.add(
                Slider::new(&mut d.sigma, 0.0..=SIGMA_MAX)
                    .text("Oren–Nayar σ (rad)")
                    .max_decimals(3),
            );
        }
    }

    fn microfacet_ui(&mut self, ui: &mut Ui, d: &mut MaterialDesc) {
        combo(
            ui,
            "Distribution",
            &mut d.distribution,
            &[
                DistributionKind::Ggx,
                DistributionKind::Beckmann,
                DistributionKind::Blinn,
            ],
            distribution_name,
        );
        combo(
            ui,
            "Masking",
            &mut d.masking,
            &[
                Masking::SmithCorrelated,
                Masking::SmithSeparable,
                Masking::VCavity,
            ],
            masking_name,
        );
        ui.horizontal(|ui| {
            ui.label("Roughness view");
            ui.selectable_value(&mut self.roughness_view, RoughnessView::Alpha, "α");
            ui.selectable_value(
                &mut self.roughness_view,
                RoughnessView::Perceptual,
                "glTF r (α = r²)",
            );
        });
        let blinn = d.distribution == DistributionKind::Blinn;
        let mut aniso = d.alpha[0] != d.alpha[1];
        ui.add_enabled_ui(!blinn, |ui| {
            ui.checkbox(&mut aniso, "Anisotropic (αx ≠ αy)")
                .on_disabled_hover_text("Blinn–Phong is isotropic");
        });
        if blinn || !aniso {
            let a = d.alpha[0];
            d.alpha = [a, a];
        }
        let axes: &[(usize, &str, &str)] = if blinn || !aniso {
            &[(0, "Roughness α", "Roughness r")]
        } else {
            &[(0, "αx", "rx"), (1, "αy", "ry")]
        };
        for &(i, alpha_label, r_label) in axes {
            match self.roughness_view {
                RoughnessView::Alpha => {
                    ui.horizontal(|ui| {
                        // The slider covers the useful [0, 1]; the drag value the schema's range.
                        ui.add(Slider::new(&mut d.alpha[i], 0.0..=1.0).text(alpha_label));
                        ui.add(
                            DragValue::new(&mut d.alpha[i])
                                .range(0.0..=ALPHA_MAX)
                                .speed(0.005)
                                .max_decimals(4),
                        )
                        .on_hover_text(format!("0 ≤ α ≤ {ALPHA_MAX}"));
                    });
                }
                RoughnessView::Perceptual => {
                    let mut r = d.alpha[i].max(0.0).sqrt();
                    let old = r;
                    ui.horizontal(|ui| {
                        ui.add(Slider::new(&mut r, 0.0..=1.0).text(r_label));
                        ui.label(format!("α = {:.4}", d.alpha[i]));
                    });
                    if r != old {
                        d.alpha[i] = (r * r).min(ALPHA_MAX);
                    }
                }
            }
        }
        if !aniso {
            d.alpha[1] = d.alpha[0];
        }
        ui.collapsing("Advanced", |ui| {
            combo(
                ui,
                "Λ",
                &mut d.lambda,
                &[LambdaMode::Exact, LambdaMode::Walter],
                |l| match l {
                    LambdaMode::Exact => "Exact",
                    LambdaMode::Walter => "Walter's fit",
                },
            );
            combo(
                ui,
                "Sampling",
                &mut d.sampling,
                &[SamplingMode::Visible, SamplingMode::Full],
                |s| match s {
                    SamplingMode::Visible => "Visible normals",
                    SamplingMode::Full => "Full NDF",
                },
            );
        });
    }
}

fn fresnel_combo(ui: &mut Ui, d: &mut MaterialDesc) {
    combo(
        ui,
        "Fresnel",
        &mut d.fresnel,
        &[FresnelMode::Exact, FresnelMode::Schlick, FresnelMode::None],
        fresnel_name,
    );
}

fn ior_ui(ui: &mut Ui, d: &mut MaterialDesc) {
    for (label, v) in [
        ("Interior IOR", &mut d.int_ior),
        ("Exterior IOR", &mut d.ext_ior),
    ] {
        ui.horizontal(|ui| {
            let l = ui.label(label);
            ui.add(
                DragValue::new(v)
                    .range(IOR_RANGE.0..=IOR_RANGE.1)
                    .speed(0.005)
                    .max_decimals(4),
            )
            .labelled_by(l.id);
            ui.menu_button("Presets", |ui| {
                for &(name, ior) in IOR_PRESETS {
                    if ui.button(format!("{name} ({ior})")).clicked() {
                        *v = ior;
                        ui.close();
                    }
                }
            });
        });
    }
}

fn base_colour_ui(ui: &mut Ui, d: &mut MaterialDesc, label: &str) {
    let mut c = d
        .reflectance
        .unwrap_or([specula_brdf::material::DEFAULT_REFLECTANCE; 3]);
    let old = c;
    ui.horizontal(|ui| {
        ui.label(label);
        ui.color_edit_button_rgb(&mut c);
    });
    rgb_drag(ui, "Linear RGB", &mut c, 0.0, 1.0);
    if c != old {
        d.reflectance = Some(c);
    }
}

fn conductor_ui(ui: &mut Ui, d: &mut MaterialDesc) {
    let before_fresnel = d.fresnel;
    fresnel_combo(ui, d);
    if before_fresnel == FresnelMode::Schlick && d.fresnel != FresnelMode::Schlick {
        // A conductor's reflectance is Schlick's F0 only.
        d.reflectance = None;
    }
    let mut source = if d.metal.is_some() {
        ConductorSource::Metal
    } else if d.eta.is_some() {
        ConductorSource::Custom
    } else {
        ConductorSource::Ideal
    };
    let old = source;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut source, ConductorSource::Metal, "Metal");
        ui.selectable_value(&mut source, ConductorSource::Custom, "Custom η, k");
        ui.selectable_value(&mut source, ConductorSource::Ideal, "Ideal (F = 1)");
    });
    if source != old {
        match source {
            ConductorSource::Metal => {
                d.metal = Some(d.metal.clone().unwrap_or_else(|| "Au".into()));
                d.eta = None;
                d.k = None;
            }
            ConductorSource::Custom => {
                // Start from the current metal's constants, if any.
                let (e, k) = d
                    .metal
                    .as_deref()
                    .and_then(specula_brdf::conductor::metal)
                    .map_or(([1.5; 3], [3.0; 3]), |(e, k)| (e.to_array(), k.to_array()));
                d.metal = None;
                d.eta = Some(e);
                d.k = Some(k);
            }
            ConductorSource::Ideal => {
                d.metal = None;
                d.eta = None;
                d.k = None;
            }
        }
    }
    match source {
        ConductorSource::Metal => {
            let mut m = d.metal.clone().unwrap_or_else(|| "Au".into());
            ComboBox::from_label("Metal")
                .selected_text(m.clone())
                .show_ui(ui, |ui| {
                    for (name, _, _) in METALS {
                        ui.selectable_value(&mut m, (*name).to_string(), *name);
                    }
                });
            d.metal = Some(m);
        }
        ConductorSource::Custom => {
            let mut e = d.eta.unwrap_or([1.5; 3]);
            let mut k = d.k.unwrap_or([3.0; 3]);
            rgb_drag(ui, "η", &mut e, IOR_RANGE.0, IOR_RANGE.1);
            rgb_drag(ui, "k", &mut k, 0.0, K_MAX);
            d.eta = Some(e);
            d.k = Some(k);
        }
        ConductorSource::Ideal => {}
    }
    if d.fresnel == FresnelMode::Schlick {
        base_colour_ui(ui, d, "F0 (Schlick)");
    }
    ui.horizontal(|ui| {
        let l = ui.label("Exterior IOR");
        ui.add(
            DragValue::new(&mut d.ext_ior)
                .range(IOR_RANGE.0..=IOR_RANGE.1)
                .speed(0.005),
        )
        .labelled_by(l.id);
    });
    ui.checkbox(&mut d.multiscatter, "Multiscatter (Kulla–Conty)");
}
