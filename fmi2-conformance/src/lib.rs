//! FMI 2.0 conformance checks for FMUs built on `fmi2-export`, for tests only: the FMU crates
//! and fmi2-export's own tests take this crate as a dev-dependency, and nothing an FMU links
//! depends on it.
//!
//! Everything here goes through the `extern "C"` functions of `fmi2_export::exports` (and
//! `fmi2_export::instantiate`, which is what each FMU's `fmi2Instantiate` forwards to),
//! exactly as an importer would call them, so a test that uses it tests the C ABI and not the
//! Rust types behind it.
//!
//! - [`capture`]: the capturing logger (a C shim formats each variadic call).
//! - [`harness`]: [`TestInstance`], one instance with its log, and saved [`FmuState`]s.
//! - [`instantiate`]: the check of an FMU crate's own exported `fmi2Instantiate`.
//! - [`suite`]: [`Conformance`], the generic checks and what they share; by job, the private
//!   modules `wrong_state` (the wrong-state matrix), `bad_arguments`, and `bit_runs` (runs that
//!   compare output bits: step ends, independent instances, save/restore, reset) and
//!   `model_exchange` (the Model Exchange matrix and bad arguments, for a table with state
//!   derivatives).
//! - [`table_model`]: the variable table and the model's value-reference switches agree.
//! - [`audit`]: the ModelStructure audit of a generated `modelDescription.xml`.

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod audit;
mod bad_arguments;
mod bit_runs;
pub mod capture;
pub mod harness;
pub mod instantiate;
mod model_exchange;
pub mod suite;
pub mod table_model;
mod wrong_state;

pub use audit::{audit_model_description_xml, committed_model_description_problems};
pub use capture::{callbacks_for, capturing_logger, Capture, LogLine};
pub use harness::{variable, FmuState, TestInstance};
pub use instantiate::{exported_instantiate_problems, InstantiateFn};
pub use suite::{generic_inputs, run_conformance, Breaker, Conformance, InputSchedule};
pub use table_model::table_and_model_agree;
