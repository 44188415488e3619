//! The plot panel: BRDF slice (polar), directional albedo with and without multiscatter, and
//! the D, G, F curves, all from [`crate::curves`]. Curves are cached per (material, incidence
//! angle, scale): a frame whose inputs did not change draws the cached points. The "Error"
//! plot draws the raster-vs-path-traced error curve the app collects ([`ErrorSeries`]).

use crate::compare::ErrorSeries;
use crate::curves::{self, Curves};
use eframe::egui;
use egui::{Color32, Slider, Ui};
use egui_plot::{Legend, Line, Plot, PlotPoints};
use serde::{Deserialize, Serialize};
use specula_brdf::MaterialDesc;

/// Which plot is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlotKind {
    #[default]
    Slice,
    Albedo,
    Distribution,
    Masking,
    Fresnel,
    /// Raster vs path traced relative RMSE of the current view ([`crate::compare`]).
    Error,
}

/// Persisted plot settings and the transient cache.
#[derive(Serialize, Deserialize)]
#[serde(default)]
pub struct PlotsPanel {
    pub kind: PlotKind,
    /// Light elevation of the slice, degrees from the normal.
    pub theta_i: f32,
    pub log_scale: bool,
    #[serde(skip)]
    cache: Option<(String, Curves)>,
    /// How many times the curves were computed (for tests of the cache).
    #[serde(skip)]
    pub computations: u64,
}

impl Default for PlotsPanel {
    fn default() -> Self {
        Self {
            kind: PlotKind::Slice,
            theta_i: 30.0,
            log_scale: true,
            cache: None,
            computations: 0,
        }
    }
}

fn line(name: &str, pts: &[[f64; 2]], color: Color32) -> Line<'static> {
    Line::new(name.to_string(), PlotPoints::from(pts.to_vec())).color(color)
}

impl PlotsPanel {
    /// The curves of `desc`, recomputed only when an input changed.
    pub fn curves(&mut self, desc: &MaterialDesc) -> &Curves {
        let key = format!("{}|{}|{}", desc.to_json(), self.theta_i, self.log_scale);
        if self.cache.as_ref().map(|(k, _)| k) != Some(&key) {
            let c = curves::compute(desc, f64::from(self.theta_i), self.log_scale);
            self.computations += 1;
            self.cache = Some((key, c));
        }
        &self.cache.as_ref().expect("just filled").1
    }

    /// Relative RMSE of the raster view against the progressive path-traced one, vs spp.
    fn error_ui(ui: &mut Ui, error: &ErrorSeries) {
        match error.points.last() {
            Some(p) => ui.label(format!(
                "raster vs path traced: relative RMSE {:.3} at {} spp ({:.1} s); it levels off \
                 at the raster's own error as the path tracer converges",
                p.error, p.spp, p.seconds
            )),
            None => ui.label("raster vs path traced: waiting for both images of this view…"),
        };
        let pts: Vec<[f64; 2]> = error
            .points
            .iter()
            .map(|p| [f64::from(p.spp), p.error])
            .collect();
        Plot::new("plot error")
            .legend(Legend::default())
            .height(ui.available_height().max(120.0))
            .allow_scroll(false)
            .x_axis_label("path-traced spp")
            .include_y(0.0)
            .show(ui, |p| {
                p.line(line(
                    "relative RMSE (raster vs path traced)",
                    &pts,
                    Color32::from_rgb(230, 80, 70),
                ));
            });
    }

    pub fn ui(&mut self, ui: &mut Ui, desc: &MaterialDesc, error: &ErrorSeries) {
        ui.horizontal(|ui| {
            for (k, name) in [
                (PlotKind::Slice, "BRDF slice"),
                (PlotKind::Albedo, "Albedo"),
                (PlotKind::Distribution, "D"),
                (PlotKind::Masking, "G"),
                (PlotKind::Fresnel, "F"),
                (PlotKind::Error, "Raster error"),
            ] {
                ui.selectable_value(&mut self.kind, k, name);
            }
        });
        if self.kind == PlotKind::Slice {
            ui.horizontal(|ui| {
                ui.add(Slider::new(&mut self.theta_i, 0.0..=89.0).text("Incidence θi (°)"));
                ui.checkbox(&mut self.log_scale, "log");
            });
        }
        let kind = self.kind;
        if kind == PlotKind::Error {
            Self::error_ui(ui, error);
            return;
        }
        let c = self.curves(desc).clone();
        let plot = Plot::new(("plot", kind as u8))
            .legend(Legend::default())
            .height(ui.available_height().max(120.0))
            .allow_scroll(false);
        let red = Color32::from_rgb(230, 80, 70);
        let green = Color32::from_rgb(90, 200, 90);
        let blue = Color32::from_rgb(80, 140, 240);
        let grey = Color32::from_gray(200);
        match kind {
            PlotKind::Slice => {
                plot.data_aspect(1.0).show(ui, |p| {
                    p.line(line(
                        "f·cos θi (luminance)",
                        &c.slice,
                        Color32::from_rgb(250, 190, 60),
                    ));
                    // The surface and the light direction.
                    p.line(line("surface", &[[-1.0, 0.0], [1.0, 0.0]], grey));
                    let t = f64::from(self.theta_i).to_radians();
                    p.line(line("light", &[[0.0, 0.0], [-t.sin(), t.cos()]], blue));
                });
            }
            PlotKind::Albedo => {
                plot.x_axis_label("θo (°)")
                    .include_y(0.0)
                    .include_y(1.0)
                    .show(ui, |p| {
                        let single = if desc.multiscatter {
                            "with multiscatter"
                        } else {
                            "single scattering"
                        };
                        p.line(line(single, &c.albedo, blue));
                        if !c.albedo_ms.is_empty() {
                            let other = if desc.multiscatter {
                                "single scattering"
                            } else {
                                "with multiscatter"
                            };
                            p.line(line(other, &c.albedo_ms, green));
                        }
                    });
            }
            PlotKind::Distribution => {
                plot.x_axis_label("θm (°)").show(ui, |p| {
                    p.line(line("D(θm)", &c.d, blue));
                });
            }
            PlotKind::Masking => {
                plot.x_axis_label("θ (°)")
                    .include_y(0.0)
                    .include_y(1.0)
                    .show(ui, |p| {
                        p.line(line("G1(θ)", &c.g1, blue));
                        p.line(line("G2 (mirror, m = n)", &c.g2, green));
                    });
            }
            PlotKind::Fresnel => {
                plot.x_axis_label("θ (°)")
                    .include_y(0.0)
                    .include_y(1.0)
                    .show(ui, |p| {
                        p.line(line("F red", &c.f[0], red));
                        p.line(line("F green", &c.f[1], green));
                        p.line(line("F blue", &c.f[2], blue));
                    });
            }
            PlotKind::Error => {}
        }
    }
}
