//! The tabular result of a run, borrowed from the master: every row, or the rows that
//! [`PeakRows`] kept of a run whose rows were streamed to disk.

use std::path::Path;

use super::error::ReportError;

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

/// A row the current bucket holds for a reason (first, last, a column's extreme) and its
/// index in the run; `index` is `None` while it holds none. The buffer outlives the bucket,
/// so that holding a row allocates nothing after the first bucket.
#[derive(Debug, Clone, Default)]
struct Slot {
    index: Option<u64>,
    row: Vec<f64>,
}

impl Slot {
    /// The held row's value in `column`, or `empty` when the slot holds no row.
    fn value_or(&self, column: usize, empty: f64) -> f64 {
        match self.index {
            Some(_) => self.row[column],
            None => empty,
        }
    }

    /// Holds `row` (number `index`) from now on.
    fn put(&mut self, index: u64, row: &[f64]) {
        self.index = Some(index);
        self.row.clear();
        self.row.extend_from_slice(row);
    }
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
    first: Slot,
    last: Slot,
    /// Per column, the current bucket's rows of the minimum, maximum and smallest positive
    /// value.
    extremes: Vec<[Slot; 3]>,
    recorded: u64,
    /// Values per row.
    width: usize,
    /// The extremes per column of the rows being folded, found before the slots are updated.
    extremes_of_chunk: ColumnExtremes,
}

/// Per column, the smallest, largest and smallest positive value of a chunk, and `sum 0 y`
/// over the column's values, which is NaN as soon as one `y` is infinite or NaN and 0
/// otherwise. The chunk is read row by row (in memory order) and every column is updated side
/// by side, with no branch per value: the minimum and maximum as selects, the smallest
/// positive value as the minimum of the positive values (the others count as `+inf`), so that
/// the compiler can do two columns per instruction.
#[derive(Debug, Default)]
struct ColumnExtremes {
    least: Vec<f64>,
    greatest: Vec<f64>,
    least_positive: Vec<f64>,
    zeros: Vec<f64>,
}

impl ColumnExtremes {
    /// The extremes of the rows of `chunk`, `width` values each.
    fn scan(&mut self, chunk: &[f64], width: usize) {
        for (column, start) in [
            (&mut self.least, f64::INFINITY),
            (&mut self.greatest, f64::NEG_INFINITY),
            (&mut self.least_positive, f64::INFINITY),
            (&mut self.zeros, 0.0),
        ] {
            column.clear();
            column.resize(width, start);
        }
        let least = &mut self.least[..width];
        let greatest = &mut self.greatest[..width];
        let least_positive = &mut self.least_positive[..width];
        let zeros = &mut self.zeros[..width];
        for row in chunk.chunks_exact(width) {
            let row = &row[..width];
            for j in 0..width {
                let y = row[j];
                least[j] = if y < least[j] { y } else { least[j] };
                greatest[j] = if y > greatest[j] { y } else { greatest[j] };
                let positive = if y > 0.0 { y } else { f64::INFINITY };
                least_positive[j] = if positive < least_positive[j] {
                    positive
                } else {
                    least_positive[j]
                };
                zeros[j] += 0.0 * y;
            }
        }
    }

    /// The rows (in the chunk) that win `column`'s minimum, maximum and smallest-positive
    /// slots holding `held`, as the row-by-row comparison picks them, or `None` if the column
    /// has a non-finite value in the chunk (then [`winners_row_by_row`] decides): a slot is
    /// won if the chunk's extreme beats the held value, by the first row that holds the
    /// extreme (a strict comparison keeps the first of equal values); `values` gives the
    /// column's values in row order.
    fn winners<I: Iterator<Item = f64>>(
        &self,
        column: usize,
        [lo, hi, positive]: [f64; 3],
        values: impl Fn() -> I,
    ) -> Option<[Option<usize>; 3]> {
        if self.zeros.get(column) != Some(&0.0) {
            return None;
        }
        let least = self.least.get(column).copied()?;
        let greatest = self.greatest.get(column).copied()?;
        let least_positive = self.least_positive.get(column).copied()?;
        let first = |extreme: f64| values().position(|y| y == extreme);
        Some([
            if least < lo { first(least) } else { None },
            if greatest > hi { first(greatest) } else { None },
            if least_positive < positive {
                first(least_positive)
            } else {
                None
            },
        ])
    }
}

/// The rows (in the chunk) that win the minimum, maximum and smallest-positive slots holding
/// `held`, comparing each value in row order: the first row below the held minimum, above the
/// held maximum, and above zero below the held smallest positive value wins its slot
/// (non-finite values never do).
fn winners_row_by_row(
    [mut lo, mut hi, mut positive]: [f64; 3],
    values: impl Iterator<Item = f64>,
) -> [Option<usize>; 3] {
    let mut won = [None; 3];
    for (r, y) in values.enumerate() {
        if !y.is_finite() {
            continue;
        }
        if y < lo {
            (lo, won[0]) = (y, Some(r));
        }
        if y > hi {
            (hi, won[1]) = (y, Some(r));
        }
        if y > 0.0 && y < positive {
            (positive, won[2]) = (y, Some(r));
        }
    }
    won
}

impl PeakRows {
    /// A reducer for `columns` values per row and about `expected` rows (fewer or more only
    /// change how many rows a bucket holds).
    pub fn new(columns: usize, expected: u64) -> Self {
        Self {
            per_bucket: expected.div_ceil(PEAK_BUCKETS).max(1),
            kept: Vec::new(),
            first: Slot::default(),
            last: Slot::default(),
            extremes: vec![Default::default(); columns],
            recorded: 0,
            width: columns,
            extremes_of_chunk: ColumnExtremes::default(),
        }
    }

    /// Takes in the next rows, side by side (`columns` values each, as given to
    /// [`Self::new`]; a last incomplete row is ignored). They are folded into the slots in
    /// pieces that lie in one bucket, straight from `rows` (no copy).
    pub fn push_rows(&mut self, rows: &[f64]) {
        let width = self.width.max(1);
        let mut rest = rows;
        while rest.len() >= width {
            let index = self.recorded;
            let into_bucket = index % self.per_bucket;
            if into_bucket == 0 {
                self.close_bucket();
                self.first.put(index, &rest[..width]);
            }
            let left_in_bucket =
                usize::try_from(self.per_bucket - into_bucket).unwrap_or(usize::MAX);
            let count = (rest.len() / width).min(left_in_bucket);
            let (piece, after) = rest.split_at(count * width);
            self.fold(piece);
            rest = after;
        }
    }

    /// Brings the slots up to date with `piece`, rows of the current bucket side by side, as
    /// if each had been compared when it came in: per column, in row order, the first row
    /// below the held minimum, above the held maximum, and above zero below the held smallest
    /// positive value wins its slot (non-finite values never do); the piece's last row
    /// becomes the bucket's last.
    fn fold(&mut self, piece: &[f64]) {
        let width = self.width.max(1);
        let rows = piece.len() / width;
        if rows == 0 {
            return;
        }
        let start = self.recorded;
        self.recorded += rows as u64;
        self.extremes_of_chunk.scan(piece, width);
        let row_at = |r: usize| &piece[r * width..(r + 1) * width];
        // Only finite values are ever held, so an empty slot acts as +inf (minimum, smallest
        // positive) or -inf (maximum): every finite value beats it, as it beats no slot.
        for (column, slots) in self.extremes.iter_mut().enumerate() {
            let [lo, hi, positive] = slots;
            let held = [
                lo.value_or(column, f64::INFINITY),
                hi.value_or(column, f64::NEG_INFINITY),
                positive.value_or(column, f64::INFINITY),
            ];
            // The column's values in row order, one every `width`.
            let values = || {
                piece
                    .get(column..)
                    .unwrap_or_default()
                    .iter()
                    .step_by(width)
                    .copied()
            };
            let won = self
                .extremes_of_chunk
                .winners(column, held, values)
                .unwrap_or_else(|| winners_row_by_row(held, values()));
            for (slot, won) in [lo, hi, positive].into_iter().zip(won) {
                if let Some(won) = won {
                    slot.put(start + won as u64, row_at(won));
                }
            }
        }
        self.last.put(self.recorded - 1, row_at(rows - 1));
    }

    /// Moves the current bucket's distinct rows, in time order, to the kept rows.
    fn close_bucket(&mut self) {
        let mut held: Vec<&mut Slot> = self
            .extremes
            .iter_mut()
            .flat_map(|slots| slots.iter_mut())
            .chain([&mut self.first, &mut self.last])
            .filter(|slot| slot.index.is_some())
            .collect();
        held.sort_by_key(|slot| slot.index);
        let mut previous = None;
        for slot in held {
            if slot.index != previous {
                self.kept.push(slot.row.clone());
                previous = slot.index;
            }
            slot.index = None;
        }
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

    /// `Err(InvalidSeries)` for the file at `path` unless the first column is `time` and
    /// every row has one value per column.
    pub fn validate(&self, path: &Path) -> Result<(), ReportError> {
        let invalid = |reason: String| {
            Err(ReportError::InvalidSeries {
                path: path.to_path_buf(),
                reason,
            })
        };
        if self.columns.first().map(String::as_str) != Some("time") {
            return invalid("the first column must be \"time\"".to_string());
        }
        match self
            .rows
            .iter()
            .position(|row| row.len() != self.columns.len())
        {
            Some(i) => invalid(format!(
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
        let mut batch = Vec::new();
        for k in 0..n {
            let t = k as f64 * 1e-3;
            // A single spike in column 1, a slow ramp crossing zero in column 2.
            let spike = if k == 123_457 { 50.0 } else { (t * 7.0).sin() };
            batch.extend_from_slice(&[t, spike, t - 400.0]);
            if batch.len() == 3 * 4096 {
                peaks.push_rows(&batch);
                batch.clear();
            }
        }
        peaks.push_rows(&batch);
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

    /// A held row and its index, in the oracle below.
    type Held = Option<(u64, Vec<f64>)>;

    /// The reducer as it was before rows were taken in by chunks: every row compared with
    /// the slots when it comes in.
    fn kept_row_by_row(columns: usize, expected: u64, rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let per_bucket = expected.div_ceil(PEAK_BUCKETS).max(1);
        let mut kept = Vec::new();
        let mut bucket: Vec<(u64, Vec<f64>)> = Vec::new();
        let mut extremes: Vec<[Held; 3]> = (0..columns).map(|_| [None, None, None]).collect();
        let mut first = None;
        let mut last = None;
        let close = |bucket: &mut Vec<(u64, Vec<f64>)>, kept: &mut Vec<Vec<f64>>| {
            bucket.sort_by_key(|k| k.0);
            bucket.dedup_by_key(|k| k.0);
            kept.extend(bucket.drain(..).map(|k| k.1));
        };
        for (index, row) in rows.iter().enumerate() {
            let index = index as u64;
            if index.is_multiple_of(per_bucket) {
                for slots in &mut extremes {
                    bucket.extend(slots.iter_mut().filter_map(Option::take));
                }
                bucket.extend(first.take());
                bucket.extend(last.take());
                close(&mut bucket, &mut kept);
                first = Some((index, row.clone()));
            }
            for (column, slots) in extremes.iter_mut().enumerate() {
                let y = row[column];
                if !y.is_finite() {
                    continue;
                }
                let [lo, hi, positive] = slots;
                let held = |slot: &Held| slot.as_ref().map(|k| k.1[column]);
                if held(lo).is_none_or(|v| y < v) {
                    *lo = Some((index, row.clone()));
                }
                if held(hi).is_none_or(|v| y > v) {
                    *hi = Some((index, row.clone()));
                }
                if y > 0.0 && held(positive).is_none_or(|v| y < v) {
                    *positive = Some((index, row.clone()));
                }
            }
            last = Some((index, row.clone()));
        }
        for slots in &mut extremes {
            bucket.extend(slots.iter_mut().filter_map(Option::take));
        }
        bucket.extend(first.take());
        bucket.extend(last.take());
        close(&mut bucket, &mut kept);
        kept
    }

    #[test]
    fn chunks_keep_the_rows_a_row_by_row_comparison_keeps() {
        // Noise with ties (few distinct values), NaN and infinities, sign changes, zeros of
        // both signs; chunks with and without non-finite values; buckets
        // whose size is not a multiple of the chunk, runs shorter and longer than announced.
        let mut next = crate::report::xorshift(0x2545_F491_4F6C_DD1D);
        for (n, expected) in [
            (5_000u64, 5_000u64),
            (300_001, 300_001),
            (7_000, 1_000),
            (999, 90_000),
        ] {
            let rows: Vec<Vec<f64>> = (0..n)
                .map(|k| {
                    let r = next();
                    let special = match r % 97 {
                        0 => f64::NAN,
                        1 => f64::INFINITY,
                        2 => f64::NEG_INFINITY,
                        _ => ((r >> 8) % 9) as f64 - 4.0,
                    };
                    vec![
                        k as f64 * 1e-4,
                        special,
                        ((r >> 20) % 1000) as f64 * 1e-3 - 0.5,
                        // Zeros of both signs tie with each other; the first row wins.
                        [0.0, -0.0, 2.0, -0.0, 0.0, 1.0][((r >> 40) % 6) as usize],
                    ]
                })
                .collect();
            // Batches of every size from one row to more than a bucket, cut anywhere.
            let mut peaks = PeakRows::new(4, expected);
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            let mut rest = flat.as_slice();
            while !rest.is_empty() {
                let count = (1 + next() % 700) as usize * 4;
                let (batch, after) = rest.split_at(count.min(rest.len()));
                peaks.push_rows(batch);
                rest = after;
            }
            let by_chunks = peaks.finish();
            let by_rows = kept_row_by_row(4, expected, &rows);
            let bits = |kept: &[Vec<f64>]| -> Vec<Vec<u64>> {
                kept.iter()
                    .map(|r| r.iter().map(|y| y.to_bits()).collect())
                    .collect()
            };
            assert_eq!(
                bits(&by_chunks),
                bits(&by_rows),
                "{n} rows, {expected} expected"
            );
        }
    }

    #[test]
    fn a_short_run_keeps_every_row() {
        let mut peaks = PeakRows::new(2, 100);
        for k in 0..100 {
            peaks.push_rows(&[f64::from(k), f64::from(k % 7)]);
        }
        let rows = peaks.finish();
        assert_eq!(rows.len(), 100);
    }
}
