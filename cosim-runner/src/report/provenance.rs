//! Provenance of a run: what produced the result files, so that a reader can reproduce them.
//! The command line, the project's version and git revision (captured by `build.rs` at build
//! time, `unknown` outside a git checkout), the date (UTC, RFC 3339), both FMUs (path, model
//! name, GUID), the coupling and time grid, and every parameter the scenario sets to a value
//! other than the start value of the FMU's model description.

use std::fmt;
use std::fs::File;
use std::io::Read as _;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use serde::Serialize;

use super::error::ReportError;
use crate::import::{ModelDescription, VariableKind};
use crate::scenario::{Component, ParameterValue, Scenario};

/// The project version (`version` of the workspace's Cargo.toml).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The git revision the binary was built from (`git rev-parse --short HEAD`, or `unknown`).
pub const GIT_REVISION: &str = env!("COSIM_RUNNER_GIT_REVISION");

/// Largest `modelDescription.xml` read for provenance (bytes).
const MAX_DESCRIPTION_BYTES: u64 = 64 << 20;

/// One FMU of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FmuProvenance {
    /// The archive's path as given to the runner.
    pub path: String,
    /// `modelName` of its model description.
    pub model_name: String,
    /// `guid` of its model description.
    pub guid: String,
}

/// A parameter the scenario sets to a value other than the FMU's start value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChangedParameter {
    /// `plant` or `controller`.
    pub fmu: &'static str,
    /// The variable's name.
    pub name: String,
    /// The value the run set.
    pub value: ParameterValue,
    /// The start value of the model description (`null` when it declares none).
    pub start: Option<ParameterValue>,
}

/// The provenance of one run (the `provenance` object of `verification.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Provenance {
    /// The runner's command line ([`command_line`]: an argument that is not UTF-8 with its
    /// invalid bytes as U+FFFD).
    pub command_line: Vec<String>,
    /// The project version.
    pub version: String,
    /// The git revision of the build.
    pub git_revision: String,
    /// When the files were written, UTC, RFC 3339 (`2026-12-15T21:03:07Z`).
    pub date: String,
    /// The plant FMU.
    pub plant: FmuProvenance,
    /// The controller FMU.
    pub controller: FmuProvenance,
    /// `gauss-seidel` or `jacobi`.
    pub coupling: String,
    /// Communication step \[s\].
    pub step: f64,
    /// Start time \[s\].
    pub start: f64,
    /// Stop time \[s\].
    pub stop: f64,
    /// Interval between recorded rows \[s\] (the step when every point is recorded).
    pub output_interval: f64,
    /// Every parameter set to a value other than its start value, plant first.
    pub changed_parameters: Vec<ChangedParameter>,
}

/// `secs` seconds after the Unix epoch as an RFC 3339 UTC timestamp (civil calendar from the
/// day count, Howard Hinnant's algorithm).
pub fn rfc3339(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The current time as [`rfc3339`].
pub fn now() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    rfc3339(secs)
}

fn unreadable(path: &Path, reason: impl fmt::Display) -> ReportError {
    ReportError::Provenance {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// The model description inside the `.fmu` archive at `path`.
pub fn model_description(path: &Path) -> Result<ModelDescription, ReportError> {
    let file = File::open(path).map_err(|e| unreadable(path, e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| unreadable(path, e))?;
    let entry = zip
        .by_name("modelDescription.xml")
        .map_err(|e| unreadable(path, e))?;
    let mut text = String::new();
    entry
        .take(MAX_DESCRIPTION_BYTES)
        .read_to_string(&mut text)
        .map_err(|e| unreadable(path, e))?;
    ModelDescription::parse(&text, "modelDescription.xml").map_err(|e| unreadable(path, e))
}

/// The start value of variable `name`, as a scenario would write it.
fn start_value(description: &ModelDescription, name: &str) -> Option<ParameterValue> {
    match &description.variable(name)?.kind {
        VariableKind::Real { start, .. } => start.map(ParameterValue::Number),
        VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
            start.map(|x| ParameterValue::Number(f64::from(x)))
        }
        VariableKind::Boolean { start, .. } => start.map(ParameterValue::Bool),
        VariableKind::String { .. } => None,
    }
}

/// The parameters of `component` whose value is not the start value of `description`.
pub fn changed_parameters(
    fmu: &'static str,
    component: &Component,
    description: &ModelDescription,
) -> Vec<ChangedParameter> {
    component
        .parameters
        .iter()
        .filter_map(|(name, value)| {
            let start = start_value(description, name);
            (start != Some(*value)).then(|| ChangedParameter {
                fmu,
                name: name.clone(),
                value: *value,
                start,
            })
        })
        .collect()
}

fn fmu(path: &Path, description: &ModelDescription) -> FmuProvenance {
    FmuProvenance {
        path: path.display().to_string(),
        model_name: description.model_name.clone(),
        guid: description.guid.clone(),
    }
}

/// The process's command line, one string per argument. An argument that is not UTF-8 (a
/// path of any bytes, which a Unix command line may carry) is kept with its invalid bytes
/// replaced by U+FFFD, where `std::env::args` would panic.
pub fn command_line() -> Vec<String> {
    std::env::args_os()
        .map(|argument| argument.to_string_lossy().into_owned())
        .collect()
}

impl Provenance {
    /// The provenance of a run of `scenario` now, by this process: both model descriptions are
    /// read from the scenario's archives.
    pub fn of_run(scenario: &Scenario) -> Result<Self, ReportError> {
        let (plant_file, controller_file) = (scenario.plant_fmu(), scenario.controller_fmu());
        let plant = model_description(&plant_file)?;
        let controller = model_description(&controller_file)?;
        let mut changed = changed_parameters("plant", &scenario.plant, &plant);
        changed.extend(changed_parameters(
            "controller",
            &scenario.controller,
            &controller,
        ));
        Ok(Self {
            command_line: command_line(),
            version: VERSION.to_string(),
            git_revision: GIT_REVISION.to_string(),
            date: now(),
            plant: fmu(&plant_file, &plant),
            controller: fmu(&controller_file, &controller),
            coupling: scenario.coupling.to_string(),
            step: scenario.step,
            start: scenario.start,
            stop: scenario.stop,
            output_interval: scenario.output_interval.unwrap_or(scenario.step),
            changed_parameters: changed,
        })
    }

    /// The coupling as a reader names it, with what it means for the controller.
    pub fn coupling_text(&self) -> &'static str {
        match self.coupling.as_str() {
            "jacobi" => "Jacobi (both FMUs step on the previous point's inputs: one step of delay)",
            _ => "Gauss-Seidel (plant, then controller: no delay)",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_of_known_instants() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339(1_798_405_387), "2026-12-27T21:03:07Z");
        assert_eq!(rfc3339(4_107_542_399), "2100-02-28T23:59:59Z");
    }
}
