//! The co-simulation master of the FlexibleLink/FuzzyTSMC pair, usable as a library:
//! [`import`] loads any FMI 2.0 Co-Simulation `.fmu` safely, [`master`] steps two FMUs
//! (Gauss-Seidel or Jacobi, step rejection), [`scenario`] describes runs (JSON and the built-in
//! matrix), [`verify`] checks the controller's claims live from the plant's true state
//! (docs/verification.md), [`report`] writes `results.csv`, `verification.json` and
//! `report.html`, [`sweep`] runs scenario variations on all cores, and [`native`] is the same
//! closed loop over `flexlink-model` and `tsmc-control` without FMUs (the benchmark's floor,
//! the stability analysis, the tests that hold the runner to it). [`system`] runs general
//! systems of any FMUs and wiring, [`ssp`] reads and writes them as SSP 1.0 archives. [`api`]
//! holds the entry points the CLI shares with other front ends (the Python package).

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod api;
pub mod import;
pub mod master;
pub mod native;
pub mod report;
pub mod scenario;
pub mod ssp;
pub mod stability;
pub mod sweep;
pub mod system;
pub mod verify;
