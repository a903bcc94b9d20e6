//! The hostile-archive corpus: `tests/hostile/make_corpus.py` writes about 40 broken `.fmu`
//! files (path escapes, absolute paths, symlinks, a special file, duplicate entries, a zip
//! bomb, too many entries, truncated and non-zip files, missing or unloadable libraries, a
//! wrong GUID, unsupported FMI versions, billion laughs, XXE, deep nesting, non-UTF-8, broken
//! XML) and the words each refusal must contain. Each is given to `cosim-runner run` as the
//! plant: the run is refused with exit 1 and one line naming the file and the culprit, and
//! nothing is left in the temporary folder or written beside it. The cases' own unit tests
//! are in `import_archive.rs` and `import_model_description.rs`; this is the end-to-end sweep.

mod common;

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::dist;

/// Every path under `dir`.
fn tree(dir: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(path.clone());
            }
            out.insert(path);
        }
    }
    out
}

#[test]
fn every_hostile_archive_is_refused_in_one_line_and_leaves_nothing() {
    let work = tempfile::tempdir().unwrap();
    let corpus = work.path().join("corpus");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile/make_corpus.py");
    let made = Command::new("python3")
        .arg(&script)
        .arg(&corpus)
        .arg(dist("FlexibleLink.fmu"))
        .output()
        .expect("python3 runs");
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let cases = fs::read_to_string(corpus.join("cases.tsv")).unwrap();
    let cases: Vec<(&str, &str)> = cases
        .lines()
        .map(|l| l.split_once('\t').expect("file, tab, expected text"))
        .collect();
    assert!(cases.len() >= 40, "{} cases", cases.len());
    let tmp = work.path().join("tmp");
    let out = work.path().join("out");
    fs::create_dir(&tmp).unwrap();
    let before = tree(work.path());
    for (file, expected) in cases {
        let output = Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
            .args(["run", "--no-results", "--out"])
            .arg(&out)
            .arg("--plant")
            .arg(corpus.join(file))
            .arg("--controller")
            .arg(dist("FuzzyTSMC.fmu"))
            .env("TMPDIR", &tmp)
            .current_dir(work.path())
            .output()
            .expect("the binary runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{file}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{file}: {stderr}");
        let named = format!("cosim-runner: {}", corpus.join(file).display());
        assert!(
            lines[0].starts_with(&named) && lines[0].contains(expected),
            "{file}: expected \"{expected}\" in: {}",
            lines[0]
        );
        assert_eq!(tree(work.path()), before, "{file} left or wrote files");
    }
    // The absolute path of `absolute-path.fmu`, outside the work folder.
    assert!(!Path::new("/tmp/absolute-escape.txt").exists());
}
