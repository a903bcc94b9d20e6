//! The crash guard: an FMU that crashes the process (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT)
//! does not end the runner silently. A handler on an alternate stack writes one line naming
//! the signal, the FMI function being called and the instance and model it was called on
//! (`cosim-runner: SIGSEGV in fmi2DoStep of instance "plant" (model FlexibleLink); removed 2
//! temporary folder(s) and 1 partial result file(s)`), removes the registered extraction
//! folders and partial result files ([`super::cleanup`]) and exits with 128 + the signal
//! number (139 for SIGSEGV, 134 for SIGABRT).
//!
//! Everything the handler does is async-signal-safe: it reads the current call from a
//! thread-local pointer set before each FMI call ([`CallMark`]) to the [`CallSite`] of the call,
//! which names the function and points to a label formatted when the instance was created; it
//! formats into a buffer on its stack and writes it with `write(2)`; it removes files with
//! `openat`, `getdents64`, `unlinkat` and `close`; it ends with `_exit`. The FMU's state may be
//! corrupt; the runner's is not touched.

use std::cell::Cell;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, Ordering};

use super::cleanup;

/// One FMI function called on one instance, as the crash line names it: the label bytes of
/// the instance (address and length) and the function. An instance keeps the sites of the
/// calls it makes on every step, so that marking one of them stores a single pointer.
#[derive(Debug, Clone, Copy)]
pub struct CallSite {
    label: *const u8,
    len: usize,
    function: &'static str,
}

impl CallSite {
    /// `function` called on the instance described by `label`. A mark of the site may only be
    /// entered while `label` is alive and unchanged (the instance owns both).
    pub(crate) fn new(label: &str, function: &'static str) -> Self {
        Self {
            label: label.as_ptr(),
            len: label.len(),
            function,
        }
    }

    /// The FMI function called.
    pub fn function(&self) -> &'static str {
        self.function
    }
}

thread_local! {
    /// The site of the call in progress on this thread, or null. Const-initialised and without
    /// destructor: reading it from a signal handler is a plain load from the thread's static
    /// TLS block.
    static CURRENT: Cell<*const CallSite> = const { Cell::new(std::ptr::null()) };
}

/// Marks an FMI call in progress on this thread until dropped (then the previous mark is
/// back). The site it points to outlives it.
pub struct CallMark<'site> {
    previous: *const CallSite,
    site: PhantomData<&'site CallSite>,
}

impl<'site> CallMark<'site> {
    /// The call of `site` is in progress.
    #[inline]
    pub fn enter(site: &'site CallSite) -> Self {
        Self {
            previous: CURRENT.with(|c| c.replace(site)),
            site: PhantomData,
        }
    }
}

impl Drop for CallMark<'_> {
    #[inline]
    fn drop(&mut self) {
        CURRENT.with(|c| c.set(self.previous));
    }
}

/// The label of an instance in the crash line.
pub fn label(instance: &str, model: &str) -> String {
    format!("instance \"{instance}\" (model {model})")
}

static INSTALLED: AtomicBool = AtomicBool::new(false);

/// The signals the guard catches and their names.
const SIGNALS: [(libc::c_int, &str); 5] = [
    (libc::SIGSEGV, "SIGSEGV"),
    (libc::SIGBUS, "SIGBUS"),
    (libc::SIGFPE, "SIGFPE"),
    (libc::SIGILL, "SIGILL"),
    (libc::SIGABRT, "SIGABRT"),
];

/// Size of the alternate signal stack [bytes].
const ALT_STACK: usize = 256 * 1024;

/// Why the crash guard could not be installed.
#[derive(Debug, thiserror::Error)]
pub enum CrashGuardError {
    /// `sigaltstack` failed, with this `errno`.
    #[error("cannot set up the alternate signal stack (error {0})")]
    Stack(i32),
    /// `sigaction` failed for this signal, with this `errno`.
    #[error("cannot install the handler of {0} (error {1})")]
    Handler(&'static str, i32),
}

/// A small buffer a signal handler can format into.
struct Line {
    bytes: [u8; 1024],
    len: usize,
}

impl Line {
    fn push(&mut self, text: &[u8]) {
        let room = self.bytes.len() - self.len;
        let n = text.len().min(room);
        self.bytes[self.len..self.len + n].copy_from_slice(&text[..n]);
        self.len += n;
    }

    fn number(&mut self, mut value: usize) {
        let mut digits = [0u8; 20];
        let mut at = digits.len();
        loop {
            at -= 1;
            digits[at] = b'0' + (value % 10) as u8;
            value /= 10;
            if value == 0 {
                break;
            }
        }
        self.push(&digits[at..]);
    }
}

extern "C" fn on_crash(signal: libc::c_int) {
    let mut line = Line {
        bytes: [0; 1024],
        len: 0,
    };
    line.push(b"cosim-runner: ");
    let name = SIGNALS
        .iter()
        .find(|(s, _)| *s == signal)
        .map_or("a signal", |(_, n)| n);
    line.push(name.as_bytes());
    let site = CURRENT.try_with(Cell::get).unwrap_or(std::ptr::null());
    // SAFETY: a non-null site is that of a mark alive on this thread, which borrows it.
    match unsafe { site.as_ref() } {
        None => line.push(b" outside any FMU call"),
        Some(call) => {
            line.push(b" in ");
            line.push(call.function.as_bytes());
            line.push(b" of ");
            // SAFETY: the label is owned by the instance whose call is in progress on this
            // thread.
            line.push(unsafe { std::slice::from_raw_parts(call.label, call.len) });
        }
    }
    let (folders, files) = cleanup::remove_registered_in_signal_handler();
    line.push(b"; removed ");
    line.number(folders);
    line.push(b" temporary folder(s) and ");
    line.number(files);
    line.push(b" partial result file(s)\n");
    // SAFETY: write and _exit are async-signal-safe; the buffer is valid for `len` bytes.
    unsafe {
        libc::write(libc::STDERR_FILENO, line.bytes.as_ptr().cast(), line.len);
        libc::_exit(128 + signal);
    }
}

/// Installs the handler for the signals of a crash, on an alternate stack of the calling
/// thread (call it from `main`; threads without their own alternate stack run the handler on
/// their stack). Installing twice does nothing.
pub fn install_crash_guard() -> Result<(), CrashGuardError> {
    if INSTALLED.swap(true, Ordering::AcqRel) {
        return Ok(());
    }
    // The stack lives as long as the process: the handler may run at any time.
    let stack: &'static mut [u8] = Box::leak(vec![0u8; ALT_STACK].into_boxed_slice());
    let alt = libc::stack_t {
        ss_sp: stack.as_mut_ptr().cast(),
        ss_flags: 0,
        ss_size: stack.len(),
    };
    // SAFETY: `alt` describes memory that is never freed.
    if unsafe { libc::sigaltstack(&alt, std::ptr::null_mut()) } != 0 {
        return Err(CrashGuardError::Stack(last_errno()));
    }
    for (signal, name) in SIGNALS {
        // SAFETY: a zeroed sigaction with an empty mask and a plain handler is valid.
        let result = unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_crash as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_ONSTACK | libc::SA_RESETHAND;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut())
        };
        if result != 0 {
            return Err(CrashGuardError::Handler(name, last_errno()));
        }
    }
    Ok(())
}

fn last_errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}
