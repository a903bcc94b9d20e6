//! Helpers shared by the runner's integration tests (each test file uses a part of them).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Runs the `cosim-runner` binary with `args`: `(stdout, stderr, exit code)`.
pub fn cosim_runner(args: &[&str]) -> (String, String, Option<i32>) {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        output.status.code(),
    )
}

/// `cosim-runner run --config <system> --out <out>`: `(stdout, stderr, exit code)`.
pub fn run_config(system: &Path, out: &Path) -> (String, String, Option<i32>) {
    cosim_runner(&[
        "run",
        "--config",
        system.to_str().expect("a UTF-8 path"),
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ])
}

/// Runs the `cosim-runner` binary with `args` (output discarded) and waits for it with
/// `wait4`: `(exit code, peak resident memory [bytes])`. Panics if it did not exit normally.
#[allow(clippy::zombie_processes)]
pub fn run_with_peak_memory<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (i32, i64) {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the binary runs");
    let pid = i32::try_from(child.id()).expect("a pid fits an i32");
    let mut status = 0;
    // SAFETY: rusage is plain data (integers and timevals), for which all zeros is valid.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `status` and `usage` are live, writable locals; `pid` is the child started
    // above, which has not been waited for, so wait4 reaps it and writes only those two.
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(reaped, pid);
    assert!(libc::WIFEXITED(status), "status {status}");
    (libc::WEXITSTATUS(status), usage.ru_maxrss * 1024)
}

/// `dist/<file>`, built by `make fmus` before `cargo test` in `make test`.
pub fn dist(file: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../dist")
        .join(file);
    assert!(
        path.is_file(),
        "{} is missing: run `make fmus` first",
        path.display()
    );
    path
}

/// xorshift64*: small, deterministic, no dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
    pub fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
}
