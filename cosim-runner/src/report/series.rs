//! The tabular result of a run, borrowed from the master: every row, or the rows that
//! [`PeakRows`] kept of a run whose rows were streamed to disk.

/// Result columns and rows; `columns[0] == "time"`, every row has one value
/// per column. Plots look columns up by name (`"plant.theta"`, ...).
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// Column names.
    pub columns: &'a [String],
    /// One row per communication point, or the rows a [`PeakRows`] kept of them, in time
    /// order.
    pub rows: &'a [Vec<f64>],
    /// How many rows the run recorded (`rows.len()` when `rows` holds every one).
    pub recorded: usize,
}

/// Row-count buckets of a [`PeakRows`]: one per pixel column of a plot
/// ([`super::plot::BUCKETS`]).
const PEAK_BUCKETS: u64 = super::plot::BUCKETS as u64;

/// One kept row and its index in the run.
#[derive(Debug, Clone)]
struct Kept {
    index: u64,
    row: Vec<f64>,
}

/// The rows a report needs of a long run, without holding every row: the rows are cut into
/// about `PEAK_BUCKETS` (800) buckets of consecutive rows (one per pixel column), and of each
/// bucket the first and the last row are kept and, for every column, the rows where it is
/// smallest, largest and smallest above zero (for a log axis). Peaks, the ends of the run and
/// every column's range survive; memory is at most `PEAK_BUCKETS * (2 + 3 * columns)` rows,
/// whatever the horizon.
#[derive(Debug)]
pub struct PeakRows {
    per_bucket: u64,
    /// The rows kept of the buckets closed so far, in time order.
    kept: Vec<Vec<f64>>,
    /// The current bucket's first and last rows.
    first: Option<Kept>,
    last: Option<Kept>,
    /// Per column, the current bucket's rows of the minimum, maximum and smallest positive
    /// value.
    extremes: Vec<[Option<Kept>; 3]>,
    recorded: u64,
}

/// `slot` holds `row` (number `index`) from now on; its buffer is reused.
fn put(slot: &mut Option<Kept>, index: u64, row: &[f64]) {
    match slot {
        Some(kept) if kept.row.len() == row.len() => {
            kept.index = index;
            kept.row.copy_from_slice(row);
        }
        _ => {
            *slot = Some(Kept {
                index,
                row: row.to_vec(),
            });
        }
    }
}

impl PeakRows {
    /// A reducer for `columns` values per row and about `expected` rows (fewer or more only
    /// change how many rows a bucket holds).
    pub fn new(columns: usize, expected: u64) -> Self {
        Self {
            per_bucket: expected.div_ceil(PEAK_BUCKETS).max(1),
            kept: Vec::new(),
            first: None,
            last: None,
            extremes: (0..columns).map(|_| [None, None, None]).collect(),
            recorded: 0,
        }
    }

    /// Takes in the next row.
    pub fn push(&mut self, row: &[f64]) {
        let index = self.recorded;
        if index.is_multiple_of(self.per_bucket) {
            self.close_bucket();
            put(&mut self.first, index, row);
        }
        self.recorded += 1;
        for (column, (slots, &y)) in self.extremes.iter_mut().zip(row).enumerate() {
            if !y.is_finite() {
                continue;
            }
            let [lo, hi, positive] = slots;
            let held = |slot: &Option<Kept>| slot.as_ref().map(|k| k.row[column]);
            if held(lo).is_none_or(|v| y < v) {
                put(lo, index, row);
            }
            if held(hi).is_none_or(|v| y > v) {
                put(hi, index, row);
            }
            if y > 0.0 && held(positive).is_none_or(|v| y < v) {
                put(positive, index, row);
            }
        }
        put(&mut self.last, index, row);
    }

    /// Moves the current bucket's distinct rows, in time order, to the kept rows.
    fn close_bucket(&mut self) {
        let mut rows: Vec<Kept> = self
            .extremes
            .iter_mut()
            .flat_map(|slots| slots.iter_mut().filter_map(Option::take))
            .chain(self.first.take())
            .chain(self.last.take())
            .collect();
        rows.sort_by_key(|k| k.index);
        rows.dedup_by_key(|k| k.index);
        self.kept.extend(rows.into_iter().map(|k| k.row));
    }

    /// How many rows were pushed.
    pub fn recorded(&self) -> u64 {
        self.recorded
    }

    /// The kept rows, in time order.
    pub fn finish(mut self) -> Vec<Vec<f64>> {
        self.close_bucket();
        self.kept
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_ends_and_positive_minima_are_kept_and_memory_is_bounded() {
        let n = 1_000_000u64;
        let mut peaks = PeakRows::new(3, n);
        for k in 0..n {
            let t = k as f64 * 1e-3;
            // A single spike in column 1, a slow ramp crossing zero in column 2.
            let spike = if k == 123_457 { 50.0 } else { (t * 7.0).sin() };
            peaks.push(&[t, spike, t - 400.0]);
        }
        assert_eq!(peaks.recorded(), n);
        let rows = peaks.finish();
        assert!(rows.len() <= (PEAK_BUCKETS * 11) as usize, "{}", rows.len());
        assert!(rows.windows(2).all(|w| w[0][0] < w[1][0]), "time order");
        assert_eq!(rows.first().map(|r| r[0]), Some(0.0));
        assert_eq!(rows.last().map(|r| r[0]), Some((n - 1) as f64 * 1e-3));
        assert!(rows.iter().any(|r| r[1] == 50.0), "the spike is kept");
        let smallest_positive = rows
            .iter()
            .map(|r| r[2])
            .filter(|&y| y > 0.0)
            .fold(f64::INFINITY, f64::min);
        // The ramp's first positive value: t = 400.001 s.
        assert!(
            (smallest_positive - 1e-3).abs() < 1e-9,
            "{smallest_positive}"
        );
    }

    #[test]
    fn a_short_run_keeps_every_row() {
        let mut peaks = PeakRows::new(2, 100);
        for k in 0..100 {
            peaks.push(&[f64::from(k), f64::from(k % 7)]);
        }
        let rows = peaks.finish();
        assert_eq!(rows.len(), 100);
    }
}
