//! Where a run's rows go while it runs: the seam between the master loop and recording. The
//! loop hands every recorded row to a [`RowSink`] as soon as it is sampled; whether rows are
//! kept in memory (`Vec<Vec<f64>>`, for the library and the Python package) or streamed to
//! `results.csv` ([`super::output::StreamedResults`]) is the sink's business.

use crate::report::ReportError;

/// Receives the rows of one run, in time order.
pub trait RowSink {
    /// Called once, before the first row, with the column names (`"time"` first) and the
    /// number of rows the run records if it runs to its end.
    fn begin(&mut self, columns: &[String], expected_rows: u64) -> Result<(), ReportError>;

    /// One row: the time, then one value per recorded variable.
    fn push(&mut self, row: &[f64]) -> Result<(), ReportError>;
}

/// Every row in memory.
impl RowSink for Vec<Vec<f64>> {
    fn begin(&mut self, _columns: &[String], expected_rows: u64) -> Result<(), ReportError> {
        self.reserve(usize::try_from(expected_rows).unwrap_or(0));
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), ReportError> {
        self.push(row.to_vec());
        Ok(())
    }
}
