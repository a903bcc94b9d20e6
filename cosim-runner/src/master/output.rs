//! Writing a run's results: `results.csv`, `verification.json` and `report.html` into one
//! folder, only once the run has completed, each file atomically.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::report::{self, Provenance, ReportError, Series};
use crate::scenario::{Coupling, Scenario};

use super::run::RunOutput;

pub const RESULTS_CSV: &str = "results.csv";
pub const VERIFICATION_JSON: &str = "verification.json";
pub const REPORT_HTML: &str = "report.html";

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{}: cannot create the folder: {source}", path.display())]
    CreateDir { path: PathBuf, source: io::Error },
    #[error("{}: cannot move into place: {source}", path.display())]
    Move { path: PathBuf, source: io::Error },
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// `text` with every `h = <number> s` that names another step than `step` set to `step`
/// (a built-in description states its own step, which `--step` may have changed).
fn with_step(text: &str, step: f64) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("h = ") {
        let (before, after) = rest.split_at(at + 4);
        out.push_str(before);
        let end = after.find(" s").unwrap_or(0);
        match after[..end].parse::<f64>() {
            Ok(stated) if end > 0 && stated != step => {
                out.push_str(&report::html::step_text(step));
                rest = &after[end..];
            }
            _ => rest = after,
        }
    }
    out.push_str(rest);
    out
}

/// The description shown in the report: the scenario's with the step actually run, the
/// coupling, step and horizon of the run, and the divergence finding if any.
pub fn description(scenario: &Scenario, output: &RunOutput) -> String {
    let mut text = format!(
        "{} Run: {} coupling, h = {} s, from {} s to {} s.",
        with_step(&scenario.description, scenario.step),
        match scenario.coupling {
            Coupling::GaussSeidel => "Gauss-Seidel",
            Coupling::Jacobi => "Jacobi",
        },
        report::html::step_text(scenario.step),
        scenario.start,
        scenario.stop
    );
    if let Some(finding) = &output.divergence {
        text.push_str(&format!(
            " Finding: the run stopped early as expected: {finding}"
        ));
    }
    text.trim_start().to_string()
}

/// Writes the three result files of one run into `dir` (created if needed); returns the path
/// of the report.
pub fn write_run(
    dir: &Path,
    scenario: &Scenario,
    output: &RunOutput,
) -> Result<PathBuf, OutputError> {
    fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let series = Series {
        columns: &output.columns,
        rows: &output.rows,
    };
    let provenance = Provenance::of_run(scenario)?;
    report::write_results_csv(&dir.join(RESULTS_CSV), &series)?;
    report::write_verification_json(
        &dir.join(VERIFICATION_JSON),
        &scenario.name,
        &output.verification,
        &provenance,
    )?;
    let report = dir.join(REPORT_HTML);
    report::write_report_html(
        &report,
        &scenario.name,
        &description(scenario, output),
        &series,
        &output.verification,
        &provenance,
    )?;
    Ok(report)
}

/// Moves every entry of `staging` into `out` (created if needed), replacing entries of the same
/// name.
pub fn publish(staging: &Path, out: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(out).map_err(|source| OutputError::CreateDir {
        path: out.to_path_buf(),
        source,
    })?;
    let entries = fs::read_dir(staging).map_err(|source| OutputError::Move {
        path: staging.to_path_buf(),
        source,
    })?;
    for entry in entries {
        let entry = entry.map_err(|source| OutputError::Move {
            path: staging.to_path_buf(),
            source,
        })?;
        let target = out.join(entry.file_name());
        if target.is_dir() {
            fs::remove_dir_all(&target).map_err(|source| OutputError::Move {
                path: target.clone(),
                source,
            })?;
        }
        fs::rename(entry.path(), &target).map_err(|source| OutputError::Move {
            path: target.clone(),
            source,
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::with_step;

    #[test]
    fn a_stated_step_becomes_the_step_run() {
        assert_eq!(
            with_step("N = 1, h = 1e-4 s. Sampling h = 1e-4 s.", 5e-4),
            "N = 1, h = 5e-4 s. Sampling h = 5e-4 s."
        );
        assert_eq!(with_step("h = 0.001 s", 1e-3), "h = 0.001 s");
        assert_eq!(with_step("with h = k s", 1e-3), "with h = k s");
        assert_eq!(with_step("ends with h = ", 1e-3), "ends with h = ");
    }
}
