//! Writing a run's results: `results.csv`, `verification.json` and `report.html` into one
//! folder, only once the run has completed, each file atomically.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::report::{self, ReportError, Series};
use crate::scenario::Scenario;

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

/// The description shown in the report: the scenario's, and the divergence finding if any.
pub fn description(scenario: &Scenario, output: &RunOutput) -> String {
    match &output.divergence {
        Some(finding) => format!(
            "{} Finding: the run stopped early as expected: {finding}",
            scenario.description
        ),
        None => scenario.description.clone(),
    }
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
    report::write_results_csv(&dir.join(RESULTS_CSV), &series)?;
    report::write_verification_json(
        &dir.join(VERIFICATION_JSON),
        &scenario.name,
        &output.verification,
    )?;
    let report = dir.join(REPORT_HTML);
    report::write_report_html(
        &report,
        &scenario.name,
        &description(scenario, output),
        &series,
        &output.verification,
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
