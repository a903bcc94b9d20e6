//! FMI 2.0 Co-Simulation export layer (work in progress: see definition.rs for the contract).
pub mod definition;
pub mod state;
