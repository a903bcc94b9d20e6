//! Atomic file replacement: a reader sees the old file or the complete new
//! one, and a failed write leaves nothing behind.

use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;

use super::error::ReportError;

/// Writes `bytes` to `path` through a temporary file in the same directory:
/// write, `fsync`, rename over `path`, then `fsync` the directory. On any
/// failure the temporary file is removed and `path` is untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let io = |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    // Result files are for people and other tools to read: 0644 like any file a user writes,
    // not tempfile's private 0600.
    let mut file = tempfile::Builder::new()
        .prefix(".tmp-")
        .permissions(std::fs::Permissions::from_mode(0o644))
        .tempfile_in(dir)
        .map_err(io)?;
    file.write_all(bytes).map_err(io)?;
    file.as_file().sync_all().map_err(io)?;
    file.persist(path).map_err(|e| io(e.error))?;
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io)
}
