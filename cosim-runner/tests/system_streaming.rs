//! A general system's rows are streamed to `results.csv` as for a scenario: the file a run
//! streams is the one written from the rows held in memory, byte for byte; memory does not grow
//! with the horizon (two Dahlquist FMUs over 1.5 million communication points, whose rows held
//! in memory, a `Vec<f64>` of 7 values each, would take at least 7 x 8 + 24 = 80 bytes each,
//! 120 MB); and a run that fails after thousands of
//! rows leaves no partial file, no `results.csv` and no folder it created; a run whose
//! `verification.json` or `report.html` cannot be moved into place leaves no staged file.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;
mod fixture_fmus;

use std::fs::{self, File};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use cosim_runner::system::{run_system, write_system_run, System};

/// Peak resident memory allowed [bytes].
const LIMIT: i64 = 48 * 1024 * 1024;

/// Two Dahlquist instances, `a.x` driving `b.u`, from 0 to `stop` s at `step`.
fn dahlquist_pair(dir: &Path, stop: f64, step: f64) -> PathBuf {
    let fmu = fixture_fmus::dahlquist(dir);
    let text = format!(
        r#"{{
  "name": "dahlquist-pair",
  "instances": [
    {{ "name": "a", "fmu": "{fmu}", "parameters": {{ "k": 0.5 }} }},
    {{ "name": "b", "fmu": "{fmu}", "parameters": {{ "k": 2, "x0": -1 }} }}
  ],
  "connections": [["a.x", "b.u"]],
  "stop": {stop}, "step": {step}
}}"#,
        fmu = fmu.display()
    );
    let file = dir.join("pair.json");
    fs::write(&file, text).unwrap();
    file
}

/// The names in `dir` (none when it does not exist).
fn names(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .map(|e| {
            e.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn the_streamed_results_are_those_written_from_memory_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let file = dahlquist_pair(dir.path(), 2.0, 1e-3);
    let streamed = dir.path().join("streamed");
    let (stdout, stderr, code) = common::run_config(&file, &streamed);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let system = System::from_file(&file).unwrap();
    let output = run_system(&system).unwrap();
    assert_eq!(output.rows.len(), 2001);
    let in_memory = dir.path().join("in-memory");
    write_system_run(&in_memory, &system, &output).unwrap();
    let csv = fs::read(streamed.join("results.csv")).unwrap();
    assert_eq!(csv, fs::read(in_memory.join("results.csv")).unwrap());
    assert_eq!(csv.iter().filter(|&&b| b == b'\n').count(), 1 + 2001);
    assert!(
        names(&streamed).iter().all(|n| !n.contains("partial")),
        "{:?}",
        names(&streamed)
    );
}

#[test]
// The child is reaped by wait4, which also gives its resource usage.
fn a_long_general_system_run_has_bounded_memory_and_a_complete_csv() {
    let dir = tempfile::tempdir().unwrap();
    let file = dahlquist_pair(dir.path(), 150.0, 1e-4);
    let out = dir.path().join("out");
    let (code, peak) = common::run_with_peak_memory(&[
        "run".as_ref(),
        "--config".as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(code, 0);
    assert!(
        peak < LIMIT,
        "peak resident memory {} MB",
        peak / (1024 * 1024)
    );
    let csv = BufReader::with_capacity(1 << 20, File::open(out.join("results.csv")).unwrap());
    let mut lines = csv.lines();
    let header = lines.next().unwrap().unwrap();
    assert_eq!(header, "time,a.x,a.steps,a.positive,b.x,b.steps,b.positive");
    let (mut rows, mut last) = (0u64, String::new());
    for line in lines {
        last = line.unwrap();
        rows += 1;
    }
    // One row per point, t = 0 included, the last one at the stop time after 1.5e6 steps.
    assert_eq!(rows, 1_500_001);
    let values: Vec<&str> = last.split(',').collect();
    assert_eq!(values[0].parse::<f64>().unwrap(), 150.0);
    assert_eq!(values[2], "1500000");
    let mut files = names(&out);
    files.sort();
    assert_eq!(files, ["report.html", "results.csv"]);
}

/// A Dahlquist instance with `k = -500` driving the plant's torque: `x` grows by 1.05 a step
/// until it is no longer finite after about 14 500 steps (1.05^n > 1.8e308), and the plant
/// refuses the infinite torque.
fn runaway(dir: &Path, stop: f64) -> PathBuf {
    let fmu = fixture_fmus::dahlquist(dir);
    let text = format!(
        r#"{{
  "name": "runaway",
  "instances": [
    {{ "name": "growth", "fmu": "{}", "parameters": {{ "k": -500 }} }},
    {{ "name": "arm", "fmu": "{}", "parameters": {{ "disturbance": 0 }} }}
  ],
  "connections": [["growth.x", "arm.u"]],
  "stop": {stop}, "step": 1e-4
}}"#,
        fmu.display(),
        common::dist("FlexibleLink.fmu").display()
    );
    let file = dir.join(format!("runaway-{stop}.json"));
    fs::write(&file, text).unwrap();
    file
}

#[test]
fn a_failing_general_system_run_leaves_no_partial_file_and_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    // To 1 s the run completes: the failure after it comes when more than two batches of rows
    // (4096 each) went to the partial file.
    let complete = dir.path().join("complete");
    let file = runaway(dir.path(), 1.0);
    let (stdout, stderr, code) = common::run_config(&file, &complete);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let csv = fs::read_to_string(complete.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 10_001);
    let file = runaway(dir.path(), 100.0);
    // Into a folder the run creates (removed again), and into one that exists (left as it was).
    let kept = dir.path().join("kept");
    fs::create_dir(&kept).unwrap();
    fs::write(kept.join("notes.txt"), "earlier").unwrap();
    for out in [dir.path().join("new/out"), kept.clone()] {
        let (stdout, stderr, code) = common::run_config(&file, &out);
        assert_eq!(code, Some(1), "{stdout}\n{stderr}");
        let line = stderr.trim();
        assert!(!line.contains('\n'), "{stderr}");
        assert!(
            line.contains("FlexibleLink.fmu") && line.contains("inf is not a finite number"),
            "{line}"
        );
    }
    assert!(!dir.path().join("new").exists());
    assert_eq!(names(&kept), ["notes.txt"]);
}

#[test]
fn a_general_system_run_whose_files_cannot_be_placed_leaves_no_staged_file() {
    let dir = tempfile::tempdir().unwrap();
    // The plant-side checks apply (a FlexibleLink instance): verification.json is written.
    let file = runaway(dir.path(), 0.1);
    let complete = dir.path().join("complete");
    let (stdout, stderr, code) = common::run_config(&file, &complete);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let mut files = names(&complete);
    files.sort();
    assert_eq!(files, ["report.html", "results.csv", "verification.json"]);
    let expected_csv = fs::read(complete.join("results.csv")).unwrap();
    // A folder that is not empty where one of the files goes: its rename fails.
    for blocked in ["verification.json", "report.html"] {
        let out = dir.path().join(format!("blocked-{blocked}"));
        fs::create_dir_all(out.join(blocked).join("inside")).unwrap();
        let (stdout, stderr, code) = common::run_config(&file, &out);
        assert_eq!(code, Some(1), "{stdout}\n{stderr}");
        assert!(stderr.contains(blocked), "{stderr}");
        let names = names(&out);
        assert!(
            names.iter().all(|n| !n.starts_with('.')),
            "a staged or partial file is left: {names:?}"
        );
        // results.csv is moved into place first, complete.
        assert_eq!(fs::read(out.join("results.csv")).unwrap(), expected_csv);
        if blocked == "verification.json" {
            // The report is moved after it: not in place, and its staged file removed.
            assert!(!out.join("report.html").exists(), "{names:?}");
        }
    }
}
