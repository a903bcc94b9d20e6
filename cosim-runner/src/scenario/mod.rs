//! Scenarios: what one co-simulation run does (FMUs, parameters, wiring, time grid, coupling,
//! recorded variables, verifier settings), read from JSON (format in `SCENARIOS.md`) or taken
//! from the built-in matrix of [`builtin`].

pub mod builtin;
pub(crate) mod locate;

use std::collections::BTreeMap;
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Default plant archive, relative to the current directory.
pub const DEFAULT_PLANT_FMU: &str = "dist/FlexibleLink.fmu";
/// Default controller archive, relative to the current directory.
pub const DEFAULT_CONTROLLER_FMU: &str = "dist/FuzzyTSMC.fmu";

/// Errors of reading a scenario file; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario file could not be read (or is not UTF-8).
    #[error("{}: cannot read: {source}", file.display())]
    Read {
        /// The scenario file that could not be read.
        file: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The text is not JSON, or not the JSON of a scenario (an unknown key, a value of the
    /// wrong type).
    #[error("{}:{line}:{column}: {path}{message}", file.display(), path = at_path(.path))]
    Parse {
        /// The scenario file (or the name given to the JSON text).
        file: PathBuf,
        /// The line of the fault (one-based).
        line: usize,
        /// The column of the fault (one-based).
        column: usize,
        /// Key path of the value at fault (`checks.tolerances.decrease`), when known.
        path: Option<String>,
        /// serde_json's message without its location.
        message: String,
    },
    /// The scenario parses but fails its checks (time grid, name, step rejection).
    #[error("{}: {field}: {reason}", file.display())]
    Invalid {
        /// The scenario file (or the name given to the JSON text).
        file: PathBuf,
        /// The scenario field at fault, for example `step`.
        field: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
}

fn at_path(path: &Option<String>) -> String {
    path.as_ref()
        .map(|p| format!("at key \"{p}\": "))
        .unwrap_or_default()
}

/// How the two FMUs are coupled at each communication point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Step the plant, pass its outputs to the controller, step the controller, pass `u` back:
    /// no delay.
    #[default]
    GaussSeidel,
    /// Step both with the inputs of the previous communication point: one step of delay.
    Jacobi,
}

impl fmt::Display for Coupling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::GaussSeidel => "gauss-seidel",
            Self::Jacobi => "jacobi",
        })
    }
}

/// A parameter value as written in JSON: a number (Real or Integer variables) or a Boolean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParameterValue {
    /// `true` or `false`, for a Boolean variable.
    Bool(bool),
    /// A JSON number, for a Real or Integer variable, in the variable's unit.
    Number(f64),
}

struct ParameterValueVisitor;

impl serde::de::Visitor<'_> for ParameterValueVisitor {
    type Value = ParameterValue;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number or true/false")
    }

    fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
        Ok(ParameterValue::Bool(v))
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Ok(ParameterValue::Number(v))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
        // JSON integers beyond 2^53 round, as any JSON number does.
        Ok(ParameterValue::Number(v as f64))
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Ok(ParameterValue::Number(v as f64))
    }
}

impl<'de> Deserialize<'de> for ParameterValue {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(ParameterValueVisitor)
    }
}

impl fmt::Display for ParameterValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Bool(b) => write!(f, "{b}"),
            Self::Number(x) => write!(f, "{x}"),
        }
    }
}

/// One FMU of the scenario and the parameters set on it before initialization.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Component {
    /// Path of the `.fmu`; the built-in default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fmu: Option<PathBuf>,
    /// Parameter name -> value; names are checked against the model description.
    #[serde(default)]
    pub parameters: BTreeMap<String, ParameterValue>,
}

/// Numerical tolerances of the verifier's checks.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Tolerance of the Lyapunov decrease check; the verifier's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decrease: Option<f64>,
    /// Tolerance of the finite-time rate check; the verifier's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
}

/// The verifier's tolerances and which checks are expected to hold.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checks {
    /// The checks' numerical tolerances.
    #[serde(default)]
    pub tolerances: Tolerances,
    /// Check name -> expected to hold; checks not named keep the verifier's default.
    #[serde(default)]
    pub expectations: BTreeMap<String, bool>,
}

/// Optional step rejection: restore both FMUs and retry a failed step with halved steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRejection {
    /// How often a step may be halved before the run stops.
    pub max_halvings: u32,
}

/// One co-simulation run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The name runs, reports and errors go by; must not be empty.
    pub name: String,
    /// What the scenario does, in a sentence or two.
    #[serde(default)]
    pub description: String,
    /// The claim of the paper this scenario reproduces or tests.
    #[serde(default)]
    pub paper_claim: String,
    /// The plant FMU and its parameters.
    #[serde(default)]
    pub plant: Component,
    /// The controller FMU and its parameters.
    #[serde(default)]
    pub controller: Component,
    /// `[from, to]` pairs such as `["plant.theta", "controller.theta"]`; the standard wiring
    /// of [`standard_connections`] when absent.
    #[serde(default = "standard_connections")]
    pub connections: Vec<[String; 2]>,
    /// Start time \[s\] (0 when absent).
    #[serde(default)]
    pub start: f64,
    /// Stop time \[s\] ([`default_stop`] when absent).
    #[serde(default = "default_stop")]
    pub stop: f64,
    /// Communication step size \[s\] ([`default_step`] when absent); `stop - start` must be a
    /// whole number of steps.
    #[serde(default = "default_step")]
    pub step: f64,
    /// How the FMUs exchange values at each communication point.
    #[serde(default)]
    pub coupling: Coupling,
    /// Variables recorded in addition to the connected ones and to [`default_record`]
    /// (`"controller.s"`), after them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub record: Vec<String>,
    /// The verifier's tolerances and expectations.
    #[serde(default)]
    pub checks: Checks,
    /// Time \[s\] after which the verifier's sliding-phase checks apply; its default when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle_time: Option<f64>,
    /// Off when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_rejection: Option<StepRejection>,
    /// The run is expected to stop early because the loop diverges (the plant discards a step);
    /// `verify` then reports the divergence as the finding instead of failing.
    #[serde(default)]
    pub expect_divergence: bool,
    /// Record one row of results every `output_interval` seconds (a whole number of steps)
    /// instead of at every communication point; the checks still see every point. Absent:
    /// every point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_interval: Option<f64>,
}

/// Every how many communication steps of `step` a row is recorded for `output_interval`
/// (seconds; every step when absent): the interval must be finite, at least one step and a
/// whole number of steps, else the field `output_interval` and why.
pub fn record_every(
    step: f64,
    output_interval: Option<f64>,
) -> Result<u64, (&'static str, String)> {
    let Some(interval) = output_interval else {
        return Ok(1);
    };
    let steps = interval / step;
    let rounded = steps.round();
    if !(interval.is_finite() && rounded >= 1.0 && (steps - rounded).abs() <= 1e-6 * rounded) {
        return Err((
            "output_interval",
            format!(
                "{} must be finite and a whole number (>= 1) of steps of {}",
                shown(interval),
                shown(step)
            ),
        ));
    }
    // A finite whole number >= 1 below the step count's bound of 1e9 is exact.
    Ok(rounded.min(1e9) as u64)
}

/// `x` as the messages show a number: as Rust's `{}` writes it (`0.0001`, `-1`, `NaN`), or in
/// exponent form (`1e300`, `1e-300`) below 1e-6 and from 1e16 on, where `{}` writes every
/// digit (301 of them for 1e300).
pub fn shown(x: f64) -> String {
    let magnitude = x.abs();
    if x.is_finite() && magnitude != 0.0 && !(1e-6..1e16).contains(&magnitude) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks a time grid: `start`, `stop` finite, `step > 0`, `(stop - start) / step` a whole
/// number of steps. Returns the number of steps, or the field at fault and why.
pub fn check_time_grid(start: f64, stop: f64, step: f64) -> Result<u64, (&'static str, String)> {
    if !start.is_finite() {
        return Err(("start", format!("{} is not finite", shown(start))));
    }
    if !(stop.is_finite() && stop > start) {
        return Err((
            "stop",
            format!(
                "{} must be finite and after start = {}",
                shown(stop),
                shown(start)
            ),
        ));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(("step", format!("{} must be finite and > 0", shown(step))));
    }
    step_count(start, stop, step)
}

/// The number of communication steps of `step` from `start` to `stop`.
pub fn step_count(start: f64, stop: f64, step: f64) -> Result<u64, (&'static str, String)> {
    let steps = (stop - start) / step;
    let rounded = steps.round();
    if (steps - rounded).abs() > 1e-6 * rounded.max(1.0) || rounded < 1.0 {
        return Err((
            "step",
            format!(
                "stop - start = {} is not a whole number of steps of {}",
                shown(stop - start),
                shown(step)
            ),
        ));
    }
    if rounded > 1e9 {
        return Err(("step", format!("{} steps are too many", shown(rounded))));
    }
    // A whole number in 1..=1e9: the conversion is exact.
    Ok(rounded as u64)
}

/// The default stop time \[s\].
pub fn default_stop() -> f64 {
    10.0
}

/// The default communication step \[s\].
pub fn default_step() -> f64 {
    1e-4
}

/// Signals exchanged in the standard wiring: plant outputs into controller inputs, then `u`.
pub const MEASURED: [&str; 11] = [
    "theta",
    "theta_dot",
    "q[1]",
    "q[2]",
    "q[3]",
    "q[4]",
    "q_dot[1]",
    "q_dot[2]",
    "q_dot[3]",
    "q_dot[4]",
    "w_tip",
];

/// Every measured signal from the plant to the controller, and `u` back.
pub fn standard_connections() -> Vec<[String; 2]> {
    MEASURED
        .iter()
        .map(|name| [format!("plant.{name}"), format!("controller.{name}")])
        .chain(std::iter::once([
            "controller.u".to_string(),
            "plant.u".to_string(),
        ]))
        .collect()
}

/// Recorded besides the connections, before a scenario's own `record`.
pub fn default_record() -> Vec<String> {
    [
        "controller.theta_d",
        "controller.e",
        "controller.s",
        "controller.V",
        "controller.p",
        "controller.r",
        "plant.tau_d_total",
        "plant.energy",
        "controller.theta_d_dot",
        "controller.band",
    ]
    .iter()
    .map(ToString::to_string)
    .collect()
}

impl Scenario {
    /// A scenario with every default (the standard wiring, 0..10 s at 1e-4 s, Gauss-Seidel).
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            description: String::new(),
            paper_claim: String::new(),
            plant: Component::default(),
            controller: Component::default(),
            connections: standard_connections(),
            start: 0.0,
            stop: default_stop(),
            step: default_step(),
            coupling: Coupling::default(),
            record: Vec::new(),
            checks: Checks::default(),
            settle_time: None,
            step_rejection: None,
            expect_divergence: false,
            output_interval: None,
        }
    }

    /// Reads and checks a scenario file.
    pub fn from_file(file: &Path) -> Result<Self, ScenarioError> {
        let text = fs::read_to_string(file).map_err(|source| ScenarioError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, file)
    }

    /// Parses and checks a scenario; `file` names the source in errors.
    pub fn from_json(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let scenario: Self = serde_json::from_str(text).map_err(|e| {
            let (line, column) = (e.line(), e.column());
            ScenarioError::Parse {
                file: file.to_path_buf(),
                line,
                column,
                path: locate::key_path(text, line, column),
                message: strip_location(&e.to_string()),
            }
        })?;
        scenario
            .validate()
            .map_err(|(field, reason)| ScenarioError::Invalid {
                file: file.to_path_buf(),
                field,
                reason,
            })?;
        Ok(scenario)
    }

    /// Checks the time grid: `start`, `stop` finite, `step > 0`, `(stop - start) / step` a
    /// whole number of steps. Returns the field at fault and why.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if self.name.trim().is_empty() {
            return Err(("name", "must not be empty".into()));
        }
        check_time_grid(self.start, self.stop, self.step)?;
        self.record_every()?;
        if let Some(rejection) = self.step_rejection {
            if rejection.max_halvings > 30 {
                return Err((
                    "step_rejection.max_halvings",
                    format!("{} is more than 30", rejection.max_halvings),
                ));
            }
        }
        Ok(())
    }

    /// The number of communication steps from `start` to `stop`.
    pub fn step_count(&self) -> Result<u64, (&'static str, String)> {
        step_count(self.start, self.stop, self.step)
    }

    /// Every how many communication steps a row is recorded ([`Scenario::output_interval`]):
    /// 1 when absent; the interval must be finite, at least one step and a whole number of
    /// steps.
    pub fn record_every(&self) -> Result<u64, (&'static str, String)> {
        record_every(self.step, self.output_interval)
    }

    /// The plant archive: the scenario's, else the default.
    pub fn plant_fmu(&self) -> PathBuf {
        self.plant
            .fmu
            .clone()
            .unwrap_or_else(|| PathBuf::from(DEFAULT_PLANT_FMU))
    }

    /// The controller archive: the scenario's, else the default.
    pub fn controller_fmu(&self) -> PathBuf {
        self.controller
            .fmu
            .clone()
            .unwrap_or_else(|| PathBuf::from(DEFAULT_CONTROLLER_FMU))
    }
}

/// serde_json appends " at line L column C"; the error names the place itself.
fn strip_location(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_json(text, Path::new("s.json"))
    }

    #[test]
    fn numbers_in_messages_are_short_at_any_magnitude() {
        let shown: Vec<String> = [1e-4, -1.0, 0.0, 0.00015, 1e-300, 1e300, 3e16, f64::NAN]
            .into_iter()
            .map(super::shown)
            .collect();
        assert_eq!(
            shown,
            ["0.0001", "-1", "0", "0.00015", "1e-300", "1e300", "3e16", "NaN"]
        );
        let (field, reason) = check_time_grid(0.0, 0.01, 1e-300).unwrap_err();
        assert_eq!(
            (field, reason.as_str()),
            ("step", "1e298 steps are too many")
        );
    }

    #[test]
    fn defaults_fill_a_minimal_scenario() {
        let s = parse(r#"{"name": "x"}"#).unwrap();
        assert_eq!(s, Scenario::new("x"));
        assert_eq!(s.step_count().unwrap(), 100_000);
    }

    #[test]
    fn unknown_key_is_named() {
        let e = parse("{\"name\": \"x\",\n \"checks\": {\"tolerance\": {}}}")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.json:2:"), "{e}");
        assert!(e.contains("unknown field `tolerance`"), "{e}");
    }

    #[test]
    fn wrong_value_names_the_key_path() {
        let text = "{\"name\": \"x\",\n \"checks\": {\"tolerances\": {\"decrease\": \"big\"}}}";
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains("at key \"checks.tolerances.decrease\""), "{e}");
        let text = "{\"name\": \"x\", \"plant\": {\"parameters\": {\"L\": \"long\"}}}";
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains("at key \"plant.parameters.L\""), "{e}");
    }

    #[test]
    fn example_files_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let mut count = 0;
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "json") {
                Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
                count += 1;
            }
        }
        assert!(count >= 3, "example scenarios in {}", dir.display());
        let written = Scenario::from_file(&dir.join("bump-disturbance-fuzzy.json")).unwrap();
        let builtin = builtin::find(builtin::DEFAULT_SCENARIO).unwrap();
        assert_eq!(written.connections, builtin.connections);
        assert_eq!(written.plant.parameters, builtin.plant.parameters);
        assert_eq!(written.controller.parameters, builtin.controller.parameters);
    }

    #[test]
    fn time_grid_is_checked() {
        let e = parse(r#"{"name": "x", "stop": 1.00005, "step": 1e-3}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("step: stop - start"), "{e}");
        let e = parse(r#"{"name": "x", "step": -1}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("step: -1 must be"), "{e}");
    }
}
