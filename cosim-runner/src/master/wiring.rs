//! Everything a run exchanges, checked against both model descriptions before anything runs:
//! connections (existence, Real type, output -> input, one source per input), parameters
//! (existence, causality, value type), recorded variables and the variables the verifier reads.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::import::{BaseType, Causality, Fmu, VariableInfo};
use crate::scenario::{default_record, ParameterValue, Scenario};

use super::error::{MasterError, Usage};
use super::observe::{
    ControllerGains, ControllerSignals, PlantConstants, PlantSignals, CONTROLLER_GAINS,
    CONTROLLER_SIGNALS, PLANT_CONSTANTS, PLANT_SIGNALS,
};

/// Which FMU a variable belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    /// The `FlexibleLink` FMU.
    Plant,
    /// The `FuzzyTSMC` FMU.
    Controller,
}

impl Side {
    /// The prefix of the side's names in scenarios and result columns (`plant.theta`).
    pub fn prefix(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Controller => "controller",
        }
    }
}

/// A parameter ready to be set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setting {
    /// A Real parameter's value reference and value.
    Real(u32, f64),
    /// An Integer parameter's value reference and value.
    Integer(u32, i32),
    /// A Boolean parameter's value reference and value.
    Boolean(u32, bool),
}

/// The checked wiring of a scenario.
#[derive(Debug, Clone)]
pub struct Wiring {
    /// Plant output -> controller input value references.
    pub to_controller: Vec<(u32, u32)>,
    /// Controller output -> plant input value references.
    pub to_plant: Vec<(u32, u32)>,
    /// The plant's parameters, set before initialization in this order.
    pub plant_settings: Vec<Setting>,
    /// The controller's parameters, set before initialization in this order.
    pub controller_settings: Vec<Setting>,
    /// Recorded columns (after `time`): `"plant.theta"`, ...
    pub columns: Vec<String>,
    /// Side and value reference of each column.
    pub recorded: Vec<(Side, u32)>,
    /// The plant outputs the verifier reads at every communication point.
    pub plant_signals: PlantSignals<u32>,
    /// The controller outputs the verifier reads at every communication point.
    pub controller_signals: ControllerSignals<u32>,
    /// The plant outputs read once after initialization.
    pub plant_constants: PlantConstants<u32>,
    /// The controller parameters the verifier needs.
    pub gains: ControllerGains<u32, u32>,
}

struct Models<'a> {
    plant: &'a Fmu,
    controller: &'a Fmu,
    plant_file: &'a Path,
    controller_file: &'a Path,
}

impl Models<'_> {
    fn fmu(&self, side: Side) -> (&Fmu, &Path) {
        match side {
            Side::Plant => (self.plant, self.plant_file),
            Side::Controller => (self.controller, self.controller_file),
        }
    }

    fn error(&self, side: Side, name: &str, usage: &Usage, reason: String) -> MasterError {
        MasterError::Variable {
            fmu: PathBuf::from(self.fmu(side).1),
            name: name.to_string(),
            usage: usage.clone(),
            reason,
        }
    }

    /// The variable, which must exist, be Real and have one of `causalities`.
    fn real(
        &self,
        side: Side,
        name: &str,
        causalities: &[Causality],
        usage: &Usage,
    ) -> Result<u32, MasterError> {
        let info = self.lookup(side, name, usage)?;
        if info.base_type != BaseType::Real {
            return Err(self.error(
                side,
                name,
                usage,
                format!(
                    "is {}, only Real variables can be exchanged",
                    info.base_type
                ),
            ));
        }
        if !causalities.contains(&info.causality) {
            let expected: Vec<String> = causalities.iter().map(ToString::to_string).collect();
            return Err(self.error(
                side,
                name,
                usage,
                format!(
                    "has causality {}, expected {}",
                    info.causality,
                    expected.join(" or ")
                ),
            ));
        }
        Ok(info.value_reference)
    }

    fn lookup(&self, side: Side, name: &str, usage: &Usage) -> Result<VariableInfo, MasterError> {
        let (fmu, _) = self.fmu(side);
        fmu.variable(name).ok_or_else(|| {
            self.error(
                side,
                name,
                usage,
                format!(
                    "model \"{}\" has no such variable",
                    fmu.model_description().model_name
                ),
            )
        })
    }

    fn setting(
        &self,
        side: Side,
        name: &str,
        value: ParameterValue,
    ) -> Result<Setting, MasterError> {
        let usage = Usage::Parameter;
        let info = self.lookup(side, name, &usage)?;
        if !matches!(info.causality, Causality::Parameter | Causality::Input) {
            return Err(self.error(
                side,
                name,
                &usage,
                format!(
                    "has causality {}, only parameters and inputs can be set",
                    info.causality
                ),
            ));
        }
        setting(&info, value).map_err(|reason| self.error(side, name, &usage, reason))
    }
}

/// The setting of `value` on a variable of this type, or why the value does not fit it.
pub(crate) fn setting(info: &VariableInfo, value: ParameterValue) -> Result<Setting, String> {
    let vr = info.value_reference;
    let shown = match value {
        ParameterValue::Number(x) => crate::scenario::shown(x),
        other => other.to_string(),
    };
    let mismatch = |expected: &str| format!("is {}, {shown} is not {expected}", info.base_type);
    match (info.base_type, value) {
        (BaseType::Real, ParameterValue::Number(x)) => Ok(Setting::Real(vr, x)),
        (BaseType::Integer | BaseType::Enumeration, ParameterValue::Number(x)) => {
            if x.fract() == 0.0 && x >= f64::from(i32::MIN) && x <= f64::from(i32::MAX) {
                // A whole number within the i32 range: the conversion is exact.
                Ok(Setting::Integer(vr, x as i32))
            } else {
                Err(mismatch("a 32-bit integer"))
            }
        }
        (BaseType::Boolean, ParameterValue::Bool(b)) => Ok(Setting::Boolean(vr, b)),
        (BaseType::Boolean, ParameterValue::Number(_)) => Err(mismatch("true or false")),
        (BaseType::Real, ParameterValue::Bool(_)) => Err(mismatch("a number")),
        (BaseType::Integer | BaseType::Enumeration, ParameterValue::Bool(_)) => {
            Err(mismatch("an integer"))
        }
        (BaseType::String, _) => Err(mismatch("settable from a scenario (String)")),
    }
}

fn split(endpoint: &str, usage: &Usage) -> Result<(Side, String), MasterError> {
    let bad = || MasterError::BadEndpoint {
        endpoint: endpoint.to_string(),
        usage: usage.clone(),
    };
    let (prefix, name) = endpoint.split_once('.').ok_or_else(bad)?;
    let side = match prefix {
        "plant" => Side::Plant,
        "controller" => Side::Controller,
        _ => return Err(bad()),
    };
    if name.is_empty() {
        return Err(bad());
    }
    Ok((side, name.to_string()))
}

impl Wiring {
    /// Checks the scenario against both FMUs; the first problem is returned, naming the FMU
    /// file, the variable and where the scenario uses it.
    pub fn resolve(
        scenario: &Scenario,
        plant: &Fmu,
        controller: &Fmu,
        plant_file: &Path,
        controller_file: &Path,
    ) -> Result<Self, MasterError> {
        let models = Models {
            plant,
            controller,
            plant_file,
            controller_file,
        };
        let observed = Usage::Observed;
        let output =
            |side: Side, name: &str| models.real(side, name, &[Causality::Output], &observed);
        let integer = |name: &str| {
            let info = models.lookup(Side::Controller, name, &observed)?;
            if info.base_type != BaseType::Integer {
                return Err(models.error(
                    Side::Controller,
                    name,
                    &observed,
                    format!("is {}, expected Integer", info.base_type),
                ));
            }
            Ok(info.value_reference)
        };
        let parameter =
            |name: &str| models.real(Side::Controller, name, &[Causality::Parameter], &observed);
        let mut wiring = Wiring {
            to_controller: Vec::new(),
            to_plant: Vec::new(),
            plant_settings: Vec::new(),
            controller_settings: Vec::new(),
            columns: Vec::new(),
            recorded: Vec::new(),
            plant_signals: PLANT_SIGNALS.try_map(|name| output(Side::Plant, name))?,
            controller_signals: CONTROLLER_SIGNALS
                .try_map(|name| output(Side::Controller, name))?,
            plant_constants: PlantConstants {
                omega_1: output(Side::Plant, PLANT_CONSTANTS.omega_1)?,
                tip_coupling: output(Side::Plant, PLANT_CONSTANTS.tip_coupling)?,
            },
            gains: ControllerGains {
                law: integer(CONTROLLER_GAINS.law)?,
                nominal_modes: integer(CONTROLLER_GAINS.nominal_modes)?,
                lambda: parameter(CONTROLLER_GAINS.lambda)?,
                k: parameter(CONTROLLER_GAINS.k)?,
                eps_e: parameter(CONTROLLER_GAINS.eps_e)?,
                eps_s: parameter(CONTROLLER_GAINS.eps_s)?,
                lambda2: parameter(CONTROLLER_GAINS.lambda2)?,
                k2: parameter(CONTROLLER_GAINS.k2)?,
                phi_b: parameter(CONTROLLER_GAINS.phi_b)?,
                gamma: parameter(CONTROLLER_GAINS.gamma)?,
            },
        };
        let mut targets = BTreeSet::new();
        let mut recorded = BTreeSet::new();
        for [from, to] in &scenario.connections {
            let usage = Usage::Connection {
                from: from.clone(),
                to: to.clone(),
            };
            let (from_side, from_name) = split(from, &usage)?;
            let (to_side, to_name) = split(to, &usage)?;
            if from_side == to_side {
                return Err(MasterError::Connection {
                    usage,
                    reason: "both ends are on the same FMU".into(),
                });
            }
            let source = models.real(from_side, &from_name, &[Causality::Output], &usage)?;
            let target = models.real(to_side, &to_name, &[Causality::Input], &usage)?;
            if !targets.insert((to_side, target)) {
                return Err(MasterError::Connection {
                    usage,
                    reason: format!("{to} is already connected"),
                });
            }
            match from_side {
                Side::Plant => wiring.to_controller.push((source, target)),
                Side::Controller => wiring.to_plant.push((source, target)),
            }
            if recorded.insert(from.clone()) {
                wiring.columns.push(from.clone());
                wiring.recorded.push((from_side, source));
            }
        }
        let readable = [
            Causality::Output,
            Causality::Input,
            Causality::Parameter,
            Causality::CalculatedParameter,
            Causality::Local,
        ];
        for name in default_record().iter().chain(&scenario.record) {
            let usage = Usage::Record;
            let (side, variable) = split(name, &usage)?;
            let vr = models.real(side, &variable, &readable, &usage)?;
            if recorded.insert(name.clone()) {
                wiring.columns.push(name.clone());
                wiring.recorded.push((side, vr));
            }
        }
        for (name, value) in &scenario.plant.parameters {
            let setting = models.setting(Side::Plant, name, *value)?;
            wiring.plant_settings.push(setting);
        }
        for (name, value) in &scenario.controller.parameters {
            let setting = models.setting(Side::Controller, name, *value)?;
            wiring.controller_settings.push(setting);
        }
        Ok(wiring)
    }
}
