//! Errors of the report writers; every variant names the file.

use std::path::PathBuf;

/// Why a result file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Creating, writing, syncing or renaming the file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The result file being written (its final name, not the temporary one).
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The verification could not be serialised.
    #[error("cannot serialise {path}: {source}")]
    Json {
        /// The JSON file being written.
        path: PathBuf,
        /// What serde_json could not serialise.
        #[source]
        source: serde_json::Error,
    },
    /// The series handed in is malformed (the reason says how).
    #[error("cannot write {path}: {reason}")]
    InvalidSeries {
        /// The result file the series was for.
        path: PathBuf,
        /// What is malformed, for example `row 3 has 4 values for 5 columns`.
        reason: String,
    },
    /// An FMU's model description could not be read for the provenance.
    #[error("{path}: cannot read the model description for the provenance: {reason}")]
    Provenance {
        /// The `.fmu` archive whose model description could not be read.
        path: PathBuf,
        /// Why: the file, the zip archive, its `modelDescription.xml` entry or that XML at fault.
        reason: String,
    },
    /// A file the report reads back (a run's results.csv) could not be read.
    #[error("cannot read {path}: {reason}")]
    ReadBack {
        /// The file that could not be read back.
        path: PathBuf,
        /// Why: the operating system's error, or what its content lacks (`no last row`).
        reason: String,
    },
}
