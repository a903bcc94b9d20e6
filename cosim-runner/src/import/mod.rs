//! Importer of FMI 2.0 Co-Simulation FMUs: opens any conforming `.fmu`
//! (not only this project's), loads its library and wraps its instances.
//!
//! - [`archive`]: safe extraction of the zip into a temporary folder.
//! - [`cleanup`]: removal of the temporary folders on signals and after a killed run.
//! - [`crash`]: one line naming the FMU and function, and the clean-up, when an FMU crashes.
//! - [`model_description`]: typed `modelDescription.xml` with located errors.
//! - [`binding`]: the C ABI and the dlopen'ed function table (unsafe core).
//! - [`logger`]: per-instance sink for the FMU's log messages.
//! - [`fmu`]: [`Fmu`], an opened archive (extracted, described, loaded).
//! - [`error`]: [`FmiError`], the errors of calls into an instance.
//! - [`instance`]: [`Instance`], one instance of an [`Fmu`], and its saved states.
//! - [`lookup`]: variables by name.

pub mod archive;
pub mod binding;
pub mod cleanup;
pub mod crash;
pub mod error;
pub mod fmu;
pub mod instance;
pub mod logger;
pub mod lookup;
pub mod model_description;

pub use archive::{ArchiveError, ExtractLimits, RejectReason};
pub use binding::{BindingError, Status};
pub use error::FmiError;
pub use fmu::{Fmu, FmuError, OpenOptions};
pub use instance::{FmuState, Instance, InstanceOptions, StepResult};
pub use logger::{LogEcho, LogLine};
pub use lookup::{LookupError, VariableIndex, VariableInfo};
pub use model_description::{
    BaseType, Causality, ModelDescription, ModelDescriptionError, ScalarVariable, Variability,
    VariableKind,
};
