//! The native closed loop of a scenario: its plant and controller parameters, given by the
//! FMUs' variable names, applied to `flexlink-model` and `tsmc-control` directly (no FMI).
//! A test holds this map to the FMUs' model descriptions, so every parameter an FMU declares
//! is known here.

use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{IntegratorSettings, Method};
use tsmc_control::{Law, TrajectoryKind};

use crate::native::NativeSetup;
use crate::scenario::{ParameterValue, Scenario};

/// A scenario parameter the native loop cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{side}.{name} = {value}: {reason}")]
pub struct SetupError {
    /// `plant` or `controller`.
    pub side: &'static str,
    /// The FMU variable name.
    pub name: String,
    /// The value as written.
    pub value: ParameterValue,
    /// Why.
    pub reason: &'static str,
}

fn number(value: ParameterValue) -> Option<f64> {
    match value {
        ParameterValue::Number(x) => Some(x),
        ParameterValue::Bool(_) => None,
    }
}

fn integer(value: ParameterValue) -> Option<i64> {
    number(value)
        .filter(|x| x.fract() == 0.0 && x.abs() < 1e9)
        .map(|x| x as i64)
}

fn modal_index(name: &str, prefix: &str) -> Option<usize> {
    let index: usize = name.strip_prefix(prefix)?.strip_suffix(']')?.parse().ok()?;
    (1..=4).contains(&index).then(|| index - 1)
}

/// Plant settings that depend on each other, resolved once every parameter is read (the
/// scenario lists them in name order): the built-in disturbance, its amplitude `d0`, and the
/// integrator substep (0: the automatic one for `n_modes`).
struct PlantChoices {
    disturbance: bool,
    d0: f64,
    max_substep: f64,
}

/// Applies the plant parameter `name = value` (the FlexibleLink FMU's names) to `setup`.
fn plant(
    setup: &mut NativeSetup,
    choices: &mut PlantChoices,
    name: &str,
    value: ParameterValue,
) -> Result<(), &'static str> {
    let arm = &mut setup.arm;
    let x = number(value).ok_or("is not a number");
    match name {
        "n_modes" => {
            let n = integer(value).ok_or("is not an integer")?;
            arm.n_modes = usize::try_from(n).map_err(|_| "is negative")?;
        }
        "rho" => arm.rho = x?,
        "L" => arm.length = x?,
        "EI" => arm.ei = x?,
        "Iz" => arm.iz = x?,
        "m_p" => arm.m_p = x?,
        "J_p" => arm.j_p = x?,
        "beta_s" => arm.beta_s = x?,
        "theta_start" => setup.theta_start = x?,
        "d0" => choices.d0 = x?,
        "disturbance" => {
            choices.disturbance = match integer(value) {
                Some(0) => false,
                Some(1) => true,
                _ => return Err("is not 0 or 1"),
            }
        }
        "integrator" => {
            setup.integrator.method = match integer(value) {
                Some(0) => Method::Rk4,
                Some(1) => Method::Rk6,
                _ => return Err("is not 0 or 1"),
            }
        }
        "max_substep" => choices.max_substep = x?,
        "theta_dot_start" => {
            if x? != 0.0 {
                return Err("the native loop starts at rest (only theta_start is taken)");
            }
        }
        other if modal_index(other, "q_start[").is_some() => {
            if x? != 0.0 {
                return Err("the native loop starts with a straight link");
            }
        }
        _ => return Err("is not a plant parameter"),
    }
    Ok(())
}

/// Applies the controller parameter `name = value` (the FuzzyTSMC FMU's names) to `setup`.
fn controller(
    setup: &mut NativeSetup,
    name: &str,
    value: ParameterValue,
) -> Result<(), &'static str> {
    let c = &mut setup.controller;
    let x = number(value).ok_or("is not a number");
    match name {
        "law" => {
            c.law = integer(value)
                .and_then(|code| i32::try_from(code).ok())
                .and_then(Law::from_code)
                .ok_or("is not 0, 1 or 2")?;
        }
        "fuzzy" => match value {
            ParameterValue::Bool(b) => c.fuzzy = b,
            ParameterValue::Number(_) => return Err("is not true or false"),
        },
        "trajectory" => {
            c.trajectory = match integer(value) {
                Some(0) => TrajectoryKind::Bump,
                Some(1) => TrajectoryKind::Sine,
                Some(2) => TrajectoryKind::External,
                _ => return Err("is not 0, 1 or 2"),
            }
        }
        "nominal.n_modes" => {
            let n = integer(value).ok_or("is not an integer")?;
            c.nominal.n_modes = usize::try_from(n).map_err(|_| "is negative")?;
        }
        "p_fixed" => c.p_fixed = x?,
        "r_fixed" => c.r_fixed = x?,
        "lambda" => c.lambda = x?,
        "k" => c.k = x?,
        "k_b" => c.k_b = x?,
        "phi_b" => c.phi_b = x?,
        "eps_e" => c.eps_e = x?,
        "eps_s" => c.eps_s = x?,
        "tau_p" => c.tau_p = x?,
        "E1" => c.e1 = x?,
        "E2" => c.e2 = x?,
        "lambda2" => c.lambda2 = x?,
        "k2" => c.k2 = x?,
        "rho_xi" => c.rho_xi = x?,
        "gamma" => c.gamma = x?,
        "reaching_fraction" => c.reaching_fraction = x?,
        "uncertainty.length" => c.uncertainty.length = x?,
        "uncertainty.payload" => c.uncertainty.payload = x?,
        "uncertainty.stiffness" => c.uncertainty.stiffness = x?,
        "uncertainty.damping" => c.uncertainty.damping = x?,
        "nominal.rho" => c.nominal.rho = x?,
        "nominal.L" => c.nominal.length = x?,
        "nominal.EI" => c.nominal.ei = x?,
        "nominal.Iz" => c.nominal.iz = x?,
        "nominal.m_p" => c.nominal.m_p = x?,
        "nominal.J_p" => c.nominal.j_p = x?,
        "nominal.beta_s" => c.nominal.beta_s = x?,
        "bump.amplitude" => c.bump.amplitude = x?,
        "bump.start" => c.bump.start = x?,
        "bump.duration" => c.bump.duration = x?,
        "sine.amplitude" => c.sine.amplitude = x?,
        "sine.frequency" => c.sine.frequency = x?,
        "sine.start" => c.sine.start = x?,
        "sine.window" => c.sine.window = x?,
        _ => return Err("is not a controller parameter"),
    }
    Ok(())
}

/// The native setup of `scenario`: the FMUs' start values (the same defaults as
/// `flexlink-model` and `tsmc-control`), then the scenario's parameters in order.
pub fn native_setup(scenario: &Scenario) -> Result<NativeSetup, SetupError> {
    // The plant FMU starts with the built-in disturbance off and theta(0) = 0.01 rad, as the
    // native default does.
    let mut setup = NativeSetup {
        disturbance: None,
        ..NativeSetup::default()
    };
    let mut choices = PlantChoices {
        disturbance: false,
        d0: DisturbanceProfile::default().d0,
        max_substep: 0.0,
    };
    for (name, &value) in &scenario.plant.parameters {
        plant(&mut setup, &mut choices, name, value).map_err(|reason| SetupError {
            side: "plant",
            name: name.clone(),
            value,
            reason,
        })?;
    }
    for (name, &value) in &scenario.controller.parameters {
        controller(&mut setup, name, value).map_err(|reason| SetupError {
            side: "controller",
            name: name.clone(),
            value,
            reason,
        })?;
    }
    setup.disturbance = choices.disturbance.then(|| DisturbanceProfile {
        d0: choices.d0,
        ..DisturbanceProfile::default()
    });
    setup.integrator.max_substep = if choices.max_substep == 0.0 {
        IntegratorSettings::for_modes(setup.arm.n_modes).max_substep
    } else {
        choices.max_substep
    };
    Ok(setup)
}
