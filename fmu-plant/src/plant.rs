//! The FlexibleLink model behind the FMI layer: parameters and inputs in, the physics of
//! `flexlink-model` (docs/model.md, section 'Plant') integrated over each communication step, outputs out.

use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{self, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState, Modal, MAX_MODES};
use fmi2_export::definition::{Model, ModelError, ValueReference};
use fmi2_export::state::{StateReader, StateWriter};

use crate::variables::{integrator_code, vr};

pub mod continuous;

/// The most internal substeps one `fmi2DoStep` may take (about a second of computation): a step
/// that would need more (a huge `h`, or a tiny `max_substep`) is refused instead of running for
/// hours.
pub const MAX_SUBSTEPS_PER_STEP: u64 = 10_000_000;

/// Values of the parameters as set by the master (start values come from the variable table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParameters {
    pub arm: ArmParameters,
    /// `n_modes` as set; checked at initialization (an `usize` cannot hold a negative setting).
    pub n_modes: i32,
    pub theta_start: f64,
    pub theta_dot_start: f64,
    pub q_start: Modal,
    pub disturbance: i32,
    pub disturbance_amplitude: f64,
    pub integrator: i32,
    pub max_substep: f64,
}

/// One instance of the plant.
#[derive(Clone, Debug)]
pub struct PlantFmu {
    parameters: PlantParameters,
    /// Hub torque `u`, held over the step.
    u: f64,
    /// External disturbance input `tau_d`, held over the step.
    tau_d: f64,
    /// Built once at initialization from the parameters.
    arm: Option<ArmModel>,
    settings: IntegratorSettings,
    profile: Option<DisturbanceProfile>,
    state: ArmState,
    /// The `tau_d_total` output: `tau_d` plus the built-in profile at the end of the last step
    /// (at the start time before the first). The other outputs are functions of `state` alone
    /// and are computed when read.
    tau_d_total: f64,
    /// Model Exchange: the time of the last `fmi2SetTime`, at which the derivatives evaluate
    /// the built-in profile (unused in Co-Simulation; the layer sets it again after a restored
    /// FMU state, so it is not serialized).
    time: f64,
}

impl PlantFmu {
    /// A plant with placeholder values; the layer applies the table's start values next.
    pub fn new() -> Self {
        PlantFmu {
            parameters: PlantParameters {
                arm: ArmParameters::default(),
                n_modes: 1,
                theta_start: 0.0,
                theta_dot_start: 0.0,
                q_start: [0.0; MAX_MODES],
                disturbance: 0,
                disturbance_amplitude: 0.0,
                integrator: integrator_code::RK6,
                max_substep: 0.0,
            },
            u: 0.0,
            tau_d: 0.0,
            arm: None,
            settings: IntegratorSettings::default(),
            profile: None,
            state: ArmState::default(),
            tau_d_total: 0.0,
            time: 0.0,
        }
    }

    /// The arm model, once initialized.
    pub fn arm(&self) -> Option<&ArmModel> {
        self.arm.as_ref()
    }

    pub fn state(&self) -> &ArmState {
        &self.state
    }

    /// The built-in disturbance at time `t` (docs/model.md, section 'Disturbance'), 0 when
    /// switched off.
    fn built_in_disturbance(profile: Option<DisturbanceProfile>, t: f64) -> f64 {
        profile.map_or(0.0, |profile| profile.torque(t))
    }

    /// The disturbance the plant reports as applied at time `t`: the held input plus the
    /// built-in profile.
    fn tau_d_total_at(&self, t: f64) -> f64 {
        self.tau_d + Self::built_in_disturbance(self.profile, t)
    }

    /// The outputs derived from the state (docs/model.md, section 'Outputs'), computed on each
    /// read: a master
    /// pays only for the outputs it reads. 0 before initialization, when no Get is allowed;
    /// `None` for a value reference that is not a derived output.
    fn derived_output(&self, vr: ValueReference) -> Option<f64> {
        let output: fn(&ArmModel, &ArmState) -> f64 = match vr {
            vr::W_TIP => |arm, s| arm.tip_deflection(&s.q),
            vr::W_TIP_DOT => |arm, s| arm.tip_deflection_rate(&s.q_dot),
            vr::X_TIP => |arm, s| arm.tip_position(s.theta, &s.q).0,
            vr::Y_TIP => |arm, s| arm.tip_position(s.theta, &s.q).1,
            vr::ENERGY => |arm, s| arm.energy(s),
            vr::MOMENTUM => |arm, s| arm.momentum(s),
            vr::M_EFF => |arm, s| arm.m_eff(&s.q),
            vr::M_THETA_THETA => |arm, s| arm.m_theta_theta(&s.q),
            vr::M_THETA_Q1 => |arm, _| arm.bv()[0],
            vr::M_Q1_Q1 => |arm, _| arm.mee()[0][0],
            vr::ELASTIC_ENERGY => |arm, s| arm.elastic_energy(s),
            vr::OMEGA_1 => |arm, _| {
                arm.linearised_frequencies()
                    .first()
                    .copied()
                    .unwrap_or(f64::NAN)
            },
            vr::TIP_COUPLING => |arm, _| arm.mee_inv_bv().iter().sum(),
            _ => return None,
        };
        Some(
            self.arm
                .as_ref()
                .map_or(0.0, |arm| output(arm, &self.state)),
        )
    }

    fn validated_settings(
        p: &PlantParameters,
    ) -> Result<(IntegratorSettings, Option<DisturbanceProfile>), ModelError> {
        let method = match p.integrator {
            integrator_code::RK4 => Method::Rk4,
            integrator_code::RK6 => Method::Rk6,
            other => {
                return Err(ModelError::Error(format!(
                    "parameter integrator = {other} is not 0 (RK4) or 1 (RK6)"
                )))
            }
        };
        // 0 selects the per-mode default of `IntegratorSettings::for_modes`.
        let max_substep = if p.max_substep == 0.0 {
            IntegratorSettings::for_modes(p.arm.n_modes).max_substep
        } else if p.max_substep.is_finite() && p.max_substep > 0.0 {
            p.max_substep
        } else {
            return Err(ModelError::Error(format!(
                "parameter max_substep = {} must be 0 (automatic) or positive and finite",
                p.max_substep
            )));
        };
        let profile = match p.disturbance {
            0 => None,
            1 if p.disturbance_amplitude.is_finite() => Some(DisturbanceProfile {
                d0: p.disturbance_amplitude,
                ..DisturbanceProfile::default()
            }),
            1 => {
                return Err(ModelError::Error(format!(
                    "parameter d0 = {} must be finite",
                    p.disturbance_amplitude
                )))
            }
            other => {
                return Err(ModelError::Error(format!(
                    "parameter disturbance = {other} is not 0 (none) or 1 (the built-in profile)"
                )))
            }
        };
        let starts = [
            ("theta_start", p.theta_start),
            ("theta_dot_start", p.theta_dot_start),
        ];
        let q_names = ["q_start[1]", "q_start[2]", "q_start[3]", "q_start[4]"];
        for (name, value) in starts.into_iter().chain(q_names.into_iter().zip(p.q_start)) {
            if !value.is_finite() {
                return Err(ModelError::Error(format!(
                    "parameter {name} = {value} must be finite"
                )));
            }
        }
        Ok((
            IntegratorSettings {
                method,
                max_substep,
            },
            profile,
        ))
    }
}

impl Default for PlantFmu {
    fn default() -> Self {
        Self::new()
    }
}

fn modal_index(vr: ValueReference, first: ValueReference) -> Option<usize> {
    let index = vr.checked_sub(first)? as usize;
    (index < MAX_MODES).then_some(index)
}

impl Model for PlantFmu {
    #[inline]
    fn get_real(&self, vr: ValueReference) -> Option<f64> {
        let p = &self.parameters;
        let s = &self.state;
        Some(match vr {
            vr::THETA => s.theta,
            vr::THETA_DOT => s.theta_dot,
            vr::RHO => p.arm.rho,
            vr::LENGTH => p.arm.length,
            vr::EI => p.arm.ei,
            vr::IZ => p.arm.iz,
            vr::M_P => p.arm.m_p,
            vr::J_P => p.arm.j_p,
            vr::BETA_S => p.arm.beta_s,
            vr::THETA_START => p.theta_start,
            vr::THETA_DOT_START => p.theta_dot_start,
            vr::DISTURBANCE_AMPLITUDE => p.disturbance_amplitude,
            vr::MAX_SUBSTEP => p.max_substep,
            vr::U => self.u,
            vr::TAU_D => self.tau_d,
            vr::TAU_D_TOTAL => self.tau_d_total,
            other => {
                if let Some(i) = modal_index(other, vr::Q) {
                    s.q[i]
                } else if let Some(i) = modal_index(other, vr::Q_DOT) {
                    s.q_dot[i]
                } else if let Some(i) = modal_index(other, vr::Q_START) {
                    p.q_start[i]
                } else if let Some(value) = self.state_derivative_value(other) {
                    value
                } else {
                    return self.derived_output(other);
                }
            }
        })
    }

    #[inline]
    fn set_real(&mut self, vr: ValueReference, value: f64) -> bool {
        let p = &mut self.parameters;
        match vr {
            vr::RHO => p.arm.rho = value,
            vr::LENGTH => p.arm.length = value,
            vr::EI => p.arm.ei = value,
            vr::IZ => p.arm.iz = value,
            vr::M_P => p.arm.m_p = value,
            vr::J_P => p.arm.j_p = value,
            vr::BETA_S => p.arm.beta_s = value,
            vr::THETA_START => p.theta_start = value,
            vr::THETA_DOT_START => p.theta_dot_start = value,
            vr::DISTURBANCE_AMPLITUDE => p.disturbance_amplitude = value,
            vr::MAX_SUBSTEP => p.max_substep = value,
            vr::U => self.u = value,
            vr::TAU_D => self.tau_d = value,
            other => match modal_index(other, vr::Q_START) {
                Some(i) => p.q_start[i] = value,
                None => return false,
            },
        }
        true
    }

    fn get_integer(&self, vr: ValueReference) -> Option<i32> {
        let p = &self.parameters;
        match vr {
            vr::N_MODES => Some(p.n_modes),
            vr::DISTURBANCE => Some(p.disturbance),
            vr::INTEGRATOR => Some(p.integrator),
            _ => None,
        }
    }

    fn set_integer(&mut self, vr: ValueReference, value: i32) -> bool {
        let p = &mut self.parameters;
        match vr {
            vr::N_MODES => p.n_modes = value,
            vr::DISTURBANCE => p.disturbance = value,
            vr::INTEGRATOR => p.integrator = value,
            _ => return false,
        }
        true
    }

    fn get_boolean(&self, _vr: ValueReference) -> Option<bool> {
        None
    }

    fn set_boolean(&mut self, _vr: ValueReference, _value: bool) -> bool {
        false
    }

    /// Builds the arm model (which validates the physical parameters, naming the one at fault)
    /// and sets the state from the start parameters; modes beyond `n_modes` stay at rest.
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError> {
        let mut p = self.parameters;
        p.arm.n_modes = usize::try_from(p.n_modes).map_err(|_| {
            ModelError::Error(format!("parameter n_modes = {} must be in 1..4", p.n_modes))
        })?;
        let arm = ArmModel::new(&p.arm).map_err(|e| ModelError::Error(e.to_string()))?;
        let (settings, profile) = Self::validated_settings(&p)?;
        let mut q = [0.0; MAX_MODES];
        q[..arm.n_modes()].copy_from_slice(&p.q_start[..arm.n_modes()]);
        self.parameters.arm = p.arm;
        self.state = ArmState {
            theta: p.theta_start,
            theta_dot: p.theta_dot_start,
            q,
            q_dot: [0.0; MAX_MODES],
        };
        self.settings = settings;
        self.profile = profile;
        self.tau_d_total = self.tau_d_total_at(start_time);
        self.arm = Some(arm);
        Ok(())
    }

    /// Integrates the equations of motion (docs/model.md, section 'Equations of motion') from
    /// `current_time` to exactly `current_time + step` with
    /// `u` and `tau_d` held and the built-in profile evaluated at every stage.
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        let substeps = integrator::substep_count(step, self.settings.max_substep);
        if substeps > MAX_SUBSTEPS_PER_STEP {
            // The count itself carries the rounding guard of `substep_count`; the message
            // states the ratio, which is what the user set.
            let needed = (step / self.settings.max_substep).abs().ceil();
            return Err(ModelError::Error(format!(
                "fmi2DoStep: communicationStepSize = {step} with max_substep = {} needs {needed:e} \
                 substeps, more than the {MAX_SUBSTEPS_PER_STEP:e} one step may take",
                self.settings.max_substep
            )));
        }
        let Some(arm) = self.arm.as_ref() else {
            return Err(ModelError::Error(
                "fmi2DoStep: the plant was not initialized".into(),
            ));
        };
        let before = self.state;
        let held = self.u + self.tau_d;
        let profile = self.profile;
        let torque = |t: f64| held + Self::built_in_disturbance(profile, t);
        integrator::advance(
            arm,
            &mut self.state,
            current_time,
            step,
            &torque,
            &self.settings,
        );
        let finite = [self.state.theta, self.state.theta_dot]
            .iter()
            .chain(&self.state.q)
            .chain(&self.state.q_dot)
            .all(|x| x.is_finite());
        if !finite {
            self.state = before;
            return Err(ModelError::Discard(format!(
                "fmi2DoStep: the state became non-finite between t = {current_time} and t = {}; \
                 reduce max_substep or the communication step",
                current_time + step
            )));
        }
        self.tau_d_total = self.tau_d_total_at(current_time + step);
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn continuous(&self) -> Option<&dyn fmi2_export::ContinuousModel> {
        Some(self)
    }

    fn continuous_mut(&mut self) -> Option<&mut dyn fmi2_export::ContinuousModel> {
        Some(self)
    }

    fn serialize_state(&self, out: &mut StateWriter) {
        let p = &self.parameters;
        out.i32(p.n_modes);
        out.f64s(&[
            p.arm.rho,
            p.arm.length,
            p.arm.ei,
            p.arm.iz,
            p.arm.m_p,
            p.arm.j_p,
            p.arm.beta_s,
        ]);
        out.f64s(&[p.theta_start, p.theta_dot_start]);
        out.f64s(&p.q_start);
        out.i32(p.disturbance);
        out.f64(p.disturbance_amplitude);
        out.i32(p.integrator);
        out.f64(p.max_substep);
        out.f64s(&[self.u, self.tau_d]);
        out.bool(self.arm.is_some());
        let s = &self.state;
        out.f64s(&[s.theta, s.theta_dot]);
        out.f64s(&s.q);
        out.f64s(&s.q_dot);
        out.f64(self.tau_d_total);
    }

    /// Restores the parameters, inputs and state, then rebuilds the derived quantities
    /// (arm model, integrator settings) exactly as initialization computed them.
    fn deserialize_state(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        let mut p = self.parameters;
        p.n_modes = input.i32()?;
        let mut arm_values = [0.0; 7];
        input.f64s(&mut arm_values)?;
        let [rho, length, ei, iz, m_p, j_p, beta_s] = arm_values;
        p.arm = ArmParameters {
            rho,
            length,
            ei,
            iz,
            m_p,
            j_p,
            beta_s,
            ..p.arm
        };
        p.theta_start = input.f64()?;
        p.theta_dot_start = input.f64()?;
        input.f64s(&mut p.q_start)?;
        p.disturbance = input.i32()?;
        p.disturbance_amplitude = input.f64()?;
        p.integrator = input.i32()?;
        p.max_substep = input.f64()?;
        let u = input.f64()?;
        let tau_d = input.f64()?;
        let initialized = input.bool()?;
        let mut state = ArmState {
            theta: input.f64()?,
            theta_dot: input.f64()?,
            ..ArmState::default()
        };
        input.f64s(&mut state.q)?;
        input.f64s(&mut state.q_dot)?;
        let tau_d_total = input.f64()?;

        let mut restored = PlantFmu {
            parameters: p,
            u,
            tau_d,
            ..PlantFmu::new()
        };
        if initialized {
            restored.initialize(0.0)?;
            restored.state = state;
            restored.tau_d_total = tau_d_total;
        }
        *self = restored;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DEFINITION;
    use fmi2_export::instance::fresh_model;

    fn initialized() -> Box<dyn Model> {
        let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
        plant.initialize(0.0).expect("default parameters are valid");
        plant
    }

    #[test]
    fn derived_outputs_read_0_before_initialization_and_other_references_stay_unknown() {
        let plant = fresh_model(&DEFINITION).expect("start values accepted");
        assert_eq!(plant.get_real(vr::ENERGY), Some(0.0));
        assert_eq!(plant.get_real(vr::M_Q1_Q1), Some(0.0));
        assert_eq!(plant.get_real(9999), None);
        let plant = initialized();
        assert!(plant.get_real(vr::M_Q1_Q1).is_some_and(|m| m > 0.0));
        assert_eq!(plant.get_real(9999), None);
    }

    #[test]
    fn the_substep_limit_message_states_the_ratio_the_user_set() {
        let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
        assert!(plant.set_real(vr::MAX_SUBSTEP, 1e-4));
        plant.initialize(0.0).expect("valid parameters");
        match plant.do_step(0.0, 1e6) {
            Err(ModelError::Error(message)) => {
                assert!(message.contains("needs 1e10 substeps"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_step_needing_too_many_substeps_is_refused_at_once() {
        for (step, max_substep) in [(1e7, 1e-4 / 3.0), (1e300, 1e-4 / 3.0), (1e-4, 1e-300)] {
            let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
            assert!(plant.set_real(vr::MAX_SUBSTEP, max_substep));
            plant.initialize(0.0).expect("valid parameters");
            let started = std::time::Instant::now();
            match plant.do_step(0.0, step) {
                Err(ModelError::Error(message)) => {
                    assert!(message.contains("communicationStepSize"), "{message}");
                    assert!(message.contains("max_substep"), "{message}");
                    assert!(message.contains("than the 1e7 one step"), "{message}");
                }
                other => panic!("h = {step}, max_substep = {max_substep}: {other:?}"),
            }
            assert!(
                started.elapsed().as_secs() < 1,
                "the refusal must not integrate first"
            );
        }
    }

    #[test]
    fn the_largest_allowed_step_still_integrates() {
        let mut plant = initialized();
        let step = 1e-4 / 3.0 * 1000.0;
        assert_eq!(plant.do_step(0.0, step), Ok(()));
        assert!(plant.get_real(vr::THETA).is_some_and(f64::is_finite));
    }
}
