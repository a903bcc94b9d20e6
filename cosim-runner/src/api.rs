//! Entry points shared by the CLI and other front ends (the Python package `flexlink_cosim`):
//! where a scenario comes from, the overrides applied to it (`--plant`, `--controller`,
//! `--stop`, `--set`), the checks of a sweep's variations and its runs one at a time, the
//! one-line summary of a run, and the setup of a stability analysis. The CLI calls these, so a front end that does too gets the
//! same scenarios, the same rows and the same one-line messages.

use std::path::{Path, PathBuf};

use crate::master::{run_on, FmuPair, RunOptions, RunOutput};
use crate::native::NativeSetup;
use crate::scenario::{
    builtin, ParameterValue, Scenario, ScenarioError, DEFAULT_CONTROLLER_FMU, DEFAULT_PLANT_FMU,
};
use crate::stability::setup::native_setup;
use crate::sweep::{SummaryRow, Variation};

/// Where a scenario comes from.
#[derive(Debug, Clone, Copy)]
pub enum ScenarioSource<'a> {
    /// A built-in scenario by name; the default scenario for `None`.
    Builtin(Option<&'a str>),
    /// A JSON scenario file (format: SCENARIOS.md).
    File(&'a Path),
    /// JSON scenario text; `origin` names it in errors as a file would be named.
    Json {
        /// The scenario as JSON.
        text: &'a str,
        /// The name errors give the text, as if it were a file.
        origin: &'a Path,
    },
}

/// Why a scenario could not be had or prepared; displays as the CLI's one-line message
/// (without the program name).
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// No built-in scenario has the name asked for; holds that name.
    #[error("scenario \"{0}\": no such built-in scenario (see `cosim-runner list`)")]
    UnknownScenario(String),
    /// The scenario file or JSON text could not be read or parsed.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario, with its overrides applied, fails its checks (time grid, name, step
    /// rejection).
    #[error("scenario \"{scenario}\": {field}: {reason}")]
    Invalid {
        /// The scenario's name.
        scenario: String,
        /// The scenario field at fault, for example `stop`.
        field: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// The scenario's parameters do not make a native loop for the stability analysis.
    #[error("scenario \"{scenario}\": {reason}")]
    Setup {
        /// The scenario's name.
        scenario: String,
        /// Which parameter does not fit the native loop, and why.
        reason: String,
    },
    /// A `--set` assignment is not `plant.NAME=VALUE` or `controller.NAME=VALUE` with a
    /// number, `true` or `false`.
    #[error("--set {assignment}: {reason}")]
    Set {
        /// The assignment as given on the command line.
        assignment: String,
        /// What is wrong with it, for example `no variable name`.
        reason: &'static str,
    },
    /// The scenario relies on a default FMU (`dist/FlexibleLink.fmu` or `dist/FuzzyTSMC.fmu`)
    /// that has not been built; holds its path.
    #[error(
        "{}: no such file: build the FMUs with `make fmus` in the repository, or pass --plant \
         and --controller",
        .0.display()
    )]
    MissingDefaultFmu(PathBuf),
    /// A variation of a sweep that cannot run, refused before any run.
    #[error("sweep: run {index}: {reason}")]
    Variation {
        /// The run's index in the sweep (zero-based).
        index: usize,
        /// Why it cannot run.
        reason: String,
    },
    /// A variation of a sweep whose plant is not a valid arm, refused before any run.
    #[error("sweep: run {index} ({variation:?}): plant {reason}")]
    Plant {
        /// The run's index in the sweep (zero-based).
        index: usize,
        /// The variation of that run.
        variation: Variation,
        /// Which plant parameter is out of range, and why.
        reason: String,
    },
}

/// The scenario of `source`.
pub fn load_scenario(source: ScenarioSource<'_>) -> Result<Scenario, ApiError> {
    match source {
        ScenarioSource::File(file) => Ok(Scenario::from_file(file)?),
        ScenarioSource::Json { text, origin } => Ok(Scenario::from_json(text, origin)?),
        ScenarioSource::Builtin(name) => {
            let name = name.unwrap_or(builtin::DEFAULT_SCENARIO);
            builtin::find(name).ok_or_else(|| ApiError::UnknownScenario(name.to_string()))
        }
    }
}

/// What a run may change in its scenario (the CLI's `--plant`, `--controller`, `--stop`).
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct Overrides {
    /// Plant FMU (default: the scenario's, else dist/FlexibleLink.fmu).
    #[arg(long, value_name = "F")]
    pub plant: Option<PathBuf>,
    /// Controller FMU (default: the scenario's, else dist/FuzzyTSMC.fmu).
    #[arg(long, value_name = "F")]
    pub controller: Option<PathBuf>,
    /// Stop time in seconds instead of the scenario's.
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub stop: Option<f64>,
    /// Set a parameter's start value, `plant.NAME=VALUE` or `controller.NAME=VALUE` (a number,
    /// true or false); repeatable, applied after the scenario's own parameters.
    #[arg(
        long = "set",
        value_name = "SIDE.NAME=VALUE",
        allow_hyphen_values = true
    )]
    pub set: Vec<String>,
}

/// `plant.NAME=VALUE` or `controller.NAME=VALUE` into the scenario's parameters.
pub fn set_parameter(scenario: &mut Scenario, assignment: &str) -> Result<(), ApiError> {
    let bad = |reason| ApiError::Set {
        assignment: assignment.to_string(),
        reason,
    };
    let (target, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected SIDE.NAME=VALUE"))?;
    let (side, name) = target
        .split_once('.')
        .ok_or_else(|| bad("the name must start with plant. or controller."))?;
    let parameters = match side {
        "plant" => &mut scenario.plant.parameters,
        "controller" => &mut scenario.controller.parameters,
        _ => return Err(bad("the name must start with plant. or controller.")),
    };
    if name.is_empty() {
        return Err(bad("no variable name"));
    }
    let value = match value.trim() {
        "true" => ParameterValue::Bool(true),
        "false" => ParameterValue::Bool(false),
        number => {
            let value: f64 = number
                .parse()
                .map_err(|_| bad("the value is not a number, true or false"))?;
            // `nan`, `inf` and `1e999` parse, but no FMU variable takes them (and a scenario
            // file cannot hold them): refused here, before any FMU is opened.
            if !value.is_finite() {
                return Err(bad("the value is not a finite number"));
            }
            ParameterValue::Number(value)
        }
    };
    parameters.insert(name.to_string(), value);
    Ok(())
}

/// Applies `overrides` to `scenario`, checks the result's time grid, and that the default
/// FMUs exist where the scenario relies on them (with how to build them).
pub fn apply_overrides(scenario: &mut Scenario, overrides: &Overrides) -> Result<(), ApiError> {
    if let Some(plant) = &overrides.plant {
        scenario.plant.fmu = Some(plant.clone());
    }
    if let Some(controller) = &overrides.controller {
        scenario.controller.fmu = Some(controller.clone());
    }
    if let Some(stop) = overrides.stop {
        scenario.stop = stop;
    }
    for assignment in &overrides.set {
        set_parameter(scenario, assignment)?;
    }
    validate(scenario)?;
    for file in [scenario.plant_fmu(), scenario.controller_fmu()] {
        let default = [DEFAULT_PLANT_FMU, DEFAULT_CONTROLLER_FMU]
            .iter()
            .any(|d| file == Path::new(d));
        if default && !file.exists() {
            return Err(ApiError::MissingDefaultFmu(file));
        }
    }
    Ok(())
}

/// The scenario's time grid, or the field at fault.
fn validate(scenario: &Scenario) -> Result<(), ApiError> {
    scenario
        .validate()
        .map_err(|(field, reason)| ApiError::Invalid {
            scenario: scenario.name.clone(),
            field,
            reason,
        })
}

/// Refuses, before anything runs, a variation whose plant is not a valid arm (the plant FMU
/// would refuse it only at initialization, one run at a time).
pub fn check_variations(base: &Scenario, variations: &[Variation]) -> Result<(), ApiError> {
    for (index, variation) in variations.iter().enumerate() {
        let scenario = variation.apply(base, index);
        let refuse = |reason: String| ApiError::Variation { index, reason };
        let setup = native_setup(&scenario).map_err(|e| refuse(e.to_string()))?;
        setup.arm.validate().map_err(|e| ApiError::Plant {
            index,
            variation: *variation,
            reason: e.to_string(),
        })?;
        if !variation.d0.is_finite() {
            return Err(refuse(format!("d0 = {} is not finite", variation.d0)));
        }
    }
    Ok(())
}

/// The native loop that `cosim-runner stability` linearises for `scenario`, its time grid
/// checked first.
pub fn stability_setup(scenario: &Scenario) -> Result<NativeSetup, ApiError> {
    validate(scenario)?;
    native_setup(scenario).map_err(|e| ApiError::Setup {
        scenario: scenario.name.clone(),
        reason: e.to_string(),
    })
}

/// One run of a sweep on archives opened before: `variation` applied to `base` as run `index`,
/// without recorded rows. A run that fails becomes a row carrying its error.
pub fn sweep_row(
    pair: &FmuPair,
    base: &Scenario,
    index: usize,
    variation: &Variation,
) -> SummaryRow {
    let scenario = variation.apply(base, index);
    let options = RunOptions { record_rows: false };
    match run_on(pair, &scenario, options, &mut |_, _| {}) {
        Ok(output) => SummaryRow::of_run(index, variation, &output),
        Err(error) => SummaryRow::of_failure(index, variation, error.to_string()),
    }
}

/// The line the CLI prints after a run: steps and time, checks held, unexpected failures, and
/// the tracking (n/a for a run that ends before the settle time) and reaching figures.
pub fn summary_line(output: &RunOutput) -> String {
    let checks = &output.verification.checks;
    let held = checks.iter().filter(|c| c.held).count();
    let not_applicable = output.verification.not_applicable().len();
    let figure = |name: &str| {
        output
            .verification
            .figures
            .get(name)
            .map_or_else(|| "-".to_string(), |x| format!("{x:.4e}"))
    };
    let settings = &output.verification.settings;
    let duration = output.verification.figures.get("duration").copied();
    let after_settle = if duration.is_some_and(|d| d >= settings.settle_time) {
        format!("{} rad", figure("max_abs_e_after_settle"))
    } else {
        format!(
            "n/a (the run ends before the settle time {} s)",
            settings.settle_time
        )
    };
    format!(
        "{} steps in {:.4} s, {held}/{} checks held{}, {} unexpected; max |e| after settle {}, \
         reaching time {} s (bound {} s)",
        output.steps,
        output.elapsed.as_secs_f64(),
        checks.len() - not_applicable,
        if not_applicable > 0 {
            format!(" ({not_applicable} not applicable)")
        } else {
            String::new()
        },
        output.verification.unexpected_failures().len(),
        after_settle,
        figure("reaching_time"),
        figure("reaching_time_bound")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_builtin_is_named() {
        let error = load_scenario(ScenarioSource::Builtin(Some("nope"))).unwrap_err();
        assert_eq!(
            error.to_string(),
            "scenario \"nope\": no such built-in scenario (see `cosim-runner list`)"
        );
    }

    #[test]
    fn overrides_are_applied_and_checked() {
        let mut s = load_scenario(ScenarioSource::Builtin(None)).unwrap();
        let overrides = Overrides {
            plant: Some("p.fmu".into()),
            controller: Some("c.fmu".into()),
            stop: Some(1.0),
            set: vec!["plant.m_p=0.01".into()],
        };
        apply_overrides(&mut s, &overrides).unwrap();
        assert_eq!(s.stop, 1.0);
        assert_eq!(s.plant_fmu(), PathBuf::from("p.fmu"));
        assert_eq!(s.plant.parameters["m_p"], ParameterValue::Number(0.01));
        let bad = Overrides {
            stop: Some(-1.0),
            ..Overrides::default()
        };
        let error = apply_overrides(&mut s, &bad).unwrap_err().to_string();
        assert!(
            error.starts_with("scenario \"bump-disturbance-fuzzy\": stop: "),
            "{error}"
        );
    }

    #[test]
    fn json_text_is_named_by_its_origin() {
        let source = ScenarioSource::Json {
            text: r#"{"name": "x", "step": -1}"#,
            origin: Path::new("<dict>"),
        };
        let error = load_scenario(source).unwrap_err().to_string();
        assert_eq!(error, "<dict>: step: -1 must be finite and > 0");
    }

    #[test]
    fn a_bad_assignment_is_named() {
        let mut s = load_scenario(ScenarioSource::Builtin(None)).unwrap();
        let error = set_parameter(&mut s, "motor.x=1").unwrap_err().to_string();
        assert_eq!(
            error,
            "--set motor.x=1: the name must start with plant. or controller."
        );
    }
}
