//! The FuzzyTSMC model behind the FMI layer: a thin map from value references to the
//! `tsmc-control` controller, which holds all of the behaviour (docs/model.md, sections
//! 'Trajectories and disturbance' to 'Fuzzy scheduler').

use fmi2_export::definition::{Model, ModelError, StepResult};
use fmi2_export::state::{StateReader, StateWriter};
use tsmc_control::{
    Controller, ControllerError, ControllerParameters, ExternalReference, Law, Measurement,
    Outputs, TrajectoryKind, STATE_WORDS, TIP_RATE_MODES_REASON,
};

use crate::variables::trajectory_code;

/// Integer parameters kept as set, checked at initialization.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Codes {
    pub(crate) law: i32,
    pub(crate) nominal_n_modes: i32,
    pub(crate) trajectory: i32,
}

/// The outputs a co-simulation master reads at every communication point, `theta_d` to `band`
/// of [`Outputs`] in its order (the cosim-runner's verifier reads them in that order), and the
/// two after them there, `theta_d_ddot` and `e` (the cosim-runner's result rows record `e`),
/// copied from the controller's own after each step: `repr(C)`, so that a Get of them reads
/// one block in place, and 104 bytes, which the compiler copies inline (the 176 of all the
/// outputs it copied with a call of `memcpy`). The variable table reads the other outputs
/// from the controller ([`ControllerFmu::output`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub(crate) struct ObservedOutputs {
    /// Reference angle `theta_d` (rad).
    pub(crate) theta_d: f64,
    /// Reference rate `theta_d_dot` (rad/s).
    pub(crate) theta_d_dot: f64,
    /// Hub torque `u` to hold over the next step (N m).
    pub(crate) u: f64,
    /// Surface exponent `p` in use (filter state).
    pub(crate) p: f64,
    /// Reaching exponent `r`.
    pub(crate) r: f64,
    /// Nominal effective inertia `m_hat` (kg m^2).
    pub(crate) m_hat: f64,
    /// Sliding variable `s` (rad/s).
    pub(crate) s: f64,
    /// Lyapunov function `V`.
    pub(crate) v: f64,
    /// Paper law: second sliding variable `s_2` (m/s).
    pub(crate) s2: f64,
    /// Paper law: the torque `tau_2` not applied (N).
    pub(crate) tau2_unapplied: f64,
    /// The band outside which `V` is claimed to decrease (rad/s).
    pub(crate) band: f64,
    /// Reference acceleration `theta_d_ddot` (rad/s^2).
    pub(crate) theta_d_ddot: f64,
    /// Tracking error `e = theta - theta_d` (rad).
    pub(crate) e: f64,
}

impl ObservedOutputs {
    /// The observed ones of `outputs` (their units those of [`Outputs`]).
    #[inline(always)]
    fn of(outputs: &Outputs) -> Self {
        ObservedOutputs {
            theta_d: outputs.theta_d,
            theta_d_dot: outputs.theta_d_dot,
            u: outputs.u,
            p: outputs.p,
            r: outputs.r,
            m_hat: outputs.m_hat,
            s: outputs.s,
            v: outputs.v,
            s2: outputs.s2,
            tau2_unapplied: outputs.tau2_unapplied,
            band: outputs.band,
            theta_d_ddot: outputs.theta_d_ddot,
            e: outputs.e,
        }
    }
}

/// One instance of the controller.
#[derive(Clone, Debug)]
pub struct ControllerFmu {
    pub(crate) parameters: ControllerParameters,
    pub(crate) codes: Codes,
    pub(crate) measurement: Measurement,
    pub(crate) external: ExternalReference,
    /// Built at initialization from the parameters (which it validates).
    controller: Option<Controller>,
    /// The outputs read at every communication point, those of `controller` (0 before
    /// initialization).
    pub(crate) observed: ObservedOutputs,
}

/// The FMU's name of a `tsmc-control` parameter field (`"e1"` is `E1`, `"nominal.length"` is
/// `nominal.L`), from the variable table's declarations; a field the table does not declare
/// keeps its name.
fn variable_name(field: &str) -> String {
    ControllerFmu::variable_of_field(&format!("parameters.{field}"))
        .map_or_else(|| field.to_string(), str::to_string)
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
        ControllerError::TipRateModes { n_modes } => format!(
            "parameter nominal.n_modes = {n_modes} is invalid with law = 2 (tip-rate): \
             {TIP_RATE_MODES_REASON}; set nominal.n_modes = 1"
        ),
    };
    ModelError::Error(message)
}

impl ControllerFmu {
    /// A controller with placeholder values: the layer applies the table's start values next,
    /// the only defaults of the FMU (`crate::variables`).
    pub fn new() -> Self {
        ControllerFmu {
            parameters: ControllerParameters::default(),
            codes: Codes::default(),
            measurement: Measurement::default(),
            external: ExternalReference::default(),
            controller: None,
            observed: ObservedOutputs::default(),
        }
    }

    /// An output of the last `initialize` or step, taken by `field` from the controller's own
    /// ([`Controller::outputs`]); 0 before initialization, as every output.
    #[inline]
    pub(crate) fn output(&self, field: impl Fn(&Outputs) -> f64) -> f64 {
        self.controller
            .as_ref()
            .map_or(0.0, |controller| field(controller.outputs()))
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
    /// Validates the parameters (an error names the FMU variable at fault), refuses the
    /// tip-rate law with more than one modelled mode
    /// ([`ControllerParameters::check_tip_rate_design`]), and computes `u` and every output at
    /// the start time from the inputs at the start time.
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError> {
        let parameters = self.decoded_parameters()?;
        parameters
            .check_tip_rate_design()
            .map_err(|e| parameter_error(&e))?;
        let mut controller = Controller::new(parameters).map_err(|e| parameter_error(&e))?;
        let outputs = controller.initialize(start_time, &self.measurement, &self.external);
        self.observed = ObservedOutputs::of(&outputs);
        self.controller = Some(controller);
        Ok(())
    }

    /// The sampled-data step of `tsmc-control`: the inputs are the plant at `tc + h`; `u` is for
    /// `tc + h`. The observed outputs are copied from the controller's own
    /// ([`Controller::outputs`]), not from the copy `step` returns (which, inlined, the
    /// compiler copied whole first).
    fn do_step(&mut self, current_time: f64, step: f64) -> StepResult {
        let Some(controller) = self.controller.as_mut() else {
            return Err(Box::new(ModelError::Error(
                "fmi2DoStep: the controller was not initialized".into(),
            )));
        };
        let _ = controller.step(current_time, step, &self.measurement, &self.external);
        self.observed = ObservedOutputs::of(controller.outputs());
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    /// The variables of the table, then the controller's own state if it is initialized.
    fn serialize_state(&self, out: &mut StateWriter) {
        self.write_variables(out);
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
        restored.read_variables(input)?;
        if input.bool()? {
            let mut words = [0.0; STATE_WORDS];
            input.f64s(&mut words)?;
            let parameters = restored.decoded_parameters()?;
            let mut controller = Controller::new(parameters).map_err(|e| parameter_error(&e))?;
            controller
                .set_from_words(&words)
                .map_err(|e| parameter_error(&e))?;
            restored.observed = ObservedOutputs::of(controller.outputs());
            restored.controller = Some(controller);
        }
        *self = restored;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::vr;
    use fmi2_export::VariableAccess;

    /// The outputs a co-simulation master reads at every communication point, in the order the
    /// cosim-runner's verifier reads them (`CONTROLLER_SIGNALS` of its `master::observe`).
    const READ_EVERY_STEP: [u32; 11] = [
        vr::THETA_D,
        vr::THETA_D_DOT,
        vr::U,
        vr::P,
        vr::R,
        vr::M_HAT,
        vr::S,
        vr::V,
        vr::S2,
        vr::TAU2_UNAPPLIED,
        vr::BAND,
    ];

    #[test]
    fn every_output_is_the_controllers_own_after_initialization_and_each_step() {
        let mut model =
            fmi2_export::instance::fresh_model(&crate::DEFINITION).expect("start values accepted");
        let any: &mut dyn std::any::Any = &mut *model;
        let fmu = any
            .downcast_mut::<ControllerFmu>()
            .expect("a ControllerFmu");
        fmu.measurement.theta = 0.01;
        fmu.measurement.w_tip = 1e-4;
        fmu.initialize(0.0).expect("valid parameters");
        for k in 0..=20u32 {
            if k > 0 {
                fmu.measurement.theta = 0.01 * f64::from(k).cos();
                fmu.measurement.theta_dot = 0.1 * f64::from(k).sin();
                fmu.measurement.w_tip = 1e-4 * f64::from(k).sin();
                let h = 1e-3;
                assert_eq!(fmu.do_step(f64::from(k - 1) * h, h), Ok(()));
            }
            let o = *fmu.controller.as_ref().expect("initialized").outputs();
            for (output, expected) in [
                (vr::U, o.u),
                (vr::THETA_D, o.theta_d),
                (vr::THETA_D_DOT, o.theta_d_dot),
                (vr::THETA_D_DDOT, o.theta_d_ddot),
                (vr::E, o.e),
                (vr::E_DOT, o.e_dot),
                (vr::S, o.s),
                (vr::V, o.v),
                (vr::P, o.p),
                (vr::R, o.r),
                (vr::ALPHA, o.alpha),
                (vr::N, o.n),
                (vr::M_HAT, o.m_hat),
                (vr::S2, o.s2),
                (vr::TAU2_UNAPPLIED, o.tau2_unapplied),
                (vr::P_FUZZY, o.p_scheduled),
                (vr::BAND, o.band),
                (vr::K_ROBUST, o.k_robust),
            ] {
                let got = fmu.get_real(output).expect("an output");
                assert_eq!(got.to_bits(), expected.to_bits(), "step {k}, vr {output}");
            }
        }
    }

    #[test]
    fn the_outputs_read_at_every_step_are_one_block_read_in_place_in_their_order() {
        let mut controller = ControllerFmu::new();
        controller.observed = ObservedOutputs {
            theta_d: 1.0,
            theta_d_dot: 2.0,
            u: 3.0,
            p: 4.0,
            r: 5.0,
            m_hat: 6.0,
            s: 7.0,
            v: 8.0,
            s2: 9.0,
            tau2_unapplied: 10.0,
            band: 11.0,
            ..ObservedOutputs::default()
        };
        let positions: Vec<u32> = READ_EVERY_STEP
            .iter()
            .map(|&v| controller.real_accessor(v, 0).expect("an output"))
            .collect();
        let plan = controller.real_plan(&positions, false).expect("a plan");
        assert_eq!(plan.pieces(), (1, 0, 0), "one block, no single field");
        let mut out = [0.0; 11];
        assert_eq!(controller.read_reals(&plan, &mut out), Ok(()));
        assert_eq!(
            out,
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0]
        );
    }
}
