//! Captures the git revision for the reports' provenance
//! (`COSIM_RUNNER_GIT_REVISION`: `git rev-parse --short HEAD`, or `unknown` when git or the
//! checkout is missing; never an error).

use std::path::Path;
use std::process::Command;

/// The output of `git <args>` run in this crate's folder, trimmed; `None` on any failure.
fn git(args: &[&str]) -> Option<String> {
    let output = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    let text = String::from_utf8(output.stdout).ok()?;
    let text = text.trim();
    (output.status.success() && !text.is_empty()).then(|| text.to_string())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");

    let revision = git(&["rev-parse", "--short", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=COSIM_RUNNER_GIT_REVISION={revision}");
    // Rebuild when HEAD moves: a commit rewrites the HEAD log of the (worktree's) git folder.
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        for file in ["HEAD", "logs/HEAD"] {
            let path = Path::new(&dir).join(file);
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
}
