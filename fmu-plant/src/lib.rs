//! `FlexibleLink`: the flexible-link arm of docs/model.md, section 'Plant', as an FMI 2.0
//! Co-Simulation and Model Exchange FMU (one library, one `modelIdentifier`; the continuous
//! states and exact directional derivatives are in [`plant::continuous`]).
//!
//! The generic FMI glue (state machine, argument checks, logging, FMU state) is in
//! `fmi2-export`; this crate declares the variable table ([`variables`]), serves it
//! ([`plant::PlantFmu`], one switch over value references per base type) and defines the one
//! exported function that has to know which model it instantiates, `fmi2Instantiate`.
//!
//! Semantics of a communication step: `u` and `tau_d` are held over `[tc, tc + h]`; the
//! built-in disturbance profile (parameter `disturbance = 1`) is evaluated continuously; the
//! state is integrated with `ceil(h / max_substep)` equal substeps ending exactly at `tc + h`.

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod plant;
pub mod variables;

use fmi2_export::definition::{DefaultExperiment, FmuDefinition, Model};
use fmi2_export::STANDARD_LOG_CATEGORIES;

/// Everything the FlexibleLink FMU declares about itself.
pub static DEFINITION: FmuDefinition = FmuDefinition {
    model_identifier: "FlexibleLink",
    model_name: "FlexibleLink",
    description: "Flexible link rotating in the horizontal plane: hub inertia Iz, Euler-Bernoulli beam \
                  (rho, L, EI) with N = 1..4 clamped-free modes normalised to 1 at the tip, optional tip payload \
                  (m_p, J_p) and damping Cs = beta_s K. Equations of motion M(q) [theta_ddot; q_ddot] + \
                  C [theta_dot; q_dot] + [0; K q + Cs q_dot] = [1; 0] (u + tau_d): the plant of Ozguney & Burkan \
                  with the paper's mass-matrix errors corrected. Inputs u and tau_d are held over each \
                  communication step.",
    guid: "{ed7aa3bb-d2e3-48d2-8768-6428343110bb}",
    version: env!("CARGO_PKG_VERSION"),
    variables: variables::VARIABLES,
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, tolerance: 1e-9, step_size: 1e-4 },
    new_model,
};

fmi2_export::export_model_exchange!();

fn new_model() -> Box<dyn Model> {
    Box::new(plant::PlantFmu::new())
}

fmi2_export::export_fmi2_instantiate!(DEFINITION);
