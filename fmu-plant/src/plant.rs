//! The FlexibleLink model behind the FMI layer: parameters and inputs in, the physics of
//! `flexlink-model` (docs/model.md, section 'Plant') integrated over each communication step, outputs out.

use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{self, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState, Modal, MAX_MODES};
use fmi2_export::definition::{Model, ModelError};
use fmi2_export::state::{StateReader, StateWriter};

use crate::variables::integrator_code;

pub mod continuous;

/// The most internal substeps one `fmi2DoStep` may take (about a second of computation): a step
/// that would need more (a huge `h`, or a tiny `max_substep`) is refused instead of running for
/// hours.
pub const MAX_SUBSTEPS_PER_STEP: u64 = 10_000_000;

/// Values of the parameters as set by the master (start values come from the variable table).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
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
    pub(crate) parameters: PlantParameters,
    /// Hub torque `u`, held over the step.
    pub(crate) u: f64,
    /// External disturbance input `tau_d`, held over the step.
    pub(crate) tau_d: f64,
    /// Built once at initialization from the parameters.
    pub(crate) arm: Option<ArmModel>,
    settings: IntegratorSettings,
    profile: Option<DisturbanceProfile>,
    pub(crate) state: ArmState,
    /// The `tau_d_total` output: `tau_d` plus the built-in profile at the end of the last step
    /// (at the start time before the first). The other outputs are functions of `state` alone
    /// and are computed when read.
    pub(crate) tau_d_total: f64,
    /// Model Exchange: the time of the last `fmi2SetTime`, at which the derivatives evaluate
    /// the built-in profile (unused in Co-Simulation; the layer sets it again after a restored
    /// FMU state, so it is not serialized).
    time: f64,
}

impl PlantFmu {
    /// A plant with placeholder values: the layer applies the table's start values next, the
    /// only defaults of the FMU (`crate::variables`).
    pub fn new() -> Self {
        PlantFmu {
            parameters: PlantParameters::default(),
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

    /// An output derived from the state (docs/model.md, section 'Outputs'), computed on each
    /// read: a master pays only for the outputs it reads. 0 before initialization, when no Get
    /// is allowed.
    #[inline]
    pub(crate) fn derived(&self, output: impl Fn(&ArmModel, &ArmState) -> f64) -> f64 {
        self.arm
            .as_ref()
            .map_or(0.0, |arm| output(arm, &self.state))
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

impl Model for PlantFmu {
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
    #[allow(clippy::eq_op)] // `x - x` is the finiteness test of the new state, not a zero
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
        // One torque closure per case, as the native loop builds them, so that no stage of the
        // integrator asks whether there is a built-in disturbance: `u + tau_d + d(t)` with the
        // profile, `u + tau_d + 0` without (the sum of `tau_d_total_at`, to the bit).
        match &self.profile {
            Some(profile) => integrator::advance(
                arm,
                &mut self.state,
                current_time,
                step,
                &|t| held + profile.torque(t),
                &self.settings,
            ),
            None => integrator::advance(
                arm,
                &mut self.state,
                current_time,
                step,
                &|_| held + 0.0,
                &self.settings,
            ),
        };
        // `x - x` is +0 for a finite `x` and NaN for an infinity or a NaN: the sum is 0
        // exactly when every component is finite, found without a branch per component.
        let s = &self.state;
        let residue = s.q.iter().chain(&s.q_dot).fold(
            (s.theta - s.theta) + (s.theta_dot - s.theta_dot),
            |sum, &x| sum + (x - x),
        );
        if residue != 0.0 {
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

    /// The variables of the table, then whether the plant is initialized, its state and
    /// `tau_d_total`.
    fn serialize_state(&self, out: &mut StateWriter) {
        self.write_variables(out);
        out.bool(self.arm.is_some());
        let s = &self.state;
        out.f64s(&[s.theta, s.theta_dot]);
        out.f64s(&s.q);
        out.f64s(&s.q_dot);
        out.f64(self.tau_d_total);
    }

    /// Restores the variables and the state, then rebuilds the derived quantities (arm model,
    /// integrator settings) exactly as initialization computed them.
    fn deserialize_state(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        let mut restored = PlantFmu::new();
        restored.read_variables(input)?;
        let initialized = input.bool()?;
        let mut state = ArmState {
            theta: input.f64()?,
            theta_dot: input.f64()?,
            ..ArmState::default()
        };
        input.f64s(&mut state.q)?;
        input.f64s(&mut state.q_dot)?;
        let tau_d_total = input.f64()?;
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
    use crate::variables::vr;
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
