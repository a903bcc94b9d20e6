//! An FMU that crashes inside fmi2DoStep (a null-pointer write, or abort) ends the runner with
//! one line naming the signal, the function, the instance and the model, exit 128 + the
//! signal, no extracted folder and no partial results. The FMU is `fixtures/faulty_fmu.c`,
//! forwarding to the real plant library, built with the C compiler and packed with fmu-pack.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;
mod fixture_fmus;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::dist;
use fixture_fmus::{faulty_plant, release};

/// The entries of `dir` (none when it does not exist).
fn entries(dir: &Path) -> Vec<PathBuf> {
    fs::read_dir(dir)
        .map(|e| e.flatten().map(|e| e.path()).collect())
        .unwrap_or_default()
}

fn crashes(how: &str, signal: &str, code: i32) {
    let work = tempfile::tempdir().unwrap();
    let tmp = work.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let plant = faulty_plant(work.path());
    let out = work.path().join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(["run", "--out"])
        .arg(&out)
        .arg("--plant")
        .arg(&plant)
        .arg("--controller")
        .arg(dist("FuzzyTSMC.fmu"))
        .env("TMPDIR", &tmp)
        .env("FAULTY_FMU_LIBRARY", release("libflexible_link.so"))
        .env("FAULTY_FMU_AT_STEP", "5000")
        .env("FAULTY_FMU_FAULT", how)
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(code), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!(
            "cosim-runner: {signal} in fmi2DoStep of instance \"plant\" (model FlexibleLink); \
             removed 2 temporary folder(s) and 1 partial result file(s)"
        )
    );
    assert!(entries(&tmp).is_empty(), "left: {:?}", entries(&tmp));
    assert!(entries(&out).is_empty(), "left: {:?}", entries(&out));
}

#[test]
fn a_segfault_in_do_step_is_named_and_leaves_nothing() {
    crashes("segv", "SIGSEGV", 139);
}

#[test]
fn an_abort_in_do_step_is_named_and_leaves_nothing() {
    crashes("abort", "SIGABRT", 134);
}
