//! The capturing logger: every message an FMU logs, recorded with its format and its formatted
//! text.
//!
//! The FMU calls the C-variadic `fmi2CallbackLogger`. Stable Rust cannot define such a
//! function, so the logger is [`fmi2_export::sys::formatting_logger`], the C shim the importer
//! uses too (`fmi2-sys/csrc/logger.c`): it formats the message with `vsnprintf` and calls a
//! non-variadic Rust function through the first field of the [`Capture`] that the component
//! environment points to.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::ptr;
use std::sync::{Mutex, PoisonError};

use fmi2_export::sys::{
    fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Status, formatting_logger, LogTarget,
};

/// One message the FMU passed to the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    /// The instance name the FMU passed.
    pub instance: String,
    /// The status of the message; a value outside `fmi2Status` is recorded as `fmi2Fatal`.
    pub status: fmi2Status,
    /// The log category.
    pub category: String,
    /// The printf format the FMU passed (`"%s"` for fmi2-export).
    pub format: String,
    /// The message, formatted by `vsnprintf`.
    pub message: String,
}

/// Where the capturing logger records messages; its address is the component environment.
/// The logger of [`fmi2_export::sys::formatting_logger`] reads only `target`, the first field
/// (hence `repr(C)`).
#[repr(C)]
#[derive(Debug)]
pub struct Capture {
    target: LogTarget,
    lines: Mutex<Vec<LogLine>>,
}

impl Default for Capture {
    fn default() -> Self {
        Capture {
            target: LogTarget { deliver },
            lines: Mutex::default(),
        }
    }
}

impl Capture {
    /// Every message recorded so far, emptying the record.
    pub fn take(&self) -> Vec<LogLine> {
        std::mem::take(&mut *self.lines.lock().unwrap_or_else(PoisonError::into_inner))
    }

    fn push(&self, line: LogLine) {
        self.lines
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(line);
    }
}

/// Records one formatted message into the [`Capture`] at `environment`.
///
/// # Safety
/// `environment` is NULL or the address of a live `Capture`; the strings are NULL or
/// NUL-terminated and valid for the call.
unsafe extern "C" fn deliver(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            // SAFETY: non-NULL and NUL-terminated per the contract.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: the environment is the address of a `Capture` that outlives the instance.
    let Some(capture) = (unsafe { environment.cast::<Capture>().as_ref() }) else {
        return;
    };
    capture.push(LogLine {
        instance: text(instance_name),
        status: fmi2Status::from_raw(status).unwrap_or(fmi2Status::fmi2Fatal),
        category: text(category),
        format: text(format),
        message: text(message),
    });
}

/// The capturing logger as the variadic pointer type of `fmi2CallbackFunctions`; its
/// component environment must point to a [`Capture`].
pub fn capturing_logger() -> fmi2CallbackLogger {
    formatting_logger()
}

/// Callbacks that log into `capture` (no memory callbacks, no step-finished callback).
pub fn callbacks_for(capture: &Capture) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: capturing_logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::from_ref(capture).cast_mut().cast::<c_void>(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Calls the capturing logger as an FMU would, with `format` and two arguments.
    fn log(capture: &Capture, format: &CStr, text: &CStr, number: c_int) {
        let callbacks = callbacks_for(capture);
        let logger = callbacks.logger.expect("the capture has a logger");
        // SAFETY: NUL-terminated strings, and `format` takes one string and one int.
        unsafe {
            logger(
                callbacks.componentEnvironment,
                c"instance".as_ptr(),
                fmi2Status::fmi2Warning,
                c"logStatusWarning".as_ptr(),
                format.as_ptr(),
                text.as_ptr(),
                number,
            );
        }
    }

    #[test]
    fn the_shim_formats_the_message_and_keeps_the_format() {
        let capture = Capture::default();
        log(&capture, c"%s holds %d values", c"the table", 3);
        assert_eq!(
            capture.take(),
            vec![LogLine {
                instance: "instance".into(),
                status: fmi2Status::fmi2Warning,
                category: "logStatusWarning".into(),
                format: "%s holds %d values".into(),
                message: "the table holds 3 values".into(),
            }]
        );
        assert!(capture.take().is_empty(), "take empties the record");
    }

    #[test]
    fn a_message_longer_than_the_stack_buffer_arrives_whole() {
        let capture = Capture::default();
        let long = "x".repeat(5000);
        let text = std::ffi::CString::new(long.clone()).expect("no NUL byte");
        log(&capture, c"%s%d", &text, 7);
        let lines = capture.take();
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].message, format!("{long}7"));
    }
}
