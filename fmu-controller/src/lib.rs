//! `FuzzyTSMC`: the fuzzy terminal sliding mode controller of docs/model.md, sections
//! 'Trajectories and disturbance' to 'Fuzzy scheduler', as an FMI 2.0 Co-Simulation FMU.
//!
//! The generic FMI glue is in `fmi2-export` and the controller's behaviour in `tsmc-control`;
//! this crate declares the variable table ([`variables`]), serves it
//! ([`controller::ControllerFmu`]) and defines `fmi2Instantiate`.
//!
//! Sampled-data semantics: the controller is discrete and its sample time is the communication
//! step. `fmi2DoStep(tc, h)` advances the `p` filter over `[tc, tc + h]` and computes `u` for
//! `tc + h` from the inputs set before the call and the reference at `tc + h`; in initialization
//! mode `u` is computed from the inputs at the start time. A master that steps the plant first
//! and then the controller (Gauss-Seidel) therefore has no computational delay; a Jacobi master
//! has one step of delay.

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod controller;
pub mod variables;

use fmi2_export::definition::{DefaultExperiment, FmuDefinition, Model};
use fmi2_export::STANDARD_LOG_CATEGORIES;

/// Everything the FuzzyTSMC FMU declares about itself.
pub static DEFINITION: FmuDefinition = FmuDefinition {
    model_identifier: "FuzzyTSMC",
    model_name: "FuzzyTSMC",
    description: "Fuzzy terminal sliding mode controller of a flexible link (Ozguney & Burkan, with the \
                  paper's errors corrected): by default a collocated TSMC on the hub, s = e_dot + lambda S_p(e) \
                  with e = theta - theta_d and u = h_hat + m_hat [a_r - k S_r(s) - k_b sat(s / phi_b)], whose \
                  exponents p and r a fuzzy system schedules from e and w_tip (p through a first-order filter); \
                  or the paper's two-channel law. S_a(x) is the signed power |x|^a sign(x), replaced by \
                  l1 x + l2 x |x| inside |x| < eps so that it is continuously differentiable. Sampled-data: DoStep(tc, h) computes u for tc + h from the inputs set \
                  before the call (Gauss-Seidel plant-then-controller: no delay; Jacobi: one step).",
    guid: "{951c3f7d-d23b-4c8f-9bd2-572471d1d6b5}",
    version: env!("CARGO_PKG_VERSION"),
    variables: variables::VARIABLES,
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, tolerance: 1e-9, step_size: 1e-4 },
    new_model,
};

fn new_model() -> Box<dyn Model> {
    Box::new(controller::ControllerFmu::new())
}

fmi2_export::export_fmi2_instantiate!(DEFINITION);
