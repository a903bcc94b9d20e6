//! FMI 2.0 Co-Simulation and Model Exchange export layer, shared by the FMUs of this workspace.
//!
//! An FMU crate declares one `static` [`FmuDefinition`] (identity, variable table, log
//! categories, a constructor of its [`Model`]), generates the per-variable glue from one
//! declaration per variable with [`fmu_variables!`] and exports `fmi2Instantiate` with
//! [`export_fmi2_instantiate!`] (which calls [`instantiate`]); the other 33 functions of the standard are exported by [`exports`] and
//! dispatch to the instance's model after the layer has checked state, pointers, value
//! references, types and values against the table. [`model_description_xml`] writes the
//! matching `modelDescription.xml` and [`validate_definition`] lists what in a table breaks the
//! standard's rules.
//!
//! Modules: [`sys`] (the C types, re-exported from `fmi2-sys`), [`definition`] (the contract), [`state`] (portable encoding
//! of FMU states), [`fsm`] (state machine and Get/Set rules), [`logging`], [`instance`] (one
//! instance and its operations), [`fmu_state`] (snapshots and their serialization), [`exports`]
//! (the C functions), [`table`] (the macros that generate an FMU's per-variable glue), [`units`], [`vr_index`] (value reference -> variable lookup) and
//! [`model_description`]. The conformance checks and the C-ABI test harness that the FMU
//! crates' tests run against their own definitions are in the dev-only `fmi2-conformance`.
#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod definition;
pub mod exports;
pub mod fmu_state;
pub mod fsm;
pub mod instance;
pub mod logging;
pub mod model_description;
pub mod model_exchange;
pub mod state;
pub mod table;
pub mod units;
mod uri;
pub mod vr_index;

pub use definition::{
    BaseType, Causality, ContinuousModel, DefaultExperiment, FmuDefinition, Initial, LogCategory,
    Model, ModelError, StepResult, ValueReference, Variability, Variable, VariableAccess,
    VariableType,
};
pub use exports::instantiate;
/// The C types of the FMI 2.0 interface, from [`fmi2_sys`].
pub use fmi2_sys as sys;
pub use fsm::Interface;
pub use logging::STANDARD_LOG_CATEGORIES;
pub use model_description::{model_description_xml, validate_definition};
pub use state::{StateReader, StateWriter};
pub use table::Slot;
