//! FMI 2.0 Model Exchange (chapter 3) and the directional derivatives of both interfaces
//! (section 2.1.9), for a table with state derivatives ([`crate::Variable::derivative_of`]) and
//! a model with a [`ContinuousModel`].
//!
//! The state vector `x` is the list of continuous states in the order of the table's state
//! derivatives; `nx` of every call must be its length. The model has no event indicators and no
//! discrete states: `fmi2NewDiscreteStates` reports nothing to update and no next event time,
//! `fmi2CompletedIntegratorStep` never asks for event mode (`needsCompletedIntegratorStep =
//! "false"`). Time-dependent terms are evaluated at the time of `fmi2SetTime`.
//!
//! The ten Model Exchange functions are `extern "C"` functions of this module without a symbol
//! of their own: an FMU crate that offers Model Exchange exports them with
//! [`export_model_exchange!`](crate::export_model_exchange), so that a Co-Simulation-only FMU
//! built on the same layer exports the 34 Co-Simulation functions only.
#![allow(non_snake_case)]

use crate::definition::{BaseType, Causality, ContinuousModel, ValueReference};
use crate::exports::{guard, input, output, single};
use crate::fsm::{Call, FsmState};
use crate::instance::{Instance, Outcome, Refusal};
use crate::sys::*;

/// The unknowns and knowns of `fmi2GetDirectionalDerivative`, by role.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    State,
    Derivative,
    RealInput,
    RealOutput,
}

impl Instance {
    /// The model's [`ContinuousModel`], which a Model Exchange instance always has.
    pub(crate) fn continuous_mut(&mut self) -> Outcome<&mut dyn ContinuousModel> {
        self.model.continuous_mut().ok_or_else(|| {
            Refusal::error("the model offers no continuous-time interface (no state derivatives)")
        })
    }

    fn continuous(&self) -> Outcome<&dyn ContinuousModel> {
        self.model.continuous().ok_or_else(|| {
            Refusal::error("the model offers no continuous-time interface (no state derivatives)")
        })
    }

    /// The number of continuous states.
    pub fn state_count(&self) -> usize {
        self.states_vrs.len()
    }

    /// Refuses an `nx` (or `ni`) other than `expected`.
    fn check_count(&self, name: &str, given: usize, expected: usize, what: &str) -> Outcome {
        if given == expected {
            return Ok(());
        }
        Err(Refusal::error(format!(
            "{name} = {given}, but {} has {expected} {what}",
            self.definition.model_identifier
        )))
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> Outcome {
        self.require(Call::SetTime)?;
        if !time.is_finite() {
            return Err(Refusal::error(format!("time = {time:?} is not finite")));
        }
        self.progress.next_time = time;
        self.continuous_mut()?.set_time(time);
        Ok(())
    }

    /// `fmi2SetContinuousStates`: every value finite, `x.len()` the number of states.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        self.require(Call::SetContinuousStates)?;
        self.check_count("nx", x.len(), self.state_count(), "continuous states")?;
        if let Some((i, value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = self.variable_name(self.states_vrs[i]);
            return Err(Refusal::error(format!(
                "x[{i}] ({name}) = {value:?} is not finite"
            )));
        }
        self.continuous_mut()?.set_continuous_states(x);
        Ok(())
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Outcome {
        self.require(Call::GetContinuousStates)?;
        self.check_count("nx", x.len(), self.state_count(), "continuous states")?;
        self.ensure_initialized()?;
        self.continuous()?.continuous_states(x);
        Ok(())
    }

    /// `fmi2GetDerivatives`. A derivative that is not finite (finite states far outside the
    /// model's range, whose right-hand side overflows) is answered with `fmi2Discard` naming
    /// it, the status FMI 2.0 (section 2.1.3) gives a Model Exchange function outside its
    /// domain: the integrator should retry with a smaller step. The instance stays in its
    /// state, and the values are written as computed.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        self.require(Call::GetDerivatives)?;
        self.check_count("nx", dx.len(), self.state_count(), "continuous states")?;
        self.continuous()?.derivatives(dx);
        match dx.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(self.non_finite_derivative(i, dx[i])),
        }
    }

    /// The refusal of a non-finite derivative `value` at position `i` of the state vector.
    #[cold]
    #[inline(never)]
    fn non_finite_derivative(&self, i: usize, value: f64) -> Refusal {
        let name = self.variable_name(self.derivative_vrs[i]);
        Refusal::discard(format!(
            "derivatives[{i}] ({name}) = {value:?} is not finite at the continuous states \
             and the time set; retry with a smaller step"
        ))
    }

    /// `fmi2GetNominalsOfContinuousStates`: the `nominal` attributes of the states (1 where the
    /// table declares none).
    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> Outcome {
        self.require(Call::GetNominalsOfContinuousStates)?;
        self.check_count(
            "nx",
            nominals.len(),
            self.state_count(),
            "continuous states",
        )?;
        for (slot, &vr) in nominals.iter_mut().zip(&self.states_vrs) {
            *slot = self
                .index
                .get(vr)
                .and_then(|i| self.definition.variables[i].nominal)
                .unwrap_or(1.0);
        }
        Ok(())
    }

    /// `fmi2GetEventIndicators`: there are none, so `ni` must be 0.
    pub fn get_event_indicators(&mut self, ni: usize) -> Outcome {
        self.require(Call::GetEventIndicators)?;
        self.check_count("ni", ni, 0, "event indicators")
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Outcome {
        self.require(Call::EnterEventMode)?;
        self.progress.state = FsmState::EventMode;
        Ok(())
    }

    /// `fmi2NewDiscreteStates`: no discrete states, no event time, nothing changed.
    pub fn new_discrete_states(&mut self) -> Outcome<fmi2EventInfo> {
        self.require(Call::NewDiscreteStates)?;
        Ok(fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2False,
            terminateSimulation: fmi2False,
            nominalsOfContinuousStatesChanged: fmi2False,
            valuesOfContinuousStatesChanged: fmi2False,
            nextEventTimeDefined: fmi2False,
            nextEventTime: 0.0,
        })
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Outcome {
        self.require(Call::EnterContinuousTimeMode)?;
        self.progress.state = FsmState::ContinuousTimeMode;
        Ok(())
    }

    /// `fmi2CompletedIntegratorStep`: never asks for event mode or termination.
    pub fn completed_integrator_step(&mut self) -> Outcome<(bool, bool)> {
        self.require(Call::CompletedIntegratorStep)?;
        Ok((false, false))
    }

    fn variable_name(&self, vr: ValueReference) -> &'static str {
        let variables: &'static [crate::Variable] = self.definition.variables;
        self.index.get(vr).map_or("?", |i| variables[i].name)
    }

    /// The role of `vr` for directional derivatives, if it has one.
    fn role(&self, vr: ValueReference) -> Option<Role> {
        let variable = &self.definition.variables[self.index.get(vr)?];
        if variable.base_type() != BaseType::Real {
            return None;
        }
        if variable.derivative_of.is_some() {
            Some(Role::Derivative)
        } else if self.states_vrs.contains(&vr) {
            Some(Role::State)
        } else if variable.causality == Causality::Input {
            Some(Role::RealInput)
        } else if variable.causality == Causality::Output {
            Some(Role::RealOutput)
        } else {
            None
        }
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = (d unknowns / d knowns) dv_known` (FMI
    /// 2.0, section 2.1.9), exact. The unknowns are state derivatives and Real outputs (a
    /// continuous state that is an output counts as one), the knowns the continuous states and
    /// the Real inputs; in initialization mode the knowns are the Real inputs only (the states
    /// are unknowns there).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Outcome {
        self.require(Call::GetDirectionalDerivative)?;
        if self.states_vrs.is_empty() {
            return Err(Refusal::error(
                "directional derivatives are not provided (providesDirectionalDerivative=\"false\")",
            ));
        }
        let initializing = self.progress.state == FsmState::InitializationMode;
        for (k, &vr) in unknowns.iter().enumerate() {
            match self.role(vr) {
                Some(Role::Derivative | Role::RealOutput) => {}
                Some(Role::State) if self.is_output(vr) => {}
                _ => {
                    return Err(Refusal::error(format!(
                        "vUnknown_ref[{k}] = {vr} ({}) is no state derivative or Real output",
                        self.variable_name(vr)
                    )))
                }
            }
        }
        for (k, &vr) in knowns.iter().enumerate() {
            let known = match self.role(vr) {
                Some(Role::RealInput) => true,
                Some(Role::State) => !initializing,
                _ => false,
            };
            if !known {
                let what = if initializing {
                    "a Real input (the knowns of initialization mode that are differentiated)"
                } else {
                    "a continuous state or Real input"
                };
                return Err(Refusal::error(format!(
                    "vKnown_ref[{k}] = {vr} ({}) is not {what}",
                    self.variable_name(vr)
                )));
            }
        }
        if let Some((k, value)) = dv_known.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Refusal::error(format!(
                "dvKnown[{k}] = {value:?} is not finite"
            )));
        }
        self.ensure_initialized()?;
        let model = self.continuous()?;
        model
            .directional_derivative(unknowns, knowns, dv_known, dv_unknown)
            .map_err(|vr| {
                Refusal::error(format!(
                    "the model has no derivative of value reference {vr} that the table declares"
                ))
            })
    }

    fn is_output(&self, vr: ValueReference) -> bool {
        self.index
            .get(vr)
            .is_some_and(|i| self.definition.variables[i].causality == Causality::Output)
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); no pointer
    // arguments.
    unsafe { guard(c, "fmi2SetTime", |i| i.set_time(time)) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `x` must hold `nx` elements (or be NULL with `nx == 0`).
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); `x` holds
    // `nx` elements, which `input` needs.
    unsafe {
        guard(c, "fmi2SetContinuousStates", |i| {
            i.require(Call::SetContinuousStates)?;
            i.set_continuous_states(input(x, nx, "x")?)
        })
    }
}

/// `fmi2GetContinuousStates`.
///
/// # Safety
/// `x` must hold `nx` writable elements (or be NULL with `nx == 0`).
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); `x` holds
    // `nx` writable elements, which `output` needs.
    unsafe {
        guard(c, "fmi2GetContinuousStates", |i| {
            i.require(Call::GetContinuousStates)?;
            i.get_continuous_states(output(x, nx, "x")?)
        })
    }
}

/// `fmi2GetDerivatives`.
///
/// # Safety
/// `derivatives` must hold `nx` writable elements (or be NULL with `nx == 0`).
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`);
    // `derivatives` holds `nx` writable elements, which `output` needs.
    unsafe {
        guard(c, "fmi2GetDerivatives", |i| {
            i.require(Call::GetDerivatives)?;
            i.get_derivatives(output(derivatives, nx, "derivatives")?)
        })
    }
}

/// `fmi2GetNominalsOfContinuousStates`.
///
/// # Safety
/// `x_nominal` must hold `nx` writable elements (or be NULL with `nx == 0`).
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); `x_nominal`
    // holds `nx` writable elements, which `output` needs.
    unsafe {
        guard(c, "fmi2GetNominalsOfContinuousStates", |i| {
            i.require(Call::GetNominalsOfContinuousStates)?;
            i.get_nominals(output(x_nominal, nx, "x_nominal")?)
        })
    }
}

/// `fmi2GetEventIndicators`: there are none (`numberOfEventIndicators="0"`).
///
/// # Safety
/// `eventIndicators` must hold `ni` writable elements (or be NULL with `ni == 0`).
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`);
    // `eventIndicators` holds `ni` writable elements, which `output` needs.
    unsafe {
        guard(c, "fmi2GetEventIndicators", |i| {
            i.require(Call::GetEventIndicators)?;
            output(eventIndicators, ni, "eventIndicators")?;
            i.get_event_indicators(ni)
        })
    }
}

/// `fmi2EnterEventMode`.
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); no pointer
    // arguments.
    unsafe { guard(c, "fmi2EnterEventMode", Instance::enter_event_mode) }
}

/// `fmi2NewDiscreteStates`: nothing to update, no next event.
///
/// # Safety
/// `eventInfo` must be NULL or writable.
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); `eventInfo`
    // is NULL or writable, which `single` needs.
    unsafe {
        guard(c, "fmi2NewDiscreteStates", |i| {
            i.require(Call::NewDiscreteStates)?;
            let slot = single(eventInfo, "eventInfo")?;
            *slot = i.new_discrete_states()?;
            Ok(())
        })
    }
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`); no pointer
    // arguments.
    unsafe {
        guard(
            c,
            "fmi2EnterContinuousTimeMode",
            Instance::enter_continuous_time_mode,
        )
    }
}

/// `fmi2CompletedIntegratorStep`: never asks for event mode or termination.
///
/// # Safety
/// `enterEventMode` and `terminateSimulation` must be NULL or writable.
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`);
    // `enterEventMode` and `terminateSimulation` are NULL or writable, which `single` needs.
    unsafe {
        guard(c, "fmi2CompletedIntegratorStep", |i| {
            i.require(Call::CompletedIntegratorStep)?;
            let enter = single(enterEventMode, "enterEventMode")?;
            let terminate = single(terminateSimulation, "terminateSimulation")?;
            let (event, stop) = i.completed_integrator_step()?;
            *enter = if event { fmi2True } else { fmi2False };
            *terminate = if stop { fmi2True } else { fmi2False };
            Ok(())
        })
    }
}

/// `fmi2GetDirectionalDerivative` of both interfaces; see
/// [`Instance::get_directional_derivative`].
///
/// # Safety
/// `vUnknown_ref` and `dvUnknown` must hold `nUnknown` elements, `vKnown_ref` and `dvKnown`
/// `nKnown` (or be NULL for 0).
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (see the `# Safety` of `crate::exports`);
    // `vUnknown_ref` and `dvUnknown` hold `nUnknown` elements, `vKnown_ref` and `dvKnown` `nKnown`,
    // which `input` and `output` need.
    unsafe {
        guard(c, "fmi2GetDirectionalDerivative", |i| {
            i.require(Call::GetDirectionalDerivative)?;
            let unknowns = input(vUnknown_ref, nUnknown, "vUnknown_ref")?;
            let knowns = input(vKnown_ref, nKnown, "vKnown_ref")?;
            let dv_known = input(dvKnown, nKnown, "dvKnown")?;
            let dv_unknown = output(dvUnknown, nUnknown, "dvUnknown")?;
            i.get_directional_derivative(unknowns, knowns, dv_known, dv_unknown)
        })
    }
}

/// Exports the ten Model Exchange functions of [`crate::model_exchange`] under their FMI names,
/// for an FMU crate whose table declares state derivatives. One line at the crate root:
///
/// ```ignore
/// fmi2_export::export_model_exchange!();
/// ```
#[macro_export]
macro_rules! export_model_exchange {
    () => {
        $crate::export_model_exchange! {
            fmi2SetTime(c: $crate::sys::fmi2Component, time: $crate::sys::fmi2Real);
            fmi2SetContinuousStates(c: $crate::sys::fmi2Component, x: *const $crate::sys::fmi2Real, nx: usize);
            fmi2GetContinuousStates(c: $crate::sys::fmi2Component, x: *mut $crate::sys::fmi2Real, nx: usize);
            fmi2GetDerivatives(c: $crate::sys::fmi2Component, derivatives: *mut $crate::sys::fmi2Real, nx: usize);
            fmi2GetNominalsOfContinuousStates(c: $crate::sys::fmi2Component, x_nominal: *mut $crate::sys::fmi2Real, nx: usize);
            fmi2GetEventIndicators(c: $crate::sys::fmi2Component, event_indicators: *mut $crate::sys::fmi2Real, ni: usize);
            fmi2EnterEventMode(c: $crate::sys::fmi2Component);
            fmi2NewDiscreteStates(c: $crate::sys::fmi2Component, event_info: *mut $crate::sys::fmi2EventInfo);
            fmi2EnterContinuousTimeMode(c: $crate::sys::fmi2Component);
            fmi2CompletedIntegratorStep(
                c: $crate::sys::fmi2Component,
                no_set_fmu_state_prior_to_current_point: $crate::sys::fmi2Boolean,
                enter_event_mode: *mut $crate::sys::fmi2Boolean,
                terminate_simulation: *mut $crate::sys::fmi2Boolean
            );
        }
    };
    ($($name:ident($($argument:ident: $type:ty),* $(,)?);)*) => {
        $(
            /// The FMI 2.0 Model Exchange function of the same name, from `fmi2-export`.
            ///
            /// # Safety
            /// FMI 2.0 calling conventions (see `fmi2_export::model_exchange`).
            #[no_mangle]
            pub unsafe extern "C" fn $name($($argument: $type),*) -> $crate::sys::fmi2Status {
                // SAFETY: forwarded unchanged; the caller upholds the function's contract.
                unsafe { $crate::model_exchange::$name($($argument),*) }
            }
        )*
    };
}
