//! The "Simplify (tol)" toggle (issue 11): `specula_brdf::simplify` applied to the edited
//! material, each decision listed with its measured error and the CPU cost per `eval` it was
//! decided by, and the viewport rendering the simplified material (slot A; "Copy A to B" in
//! the A | B split puts the full one beside it).
//!
//! The simplification measures errors over 8 × 96² direction pairs per substitution and times
//! each candidate (`specula_brdf::simplify::measured_cost`): hundreds of ms, so it runs on a
//! thread; one runs at a time, and when it ends on a stale material the next starts for the
//! current one (a drag of a slider does not queue a run per frame).

use eframe::egui;
use egui::Ui;
use serde::{Deserialize, Serialize};
use specula_brdf::MaterialDesc;
use specula_brdf::simplify::{Constraints, STRATA, Simplified, measured_cost, simplify};
use std::sync::mpsc::{Receiver, TryRecvError, channel};
use std::time::{Duration, Instant};

/// Allowed tolerances (the range of `specula simplify --tol`, from a practical floor: below
/// 1e-3 the quadrature's own error decides).
pub const TOL_RANGE: std::ops::RangeInclusive<f64> = 0.001..=1.0;

/// One run's result.
#[derive(Clone, Debug)]
pub struct SimplifyResult {
    pub material: MaterialDesc,
    pub tol: f64,
    pub simplified: Simplified,
    /// Wall time of the run.
    pub seconds: f64,
}

impl SimplifyResult {
    /// CPU ns per `eval` of the full and of the simplified model, as the run measured them
    /// (the first decision's "before", the last accepted decision's "after").
    pub fn cost(&self) -> Option<(f64, f64)> {
        let before = self.simplified.decisions.first()?.cost.0;
        let after = self
            .simplified
            .decisions
            .iter()
            .rev()
            .find(|d| d.accepted)
            .map_or(before, |d| d.cost.1);
        Some((before, after))
    }
}

type Job = (MaterialDesc, f64);

/// A decision's name as shown: egui's default font has no "→" (U+2192), written "->".
pub fn label(change: &str) -> String {
    change.replace('→', "->")
}

/// The toggle, its tolerance and the newest result.
#[derive(Serialize, Deserialize)]
#[serde(default)]
pub struct SimplifyPanel {
    pub enabled: bool,
    pub tol: f64,
    #[serde(skip)]
    pub result: Option<SimplifyResult>,
    #[serde(skip)]
    running: Option<(Job, Receiver<SimplifyResult>)>,
}

impl Default for SimplifyPanel {
    fn default() -> Self {
        Self {
            enabled: false,
            tol: 0.02,
            result: None,
            running: None,
        }
    }
}

impl SimplifyPanel {
    /// Collects a finished run and starts the next when the material or tolerance changed
    /// (call once per frame).
    pub fn update(&mut self, material: &MaterialDesc, ctx: &egui::Context) {
        if !self.enabled {
            return;
        }
        self.tol = self.tol.clamp(*TOL_RANGE.start(), *TOL_RANGE.end());
        if let Some((_, rx)) = &self.running {
            match rx.try_recv() {
                Ok(r) => {
                    self.result = Some(r);
                    self.running = None;
                }
                Err(TryRecvError::Empty) => {}
                Err(TryRecvError::Disconnected) => self.running = None,
            }
        }
        let want = (material.clone(), self.tol);
        let done = self
            .result
            .as_ref()
            .is_some_and(|r| r.material == want.0 && r.tol == want.1);
        if !done && self.running.is_none() {
            let (tx, rx) = channel();
            let job = want.clone();
            let repaint = ctx.clone();
            let spawned = std::thread::Builder::new()
                .name("specula simplify".into())
                .spawn(move || {
                    let t = Instant::now();
                    let simplified = simplify(
                        &job.0,
                        job.1,
                        &Constraints::default(),
                        STRATA,
                        measured_cost,
                    );
                    let _ = tx.send(SimplifyResult {
                        material: job.0,
                        tol: job.1,
                        simplified,
                        seconds: t.elapsed().as_secs_f64(),
                    });
                    repaint.request_repaint();
                });
            if spawned.is_ok() {
                self.running = Some((want, rx));
            }
        }
        if self.running.is_some() {
            ctx.request_repaint_after(Duration::from_millis(100));
        }
    }

    /// The material the viewport renders for `material`: its simplification when the toggle
    /// is on and the run for it (and this tolerance) finished.
    pub fn shown<'a>(&'a self, material: &'a MaterialDesc) -> &'a MaterialDesc {
        match &self.result {
            Some(r) if self.enabled && r.material == *material && r.tol == self.tol => {
                &r.simplified.desc
            }
            _ => material,
        }
    }

    /// True while a run for an older material or tolerance is the newest result.
    pub fn pending(&self) -> bool {
        self.running.is_some()
    }

    pub fn ui(&mut self, ui: &mut Ui, material: &MaterialDesc) {
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.enabled, "Simplify (tol)")
                .on_hover_text(
                    "render the cheapest model within the tolerance of this one \
                     (specula_brdf::simplify: relative L2 of f·cos, or a delta lobe's angular \
                     spread, and the albedo difference)",
                );
            let l = ui.label("Tolerance");
            ui.add(
                egui::DragValue::new(&mut self.tol)
                    .range(TOL_RANGE)
                    .speed(0.001)
                    .max_decimals(3),
            )
            .labelled_by(l.id);
        });
        if !self.enabled {
            return;
        }
        let current = self
            .result
            .as_ref()
            .filter(|r| r.material == *material && r.tol == self.tol);
        let Some(r) = current else {
            ui.label("simplifying…");
            return;
        };
        if r.simplified.decisions.is_empty() {
            ui.label("nothing to simplify for this model");
            return;
        }
        egui::Grid::new("simplify decisions")
            .striped(true)
            .show(ui, |ui| {
                ui.label("substitution");
                ui.label("error");
                ui.label("albedo");
                ui.label("decision");
                ui.end_row();
                for d in &r.simplified.decisions {
                    ui.label(label(d.change));
                    ui.label(if d.change.contains("delta") {
                        format!("{:.1e} rad", d.error.shape)
                    } else {
                        format!("{:.1e}", d.error.shape)
                    });
                    ui.label(format!("{:.1e}", d.error.albedo));
                    ui.label(if d.accepted {
                        format!("kept ({:.1} -> {:.1} ns)", d.cost.0, d.cost.1)
                    } else if d.within(r.tol) {
                        format!("refused: slower ({:.1} -> {:.1} ns)", d.cost.0, d.cost.1)
                    } else {
                        format!("refused: error > {}", r.tol)
                    });
                    ui.end_row();
                }
            });
        if let Some((before, after)) = r.cost() {
            ui.label(format!(
                "CPU eval {before:.1} -> {after:.1} ns ({:.2}x), measured in {:.2} s",
                before / after.max(1e-3),
                r.seconds
            ));
        }
    }
}
