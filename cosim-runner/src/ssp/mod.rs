//! SSP 1.0 archives (System Structure and Parameterization): [`mod@read`] turns an `.ssp` into a
//! [`crate::system::System`] and [`mod@write`] writes one (format and limits in docs/systems.md,
//! section 'SSP').
//!
//! What is read: `SystemStructure.ssd` at the archive's root with one `ssd:System` of FMU
//! components (`application/x-fmu-sharedlibrary`, `source` a relative path inside the
//! archive), their connectors, the connections between component connectors, parameter
//! bindings (inline `ssv:ParameterSet` or `.ssv` files in the archive, on the system with
//! names `component.variable` or on a component with its variable names, an optional
//! `prefix`) with Real, Integer and Boolean values, the `DefaultExperiment`'s start and stop
//! time, and the annotation [`ANNOTATION_TYPE`] with the runner's settings (communication
//! step, coupling, output interval, step order, recorded variables, checks), which SSP 1.0
//! has no element for.
//! What is refused, with the file and line: nested systems, signal dictionaries, parameter
//! mappings, connection transformations, connections to the system's own connectors, sources
//! outside the archive, and every name that does not resolve.
//!
//! The archive is extracted with the importer's safety ([`crate::import::archive`]: no path
//! escapes, no links, size and entry limits).

pub mod read;
pub mod write;
pub mod xml;

use std::path::PathBuf;

use crate::import::{ArchiveError, FmuError};

pub use read::{read_ssp, SspSystem};
pub use write::write_ssp;

/// The name of the system structure at the archive's root.
pub const SYSTEM_STRUCTURE: &str = "SystemStructure.ssd";

/// The `type` of the `ssc:Annotation` holding the runner's settings.
pub const ANNOTATION_TYPE: &str = "org.cosim-runner.settings";

/// Errors of reading or writing an SSP archive, one line naming the file (and line) and the
/// culprit.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// The `.ssp` archive could not be opened or extracted safely, or has no
    /// `SystemStructure.ssd` at its root.
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// An FMU of the archive could not be opened.
    #[error(transparent)]
    Fmu(#[from] FmuError),
    /// An `.ssd` or `.ssv` file could not be read, or the `.ssp` being written could not be
    /// created, written or renamed into place.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file read or the `.ssp` archive written.
        file: PathBuf,
        /// The operating system's (or the zip writer's) error.
        source: std::io::Error,
    },
    /// Something in an SSP file at `line`, the culprit named in `message`.
    #[error("{file}:{line}: {message}")]
    At {
        /// `archive.ssp!SystemStructure.ssd` and the like.
        file: String,
        /// The line (one-based) of the element at fault.
        line: usize,
        /// What is wrong there, naming the element, attribute or name.
        message: String,
    },
    /// A problem of the system as a whole (no step size, an FMU whose model description cannot
    /// be read for export).
    #[error("{}: {message}", file.display())]
    Invalid {
        /// The `.ssp` archive read, or (when writing) the FMU of the system at fault.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// What a system needs beyond SSP 1.0's elements, kept as JSON in the annotation
/// [`ANNOTATION_TYPE`] of the `SystemStructureDescription`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunnerSettings {
    /// Communication step \[s\].
    pub step: f64,
    /// [`crate::system::System::coupling`].
    #[serde(default)]
    pub coupling: crate::scenario::Coupling,
    /// A row every this many seconds \[s\] ([`crate::system::System::output_interval`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_interval: Option<f64>,
    /// The Gauss-Seidel step order by component name ([`crate::system::System::order`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<Vec<String>>,
    /// Variables recorded, `"component.variable"` ([`crate::system::System::record`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub record: Vec<String>,
    /// The reference of the plant-side checks ([`crate::system::System::reference`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<crate::system::ReferenceSpec>,
    /// Bounds of the plant-side checks ([`crate::system::System::bounds`]).
    #[serde(default)]
    pub bounds: crate::system::Bounds,
    /// Tolerances and expectations of the checks ([`crate::system::System::checks`]).
    #[serde(default)]
    pub checks: crate::scenario::Checks,
    /// Time \[s\] after which the sliding-phase and tracking checks apply
    /// ([`crate::system::System::settle_time`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle_time: Option<f64>,
}
