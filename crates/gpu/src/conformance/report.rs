//! Conformance report: per-model statistics, the pass rule and the fixed-width table.

use super::cases::SWEEP_COS;
use super::compare::{
    ANGLE_TOLERANCE, MAX_TIE_FRACTION, TAIL, TIE_EPS, TOLERANCE, ZERO_FLOOR, max_ties,
};
use crate::buffer::TimingSource;

/// The worst record of a model, for diagnosis.
#[derive(Clone, Debug, Default)]
pub struct Worst {
    pub error: f64,
    pub what: String,
}

/// One stability-sweep cell (α index, cos θo index).
#[derive(Clone, Copy, Debug, Default)]
pub struct Cell {
    /// Worst value error in the cell (angles in units of [`ANGLE_TOLERANCE`]·[`TOLERANCE`]).
    pub worst: f64,
    /// Non-finite GPU outputs in the cell.
    pub nonfinite: u32,
    /// Records in the cell.
    pub records: u32,
}

/// Per-model results.
#[derive(Clone, Debug, Default)]
pub struct ModelStats {
    pub name: String,
    pub cases: usize,
    /// Largest relative error of f (values not both at or below [`ZERO_FLOOR`]).
    pub max_rel_f: f64,
    /// Largest absolute error of f.
    pub max_abs_f: f64,
    pub max_rel_pdf: f64,
    pub max_abs_pdf: f64,
    /// Largest relative error of the values in ([`ZERO_FLOOR`], [`TAIL`]] (lobe tails).
    pub max_rel_tail: f64,
    /// Values in ([`ZERO_FLOOR`], [`TAIL`]] compared.
    pub tail_values: usize,
    /// Records with a GPU result (every record of `cases` and `specialized_records` once).
    pub compared: usize,
    /// Records without a GPU result, or results without a record (a short or long result
    /// vector).
    pub missing: usize,
    /// Largest tolerance metric (relative above the floor, absolute below) of any value.
    pub max_err: f64,
    /// Largest angle between sampled directions, radians.
    pub max_angle: f64,
    /// Decisions (valid / flags / support) that differ away from ties.
    pub decision_mismatches: usize,
    /// Decisions that differ at a tie (excused up to [`max_ties`] of `compared`).
    pub ties: usize,
    pub nonfinite_gpu: usize,
    /// Records the kernel never wrote (still the sentinel).
    pub unwritten: usize,
    /// Records of a kind compiled out that did not come back as f = 0, pdf = 0, no sample.
    pub excluded_mismatches: usize,
    /// Pipelines (specialisations) this model ran through.
    pub specializations: usize,
    /// Records evaluated by the specialised pipelines (on top of `cases`).
    pub specialized_records: usize,
    pub nonfinite_cpu: usize,
    /// Records per second, millions (one record = eval + pdf + sample).
    pub gpu_mevals: f64,
    pub cpu_mevals: f64,
    pub timing: Option<TimingSource>,
    pub worst: Worst,
    /// Stability sweep cells, `[alpha][cos]`.
    pub cells: Vec<[Cell; SWEEP_COS.len()]>,
}

impl ModelStats {
    /// True when every tolerance holds.
    pub fn passed(&self) -> bool {
        self.max_err <= TOLERANCE
            && self.max_angle <= ANGLE_TOLERANCE
            && self.decision_mismatches == 0
            && self.ties <= max_ties(self.compared)
            && self.missing == 0
            && self.nonfinite_gpu == 0
            && self.unwritten == 0
            && self.excluded_mismatches == 0
    }
}

/// A full conformance run.
#[derive(Clone, Debug)]
pub struct Report {
    pub adapter: String,
    pub models: Vec<ModelStats>,
}

impl Report {
    /// True when every model passed.
    pub fn passed(&self) -> bool {
        self.models.iter().all(ModelStats::passed)
    }

    /// The per-model table as fixed-width text.
    pub fn table(&self) -> String {
        let mut s = format!("conformance on {}\n", self.adapter);
        s.push_str(&format!(
            "{:<20} {:>8} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>5} {:>5} {:>7} {:>7} {:>8} {:>8}  {}\n",
            "model",
            "cases",
            "specs",
            "rel f",
            "rel tail",
            "abs f",
            "rel pdf",
            "abs pdf",
            "angle",
            "dec",
            "ties",
            "nf gpu",
            "nf cpu",
            "GPU Me/s",
            "CPU Me/s",
            "result"
        ));
        for m in &self.models {
            s.push_str(&format!(
                "{:<20} {:>8} {:>5} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>5} {:>5} {:>7} {:>7} {:>8.2} {:>8.2}  {}\n",
                m.name,
                m.cases,
                m.specializations,
                m.max_rel_f,
                m.max_rel_tail,
                m.max_abs_f,
                m.max_rel_pdf,
                m.max_abs_pdf,
                m.max_angle,
                m.decision_mismatches,
                m.ties,
                m.nonfinite_gpu,
                m.nonfinite_cpu,
                m.gpu_mevals,
                m.cpu_mevals,
                if m.passed() { "ok".to_string() } else { format!("FAIL (worst: {})", m.worst.what) }
            ));
        }
        s.push_str(&format!(
            "tolerances: value {TOLERANCE:e} relative (values at or below {ZERO_FLOOR:e} count as \
             zero; rel tail = values in ({ZERO_FLOOR:e}, {TAIL:e}]), direction {ANGLE_TOLERANCE:e} \
             rad, ties at ±{TIE_EPS:e} (at most {MAX_TIE_FRACTION:e} of the records); specs = \
             pipelines run (specialisations); dec = decision mismatches, nf = non-finite outputs\n"
        ));
        s
    }
}
