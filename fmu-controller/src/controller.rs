//! The FuzzyTSMC model behind the FMI layer: a thin map from value references to the
//! `tsmc-control` controller, which holds all of the behaviour (docs/model.md, sections
//! 'Trajectories and disturbance' to 'Fuzzy scheduler').

use flexlink_model::MAX_MODES;
use fmi2_export::definition::{Model, ModelError, ValueReference};
use fmi2_export::state::{StateReader, StateWriter};
use tsmc_control::{
    Controller, ControllerError, ControllerParameters, ExternalReference, Law, Measurement,
    Outputs, TrajectoryKind, STATE_WORDS,
};

use crate::variables::{trajectory_code, vr};

/// Integer parameters kept as set, checked at initialization.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Codes {
    law: i32,
    nominal_n_modes: i32,
    trajectory: i32,
}

/// One instance of the controller.
#[derive(Clone, Debug)]
pub struct ControllerFmu {
    parameters: ControllerParameters,
    codes: Codes,
    measurement: Measurement,
    external: ExternalReference,
    /// Built at initialization from the parameters (which it validates).
    controller: Option<Controller>,
    outputs: Outputs,
}

/// The FMU's name of a `tsmc-control` parameter field.
fn variable_name(field: &str) -> String {
    match field {
        "e1" => "E1".to_string(),
        "e2" => "E2".to_string(),
        "nominal.length" | "nominal.L" => "nominal.L".to_string(),
        other => other.to_string(),
    }
}

fn parameter_error(error: &ControllerError) -> ModelError {
    let message = match error {
        ControllerError::InvalidParameter {
            parameter,
            value,
            reason,
        } => {
            format!(
                "parameter {} = {value} is invalid: {reason}",
                variable_name(parameter)
            )
        }
        ControllerError::InvalidNominal(e) => {
            format!(
                "parameter nominal.{} = {} is invalid: {}",
                e.parameter, e.value, e.reason
            )
        }
        ControllerError::InvalidState { reason } => format!("controller state: {reason}"),
        ControllerError::TipRateSign { .. } => format!("parameter {error}"),
    };
    ModelError::Error(message)
}

fn modal_index(vr: ValueReference, first: ValueReference) -> Option<usize> {
    let index = vr.checked_sub(first)? as usize;
    (index < MAX_MODES).then_some(index)
}

impl ControllerFmu {
    /// A controller with `tsmc-control`'s defaults; the layer applies the table's start values next.
    pub fn new() -> Self {
        ControllerFmu {
            parameters: ControllerParameters::default(),
            codes: Codes {
                law: Law::Collocated.code(),
                nominal_n_modes: 1,
                trajectory: trajectory_code::BUMP,
            },
            measurement: Measurement::default(),
            external: ExternalReference::default(),
            controller: None,
            outputs: Outputs::default(),
        }
    }

    /// The controller parameters with the integer codes decoded, or an error naming the code.
    fn decoded_parameters(&self) -> Result<ControllerParameters, ModelError> {
        let mut p = self.parameters;
        p.law = Law::from_code(self.codes.law).ok_or_else(|| {
            ModelError::Error(format!(
                "parameter law = {} is not 0 (collocated), 1 (paper) or 2 (tip-rate)",
                self.codes.law
            ))
        })?;
        p.trajectory = match self.codes.trajectory {
            trajectory_code::BUMP => TrajectoryKind::Bump,
            trajectory_code::SINE => TrajectoryKind::Sine,
            trajectory_code::EXTERNAL => TrajectoryKind::External,
            other => {
                return Err(ModelError::Error(format!(
                    "parameter trajectory = {other} is not 0 (bump), 1 (sine) or 2 (external)"
                )))
            }
        };
        p.nominal.n_modes = usize::try_from(self.codes.nominal_n_modes).map_err(|_| {
            ModelError::Error(format!(
                "parameter nominal.n_modes = {} must be in 1..4",
                self.codes.nominal_n_modes
            ))
        })?;
        Ok(p)
    }
}

impl Default for ControllerFmu {
    fn default() -> Self {
        Self::new()
    }
}

impl Model for ControllerFmu {
    #[inline]
    fn get_real(&self, vr: ValueReference) -> Option<f64> {
        let p = &self.parameters;
        let m = &self.measurement;
        let o = &self.outputs;
        Some(match vr {
            vr::P_FIXED => p.p_fixed,
            vr::R_FIXED => p.r_fixed,
            vr::LAMBDA => p.lambda,
            vr::K => p.k,
            vr::K_B => p.k_b,
            vr::PHI_B => p.phi_b,
            vr::EPS_E => p.eps_e,
            vr::EPS_S => p.eps_s,
            vr::TAU_P => p.tau_p,
            vr::E1 => p.e1,
            vr::E2 => p.e2,
            vr::LAMBDA2 => p.lambda2,
            vr::K2 => p.k2,
            vr::RHO_XI => p.rho_xi,
            vr::NOMINAL_RHO => p.nominal.rho,
            vr::NOMINAL_LENGTH => p.nominal.length,
            vr::NOMINAL_EI => p.nominal.ei,
            vr::NOMINAL_IZ => p.nominal.iz,
            vr::NOMINAL_M_P => p.nominal.m_p,
            vr::NOMINAL_J_P => p.nominal.j_p,
            vr::NOMINAL_BETA_S => p.nominal.beta_s,
            vr::BUMP_AMPLITUDE => p.bump.amplitude,
            vr::BUMP_START => p.bump.start,
            vr::BUMP_DURATION => p.bump.duration,
            vr::SINE_AMPLITUDE => p.sine.amplitude,
            vr::SINE_FREQUENCY => p.sine.frequency,
            vr::SINE_START => p.sine.start,
            vr::SINE_WINDOW => p.sine.window,
            vr::GAMMA => p.gamma,
            vr::REACHING_FRACTION => p.reaching_fraction,
            vr::UNCERTAINTY_LENGTH => p.uncertainty.length,
            vr::UNCERTAINTY_PAYLOAD => p.uncertainty.payload,
            vr::UNCERTAINTY_STIFFNESS => p.uncertainty.stiffness,
            vr::UNCERTAINTY_DAMPING => p.uncertainty.damping,
            vr::THETA => m.theta,
            vr::THETA_DOT => m.theta_dot,
            vr::W_TIP => m.w_tip,
            vr::THETA_D_IN => self.external.theta_d,
            vr::THETA_D_DOT_IN => self.external.theta_d_dot,
            vr::THETA_D_DDOT_IN => self.external.theta_d_ddot,
            vr::U => o.u,
            vr::THETA_D => o.theta_d,
            vr::THETA_D_DOT => o.theta_d_dot,
            vr::THETA_D_DDOT => o.theta_d_ddot,
            vr::E => o.e,
            vr::E_DOT => o.e_dot,
            vr::S => o.s,
            vr::V => o.v,
            vr::P => o.p,
            vr::R => o.r,
            vr::ALPHA => o.alpha,
            vr::N => o.n,
            vr::M_HAT => o.m_hat,
            vr::S2 => o.s2,
            vr::TAU2_UNAPPLIED => o.tau2_unapplied,
            vr::P_FUZZY => o.p_scheduled,
            vr::BAND => o.band,
            vr::K_ROBUST => o.k_robust,
            other => {
                if let Some(i) = modal_index(other, vr::Q) {
                    m.q[i]
                } else if let Some(i) = modal_index(other, vr::Q_DOT) {
                    m.q_dot[i]
                } else {
                    return None;
                }
            }
        })
    }

    #[inline]
    fn set_real(&mut self, vr: ValueReference, value: f64) -> bool {
        let p = &mut self.parameters;
        let m = &mut self.measurement;
        match vr {
            vr::P_FIXED => p.p_fixed = value,
            vr::R_FIXED => p.r_fixed = value,
            vr::LAMBDA => p.lambda = value,
            vr::K => p.k = value,
            vr::K_B => p.k_b = value,
            vr::PHI_B => p.phi_b = value,
            vr::EPS_E => p.eps_e = value,
            vr::EPS_S => p.eps_s = value,
            vr::TAU_P => p.tau_p = value,
            vr::E1 => p.e1 = value,
            vr::E2 => p.e2 = value,
            vr::LAMBDA2 => p.lambda2 = value,
            vr::K2 => p.k2 = value,
            vr::RHO_XI => p.rho_xi = value,
            vr::NOMINAL_RHO => p.nominal.rho = value,
            vr::NOMINAL_LENGTH => p.nominal.length = value,
            vr::NOMINAL_EI => p.nominal.ei = value,
            vr::NOMINAL_IZ => p.nominal.iz = value,
            vr::NOMINAL_M_P => p.nominal.m_p = value,
            vr::NOMINAL_J_P => p.nominal.j_p = value,
            vr::NOMINAL_BETA_S => p.nominal.beta_s = value,
            vr::BUMP_AMPLITUDE => p.bump.amplitude = value,
            vr::BUMP_START => p.bump.start = value,
            vr::BUMP_DURATION => p.bump.duration = value,
            vr::SINE_AMPLITUDE => p.sine.amplitude = value,
            vr::SINE_FREQUENCY => p.sine.frequency = value,
            vr::SINE_START => p.sine.start = value,
            vr::SINE_WINDOW => p.sine.window = value,
            vr::GAMMA => p.gamma = value,
            vr::REACHING_FRACTION => p.reaching_fraction = value,
            vr::UNCERTAINTY_LENGTH => p.uncertainty.length = value,
            vr::UNCERTAINTY_PAYLOAD => p.uncertainty.payload = value,
            vr::UNCERTAINTY_STIFFNESS => p.uncertainty.stiffness = value,
            vr::UNCERTAINTY_DAMPING => p.uncertainty.damping = value,
            vr::THETA => m.theta = value,
            vr::THETA_DOT => m.theta_dot = value,
            vr::W_TIP => m.w_tip = value,
            vr::THETA_D_IN => self.external.theta_d = value,
            vr::THETA_D_DOT_IN => self.external.theta_d_dot = value,
            vr::THETA_D_DDOT_IN => self.external.theta_d_ddot = value,
            other => {
                if let Some(i) = modal_index(other, vr::Q) {
                    m.q[i] = value;
                } else if let Some(i) = modal_index(other, vr::Q_DOT) {
                    m.q_dot[i] = value;
                } else {
                    return false;
                }
            }
        }
        true
    }

    fn get_integer(&self, vr: ValueReference) -> Option<i32> {
        match vr {
            vr::LAW => Some(self.codes.law),
            vr::NOMINAL_N_MODES => Some(self.codes.nominal_n_modes),
            vr::TRAJECTORY => Some(self.codes.trajectory),
            _ => None,
        }
    }

    fn set_integer(&mut self, vr: ValueReference, value: i32) -> bool {
        match vr {
            vr::LAW => self.codes.law = value,
            vr::NOMINAL_N_MODES => self.codes.nominal_n_modes = value,
            vr::TRAJECTORY => self.codes.trajectory = value,
            _ => return false,
        }
        true
    }

    fn get_boolean(&self, vr: ValueReference) -> Option<bool> {
        (vr == vr::FUZZY).then_some(self.parameters.fuzzy)
    }

    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> bool {
        if vr != vr::FUZZY {
            return false;
        }
        self.parameters.fuzzy = value;
        true
    }

    /// Validates the parameters (an error names the FMU variable at fault) and computes `u` and
    /// every output at the start time from the inputs at the start time.
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError> {
        let parameters = self.decoded_parameters()?;
        let mut controller = Controller::new(parameters).map_err(|e| parameter_error(&e))?;
        self.outputs = controller.initialize(start_time, &self.measurement, &self.external);
        self.controller = Some(controller);
        Ok(())
    }

    /// The sampled-data step of `tsmc-control`: the inputs are the plant at `tc + h`; `u` is for
    /// `tc + h`.
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        let Some(controller) = self.controller.as_mut() else {
            return Err(ModelError::Error(
                "fmi2DoStep: the controller was not initialized".into(),
            ));
        };
        self.outputs = controller.step(current_time, step, &self.measurement, &self.external);
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn serialize_state(&self, out: &mut StateWriter) {
        let p = &self.parameters;
        out.i32(self.codes.law);
        out.i32(self.codes.nominal_n_modes);
        out.i32(self.codes.trajectory);
        out.bool(p.fuzzy);
        out.f64s(&[
            p.p_fixed, p.r_fixed, p.lambda, p.k, p.k_b, p.phi_b, p.eps_e, p.eps_s, p.tau_p, p.e1,
            p.e2, p.lambda2, p.k2, p.rho_xi,
        ]);
        let u = &p.uncertainty;
        out.f64s(&[
            p.gamma,
            p.reaching_fraction,
            u.length,
            u.payload,
            u.stiffness,
            u.damping,
        ]);
        let n = &p.nominal;
        out.f64s(&[n.rho, n.length, n.ei, n.iz, n.m_p, n.j_p, n.beta_s]);
        out.f64s(&[p.bump.amplitude, p.bump.start, p.bump.duration]);
        out.f64s(&[
            p.sine.amplitude,
            p.sine.frequency,
            p.sine.start,
            p.sine.window,
        ]);
        let m = &self.measurement;
        out.f64s(&[m.theta, m.theta_dot]);
        out.f64s(&m.q);
        out.f64s(&m.q_dot);
        out.f64(m.w_tip);
        out.f64s(&[
            self.external.theta_d,
            self.external.theta_d_dot,
            self.external.theta_d_ddot,
        ]);
        match &self.controller {
            Some(controller) => {
                out.bool(true);
                out.f64s(&controller.to_words());
            }
            None => out.bool(false),
        }
    }

    fn deserialize_state(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        let mut restored = ControllerFmu::new();
        restored.codes = Codes {
            law: input.i32()?,
            nominal_n_modes: input.i32()?,
            trajectory: input.i32()?,
        };
        let p = &mut restored.parameters;
        p.fuzzy = input.bool()?;
        let mut gains = [0.0; 14];
        input.f64s(&mut gains)?;
        [
            p.p_fixed, p.r_fixed, p.lambda, p.k, p.k_b, p.phi_b, p.eps_e, p.eps_s, p.tau_p, p.e1,
            p.e2, p.lambda2, p.k2, p.rho_xi,
        ] = gains;
        let mut tip_rate = [0.0; 6];
        input.f64s(&mut tip_rate)?;
        let u = &mut p.uncertainty;
        [
            p.gamma,
            p.reaching_fraction,
            u.length,
            u.payload,
            u.stiffness,
            u.damping,
        ] = tip_rate;
        let mut nominal = [0.0; 7];
        input.f64s(&mut nominal)?;
        let n = &mut p.nominal;
        [n.rho, n.length, n.ei, n.iz, n.m_p, n.j_p, n.beta_s] = nominal;
        let mut bump = [0.0; 3];
        input.f64s(&mut bump)?;
        [p.bump.amplitude, p.bump.start, p.bump.duration] = bump;
        let mut sine = [0.0; 4];
        input.f64s(&mut sine)?;
        [
            p.sine.amplitude,
            p.sine.frequency,
            p.sine.start,
            p.sine.window,
        ] = sine;
        let m = &mut restored.measurement;
        m.theta = input.f64()?;
        m.theta_dot = input.f64()?;
        input.f64s(&mut m.q)?;
        input.f64s(&mut m.q_dot)?;
        m.w_tip = input.f64()?;
        let e = &mut restored.external;
        e.theta_d = input.f64()?;
        e.theta_d_dot = input.f64()?;
        e.theta_d_ddot = input.f64()?;
        if input.bool()? {
            let mut words = [0.0; STATE_WORDS];
            input.f64s(&mut words)?;
            let parameters = restored.decoded_parameters()?;
            let mut controller = Controller::new(parameters).map_err(|e| parameter_error(&e))?;
            controller
                .set_from_words(&words)
                .map_err(|e| parameter_error(&e))?;
            restored.outputs = *controller.outputs();
            restored.controller = Some(controller);
        }
        *self = restored;
        Ok(())
    }
}
