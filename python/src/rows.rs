//! The recorded rows of a run as Python receives them: one flat buffer of `f64`, row after
//! row, filled through the master's [`RowSink`] as the run samples them, and handed to numpy
//! without a copy ([`RowBuffer`]). With an output folder the same rows are streamed into its
//! `results.csv` by [`StreamedResults`], the sink `cosim-runner run --out` uses, so the files
//! are the CLI's.

use std::path::Path;

use cosim_runner::master::output::StreamedResults;
use cosim_runner::master::RowSink;
use cosim_runner::report::ReportError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Every recorded row of one run in one buffer: `values[r * columns + c]` is column `c` of
/// row `r` (column 0 the time in s, then the recorded variables in their units), and, with an
/// output folder, the same rows streamed into its `results.csv`.
pub struct FlatRows {
    values: Vec<f64>,
    results: Option<StreamedResults>,
}

impl FlatRows {
    /// Rows kept in memory only (`out` is `None`), or also streamed into `out/results.csv`.
    pub fn new(out: Option<&Path>) -> Self {
        Self {
            values: Vec::new(),
            results: out.map(StreamedResults::new),
        }
    }

    /// The stream into the output folder, to be finished (`results.csv` moved into place and
    /// the other files written) once the run has completed; `None` without a folder. Dropped
    /// unfinished, it removes its partial file and the folders it created.
    pub fn take_results(&mut self) -> Option<StreamedResults> {
        self.results.take()
    }

    /// The rows, for numpy.
    pub fn into_buffer(self) -> RowBuffer {
        RowBuffer::new(self.values)
    }
}

impl RowSink for FlatRows {
    /// Reserves `columns.len() * expected_rows` values at once (a run cut short leaves the
    /// rest untouched); a reservation the allocator refuses leaves the buffer to grow row by
    /// row instead.
    fn begin(&mut self, columns: &[String], expected_rows: u64) -> Result<(), ReportError> {
        let values = usize::try_from(expected_rows)
            .ok()
            .and_then(|rows| rows.checked_mul(columns.len()));
        if let Some(values) = values {
            // Not reserving is not an error: the rows still fit if memory lasts.
            let _ = self.values.try_reserve_exact(values);
        }
        match &mut self.results {
            Some(results) => results.begin(columns, expected_rows),
            None => Ok(()),
        }
    }

    fn push(&mut self, row: &[f64]) -> Result<(), ReportError> {
        self.values.extend_from_slice(row);
        match &mut self.results {
            Some(results) => results.push(row),
            None => Ok(()),
        }
    }
}

/// The values of a run's rows, owned by this Python object and shown to numpy through its
/// array interface (protocol version 3): `numpy.asarray(buffer)` is a one-dimensional writable
/// float64 array over this memory, with `buffer` as its base, which keeps the memory alive as
/// long as any array over it lives. No copy is made.
#[pyclass(frozen, module = "flexlink_cosim._native")]
pub struct RowBuffer {
    values: Vec<f64>,
    /// The address of `values`' first element, taken once: Rust reads the values no more
    /// after construction, numpy reads and writes them through this address.
    address: usize,
}

impl RowBuffer {
    fn new(mut values: Vec<f64>) -> Self {
        let address = values.as_mut_ptr() as usize;
        Self { values, address }
    }
}

#[pymethods]
impl RowBuffer {
    /// numpy's `__array_interface__`: the shape `(values,)`, native-endian `f64`, the data's
    /// address, writable.
    #[getter(__array_interface__)]
    fn array_interface<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("version", 3)?;
        d.set_item("shape", (self.values.len(),))?;
        let typestr = if cfg!(target_endian = "little") {
            "<f8"
        } else {
            ">f8"
        };
        d.set_item("typestr", typestr)?;
        d.set_item("data", (self.address, false))?;
        Ok(d)
    }

    /// The number of values (rows times columns).
    fn __len__(&self) -> usize {
        self.values.len()
    }
}
