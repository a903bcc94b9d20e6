//! An FMU that crashes inside fmi2DoStep (a null-pointer write, or abort) ends the runner with
//! one line naming the signal, the function, the instance and the model, exit 128 + the
//! signal, no extracted folder and no partial results. The FMU is `fixtures/crashing_fmu.c`,
//! forwarding to the real plant library, built with the C compiler and packed with fmu-pack.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::dist;

/// The workspace's release build folder (`make fmus` builds the plant library and fmu-pack).
fn release(file: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../target/release")
        .join(file);
    assert!(
        path.exists(),
        "{} is missing: run `make fmus`",
        path.display()
    );
    path
}

/// Builds the crashing plant into `dir`; returns the `.fmu`.
fn crashing_plant(dir: &Path) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/crashing_fmu.c");
    let library = dir.join("libcrashing.so");
    let compiler = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let status = Command::new(compiler)
        .args(["-shared", "-fPIC", "-fvisibility=hidden", "-O1", "-o"])
        .arg(&library)
        .arg(&source)
        .arg("-ldl")
        .status()
        .expect("run the C compiler");
    assert!(status.success(), "compiling {} failed", source.display());
    let fmu = dir.join("Crashing.fmu");
    let status = Command::new(release("fmu-pack"))
        .arg("--model-description")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/FlexibleLink.xml"))
        .arg("--library")
        .arg(&library)
        .arg("--output")
        .arg(&fmu)
        .status()
        .expect("run fmu-pack");
    assert!(status.success(), "fmu-pack failed");
    fmu
}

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
    let plant = crashing_plant(work.path());
    let out = work.path().join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(["run", "--out"])
        .arg(&out)
        .arg("--plant")
        .arg(&plant)
        .arg("--controller")
        .arg(dist("FuzzyTSMC.fmu"))
        .env("TMPDIR", &tmp)
        .env("CRASHING_FMU_LIBRARY", release("libflexible_link.so"))
        .env("CRASHING_FMU_AT_STEP", "5000")
        .env("CRASHING_FMU_HOW", how)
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
