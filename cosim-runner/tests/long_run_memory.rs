//! Memory does not grow with the horizon when results are recorded: a run of 150 s at
//! h = 1e-4 s with a row at every one of its 1.5 million communication points (rows that held
//! in memory took about 470 bytes each, 700 MB here) stays below 100 MB of peak resident
//! memory and writes a complete `results.csv`. `make long-run` does the same for the 3000 s
//! of the reliability target.

mod common;

use std::fs::File;
use std::io::{BufRead, BufReader};

use common::{dist, run_with_peak_memory};

/// Peak resident memory allowed [bytes].
const LIMIT: i64 = 100 * 1024 * 1024;

#[test]
// The child is reaped by wait4, which also gives its resource usage.
fn a_long_run_with_results_has_bounded_memory_and_a_complete_csv() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("out");
    let (code, peak) = run_with_peak_memory(&[
        "run".as_ref(),
        "--stop".as_ref(),
        "150".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
        "--plant".as_ref(),
        dist("FlexibleLink.fmu").as_os_str(),
        "--controller".as_ref(),
        dist("FuzzyTSMC.fmu").as_os_str(),
    ]);
    // 0, or 1 when a check expected to hold fails over the longer horizon (the default
    // scenario's vibration_decay does over 150 s); the results are written either way.
    assert!([0, 1].contains(&code), "exit {code}");
    assert!(
        peak < LIMIT,
        "peak resident memory {} MB",
        peak / (1024 * 1024)
    );
    let csv = BufReader::with_capacity(1 << 20, File::open(out.join("results.csv")).unwrap());
    let mut rows = 0u64;
    let mut last = String::new();
    for line in csv.lines() {
        last = line.unwrap();
        rows += 1;
    }
    // The header and one row per point, t = 0 included.
    assert_eq!(rows, 1 + 1_500_001);
    let time: f64 = last.split(',').next().unwrap().parse().unwrap();
    assert_eq!(time, 150.0);
    assert!(out.join("report.html").exists() && out.join("verification.json").exists());
}
