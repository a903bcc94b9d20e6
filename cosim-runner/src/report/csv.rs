//! `results.csv`: every row, every value at full precision, written from rows held in memory
//! ([`write_results_csv`]) or streamed to disk while a run goes ([`ResultsWriter`]).

use std::fs::{self, File};
use std::io::Write;
use std::os::fd::AsRawFd;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::series::Series;
use crate::import::cleanup;

/// Whether two shortest decimals of the positive finite `a` can be equally near it, where
/// zmij and Rust may break the tie differently: only when the exact decimal expansion of `a`
/// has at most 18 significant digits. With `a = m 2^e`, `m` odd, that expansion is the
/// integer `a` for `e >= 0`, else `m 5^-e / 10^-e` with the digits of `m 5^-e`. A value a run
/// computes has a full mantissa and some 50 digits: this is rare.
fn may_tie(a: f64) -> bool {
    const LIMIT: u64 = 1_000_000_000_000_000_000;
    let bits = a.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    let (m, e) = (m >> zeros, e + zeros as i32);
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

/// The shortest decimal that parses back to the same bits (zmij, a Schubfach formatter), laid
/// out as Rust's `{}` for magnitudes in `[1e-5, 1e16)` and zero (`0.001`, `12`, `-0`) and as
/// `{:e}` outside (`1e-7`, `1.5e16`); `NaN`, `inf`, `-inf` for non-finite values. The text is
/// the one Rust's formatting gives (which also formats the rare values of `may_tie`), at a
/// fraction of its cost.
pub fn format_value(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let a = x.abs();
    if a == 0.0 {
        out.extend_from_slice(if x.is_sign_negative() { b"-0" } else { b"0" });
        return;
    }
    let plain = (1e-5..1e16).contains(&a);
    if may_tie(a) {
        // Writing to a Vec cannot fail.
        let _ = if plain {
            write!(out, "{x}")
        } else {
            write!(out, "{x:e}")
        };
        return;
    }
    let mut buffer = zmij::Buffer::new();
    if plain {
        // In this range zmij lays the digits out as Rust's `{}` does, except that it writes
        // an integral value with ".0" (`12.0` for `12`); integral values below 1e16 have
        // exact expansions of at most 16 digits and took the `may_tie` path above.
        let text = buffer.format_finite(x).as_bytes();
        if !text.contains(&b'e') {
            out.extend_from_slice(text);
            return;
        }
    }
    let (digits, exponent) = decimal(buffer.format_finite(a).as_bytes());
    let digits = &digits.bytes[..digits.len];
    // At most a sign, "0.", 4 zeros and 17 digits, or 17 digits, 15 zeros and a point, or
    // 17 digits, a point, "e-" and 3 digits.
    let mut text = Text {
        bytes: [0; 48],
        len: 0,
    };
    if x.is_sign_negative() {
        text.push(b"-");
    }
    if plain {
        // Plain notation: the value is 0.d1d2... * 10^(exponent + 1).
        let point = exponent + 1;
        if point <= 0 {
            text.push(b"0.");
            text.push(&ZEROS[..point.unsigned_abs() as usize]);
            text.push(digits);
        } else {
            let point = point as usize;
            if point >= digits.len() {
                text.push(digits);
                text.push(&ZEROS[..point - digits.len()]);
            } else {
                text.push(&digits[..point]);
                text.push(b".");
                text.push(&digits[point..]);
            }
        }
    } else {
        text.push(&digits[..1]);
        if digits.len() > 1 {
            text.push(b".");
            text.push(&digits[1..]);
        }
        text.push(if exponent < 0 { b"e-" } else { b"e" });
        let mut magnitude = exponent.unsigned_abs();
        let mut figures = [0u8; 4];
        let mut at = figures.len();
        loop {
            at -= 1;
            figures[at] = b'0' + (magnitude % 10) as u8;
            magnitude /= 10;
            if magnitude == 0 {
                break;
            }
        }
        text.push(&figures[at..]);
    }
    out.extend_from_slice(&text.bytes[..text.len]);
}

/// Zeros to pad plain notation with (at most 16).
const ZEROS: &[u8; 16] = b"0000000000000000";

/// One value's text, built on the stack.
struct Text {
    bytes: [u8; 48],
    len: usize,
}

impl Text {
    #[inline]
    fn push(&mut self, part: &[u8]) {
        self.bytes[self.len..self.len + part.len()].copy_from_slice(part);
        self.len += part.len();
    }
}

/// Up to 17 significant decimal digits, no leading or trailing zeros.
struct Digits {
    bytes: [u8; 24],
    len: usize,
}

/// The significant digits and the decimal exponent `e` of a positive number printed by zmij
/// (`d1.d2d3... * 10^e`, whichever of zmij's plain or exponent layouts it used).
fn decimal(text: &[u8]) -> (Digits, i32) {
    let (mantissa, mut exponent) = match text.iter().rposition(|&b| b == b'e') {
        Some(at) => (&text[..at], parse_exponent(&text[at + 1..])),
        None => (text, 0),
    };
    let (whole, fraction): (&[u8], &[u8]) = match mantissa.iter().position(|&b| b == b'.') {
        Some(at) => (&mantissa[..at], &mantissa[at + 1..]),
        None => (mantissa, &[]),
    };
    let mut digits = Digits {
        bytes: [0; 24],
        len: 0,
    };
    let mut take = |part: &[u8]| {
        let n = part.len().min(digits.bytes.len() - digits.len);
        digits.bytes[digits.len..digits.len + n].copy_from_slice(&part[..n]);
        digits.len += n;
    };
    if whole.iter().any(|&b| b != b'0') {
        // zmij writes no leading zeros before the point but a lone "0".
        exponent += whole.len() as i32 - 1;
        take(whole);
        take(fraction);
    } else {
        let zeros = fraction.iter().take_while(|&&b| b == b'0').count();
        exponent -= zeros as i32 + 1;
        take(&fraction[zeros..]);
    }
    while digits.len > 1 && digits.bytes[digits.len - 1] == b'0' {
        digits.len -= 1;
    }
    (digits, exponent)
}

/// The exponent after zmij's `e` (`-7`, `+16` or `16`).
fn parse_exponent(text: &[u8]) -> i32 {
    let (negative, text) = match text.first() {
        Some(b'-') => (true, &text[1..]),
        Some(b'+') => (false, &text[1..]),
        _ => (false, text),
    };
    let magnitude = text
        .iter()
        .fold(0i32, |e, &b| e * 10 + i32::from(b.wrapping_sub(b'0')));
    if negative {
        -magnitude
    } else {
        magnitude
    }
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

/// The text of the value a column held in the previous row: a column that holds its value
/// (a parameter, an inactive mode's zero, a held torque) gets the same text again without
/// formatting it, since equal bits have equal text.
#[derive(Clone, Copy)]
struct ColumnText {
    bits: u64,
    /// 0 while the column has no remembered text (every text has at least one byte).
    len: u8,
    bytes: [u8; COLUMN_TEXT_BYTES],
}

/// Longer than any text of [`format_value`] (at most 24 bytes: `-0.0000` and 17 digits, or 17
/// digits with a sign, a point and `e-308`).
const COLUMN_TEXT_BYTES: usize = 31;

impl ColumnText {
    const EMPTY: ColumnText = ColumnText {
        bits: 0,
        len: 0,
        bytes: [0; COLUMN_TEXT_BYTES],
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

    /// One line of values, `\n` ended: the text of [`format_value`] for every value.
    fn push_row(&mut self, out: &mut Vec<u8>, row: &[f64]) {
        if self.columns.len() < row.len() {
            self.columns.resize(row.len(), ColumnText::EMPTY);
        }
        for (i, (&x, column)) in row.iter().zip(self.columns.iter_mut()).enumerate() {
            if i > 0 {
                out.push(b',');
            }
            let bits = x.to_bits();
            if column.len > 0 && column.bits == bits {
                out.extend_from_slice(&column.bytes[..usize::from(column.len)]);
                continue;
            }
            let start = out.len();
            format_value(out, x);
            let text = &out[start..];
            column.bits = bits;
            if text.len() <= COLUMN_TEXT_BYTES {
                column.bytes[..text.len()].copy_from_slice(text);
                column.len = text.len() as u8;
            } else {
                column.len = 0;
            }
        }
        out.push(b'\n');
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

/// `results.csv` streamed to disk while a run goes: rows are collected in batches that a
/// second thread formats into a buffer and writes with one call per batch, so stepping and formatting overlap and
/// memory does not grow with the horizon. The file is written under a partial name in the
/// target's folder (`.results.csv.partial-pid<PID>`), moved to the target by [`finish`]
/// and removed when the writer is dropped unfinished (an error), on SIGINT/SIGTERM and on a
/// crash (the name is registered with [`cleanup`]).
///
/// [`finish`]: ResultsWriter::finish
pub struct ResultsWriter {
    target: PathBuf,
    partial: PathBuf,
    columns: usize,
    batch: Vec<f64>,
    send: Option<SyncSender<Vec<f64>>>,
    spare: Receiver<Vec<f64>>,
    thread: Option<JoinHandle<Result<(), std::io::Error>>>,
    rows: u64,
}

impl ResultsWriter {
    /// Creates the partial file beside `target` and writes the header of `columns`.
    pub fn create(target: &Path, columns: &[String]) -> Result<Self, ReportError> {
        let partial = partial_name(target, std::process::id());
        let file = File::create(&partial).map_err(|source| ReportError::Io {
            path: target.to_path_buf(),
            source,
        })?;
        cleanup::register(&partial);
        match Self::start(target, &partial, file, columns) {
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

    /// Writes the header into `file` and starts the formatting thread.
    fn start(
        target: &Path,
        partial: &Path,
        file: File,
        columns: &[String],
    ) -> Result<Self, std::io::Error> {
        file.set_permissions(fs::Permissions::from_mode(0o644))?;
        let mut out = file;
        let head = header(columns);
        out.write_all(&head)?;
        let mut written = head.len() as libc::off64_t;
        let (send, receive) = mpsc::sync_channel::<Vec<f64>>(BATCHES);
        let (give_back, spare) = mpsc::sync_channel::<Vec<f64>>(BATCHES + 1);
        let width = columns.len().max(1);
        let thread = std::thread::Builder::new()
            .name("results-csv".into())
            .spawn(move || {
                let mut text = Vec::with_capacity(24 * width * BATCH_ROWS);
                let mut formatter = RowFormatter::new(width);
                for batch in receive {
                    text.clear();
                    for row in batch.chunks(width) {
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
                    // The run may have enough spare batches already.
                    let _ = give_back.try_send(batch);
                }
                out.sync_all()
            })?;
        Ok(Self {
            target: target.to_path_buf(),
            partial: partial.to_path_buf(),
            columns: columns.len(),
            batch: Vec::with_capacity(BATCH_ROWS * width),
            send: Some(send),
            spare,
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
            self.hand_over()?;
        }
        Ok(())
    }

    /// Sends the current batch to the formatting thread.
    fn hand_over(&mut self) -> Result<(), ReportError> {
        let next = self
            .spare
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(self.batch.capacity()));
        let batch = std::mem::replace(&mut self.batch, next);
        self.batch.clear();
        let sent = self.send.as_ref().is_some_and(|s| s.send(batch).is_ok());
        if sent {
            Ok(())
        } else {
            // The thread stopped on an error: report it.
            Err(self.join().err().unwrap_or_else(|| ReportError::Io {
                path: self.target.clone(),
                source: std::io::Error::other("the formatting thread stopped"),
            }))
        }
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

    /// Hands the remaining rows to the formatting thread and tells it that no more come: it
    /// formats, writes and syncs them while the caller goes on; [`Self::finish`] waits for it.
    pub fn close(&mut self) -> Result<(), ReportError> {
        if !self.batch.is_empty() {
            self.hand_over()?;
        }
        self.send = None;
        Ok(())
    }

    /// Writes the remaining rows, syncs the file and moves it to the target; returns the
    /// number of rows.
    pub fn finish(mut self) -> Result<u64, ReportError> {
        if !self.batch.is_empty() {
            self.hand_over()?;
        }
        self.join()?;
        fs::rename(&self.partial, &self.target).map_err(|source| ReportError::Io {
            path: self.target.clone(),
            source,
        })?;
        cleanup::unregister(&self.partial);
        let dir = match self.target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|source| ReportError::Io {
                path: dir.to_path_buf(),
                source,
            })?;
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
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..500_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            special.push(f64::from_bits(state));
            // Values of the size a run records.
            special.push(f64::from_bits(state) % 1000.0);
            // Short mantissas, where shortest decimals can tie.
            special.push(f64::from_bits(state & !((1 << 30) - 1)) % 1e6);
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
        let mut writer = ResultsWriter::create(&streamed, &columns).expect("created");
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
        let mut writer = ResultsWriter::create(&target, &columns).expect("created");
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
