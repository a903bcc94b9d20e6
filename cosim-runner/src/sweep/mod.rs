//! Sweeps: many variations of one scenario (tip payload `m_p`, link length `L`, disturbance
//! amplitude `d0`), run on every core with one opened FMU pair per worker thread, summarised
//! as one row per run.
//!
//! - [`grid`]: the variations (a grid or a seeded Monte Carlo set) and how each is applied.
//! - [`pool`]: the worker threads and the atomic work index.
//! - [`summary`]: one row per run and the CSV/JSON files.

pub mod grid;
pub mod pool;
pub mod summary;

pub use grid::{check_run_count, Variation, VariationSet, MAX_RUNS};
pub use pool::{run_sweep, SweepOutcome, ThreadSchedule, WorkerTiming};
pub use summary::{write_summary, SummaryRow};
