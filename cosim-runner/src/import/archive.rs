//! Safe extraction of an `.fmu` (a zip archive) into a private temporary folder.
//!
//! The archive is untrusted input. Every entry is validated before anything is
//! written: no two entries may have the same name (the zip index keeps only
//! the last of them, so the central directory is checked for repeats), its
//! name must stay inside the target folder (no `..`, no absolute
//! path, no drive prefix, no backslash), it must be a plain file or a folder
//! (no symlink or other special file), not encrypted, and within the size
//! limits. Only then are the entries written, each to a freshly created file.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

use tempfile::TempDir;

use crate::import::cleanup;
use zip::result::ZipError;
use zip::ZipArchive;

/// Name of the model description at the archive's root.
pub const MODEL_DESCRIPTION: &str = "modelDescription.xml";

/// The file-type bits of a unix mode (`S_IFMT` of `<sys/stat.h>`).
const S_IFMT: u32 = 0o170_000;
/// File type: symbolic link.
const S_IFLNK: u32 = 0o120_000;
/// File type: regular file.
const S_IFREG: u32 = 0o100_000;
/// File type: folder.
const S_IFDIR: u32 = 0o040_000;

/// Upper bounds that protect against zip bombs and absurd archives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExtractLimits {
    /// Largest uncompressed size of one entry, in bytes.
    pub max_entry_bytes: u64,
    /// Largest uncompressed size of all entries together, in bytes.
    pub max_total_bytes: u64,
    /// Largest number of entries (files and folders).
    pub max_entries: usize,
}

impl Default for ExtractLimits {
    fn default() -> Self {
        Self {
            max_entry_bytes: 1 << 30,
            max_total_bytes: 1 << 30,
            max_entries: 10_000,
        }
    }
}

/// Why one entry of an archive is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RejectReason {
    /// The name is empty or only `/` and `.` components.
    #[error("has an empty name")]
    EmptyName,
    /// The name contains a NUL byte.
    #[error("contains a NUL byte")]
    NulByte,
    /// The name starts with `/`.
    #[error("is an absolute path")]
    AbsolutePath,
    /// The first component of the name contains `:` (`C:`, a device).
    #[error("has a drive or device prefix")]
    DrivePrefix,
    /// The name contains `\`.
    #[error("contains a backslash (only '/' separates folders in a zip)")]
    Backslash,
    /// A component of the name is `..`.
    #[error("escapes the target folder with '..'")]
    ParentComponent,
    /// The entry is a symbolic link (by its unix mode or its zip flags).
    #[error("is a symbolic link")]
    Symlink,
    /// The entry's unix mode is neither a regular file nor a folder.
    #[error("is a special file (unix mode {mode:#o})")]
    SpecialFile {
        /// The file-type bits of the entry's unix mode (`mode & 0o170000`).
        mode: u32,
    },
    /// The entry is encrypted.
    #[error("is encrypted")]
    Encrypted,
    /// The entry's declared uncompressed size is above [`ExtractLimits::max_entry_bytes`], or
    /// its data runs past the declared size (or that limit) while it is written.
    #[error("is {size} bytes, more than the limit of {limit} bytes per entry")]
    EntryTooLarge {
        /// The declared size, or the bytes read when the data ran past the bound \[bytes\].
        size: u64,
        /// The bound it passed: the limit, or the smaller declared size \[bytes\].
        limit: u64,
    },
    /// The declared uncompressed sizes of the entries so far add up to more than
    /// [`ExtractLimits::max_total_bytes`].
    #[error("brings the total size above the limit of {limit} bytes")]
    TotalTooLarge {
        /// [`ExtractLimits::max_total_bytes`] \[bytes\].
        limit: u64,
    },
    /// The entry's name comes to the same path as an earlier entry's (`a//b` and `a/b`).
    #[error("appears twice in the archive")]
    Duplicate,
}

/// Errors of opening and extracting an archive; each names the archive file
/// and, where one is to blame, the entry.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    /// The archive file could not be opened.
    #[error("cannot open {}: {source}", archive.display())]
    Open {
        /// The archive file that could not be opened.
        archive: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// The file is not a readable zip archive (no central directory, or a corrupt one).
    #[error("{} is not a zip archive: {source}", archive.display())]
    NotZip {
        /// The file that is not a zip archive.
        archive: PathBuf,
        /// What the zip reader found wrong.
        source: ZipError,
    },
    /// The central directory lists two entries with exactly the same name.
    #[error(
        "{} has two or more entries of the same name: which one would be extracted is ambiguous",
        archive.display()
    )]
    DuplicateNames {
        /// The archive with the repeated name.
        archive: PathBuf,
    },
    /// The archive has no `modelDescription.xml` at its root.
    #[error("{} is not an FMU: it has no {MODEL_DESCRIPTION} at its root", archive.display())]
    NotAnFmu {
        /// The archive that is not an FMU.
        archive: PathBuf,
    },
    /// The archive lacks the root entry its kind requires (other than `modelDescription.xml`,
    /// which is [`ArchiveError::NotAnFmu`]).
    #[error("{} has no {entry} at its root", archive.display())]
    MissingRoot {
        /// The archive that lacks it.
        archive: PathBuf,
        /// The required entry, for example `SystemStructure.ssd`.
        entry: &'static str,
    },
    /// The archive has more entries than [`ExtractLimits::max_entries`].
    #[error("{} has {count} entries, more than the limit of {limit}", archive.display())]
    TooManyEntries {
        /// The archive with too many entries.
        archive: PathBuf,
        /// How many entries its central directory lists.
        count: usize,
        /// [`ExtractLimits::max_entries`].
        limit: usize,
    },
    /// One entry fails validation; nothing of the archive is extracted (or what was written
    /// is removed).
    #[error("{}: entry \"{entry}\" {reason}", archive.display())]
    Rejected {
        /// The archive that holds the entry.
        archive: PathBuf,
        /// The entry's name as stored in the archive (lossily decoded as UTF-8).
        entry: String,
        /// Why it is refused.
        reason: RejectReason,
    },
    /// An entry's header or data could not be read (or decompressed).
    #[error("{}: cannot read entry \"{entry}\": {source}", archive.display())]
    ReadEntry {
        /// The archive that holds the entry.
        archive: PathBuf,
        /// The entry's name, or `#INDEX` when its header could not be read.
        entry: String,
        /// What the zip reader found wrong.
        source: ZipError,
    },
    /// A validated entry could not be written into the temporary folder.
    #[error("{}: cannot extract entry \"{entry}\" to {}: {source}", archive.display(), target.display())]
    WriteEntry {
        /// The archive that holds the entry.
        archive: PathBuf,
        /// The entry's name in the archive.
        entry: String,
        /// The file or folder that could not be created or written.
        target: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// The temporary folder to extract into could not be created.
    #[error("{}: cannot create a temporary folder: {source}", archive.display())]
    TempDir {
        /// The archive that was to be extracted.
        archive: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
}

/// An archive's contents, extracted into a temporary folder that is removed
/// when this value is dropped (and by the signal cleanup, [`cleanup`], while it
/// exists).
#[derive(Debug)]
pub struct ExtractedArchive {
    archive: PathBuf,
    dir: TempDir,
}

impl Drop for ExtractedArchive {
    fn drop(&mut self) {
        // Removed before it is forgotten: SIGINT or SIGTERM in between finds it registered and
        // removes it, where the other order could leave it half removed at exit (the TempDir,
        // dropped after this, then finds nothing to remove).
        let _ = std::fs::remove_dir_all(self.dir.path());
        cleanup::unregister(self.dir.path());
    }
}

impl ExtractedArchive {
    /// The archive file this was extracted from.
    pub fn archive(&self) -> &Path {
        &self.archive
    }

    /// The folder holding the extracted entries.
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }
}

/// One validated entry, ready to be written.
struct PlannedEntry {
    /// Its index in the central directory.
    index: usize,
    /// Its name as stored.
    name: String,
    /// The checked path it is written to, relative to the target folder.
    relative: PathBuf,
    /// Whether it is a folder (created) rather than a file (written).
    is_dir: bool,
}

/// Extracts `archive` into a new temporary folder inside `parent` (the system
/// temporary folder when `None`), after validating every entry against
/// `limits`. Nothing is written unless the whole archive passes validation.
pub fn extract(
    archive: &Path,
    parent: Option<&Path>,
    limits: &ExtractLimits,
) -> Result<ExtractedArchive, ArchiveError> {
    extract_requiring(archive, parent, limits, MODEL_DESCRIPTION)
}

/// [`extract`] of an archive that must hold `root_entry` at its root (`modelDescription.xml`
/// for an FMU, `SystemStructure.ssd` for an SSP), with the same validation of every entry.
pub fn extract_requiring(
    archive: &Path,
    parent: Option<&Path>,
    limits: &ExtractLimits,
    root_entry: &'static str,
) -> Result<ExtractedArchive, ArchiveError> {
    let file = File::open(archive).map_err(|source| ArchiveError::Open {
        archive: archive.to_path_buf(),
        source,
    })?;
    let mut zip = ZipArchive::new(file).map_err(|source| ArchiveError::NotZip {
        archive: archive.to_path_buf(),
        source,
    })?;
    let plan = validate(archive, &mut zip, limits, root_entry)?;

    let prefix = cleanup::folder_prefix(
        &archive
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    );
    let parent = parent.map_or_else(std::env::temp_dir, Path::to_path_buf);
    // Folders left by a process that was killed (SIGKILL) or crashed.
    cleanup::remove_stale(&parent);
    let dir = cleanup::create_registered(
        || tempfile::Builder::new().prefix(&prefix).tempdir_in(&parent),
        |dir| dir.path().to_path_buf(),
    )
    .map_err(|source| ArchiveError::TempDir {
        archive: archive.to_path_buf(),
        source,
    })?;

    let extracted = ExtractedArchive {
        archive: archive.to_path_buf(),
        dir,
    };
    // On any error below `extracted` is dropped, which removes what was written.
    for entry in &plan {
        write_entry(archive, &mut zip, extracted.dir(), entry, limits)?;
    }
    Ok(extracted)
}

fn validate(
    archive: &Path,
    zip: &mut ZipArchive<File>,
    limits: &ExtractLimits,
    root_entry: &'static str,
) -> Result<Vec<PlannedEntry>, ArchiveError> {
    if zip.len() > limits.max_entries {
        return Err(ArchiveError::TooManyEntries {
            archive: archive.to_path_buf(),
            count: zip.len(),
            limit: limits.max_entries,
        });
    }
    // The index of `zip` is keyed by name: of two entries with one name only the last is
    // listed, so the loop below cannot see the repeat.
    if zip.has_duplicate_names() {
        return Err(ArchiveError::DuplicateNames {
            archive: archive.to_path_buf(),
        });
    }
    let mut plan = Vec::with_capacity(zip.len());
    let mut seen = std::collections::HashSet::new();
    let mut total: u64 = 0;
    for index in 0..zip.len() {
        let entry = zip
            .by_index_raw(index)
            .map_err(|source| ArchiveError::ReadEntry {
                archive: archive.to_path_buf(),
                entry: format!("#{index}"),
                source,
            })?;
        let name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        let reject = |reason| ArchiveError::Rejected {
            archive: archive.to_path_buf(),
            entry: name.clone(),
            reason,
        };
        let relative = checked_relative_path(&name).map_err(reject)?;
        let mode = unix_file_type(entry.unix_mode());
        if mode == Some(S_IFLNK) || entry.is_symlink() {
            return Err(reject(RejectReason::Symlink));
        }
        if let Some(mode) = mode.filter(|m| *m != S_IFREG && *m != S_IFDIR) {
            return Err(reject(RejectReason::SpecialFile { mode }));
        }
        if entry.encrypted() {
            return Err(reject(RejectReason::Encrypted));
        }
        let size = entry.size();
        if size > limits.max_entry_bytes {
            return Err(reject(RejectReason::EntryTooLarge {
                size,
                limit: limits.max_entry_bytes,
            }));
        }
        total = total.saturating_add(size);
        if total > limits.max_total_bytes {
            return Err(reject(RejectReason::TotalTooLarge {
                limit: limits.max_total_bytes,
            }));
        }
        if !seen.insert(relative.clone()) {
            return Err(reject(RejectReason::Duplicate));
        }
        plan.push(PlannedEntry {
            index,
            is_dir: entry.is_dir(),
            name,
            relative,
        });
    }
    if !seen.contains(Path::new(root_entry)) {
        return Err(if root_entry == MODEL_DESCRIPTION {
            ArchiveError::NotAnFmu {
                archive: archive.to_path_buf(),
            }
        } else {
            ArchiveError::MissingRoot {
                archive: archive.to_path_buf(),
                entry: root_entry,
            }
        });
    }
    Ok(plan)
}

/// The file-type bits of a unix mode, when the entry carries one.
fn unix_file_type(mode: Option<u32>) -> Option<u32> {
    mode.map(|m| m & S_IFMT).filter(|t| *t != 0)
}

/// Turns an entry name into a relative path made only of normal components.
fn checked_relative_path(name: &str) -> Result<PathBuf, RejectReason> {
    if name.contains('\0') {
        return Err(RejectReason::NulByte);
    }
    if name.contains('\\') {
        return Err(RejectReason::Backslash);
    }
    if name.starts_with('/') {
        return Err(RejectReason::AbsolutePath);
    }
    let mut relative = PathBuf::new();
    for (position, component) in name.split('/').enumerate() {
        match component {
            "" | "." => {}
            ".." => return Err(RejectReason::ParentComponent),
            c if position == 0 && c.contains(':') => return Err(RejectReason::DrivePrefix),
            c => relative.push(c),
        }
    }
    if relative.as_os_str().is_empty() {
        return Err(RejectReason::EmptyName);
    }
    Ok(relative)
}

/// Creates the folder `root/relative` and the folders on its way, but never `root` itself: once
/// the extraction folder is gone (removed by the signal thread while this writes), every
/// further entry fails instead of recreating it.
fn create_folders_below(root: &Path, relative: &Path) -> io::Result<()> {
    let mut folder = root.to_path_buf();
    for component in relative.components() {
        folder.push(component);
        match fs::create_dir(&folder) {
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && folder.is_dir() => {}
            other => other?,
        }
    }
    Ok(())
}

fn write_entry(
    archive: &Path,
    zip: &mut ZipArchive<File>,
    root: &Path,
    planned: &PlannedEntry,
    limits: &ExtractLimits,
) -> Result<(), ArchiveError> {
    let target = root.join(&planned.relative);
    let write_error = |source| ArchiveError::WriteEntry {
        archive: archive.to_path_buf(),
        entry: planned.name.clone(),
        target: target.clone(),
        source,
    };
    if planned.is_dir {
        return create_folders_below(root, &planned.relative).map_err(write_error);
    }
    if let Some(folder) = planned.relative.parent() {
        create_folders_below(root, folder).map_err(write_error)?;
    }
    let mut entry = zip
        .by_index(planned.index)
        .map_err(|source| ArchiveError::ReadEntry {
            archive: archive.to_path_buf(),
            entry: planned.name.clone(),
            source,
        })?;
    let mut out = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&target)
        .map_err(write_error)?;
    // The declared size was checked; bound the real stream as well, since a
    // forged header may understate it.
    let bound = limits.max_entry_bytes.min(entry.size());
    let copied =
        io::copy(&mut (&mut entry).take(bound.saturating_add(1)), &mut out).map_err(write_error)?;
    if copied > bound {
        return Err(ArchiveError::Rejected {
            archive: archive.to_path_buf(),
            entry: planned.name.clone(),
            reason: RejectReason::EntryTooLarge {
                size: copied,
                limit: bound,
            },
        });
    }
    out.flush().map_err(write_error)
}
