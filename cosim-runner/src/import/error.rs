//! [`FmiError`]: why a call into an FMU instance failed, naming the FMI function and
//! the instance, with the FMU's last log lines.

use super::binding::Status;
use super::logger::LogLine;

/// Errors of calls into an instance. Each names the FMI function and the
/// instance; status errors carry the FMU's last log lines.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FmiError {
    #[error("{function} of instance \"{instance}\" returned {status}{}", log_tail(.log))]
    Status {
        function: &'static str,
        instance: String,
        status: Status,
        log: Vec<LogLine>,
    },
    #[error("{function} of instance \"{instance}\" was not called: {reason}")]
    Refused {
        function: &'static str,
        instance: String,
        reason: String,
    },
    #[error("fmi2Instantiate of instance \"{instance}\" failed (returned NULL){}", log_tail(.log))]
    InstantiateFailed { instance: String, log: Vec<LogLine> },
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
