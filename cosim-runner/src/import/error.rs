//! [`FmiError`]: why a call into an FMU instance failed, naming the FMI function and
//! the instance, with the FMU's last log lines.

use super::binding::Status;
use super::logger::LogLine;

/// Errors of calls into an instance. Each names the FMI function and the
/// instance; status errors carry the FMU's last log lines.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FmiError {
    /// The FMU returned a status other than `fmi2OK` and `fmi2Warning` (or a value outside
    /// `fmi2Status`) where the caller needs success.
    #[error("{function} of instance \"{instance}\" returned {status}{}", log_tail(.log))]
    Status {
        /// The FMI function called, for example `fmi2DoStep`.
        function: &'static str,
        /// The instance name given to `fmi2Instantiate`.
        instance: String,
        /// What the function returned.
        status: Status,
        /// The instance's most recent log lines when it returned, oldest first.
        log: Vec<LogLine>,
    },
    /// The import layer did not call the FMU because the call would break the standard: an
    /// earlier `fmi2Fatal` or `fmi2Error`, arrays of different lengths, a string with a NUL
    /// byte, a state of another instance, or a capability the model description does not
    /// declare.
    #[error("{function} of instance \"{instance}\" was not called: {reason}")]
    Refused {
        /// The FMI function that was not called.
        function: &'static str,
        /// The instance name (given, or to be given, to `fmi2Instantiate`).
        instance: String,
        /// Why the call was not made.
        reason: String,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error("fmi2Instantiate of instance \"{instance}\" failed (returned NULL){}", log_tail(.log))]
    InstantiateFailed {
        /// The instance name passed to `fmi2Instantiate`.
        instance: String,
        /// What the FMU logged during the call, oldest first.
        log: Vec<LogLine>,
    },
}

impl FmiError {
    /// The FMI function concerned.
    pub fn function(&self) -> &'static str {
        match self {
            Self::Status { function, .. } | Self::Refused { function, .. } => function,
            Self::InstantiateFailed { .. } => "fmi2Instantiate",
        }
    }

    /// The status the FMU returned, if it was called and returned one.
    pub fn status(&self) -> Option<Status> {
        match self {
            Self::Status { status, .. } => Some(*status),
            _ => None,
        }
    }

    /// The FMU's last log lines at the time of the error.
    pub fn log(&self) -> &[LogLine] {
        match self {
            Self::Status { log, .. } | Self::InstantiateFailed { log, .. } => log,
            Self::Refused { .. } => &[],
        }
    }
}

fn log_tail(log: &[LogLine]) -> String {
    if log.is_empty() {
        return String::new();
    }
    let lines: Vec<String> = log.iter().map(|l| format!("\n  {l}")).collect();
    format!("; last FMU log lines:{}", lines.concat())
}
