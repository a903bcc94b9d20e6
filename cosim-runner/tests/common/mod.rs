//! Helpers shared by the runner's integration tests.

use std::path::PathBuf;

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
