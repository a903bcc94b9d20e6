//! The matrix run of `cosim-runner verify`: every scenario run in turn, its result files
//! written into a staging folder beside the output folder, the matrix report (`index.html`,
//! `paper.html`) written over all of them, and the whole staging folder published into the
//! output folder only once every run completed (an interrupted matrix leaves the previous one
//! in place).

use std::path::{Path, PathBuf};

use crate::import::cleanup;
use crate::report::{self, MatrixEntry, ReportError};
use crate::scenario::Scenario;

use super::output::{self, OutputError, StreamedResults};
use super::run::RunOutput;
use super::sink::RowSink;

/// The name of the matrix report in the output folder.
pub const INDEX_HTML: &str = "index.html";

/// Why the matrix's files could not be written (a failed run is the caller's error type).
#[derive(Debug, thiserror::Error)]
pub enum MatrixError {
    /// The matrix's output folder could not be created.
    #[error("{}: cannot create the folder: {source}", path.display())]
    CreateDir {
        /// The output folder.
        path: PathBuf,
        /// What the system reported.
        source: std::io::Error,
    },
    /// The folder the runs are written into before they are moved into place could not be
    /// created.
    #[error("{}: cannot create a staging folder: {source}", path.display())]
    Staging {
        /// The folder the staging folder was to be made in.
        path: PathBuf,
        /// What the system reported.
        source: std::io::Error,
    },
    /// A run's files could not be written or moved into place.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The matrix's index could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// The staging folder beside the output folder, removed with what is in it when dropped, and
/// by the signal thread on SIGINT or SIGTERM while it exists (it is registered with
/// [`cleanup`]).
struct Staging(tempfile::TempDir);

impl Staging {
    /// A new staging folder in `parent`.
    fn create_in(parent: &Path) -> std::io::Result<Self> {
        cleanup::create_registered(
            || {
                tempfile::Builder::new()
                    .prefix(".cosim-runner-verify-")
                    .tempdir_in(parent)
            },
            |dir| dir.path().to_path_buf(),
        )
        .map(Self)
    }

    fn path(&self) -> &Path {
        self.0.path()
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // Removed, then forgotten (the order of `ExtractedArchive`'s drop); the TempDir,
        // dropped after this, finds nothing left to remove.
        let _ = std::fs::remove_dir_all(self.0.path());
        cleanup::unregister(self.0.path());
    }
}

/// What a completed matrix run leaves.
#[derive(Debug)]
pub struct MatrixOutcome {
    /// The matrix report, `out/index.html`.
    pub index: PathBuf,
    /// Every check expected to hold that failed, as `scenario/check`, in the matrix's order.
    pub unexpected: Vec<String>,
}

/// Runs every scenario of `scenarios` with `run`, which hands the rows to the sink it is given
/// (`results.csv` streamed into the staging folder), calls `done` after each (an error of
/// `done`, such as output that cannot be written, ends the matrix as a failed run does),
/// writes each one's result files into `out/<scenario name>/` and the matrix report into
/// `out/index.html`.
/// Nothing in `out` changes unless every run completed.
pub fn run_matrix<E: From<MatrixError>>(
    scenarios: &[Scenario],
    out: &Path,
    mut run: impl FnMut(&Scenario, &mut dyn RowSink) -> Result<RunOutput, E>,
    mut done: impl FnMut(&Scenario, &RunOutput) -> Result<(), E>,
) -> Result<MatrixOutcome, E> {
    // A folder the matrix could not be published into is refused before the first run.
    report::atomic::check_output_folder(out).map_err(MatrixError::from)?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|source| MatrixError::CreateDir {
        path: parent.clone(),
        source,
    })?;
    let staging = Staging::create_in(&parent).map_err(|source| MatrixError::Staging {
        path: parent.clone(),
        source,
    })?;
    let mut entries = Vec::with_capacity(scenarios.len());
    let mut unexpected = Vec::new();
    for scenario in scenarios {
        let mut results = StreamedResults::new(&staging.path().join(&scenario.name));
        let result = run(scenario, &mut results)?;
        results
            .finish(scenario, &result)
            .map_err(MatrixError::from)?;
        done(scenario, &result)?;
        for check in result.verification.unexpected_failures() {
            unexpected.push(format!("{}/{}", scenario.name, check.name));
        }
        entries.push(MatrixEntry {
            scenario_name: scenario.name.clone(),
            description: output::description(scenario, &result),
            paper_claim: scenario.paper_claim.clone(),
            verification: result.verification,
            report_file: format!("{}/{}", scenario.name, output::REPORT_HTML),
        });
    }
    report::write_matrix_report(&staging.path().join(INDEX_HTML), &entries)
        .map_err(MatrixError::from)?;
    {
        // SIGINT or SIGTERM from here on waits until the whole matrix is in place.
        let _publishing = cleanup::publishing();
        output::publish(staging.path(), out).map_err(MatrixError::from)?;
    }
    Ok(MatrixOutcome {
        index: out.join(INDEX_HTML),
        unexpected,
    })
}
