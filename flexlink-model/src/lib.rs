//! Physics model of one flexible link rotating in the horizontal plane
//! (`/work/shared/design/model.md`, section 1) and the disturbance profile of
//! section 2, with a fixed-step integrator.
//!
//! The crate is used natively by tests, benchmarks, the plant FMU and the
//! controller's nominal model, so the hot path (`ArmModel::accelerations`,
//! `ArmModel::reduced`) works on fixed-size arrays and never allocates.

mod basis;
pub mod disturbance;
pub mod integrator;
mod model;
mod parameters;
mod quadrature;

pub use model::{ArmModel, ArmState, Reduced};
pub use parameters::{ArmParameters, ParameterError};

/// Largest number of assumed modes `N` supported (model.md section 1: `N = 1..4`).
pub const MAX_MODES: usize = 4;

/// A vector over the modes; entries beyond `n_modes` are 0.
pub type Modal = [f64; MAX_MODES];
