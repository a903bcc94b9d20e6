//! The co-simulation master: runs a [`crate::scenario::Scenario`] over the plant and controller
//! FMUs through [`crate::import`], feeding [`crate::verify`] at every communication point.
//!
//! - [`wiring`]: connections, parameters and recorded variables checked before anything runs.
//! - [`mod@run`]: the stepping algorithm (Gauss-Seidel or Jacobi, Discard/Error, step rejection).
//! - [`sink`]: where the rows go while the run goes (memory, or `results.csv` streamed).
//! - [`output`]: the result files of a run, published only once it completed.
//! - [`matrix`]: the matrix run of `cosim-runner verify` and its report, published at once.
//! - [`error`]: one-line errors naming the file, variable or function at fault.

pub mod error;
mod exchange;
pub mod matrix;
pub(crate) mod member;
pub mod observe;
pub mod output;
pub mod run;
pub mod sink;
pub mod wiring;

pub use error::{MasterError, Usage};
pub use run::{run, run_into, run_on, run_with, FmuPair, Progress, RunOptions, RunOutput};
pub use sink::RowSink;
pub use wiring::{Side, Wiring};
