//! General systems: any number of FMI 2.0 Co-Simulation FMUs, any wiring between their Real,
//! Integer and Boolean variables, stepped Gauss-Seidel in a given or derived order or Jacobi
//! (format and algorithm in docs/systems.md).
//!
//! - [`System`]: the description, read from JSON (a file with an `"instances"` key) or from an
//!   SSP archive ([`crate::ssp`]); [`System::try_from_scenario`] and [`System::as_scenario`]
//!   convert to and from the two-FMU plant/controller form of [`crate::scenario::Scenario`],
//!   which stays the default and runs on [`crate::master`].
//! - [`wiring`]: every connection, parameter and recorded variable checked against the model
//!   descriptions before anything runs, and the step order.
//! - [`mod@run`]: the master loop, and the plant-side checks when a controller drives
//!   `FlexibleLink` ([`checks`]).

pub mod checks;
pub mod error;
pub mod output;
pub mod run;
pub mod wiring;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::scenario::{
    self, check_time_grid, default_step, default_stop, record_every, Checks, Component, Coupling,
    ParameterValue, Scenario, ScenarioError,
};

pub use error::SystemError;
pub use output::{finish_system_run, write_system_run};
pub use run::{open_instances, run_system, run_system_into, run_system_on, SystemOutput};

/// One FMU instance of a system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    /// The instance name: the prefix of its variables in connections (`name.variable`); no
    /// `.` in it.
    pub name: String,
    /// Path of the `.fmu` (relative to the current directory).
    pub fmu: PathBuf,
    /// Parameter (or input start) name -> value, set before initialization.
    #[serde(default)]
    pub parameters: BTreeMap<String, ParameterValue>,
}

/// A reference trajectory declared by the system, for plant-side checks of a controller that
/// has no `theta_d` output: `theta_d(t) = from + (to - from) S5((t - start) / duration)` \[rad\]
/// with the quintic `S5` of docs/model.md, section 'Notation' (a step at `start` when
/// `duration` is 0), and its derivative `theta_d_dot` \[rad/s\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Angle before `start` \[rad\].
    #[serde(default)]
    pub from: f64,
    /// Angle after `start + duration` \[rad\].
    pub to: f64,
    /// When the move starts \[s\].
    #[serde(default)]
    pub start: f64,
    /// How long the move lasts \[s\] (0: a step).
    #[serde(default)]
    pub duration: f64,
}

impl ReferenceSpec {
    /// `(theta_d, theta_d_dot)` at `t`.
    pub fn sample(&self, t: f64) -> (f64, f64) {
        let span = self.to - self.from;
        if self.duration > 0.0 {
            let (s, ds, _) =
                tsmc_control::trajectory::smoothstep5((t - self.start) / self.duration);
            (self.from + span * s, span * ds / self.duration)
        } else if t >= self.start {
            (self.to, 0.0)
        } else {
            (self.from, 0.0)
        }
    }
}

/// Bounds of the plant-side checks; a bound check without its bound is not applicable.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// `tracking_tolerance` of `tracking_bounded` \[rad\]; the verifier's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking: Option<f64>,
    /// `torque_bounded`: `max |u|` \[N m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
    /// `deflection_bounded`: `max |w_tip|` \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deflection: Option<f64>,
}

/// A general co-simulation system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct System {
    /// The name runs, reports and errors go by.
    pub name: String,
    /// What the system does, in a sentence or two.
    #[serde(default)]
    pub description: String,
    /// The FMU instances, at least one.
    pub instances: Vec<InstanceSpec>,
    /// `[from, to]` pairs `"instance.output"` -> `"instance.input"` of the same type (Real,
    /// Integer or Boolean); inputs not connected keep their start values.
    #[serde(default)]
    pub connections: Vec<[String; 2]>,
    /// The Gauss-Seidel step order (every instance once); derived from the connections and
    /// the model descriptions' output dependencies when absent ([`wiring::step_order`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<Vec<String>>,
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
    /// Gauss-Seidel (in [`System::order`]) or Jacobi.
    #[serde(default)]
    pub coupling: Coupling,
    /// Record one row every `output_interval` seconds (a whole number of steps) and at the last
    /// point instead of at every communication point; the checks still see every point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_interval: Option<f64>,
    /// Variables recorded (`"instance.variable"`) after every instance's outputs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub record: Vec<String>,
    /// The reference of the plant-side checks when the controller has no `theta_d` output.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSpec>,
    /// Bounds of `torque_bounded` and `deflection_bounded`.
    #[serde(default)]
    pub bounds: Bounds,
    /// Tolerances and expectations of the checks, as in a scenario.
    #[serde(default)]
    pub checks: Checks,
    /// Time \[s\] after which the sliding-phase and tracking checks apply; the verifier's
    /// default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle_time: Option<f64>,
}

/// Whether a JSON document describes a general system (it has an `"instances"` key) rather
/// than a two-FMU scenario.
pub fn is_system_json(text: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .and_then(|v| v.as_object().map(|o| o.contains_key("instances")))
        .unwrap_or(false)
}

/// The instance name of an endpoint `"instance.variable"` and the variable (which may contain
/// dots itself), or `None` when either is empty.
pub fn split_endpoint(endpoint: &str) -> Option<(&str, &str)> {
    let (instance, variable) = endpoint.split_once('.')?;
    (!instance.is_empty() && !variable.is_empty()).then_some((instance, variable))
}

impl System {
    /// Reads and checks a system file.
    pub fn from_file(file: &Path) -> Result<Self, ScenarioError> {
        let text = fs::read_to_string(file).map_err(|source| ScenarioError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, file)
    }

    /// Parses and checks a system; `file` names the source in errors.
    pub fn from_json(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let system: Self = serde_json::from_str(text).map_err(|e| {
            let (line, column) = (e.line(), e.column());
            let message = e.to_string();
            let message = match message.rfind(" at line ") {
                Some(i) => message[..i].to_string(),
                None => message,
            };
            ScenarioError::Parse {
                file: file.to_path_buf(),
                line,
                column,
                path: scenario::locate::key_path(text, line, column),
                message,
            }
        })?;
        system
            .validate()
            .map_err(|(field, reason)| ScenarioError::Invalid {
                file: file.to_path_buf(),
                field,
                reason,
            })?;
        Ok(system)
    }

    /// Checks what can be checked without the FMUs: a name, at least one instance, unique
    /// instance names without dots, the time grid, and an order naming every instance once.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if self.name.trim().is_empty() {
            return Err(("name", "must not be empty".into()));
        }
        if self.instances.is_empty() {
            return Err(("instances", "must name at least one FMU instance".into()));
        }
        let mut names = std::collections::BTreeSet::new();
        for instance in &self.instances {
            if instance.name.is_empty() || instance.name.contains('.') {
                return Err((
                    "instances",
                    format!(
                        "instance name \"{}\" must be non-empty and without '.'",
                        instance.name
                    ),
                ));
            }
            if !names.insert(instance.name.as_str()) {
                return Err((
                    "instances",
                    format!("instance name \"{}\" appears twice", instance.name),
                ));
            }
        }
        check_time_grid(self.start, self.stop, self.step)?;
        self.record_every()?;
        if let Some(order) = &self.order {
            let mut seen = std::collections::BTreeSet::new();
            for name in order {
                if !names.contains(name.as_str()) {
                    return Err(("order", format!("\"{name}\" is not an instance")));
                }
                if !seen.insert(name.as_str()) {
                    return Err(("order", format!("\"{name}\" appears twice")));
                }
            }
            if let Some(missing) = names.iter().find(|n| !seen.contains(*n)) {
                return Err(("order", format!("instance \"{missing}\" is missing")));
            }
        }
        Ok(())
    }

    /// Every how many communication steps a row is recorded ([`System::output_interval`]).
    pub fn record_every(&self) -> Result<u64, (&'static str, String)> {
        record_every(self.step, self.output_interval)
    }

    /// The two-FMU scenario as a system (instances `plant` and `controller`), refused with
    /// the field at fault when the scenario uses what a system does not carry (step rejection,
    /// an expected divergence).
    pub fn try_from_scenario(scenario: &Scenario) -> Result<Self, SystemError> {
        let refuse = |field: &'static str| SystemError::Invalid {
            system: scenario.name.clone(),
            field,
            reason: "a general system (and SSP export) does not carry it".into(),
        };
        if scenario.step_rejection.is_some() {
            return Err(refuse("step_rejection"));
        }
        if scenario.expect_divergence {
            return Err(refuse("expect_divergence"));
        }
        Ok(Self::from_scenario(scenario))
    }

    /// The two-FMU scenario as a system: instances `plant` and `controller` (default archives
    /// filled in), its connections, time grid, output interval, coupling and checks
    /// (`paper_claim` is dropped).
    fn from_scenario(scenario: &Scenario) -> Self {
        Self {
            name: scenario.name.clone(),
            description: scenario.description.clone(),
            instances: vec![
                InstanceSpec {
                    name: "plant".into(),
                    fmu: scenario.plant_fmu(),
                    parameters: scenario.plant.parameters.clone(),
                },
                InstanceSpec {
                    name: "controller".into(),
                    fmu: scenario.controller_fmu(),
                    parameters: scenario.controller.parameters.clone(),
                },
            ],
            connections: scenario.connections.clone(),
            order: Some(vec!["plant".into(), "controller".into()]),
            start: scenario.start,
            stop: scenario.stop,
            step: scenario.step,
            coupling: scenario.coupling,
            output_interval: scenario.output_interval,
            record: scenario.record.clone(),
            reference: None,
            bounds: Bounds::default(),
            checks: scenario.checks.clone(),
            settle_time: scenario.settle_time,
        }
    }

    /// The system in the two-FMU form when it is one: exactly the instances `plant` and
    /// `controller` (in that step order when an order is given), no reference and no bounds.
    /// Such a system runs on [`crate::master`] with every check, as the scenario would.
    pub fn as_scenario(&self) -> Option<Scenario> {
        let [plant, controller] = self.instances.as_slice() else {
            return None;
        };
        let standard_order = self
            .order
            .as_ref()
            .is_none_or(|o| o.len() == 2 && o[0] == "plant");
        if plant.name != "plant"
            || controller.name != "controller"
            || !standard_order
            || self.reference.is_some()
            || self.bounds != Bounds::default()
        {
            return None;
        }
        let mut scenario = Scenario::new(&self.name);
        scenario.description = self.description.clone();
        scenario.plant = Component {
            fmu: Some(plant.fmu.clone()),
            parameters: plant.parameters.clone(),
        };
        scenario.controller = Component {
            fmu: Some(controller.fmu.clone()),
            parameters: controller.parameters.clone(),
        };
        scenario.connections = self.connections.clone();
        scenario.start = self.start;
        scenario.stop = self.stop;
        scenario.step = self.step;
        scenario.coupling = self.coupling;
        scenario.output_interval = self.output_interval;
        scenario.record = self.record.clone();
        scenario.checks = self.checks.clone();
        scenario.settle_time = self.settle_time;
        Some(scenario)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<System, ScenarioError> {
        System::from_json(text, Path::new("s.json"))
    }

    #[test]
    fn a_minimal_system_parses_with_defaults() {
        let s = parse(r#"{"name": "x", "instances": [{"name": "a", "fmu": "a.fmu"}]}"#).unwrap();
        assert_eq!(s.stop, 10.0);
        assert_eq!(s.coupling, Coupling::GaussSeidel);
        assert!(s.as_scenario().is_none());
    }

    #[test]
    fn bad_systems_name_the_field() {
        let e = parse(r#"{"name": "x", "instances": []}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("instances: must name at least one"), "{e}");
        let text = r#"{"name": "x", "instances": [{"name": "a.b", "fmu": "a.fmu"}]}"#;
        assert!(parse(text).unwrap_err().to_string().contains("without '.'"));
        let text = r#"{"name": "x", "instances": [{"name": "a", "fmu": "a.fmu"},
            {"name": "b", "fmu": "b.fmu"}], "order": ["a"]}"#;
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains("order: instance \"b\" is missing"), "{e}");
        let text = r#"{"name": "x", "instances": [{"name": "a", "fmu": "a.fmu", "k": 1}]}"#;
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains("at key \"instances[0]"), "{e}");
    }

    #[test]
    fn the_two_fmu_form_round_trips() {
        let scenario = crate::scenario::builtin::find(crate::scenario::builtin::DEFAULT_SCENARIO)
            .expect("the default scenario");
        let system = System::from_scenario(&scenario);
        assert!(system.validate().is_ok());
        let mut back = system.as_scenario().expect("two-FMU form");
        // The archives are filled in; everything else is the scenario's.
        assert_eq!(back.plant.fmu, Some(scenario.plant_fmu()));
        back.plant.fmu = scenario.plant.fmu.clone();
        back.controller.fmu = scenario.controller.fmu.clone();
        back.paper_claim = scenario.paper_claim.clone();
        back.step_rejection = scenario.step_rejection;
        back.expect_divergence = scenario.expect_divergence;
        assert_eq!(back, scenario);
    }

    #[test]
    fn an_output_interval_is_carried_and_what_a_system_cannot_carry_is_named() {
        let mut scenario = Scenario::new("x");
        scenario.output_interval = Some(1e-3);
        let system = System::try_from_scenario(&scenario).expect("carried");
        assert_eq!(system.output_interval, Some(1e-3));
        assert_eq!(system.record_every(), Ok(10));
        assert_eq!(
            system.as_scenario().map(|s| s.output_interval),
            Some(Some(1e-3))
        );
        scenario.expect_divergence = true;
        let e = System::try_from_scenario(&scenario)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "system \"x\": expect_divergence: a general system (and SSP export) does not carry it"
        );
        scenario.expect_divergence = false;
        scenario.step_rejection = Some(crate::scenario::StepRejection { max_halvings: 2 });
        let e = System::try_from_scenario(&scenario)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("system \"x\": step_rejection: "), "{e}");
        let text = r#"{"name": "x", "instances": [{"name": "a", "fmu": "a.fmu"}],
            "step": 0.01, "output_interval": 0.015}"#;
        let e = parse(text).unwrap_err().to_string();
        assert!(
            e.contains("output_interval: 0.015 must be finite and a whole number"),
            "{e}"
        );
    }

    #[test]
    fn the_reference_moves_smoothly_or_steps() {
        let r = ReferenceSpec {
            from: 0.0,
            to: 1.0,
            start: 1.0,
            duration: 2.0,
        };
        assert_eq!(r.sample(0.5), (0.0, 0.0));
        assert_eq!(r.sample(2.0), (0.5, 30.0 * 0.25 * 0.25 / 2.0));
        assert_eq!(r.sample(4.0), (1.0, 0.0));
        let step = ReferenceSpec { duration: 0.0, ..r };
        assert_eq!(step.sample(0.9), (0.0, 0.0));
        assert_eq!(step.sample(1.0), (1.0, 0.0));
    }
}
