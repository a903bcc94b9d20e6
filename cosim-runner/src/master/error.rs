//! Errors of a co-simulation run. Each names what is at fault (the FMU file and variable, or the
//! FMU file and FMI function) in one line.

use std::fmt;
use std::path::PathBuf;

use crate::import::{FmiError, FmuError};
use crate::report::ReportError;

/// Where in the scenario a variable is used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Usage {
    Connection {
        from: String,
        to: String,
    },
    Parameter,
    Record,
    /// Read at every communication point to feed the verifier.
    Observed,
}

impl fmt::Display for Usage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Connection { from, to } => write!(f, "connection {from} -> {to}"),
            Self::Parameter => f.write_str("parameter"),
            Self::Record => f.write_str("recorded variable"),
            Self::Observed => f.write_str("observed by the verifier"),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error(transparent)]
    Open(#[from] FmuError),
    /// Recording the rows failed (`results.csv` could not be written).
    #[error(transparent)]
    Recording(#[from] ReportError),
    #[error("scenario \"{scenario}\": {field}: {reason}")]
    Scenario {
        scenario: String,
        field: &'static str,
        reason: String,
    },
    #[error("{usage}: \"{endpoint}\" does not start with \"plant.\" or \"controller.\"")]
    BadEndpoint { endpoint: String, usage: Usage },
    #[error("{}: variable \"{name}\" ({usage}): {reason}", fmu.display())]
    Variable {
        fmu: PathBuf,
        name: String,
        usage: Usage,
        reason: String,
    },
    #[error("{usage}: {reason}")]
    Connection { usage: Usage, reason: String },
    #[error("{}: {reason}", fmu.display())]
    Capability { fmu: PathBuf, reason: String },
    #[error("{}: {}", fmu.display(), one_line(.source))]
    Fmi { fmu: PathBuf, source: FmiError },
    #[error(
        "{}: fmi2DoStep of instance \"{instance}\" returned fmi2Discard for the step from t = {time} \
         by {step} (last successful time {last_successful_time}{}){}",
        fmu.display(),
        if *.terminated { ", terminated" } else { "" },
        message.as_ref().map(|m| format!(": {m}")).unwrap_or_default()
    )]
    Discarded {
        fmu: PathBuf,
        instance: String,
        time: f64,
        step: f64,
        last_successful_time: f64,
        terminated: bool,
        /// The FMU's last log message about it.
        message: Option<String>,
    },
    #[error(
        "{}: the loop diverged: output value reference {value_reference} is {value} at t = {time}, \
         so it cannot be passed on",
        fmu.display()
    )]
    Diverged {
        fmu: PathBuf,
        value_reference: u32,
        value: f64,
        time: f64,
    },
}

/// The errors of the calls made at every step come boxed (one pointer on the passing path).
impl From<Box<MasterError>> for MasterError {
    fn from(error: Box<MasterError>) -> Self {
        *error
    }
}

impl MasterError {
    /// Whether the error is the loop diverging (a step the plant discards, or an output that is
    /// no longer a finite number), which a scenario may expect.
    pub fn is_divergence(&self) -> bool {
        matches!(self, Self::Discarded { .. } | Self::Diverged { .. })
    }
}

/// An FMI error in one line: the function, the instance, the status and the FMU's last message.
fn one_line(error: &FmiError) -> String {
    let head = match error {
        FmiError::Status {
            function,
            instance,
            status,
            ..
        } => format!("{function} of instance \"{instance}\" returned {status}"),
        FmiError::InstantiateFailed { instance, .. } => {
            format!("fmi2Instantiate of instance \"{instance}\" failed (returned NULL)")
        }
        refused @ FmiError::Refused { .. } => refused.to_string(),
    };
    match error.log().last() {
        Some(line) => format!("{head}: {}", line.message.replace('\n', " ")),
        None => head,
    }
}
