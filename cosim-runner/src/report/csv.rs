//! `results.csv`: every row, every value at full precision.

use std::fmt::Write as _;
use std::path::Path;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::series::Series;

/// Shortest representation that parses back to the same bits: Rust's `{}`
/// for moderate magnitudes, `{:e}` outside `[1e-5, 1e16)` (both are
/// shortest round-trip); `NaN`, `inf`, `-inf` for non-finite values.
pub fn format_value(out: &mut String, x: f64) {
    let a = x.abs();
    // Writing to a String cannot fail.
    let _ = if a == 0.0 || !a.is_finite() || (1e-5..1e16).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

/// A header field, quoted (RFC 4180) when it holds `,`, `"` or a line break.
fn push_field(out: &mut String, name: &str) {
    if name.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&name.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(name);
    }
}

/// Writes `series` as CSV (header row, then one line per row, `\n` endings)
/// atomically to `path`.
pub fn write_results_csv(path: &Path, series: &Series) -> Result<(), ReportError> {
    series
        .validate()
        .map_err(|reason| ReportError::InvalidSeries {
            path: path.to_path_buf(),
            reason,
        })?;
    let mut out = String::with_capacity(24 * series.columns.len() * (series.rows.len() + 1));
    for (i, name) in series.columns.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_field(&mut out, name);
    }
    out.push('\n');
    for row in series.rows {
        for (i, &x) in row.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            format_value(&mut out, x);
        }
        out.push('\n');
    }
    write_atomically(path, out.as_bytes())
}
