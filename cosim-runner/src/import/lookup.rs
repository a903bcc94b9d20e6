//! Variable lookup by name, for checking connections and parameter names.

use std::collections::HashMap;

use super::model_description::{BaseType, Causality, ModelDescription, Variability};

/// What a connection check needs to know about one variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VariableInfo {
    /// `valueReference`: the handle of the `fmi2Get*`/`fmi2Set*` functions.
    pub value_reference: u32,
    /// The base type of its type element (an Enumeration is served as Integer).
    pub base_type: BaseType,
    /// Its `causality`.
    pub causality: Causality,
    /// Its `variability`.
    pub variability: Variability,
}

/// Why a variable looked up by name cannot serve the use asked for.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LookupError {
    /// The model description declares no variable of that name.
    #[error("model \"{model}\" has no variable \"{name}\"")]
    Unknown {
        /// `modelName` of the model description searched.
        model: String,
        /// The name looked up.
        name: String,
    },
    /// The variable exists but its base type is not the one asked for.
    #[error("variable \"{name}\" of model \"{model}\" is {found}, expected {expected}")]
    WrongType {
        /// `modelName` of the model description searched.
        model: String,
        /// The variable's name.
        name: String,
        /// Its base type.
        found: BaseType,
        /// The base type asked for.
        expected: BaseType,
    },
    /// The variable exists but its causality is none of those asked for.
    #[error("variable \"{name}\" of model \"{model}\" has causality {found}, expected one of {expected}")]
    WrongCausality {
        /// `modelName` of the model description searched.
        model: String,
        /// The variable's name.
        name: String,
        /// Its causality.
        found: Causality,
        /// The causalities asked for, comma-separated.
        expected: String,
    },
}

/// Name → variable table of one model, built once.
#[derive(Debug, Clone)]
pub struct VariableIndex {
    model: String,
    by_name: HashMap<String, VariableInfo>,
}

impl VariableIndex {
    /// The table of every `<ScalarVariable>` of `description`, by name.
    pub fn new(description: &ModelDescription) -> Self {
        let by_name = description
            .model_variables
            .iter()
            .map(|v| {
                let info = VariableInfo {
                    value_reference: v.value_reference,
                    base_type: v.kind.base_type(),
                    causality: v.causality,
                    variability: v.variability,
                };
                (v.name.clone(), info)
            })
            .collect();
        Self {
            model: description.model_name.clone(),
            by_name,
        }
    }

    /// The variable with this name, if there is one.
    pub fn get(&self, name: &str) -> Option<VariableInfo> {
        self.by_name.get(name).copied()
    }

    /// The variable with this name, or [`LookupError::Unknown`].
    pub fn require(&self, name: &str) -> Result<VariableInfo, LookupError> {
        self.get(name).ok_or_else(|| LookupError::Unknown {
            model: self.model.clone(),
            name: name.to_owned(),
        })
    }

    /// The variable, checked to have `base_type` and one of `causalities`.
    pub fn require_kind(
        &self,
        name: &str,
        base_type: BaseType,
        causalities: &[Causality],
    ) -> Result<VariableInfo, LookupError> {
        let info = self.require(name)?;
        if info.base_type != base_type {
            return Err(LookupError::WrongType {
                model: self.model.clone(),
                name: name.to_owned(),
                found: info.base_type,
                expected: base_type,
            });
        }
        if !causalities.contains(&info.causality) {
            let expected = causalities
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ");
            return Err(LookupError::WrongCausality {
                model: self.model.clone(),
                name: name.to_owned(),
                found: info.causality,
                expected,
            });
        }
        Ok(info)
    }
}
