//! One summary row per run of a sweep and the files they are written to.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::master::RunOutput;
use crate::report::{write_atomically, ReportError};

use super::grid::Variation;

/// What one run of a sweep is summarised by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    /// The run's index in the sweep (zero-based).
    pub index: usize,
    /// Tip payload `m_p` (kg).
    pub payload: f64,
    /// Link length `L` (m).
    pub length: f64,
    /// Disturbance amplitude `d0` (N m).
    pub d0: f64,
    /// Bending stiffness `EI` (N m^2).
    pub stiffness: f64,
    /// Stiffness-proportional damping `beta_s` (s).
    pub damping: f64,
    /// Communication steps taken.
    pub steps: u64,
    /// `max |e|` after the settle time (rad).
    pub max_abs_e_after_settle: f64,
    /// Measured reaching time `t_reach - t0` (s): from the first communication point to the
    /// first with `|s| <= eps_s` (infinite if never reached).
    pub reaching_time: f64,
    /// The verifier's bound `t_r` on it (s), docs/model.md, section 'Finite-time bounds'.
    pub reaching_time_bound: f64,
    /// `reaching_time <= reaching_time_bound`.
    pub reached_within_bound: bool,
    /// The verifier's checks that held.
    pub checks_held: usize,
    /// The verifier's checks run.
    pub checks_total: usize,
    /// Checks expected to hold that failed.
    pub unexpected_failures: usize,
    /// The run's error when it did not complete (the row's figures are then NaN).
    pub error: Option<String>,
}

fn figure(output: &RunOutput, name: &str) -> f64 {
    output
        .verification
        .figures
        .get(name)
        .copied()
        .unwrap_or(f64::NAN)
}

impl SummaryRow {
    /// The row of a completed run.
    pub fn of_run(index: usize, variation: &Variation, output: &RunOutput) -> Self {
        let checks = &output.verification.checks;
        let reaching_time = figure(output, "reaching_time");
        let reaching_time_bound = figure(output, "reaching_time_bound");
        Self {
            index,
            payload: variation.payload,
            length: variation.length,
            d0: variation.d0,
            stiffness: variation.stiffness,
            damping: variation.damping,
            steps: output.steps,
            max_abs_e_after_settle: figure(output, "max_abs_e_after_settle"),
            reaching_time,
            reaching_time_bound,
            reached_within_bound: reaching_time <= reaching_time_bound,
            checks_held: checks.iter().filter(|c| c.held).count(),
            checks_total: checks.len(),
            unexpected_failures: output.verification.unexpected_failures().len(),
            error: None,
        }
    }

    /// The row of a run that failed with `error`.
    pub fn of_failure(index: usize, variation: &Variation, error: String) -> Self {
        Self {
            index,
            payload: variation.payload,
            length: variation.length,
            d0: variation.d0,
            stiffness: variation.stiffness,
            damping: variation.damping,
            steps: 0,
            max_abs_e_after_settle: f64::NAN,
            reaching_time: f64::NAN,
            reaching_time_bound: f64::NAN,
            reached_within_bound: false,
            checks_held: 0,
            checks_total: 0,
            unexpected_failures: 0,
            error: Some(error),
        }
    }
}

const CSV_HEADER: &str = "index,payload,length,d0,stiffness,damping,steps,max_abs_e_after_settle,\
reaching_time,reaching_time_bound,reached_within_bound,checks_held,checks_total,unexpected_failures,error";

/// The rows as CSV (full precision: Rust's shortest round-trip form); an error's commas and
/// quotes are quoted.
pub fn to_csv(rows: &[SummaryRow]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows {
        let error = r
            .error
            .as_ref()
            .map(|e| format!("\"{}\"", e.replace('"', "\"\"")))
            .unwrap_or_default();
        // Writing into a String cannot fail.
        let _ = writeln!(
            out,
            "{},{:e},{:e},{:e},{:e},{:e},{},{:e},{:e},{:e},{},{},{},{},{error}",
            r.index,
            r.payload,
            r.length,
            r.d0,
            r.stiffness,
            r.damping,
            r.steps,
            r.max_abs_e_after_settle,
            r.reaching_time,
            r.reaching_time_bound,
            r.reached_within_bound,
            r.checks_held,
            r.checks_total,
            r.unexpected_failures
        );
    }
    out
}

/// Writes `<stem>.csv`, `<stem>.json` (an array of the rows; NaN as null) and the summary page
/// `<stem>.html` (pass/fail map and error plots, [`crate::report::sweep`]) into `dir`, each
/// atomically.
pub fn write_summary(dir: &Path, stem: &str, rows: &[SummaryRow]) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    write_atomically(&dir.join(format!("{stem}.csv")), to_csv(rows).as_bytes())?;
    let json = serde_json::to_vec_pretty(rows).map_err(|source| ReportError::Json {
        path: dir.join(format!("{stem}.json")),
        source,
    })?;
    write_atomically(&dir.join(format!("{stem}.json")), &json)?;
    write_atomically(
        &dir.join(format!("{stem}.html")),
        crate::report::sweep::sweep_html(stem, rows).as_bytes(),
    )
}
