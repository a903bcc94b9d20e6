//! The FlexibleLink model behind the FMI layer: parameters and inputs in, the physics of
//! `flexlink-model` (docs/model.md, section 'Plant') integrated over each communication step, outputs out.

use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{self, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState, Modal, MAX_MODES};
use fmi2_export::definition::{Model, ModelError, StepResult};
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
    /// The arm's physical parameters (masses, lengths, stiffness, damping).
    pub arm: ArmParameters,
    /// `n_modes` as set; checked at initialization (an `usize` cannot hold a negative setting).
    pub n_modes: i32,
    /// `theta_start`: the initial hub angle (rad).
    pub theta_start: f64,
    /// `theta_dot_start`: the initial hub rate (rad/s).
    pub theta_dot_start: f64,
    /// `q_start[i]`: the initial modal coordinates of the tip-normalised modes (m).
    pub q_start: Modal,
    /// `disturbance`: the code of the built-in disturbance profile (0 none), checked at
    /// initialization.
    pub disturbance: i32,
    /// `d0`: the amplitude of the built-in disturbance profile (N m).
    pub disturbance_amplitude: f64,
    /// `integrator`: the code of the internal integrator ([`crate::variables::integrator_code`]),
    /// checked at initialization.
    pub integrator: i32,
    /// `max_substep`: the largest internal substep (s); 0 chooses it from the mode count.
    pub max_substep: f64,
}

/// The arm's state with the outputs a verifier reads at every communication point
/// (docs/model.md, section 'Outputs'), which are functions of the state (and the constant
/// arm model) alone: computed once whenever the state is set ([`ObservedState::of`]: by
/// initialization, each step, `fmi2SetContinuousStates` and a restored FMU state), so that a
/// Get reads them as fields. `repr(C)`, in the order the master reads them (the state block,
/// `w_tip`, `m_eff`, `M_theta_theta`, `M_theta_q1`, `M_q1q1`, `elastic_energy`), so that a
/// Get of all of them copies one block. The fields are written by [`ObservedState::of`]
/// only (the variable table reads them in place); all 0 before initialization.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub(crate) struct ObservedState {
    /// The arm's state (docs/model.md, section 'Plant').
    pub(crate) state: ArmState,
    /// Tip deflection `w_tip = phi(L)^T q` (m).
    pub(crate) w_tip: f64,
    /// Effective inertia `m_eff = I0 + q^T D q - bv^T Mee^-1 bv` (kg m^2).
    pub(crate) m_eff: f64,
    /// Mass-matrix entry `M_thth = I0 + q^T D q` (kg m^2).
    pub(crate) m_theta_theta: f64,
    /// Mass-matrix entry `M_theta_q1 = bv[1]` (kg m), a constant of the arm.
    pub(crate) m_theta_q1: f64,
    /// Mass-matrix entry `M_q1q1 = Mee[1,1]` (kg), a constant of the arm.
    pub(crate) m_q1q1: f64,
    /// Elastic energy `E_el = 1/2 q^T K q + 1/2 qd^T Mee qd` (J).
    pub(crate) elastic_energy: f64,
}

impl ObservedState {
    /// `state` with its outputs for `arm`.
    pub(crate) fn of(arm: &ArmModel, state: ArmState) -> Self {
        let mut observed = ObservedState {
            state,
            ..ObservedState::default()
        };
        observed.compute_outputs(arm);
        observed
    }

    /// Changes the state in place by `change` (an integration step) and, when every component
    /// of the new state is finite, computes its outputs and returns what `change` returned;
    /// otherwise puts the state from before back (with its outputs, which were not touched)
    /// and returns `None`.
    #[inline(always)]
    pub(crate) fn change_if_finite<R>(
        &mut self,
        arm: &ArmModel,
        change: impl FnOnce(&mut ArmState) -> R,
    ) -> Option<R> {
        let before = self.state;
        let result = change(&mut self.state);
        if !all_finite(&self.state) {
            self.state = before;
            return None;
        }
        self.compute_outputs(arm);
        Some(result)
    }

    /// The outputs of the state for `arm` ([`ArmModel::observed_outputs`]: the bits of the
    /// single outputs of `ArmModel`).
    #[inline(always)]
    fn compute_outputs(&mut self, arm: &ArmModel) {
        let outputs = arm.observed_outputs(&self.state);
        self.w_tip = outputs.w_tip;
        self.m_eff = outputs.m_eff;
        self.m_theta_theta = outputs.m_theta_theta;
        self.m_theta_q1 = arm.bv()[0];
        self.m_q1q1 = arm.mee()[0][0];
        self.elastic_energy = outputs.elastic_energy;
    }

    /// `state` with its outputs for `arm`, or with outputs 0 before initialization (no arm).
    pub(crate) fn of_initialized(arm: Option<&ArmModel>, state: ArmState) -> Self {
        match arm {
            Some(arm) => Self::of(arm, state),
            None => ObservedState {
                state,
                ..ObservedState::default()
            },
        }
    }
}

/// Whether every component of `s` is finite: `x - x` is +0 for a finite `x` and NaN for an
/// infinity or a NaN, so the sums (two lanes side by side, the components in pairs) are 0
/// exactly when every component is finite, found without a branch per component.
#[allow(clippy::eq_op)] // `x - x` is the finiteness test, not a zero
#[inline(always)]
fn all_finite(s: &ArmState) -> bool {
    let pairs = [
        [s.q[0], s.q[1]],
        [s.q[2], s.q[3]],
        [s.q_dot[0], s.q_dot[1]],
        [s.q_dot[2], s.q_dot[3]],
    ];
    let mut lanes = [s.theta - s.theta, s.theta_dot - s.theta_dot];
    for [a, b] in pairs {
        lanes[0] += a - a;
        lanes[1] += b - b;
    }
    lanes[0] + lanes[1] == 0.0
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
    /// The state and the outputs read at every communication point, computed when it is set.
    pub(crate) observed: ObservedState,
    /// The `tau_d_total` output: `tau_d` plus the built-in profile at the end of the last step
    /// (at the start time before the first). The outputs other than those of `observed` are
    /// functions of the state alone and are computed when read.
    pub(crate) tau_d_total: f64,
    /// Model Exchange: the time of the last `fmi2SetTime`, at which the derivatives evaluate
    /// the built-in profile (unused in Co-Simulation; the layer sets it again after a restored
    /// FMU state, so it is not serialized).
    time: f64,
    /// The last communication step size and its substep count
    /// ([`integrator::substep_count`] with `settings.max_substep`), so that a master stepping
    /// with one size does not compute the count again at every step; a size that differs
    /// computes its own. Only a count within [`MAX_SUBSTEPS_PER_STEP`] is kept, so that a
    /// step of the kept size needs no test of it. Reset wherever `settings` is set
    /// (initialization).
    last_step: StepSubsteps,
}

/// A communication step size and its number of substeps.
#[derive(Clone, Copy, Debug)]
struct StepSubsteps {
    step: f64,
    substeps: u64,
}

impl StepSubsteps {
    /// No step yet: NaN equals no step size.
    const NONE: StepSubsteps = StepSubsteps {
        step: f64::NAN,
        substeps: 0,
    };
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
            observed: ObservedState::default(),
            tau_d_total: 0.0,
            time: 0.0,
            last_step: StepSubsteps::NONE,
        }
    }

    /// The arm model, once initialized.
    pub fn arm(&self) -> Option<&ArmModel> {
        self.arm.as_ref()
    }

    /// The arm's state at the last communication point (rad, rad/s, m, m/s).
    pub fn state(&self) -> &ArmState {
        &self.observed.state
    }

    /// Sets the state, and with it the outputs computed from it ([`ObservedState`]).
    pub(crate) fn set_state(&mut self, state: ArmState) {
        self.observed = ObservedState::of_initialized(self.arm.as_ref(), state);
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
            .map_or(0.0, |arm| output(arm, &self.observed.state))
    }

    /// The substep count of a step size other than the last ([`integrator::substep_count`]
    /// with `settings.max_substep`), kept for the next steps of that size; a count above
    /// [`MAX_SUBSTEPS_PER_STEP`] is refused (and not kept, so that the next step of the size
    /// is refused again), and so is a ratio `h / max_substep` that overflows to infinity (a
    /// huge `h` or a subnormal `max_substep`), for which `substep_count` answers 1.
    #[inline(never)]
    fn substeps_of_new_size(&mut self, step: f64) -> Result<u64, Box<ModelError>> {
        let substeps = integrator::substep_count(step, self.settings.max_substep);
        let countable = (step / self.settings.max_substep).is_finite();
        if substeps > MAX_SUBSTEPS_PER_STEP || !countable {
            // The count itself carries the rounding guard of `substep_count`; the message
            // states the ratio, which is what the user set.
            let needed = (step / self.settings.max_substep).abs().ceil();
            return Err(Box::new(ModelError::Error(format!(
                "fmi2DoStep: communicationStepSize = {step:?} with max_substep = {:?} needs {needed:e} \
                 substeps, more than the {MAX_SUBSTEPS_PER_STEP:e} one step may take",
                self.settings.max_substep
            ))));
        }
        self.last_step = StepSubsteps { step, substeps };
        Ok(substeps)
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
                "parameter max_substep = {:?} must be 0 (automatic) or positive and finite",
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
        self.observed = ObservedState::of(
            &arm,
            ArmState {
                theta: p.theta_start,
                theta_dot: p.theta_dot_start,
                q,
                q_dot: [0.0; MAX_MODES],
            },
        );
        self.settings = settings;
        self.last_step = StepSubsteps::NONE;
        self.profile = profile;
        self.tau_d_total = self.tau_d_total_at(start_time);
        self.arm = Some(arm);
        Ok(())
    }

    /// Integrates the equations of motion (docs/model.md, section 'Equations of motion') from
    /// `current_time` to exactly `current_time + step` with
    /// `u` and `tau_d` held and the built-in profile evaluated at every stage; the substep
    /// count is computed once, for the limit and for the integrator, and kept while the step
    /// size repeats. The new state, with its
    /// outputs, replaces the old one only when every component of it is finite.
    fn do_step(&mut self, current_time: f64, step: f64) -> StepResult {
        let substeps = if step == self.last_step.step {
            self.last_step.substeps
        } else {
            self.substeps_of_new_size(step)?
        };
        let Some(arm) = self.arm.as_ref() else {
            return Err(Box::new(ModelError::Error(
                "fmi2DoStep: the plant was not initialized".into(),
            )));
        };
        let held = self.u + self.tau_d;
        let method = self.settings.method;
        let (profile, tau_d) = (&self.profile, self.tau_d);
        let end = current_time + step;
        // One torque closure per case, as the native loop builds them, so that no stage of the
        // integrator asks whether there is a built-in disturbance: `u + tau_d + d(t)` with the
        // profile, `u + tau_d + 0` without (the sum of `tau_d_total_at`, to the bit); the
        // `tau_d_total` at the step's end is that of `tau_d_total_at` in the same case.
        let stepped = self.observed.change_if_finite(arm, |state| match profile {
            Some(profile) => {
                let torque = |t| held + profile.torque(t);
                integrator::advance_in_substeps(
                    arm,
                    state,
                    current_time,
                    step,
                    substeps,
                    &torque,
                    method,
                );
                tau_d + profile.torque(end)
            }
            None => {
                integrator::advance_in_substeps(
                    arm,
                    state,
                    current_time,
                    step,
                    substeps,
                    &|_| held + 0.0,
                    method,
                );
                tau_d + 0.0
            }
        });
        let Some(tau_d_total) = stepped else {
            return Err(Box::new(ModelError::Discard(format!(
                "fmi2DoStep: the state became non-finite between t = {current_time:?} and t = {end:?}; \
                 reduce max_substep or the communication step"
            ))));
        };
        self.tau_d_total = tau_d_total;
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
        let s = &self.observed.state;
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
            restored.set_state(state);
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
    use fmi2_export::definition::ModelBox;
    use fmi2_export::instance::fresh_model;
    use fmi2_export::ValueReference;
    use std::any::Any;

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

    /// The master's read order of the plant at every communication point (the state, then the
    /// observed outputs).
    const OBSERVED: [ValueReference; 16] = [
        vr::THETA,
        vr::THETA_DOT,
        vr::Q_1,
        vr::Q_2,
        vr::Q_3,
        vr::Q_4,
        vr::Q_DOT_1,
        vr::Q_DOT_2,
        vr::Q_DOT_3,
        vr::Q_DOT_4,
        vr::W_TIP,
        vr::M_EFF,
        vr::M_THETA_THETA,
        vr::M_THETA_Q1,
        vr::M_Q1_Q1,
        vr::ELASTIC_ENERGY,
    ];

    /// Asserts that the outputs kept with the state are those `ArmModel` computes from the
    /// state now, to the bit, read value by value and by the plan of [`OBSERVED`] (one block,
    /// read in place); returns them.
    fn assert_outputs_of_the_state(plant: &dyn Model, when: &str) -> [f64; 16] {
        let fmu = (plant as &dyn Any)
            .downcast_ref::<PlantFmu>()
            .expect("a plant");
        let arm = fmu.arm().expect("initialized");
        let s = *fmu.state();
        let mut expected = [0.0; 16];
        expected[..2].copy_from_slice(&[s.theta, s.theta_dot]);
        expected[2..6].copy_from_slice(&s.q);
        expected[6..10].copy_from_slice(&s.q_dot);
        expected[10..].copy_from_slice(&[
            arm.tip_deflection(&s.q),
            arm.m_eff(&s.q),
            arm.m_theta_theta(&s.q),
            arm.bv()[0],
            arm.mee()[0][0],
            arm.elastic_energy(&s),
        ]);
        let bits = |values: &[f64]| values.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let one_by_one: Vec<f64> = OBSERVED
            .iter()
            .map(|&v| plant.get_real(v).expect("declared"))
            .collect();
        assert_eq!(
            bits(&one_by_one),
            bits(&expected),
            "{when}: Get value by value"
        );
        let positions: Vec<u32> = OBSERVED
            .iter()
            .enumerate()
            .map(|(hint, &v)| plant.real_accessor(v, hint).expect("declared"))
            .collect();
        let plan = plant.real_plan(&positions, false).expect("a plan");
        assert_eq!(plan.pieces(), (1, 0, 0), "one block");
        // The layer reads a plan in place from the model it keeps in a `ModelBox`.
        let kept = ModelBox::new(Box::new(fmu.clone()));
        let mut by_plan = [0.0; 16];
        assert_eq!(plan.read_in_place(&kept, &mut by_plan), Some(Ok(())));
        assert_eq!(bits(&by_plan), bits(&expected), "{when}: Get by the plan");
        expected
    }

    #[test]
    fn the_outputs_kept_with_the_state_follow_every_change_of_the_state() {
        for n_modes in 1..=4 {
            let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
            assert!(plant.set_integer(vr::N_MODES, n_modes));
            for (v, value) in [
                (vr::THETA_DOT_START, 0.3),
                (vr::Q_START_1, 1e-3),
                (vr::Q_START_2, -2e-4),
                (vr::M_P, 0.01),
                (vr::U, 0.02),
            ] {
                assert!(plant.set_real(v, value));
            }
            plant.initialize(0.0).expect("valid parameters");
            let mut seen = vec![assert_outputs_of_the_state(plant.as_ref(), "initialized")];
            for k in 0..3 {
                let t = f64::from(k) * 1e-3;
                assert_eq!(plant.do_step(t, 1e-3), Ok(()));
                seen.push(assert_outputs_of_the_state(plant.as_ref(), "stepped"));
            }
            let mut saved = StateWriter::new();
            plant.serialize_state(&mut saved);
            let saved = saved.into_bytes();
            let continuous = plant.continuous_mut().expect("Model Exchange");
            let x: Vec<f64> = (0..10).map(|i| 1e-3 * f64::from(i) - 2e-3).collect();
            continuous.set_continuous_states(&x);
            seen.push(assert_outputs_of_the_state(plant.as_ref(), "states set"));
            plant
                .deserialize_state(&mut StateReader::new(&saved))
                .expect("restored");
            let restored = assert_outputs_of_the_state(plant.as_ref(), "restored");
            assert_eq!(
                restored.map(f64::to_bits),
                seen[3].map(f64::to_bits),
                "the saved state"
            );
            seen.push(restored);
            // Each change moved the state-dependent outputs (`w_tip`, `m_eff`, `M_thth`,
            // `E_el`), so a value left from before a change would have been seen above.
            for pair in seen[..5].windows(2) {
                for i in [10, 11, 12, 15] {
                    assert_ne!(pair[0][i], pair[1][i], "N = {n_modes}, output {i}");
                }
            }
        }
    }

    #[test]
    fn each_step_size_takes_its_own_substep_count() {
        let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
        assert!(plant.set_real(vr::THETA_DOT_START, 0.3));
        assert!(plant.set_real(vr::U, 0.02));
        plant.initialize(0.0).expect("valid parameters");
        let fmu = (plant.as_ref() as &dyn Any)
            .downcast_ref::<PlantFmu>()
            .expect("a plant");
        let arm = fmu.arm().expect("initialized").clone();
        let settings = fmu.settings;
        let mut expected = *fmu.state();
        // One substep for 1e-4 s (the default for one mode), three for 3e-4 s, in turns.
        let mut t = 0.0;
        for step in [1e-4, 1e-4, 3e-4, 3e-4, 1e-4, 3e-4] {
            assert_eq!(plant.do_step(t, step), Ok(()));
            integrator::advance(&arm, &mut expected, t, step, &|_| 0.02 + 0.0, &settings);
            t += step;
            let got = plant.get_real(vr::THETA_DOT).expect("declared");
            assert_eq!(got.to_bits(), expected.theta_dot.to_bits(), "h = {step}");
        }
        assert_eq!(integrator::substep_count(3e-4, settings.max_substep), 3);
    }

    #[test]
    fn a_step_to_a_non_finite_state_keeps_the_state_and_its_outputs() {
        let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
        assert!(plant.set_real(vr::Q_START_1, 1e-3));
        assert!(plant.set_real(vr::U, f64::MAX));
        plant.initialize(0.0).expect("valid parameters");
        let before = assert_outputs_of_the_state(plant.as_ref(), "initialized");
        match plant.do_step(0.0, 1.0).map_err(|e| *e) {
            Err(ModelError::Discard(message)) => assert!(
                message.contains("between t = 0.0 and t = 1.0;"),
                "{message}"
            ),
            other => panic!("{other:?}"),
        }
        let after = assert_outputs_of_the_state(plant.as_ref(), "discarded");
        assert_eq!(after.map(f64::to_bits), before.map(f64::to_bits));
    }

    #[test]
    fn the_substep_limit_message_states_the_ratio_the_user_set() {
        let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
        assert!(plant.set_real(vr::MAX_SUBSTEP, 1e-4));
        plant.initialize(0.0).expect("valid parameters");
        match plant.do_step(0.0, 1e6).map_err(|e| *e) {
            Err(ModelError::Error(message)) => {
                assert!(message.contains("needs 1e10 substeps"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_step_needing_too_many_substeps_is_refused_at_once() {
        // The last three need more substeps than an f64 counts (the ratio overflows).
        for (step, max_substep) in [
            (1e7, 1e-4 / 3.0),
            (1e300, 1e-4 / 3.0),
            (1e-4, 1e-300),
            (1e306, 1e-4),
            (f64::MAX, 1e-4),
            (1e-4, 5e-324),
        ] {
            let mut plant = fresh_model(&DEFINITION).expect("start values accepted");
            assert!(plant.set_real(vr::MAX_SUBSTEP, max_substep));
            plant.initialize(0.0).expect("valid parameters");
            let started = std::time::Instant::now();
            match plant.do_step(0.0, step).map_err(|e| *e) {
                Err(ModelError::Error(message)) => {
                    assert!(message.contains("communicationStepSize"), "{message}");
                    assert!(message.contains("max_substep"), "{message}");
                    assert!(message.contains("than the 1e7 one step"), "{message}");
                    // The values in the shortest form that reads back exactly, not in hundreds
                    // of decimal digits.
                    let (h, max) = (format!("= {step:?} "), format!("= {max_substep:?} "));
                    assert!(message.contains(&h) && message.contains(&max), "{message}");
                    assert!(message.len() < 200, "{message}");
                }
                other => panic!("h = {step:e}, max_substep = {max_substep:e}: {other:?}"),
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
