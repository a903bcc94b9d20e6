//! [`Conformance`]: the generic checks of the FMI 2.0 Co-Simulation rules (states, arguments,
//! values, steps, FMU states) that need no knowledge of the model, run through the C ABI against
//! any `&'static` [`FmuDefinition`] built on fmi2-export. The checks themselves live by job in
//! the private modules `wrong_state`, `bad_arguments` and `bit_runs`;
//! this module holds what they share.

use fmi2_export::sys::fmi2Status::{self, fmi2Error};
use fmi2_export::{Causality, FmuDefinition, ValueReference, VariableType};

use crate::harness::TestInstance;

/// Sets the inputs of an instance before `fmi2DoStep(tc, h)`; called with `tc`.
pub type InputSchedule<'a> = &'a (dyn Fn(&TestInstance, f64) -> Result<(), String> + Sync);

/// Puts an instance in the instantiated state into one whose `fmi2ExitInitializationMode`
/// fails (typically by setting an invalid parameter), to reach the error state.
pub type Breaker<'a> = &'a (dyn Fn(&TestInstance) -> Result<(), String> + Sync);

/// The generic input signal: every Real input `i` (in table order) is set to
/// `start + a sin((i + 1) 50 rad/s * tc)` with `a = 1e-3 max(|start|, 1)`, so that every input
/// changes from step to step and stays small.
pub fn generic_inputs(instance: &TestInstance, tc: f64) -> Result<(), String> {
    let inputs = instance
        .definition()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input);
    for (i, v) in inputs.enumerate() {
        if let VariableType::Real { start, .. } = v.kind {
            let start = start.unwrap_or(0.0);
            let amplitude = 1e-3 * start.abs().max(1.0);
            let omega = 50.0 * (i as f64 + 1.0);
            instance.set_real(v.name, start + amplitude * (omega * tc).sin())?;
        }
    }
    Ok(())
}

/// What [`Conformance::run`] exercises and how.
pub struct Conformance<'a> {
    /// The FMU under test.
    pub definition: &'static FmuDefinition,
    /// Sets the inputs before each step ([`generic_inputs`] by default).
    pub input_schedule: InputSchedule<'a>,
    /// Communication step of the runs (default: the default experiment's step size).
    pub step_size: f64,
    /// Number of steps of each run (default 40).
    pub steps: u32,
    /// The Real parameter scaled by 1.1 in the second of the two independent instances; `None`
    /// picks the first Real parameter with a nonzero start value.
    pub varied_parameter: Option<&'a str>,
    /// How to reach the error state; without it the error state is left out of the
    /// wrong-state matrix.
    pub break_initialization: Option<Breaker<'a>>,
}

/// Runs [`Conformance::run`] with the defaults of [`Conformance::new`] and `input_schedule`.
pub fn run_conformance(
    definition: &'static FmuDefinition,
    input_schedule: InputSchedule<'_>,
) -> Vec<String> {
    Conformance {
        input_schedule,
        ..Conformance::new(definition)
    }
    .run()
}

impl<'a> Conformance<'a> {
    /// Generic inputs, the default step size, 40 steps, the first nonzero Real parameter varied,
    /// no error state.
    pub fn new(definition: &'static FmuDefinition) -> Conformance<'static> {
        Conformance {
            definition,
            input_schedule: &generic_inputs,
            step_size: definition.default_experiment.step_size,
            steps: 40,
            varied_parameter: None,
            break_initialization: None,
        }
    }

    /// Every problem found, each naming the check, the function and the values; empty when the
    /// FMU passes: the wrong-state matrix, bad arguments (NULL, unknown value references,
    /// non-finite values, bad step sizes and communication points), extreme parameter and
    /// input values that must not make the model panic, exact step ends, two
    /// instances with different parameters interleaved and on two threads, save/restore and
    /// serialize/deserialize, and reset; for a table with state derivatives also the Model
    /// Exchange wrong-state matrix, its bad arguments and the state vector's agreement with the
    /// variables.
    pub fn run(&self) -> Vec<String> {
        let mut problems = Vec::new();
        problems.extend(self.wrong_states());
        for (check, result) in [
            ("bad arguments", self.bad_arguments()),
            ("extreme values", self.extreme_values()),
            ("step ends", self.step_ends()),
            ("independent instances", self.independent_instances()),
            ("save and restore", self.save_and_restore()),
            ("reset", self.reset_and_rerun()),
        ] {
            if let Err(problem) = result {
                problems.push(format!("{check}: {problem}"));
            }
        }
        if !self.state_vector().0.is_empty() {
            problems.extend(self.model_exchange_wrong_states());
            for (check, result) in [
                (
                    "model exchange bad arguments",
                    self.model_exchange_bad_arguments(),
                ),
                (
                    "model exchange state vector",
                    self.model_exchange_state_vector(),
                ),
            ] {
                if let Err(problem) = result {
                    problems.push(format!("{check}: {problem}"));
                }
            }
        }
        problems
    }

    /// The start time of the default experiment.
    pub(crate) fn start(&self) -> f64 {
        self.definition.default_experiment.start_time
    }

    /// A new instance of the definition, called `name`.
    pub(crate) fn instance(&self, name: &str) -> Result<TestInstance, String> {
        TestInstance::new(self.definition, name)
    }

    /// The value references recorded after each step: Real and Integer outputs.
    pub(crate) fn outputs(&self) -> (Vec<ValueReference>, Vec<ValueReference>) {
        let outputs = self
            .definition
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output);
        let (mut reals, mut integers) = (Vec::new(), Vec::new());
        for v in outputs {
            match v.kind {
                VariableType::Real { .. } => reals.push(v.value_reference),
                VariableType::Integer { .. } => integers.push(v.value_reference),
                VariableType::Boolean { .. } => {}
            }
        }
        (reals, integers)
    }

    /// Checks that `status` is fmi2Error with exactly one error line containing every needle.
    pub(crate) fn refused(
        instance: &TestInstance,
        status: fmi2Status,
        what: &str,
        needles: &[&str],
    ) -> Result<(), String> {
        let errors = instance.take_errors();
        let named =
            matches!(errors.as_slice(), [line] if needles.iter().all(|n| line.message.contains(n)));
        if status == fmi2Error && named {
            Ok(())
        } else {
            Err(format!(
                "{what} returned {status:?} with {errors:?}; expected fmi2Error and one error line containing {needles:?}"
            ))
        }
    }
}
