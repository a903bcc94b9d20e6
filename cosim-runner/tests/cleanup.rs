//! Temporary extraction folders and partial results do not outlive a run: removed after
//! SIGTERM and SIGINT (exit 143 and 130), and folders of a killed process are removed by the
//! next extraction.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cosim_runner::import::archive::extract;
use cosim_runner::import::ExtractLimits;

use common::dist;

/// The extraction folders in `dir`.
fn folders(dir: &Path) -> Vec<PathBuf> {
    fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| {
                    p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with("fmu-"))
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The files in `dir` (none when it does not exist).
fn files(dir: &Path) -> Vec<PathBuf> {
    fs::read_dir(dir)
        .map(|entries| entries.flatten().map(|e| e.path()).collect())
        .unwrap_or_default()
}

/// `cosim-runner run --stop STOP --out OUT` with the built FMUs and `tmp` as TMPDIR.
fn run_command(stop: &str, out: impl AsRef<std::ffi::OsStr>, tmp: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim-runner"));
    command
        .args(["run", "--stop", stop, "--out"])
        .arg(out)
        .arg("--plant")
        .arg(dist("FlexibleLink.fmu"))
        .arg("--controller")
        .arg(dist("FuzzyTSMC.fmu"))
        .env("TMPDIR", tmp);
    command
}

/// Starts a long run with its own temporary folder, waits until both FMUs are extracted and
/// the results are being streamed, sends `signal`, and checks the exit code and that no
/// extracted folder, no (partial) result file and no output folder the run created remains.
fn stopped_by(signal: i32, expected_code: i32, name: &str) {
    let work = tempfile::tempdir().unwrap();
    let tmp = work.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let child = run_command("100000", work.path().join("out"), &tmp)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let out = work.path().join("out");
    let partial = out.join(format!(".results.csv.partial-pid{}", child.id()));
    let started = Instant::now();
    while folders(&tmp).len() < 2 || !partial.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "the FMUs were not extracted into {}",
            tmp.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // Let the run get under way.
    std::thread::sleep(Duration::from_millis(300));
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: signalling the child started above.
    assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(expected_code), "{stderr}");
    assert!(
        stderr.contains(&format!("stopped by {name}"))
            && stderr.contains("removed 2 temporary extraction folder(s) and 1 partial result"),
        "{stderr}"
    );
    assert!(folders(&tmp).is_empty(), "left: {:?}", folders(&tmp));
    assert!(files(&out).is_empty(), "left: {:?}", files(&out));
    // The run created --out: it goes too (it was left empty).
    assert!(!out.exists(), "{} left", out.display());
}

#[test]
fn sigterm_mid_run_leaves_no_extracted_folder() {
    stopped_by(libc::SIGTERM, 143, "SIGTERM");
}

#[test]
fn sigint_mid_run_leaves_no_extracted_folder() {
    stopped_by(libc::SIGINT, 130, "SIGINT");
}

#[test]
fn folders_of_a_dead_process_are_removed_and_others_kept() {
    let parent = tempfile::tempdir().unwrap();
    // A process id that is certainly dead: a child that has exited and been reaped.
    let mut dead = Command::new("true").spawn().unwrap();
    let dead_pid = dead.id();
    dead.wait().unwrap();
    let stale = parent.path().join(format!("fmu-Old-pid{dead_pid}-abc123"));
    fs::create_dir_all(stale.join("binaries")).unwrap();
    fs::write(stale.join("binaries/lib.so"), b"x").unwrap();
    // Process 1 exists, and this process is running: their folders stay.
    let init = parent.path().join("fmu-Init-pid1-abc123");
    let own = parent
        .path()
        .join(format!("fmu-Own-pid{}-abc123", std::process::id()));
    let unrelated = parent.path().join("fmu-no-pid-marker");
    for kept in [&init, &own, &unrelated] {
        fs::create_dir(kept).unwrap();
    }
    let extracted = extract(
        &dist("FlexibleLink.fmu"),
        Some(parent.path()),
        &ExtractLimits::default(),
    )
    .unwrap();
    assert!(!stale.exists(), "the dead process's folder is removed");
    for kept in [&init, &own, &unrelated] {
        assert!(kept.exists(), "{} is kept", kept.display());
    }
    let name = extracted
        .dir()
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    assert!(
        name.starts_with(&format!("fmu-FlexibleLink-pid{}-", std::process::id())),
        "{name}"
    );
    let dir = extracted.dir().to_path_buf();
    drop(extracted);
    assert!(!dir.exists(), "removed when dropped");
}

#[test]
fn sigterm_mid_verify_leaves_no_staging_folder() {
    // The matrix is written into a staging folder beside --out: on SIGTERM that folder goes
    // too (it was left, with every scenario completed so far), and the previous matrix stays.
    let work = tempfile::tempdir().unwrap();
    let tmp = work.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let out = work.path().join("verify");
    fs::create_dir(&out).unwrap();
    fs::write(out.join("index.html"), "the previous matrix").unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(["verify", "--out"])
        .arg(&out)
        // The repository, where verify finds dist/*.fmu (checked to be built first).
        .current_dir(dist("FlexibleLink.fmu").parent().unwrap().join(".."))
        .env("TMPDIR", &tmp)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let staging = || -> Vec<PathBuf> {
        files(work.path())
            .into_iter()
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with(".cosim-runner-verify-"))
            })
            .collect()
    };
    // Until the first scenario is complete in the staging folder.
    let started = Instant::now();
    while !staging()
        .iter()
        .any(|s| s.join("bump-disturbance-fuzzy/report.html").exists())
    {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no scenario completed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: signalling the child started above.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("stopped by SIGTERM"), "{stderr}");
    assert!(staging().is_empty(), "left: {:?}", staging());
    assert!(folders(&tmp).is_empty(), "left: {:?}", folders(&tmp));
    assert_eq!(files(&out), [out.join("index.html")]);
    assert_eq!(
        fs::read_to_string(out.join("index.html")).unwrap(),
        "the previous matrix"
    );
}

#[test]
fn signals_at_every_moment_of_a_short_run_leave_all_of_its_files_or_none() {
    // A run of 0.1 s (30 000 steps) signalled from 0 to 0.2 s after its start: while the FMUs
    // are extracted, while it steps, while its files are written, moved into place and its
    // extracted folders removed. Each time, no extraction folder is left in TMPDIR, and --out
    // holds either nothing or the three files, complete. Before, a signal while a folder was
    // being removed (or extracted) left it half removed, since the process exited meanwhile.
    let work = tempfile::tempdir().unwrap();
    let tmp = work.path().join("tmp");
    fs::create_dir(&tmp).unwrap();
    let mut completed = 0;
    for round in 0..40u64 {
        let out = work.path().join(format!("out-{round}"));
        let mut child = run_command("3", &out, &tmp)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the binary runs");
        std::thread::sleep(Duration::from_millis(5 * round));
        let pid = i32::try_from(child.id()).unwrap();
        let signal = if round % 2 == 0 {
            libc::SIGINT
        } else {
            libc::SIGTERM
        };
        // SAFETY: signalling the child started above (it may have exited: then nothing).
        unsafe { libc::kill(pid, signal) };
        let status = child.wait().unwrap();
        assert!(
            folders(&tmp).is_empty(),
            "round {round}: left {:?}",
            folders(&tmp)
        );
        let mut names: Vec<String> = files(&out)
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        names.sort();
        if names.is_empty() {
            assert_ne!(status.code(), Some(0), "round {round}");
        } else {
            assert_eq!(
                names,
                ["report.html", "results.csv", "verification.json"],
                "round {round}: {status}"
            );
            completed += 1;
        }
    }
    println!("{completed} of 40 runs completed their files before the signal");
}
