//! Per-instance sink for the FMU's log messages.
//!
//! The C shim of `fmi2_sys::formatting_logger` (`fmi2-sys/csrc/logger.c`) formats each
//! variadic logger call; the
//! binding layer turns the result into a [`LogLine`] and hands it to the
//! instance's [`LogSink`], which keeps the most recent lines and optionally
//! echoes them to stderr. There is one sink per instance and no global state.

use std::collections::VecDeque;
use std::fmt;
use std::io::Write;
use std::sync::Mutex;

use fmi2_sys::fmi2Status;

use super::binding::Status;

/// One message logged by an FMU.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogLine {
    /// The instance name the FMU passed (normally the one it was given).
    pub instance: String,
    /// The status the FMU logged the message with.
    pub status: Status,
    /// The log category the FMU passed, for example `logStatusError`.
    pub category: String,
    /// The message, formatted from the FMU's printf format and arguments.
    pub message: String,
}

impl fmt::Display for LogLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}] {} {}: {}",
            self.instance, self.status, self.category, self.message
        )
    }
}

/// Which log lines are echoed to stderr as they arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogEcho {
    /// Echo nothing; lines are only kept.
    Off,
    /// Echo fmi2Error and fmi2Fatal lines.
    #[default]
    Errors,
    /// Echo fmi2Warning and worse.
    Warnings,
    /// Echo every line.
    All,
}

impl LogEcho {
    fn wants(self, status: Status) -> bool {
        let severity = status.severity();
        match self {
            Self::Off => false,
            Self::Errors => severity >= Status::Known(fmi2Status::fmi2Error).severity(),
            Self::Warnings => severity >= Status::Known(fmi2Status::fmi2Warning).severity(),
            Self::All => true,
        }
    }
}

/// Keeps the last `capacity` log lines of one instance.
#[derive(Debug)]
pub struct LogSink {
    lines: Mutex<VecDeque<LogLine>>,
    capacity: usize,
    echo: LogEcho,
}

impl LogSink {
    /// An empty sink that keeps the last `capacity` lines (at least one) and echoes those
    /// `echo` selects to stderr.
    pub fn new(capacity: usize, echo: LogEcho) -> Self {
        let capacity = capacity.max(1);
        Self {
            lines: Mutex::new(VecDeque::with_capacity(capacity)),
            capacity,
            echo,
        }
    }

    /// Stores a line, dropping the oldest when full; echoes it if asked to.
    pub fn push(&self, line: LogLine) {
        if self.echo.wants(line.status) {
            // A closed stderr must not abort the FMU's call: ignore failures.
            let _ = writeln!(std::io::stderr(), "{line}");
        }
        let mut lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        if lines.len() == self.capacity {
            lines.pop_front();
        }
        lines.push_back(line);
    }

    /// A copy of the kept lines, oldest first.
    pub fn lines(&self) -> Vec<LogLine> {
        let lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        lines.iter().cloned().collect()
    }

    /// Removes and returns the kept lines, oldest first.
    pub fn take(&self) -> Vec<LogLine> {
        let mut lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        lines.drain(..).collect()
    }
}
