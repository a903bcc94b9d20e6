//! Atomic file replacement: a reader sees the old file or the complete new
//! one, and a failed write leaves nothing behind.

use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use super::error::ReportError;
use crate::import::cleanup;

/// Writes `bytes` to `path` through a temporary file in the same directory:
/// write, `fsync`, rename over `path`, then `fsync` the directory. On any
/// failure the temporary file is removed and `path` is untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    StagedFile::write(path, bytes)?.persist()?;
    sync_folder_of(path)
}

/// Checks, before a long command runs (a sweep, the verification matrix), that `dir` can
/// become its output folder, so that a folder it cannot write is refused at once instead of
/// after every run: `dir` is a folder this process may create files in, or does not exist yet
/// and its nearest existing ancestor is such a folder (on a file system that is not
/// read-only). Nothing is created.
pub fn check_output_folder(dir: &Path) -> Result<(), ReportError> {
    let refuse = |source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    };
    // The nearest ancestor that exists (or whose existence cannot be checked: `access` below
    // then reports why); `.` for a relative path none of whose folders exists.
    let existing = dir
        .ancestors()
        .find(|d| d.as_os_str().is_empty() || !matches!(d.try_exists(), Ok(false)))
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if existing.exists() && !existing.is_dir() {
        // A file where the folder is to be (as creating it would say), or on its way.
        let code = if existing == dir {
            libc::EEXIST
        } else {
            libc::ENOTDIR
        };
        return Err(refuse(std::io::Error::from_raw_os_error(code)));
    }
    let name = std::ffi::CString::new(existing.as_os_str().as_encoded_bytes())
        .map_err(|_| refuse(std::io::Error::from(std::io::ErrorKind::InvalidInput)))?;
    // SAFETY: `name` is NUL-terminated; access only reads it.
    if unsafe { libc::access(name.as_ptr(), libc::W_OK | libc::X_OK) } != 0 {
        return Err(refuse(std::io::Error::last_os_error()));
    }
    Ok(())
}

/// The folder a file at `path` is in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// `fsync`s the folder of `path`, so that the renames into it so far survive a crash.
pub fn sync_folder_of(path: &Path) -> Result<(), ReportError> {
    let dir = folder_of(path);
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })
}

/// The bytes of a file written and synced under a temporary name (`.tmp-...`) in the folder
/// of its target, not yet in place: [`StagedFile::persist`] renames it over the target.
/// Dropped unpersisted (an error), it removes the temporary file; the signal thread removes
/// it on SIGINT/SIGTERM (the name is registered with [`cleanup`]).
pub struct StagedFile {
    /// `None` once persisted.
    file: Option<tempfile::NamedTempFile>,
    target: PathBuf,
}

impl StagedFile {
    /// Writes `bytes` into a new temporary file beside `target` and syncs it.
    pub fn write(target: &Path, bytes: &[u8]) -> Result<Self, ReportError> {
        let io = |source| ReportError::Io {
            path: target.to_path_buf(),
            source,
        };
        // Result files are for people and other tools to read: 0644 like any file a user
        // writes, not tempfile's private 0600.
        let file = cleanup::create_registered(
            || {
                tempfile::Builder::new()
                    .prefix(".tmp-")
                    .permissions(std::fs::Permissions::from_mode(0o644))
                    .tempfile_in(folder_of(target))
            },
            |file| file.path().to_path_buf(),
        )
        .map_err(io)?;
        let staged = Self {
            file: Some(file),
            target: target.to_path_buf(),
        };
        if let Some(file) = &staged.file {
            let mut handle = file.as_file();
            handle.write_all(bytes).map_err(io)?;
            handle.sync_all().map_err(io)?;
        }
        Ok(staged)
    }

    /// Renames the file over its target (the folder is not synced: see [`sync_folder_of`]).
    pub fn persist(mut self) -> Result<(), ReportError> {
        let Some(file) = self.file.take() else {
            return Ok(());
        };
        let temporary = file.path().to_path_buf();
        let persisted = file.persist(&self.target);
        cleanup::unregister(&temporary);
        persisted.map(drop).map_err(|e| ReportError::Io {
            path: self.target.clone(),
            source: e.error,
        })
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        // Unpersisted: the temporary file is removed, then forgotten (the order of
        // `ExtractedArchive`'s drop).
        if let Some(file) = self.file.take() {
            let path = file.path().to_path_buf();
            drop(file);
            cleanup::unregister(&path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names in `dir`.
    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("listed")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_staged_file_appears_only_when_persisted_and_an_unpersisted_one_leaves_nothing() {
        let dir = tempfile::tempdir().expect("temp dir");
        let target = dir.path().join("report.html");
        let staged = StagedFile::write(&target, b"complete").expect("staged");
        assert!(!target.exists(), "not in place before persist");
        assert_eq!(names(dir.path()).len(), 1, "one temporary file");
        staged.persist().expect("persisted");
        sync_folder_of(&target).expect("synced");
        assert_eq!(std::fs::read(&target).expect("read"), b"complete");
        let mode = std::fs::metadata(&target)
            .expect("metadata")
            .permissions()
            .mode();
        assert_eq!(mode & 0o777, 0o644);
        assert_eq!(names(dir.path()), ["report.html"]);

        let other = dir.path().join("verification.json");
        drop(StagedFile::write(&other, b"never shown").expect("staged"));
        assert_eq!(
            names(dir.path()),
            ["report.html"],
            "the temporary file is gone"
        );
    }
}
