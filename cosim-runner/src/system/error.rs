//! Errors of a general system run, each one line naming the instance, FMU file and variable
//! or the connection at fault.

use std::path::PathBuf;

use crate::master::MasterError;

/// Why a general system could not be checked, wired or run.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    /// Opening an archive or an FMI call failed (the master's errors name the FMU file);
    /// boxed, as it is much larger than the other variants.
    #[error(transparent)]
    Master(Box<MasterError>),
    /// The system fails a check that needs no FMU (its time grid, its output interval, its
    /// instances and order), or a scenario carries what a system cannot.
    #[error("system \"{system}\": {field}: {reason}")]
    Invalid {
        /// The system's (or scenario's) name.
        system: String,
        /// The field at fault, for example `step`.
        field: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// A connection end, parameter or recorded name is not `instance.variable`.
    #[error("{where_}: \"{endpoint}\" is not \"instance.variable\"")]
    BadEndpoint {
        /// The name as written in the system.
        endpoint: String,
        /// Where the system uses it, for example `connection a.y -> b.u`.
        where_: String,
    },
    /// A name's instance part is not the name of an instance of the system.
    #[error("{where_}: \"{instance}\" is not an instance of the system")]
    UnknownInstance {
        /// The instance part of the name.
        instance: String,
        /// Where the system uses the name.
        where_: String,
    },
    /// A variable is missing from its instance's model description, or has the wrong type
    /// or causality for its use.
    #[error("{}: instance \"{instance}\": variable \"{name}\" ({where_}): {reason}", fmu.display())]
    Variable {
        /// The FMU archive of the instance.
        fmu: PathBuf,
        /// The instance's name.
        instance: String,
        /// The variable's name in the FMU's model description.
        name: String,
        /// Where the system (or the plant-side verifier) uses it.
        where_: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A connection joins variables of different types, or feeds an input that is already
    /// fed.
    #[error("connection {from} -> {to}: {reason}")]
    Connection {
        /// The output end, `instance.variable`.
        from: String,
        /// The input end, `instance.variable`.
        to: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Gauss-Seidel without a given order, and the direct feedthrough of the connections
    /// forms a cycle, so no step order exists.
    #[error(
        "system \"{system}\": the connections form a cycle of direct feedthrough ({cycle}); \
         give the step order (\"order\") or use Jacobi"
    )]
    Cycle {
        /// The system's name.
        system: String,
        /// The instances of the cycle, `a -> b -> a` (or the instances left unordered).
        cycle: String,
    },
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
