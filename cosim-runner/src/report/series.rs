//! The tabular result of a run, borrowed from the master.

/// Result columns and rows; `columns[0] == "time"`, every row has one value
/// per column. Plots look columns up by name (`"plant.theta"`, ...).
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// Column names.
    pub columns: &'a [String],
    /// One row per communication point.
    pub rows: &'a [Vec<f64>],
}

impl Series<'_> {
    /// Index of column `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// `Err(reason)` unless the first column is `time` and every row has
    /// one value per column.
    pub fn validate(&self) -> Result<(), String> {
        if self.columns.first().map(String::as_str) != Some("time") {
            return Err("the first column must be \"time\"".to_string());
        }
        match self
            .rows
            .iter()
            .position(|row| row.len() != self.columns.len())
        {
            Some(i) => Err(format!(
                "row {i} has {} values for {} columns",
                self.rows[i].len(),
                self.columns.len()
            )),
            None => Ok(()),
        }
    }
}
