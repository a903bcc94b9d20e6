//! Removal of the temporary extraction folders, and of a partial `results.csv`, on every exit.
//!
//! - Normal exit and errors: [`crate::import::archive::ExtractedArchive`] removes its folder when
//!   dropped, [`crate::report::csv::ResultsWriter`] its partial file.
//! - SIGINT and SIGTERM: [`install_signal_cleanup`] blocks both signals in every thread and
//!   waits for them in a thread of its own, which removes every registered folder and file and
//!   exits with 128 + the signal number (130, 143).
//! - SIGKILL and crashes: every folder's name carries the owning process id
//!   (`fmu-<stem>-pid<PID>-<random>`); [`remove_stale`] removes, at the next extraction, the
//!   folders of processes that no longer exist.
//!
//! The registry of live folders, that of the output folders a run created and the lock held
//! while result files are moved into place are the runner's only global mutable state: a
//! signal arrives from outside any call chain, and the thread that handles it must find what
//! the rest of the program created. Each is a `Mutex`; the live folders are written only by
//! [`create_registered`] and [`unregister`], the created output folders by
//! [`create_output_folder`] and [`forget_output_folders`].

use std::ffi::OsStr;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The extraction folders and partial result files that exist now (see the module
/// documentation).
static LIVE_FOLDERS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The marker of the owning process id in a folder name.
const PID_MARKER: &str = "-pid";

/// Why the signal cleanup could not be installed.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    /// `pthread_sigmask` could not block SIGINT and SIGTERM in the calling thread; holds the
    /// error number it returned.
    #[error("cannot block SIGINT and SIGTERM (error {0})")]
    Mask(i32),
    /// The thread that waits for the signals could not be spawned; holds the operating
    /// system's error.
    #[error("cannot start the signal thread: {0}")]
    Thread(std::io::Error),
}

/// The name prefix of an extraction folder for the archive stem `stem`.
pub fn folder_prefix(stem: &str) -> String {
    format!("fmu-{stem}{PID_MARKER}{}-", std::process::id())
}

/// Held while finished result files are moved into place ([`publishing`]).
static PUBLISHING: Mutex<()> = Mutex::new(());

/// The output folders a run created for its results, deepest first ([`create_output_folder`]):
/// the signal thread removes those that are empty.
static CREATED_FOLDERS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Creates the output folder `dir` with the folders on its way, and records those that did
/// not exist, so that SIGINT or SIGTERM does not leave them behind empty; returns the topmost
/// one created, if any. The signal thread removes only such folders that are empty.
pub fn create_output_folder(dir: &Path) -> std::io::Result<Option<PathBuf>> {
    let mut created = CREATED_FOLDERS.lock().unwrap_or_else(|e| e.into_inner());
    let missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
        .map(Path::to_path_buf)
        .collect();
    fs::create_dir_all(dir)?;
    created.extend(missing.iter().cloned());
    Ok(missing.last().cloned())
}

/// Forgets the folders [`create_output_folder`] created for `dir` (the run's files are in
/// place, or the folders were removed).
pub fn forget_output_folders(dir: &Path) {
    let mut created = CREATED_FOLDERS.lock().unwrap_or_else(|e| e.into_inner());
    created.retain(|folder| !dir.starts_with(folder));
}

/// Creates a folder or file with `create` and records it (at the path `path` gives of what was
/// created), both under the registry's lock. The signal thread holds that lock from the moment
/// it starts removing until the process exits, so it finds everything created before and
/// nothing is created after (such a `create` waits until the process is gone).
pub fn create_registered<T>(
    create: impl FnOnce() -> std::io::Result<T>,
    path: impl FnOnce(&T) -> PathBuf,
) -> std::io::Result<T> {
    let mut live = LIVE_FOLDERS.lock().unwrap_or_else(|e| e.into_inner());
    let created = create()?;
    live.push(path(&created));
    Ok(created)
}

/// Held while a finished run's files are moved into place (renamed from their temporary
/// names) and released when the guard is dropped. The signal thread waits for it before it
/// removes anything and keeps it until the process exits, so that SIGINT or SIGTERM leaves a
/// run's files all in place or none of them, never some.
pub fn publishing() -> std::sync::MutexGuard<'static, ()> {
    PUBLISHING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Forgets a folder (or file) that was removed or moved into place.
pub fn unregister(folder: &Path) {
    let mut live = LIVE_FOLDERS.lock().unwrap_or_else(|e| e.into_inner());
    live.retain(|f| f != folder);
}

/// Removes the registered `live` files, then folders (a partial file may be inside a
/// registered staging folder); returns how many folders and how many files were removed. A
/// folder that another thread is still writing into (an extraction under way) may not be empty
/// when it is first removed; it is removed again until it is gone, which ends because nothing
/// recreates a registered folder once it is gone (see `archive::write_entry`).
fn remove_registered(live: &[PathBuf]) -> (usize, usize) {
    let (folders, files): (Vec<&PathBuf>, Vec<&PathBuf>) = live.iter().partition(|f| f.is_dir());
    let files = files.iter().filter(|f| fs::remove_file(f).is_ok()).count();
    let folders = folders
        .iter()
        .filter(|folder| {
            for _ in 0..100 {
                if fs::remove_dir_all(folder).is_ok() || !folder.exists() {
                    return true;
                }
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            false
        })
        .count();
    (folders, files)
}

/// The owning process id in the name of an extraction folder, if it is one.
fn owner(name: &OsStr) -> Option<i32> {
    let name = name.to_str()?;
    if !name.starts_with("fmu-") {
        return None;
    }
    let after = &name[name.rfind(PID_MARKER)? + PID_MARKER.len()..];
    let (pid, _) = after.split_once('-')?;
    pid.parse().ok().filter(|&p: &i32| p > 0)
}

/// Whether process `pid` exists (a process of another user counts as existing).
pub fn alive(pid: i32) -> bool {
    // SAFETY: signal 0 only checks whether the process exists and may be signalled.
    let result = unsafe { libc::kill(pid, 0) };
    result == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// Removes the extraction folders in `parent` whose owning process no longer exists (left by a
/// process killed with SIGKILL or crashed); returns how many were removed. Folders of other
/// users that cannot be removed are left alone.
pub fn remove_stale(parent: &Path) -> usize {
    let Ok(entries) = fs::read_dir(parent) else {
        return 0;
    };
    let own = i32::try_from(std::process::id()).unwrap_or(0);
    entries
        .flatten()
        .filter(|entry| entry.file_type().is_ok_and(|t| t.is_dir()))
        .filter(|entry| owner(&entry.file_name()).is_some_and(|pid| pid != own && !alive(pid)))
        .filter(|entry| fs::remove_dir_all(entry.path()).is_ok())
        .count()
}

/// Blocks SIGINT and SIGTERM in the calling thread (and so in every thread started after it)
/// and starts the thread that waits for them, removes the registered folders and exits with
/// 130 or 143. Call it at the start of `main`, before any other thread exists.
pub fn install_signal_cleanup() -> Result<(), CleanupError> {
    // SAFETY: the set is initialised by sigemptyset before use; pthread_sigmask only changes the
    // calling thread's mask.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        let code = libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        if code != 0 {
            return Err(CleanupError::Mask(code));
        }
        set
    };
    std::thread::Builder::new()
        .name("signal-cleanup".into())
        .spawn(move || loop {
            let mut signal: libc::c_int = 0;
            // SAFETY: `set` is a valid signal set and `signal` a writable int.
            if unsafe { libc::sigwait(&set, &mut signal) } != 0 {
                continue;
            }
            // Both locks are kept until the process exits: a publication under way is
            // completed first, and nothing is published, created or recorded after.
            let _publishing = publishing();
            let live = LIVE_FOLDERS.lock().unwrap_or_else(|e| e.into_inner());
            let (folders, files) = remove_registered(&live);
            let created = CREATED_FOLDERS.lock().unwrap_or_else(|e| e.into_inner());
            for folder in created.iter() {
                // Only an empty one: what else is in it is not this run's to remove.
                let _ = fs::remove_dir(folder);
            }
            let name = if signal == libc::SIGINT {
                "SIGINT"
            } else {
                "SIGTERM"
            };
            // A standard error that cannot be written changes nothing: the exit code says it.
            let _ = writeln!(
                std::io::stderr(),
                "cosim-runner: stopped by {name}; removed {folders} temporary extraction \
                 folder(s) and {files} partial result file(s)"
            );
            std::process::exit(128 + signal);
        })
        .map(drop)
        .map_err(CleanupError::Thread)
}

/// [`remove_registered`] for a signal handler: async-signal-safe, it neither allocates nor
/// frees nor waits for the registry's lock (when another thread holds it, nothing is
/// removed). Returns how many folders and how many files were removed.
pub(super) fn remove_registered_in_signal_handler() -> (usize, usize) {
    let Ok(live) = LIVE_FOLDERS.try_lock() else {
        return (0, 0);
    };
    let (mut folders, mut files) = (0, 0);
    for path in live.iter() {
        let bytes = path.as_os_str().as_encoded_bytes();
        let mut name = [0u8; 4096];
        if bytes.len() >= name.len() || bytes.contains(&0) {
            continue;
        }
        name[..bytes.len()].copy_from_slice(bytes);
        let name = name.as_ptr().cast::<libc::c_char>();
        // SAFETY: `name` is NUL-terminated; unlinkat only removes a file.
        if unsafe { libc::unlinkat(libc::AT_FDCWD, name, 0) } == 0 {
            files += 1;
        // SAFETY: as above; remove_tree only uses file descriptors it opened.
        } else if unsafe { remove_tree(libc::AT_FDCWD, name, 0) } {
            folders += 1;
        }
    }
    (folders, files)
}

/// Removes the folder `name` in the folder `parent` (a descriptor, or `AT_FDCWD`) with what is
/// in it, symbolic links not followed, with system calls only; true when it is gone.
///
/// # Safety
/// `name` is NUL-terminated and `parent` a valid descriptor or `AT_FDCWD`.
unsafe fn remove_tree(parent: libc::c_int, name: *const libc::c_char, depth: u32) -> bool {
    // An extracted archive is shallow; a deeper tree is left to the next start.
    if depth > 32 {
        return false;
    }
    let flags = libc::O_RDONLY | libc::O_DIRECTORY | libc::O_NOFOLLOW | libc::O_CLOEXEC;
    // SAFETY: per the function's contract.
    let fd = unsafe { libc::openat(parent, name, flags) };
    if fd < 0 {
        return false;
    }
    // dirent64 records: inode (8 bytes), offset (8), record length (2), type (1), name.
    let mut buffer = [0u64; 512];
    // Entries removed while the folder is read may be skipped once: a second pass sees them.
    for _ in 0..2 {
        // SAFETY: fd is open; lseek rewinds the directory stream.
        unsafe { libc::lseek(fd, 0, libc::SEEK_SET) };
        loop {
            // SAFETY: the buffer is writable for its size in bytes.
            let n = unsafe {
                libc::syscall(
                    libc::SYS_getdents64,
                    fd,
                    buffer.as_mut_ptr(),
                    std::mem::size_of_val(&buffer),
                )
            };
            let Ok(n) = usize::try_from(n) else { break };
            if n == 0 {
                break;
            }
            let base = buffer.as_ptr().cast::<u8>();
            let mut at = 0;
            while at + 19 < n {
                // SAFETY: the kernel wrote whole records within the first `n` bytes.
                let (length, kind, entry) = unsafe {
                    let record = base.add(at);
                    (
                        usize::from(record.add(16).cast::<u16>().read_unaligned()),
                        *record.add(18),
                        record.add(19).cast::<libc::c_char>(),
                    )
                };
                // SAFETY: the record's name is NUL-terminated.
                let dot = unsafe {
                    *entry == b'.' as libc::c_char
                        && (*entry.add(1) == 0
                            || (*entry.add(1) == b'.' as libc::c_char && *entry.add(2) == 0))
                };
                if !dot {
                    if kind == libc::DT_DIR {
                        // SAFETY: fd is open and the name NUL-terminated.
                        unsafe { remove_tree(fd, entry, depth + 1) };
                    } else {
                        // SAFETY: as above.
                        unsafe { libc::unlinkat(fd, entry, 0) };
                    }
                }
                if length == 0 {
                    break;
                }
                at += length;
            }
        }
        // SAFETY: per the function's contract.
        if unsafe { libc::unlinkat(parent, name, libc::AT_REMOVEDIR) } == 0 {
            // SAFETY: fd is open and closed once.
            unsafe { libc::close(fd) };
            return true;
        }
    }
    // SAFETY: fd is open and closed once.
    unsafe { libc::close(fd) };
    false
}
