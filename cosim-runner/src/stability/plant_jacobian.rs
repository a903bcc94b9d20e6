//! The plant's continuous Jacobian at the rest point of the stability analysis, two ways:
//!
//! - [`from_fmu`]: from the plant FMU through the importer's `fmi2GetDirectionalDerivative`
//!   (FMI 2.0, section 2.1.9; exact in this project's FMU, docs/fmi.md, "Model Exchange"),
//!   one seed per state and one for the input `u`;
//! - [`from_central_differences`]: the runner's own linearisation, central differences of the
//!   native right-hand side `x' = f(x, u)` (`flexlink_model::ArmModel::state_rate`) with the
//!   perturbations of the one-step map.
//!
//! Both give `x' = A x + b u` near the rest point, over the active states
//! `x = (theta, theta_dot, q_1..q_N, qd_1..qd_N)` (the order of the loop state `z`, without the
//! inactive modes), and [`PlantJacobian::relative_difference`] compares them.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};

use flexlink_model::{ArmModel, ArmState};

use super::{perturbation, Loop};
use crate::import::{
    BaseType, FmiError, Fmu, FmuError, Instance, InstanceOptions, ModelDescription, VariableKind,
};
use crate::native::{NativeError, NativeSetup};
use crate::scenario::ParameterValue;

/// The largest [`PlantJacobian::relative_difference`] between the FMU's Jacobian and the
/// runner's central differences that `cosim-runner stability --jacobian fmu` accepts.
pub const CROSS_CHECK_TOLERANCE: f64 = 1e-9;

/// `x' = A x + b u` at the rest point.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantJacobian {
    /// `A = d x' / d x` over the active states (rows: `d theta'`, `d theta_dot'`, `d q_i'`,
    /// `d qd_i'`; entries in the units of the row's rate per unit of the column's state).
    pub a: DMatrix<f64>,
    /// `b = d x' / d u`: each state derivative's rate per N m of hub torque.
    pub b: DVector<f64>,
}

impl PlantJacobian {
    /// `max_i max_j |X_ij - Y_ij| / max_j max(|X_ij|, |Y_ij|)` over the rows `i` of
    /// `X = [A | b]` of `self` and `Y` of `other`: the largest disagreement relative to the
    /// scale of its row (0 for a row that is zero in both, infinite for different shapes).
    pub fn relative_difference(&self, other: &PlantJacobian) -> f64 {
        if self.a.shape() != other.a.shape() || self.b.len() != other.b.len() {
            return f64::INFINITY;
        }
        (0..self.a.nrows())
            .map(|i| {
                let pairs = || {
                    (0..self.a.ncols())
                        .map(move |j| (self.a[(i, j)], other.a[(i, j)]))
                        .chain(std::iter::once((self.b[i], other.b[i])))
                };
                let scale = pairs().fold(0.0_f64, |m, (x, y)| m.max(x.abs()).max(y.abs()));
                let difference = pairs().fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
                if difference == 0.0 {
                    0.0
                } else {
                    difference / scale
                }
            })
            .fold(0.0, f64::max)
    }
}

/// Why the plant's Jacobian could not be had from the FMU, or not used.
#[derive(Debug, thiserror::Error)]
pub enum PlantJacobianError {
    /// The scenario's parameters do not make the native loop (arm or controller).
    #[error("{0}")]
    Native(#[from] NativeError),
    /// The plant FMU could not be opened.
    #[error("{0}")]
    Open(#[from] FmuError),
    /// An FMI call to the plant (instantiation, initialization, Set or
    /// `fmi2GetDirectionalDerivative`) failed.
    #[error("{0}")]
    Call(#[from] FmiError),
    /// The plant FMU lacks a variable the Jacobian needs (a state, its derivative, the
    /// input), or a scenario parameter does not fit its variable's type.
    #[error("plant FMU \"{model}\": {reason}")]
    Variable {
        /// `modelName` of the plant's model description.
        model: String,
        /// Which variable, and what is wrong with it.
        reason: String,
    },
    #[error(
        "the plant FMU's Jacobian differs from the runner's central differences by \
         {difference:e} of a row's scale (more than {tolerance:e})"
    )]
    /// The FMU's Jacobian differs from the runner's central differences by more than
    /// [`CROSS_CHECK_TOLERANCE`] (or by NaN).
    Disagrees {
        /// [`PlantJacobian::relative_difference`] of the two (dimensionless).
        difference: f64,
        /// [`CROSS_CHECK_TOLERANCE`] (dimensionless).
        tolerance: f64,
    },
    #[error(
        "the plant Jacobian is {rows} x {columns} with {inputs} input entries; the loop has \
         {states} plant states"
    )]
    /// A plant Jacobian handed to the loop's linearisation does not have one row and one
    /// column per active plant state.
    Shape {
        /// The loop's active plant states, `2 + 2 N`.
        states: usize,
        /// Rows of `A`.
        rows: usize,
        /// Columns of `A`.
        columns: usize,
        /// Entries of `b`.
        inputs: usize,
    },
}

/// The FMU variable names of the active states, in the order of `x`.
pub fn state_names(n_modes: usize) -> Vec<String> {
    let mut names = vec!["theta".to_string(), "theta_dot".to_string()];
    names.extend((1..=n_modes).map(|i| format!("q[{i}]")));
    names.extend((1..=n_modes).map(|i| format!("q_dot[{i}]")));
    names
}

/// The hub torque `u` at the rest point: the controller's output there (`u` is held over
/// the step, so the plant is linearised at it).
pub fn rest_torque(setup: &NativeSetup) -> Result<f64, NativeError> {
    let mut closed_loop = Loop::new(setup, true)?;
    Ok(closed_loop.start(0.0, ArmState::default()).outputs.u)
}

/// The active states of `s` as `x`.
fn state_vector(s: &ArmState, n: usize) -> Vec<f64> {
    let mut x = vec![s.theta, s.theta_dot];
    x.extend_from_slice(&s.q[..n]);
    x.extend_from_slice(&s.q_dot[..n]);
    x
}

/// The runner's own linearisation: central differences of `x' = f(x, u)` of the native arm
/// of `setup` at the rest point, `(f(x0 + d e_j) - f(x0 - d e_j)) / 2d` with the one-step
/// map's perturbation `d` of each state and of `u`.
pub fn from_central_differences(setup: &NativeSetup) -> Result<PlantJacobian, NativeError> {
    let arm = ArmModel::new(&setup.arm)?;
    let n = arm.n_modes();
    let nx = 2 + 2 * n;
    let u0 = rest_torque(setup)?;
    let rate = |j: Option<usize>, step: f64| -> Vec<f64> {
        let mut s = ArmState::default();
        let mut torque = u0;
        match j {
            Some(0) => s.theta += step,
            Some(1) => s.theta_dot += step,
            Some(j) if j < 2 + n => s.q[j - 2] += step,
            Some(j) => s.q_dot[j - 2 - n] += step,
            None => torque += step,
        }
        state_vector(&arm.state_rate(&s, torque), n)
    };
    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DVector::zeros(nx);
    for column in 0..=nx {
        let delta = perturbation(column, n);
        let known = (column < nx).then_some(column);
        let (plus, minus) = (rate(known, delta), rate(known, -delta));
        for i in 0..nx {
            let derivative = (plus[i] - minus[i]) / (2.0 * delta);
            if column < nx {
                a[(i, column)] = derivative;
            } else {
                b[i] = derivative;
            }
        }
    }
    Ok(PlantJacobian { a, b })
}

fn variable_error(fmu: &Fmu, reason: String) -> PlantJacobianError {
    PlantJacobianError::Variable {
        model: fmu.model_description().model_name.clone(),
        reason,
    }
}

/// The value reference of the Real variable `name`.
fn real(fmu: &Fmu, name: &str) -> Result<u32, PlantJacobianError> {
    match fmu.variable(name) {
        Some(info) if info.base_type == BaseType::Real => Ok(info.value_reference),
        Some(info) => Err(variable_error(
            fmu,
            format!("\"{name}\" is {}, not Real", info.base_type),
        )),
        None => Err(variable_error(fmu, format!("has no variable \"{name}\""))),
    }
}

/// The value reference of the variable whose `derivative` attribute names the state `state`.
fn derivative_of(description: &ModelDescription, state: &str) -> Option<u32> {
    let index = 1 + description
        .model_variables
        .iter()
        .position(|v| v.name == state)?;
    description
        .model_variables
        .iter()
        .find(|v| matches!(v.kind, VariableKind::Real { derivative: Some(k), .. } if k == index))
        .map(|v| v.value_reference)
}

/// Sets the scenario parameter `name = value` on the plant instance.
fn set_parameter(
    instance: &mut Instance,
    fmu: &Fmu,
    name: &str,
    value: ParameterValue,
) -> Result<(), PlantJacobianError> {
    let info = fmu
        .variable(name)
        .ok_or_else(|| variable_error(fmu, format!("has no variable \"{name}\"")))?;
    let vr = info.value_reference;
    match (info.base_type, value) {
        (BaseType::Real, ParameterValue::Number(x)) => instance.set_real(&[vr], &[x])?,
        (BaseType::Integer, ParameterValue::Number(x))
            if x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX) =>
        {
            instance.set_integer(&[vr], &[x as i32])?
        }
        (BaseType::Boolean, ParameterValue::Bool(b)) => instance.set_boolean(&[vr], &[b])?,
        (found, _) => {
            return Err(variable_error(
                fmu,
                format!("{name} = {value} cannot be set on a {found} variable"),
            ))
        }
    }
    Ok(())
}

/// The plant's Jacobian from the FMU `fmu` (the FlexibleLink plant) at the rest point of the
/// loop of `setup`: an instance with the scenario's plant `parameters`, then the rest point
/// (`theta_start = 0`, the built-in disturbance off, `tau_d = 0`, `u` the rest torque),
/// initialised; then, at its first communication point, one `fmi2GetDirectionalDerivative`
/// of the state derivatives (found through their `derivative` attributes) per state and for
/// `u`, with the unit seed.
pub fn from_fmu(
    fmu: &Fmu,
    parameters: &BTreeMap<String, ParameterValue>,
    setup: &NativeSetup,
) -> Result<PlantJacobian, PlantJacobianError> {
    let n = ArmModel::new(&setup.arm)
        .map_err(NativeError::from)?
        .n_modes();
    let nx = 2 + 2 * n;
    let description = fmu.model_description();
    let names = state_names(n);
    let mut knowns = Vec::with_capacity(nx + 1);
    let mut unknowns = Vec::with_capacity(nx);
    for name in &names {
        knowns.push(real(fmu, name)?);
        unknowns.push(derivative_of(description, name).ok_or_else(|| {
            variable_error(
                fmu,
                format!("declares no derivative of the state \"{name}\""),
            )
        })?);
    }
    knowns.push(real(fmu, "u")?);
    let mut instance = fmu.instantiate("plant-jacobian", &InstanceOptions::default())?;
    instance.setup_experiment(None, 0.0, None)?;
    for (name, &value) in parameters {
        set_parameter(&mut instance, fmu, name, value)?;
    }
    let rest = [
        ("theta_start", ParameterValue::Number(0.0)),
        ("disturbance", ParameterValue::Number(0.0)),
        ("tau_d", ParameterValue::Number(0.0)),
        ("u", ParameterValue::Number(rest_torque(setup)?)),
    ];
    for (name, value) in rest {
        set_parameter(&mut instance, fmu, name, value)?;
    }
    instance.enter_initialization_mode()?;
    instance.exit_initialization_mode()?;
    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DVector::zeros(nx);
    let mut seed = vec![0.0; nx + 1];
    let mut column = vec![0.0; nx];
    for j in 0..=nx {
        seed.fill(0.0);
        seed[j] = 1.0;
        instance.get_directional_derivative(&unknowns, &knowns, &seed, &mut column)?;
        if j < nx {
            a.set_column(j, &DVector::from_column_slice(&column));
        } else {
            b.copy_from_slice(&column);
        }
    }
    instance.terminate()?;
    Ok(PlantJacobian { a, b })
}

/// The FMU's Jacobian ([`from_fmu`]) and its [`PlantJacobian::relative_difference`] from the
/// runner's central differences ([`from_central_differences`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedPlantJacobian {
    /// The FMU's Jacobian.
    pub jacobian: PlantJacobian,
    /// Its [`PlantJacobian::relative_difference`] from the central differences
    /// (dimensionless, at most [`CROSS_CHECK_TOLERANCE`]).
    pub relative_difference: f64,
}

/// [`from_fmu`], refused ([`PlantJacobianError::Disagrees`]) when it differs from the runner's
/// central differences by more than [`CROSS_CHECK_TOLERANCE`] (or by NaN).
pub fn checked_from_fmu(
    fmu: &Fmu,
    parameters: &BTreeMap<String, ParameterValue>,
    setup: &NativeSetup,
) -> Result<CheckedPlantJacobian, PlantJacobianError> {
    let jacobian = from_fmu(fmu, parameters, setup)?;
    let relative_difference = jacobian.relative_difference(&from_central_differences(setup)?);
    if relative_difference <= CROSS_CHECK_TOLERANCE {
        Ok(CheckedPlantJacobian {
            jacobian,
            relative_difference,
        })
    } else {
        Err(PlantJacobianError::Disagrees {
            difference: relative_difference,
            tolerance: CROSS_CHECK_TOLERANCE,
        })
    }
}
