//! `results.csv`: every row, every value at full precision, written from rows held in memory
//! ([`write_results_csv`]) or streamed to disk while a run goes ([`ResultsWriter`]).

use std::fs::{self, File};
use std::io::Write;
use std::os::fd::AsRawFd;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

use super::atomic::{sync_folder_of, write_atomically};
use super::error::ReportError;
use super::series::{PeakRows, Series};
use crate::import::cleanup;

/// The largest number of significant digits whose exact decimal expansions [`may_tie`]
/// looks for, as a bound: `10^18`.
const TIE_DIGITS_LIMIT: u64 = 1_000_000_000_000_000_000;

/// `5^k` for `k` below 26 (`5^26 > 10^18`).
const POWERS_OF_FIVE: [u64; 26] = {
    let mut powers = [1u64; 26];
    let mut k = 1;
    while k < powers.len() {
        powers[k] = powers[k - 1] * 5;
        k += 1;
    }
    powers
};

/// `(m, e)` with `a = m 2^e` and `m` odd, for a positive finite `a`.
fn odd_significand(a: f64) -> (u64, i32) {
    let bits = a.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    (m >> zeros, e + zeros as i32)
}

/// Whether two shortest decimals of the positive finite `a` can be equally near it, where
/// zmij and Rust may break the tie differently: only when the exact decimal expansion of `a`
/// has at most 18 significant digits. With `a = m 2^e`, `m` odd, that expansion is the
/// integer `a` for `e >= 0`, else `m 5^-e / 10^-e` with the digits of `m 5^-e`, which has at
/// most 18 digits when `m 5^-e < 10^18`. A value a run computes has a full mantissa and some
/// 50 digits: this is rare.
fn may_tie(a: f64) -> bool {
    let (m, e) = odd_significand(a);
    if e >= 0 {
        return a < 1e18;
    }
    match POWERS_OF_FIVE.get(e.unsigned_abs() as usize) {
        Some(&power) => u128::from(m) * u128::from(power) < u128::from(TIE_DIGITS_LIMIT),
        None => false,
    }
}

/// Bytes of one value's text and the comma after it: longer than any text of [`value_text`]
/// (at most 24 bytes: `-0.0000` and 17 digits, or 17 digits with a sign, a point and
/// `e-308`).
const TEXT_BYTES: usize = 32;

/// A value's text being written into a fixed array (the rare values `core::fmt` formats).
struct TextCursor<'a> {
    text: &'a mut [u8; TEXT_BYTES],
    len: usize,
}

impl std::fmt::Write for TextCursor<'_> {
    fn write_str(&mut self, part: &str) -> std::fmt::Result {
        let end = self.len + part.len();
        let room = self.text.get_mut(self.len..end).ok_or(std::fmt::Error)?;
        room.copy_from_slice(part.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Writes the text of [`format_value`] for `x` to the start of `text`; returns its length.
///
/// zmij (a Schubfach formatter) gives the shortest decimal that parses back to the same bits,
/// laid out as Rust's `{}` in `[1e-5, 1e16)` (Rust's range of plain notation too, except that
/// zmij writes an integral value with ".0"), and as Rust's `{:e}` outside but for the `+` of a
/// positive exponent (`1.5e+16`), which is dropped. Integral values below 1e16 have exact
/// expansions of at most 16 digits, so they take the `may_tie` path, which formats with
/// `core::fmt`.
fn value_text(x: f64, text: &mut [u8; TEXT_BYTES]) -> usize {
    let constant: &[u8] = if x.is_nan() {
        b"NaN"
    } else if x == f64::INFINITY {
        b"inf"
    } else if x == f64::NEG_INFINITY {
        b"-inf"
    } else if x == 0.0 {
        if x.is_sign_negative() {
            b"-0"
        } else {
            b"0"
        }
    } else {
        b""
    };
    if !constant.is_empty() {
        text[..constant.len()].copy_from_slice(constant);
        return constant.len();
    }
    let a = x.abs();
    let plain = (1e-5..1e16).contains(&a);
    if may_tie(a) {
        let mut cursor = TextCursor { text, len: 0 };
        // Every text fits (TEXT_BYTES).
        let _ = if plain {
            std::fmt::Write::write_fmt(&mut cursor, format_args!("{x}"))
        } else {
            std::fmt::Write::write_fmt(&mut cursor, format_args!("{x:e}"))
        };
        return cursor.len;
    }
    let mut buffer = zmij::Buffer::new();
    let digits = buffer.format_finite(x).as_bytes();
    let len = digits.len();
    text[..len].copy_from_slice(digits);
    // An exponent is among the last five bytes (`e-7`, `e+16`, `e-308`); a plain text has
    // no `e`. Only a positive exponent has a `+`.
    if !plain {
        let sign = (3..=5)
            .filter(|&k| k <= len)
            .map(|k| len - k + 1)
            .find(|&at| text[at - 1] == b'e' && text[at] == b'+');
        if let Some(at) = sign {
            text.copy_within(at + 1..len, at);
            return len - 1;
        }
    }
    len
}

/// The shortest decimal that parses back to the same bits (zmij, a Schubfach formatter), laid
/// out as Rust's `{}` for magnitudes in `[1e-5, 1e16)` and zero (`0.001`, `12`, `-0`) and as
/// `{:e}` outside (`1e-7`, `1.5e16`); `NaN`, `inf`, `-inf` for non-finite values. The text is
/// the one Rust's formatting gives (which also formats the rare values of `may_tie`), at a
/// fraction of its cost.
pub fn format_value(out: &mut Vec<u8>, x: f64) {
    let mut text = [0u8; TEXT_BYTES];
    let len = value_text(x, &mut text);
    out.extend_from_slice(&text[..len]);
}

/// A header field, quoted (RFC 4180) when it holds `,`, `"` or a line break.
fn push_field(out: &mut Vec<u8>, name: &str) {
    if name.contains([',', '"', '\n', '\r']) {
        out.push(b'"');
        out.extend_from_slice(name.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(name.as_bytes());
    }
}

/// The header line of `columns`.
fn header(columns: &[String]) -> Vec<u8> {
    let mut out = Vec::new();
    for (i, name) in columns.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        push_field(&mut out, name);
    }
    out.push(b'\n');
    out
}

/// The text of the value a column held in the previous row, with the comma that follows it: a
/// column that holds its value (a parameter, an inactive mode's zero, a held torque) gets the
/// same text again without formatting it, since equal bits have equal text.
#[derive(Clone, Copy)]
struct ColumnText {
    bits: u64,
    /// The text's length and its comma's; 0 while the column has no remembered text (every
    /// text has at least one byte).
    len: usize,
    bytes: [u8; TEXT_BYTES],
}

impl ColumnText {
    const EMPTY: ColumnText = ColumnText {
        bits: 0,
        len: 0,
        bytes: [0; TEXT_BYTES],
    };
}

/// Formats rows of a fixed width, remembering each column's latest text.
struct RowFormatter {
    columns: Vec<ColumnText>,
}

impl RowFormatter {
    fn new(width: usize) -> Self {
        RowFormatter {
            columns: vec![ColumnText::EMPTY; width],
        }
    }

    /// One line of values, `\n` ended: the text of [`format_value`] for every value, each
    /// followed by a comma, the last one's replaced by the line break. Each column's text is
    /// appended as its whole fixed-size array (a copy of constant length, no call) and the
    /// line cut back to its end.
    fn push_row(&mut self, out: &mut Vec<u8>, row: &[f64]) {
        if row.is_empty() {
            out.push(b'\n');
            return;
        }
        if self.columns.len() < row.len() {
            self.columns.resize(row.len(), ColumnText::EMPTY);
        }
        out.reserve(row.len() * TEXT_BYTES);
        for (&x, column) in row.iter().zip(self.columns.iter_mut()) {
            let bits = x.to_bits();
            if column.len == 0 || column.bits != bits {
                let len = value_text(x, &mut column.bytes);
                column.bytes[len] = b',';
                column.len = len + 1;
                column.bits = bits;
            }
            let end = out.len() + column.len;
            out.extend_from_slice(&column.bytes);
            out.truncate(end);
        }
        if let Some(last) = out.last_mut() {
            *last = b'\n';
        }
    }
}

/// Writes `series` as CSV (header row, then one line per row, `\n` endings)
/// atomically to `path`.
pub fn write_results_csv(path: &Path, series: &Series) -> Result<(), ReportError> {
    series.validate(path)?;
    let mut out = header(series.columns);
    out.reserve(24 * series.columns.len() * series.rows.len());
    let mut formatter = RowFormatter::new(series.columns.len());
    for row in series.rows {
        formatter.push_row(&mut out, row);
    }
    write_atomically(path, &out)
}

/// Rows handed to the formatting thread at a time.
const BATCH_ROWS: usize = 4096;
/// Batches in flight between the run and the formatting thread: the memory bound of the
/// stream is `(BATCHES + 2) * BATCH_ROWS` rows.
const BATCHES: usize = 2;

/// The name of the partial file of `target` while process `pid` writes it.
fn partial_name(target: &Path, pid: u32) -> PathBuf {
    let name = target.file_name().map_or_else(
        || "results.csv".into(),
        |n| n.to_string_lossy().into_owned(),
    );
    target.with_file_name(format!(".{name}.partial-pid{pid}"))
}

/// What the sync thread of [`DataSyncer`] makes durable: the data written to a file so far.
trait DataSync: Send + 'static {
    /// `fdatasync(2)`: the data written so far, and the metadata needed to read it back.
    fn sync_data(&self) -> std::io::Result<()>;
}

impl DataSync for File {
    fn sync_data(&self) -> std::io::Result<()> {
        File::sync_data(self)
    }
}

/// Makes the data written to a file durable while more is being written, on a thread of its
/// own: after each [`DataSyncer::written`] it calls `fdatasync` for everything written so far
/// (calls that come while one is under way are folded into the next). The final `fsync` of
/// the file then waits only for the data written since the last of them, not for the whole
/// file: on this project's machines a 32.6 MB `results.csv` took 30 to 46 ms in its one
/// `fsync` at the end of a run, on the critical path (`strace -f -T -e trace=fsync`). The
/// thread only waits on the device; an error of any of its calls is returned by
/// [`DataSyncer::finish`] (Linux reports a writeback error to one `fsync` of an open file
/// only, so it must not be dropped here).
struct DataSyncer {
    /// `None` once finished.
    notify: Option<SyncSender<()>>,
    thread: JoinHandle<std::io::Result<()>>,
}

impl DataSyncer {
    /// Starts the thread for `file` (for a results file, a second handle of the same open
    /// file).
    fn start(file: impl DataSync) -> std::io::Result<Self> {
        let (notify, written) = mpsc::sync_channel::<()>(1);
        let thread = std::thread::Builder::new()
            .name("results-csv-sync".into())
            .spawn(move || {
                for () in written {
                    file.sync_data()?;
                }
                Ok(())
            })?;
        Ok(Self {
            notify: Some(notify),
            thread,
        })
    }

    /// More data was written: sync it when the call under way, if any, returns.
    fn written(&self) {
        // Full: a sync is already due, which takes this data too. Disconnected: the thread
        // stopped on an error, which `finish` returns.
        if let Some(notify) = &self.notify {
            let _ = notify.try_send(());
        }
    }

    /// Waits for the sync under way; returns the first error of any of them.
    fn finish(mut self) -> std::io::Result<()> {
        self.notify = None;
        self.thread
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the sync thread panicked")))
    }
}

/// Rows handed to the formatting thread: `rows` side by side; `last` is set on the final
/// batch of a stream (which may be empty).
struct Batch {
    rows: Vec<f64>,
    last: bool,
}

/// `results.csv` streamed to disk while a run goes: rows are collected in batches that a
/// second thread takes in for the report's plots ([`PeakRows`], folded straight from the
/// batch) and formats into a buffer written with one call per batch, so stepping, decimation
/// and formatting overlap and memory does not grow with the horizon. The run's thread only
/// copies each row into the batch. The file is written under a partial name in the target's
/// folder (`.results.csv.partial-pid<PID>`), moved to the target by [`finish`] and removed
/// when the writer is dropped unfinished (an error), on SIGINT/SIGTERM and on a crash (the
/// name is registered with [`cleanup`]).
///
/// [`finish`]: ResultsWriter::finish
pub struct ResultsWriter {
    target: PathBuf,
    partial: PathBuf,
    columns: usize,
    batch: Vec<f64>,
    /// `None` once the last batch is sent.
    send: Option<SyncSender<Batch>>,
    spare: Receiver<Vec<f64>>,
    /// The rows [`PeakRows`] kept, sent by the formatting thread once it has folded the last
    /// batch (before it formats it).
    kept: Receiver<Vec<Vec<f64>>>,
    thread: Option<JoinHandle<Result<(), std::io::Error>>>,
    rows: u64,
}

impl ResultsWriter {
    /// Creates the partial file beside `target` and writes the header of `columns`; the
    /// report's rows are kept for about `expected_rows` rows ([`PeakRows::new`]).
    pub fn create(
        target: &Path,
        columns: &[String],
        expected_rows: u64,
    ) -> Result<Self, ReportError> {
        let partial = partial_name(target, std::process::id());
        let file = cleanup::create_registered(|| File::create(&partial), |_| partial.clone())
            .map_err(|source| ReportError::Io {
                path: target.to_path_buf(),
                source,
            })?;
        let started = file
            .try_clone()
            .and_then(DataSyncer::start)
            .and_then(|syncer| Self::start(target, &partial, file, syncer, columns, expected_rows));
        match started {
            Ok(writer) => Ok(writer),
            Err(source) => {
                let _ = fs::remove_file(&partial);
                cleanup::unregister(&partial);
                Err(ReportError::Io {
                    path: target.to_path_buf(),
                    source,
                })
            }
        }
    }

    /// Writes the header into `file` and starts the formatting thread, which hands what it
    /// writes to `syncer` (started for `file`).
    fn start(
        target: &Path,
        partial: &Path,
        file: File,
        syncer: DataSyncer,
        columns: &[String],
        expected_rows: u64,
    ) -> Result<Self, std::io::Error> {
        file.set_permissions(fs::Permissions::from_mode(0o644))?;
        let mut out = file;
        let head = header(columns);
        out.write_all(&head)?;
        let mut written = head.len() as libc::off64_t;
        let (send, receive) = mpsc::sync_channel::<Batch>(BATCHES);
        let (give_back, spare) = mpsc::sync_channel::<Vec<f64>>(BATCHES + 1);
        let (send_kept, kept) = mpsc::sync_channel::<Vec<Vec<f64>>>(1);
        let width = columns.len().max(1);
        let mut peaks = Some(PeakRows::new(columns.len(), expected_rows));
        let thread = std::thread::Builder::new()
            .name("results-csv".into())
            .spawn(move || {
                let mut text = Vec::with_capacity(24 * width * BATCH_ROWS);
                let mut formatter = RowFormatter::new(width);
                for batch in receive {
                    if let Some(folding) = &mut peaks {
                        folding.push_rows(&batch.rows);
                    }
                    // The report needs the kept rows, the file not yet: they go first.
                    if batch.last {
                        if let Some(done) = peaks.take() {
                            let _ = send_kept.send(done.finish());
                        }
                    }
                    text.clear();
                    for row in batch.rows.chunks(width) {
                        formatter.push_row(&mut text, row);
                    }
                    // A batch's text is its own buffer: one write per batch.
                    out.write_all(&text)?;
                    // Start writing the batch back now, so that the final fsync has little
                    // left to wait for (Linux; a hint, its result does not matter).
                    // SAFETY: the descriptor is open; the range is the batch just written.
                    unsafe {
                        libc::sync_file_range(
                            out.as_raw_fd(),
                            written,
                            text.len() as libc::off64_t,
                            libc::SYNC_FILE_RANGE_WRITE,
                        )
                    };
                    written += text.len() as libc::off64_t;
                    syncer.written();
                    // The run may have enough spare batches already.
                    let _ = give_back.try_send(batch.rows);
                }
                syncer.finish()?;
                out.sync_all()
            })?;
        Ok(Self {
            target: target.to_path_buf(),
            partial: partial.to_path_buf(),
            columns: columns.len(),
            batch: Vec::with_capacity(BATCH_ROWS * width),
            send: Some(send),
            spare,
            kept,
            thread: Some(thread),
            rows: 0,
        })
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Appends one row (one value per column).
    pub fn push(&mut self, row: &[f64]) -> Result<(), ReportError> {
        if row.len() != self.columns {
            return Err(ReportError::InvalidSeries {
                path: self.target.clone(),
                reason: format!(
                    "row {} has {} values for {} columns",
                    self.rows,
                    row.len(),
                    self.columns
                ),
            });
        }
        self.batch.extend_from_slice(row);
        self.rows += 1;
        if self.batch.len() >= BATCH_ROWS * self.columns.max(1) {
            self.hand_over(false)?;
        }
        Ok(())
    }

    /// Sends the current batch to the formatting thread (`last`: no more follow).
    fn hand_over(&mut self, last: bool) -> Result<(), ReportError> {
        let next = if last {
            Vec::new()
        } else {
            self.spare
                .try_recv()
                .unwrap_or_else(|_| Vec::with_capacity(self.batch.capacity()))
        };
        let rows = std::mem::replace(&mut self.batch, next);
        self.batch.clear();
        let sent = self
            .send
            .as_ref()
            .is_some_and(|s| s.send(Batch { rows, last }).is_ok());
        if last {
            self.send = None;
        }
        if sent {
            Ok(())
        } else {
            // The thread stopped on an error: report it.
            Err(self.stopped())
        }
    }

    /// The error the formatting thread stopped on.
    fn stopped(&mut self) -> ReportError {
        self.join().err().unwrap_or_else(|| ReportError::Io {
            path: self.target.clone(),
            source: std::io::Error::other("the formatting thread stopped"),
        })
    }

    /// Waits for the formatting thread to write what it was given.
    fn join(&mut self) -> Result<(), ReportError> {
        self.send = None;
        let io = |source| ReportError::Io {
            path: self.target.clone(),
            source,
        };
        match self.thread.take().map(JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(source))) => Err(io(source)),
            Some(Err(_)) => Err(io(std::io::Error::other("the formatting thread panicked"))),
        }
    }

    /// Hands the remaining rows to the formatting thread and tells it that no more come;
    /// returns the rows [`PeakRows`] kept of the whole stream, for the report's plots. The
    /// thread folds the last rows first, then formats, writes and syncs them while the caller
    /// goes on; [`Self::finish`] waits for it.
    pub fn close(&mut self) -> Result<Vec<Vec<f64>>, ReportError> {
        if self.send.is_some() {
            self.hand_over(true)?;
        }
        match self.kept.recv() {
            Ok(kept) => Ok(kept),
            Err(_) => Err(self.stopped()),
        }
    }

    /// Writes the remaining rows, syncs the file, moves it to the target and syncs the
    /// target's folder; returns the number of rows.
    pub fn finish(self) -> Result<u64, ReportError> {
        let target = self.target.clone();
        let rows = self.move_into_place()?;
        sync_folder_of(&target)?;
        Ok(rows)
    }

    /// [`Self::finish`] without syncing the folder, for a caller that moves more files into it
    /// and syncs it once ([`sync_folder_of`]).
    pub fn move_into_place(mut self) -> Result<u64, ReportError> {
        if self.send.is_some() {
            self.hand_over(true)?;
        }
        self.join()?;
        fs::rename(&self.partial, &self.target).map_err(|source| ReportError::Io {
            path: self.target.clone(),
            source,
        })?;
        cleanup::unregister(&self.partial);
        Ok(self.rows)
    }
}

impl Drop for ResultsWriter {
    /// An unfinished stream (the run failed) leaves no partial file.
    fn drop(&mut self) {
        let _ = self.join();
        if self.partial.exists() {
            let _ = fs::remove_file(&self.partial);
        }
        cleanup::unregister(&self.partial);
    }
}

/// Removes the partial results files in `dir` left by processes that no longer exist (killed
/// with SIGKILL); returns how many were removed.
pub fn remove_stale_partials(dir: &Path) -> usize {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|entry| {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            name.starts_with('.')
                && name
                    .rsplit_once(".partial-pid")
                    .and_then(|(_, pid)| pid.parse::<i32>().ok())
                    .is_some_and(|pid| !cleanup::alive(pid))
        })
        .filter(|entry| fs::remove_file(entry.path()).is_ok())
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rust's own shortest round-trip layout, which `format_value` must reproduce.
    fn reference(x: f64) -> String {
        let a = x.abs();
        if a == 0.0 || !a.is_finite() || (1e-5..1e16).contains(&a) {
            format!("{x}")
        } else {
            format!("{x:e}")
        }
    }

    fn formatted(x: f64) -> String {
        let mut out = Vec::new();
        format_value(&mut out, x);
        String::from_utf8(out).expect("ASCII")
    }

    #[test]
    fn the_text_is_rusts_and_parses_back_to_the_same_bits() {
        let mut special = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-5,
            9.999_999_999_999_999e-6,
            1e16,
            9_999_999_999_999_998.0,
            1e-7,
            1.5e-7,
            123_456.0,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            std::f64::consts::PI,
            1e21,
            1e22,
            1e23,
            0.3,
            2.0f64.powi(60),
            f64::from_bits(0xc088_642c_2000_0000),
            0.5,
            0.25,
            1e-4 * 3.0,
        ];
        for e in -30..30 {
            special.push(10f64.powi(e));
            special.push(-3.25 * 10f64.powi(e));
        }
        // A xorshift stream of bit patterns: every exponent, sign and mantissa.
        let mut next = crate::report::xorshift(0x9E37_79B9_7F4A_7C15);
        for _ in 0..500_000 {
            let bits = next();
            special.push(f64::from_bits(bits));
            // Values of the size a run records.
            special.push(f64::from_bits(bits) % 1000.0);
            // Short mantissas, where shortest decimals can tie.
            special.push(f64::from_bits(bits & !((1 << 30) - 1)) % 1e6);
        }
        for x in special {
            let text = formatted(x);
            assert_eq!(text, reference(x), "bits {:#x}", x.to_bits());
            if x.is_finite() {
                let back: f64 = text.parse().expect("parses");
                assert_eq!(back.to_bits(), x.to_bits(), "{text}");
            }
        }
    }

    /// [`may_tie`] as it was first written: the digits of `m 5^-e`, one factor of 5 at a time.
    fn may_tie_factor_by_factor(a: f64) -> bool {
        const LIMIT: u64 = 1_000_000_000_000_000_000;
        let (m, e) = odd_significand(a);
        if e >= 0 {
            return a < 1e18;
        }
        let mut digits = m;
        for _ in 0..-e {
            match digits.checked_mul(5) {
                Some(d) if d < LIMIT => digits = d,
                _ => return false,
            }
        }
        digits < LIMIT
    }

    #[test]
    fn the_table_of_powers_of_five_finds_the_ties_the_factor_loop_finds() {
        let mut next = crate::report::xorshift(0x2545_F491_4F6C_DD1D);
        let mut values = vec![f64::MIN_POSITIVE, 5e-324, 1e18, 1e18f64.next_down(), 0.5];
        for _ in 0..300_000 {
            let bits = next();
            // Short mantissas of every exponent (the ties), and full ones.
            let x = f64::from_bits(bits & 0x7fff_ffff_ffff_ffff);
            values.push(x);
            values.push(f64::from_bits(x.to_bits() & !((1 << (bits % 53)) - 1)));
        }
        for k in 0..64 {
            // m 2^-k for small odd m: the boundary m 5^k near 10^18.
            for m in [1u32, 3, 7, 9, 11, 13] {
                values.push(f64::from(m) / 2f64.powi(k));
            }
        }
        let mut ties = 0;
        for a in values.into_iter().filter(|a| a.is_finite() && *a > 0.0) {
            assert_eq!(may_tie(a), may_tie_factor_by_factor(a), "{a:e}");
            ties += usize::from(may_tie(a));
        }
        assert!(ties > 1000, "the values hold ties: {ties}");
    }

    #[test]
    fn rows_of_every_kind_of_value_are_their_values_texts() {
        // Positive exponents (whose `+` zmij writes), negative ones, plain values, ties and
        // constants side by side in one line, formatted and then remembered.
        let values = [
            1.5e16,
            -1e21,
            1.234_567_890_123_456_7e300,
            7.18e-9,
            -2.5e-308,
            5e-324,
            0.1,
            -12.0,
            0.0,
            -0.0,
            f64::NAN,
            f64::NEG_INFINITY,
            9.999_999_999_999_999e-6,
            1e-5,
        ];
        let mut formatter = RowFormatter::new(values.len());
        for _ in 0..2 {
            let mut line = Vec::new();
            formatter.push_row(&mut line, &values);
            let expected: Vec<String> = values.iter().map(|&x| reference(x)).collect();
            assert_eq!(
                String::from_utf8(line).expect("ASCII"),
                expected.join(",") + "\n"
            );
        }
    }

    #[test]
    fn remembered_column_texts_are_the_texts_of_their_values() {
        // Columns that hold, change, flip the sign of zero, repeat after a change, and hold
        // non-finite values with other payloads: every line must be the values' own texts.
        let nan_payload = f64::from_bits(f64::NAN.to_bits() | 1);
        let rows: Vec<Vec<f64>> = (0..200)
            .map(|k| {
                let t = f64::from(k) * 1e-4;
                vec![
                    t,
                    0.875,
                    if k % 3 == 0 { 0.0 } else { -0.0 },
                    if k < 100 { 1.0 / 3.0 } else { 2.0 / 3.0 },
                    if k % 2 == 0 { f64::NAN } else { nan_payload },
                    if k % 7 == 0 {
                        f64::INFINITY
                    } else {
                        -1e-300 * f64::from(k % 5)
                    },
                    (t * 40.0).sin() * 1e-7,
                ]
            })
            .collect();
        let mut formatter = RowFormatter::new(rows[0].len());
        for row in &rows {
            let mut line = Vec::new();
            formatter.push_row(&mut line, row);
            let expected: Vec<String> = row.iter().map(|&x| formatted(x)).collect();
            assert_eq!(
                String::from_utf8(line).expect("ASCII"),
                expected.join(",") + "\n"
            );
        }
    }

    #[test]
    fn a_stream_writes_what_the_in_memory_writer_writes() {
        let dir = tempfile::tempdir().expect("temp dir");
        let columns = vec!["time".to_string(), "a,b".to_string()];
        let rows: Vec<Vec<f64>> = (0..10_000)
            .map(|k| vec![f64::from(k) * 1e-4, (f64::from(k) * 0.37).sin()])
            .collect();
        let whole = dir.path().join("whole.csv");
        write_results_csv(
            &whole,
            &Series {
                columns: &columns,
                rows: &rows,
                recorded: rows.len(),
            },
        )
        .expect("written");
        let streamed = dir.path().join("results.csv");
        let mut writer = ResultsWriter::create(&streamed, &columns, 10_000).expect("created");
        assert!(partial_name(&streamed, std::process::id()).exists());
        for row in &rows {
            writer.push(row).expect("pushed");
        }
        assert_eq!(writer.finish().expect("finished"), 10_000);
        assert_eq!(
            fs::read(&whole).expect("read"),
            fs::read(&streamed).expect("read")
        );
        let names: Vec<_> = fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn an_unfinished_stream_leaves_nothing() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("results.csv");
        let columns = vec!["time".to_string()];
        let mut writer = ResultsWriter::create(&target, &columns, 20_000).expect("created");
        for k in 0..20_000 {
            writer.push(&[f64::from(k)]).expect("pushed");
        }
        let error = writer.push(&[1.0, 2.0]).expect_err("a row of two values");
        assert!(error
            .to_string()
            .contains("row 20000 has 2 values for 1 columns"));
        drop(writer);
        assert_eq!(fs::read_dir(dir.path()).expect("list").count(), 0);
    }

    /// A sync step that fails as `fdatasync` does on a writeback error (EIO), counting its
    /// calls.
    struct FailingSync(std::sync::Arc<std::sync::atomic::AtomicUsize>);

    impl DataSync for FailingSync {
        fn sync_data(&self) -> std::io::Result<()> {
            self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            Err(std::io::Error::from_raw_os_error(libc::EIO))
        }
    }

    /// Streams `rows` rows of one column into `target` as [`ResultsWriter::create`] does (the
    /// partial file created and registered beside it), but writing into `out` and syncing
    /// with `syncer`; returns what [`ResultsWriter::finish`] returns.
    fn stream_through(
        target: &Path,
        out: Option<File>,
        syncer: impl DataSync,
        rows: u32,
    ) -> Result<u64, ReportError> {
        let partial = partial_name(target, std::process::id());
        let file = cleanup::create_registered(|| File::create(&partial), |_| partial.clone())
            .expect("partial created");
        let out = out.unwrap_or(file);
        let columns = vec!["time".to_string()];
        let writer = ResultsWriter::start(
            target,
            &partial,
            out,
            DataSyncer::start(syncer).expect("sync thread"),
            &columns,
            u64::from(rows),
        );
        let mut writer = writer.expect("started");
        // A push that finds the formatting thread stopped reports its error, as `finish` does.
        for k in 0..rows {
            writer.push(&[f64::from(k)])?;
        }
        writer.finish()
    }

    /// The names in `dir`.
    fn names(dir: &Path) -> Vec<std::ffi::OsString> {
        fs::read_dir(dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect()
    }

    #[test]
    fn a_failing_sync_of_the_streamed_data_fails_the_stream_and_leaves_nothing() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("results.csv");
        let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        // Three batches: the sync thread is woken while the stream goes, and only its calls
        // fail (the final fsync of the real file succeeds).
        let rows = 3 * BATCH_ROWS as u32;
        let error = stream_through(&target, None, FailingSync(calls.clone()), rows)
            .expect_err("a failing fdatasync fails the stream");
        assert!(calls.load(std::sync::atomic::Ordering::SeqCst) >= 1);
        assert_failed_and_left_nothing(&error.to_string(), &target, libc::EIO);
    }

    /// `message` names `target` and the OS error `errno`, and `target`'s folder is empty.
    fn assert_failed_and_left_nothing(message: &str, target: &Path, errno: i32) {
        assert!(
            message.starts_with(&format!("cannot write {}: ", target.display())),
            "{message}"
        );
        assert!(
            message.contains(&std::io::Error::from_raw_os_error(errno).to_string()),
            "{message}"
        );
        let dir = target.parent().expect("a folder");
        assert!(names(dir).is_empty(), "{:?}", names(dir));
    }

    #[test]
    fn a_failing_write_of_a_batch_fails_the_stream_and_leaves_nothing() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("results.csv");
        // The batches go into a pipe whose reading end is closed once the header is read:
        // the header's write succeeds, and as the 16 batches (about 380 kB) are more than a
        // pipe holds (64 KiB), a batch's write waits for the reader and fails once it is gone
        // (EPIPE; Rust ignores SIGPIPE). With fewer bytes than the pipe holds, every write
        // could succeed before the reader closes and the stream fail only at its fsync.
        let (mut reading, writing) = std::io::pipe().expect("pipe");
        let header_read = std::thread::spawn(move || {
            let mut head = [0u8; 5];
            std::io::Read::read_exact(&mut reading, &mut head).map(|()| head)
        });
        let out = File::from(std::os::fd::OwnedFd::from(writing));
        let synced = dir.path().join("synced");
        let syncer = File::create(&synced).expect("a file to sync");
        fs::remove_file(&synced).expect("removed");
        let error = stream_through(&target, Some(out), syncer, 16 * BATCH_ROWS as u32)
            .expect_err("a failing write fails the stream");
        assert_eq!(
            &header_read.join().expect("reader").expect("read"),
            b"time\n"
        );
        assert_failed_and_left_nothing(&error.to_string(), &target, libc::EPIPE);
    }

    #[test]
    fn partials_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("results.csv");
        // A process id above the kernel's limit (4194304) never exists.
        let dead = partial_name(&target, 4_194_305);
        let own = partial_name(&target, std::process::id());
        fs::write(&dead, "time\n").expect("written");
        fs::write(&own, "time\n").expect("written");
        assert_eq!(remove_stale_partials(dir.path()), 1);
        assert!(!dead.exists());
        assert!(own.exists());
    }
}
