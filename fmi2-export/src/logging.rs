//! Messages to the importer's logger, filtered by the categories declared in the definition.
//!
//! Errors and fatal errors are always reported (FMI practice: `loggingOn` and
//! `fmi2SetDebugLogging` govern the other categories). A message is always handed over as data,
//! with the format `"%s"`, so a `%` in it reaches the importer verbatim.

use std::ffi::{CStr, CString};

use crate::definition::LogCategory;
use crate::sys::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

/// Category of messages about state transitions.
pub const LOG_EVENTS: &str = "logEvents";
/// Category of warnings.
pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
/// Category of calls that returned `fmi2Discard`.
pub const LOG_STATUS_DISCARD: &str = "logStatusDiscard";
/// Category of calls that returned `fmi2Error`.
pub const LOG_STATUS_ERROR: &str = "logStatusError";
/// Category of calls that returned `fmi2Fatal`.
pub const LOG_STATUS_FATAL: &str = "logStatusFatal";
/// Enabling this category enables every category.
pub const LOG_ALL: &str = "logAll";

/// The categories this layer logs under. Every [`crate::FmuDefinition::log_categories`] must
/// declare them (checked by [`crate::validate_definition`]); an FMU without categories of its own
/// simply uses this list.
pub const STANDARD_LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory {
        name: LOG_EVENTS,
        description: "Changes of the FMU's state (initialization, termination, reset)",
    },
    LogCategory {
        name: LOG_STATUS_WARNING,
        description: "Calls that returned fmi2Warning",
    },
    LogCategory {
        name: LOG_STATUS_DISCARD,
        description: "Calls that returned fmi2Discard",
    },
    LogCategory {
        name: LOG_STATUS_ERROR,
        description: "Calls that returned fmi2Error",
    },
    LogCategory {
        name: LOG_STATUS_FATAL,
        description: "Calls that returned fmi2Fatal",
    },
    LogCategory {
        name: LOG_ALL,
        description: "All of the above",
    },
];

/// The log category a status is reported under.
pub fn category_of(status: fmi2Status) -> &'static str {
    match status {
        fmi2Status::fmi2OK | fmi2Status::fmi2Pending => LOG_EVENTS,
        fmi2Status::fmi2Warning => LOG_STATUS_WARNING,
        fmi2Status::fmi2Discard => LOG_STATUS_DISCARD,
        fmi2Status::fmi2Error => LOG_STATUS_ERROR,
        fmi2Status::fmi2Fatal => LOG_STATUS_FATAL,
    }
}

/// Turns arbitrary text into a C string, replacing NUL bytes by `\0` so nothing is cut off.
pub fn to_c_string(text: &str) -> CString {
    let cleaned = text.replace('\0', "\\0");
    CString::new(cleaned).unwrap_or_default()
}

/// The importer's logger together with the instance name and the enabled categories.
#[derive(Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    categories: &'static [LogCategory],
    enabled: Vec<bool>,
}

impl Logger {
    /// A logger with every declared category enabled when `logging_on`, none otherwise.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        categories: &'static [LogCategory],
        logging_on: bool,
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name: to_c_string(instance_name),
            categories,
            enabled: vec![logging_on; categories.len()],
        }
    }

    /// The instance name as given to `fmi2Instantiate`.
    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// `fmi2SetDebugLogging`: with no categories, switches all of them; otherwise exactly the
    /// named ones. An undeclared name changes nothing and is returned as the error.
    pub fn set_categories(&mut self, logging_on: bool, names: &[&str]) -> Result<(), String> {
        if names.is_empty() {
            self.enabled.iter_mut().for_each(|e| *e = logging_on);
            return Ok(());
        }
        let mut indices = Vec::with_capacity(names.len());
        for name in names {
            match self.categories.iter().position(|c| c.name == *name) {
                Some(i) => indices.push(i),
                None => return Err((*name).to_string()),
            }
        }
        indices
            .into_iter()
            .for_each(|i| self.enabled[i] = logging_on);
        Ok(())
    }

    /// Whether a message of `category` with `status` is passed on.
    pub fn is_enabled(&self, status: fmi2Status, category: &str) -> bool {
        if matches!(status, fmi2Status::fmi2Error | fmi2Status::fmi2Fatal) {
            return true;
        }
        let on = |name: &str| {
            self.categories
                .iter()
                .zip(&self.enabled)
                .any(|(c, &e)| e && c.name == name)
        };
        on(category) || on(LOG_ALL)
    }

    /// Passes `message` to the importer if its category is enabled.
    pub fn log(&self, status: fmi2Status, category: &str, message: &str) {
        if !self.is_enabled(status, category) {
            return;
        }
        self.emit(status, category, message);
    }

    /// Passes `message` to the importer unconditionally.
    pub fn emit(&self, status: fmi2Status, category: &str, message: &str) {
        emit(
            self.callback,
            self.environment,
            &self.instance_name,
            status,
            category,
            message,
        );
    }
}

/// Calls `callback` (if any) with the format `"%s"` and `message` as its argument.
pub(crate) fn emit(
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: &CStr,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(callback) = callback else { return };
    let category = to_c_string(category);
    let message = to_c_string(message);
    // SAFETY: the importer promised a valid logger; every pointer passed is a NUL-terminated
    // string that lives until the call returns, and "%s" consumes exactly the one argument.
    unsafe {
        callback(
            environment,
            instance_name.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}
