//! Everything a run exchanges, checked against both model descriptions before anything runs:
//! connections (existence, Real type, output -> input, one source per input), parameters
//! (existence, causality, value type), recorded variables and the variables the verifier reads.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::import::{BaseType, Causality, Fmu, VariableInfo};
use crate::scenario::{ParameterValue, Scenario, MEASURED};

use super::error::{MasterError, Usage};

/// Which FMU a variable belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    Plant,
    Controller,
}

impl Side {
    pub fn prefix(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Controller => "controller",
        }
    }
}

/// Plant outputs the verifier reads besides the measured ones (the true mass-matrix entries).
const OBSERVED_PLANT_EXTRA: [&str; 4] = ["m_eff", "M_theta_theta", "M_theta_q1", "M_q1q1"];

/// Plant outputs the verifier reads, in [`super::observe`] order: the measured signals of the
/// standard wiring ([`MEASURED`]), then [`OBSERVED_PLANT_EXTRA`].
pub const OBSERVED_PLANT: [&str; MEASURED.len() + OBSERVED_PLANT_EXTRA.len()] = {
    let mut names = [""; MEASURED.len() + OBSERVED_PLANT_EXTRA.len()];
    let mut i = 0;
    while i < MEASURED.len() {
        names[i] = MEASURED[i];
        i += 1;
    }
    let mut j = 0;
    while j < OBSERVED_PLANT_EXTRA.len() {
        names[i + j] = OBSERVED_PLANT_EXTRA[j];
        j += 1;
    }
    names
};

/// Controller outputs the verifier reads, in [`super::observe`] order.
pub const OBSERVED_CONTROLLER: [&str; 10] = [
    "theta_d",
    "theta_d_dot",
    "u",
    "p",
    "r",
    "m_hat",
    "s",
    "V",
    "s2",
    "tau2_unapplied",
];

/// A parameter ready to be set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setting {
    Real(u32, f64),
    Integer(u32, i32),
    Boolean(u32, bool),
}

/// The checked wiring of a scenario.
#[derive(Debug, Clone, Default)]
pub struct Wiring {
    /// Plant output -> controller input value references.
    pub to_controller: Vec<(u32, u32)>,
    /// Controller output -> plant input value references.
    pub to_plant: Vec<(u32, u32)>,
    pub plant_settings: Vec<Setting>,
    pub controller_settings: Vec<Setting>,
    /// Recorded columns (after `time`): `"plant.theta"`, ...
    pub columns: Vec<String>,
    /// Side and value reference of each column.
    pub recorded: Vec<(Side, u32)>,
    pub observed_plant: Vec<u32>,
    pub observed_controller: Vec<u32>,
    /// Controller parameters the verifier needs: law (Integer) and the Real gains.
    pub law: u32,
    pub gains: Vec<u32>,
}

/// Names of the Real controller parameters read for the verifier, in [`Wiring::gains`] order.
pub const GAINS: [&str; 7] = ["lambda", "k", "eps_e", "eps_s", "lambda2", "k2", "phi_b"];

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
        let vr = info.value_reference;
        let mismatch = |expected: &str| {
            self.error(
                side,
                name,
                &usage,
                format!("is {}, {value} is not {expected}", info.base_type),
            )
        };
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
        let mut wiring = Wiring::default();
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
        for name in &scenario.record {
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
        let observed = Usage::Observed;
        for name in OBSERVED_PLANT {
            let vr = models.real(Side::Plant, name, &[Causality::Output], &observed)?;
            wiring.observed_plant.push(vr);
        }
        for name in OBSERVED_CONTROLLER {
            let vr = models.real(Side::Controller, name, &[Causality::Output], &observed)?;
            wiring.observed_controller.push(vr);
        }
        let law = models.lookup(Side::Controller, "law", &observed)?;
        if law.base_type != BaseType::Integer {
            return Err(models.error(
                Side::Controller,
                "law",
                &observed,
                format!("is {}, expected Integer", law.base_type),
            ));
        }
        wiring.law = law.value_reference;
        for name in GAINS {
            let vr = models.real(Side::Controller, name, &[Causality::Parameter], &observed)?;
            wiring.gains.push(vr);
        }
        Ok(wiring)
    }
}
