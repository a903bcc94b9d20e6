//! Checks that an FMU's variable table and its model's value-reference switches agree, for the
//! FMU crates' own tests: the table is the single source of truth, and these checks make a
//! variable that the model does not serve (or serves without declaring) a test failure.

use fmi2_export::instance::fresh_model;
use fmi2_export::{Causality, FmuDefinition, ValueReference, Variability, VariableType};

/// Value references probed beyond the declared ones: none of them may be served.
const PROBED_RANGE: std::ops::Range<ValueReference> = 0..1024;

/// Problems found; empty when the table and the model agree. The model is initialized at
/// `start_time` with the table's start values, then every declared variable is read with its
/// base type, every parameter and input is written back, and every undeclared value reference
/// in `0..1024` (and every declared one under another base type) must be refused.
pub fn table_and_model_agree(definition: &FmuDefinition, start_time: f64) -> Vec<String> {
    let mut problems = Vec::new();
    let mut model = match fresh_model(definition) {
        Ok(model) => model,
        Err(message) => return vec![message],
    };
    if let Err(error) = model.initialize(start_time) {
        problems.push(format!(
            "initialization with the start values failed: {error:?}"
        ));
        return problems;
    }
    for v in definition.variables {
        let vr = v.value_reference;
        let served = match v.kind {
            VariableType::Real { .. } => model.get_real(vr).is_some(),
            VariableType::Integer { .. } => model.get_integer(vr).is_some(),
            VariableType::Boolean { .. } => model.get_boolean(vr).is_some(),
        };
        if !served {
            problems.push(format!(
                "{} (vr {vr}) is declared but the model does not serve it",
                v.name
            ));
        }
        let settable = matches!(v.causality, Causality::Parameter | Causality::Input)
            && v.variability != Variability::Constant;
        if settable {
            let accepted = match v.kind {
                VariableType::Real { .. } => {
                    model.get_real(vr).is_some_and(|x| model.set_real(vr, x))
                }
                VariableType::Integer { .. } => model
                    .get_integer(vr)
                    .is_some_and(|x| model.set_integer(vr, x)),
                VariableType::Boolean { .. } => model
                    .get_boolean(vr)
                    .is_some_and(|x| model.set_boolean(vr, x)),
            };
            if !accepted {
                problems.push(format!(
                    "{} (vr {vr}) is settable in the table but the model refuses it",
                    v.name
                ));
            }
        } else {
            let written = match v.kind {
                VariableType::Real { .. } => model.set_real(vr, 0.0),
                VariableType::Integer { .. } => model.set_integer(vr, 0),
                VariableType::Boolean { .. } => model.set_boolean(vr, false),
            };
            if written {
                problems.push(format!(
                    "{} (vr {vr}) is not settable but the model's setter accepts it",
                    v.name
                ));
            }
        }
    }
    let declared = |vr: ValueReference, real: bool, integer: bool| {
        definition.variables.iter().any(|v| {
            v.value_reference == vr
                && match v.kind {
                    VariableType::Real { .. } => real,
                    VariableType::Integer { .. } => integer,
                    VariableType::Boolean { .. } => !real && !integer,
                }
        })
    };
    for vr in PROBED_RANGE {
        if model.get_real(vr).is_some() && !declared(vr, true, false) {
            problems.push(format!(
                "the model serves Real vr {vr}, which the table does not declare as Real"
            ));
        }
        if model.get_integer(vr).is_some() && !declared(vr, false, true) {
            problems.push(format!(
                "the model serves Integer vr {vr}, which the table does not declare as Integer"
            ));
        }
        if model.get_boolean(vr).is_some() && !declared(vr, false, false) {
            problems.push(format!(
                "the model serves Boolean vr {vr}, which the table does not declare as Boolean"
            ));
        }
    }
    problems
}
