//! Physics model of one flexible link rotating in the horizontal plane
//! (docs/model.md, section 'Plant') and the disturbance profile (section 'Disturbance'),
//! with a fixed-step integrator and the exact Jacobian of the right-hand side
//! ([`ArmModel::state_rate_derivative`]).
//!
//! The crate is used natively by tests, benchmarks, the plant FMU and the
//! controller's nominal model, so the hot path (`ArmModel::accelerations`,
//! `ArmModel::reduced`) works on fixed-size arrays and never allocates.
//!
//! ```
//! use flexlink_model::integrator::{advance, IntegratorSettings};
//! use flexlink_model::{disturbance::tau_d, ArmModel, ArmParameters, ArmState};
//!
//! let model = ArmModel::new(&ArmParameters::default())?;
//! let mut state = ArmState { theta: 0.01, ..ArmState::default() };
//! let u = 1e-3; // held over the communication step
//! let settings = IntegratorSettings::default();
//! let evaluations = advance(&model, &mut state, 2.0, 1e-4, &|t| u + tau_d(t), &settings);
//! assert_eq!(evaluations, 21); // 3 RK6 substeps
//! assert!(state.theta_dot > 0.0);
//! # Ok::<(), flexlink_model::ParameterError>(())
//! ```

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

mod basis;
pub mod disturbance;
pub mod integrator;
mod jacobian;
mod model;
mod parameters;
mod quadrature;

pub use jacobian::StateRate;
pub use model::{ArmModel, ArmState, ModeCount, Modes, ObservedOutputs, Reduced, AT_REST};
pub use parameters::{ArmParameters, ParameterError};

/// Largest number of assumed modes `N` supported (docs/model.md, section 'Plant': `N = 1..4`).
pub const MAX_MODES: usize = 4;

/// A vector over the modes; entries beyond `n_modes` are 0.
pub type Modal = [f64; MAX_MODES];
