//! Errors of the report writers; every variant names the file.

use std::path::PathBuf;

/// Why a result file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Creating, writing, syncing or renaming the file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The verification could not be serialised.
    #[error("cannot serialise {path}: {source}")]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// The series handed in is malformed (the reason says how).
    #[error("cannot write {path}: {reason}")]
    InvalidSeries { path: PathBuf, reason: String },
    /// An FMU's model description could not be read for the provenance.
    #[error("{path}: cannot read the model description for the provenance: {reason}")]
    Provenance { path: PathBuf, reason: String },
    /// A file the report reads back (a run's results.csv) could not be read.
    #[error("cannot read {path}: {reason}")]
    ReadBack { path: PathBuf, reason: String },
}
