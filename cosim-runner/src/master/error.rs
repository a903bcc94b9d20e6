//! Errors of a co-simulation run. Each names what is at fault (the FMU file and variable, or the
//! FMU file and FMI function) in one line.

use std::fmt;
use std::path::PathBuf;

use crate::import::{FmiError, FmuError};
use crate::report::ReportError;

/// Where in the scenario a variable is used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Usage {
    /// An end of a connection of the scenario's `connections`.
    Connection {
        /// The output end, as written in the scenario (`plant.theta`).
        from: String,
        /// The input end, as written in the scenario (`controller.theta`).
        to: String,
    },
    /// Set from the scenario's `parameters` before initialization.
    Parameter,
    /// A column of `results.csv` (the scenario's `record` or the default ones).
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

/// Why a co-simulation run could not start or stopped before its stop time.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    /// The plant or controller FMU could not be opened (extracted, its model description read
    /// or its library loaded).
    #[error(transparent)]
    Open(#[from] FmuError),
    /// Recording the rows failed (`results.csv` could not be written).
    #[error(transparent)]
    Recording(#[from] ReportError),
    /// The scenario's time grid is not usable: a bound that is not finite, `stop - start` that
    /// is not a whole number of steps (or too many), or an output interval that is not a whole
    /// number of steps.
    #[error("scenario \"{scenario}\": {field}: {reason}")]
    Scenario {
        /// The scenario's name.
        scenario: String,
        /// The scenario field at fault, for example `output_interval`.
        field: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// A connection end or recorded variable is not `plant.NAME` or `controller.NAME`.
    #[error("{usage}: \"{endpoint}\" does not start with \"plant.\" or \"controller.\"")]
    BadEndpoint {
        /// The name as written in the scenario.
        endpoint: String,
        /// Where the scenario uses it.
        usage: Usage,
    },
    /// A variable the scenario or the verifier uses is missing from an FMU's model description
    /// or has the wrong type or causality for that use, or a value set to it does not fit.
    #[error("{}: variable \"{name}\" ({usage}): {reason}", fmu.display())]
    Variable {
        /// The FMU archive that declares (or lacks) the variable.
        fmu: PathBuf,
        /// The variable's name in that FMU's model description.
        name: String,
        /// Where the scenario or the verifier uses it.
        usage: Usage,
        /// What is wrong with it, for example `"has causality output, only parameters and
        /// inputs can be set"`.
        reason: String,
    },
    /// A connection joins two ends on the same FMU, or feeds an input that is already fed.
    #[error("{usage}: {reason}")]
    Connection {
        /// The connection at fault.
        usage: Usage,
        /// What is wrong with it.
        reason: String,
    },
    /// The scenario asks for something the FMU's model description does not offer (step
    /// rejection without `canGetAndSetFMUstate`).
    #[error("{}: {reason}", fmu.display())]
    Capability {
        /// The FMU archive that lacks the capability.
        fmu: PathBuf,
        /// Which capability the scenario needs and why.
        reason: String,
    },
    /// An FMI call of the plant or the controller failed or was refused by the import layer.
    #[error("{}: {}", fmu.display(), one_line(.source))]
    Fmi {
        /// The FMU archive whose instance the call went to.
        fmu: PathBuf,
        /// The failed call: function, instance, status and the FMU's log.
        source: FmiError,
    },
    #[error(
        "{}: fmi2DoStep of instance \"{instance}\" returned fmi2Discard for the step from t = {time} \
         by {step} (last successful time {last_successful_time}{}){}",
        fmu.display(),
        if *.terminated { ", terminated" } else { "" },
        message.as_ref().map(|m| format!(": {m}")).unwrap_or_default()
    )]
    /// `fmi2DoStep` returned `fmi2Discard` (and step rejection, if the scenario asks for it,
    /// ran out of halvings).
    Discarded {
        /// The FMU archive whose instance discarded the step.
        fmu: PathBuf,
        /// The instance name given to `fmi2Instantiate`.
        instance: String,
        /// The communication point the step started from \[s\].
        time: f64,
        /// The communication step size asked for \[s\].
        step: f64,
        /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: where the FMU stopped \[s\].
        last_successful_time: f64,
        /// `fmi2GetBooleanStatus(fmi2Terminated)`: the FMU wants the simulation to end.
        terminated: bool,
        /// The FMU's last log message about it.
        message: Option<String>,
    },
    #[error(
        "{}: the loop diverged: output value reference {value_reference} is {value} at t = {time}, \
         so it cannot be passed on",
        fmu.display()
    )]
    /// An output to be passed on through a connection is NaN or infinite.
    Diverged {
        /// The FMU archive whose instance produced the output.
        fmu: PathBuf,
        /// The output's value reference in that FMU.
        value_reference: u32,
        /// The non-finite value it had.
        value: f64,
        /// The communication point it was read at \[s\].
        time: f64,
    },
    /// A worker thread of a sweep could not be started (the system's limit on threads or
    /// memory); holds the operating system's error.
    #[error("sweep: cannot start a worker thread: {0}")]
    WorkerThread(std::io::Error),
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
