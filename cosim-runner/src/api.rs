//! Entry points shared by the CLI and other front ends (the Python package `flexlink_cosim`):
//! where a scenario comes from, the overrides applied to it, a sweep's runs one at a time, the
//! one-line summary of a run, and the setup of a stability analysis. The CLI calls these, so a front end that does too gets the
//! same scenarios, the same rows and the same one-line messages.

use std::path::{Path, PathBuf};

use crate::master::{run_on, FmuPair, RunOptions, RunOutput};
use crate::scenario::{builtin, Scenario, ScenarioError};
use crate::stability::setup::native_setup;
use crate::sweep::native::NativeSetup;
use crate::sweep::{SummaryRow, Variation};

/// Where a scenario comes from.
#[derive(Debug, Clone, Copy)]
pub enum ScenarioSource<'a> {
    /// A built-in scenario by name; the default scenario for `None`.
    Builtin(Option<&'a str>),
    /// A JSON scenario file (format: SCENARIOS.md).
    File(&'a Path),
    /// JSON scenario text; `origin` names it in errors as a file would be named.
    Json { text: &'a str, origin: &'a Path },
}

/// Why a scenario could not be had or prepared; displays as the CLI's one-line message
/// (without the program name).
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    #[error("scenario \"{0}\": no such built-in scenario (see `cosim-runner list`)")]
    UnknownScenario(String),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("scenario \"{scenario}\": {field}: {reason}")]
    Invalid {
        scenario: String,
        field: &'static str,
        reason: String,
    },
    /// The scenario's parameters do not make a native loop for the stability analysis.
    #[error("scenario \"{scenario}\": {reason}")]
    Setup { scenario: String, reason: String },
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
    #[arg(long, value_name = "T")]
    pub stop: Option<f64>,
}

/// Applies `overrides` to `scenario` and checks the result's time grid.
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
    scenario
        .validate()
        .map_err(|(field, reason)| ApiError::Invalid {
            scenario: scenario.name.clone(),
            field,
            reason,
        })
}

/// The native loop that `cosim-runner stability` linearises for `scenario`, its time grid
/// checked first.
pub fn stability_setup(scenario: &Scenario) -> Result<NativeSetup, ApiError> {
    scenario
        .validate()
        .map_err(|(field, reason)| ApiError::Invalid {
            scenario: scenario.name.clone(),
            field,
            reason,
        })?;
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
/// the tracking and reaching figures.
pub fn summary_line(output: &RunOutput) -> String {
    let checks = &output.verification.checks;
    let held = checks.iter().filter(|c| c.held).count();
    let figure = |name: &str| {
        output
            .verification
            .figures
            .get(name)
            .map_or_else(|| "-".to_string(), |x| format!("{x:.4e}"))
    };
    format!(
        "{} steps in {:.4} s, {held}/{} checks held, {} unexpected; max |e| after settle {} rad, \
         reaching time {} s (bound {} s)",
        output.steps,
        output.elapsed.as_secs_f64(),
        checks.len(),
        output.verification.unexpected_failures().len(),
        figure("max_abs_e_after_settle"),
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
            controller: None,
            stop: Some(1.0),
        };
        apply_overrides(&mut s, &overrides).unwrap();
        assert_eq!(s.stop, 1.0);
        assert_eq!(s.plant_fmu(), PathBuf::from("p.fmu"));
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
}
