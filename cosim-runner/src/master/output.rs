//! Writing a run's results: `results.csv`, `verification.json` and `report.html` into one
//! folder, each file atomically and only for a run that completed. `results.csv` is either
//! streamed while the run goes ([`StreamedResults`], a [`RowSink`]: a partial file moved into
//! place at the end, removed on failure, and the report drawn from the peak-keeping rows of
//! [`crate::report::series::PeakRows`], which the formatting thread keeps).

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::import::cleanup;
use crate::report::atomic::{sync_folder_of, StagedFile};
use crate::report::csv::{remove_stale_partials, ResultsWriter};
use crate::report::{self, Provenance, ReportError, Series};
use crate::scenario::{Coupling, Scenario};

use super::run::RunOutput;
use super::sink::RowSink;

/// The file name of a run's rows (one column per recorded variable, time first).
pub const RESULTS_CSV: &str = "results.csv";
/// The file name of a run's checks, figures and provenance.
pub const VERIFICATION_JSON: &str = "verification.json";
/// The file name of a run's HTML report with its plots.
pub const REPORT_HTML: &str = "report.html";

/// Why a run's files could not be written; none of them is left partial.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output folder could not be created.
    #[error("{}: cannot create the folder: {source}", path.display())]
    CreateDir {
        /// The output folder.
        path: PathBuf,
        /// What the system reported.
        source: io::Error,
    },
    /// A staged entry could not be moved into the output folder ([`publish`]).
    #[error("{}: cannot move into place: {source}", path.display())]
    Move {
        /// The staging folder that could not be read, or the entry's final name.
        path: PathBuf,
        /// What the system reported.
        source: io::Error,
    },
    /// A file could not be written or synced.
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

/// The error of a thread that stopped by panicking while it staged a file.
fn staging_panicked(path: &Path) -> ReportError {
    ReportError::Io {
        path: path.to_path_buf(),
        source: io::Error::other("the thread staging the file panicked"),
    }
}

/// Renders `verification.json` and `report.html` of a run into `dir` (plots from `series`)
/// and writes and syncs them under temporary names, not yet in place. The JSON is staged on a
/// second thread while the report is rendered and staged, so that its `fsync` overlaps them
/// (inline if no thread can be started).
fn stage_files(
    dir: &Path,
    scenario: &Scenario,
    output: &RunOutput,
    series: &Series,
) -> Result<StagedFiles, OutputError> {
    let provenance = Provenance::of_run(scenario)?;
    let json_path = dir.join(VERIFICATION_JSON);
    let json = report::json::verification_json(&scenario.name, &output.verification, &provenance)
        .map_err(|source| ReportError::Json {
        path: json_path.clone(),
        source,
    })?;
    let report_path = dir.join(REPORT_HTML);
    series.validate(&report_path)?;
    let (json_text, json_at) = (&json, &json_path);
    let stage_json = move || StagedFile::write(json_at, json_text);
    let (staged_json, report) = std::thread::scope(|scope| {
        let json_thread = std::thread::Builder::new()
            .name("stage-json".into())
            .spawn_scoped(scope, stage_json);
        let html = report::html::report_html(
            &scenario.name,
            &description(scenario, output),
            series,
            &output.verification,
            &provenance,
        );
        let report = StagedFile::write(&report_path, html.as_bytes());
        let staged_json = match json_thread {
            Ok(thread) => thread
                .join()
                .unwrap_or_else(|_| Err(staging_panicked(json_at))),
            Err(_) => stage_json(),
        };
        (staged_json, report)
    });
    Ok(StagedFiles {
        json: staged_json?,
        report: report?,
        verification_json: json,
        report_path,
    })
}

/// `verification.json` and `report.html` written and synced, not yet in place.
struct StagedFiles {
    json: StagedFile,
    report: StagedFile,
    /// The text of `verification.json`.
    verification_json: Vec<u8>,
    report_path: PathBuf,
}

/// What [`StreamedResults::finish`] wrote.
#[derive(Debug)]
pub struct FinishedRun {
    /// The path of `report.html`.
    pub report: PathBuf,
    /// The text written to `verification.json`.
    pub verification_json: String,
}

impl StagedFiles {
    /// Moves `verification.json`, then `report.html` into place and syncs their folder once
    /// (with any rename into it before, `results.csv`'s).
    fn persist(self) -> Result<FinishedRun, OutputError> {
        self.json.persist()?;
        self.report.persist()?;
        sync_folder_of(&self.report_path)?;
        Ok(FinishedRun {
            report: self.report_path,
            // serde_json writes UTF-8.
            verification_json: String::from_utf8_lossy(&self.verification_json).into_owned(),
        })
    }
}

/// The result files of one run, with `results.csv` streamed into `dir` while the run goes:
/// hand it to [`super::run_into`] as the sink, then call [`StreamedResults::finish`]. Dropped
/// unfinished (the run failed), it leaves no partial `results.csv`, and no folder it created.
pub struct StreamedResults {
    dir: PathBuf,
    /// The topmost folder this run created, if any (removed again if the run fails).
    created: Option<PathBuf>,
    writer: Option<ResultsWriter>,
}

impl StreamedResults {
    /// Results to be written into `dir` (created when the run begins).
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            created: None,
            writer: None,
        }
    }

    /// Moves `results.csv` into place and writes `verification.json` and `report.html`, whose
    /// plots come from the rows the stream kept; returns the path of the report and the text
    /// of `verification.json`. The two files are rendered, written and synced under temporary
    /// names while the formatting thread writes and syncs the last rows; then `results.csv`,
    /// `verification.json` and `report.html` are moved into place in that order, as before,
    /// and the folder is synced once for the three.
    pub fn finish(
        mut self,
        scenario: &Scenario,
        output: &RunOutput,
    ) -> Result<FinishedRun, OutputError> {
        let (rows, recorded) = self.close_results()?;
        let series = Series {
            columns: &output.columns,
            rows: &rows,
            recorded,
        };
        let files = stage_files(&self.dir, scenario, output, &series)?;
        // SIGINT or SIGTERM from here on waits until all three are in place.
        let _publishing = cleanup::publishing();
        self.move_results_into_place()?;
        files.persist()
    }

    /// Ends the stream (the formatting thread goes on with the last rows) and takes the rows
    /// the stream kept for the report and the number of rows recorded. [`Self::finish`] does
    /// this and the rest for a scenario; a general system's files are written by
    /// [`crate::system::output`], which then calls [`Self::move_results_into_place`].
    pub fn close_results(&mut self) -> Result<(Vec<Vec<f64>>, usize), OutputError> {
        let Some(writer) = self.writer.as_mut() else {
            return Err(OutputError::Report(ReportError::InvalidSeries {
                path: self.dir.join(RESULTS_CSV),
                reason: "the run recorded no rows".to_string(),
            }));
        };
        let kept = writer.close()?;
        let recorded = usize::try_from(writer.rows()).unwrap_or(usize::MAX);
        Ok((kept, recorded))
    }

    /// Waits for the formatting thread and moves the synced `results.csv` into place, without
    /// syncing the folder: the caller moves its other files into it and syncs it once
    /// ([`sync_folder_of`]).
    pub fn move_results_into_place(&mut self) -> Result<(), OutputError> {
        if let Some(writer) = self.writer.take() {
            writer.move_into_place()?;
        }
        self.created = None;
        cleanup::forget_output_folders(&self.dir);
        Ok(())
    }
}

impl RowSink for StreamedResults {
    fn begin(&mut self, columns: &[String], expected_rows: u64) -> Result<(), ReportError> {
        self.created =
            cleanup::create_output_folder(&self.dir).map_err(|source| ReportError::Io {
                path: self.dir.clone(),
                source,
            })?;
        remove_stale_partials(&self.dir);
        self.writer = Some(ResultsWriter::create(
            &self.dir.join(RESULTS_CSV),
            columns,
            expected_rows,
        )?);
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), ReportError> {
        match &mut self.writer {
            Some(writer) => writer.push(row),
            None => Ok(()),
        }
    }
}

impl Drop for StreamedResults {
    fn drop(&mut self) {
        // The writer removes its partial file; then the folders this run created, if empty.
        drop(self.writer.take());
        if let Some(top) = &self.created {
            let mut dir = self.dir.as_path();
            while fs::remove_dir(dir).is_ok() && dir != top {
                match dir.parent() {
                    Some(parent) => dir = parent,
                    None => break,
                }
            }
            cleanup::forget_output_folders(&self.dir);
        }
    }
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
