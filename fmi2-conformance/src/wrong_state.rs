//! The wrong-state matrix: every state-dependent call in every state the standard's state
//! machine reaches, allowed ones succeeding and refused ones refused with one error line.

use std::ptr;

use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::{fmi2Error, fmi2OK};
use fmi2_export::sys::*;
use fmi2_export::{Causality, VariableType};

use crate::harness::TestInstance;
use crate::suite::Conformance;

/// States the wrong-state matrix drives an instance into.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reach {
    Instantiated,
    Initialization,
    StepComplete,
    Terminated,
    /// The error state, entered by a refused negative step.
    Error,
    /// The error state, entered by a failure of the model (`break_initialization`).
    ModelError,
}

/// One state-dependent call with valid arguments: the states where FMI 2.0 allows it, and the
/// states where the standard leaves room (debug reads after an error) and nothing is asserted.
struct Probe {
    name: &'static str,
    call: Box<dyn Fn(&TestInstance) -> fmi2Status>,
    allowed: &'static [Reach],
    unchecked: &'static [Reach],
}

impl Conformance<'_> {
    fn reach(&self, state: Reach) -> Result<Option<TestInstance>, String> {
        let instance = self.instance("wrong-state")?;
        match state {
            Reach::Instantiated => {}
            Reach::Initialization => {
                instance.expect_ok(instance.setup(self.start(), None), "fmi2SetupExperiment")?;
                instance.expect_ok(instance.enter(), "fmi2EnterInitializationMode")?;
            }
            Reach::StepComplete => instance.initialize(self.start())?,
            Reach::Terminated => {
                instance.initialize(self.start())?;
                instance.expect_ok(instance.terminate(), "fmi2Terminate")?;
            }
            Reach::Error => {
                // A refused negative step puts the instance into the error state (docs/fmi.md).
                instance.initialize(self.start())?;
                let status = instance.do_step(self.start(), -self.step_size);
                if status != fmi2Error {
                    return Err(format!(
                        "fmi2DoStep with a negative step returned {status:?}, not fmi2Error"
                    ));
                }
            }
            Reach::ModelError => {
                let Some(breaker) = self.break_initialization else {
                    return Ok(None);
                };
                breaker(&instance)?;
                instance.expect_ok(instance.setup(self.start(), None), "fmi2SetupExperiment")?;
                instance.expect_ok(instance.enter(), "fmi2EnterInitializationMode")?;
                let status = instance.exit();
                if status != fmi2Error {
                    return Err(format!(
                        "fmi2ExitInitializationMode after break_initialization returned {status:?}, not fmi2Error"
                    ));
                }
            }
        }
        instance.take_lines();
        Ok(Some(instance))
    }

    /// The call that must still succeed in `state` after a refused call changed nothing.
    fn still_usable(&self, instance: &TestInstance, state: Reach) -> Result<(), String> {
        let (status, what) = match state {
            Reach::Instantiated => (instance.setup(self.start(), None), "fmi2SetupExperiment"),
            Reach::Initialization => (instance.exit(), "fmi2ExitInitializationMode"),
            Reach::StepComplete => (instance.do_step(self.start(), self.step_size), "fmi2DoStep"),
            Reach::Terminated | Reach::Error | Reach::ModelError => (instance.reset(), "fmi2Reset"),
        };
        instance.expect_ok(status, what)
    }

    /// Every state-dependent call with valid arguments, and where it is allowed.
    fn probes(&self) -> Vec<Probe> {
        use Reach::*;
        const LIVE: &[Reach] = &[
            Instantiated,
            Initialization,
            StepComplete,
            Terminated,
            Error,
            ModelError,
        ];
        // The Get functions are allowed in the error state, for debugging (docs/fmi.md).
        const READABLE: &[Reach] = &[Initialization, StepComplete, Terminated, Error, ModelError];
        const SETTABLE: &[Reach] = &[Instantiated, Initialization, StepComplete];
        let (t0, h) = (self.start(), self.step_size);
        let first = |causality: Causality| {
            self.definition
                .variables
                .iter()
                .find(|v| v.causality == causality && matches!(v.kind, VariableType::Real { .. }))
        };
        let mut probes = vec![
            Probe {
                name: "fmi2SetupExperiment",
                call: Box::new(move |i| i.setup(t0, None)),
                allowed: &[Instantiated],
                unchecked: &[],
            },
            Probe {
                name: "fmi2EnterInitializationMode",
                call: Box::new(TestInstance::enter),
                allowed: &[Instantiated],
                unchecked: &[],
            },
            Probe {
                name: "fmi2ExitInitializationMode",
                call: Box::new(TestInstance::exit),
                allowed: &[Initialization],
                unchecked: &[],
            },
            Probe {
                name: "fmi2DoStep",
                call: Box::new(move |i| i.do_step(t0, h)),
                allowed: &[StepComplete],
                unchecked: &[],
            },
            Probe {
                name: "fmi2Terminate",
                call: Box::new(TestInstance::terminate),
                allowed: &[StepComplete],
                unchecked: &[],
            },
            Probe {
                name: "fmi2CancelStep",
                // SAFETY: a live component.
                call: Box::new(|i| unsafe { fmi2CancelStep(i.component()) }),
                allowed: &[],
                unchecked: &[],
            },
            Probe {
                name: "fmi2GetInteger",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2GetInteger(i.component(), ptr::null(), 0, ptr::null_mut())
                }),
                allowed: READABLE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2GetBoolean",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2GetBoolean(i.component(), ptr::null(), 0, ptr::null_mut())
                }),
                allowed: READABLE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2GetString",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2GetString(i.component(), ptr::null(), 0, ptr::null_mut())
                }),
                allowed: READABLE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2SetInteger",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2SetInteger(i.component(), ptr::null(), 0, ptr::null())
                }),
                allowed: SETTABLE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2SetBoolean",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2SetBoolean(i.component(), ptr::null(), 0, ptr::null())
                }),
                allowed: SETTABLE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2SetString",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2SetString(i.component(), ptr::null(), 0, ptr::null())
                }),
                allowed: SETTABLE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2GetFMUstate",
                // SAFETY: a live component and a slot holding NULL; a state it returns is freed.
                call: Box::new(|i| unsafe {
                    let mut state = ptr::null_mut();
                    let status = fmi2GetFMUstate(i.component(), &mut state);
                    if !state.is_null() && fmi2FreeFMUstate(i.component(), &mut state) != fmi2OK {
                        return fmi2Error;
                    }
                    status
                }),
                allowed: &[Instantiated, Initialization, StepComplete, Terminated],
                unchecked: &[],
            },
            Probe {
                name: "fmi2GetRealStatus",
                // SAFETY: a writable value.
                call: Box::new(|i| unsafe {
                    fmi2GetRealStatus(i.component(), fmi2LastSuccessfulTime, &mut 0.0)
                }),
                allowed: &[StepComplete],
                unchecked: &[Terminated, Error, ModelError],
            },
            Probe {
                name: "fmi2GetBooleanStatus",
                // SAFETY: a writable value.
                call: Box::new(|i| unsafe {
                    fmi2GetBooleanStatus(i.component(), fmi2Terminated, &mut 0)
                }),
                allowed: &[StepComplete],
                unchecked: &[Terminated, Error, ModelError],
            },
            Probe {
                name: "fmi2SetDebugLogging",
                // SAFETY: no categories.
                call: Box::new(|i| unsafe {
                    fmi2SetDebugLogging(i.component(), fmi2True, 0, ptr::null())
                }),
                allowed: LIVE,
                unchecked: &[],
            },
            Probe {
                name: "fmi2Reset",
                call: Box::new(TestInstance::reset),
                allowed: LIVE,
                unchecked: &[],
            },
        ];
        if let Some(output) = first(Causality::Output) {
            let vr = output.value_reference;
            probes.push(Probe {
                name: "fmi2GetReal",
                call: Box::new(move |i| i.get_real_vr(vr).0),
                allowed: READABLE,
                unchecked: &[],
            });
        }
        if let Some(input) = first(Causality::Input) {
            let vr = input.value_reference;
            let value = match input.kind {
                VariableType::Real { start, .. } => start.unwrap_or(0.0),
                _ => 0.0,
            };
            probes.push(Probe {
                name: "fmi2SetReal",
                call: Box::new(move |i| i.set_real_vr(vr, value)),
                allowed: SETTABLE,
                unchecked: &[],
            });
        }
        probes
    }

    /// Every probe in every reachable state: allowed calls succeed without an error message;
    /// refused calls return fmi2Error, log one error line that starts with the function's name
    /// (and in the error state names the earlier error), and leave the instance in its state.
    pub(crate) fn wrong_states(&self) -> Vec<String> {
        use Reach::*;
        let mut problems = Vec::new();
        for state in [
            Instantiated,
            Initialization,
            StepComplete,
            Terminated,
            Error,
            ModelError,
        ] {
            for probe in self.probes() {
                if probe.unchecked.contains(&state) {
                    continue;
                }
                let instance = match self.reach(state) {
                    Ok(Some(instance)) => instance,
                    Ok(None) => continue,
                    Err(problem) => {
                        problems.push(format!("wrong states: reaching {state:?}: {problem}"));
                        continue;
                    }
                };
                let status = (probe.call)(&instance);
                let errors = instance.take_errors();
                let at = format!("wrong states: {} in {state:?}", probe.name);
                if probe.allowed.contains(&state) {
                    if status != fmi2OK || !errors.is_empty() {
                        problems.push(format!(
                            "{at} returned {status:?}, expected fmi2OK: {errors:?}"
                        ));
                    }
                    continue;
                }
                if status != fmi2Error {
                    problems.push(format!("{at} returned {status:?}, expected fmi2Error"));
                }
                let in_error = matches!(state, Error | ModelError);
                match errors.as_slice() {
                    [line]
                        if line.message.starts_with(probe.name)
                            && (!in_error || line.message.contains("earlier error")) => {}
                    _ => problems.push(format!(
                        "{at}: expected one error line starting with {}{}, got {errors:?}",
                        probe.name,
                        if in_error {
                            " naming the earlier error"
                        } else {
                            ""
                        }
                    )),
                }
                if in_error && probe.name != "fmi2DoStep" {
                    // Still in the error state: a step is refused.
                    let status = instance.do_step(self.start(), self.step_size);
                    let errors = instance.take_errors();
                    if status != fmi2Error {
                        problems.push(format!(
                            "{at}: fmi2DoStep afterwards returned {status:?}, not fmi2Error: {errors:?}"
                        ));
                    }
                }
                if let Err(problem) = self.still_usable(&instance, state) {
                    problems.push(format!("{at}: not usable afterwards: {problem}"));
                }
            }
        }
        problems
    }
}
