//! Result files of a run: `results.csv` (every row, full precision),
//! `verification.json` (schema in [`json`] and `SCHEMA.md`), a self-contained
//! `report.html` with SVG plots and the run's provenance, the matrix `index.html` over
//! scenarios with the paper comparison `paper.html`, and a sweep's `sweep.html`.
//! Every file is written atomically ([`write_atomically`]).

pub mod atomic;
pub mod csv;
pub mod error;
pub mod fixed;
pub mod html;
pub mod json;
pub mod matrix;
pub mod paper;
pub mod plot;
pub mod provenance;
pub mod series;
pub mod sweep;
pub mod system;

pub use atomic::write_atomically;
pub use csv::write_results_csv;
pub use error::ReportError;
pub use html::write_report_html;
pub use json::write_verification_json;
pub use matrix::{write_matrix_report, MatrixEntry};
pub use provenance::Provenance;
pub use series::Series;

/// A xorshift64 stream (shifts 13, 7, 17) from `seed`, for the tests of the formatters and
/// the decimation: small, deterministic, no dependency.
#[cfg(test)]
pub(crate) fn xorshift(seed: u64) -> impl FnMut() -> u64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}
