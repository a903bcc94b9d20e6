//! Errors of a general system run, each one line naming the instance, FMU file and variable
//! or the connection at fault.

use std::path::PathBuf;

use crate::master::MasterError;

#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    /// Opening an archive or an FMI call failed (the master's errors name the FMU file);
    /// boxed, as it is much larger than the other variants.
    #[error(transparent)]
    Master(Box<MasterError>),
    #[error("system \"{system}\": {field}: {reason}")]
    Invalid {
        system: String,
        field: &'static str,
        reason: String,
    },
    #[error("{where_}: \"{endpoint}\" is not \"instance.variable\"")]
    BadEndpoint { endpoint: String, where_: String },
    #[error("{where_}: \"{instance}\" is not an instance of the system")]
    UnknownInstance { instance: String, where_: String },
    #[error("{}: instance \"{instance}\": variable \"{name}\" ({where_}): {reason}", fmu.display())]
    Variable {
        fmu: PathBuf,
        instance: String,
        name: String,
        where_: String,
        reason: String,
    },
    #[error("connection {from} -> {to}: {reason}")]
    Connection {
        from: String,
        to: String,
        reason: String,
    },
    #[error(
        "system \"{system}\": the connections form a cycle of direct feedthrough ({cycle}); \
         give the step order (\"order\") or use Jacobi"
    )]
    Cycle { system: String, cycle: String },
}

impl From<MasterError> for SystemError {
    fn from(error: MasterError) -> Self {
        Self::Master(Box::new(error))
    }
}

/// The errors of the calls made at every step, boxed already.
impl From<Box<MasterError>> for SystemError {
    fn from(error: Box<MasterError>) -> Self {
        Self::Master(error)
    }
}
