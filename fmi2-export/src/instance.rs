//! One FMU instance: the model, the layer's bookkeeping, and every operation of the FMI 2.0
//! Co-Simulation interface on safe Rust types. The `extern "C"` functions in [`crate::exports`]
//! only translate pointers and call into here.
//!
//! Which refusals put the instance into the FMI 2.0 error state (docs/fmi.md, "The error
//! state"): a call that is not allowed in the current state, or a Get/Set of a variable that
//! may not be read/written in it, is refused with `fmi2Error` and changes nothing
//! ([`Refusal::wrong_state`]); every other `fmi2Error` (a bad argument of an
//! allowed call, a failure of the model) puts the instance into the error state
//! ([`Refusal::error`]), where only the calls of [`Call::is_allowed_in`] for
//! [`FsmState::Error`] are accepted until `fmi2Reset` or `fmi2SetFMUstate`.

use std::path::PathBuf;

use crate::definition::{
    BaseType, Causality, FmuDefinition, Initial, Model, ModelBox, ModelError, ValueReference,
    Variability, Variable, VariableType,
};
use crate::fmu_state::OwnedStates;
use crate::fsm::{check_get, check_set, Call, FsmState, Interface};
use crate::logging::{Logger, LOG_EVENTS};
use crate::sys::{fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2PendingStatus, fmi2Terminated};
use crate::sys::{fmi2Status, fmi2StatusKind};
use crate::vr_index::{Remembered, VariableIndex};

/// What the tag of an [`Instance`] is made of: a static of this crate, whose address is
/// different in every library that links the crate (each FMU's own copy).
static INSTANCE_TAG_SITE: [u8; 8] = *b"FLXFMI2I";

/// Tag at the start of every live [`Instance`], to reject pointers that are obviously no
/// instance of this library: the address of [`INSTANCE_TAG_SITE`] in this library, so that the
/// component of another FMU built on this layer (whose library has its own copy of the
/// static, and may have another layout of `Instance`) is refused like any foreign pointer.
/// Comparing with it costs what comparing with a constant does (one address, one comparison).
#[inline(always)]
pub(crate) fn instance_tag() -> u64 {
    std::ptr::addr_of!(INSTANCE_TAG_SITE).addr() as u64
}

/// Relative tolerance for comparing communication points.
const TIME_TOLERANCE: f64 = 1e-9;

/// Why a call did not return `fmi2OK`: the status to return and what to log.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    /// The status the C function returns: `fmi2Warning`, `fmi2Discard`, `fmi2Error` or
    /// `fmi2Fatal`.
    pub status: fmi2Status,
    /// What is logged, after the function's name: which argument or state was at fault.
    pub message: String,
    /// Whether the refusal puts the instance into the error state (see the module docs).
    pub enters_error_state: bool,
}

impl Refusal {
    /// `fmi2Error` that puts the instance into the error state: a bad argument of an allowed
    /// call or a failure of the model.
    pub fn error(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Status::fmi2Error,
            message: message.into(),
            enters_error_state: true,
        }
    }

    /// `fmi2Error` for a call that is not allowed in the current state: nothing happened, the
    /// state stays as it was.
    pub fn wrong_state(message: impl Into<String>) -> Self {
        Refusal {
            enters_error_state: false,
            ..Refusal::error(message)
        }
    }

    /// `fmi2Discard`: the state is the one the operation leaves (step failed after a step).
    pub fn discard(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Status::fmi2Discard,
            message: message.into(),
            enters_error_state: false,
        }
    }
}

/// Result of an operation: `Ok` is `fmi2OK`.
pub type Outcome<T = ()> = Result<T, Refusal>;

/// The layer's own part of an FMU state, saved and restored together with the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The state of the FMI 2.0 state machine the instance is in.
    pub state: FsmState,
    /// `startTime` of `fmi2SetupExperiment` (until it is called, the `<DefaultExperiment>`'s),
    /// in s: the first communication point.
    pub start_time: f64,
    /// `stopTime` of `fmi2SetupExperiment` when `stopTimeDefined`, in s: no step may end
    /// after it (within a relative tolerance of 1e-9); none for no stop time.
    pub stop_time: StopTime,
    /// `tolerance` of `fmi2SetupExperiment` when `toleranceDefined` (relative,
    /// dimensionless); `None` when the importer left it undefined.
    pub tolerance: Option<f64>,
    /// Where the next `fmi2DoStep` must start: the start time, then the end of the last step.
    pub next_time: f64,
    /// Answer to `fmi2GetRealStatus(fmi2LastSuccessfulTime)`, in s: the end of the last
    /// completed step, or the start of the step that failed.
    pub last_successful_time: f64,
    /// Answer to `fmi2GetBooleanStatus(fmi2Terminated)`.
    pub terminated: bool,
    /// In initialization mode: a Set happened since the model last computed its initial values.
    pub needs_initialize: bool,
}

/// The stop time of an experiment, in s, with the end of a step that it accepts whatever the
/// step's size: `stop + 1e-9 |stop|` (s), `f64::MAX` without a stop time. A step of size `h`
/// (s) may end at `stop + 1e-9 max(|stop|, h)`, never before that bound, so that a step ending
/// at or before it passes the check without the step's own term (rounding is monotone). Both
/// bounds are at most `f64::MAX`: no step may end at an infinite time (`tc + h` overflowing),
/// which would make every later communication point match it. The fields are private, so
/// that the two cannot part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopTime {
    time: Option<f64>,
    accepted_end: f64,
}

impl StopTime {
    /// `time` (s), or no stop time.
    pub fn new(time: Option<f64>) -> Self {
        let accepted_end = time.map_or(f64::MAX, |stop| {
            (stop + TIME_TOLERANCE * stop.abs()).min(f64::MAX)
        });
        StopTime { time, accepted_end }
    }

    /// The stop time (s), if there is one.
    pub fn time(&self) -> Option<f64> {
        self.time
    }

    /// The latest end of any step (s): `stop + 1e-9 |stop|`, `f64::MAX` without a stop time
    /// (and at most that with one).
    #[inline(always)]
    fn accepted_end(&self) -> f64 {
        self.accepted_end
    }

    /// The latest end of a step of size `step` (s): `stop + 1e-9 max(|stop|, step)`,
    /// `f64::MAX` without a stop time (and at most that with one).
    fn latest_end(&self, step: f64) -> f64 {
        self.time.map_or(f64::MAX, |stop| {
            (stop + TIME_TOLERANCE * larger(stop.abs(), step)).min(f64::MAX)
        })
    }
}

impl Progress {
    fn new(definition: &FmuDefinition) -> Self {
        let start = definition.default_experiment.start_time;
        Progress {
            state: FsmState::Instantiated,
            start_time: start,
            stop_time: StopTime::new(None),
            tolerance: None,
            next_time: start,
            last_successful_time: start,
            terminated: false,
            needs_initialize: true,
        }
    }
}

/// A live FMU instance. `repr(C)` keeps the tag at offset 0.
#[repr(C)]
pub struct Instance {
    tag: u64,
    pub(crate) definition: &'static FmuDefinition,
    /// Co-Simulation or Model Exchange, as instantiated.
    pub(crate) interface: Interface,
    /// The continuous states, in the order of the table's state derivatives, and those
    /// derivatives (empty for a Co-Simulation-only table).
    pub(crate) states_vrs: Vec<ValueReference>,
    pub(crate) derivative_vrs: Vec<ValueReference>,
    pub(crate) logger: Logger,
    resource_location: Option<PathBuf>,
    visible: bool,
    pub(crate) index: VariableIndex,
    /// The value-reference arrays of the latest `fmi2GetReal` and `fmi2SetReal`, with their
    /// masks: a master that calls with the same arrays on every step has them looked up once.
    real_reads: Remembered,
    real_writes: Remembered,
    /// The value reference of the independent variable, which the layer answers itself.
    independent: Option<ValueReference>,
    pub(crate) model: ModelBox,
    pub(crate) progress: Progress,
    /// The FMU states handed out by this instance and not yet freed; freed with the instance.
    pub(crate) states: OwnedStates,
    /// In the error state: the logged message of the call that put the instance there.
    error_cause: Option<String>,
}

/// Creates the model and applies the start values the table declares (all but constants, the
/// independent variable and calculated variables, which the model owns).
pub fn fresh_model(definition: &FmuDefinition) -> Result<Box<dyn Model>, String> {
    let mut model = (definition.new_model)();
    for variable in definition.variables {
        let settable = variable.causality != Causality::Independent
            && variable.variability != Variability::Constant
            && variable.effective_initial() != Some(Initial::Calculated);
        if !settable {
            continue;
        }
        let vr = variable.value_reference;
        let accepted = match variable.kind {
            VariableType::Real { start: Some(v), .. } => model.set_real(vr, v),
            VariableType::Integer { start: Some(v), .. } => model.set_integer(vr, v),
            VariableType::Boolean { start: Some(v) } => model.set_boolean(vr, v),
            _ => true,
        };
        if !accepted {
            return Err(format!(
                "the model refused the start value of {} (vr {vr}): its value references and the variable table disagree",
                variable.name
            ));
        }
    }
    Ok(model)
}

impl Instance {
    /// A new instance of `interface` in the instantiated state with the table's start values.
    /// Model Exchange needs a table with state derivatives and a model with a
    /// [`crate::ContinuousModel`].
    pub fn new(
        definition: &'static FmuDefinition,
        interface: Interface,
        logger: Logger,
        resource_location: Option<PathBuf>,
        visible: bool,
    ) -> Result<Self, String> {
        let model = fresh_model(definition)?;
        let derivatives = || {
            definition
                .variables
                .iter()
                .filter(|v| v.derivative_of.is_some())
        };
        let derivative_vrs: Vec<ValueReference> =
            derivatives().map(|v| v.value_reference).collect();
        let states_vrs: Vec<ValueReference> =
            derivatives().filter_map(|v| v.derivative_of).collect();
        if interface == Interface::ModelExchange
            && (states_vrs.is_empty() || model.continuous().is_none())
        {
            return Err(format!(
                "fmuType fmi2ModelExchange: {} supports Co-Simulation only",
                definition.model_identifier
            ));
        }
        let index = VariableIndex::new(definition.variables);
        let independent = definition
            .variables
            .iter()
            .find(|v| v.causality == Causality::Independent)
            .map(|v| v.value_reference);
        Ok(Instance {
            tag: instance_tag(),
            definition,
            interface,
            states_vrs,
            derivative_vrs,
            logger,
            resource_location,
            visible,
            index,
            real_reads: Remembered::reads(),
            real_writes: Remembered::writes(),
            independent,
            model: ModelBox::new(model),
            progress: Progress::new(definition),
            states: OwnedStates::default(),
            error_cause: None,
        })
    }

    /// Whether the tag is intact (false for a freed or foreign object, best effort).
    pub(crate) fn has_valid_tag(&self) -> bool {
        self.tag == instance_tag()
    }

    /// Invalidates the tag before the instance is freed.
    pub(crate) fn clear_tag(&mut self) {
        self.tag = 0;
    }

    /// The decoded `fmuResourceLocation`, if one was given.
    pub fn resource_location(&self) -> Option<&std::path::Path> {
        self.resource_location.as_deref()
    }

    /// The `visible` flag passed to `fmi2Instantiate`.
    pub fn visible(&self) -> bool {
        self.visible
    }

    /// The current state.
    pub fn state(&self) -> FsmState {
        self.progress.state
    }

    /// Refuses `call` unless the current state allows it; the refusal changes nothing. In the
    /// error state the message names the error that put the instance there.
    #[inline]
    pub fn require(&self, call: Call) -> Outcome {
        if self.allows(call) {
            return Ok(());
        }
        Err(self.refusal_of(call))
    }

    /// Whether the current state allows `call` ([`Self::require`] without the refusal).
    #[inline(always)]
    fn allows(&self, call: Call) -> bool {
        let same_interface = call.interface().is_none_or(|i| i == self.interface);
        same_interface & call.is_allowed_in(self.progress.state)
    }

    /// The refusal of `call`, which the current state does not allow ([`Self::require`]).
    #[cold]
    #[inline(never)]
    fn refusal_of(&self, call: Call) -> Refusal {
        let state = self.progress.state;
        let other_interface = call.interface().filter(|&i| i != self.interface);
        let why = match (&self.error_cause, state) {
            (Some(cause), FsmState::Error) => format!(
                "state error, entered by the earlier error \"{cause}\"; only fmi2Reset, \
                 fmi2SetFMUstate with a state saved before, fmi2FreeInstance, the Get functions \
                 and fmi2SetDebugLogging are allowed there"
            ),
            _ => format!("state {}", state.name()),
        };
        if let Some(interface) = other_interface {
            return Refusal::wrong_state(format!(
                "a function of {} only, and this is a {} instance (in {why})",
                interface.name(),
                self.interface.name()
            ));
        }
        if call == Call::CancelStep {
            return Refusal::wrong_state(format!(
                "no asynchronous step is ever in progress ({why})"
            ));
        }
        Refusal::wrong_state(format!("not allowed in {why}"))
    }

    /// Puts the instance into the error state after a refusal that calls for it, keeping the
    /// message of the first error as the cause named by later refusals.
    pub(crate) fn enter_error_state(&mut self, cause: &str) {
        if self.progress.state == FsmState::Error && self.error_cause.is_some() {
            return;
        }
        self.progress.state = FsmState::Error;
        self.error_cause = Some(cause.to_string());
    }

    /// Leaves the error state (by `fmi2Reset` or `fmi2SetFMUstate`).
    pub(crate) fn clear_error(&mut self) {
        self.error_cause = None;
    }

    /// Turns a model failure into a refusal and puts the instance into the error state (or, for
    /// a discarded step, the step-failed state).
    pub(crate) fn model_failed(&mut self, what: &str, error: ModelError) -> Refusal {
        match error {
            ModelError::Discard(message) if self.progress.state == FsmState::StepComplete => {
                self.progress.state = FsmState::StepFailed;
                self.progress.terminated = true;
                Refusal::discard(format!("{what}: {message}"))
            }
            ModelError::Discard(message) | ModelError::Error(message) => {
                self.progress.state = FsmState::Error;
                Refusal::error(format!("{what}: {message}"))
            }
        }
    }

    fn log_event(&self, message: &str) {
        self.logger.log(fmi2Status::fmi2OK, LOG_EVENTS, message);
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Outcome {
        self.require(Call::SetDebugLogging)?;
        self.logger
            .set_categories(logging_on, categories)
            .map_err(|name| Refusal::error(format!("unknown log category {name:?}")))
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Outcome {
        self.require(Call::SetupExperiment)?;
        if !start_time.is_finite() {
            return Err(Refusal::error(format!(
                "startTime = {start_time:?} is not finite"
            )));
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(Refusal::error(format!(
                    "tolerance = {tol:?} must be finite and > 0"
                )));
            }
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return Err(Refusal::error(format!(
                    "stopTime = {stop:?} must be finite and not before startTime = {start_time:?}"
                )));
            }
        }
        let p = &mut self.progress;
        p.tolerance = tolerance;
        p.start_time = start_time;
        p.stop_time = StopTime::new(stop_time);
        p.next_time = start_time;
        p.last_successful_time = start_time;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.require(Call::EnterInitializationMode)?;
        self.progress.state = FsmState::InitializationMode;
        self.progress.needs_initialize = true;
        self.log_event("entered initialization mode");
        Ok(())
    }

    /// Lets the model compute its initial values if a Set happened since it last did.
    pub(crate) fn ensure_initialized(&mut self) -> Outcome {
        if self.progress.state == FsmState::InitializationMode && self.progress.needs_initialize {
            let start = self.progress.start_time;
            if let Err(e) = self.model.initialize(start) {
                return Err(self.model_failed("the model could not initialize", e));
            }
            if self.interface == Interface::ModelExchange {
                self.continuous_mut()?.set_time(start);
            }
            self.progress.needs_initialize = false;
        }
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.require(Call::ExitInitializationMode)?;
        self.progress.needs_initialize = true;
        self.ensure_initialized()?;
        let p = &mut self.progress;
        p.state = match self.interface {
            Interface::CoSimulation => FsmState::StepComplete,
            Interface::ModelExchange => FsmState::EventMode,
        };
        p.next_time = p.start_time;
        p.last_successful_time = p.start_time;
        p.terminated = false;
        let start = p.start_time;
        let state = p.state.name();
        self.log_event(&format!("initialized, {state} at t = {start:?}"));
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Outcome {
        self.require(Call::Terminate)?;
        self.progress.state = FsmState::Terminated;
        self.log_event("terminated");
        Ok(())
    }

    /// `fmi2Reset`: back to the instantiated state with the table's start values.
    pub fn reset(&mut self) -> Outcome {
        self.require(Call::Reset)?;
        let model = fresh_model(self.definition).map_err(|m| {
            self.progress.state = FsmState::Error;
            Refusal::error(m)
        })?;
        self.model = ModelBox::new(model);
        self.progress = Progress::new(self.definition);
        self.clear_error();
        self.log_event("reset to the instantiated state");
        Ok(())
    }

    /// Looks up one value reference and checks its base type and the Get/Set rule.
    fn resolve(
        &self,
        vr: ValueReference,
        base: BaseType,
        rule: fn(FsmState, &Variable) -> Result<(), &'static str>,
    ) -> Outcome<&'static Variable> {
        let definition: &'static FmuDefinition = self.definition;
        let variable = self
            .index
            .get(vr)
            .map(|i| &definition.variables[i])
            .ok_or_else(|| Refusal::error(format!("unknown value reference {vr}")))?;
        if variable.base_type() != base {
            return Err(Refusal::error(format!(
                "value reference {vr} ({}) is of type {:?}, not {base:?}",
                variable.name,
                variable.base_type()
            )));
        }
        // The Get/Set rules say in which states a variable may be read or written (FMI 2.0,
        // sections 2.2.7 and 4.2.4): a refusal by them is a wrong-state refusal.
        rule(self.progress.state, variable).map_err(|why| {
            Refusal::wrong_state(format!(
                "value reference {vr} ({}) in state {}: {why}",
                variable.name,
                self.progress.state.name()
            ))
        })?;
        Ok(variable)
    }

    /// Whether every one of `vrs` names a variable of type `base` whose Get passes all checks
    /// in the current state, and no initialization is pending: the fast path of the Get
    /// functions, which then skip the checks that would report a culprit. A Real array is
    /// tested against the states remembered for its contents ([`Remembered::read_states`],
    /// which leaves out initialization mode and with it the pending initialization).
    #[inline(always)]
    fn readable_without_checks(&mut self, vrs: &[ValueReference], base: BaseType) -> bool {
        let state = self.progress.state;
        if base == BaseType::Real {
            // Remembered whatever the state: the read that follows the checks uses the plan
            // of the array it was called with.
            return self.real_reads.read_states(&self.index, &*self.model, vrs) & state.bit() != 0;
        }
        // The call itself must be allowed even when it names no value reference.
        Call::GetValues.is_allowed_in(state)
            && !(state == FsmState::InitializationMode && self.progress.needs_initialize)
            && self.index.all_readable(vrs, base, state)
    }

    /// The checks of the Get functions (skipped when the fast path shows they pass), and the
    /// initialization a Get in initialization mode may need first.
    #[inline(always)]
    fn check_readable(&mut self, vrs: &[ValueReference], base: BaseType) -> Outcome {
        if self.readable_without_checks(vrs, base) {
            return Ok(());
        }
        self.check_readable_one_by_one(vrs, base)
    }

    /// The checks of the Get functions value by value, naming the first culprit.
    #[cold]
    #[inline(never)]
    fn check_readable_one_by_one(&mut self, vrs: &[ValueReference], base: BaseType) -> Outcome {
        self.require(Call::GetValues)?;
        for &vr in vrs {
            self.resolve(vr, base, check_get)?;
        }
        self.ensure_initialized()
    }

    /// Reads checked value references one at a time.
    fn read_each<T>(
        &self,
        vrs: &[ValueReference],
        out: &mut [T],
        read: impl Fn(&dyn Model, ValueReference) -> Option<T>,
    ) -> Outcome {
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = read(&*self.model, vr).ok_or_else(|| not_served(vr))?;
        }
        Ok(())
    }

    /// Whether every one of `vrs` names a variable of type `base` that may be set in the
    /// current state to the value beside it: the fast path of the Set functions.
    #[inline(always)]
    fn settable_without_checks<T: Copy>(
        &mut self,
        vrs: &[ValueReference],
        values: &[T],
        base: BaseType,
        as_f64: impl Fn(T) -> f64,
    ) -> bool {
        let state = self.progress.state;
        if base == BaseType::Real {
            // Remembered whatever the state, as for a Get.
            let (states, check) = self
                .real_writes
                .write_states(&self.index, &*self.model, vrs);
            // Every value tested, without branching per value.
            return states & state.bit() != 0 && check.accepts(values, as_f64);
        }
        set_call(base).is_allowed_in(state)
            && self.index.all_settable(vrs, values, base, state, as_f64)
    }

    /// The checks of the Set functions, all before any write (skipped when the fast path shows
    /// they pass).
    #[inline(always)]
    fn check_settable<T: Copy>(
        &mut self,
        vrs: &[ValueReference],
        values: &[T],
        base: BaseType,
        check_value: impl Fn(&Variable, T) -> Result<(), String>,
        as_f64: impl Fn(T) -> f64,
    ) -> Outcome {
        if self.settable_without_checks(vrs, values, base, as_f64) {
            return Ok(());
        }
        self.check_settable_one_by_one(vrs, values, base, check_value)
    }

    /// The checks of the Set functions value by value, naming the first culprit.
    #[cold]
    #[inline(never)]
    fn check_settable_one_by_one<T: Copy>(
        &self,
        vrs: &[ValueReference],
        values: &[T],
        base: BaseType,
        check_value: impl Fn(&Variable, T) -> Result<(), String>,
    ) -> Outcome {
        self.require(set_call(base))?;
        for (&vr, &value) in vrs.iter().zip(values) {
            let variable = self.resolve(vr, base, check_set)?;
            check_value(variable, value).map_err(|why| {
                Refusal::error(format!(
                    "value reference {} ({}): {why}",
                    variable.value_reference, variable.name
                ))
            })?;
        }
        Ok(())
    }

    /// After the writes of a Set: a write the model refused (its switch and the table
    /// disagree) is an error; any write asks for a new initialization in initialization mode.
    #[inline]
    fn written(&mut self, result: Result<(), ValueReference>) -> Outcome {
        if let Err(vr) = result {
            return Err(self.not_accepted(vr));
        }
        self.progress.needs_initialize = true;
        Ok(())
    }

    /// A write the model refused: the instance is in the error state.
    #[cold]
    #[inline(never)]
    fn not_accepted(&mut self, vr: ValueReference) -> Refusal {
        self.progress.state = FsmState::Error;
        Refusal::error(format!(
            "the model does not accept value reference {vr} that the table declares"
        ))
    }

    /// Writes checked values one at a time.
    fn write_each<T: Copy>(
        &mut self,
        vrs: &[ValueReference],
        values: &[T],
        write: impl Fn(&mut dyn Model, ValueReference, T) -> bool,
    ) -> Outcome {
        let model = &mut *self.model;
        let result = vrs.iter().zip(values).try_for_each(|(&vr, &value)| {
            if write(model, vr, value) {
                Ok(())
            } else {
                Err(vr)
            }
        });
        self.written(result)
    }

    /// `fmi2GetReal`: one call of [`VariableAccess::get_reals`](crate::VariableAccess::get_reals); the independent variable reads as the
    /// current communication point.
    ///
    /// The passing path, with the array of the call before, is [`Remembered::read_in_place`]
    /// (without an independent variable, which the layer answers itself); everything else goes
    /// through the checks one by one, made again, and the read by the plan or the model.
    #[inline]
    pub fn get_real(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Outcome {
        if self.get_real_in_place(vrs, out) {
            return Ok(());
        }
        self.get_real_checked(vrs, out)
    }

    /// The passing path of [`Self::get_real`]: `true` when it has read the values, `false`
    /// (nothing read) for [`Self::get_real_checked`].
    #[inline(always)]
    pub(crate) fn get_real_in_place(&self, vrs: &[ValueReference], out: &mut [f64]) -> bool {
        self.independent.is_none()
            && self
                .real_reads
                .read_in_place(self.progress.state, vrs, &self.model, out)
    }

    /// [`Self::get_real`] with the checks of [`Self::check_readable`] and the read by the plan
    /// or the model.
    #[inline(never)]
    pub(crate) fn get_real_checked(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Outcome {
        self.check_readable(vrs, BaseType::Real)?;
        match self.independent {
            Some(time) if vrs.contains(&time) => {
                let now = self.progress.next_time;
                self.read_each(vrs, out, |m, vr| {
                    if vr == time {
                        Some(now)
                    } else {
                        m.get_real(vr)
                    }
                })
            }
            _ => match self.real_reads.plan() {
                Some(plan) => plan
                    .read_in_place(&self.model, out)
                    .unwrap_or_else(|| self.model.read_reals(plan, out))
                    .map_err(|k| not_served(vrs.get(k).copied().unwrap_or_default())),
                None => self.model.get_reals(vrs, out).map_err(not_served),
            },
        }
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&mut self, vrs: &[ValueReference], out: &mut [i32]) -> Outcome {
        self.check_readable(vrs, BaseType::Integer)?;
        self.read_each(vrs, out, |m, vr| m.get_integer(vr))
    }

    /// `fmi2GetBoolean`, written as `fmi2True`/`fmi2False`.
    pub fn get_boolean(&mut self, vrs: &[ValueReference], out: &mut [i32]) -> Outcome {
        self.check_readable(vrs, BaseType::Boolean)?;
        self.read_each(vrs, out, |m, vr| m.get_boolean(vr).map(i32::from))
    }

    /// `fmi2GetString`: there are no String variables, so every value reference is refused.
    pub fn get_string(&mut self, vrs: &[ValueReference]) -> Outcome {
        self.require(Call::GetValues)?;
        for &vr in vrs {
            self.resolve(vr, BaseType::String, check_get)?;
        }
        Ok(())
    }

    /// `fmi2SetReal`: non-finite values and values outside `min`/`max` are refused; then one
    /// call of [`VariableAccess::set_reals`](crate::VariableAccess::set_reals).
    ///
    /// The passing path, with the array of the call before, is [`Remembered::write_in_place`];
    /// everything else goes through the checks one by one, made again, and the writes by the
    /// plan or the model.
    #[inline]
    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Outcome {
        if self.set_real_in_place(vrs, values) {
            return Ok(());
        }
        self.set_real_checked(vrs, values)
    }

    /// The passing path of [`Self::set_real`]: `true` when it has set the values (and, as any
    /// Set, asked for a new initialization), `false` (nothing written) for
    /// [`Self::set_real_checked`].
    #[inline(always)]
    pub(crate) fn set_real_in_place(&mut self, vrs: &[ValueReference], values: &[f64]) -> bool {
        let written =
            self.real_writes
                .write_in_place(self.progress.state, vrs, &mut self.model, values);
        if written {
            self.progress.needs_initialize = true;
        }
        written
    }

    /// [`Self::set_real`] with the checks of [`Self::check_settable`] and the writes by the
    /// plan or the model.
    #[inline(never)]
    pub(crate) fn set_real_checked(&mut self, vrs: &[ValueReference], values: &[f64]) -> Outcome {
        self.check_settable(vrs, values, BaseType::Real, check_real, |v| v)?;
        let result = match self.real_writes.plan() {
            Some(plan) => plan
                .write_in_place(&mut self.model, values)
                .unwrap_or_else(|| self.model.write_reals(plan, values))
                .map_err(|k| vrs.get(k).copied().unwrap_or_default()),
            None => self.model.set_reals(vrs, values),
        };
        self.written(result)
    }

    /// `fmi2SetInteger`: values outside `min`/`max` are refused.
    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Outcome {
        self.check_settable(vrs, values, BaseType::Integer, check_integer, f64::from)?;
        self.write_each(vrs, values, |m, vr, v| m.set_integer(vr, v))
    }

    /// `fmi2SetBoolean`: any non-zero value is true.
    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[i32]) -> Outcome {
        self.check_settable(vrs, values, BaseType::Boolean, |_, _| Ok(()), |_| 0.0)?;
        self.write_each(vrs, values, |m, vr, v| m.set_boolean(vr, v != 0))
    }

    /// `fmi2SetString`: there are no String variables, so every value reference is refused.
    pub fn set_string(&mut self, vrs: &[ValueReference]) -> Outcome {
        self.require(Call::SetValues)?;
        for &vr in vrs {
            self.resolve(vr, BaseType::String, check_set)?;
        }
        Ok(())
    }

    /// `fmi2DoStep`.
    #[inline]
    pub fn do_step(&mut self, current_time: f64, step: f64) -> Outcome {
        // One test on the passing path, without a branch per check: the state, the step and
        // the communication point, and the end against the stop time's bound for any step
        // size; only where that fails are the checks made again one by one, the end against
        // the bound for this step size, which is never earlier ([`StopTime`]).
        let end = current_time + step;
        let accepted =
            self.step_accepted(current_time, step, self.progress.stop_time.accepted_end());
        if !(self.allows(Call::DoStep) & accepted) {
            self.check_step(current_time, step)?;
        }
        if let Err(e) = self.model.do_step(current_time, step) {
            return Err(self.step_failed(current_time, step, e));
        }
        self.progress.next_time = end;
        self.progress.last_successful_time = end;
        Ok(())
    }

    /// Whether a step from `current_time` by `step` (s) is one of a positive, finite size from
    /// the expected communication point (within `1e-9 max(|expected|, step)`) that ends at
    /// `latest_end` (s, at most `f64::MAX`, so that the end is finite) or before. `x` is finite
    /// iff `|x| <= f64::MAX`, `step` finite and positive iff `0 < step <= f64::MAX`; where it
    /// is, `larger` is `f64::max` (which differs only for a NaN `step`). A NaN end fails the
    /// comparison with `latest_end` like an infinite one.
    #[inline(always)]
    fn step_accepted(&self, current_time: f64, step: f64, latest_end: f64) -> bool {
        let expected = self.progress.next_time;
        let step_valid = (step > 0.0) & (step <= f64::MAX);
        let at_expected = (current_time.abs() <= f64::MAX)
            & ((current_time - expected).abs() <= TIME_TOLERANCE * larger(expected.abs(), step));
        step_valid & at_expected & ((current_time + step) <= latest_end)
    }

    /// The checks of `fmi2DoStep(current_time, step)` one by one, where the passing path's
    /// single test failed: the state, then the step's times with the stop time's bound for
    /// this step size; the first that fails is the refusal.
    #[cold]
    #[inline(never)]
    fn check_step(&self, current_time: f64, step: f64) -> Outcome {
        self.require(Call::DoStep)?;
        let latest_end = self.progress.stop_time.latest_end(step);
        if self.step_accepted(current_time, step, latest_end) {
            return Ok(());
        }
        Err(self.step_refusal(current_time, step))
    }

    /// Why `fmi2DoStep(current_time, step)` is refused: the first of its checks that fails
    /// (the step size, the communication point, a finite end, the stop time).
    #[cold]
    #[inline(never)]
    fn step_refusal(&self, current_time: f64, step: f64) -> Refusal {
        if !(step.is_finite() && step > 0.0) {
            return Refusal::error(format!(
                "communicationStepSize = {step:?} must be finite and > 0"
            ));
        }
        let expected = self.progress.next_time;
        let tolerance = TIME_TOLERANCE * expected.abs().max(step);
        if !current_time.is_finite() || (current_time - expected).abs() > tolerance {
            return Refusal::error(format!(
                "currentCommunicationPoint = {current_time:?}, but the expected communication point is {expected:?}"
            ));
        }
        let end = current_time + step;
        if !end.is_finite() {
            return Refusal::error(format!(
                "a step from {current_time:?} by {step:?} ends at {end:?}, which is no finite time"
            ));
        }
        let stop = self.progress.stop_time.time().unwrap_or(f64::NAN);
        Refusal::error(format!(
            "a step from {current_time:?} by {step:?} ends at {end:?}, past stopTime = {stop:?}"
        ))
    }

    /// The refusal of a step the model failed, with the state it leaves. The error is unboxed
    /// here, out of line: unboxed in `do_step`, the move kept more values in registers across
    /// the model's call on the passing path (fmi2DoStep 67 instead of 57 instructions).
    #[cold]
    #[inline(never)]
    #[allow(clippy::boxed_local)] // the box is the step's error channel, opened here
    fn step_failed(&mut self, current_time: f64, step: f64, error: Box<ModelError>) -> Refusal {
        self.progress.last_successful_time = current_time;
        let what = format!("the step from t = {current_time:?} by {step:?} failed");
        self.model_failed(&what, *error)
    }

    /// `fmi2CancelStep`: steps are never asynchronous, so this is always refused.
    pub fn cancel_step(&self) -> Outcome {
        self.require(Call::CancelStep)
    }

    /// Refuses a status kind this layer has no value of.
    fn no_status(&self, kind: fmi2StatusKind, function_type: &str) -> Refusal {
        match status_kind_name(kind) {
            Some(name) => Refusal::discard(format!("{name} is not available as {function_type}")),
            None => Refusal::error(format!("unknown fmi2StatusKind {kind}")),
        }
    }

    /// `fmi2GetStatus`: `fmi2DoStepStatus` only exists for asynchronous steps, so every kind is
    /// answered with `fmi2Discard`.
    pub fn get_status(&self, kind: fmi2StatusKind) -> Outcome<fmi2Status> {
        self.require(Call::GetStatus)?;
        Err(self.no_status(kind, "fmi2Status"))
    }

    /// `fmi2GetRealStatus`: answers `fmi2LastSuccessfulTime`.
    pub fn get_real_status(&self, kind: fmi2StatusKind) -> Outcome<f64> {
        self.require(Call::GetStatus)?;
        if kind == fmi2LastSuccessfulTime {
            return Ok(self.progress.last_successful_time);
        }
        Err(self.no_status(kind, "fmi2Real"))
    }

    /// `fmi2GetIntegerStatus`: no kind has an Integer value.
    pub fn get_integer_status(&self, kind: fmi2StatusKind) -> Outcome<i32> {
        self.require(Call::GetStatus)?;
        Err(self.no_status(kind, "fmi2Integer"))
    }

    /// `fmi2GetBooleanStatus`: answers `fmi2Terminated`.
    pub fn get_boolean_status(&self, kind: fmi2StatusKind) -> Outcome<bool> {
        self.require(Call::GetStatus)?;
        if kind == fmi2Terminated {
            return Ok(self.progress.terminated);
        }
        Err(self.no_status(kind, "fmi2Boolean"))
    }

    /// `fmi2GetStringStatus`: no kind has a String value (there is never a pending step).
    pub fn get_string_status(&self, kind: fmi2StatusKind) -> Outcome<()> {
        self.require(Call::GetStatus)?;
        Err(self.no_status(kind, "fmi2String"))
    }

    /// Records a panic: the instance becomes unusable.
    pub(crate) fn mark_fatal(&mut self) {
        self.progress.state = FsmState::Fatal;
    }
}

/// The larger of `a` and `b`: `f64::max` for a `b` that is not NaN (`a` may be: then `b`).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The call that sets values of type `base`: `fmi2SetReal` is allowed in continuous-time mode
/// too.
fn set_call(base: BaseType) -> Call {
    match base {
        BaseType::Real => Call::SetReal,
        _ => Call::SetValues,
    }
}

/// The refusal when the model does not serve a value reference its table declares.
fn not_served(vr: ValueReference) -> Refusal {
    Refusal::error(format!(
        "the model does not serve value reference {vr} that the table declares"
    ))
}

/// Name of a valid `fmi2StatusKind`.
#[allow(non_upper_case_globals)]
fn status_kind_name(kind: fmi2StatusKind) -> Option<&'static str> {
    match kind {
        fmi2DoStepStatus => Some("fmi2DoStepStatus"),
        fmi2PendingStatus => Some("fmi2PendingStatus"),
        fmi2LastSuccessfulTime => Some("fmi2LastSuccessfulTime"),
        fmi2Terminated => Some("fmi2Terminated"),
        _ => None,
    }
}

/// `[min, max]` as a reader expects it: a missing bound is `-inf` or `+inf`.
fn range_text<T: std::fmt::Display>(min: Option<T>, max: Option<T>) -> String {
    let bound =
        |b: Option<T>, missing: &str| b.map_or_else(|| missing.to_string(), |b| b.to_string());
    format!("[{}, {}]", bound(min, "-inf"), bound(max, "+inf"))
}

/// A Real to be set must be finite and within the declared range.
pub(crate) fn check_real(variable: &Variable, value: f64) -> Result<(), String> {
    if !value.is_finite() {
        return Err(format!("{value:?} is not a finite number"));
    }
    if let VariableType::Real { min, max, .. } = variable.kind {
        if min.is_some_and(|m| value < m) || max.is_some_and(|m| value > m) {
            return Err(format!("{value:?} is outside {}", range_text(min, max)));
        }
    }
    Ok(())
}

/// An Integer to be set must be within the declared range.
pub(crate) fn check_integer(variable: &Variable, value: i32) -> Result<(), String> {
    if let VariableType::Integer { min, max, .. } = variable.kind {
        if min.is_some_and(|m| value < m) || max.is_some_and(|m| value > m) {
            return Err(format!("{value} is outside {}", range_text(min, max)));
        }
    }
    Ok(())
}

#[cfg(test)]
mod range_tests {
    use super::range_text;

    #[test]
    fn a_range_reads_as_numbers_with_infinite_missing_bounds() {
        assert_eq!(range_text(Some(1), Some(4)), "[1, 4]");
        assert_eq!(range_text(None, Some(0.5)), "[-inf, 0.5]");
        assert_eq!(range_text::<i32>(Some(0), None), "[0, +inf]");
    }
}

#[cfg(test)]
// The test uses the plans of the generated glue, not its field names.
#[allow(dead_code)]
mod model_type_tests {
    use std::any::{Any, TypeId};

    use super::{Instance, Model};
    use crate::definition::{DefaultExperiment, FmuDefinition, ModelError};
    use crate::fsm::Interface;
    use crate::logging::{Logger, STANDARD_LOG_CATEGORIES};
    use crate::state::{StateReader, StateWriter};

    #[derive(Clone, Default)]
    struct Pair {
        gain: f64,
        x: [f64; 2],
    }

    impl Model for Pair {
        fn initialize(&mut self, _: f64) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64) -> crate::StepResult {
            Ok(())
        }
        fn clone_box(&self) -> Box<dyn Model> {
            Box::new(self.clone())
        }
        fn serialize_state(&self, out: &mut StateWriter) {
            self.write_variables(out);
        }
        fn deserialize_state(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
            self.read_variables(input)
        }
    }

    crate::fmu_variables! {
        model: Pair;
        GAIN = 0: real_parameter("gain", 1.0, None, "Gain") => stored(gain);
        X_1 = 1: real_input("x[1]", 0.5, None, "x 1") => stored(x[0]);
        X_2 = 2: real_input("x[2]", 0.25, None, "x 2") => stored(x[1]);
    }

    static DEFINITION: FmuDefinition = FmuDefinition {
        model_identifier: "pair",
        model_name: "Pair",
        description: "",
        guid: "{pair}",
        version: "1",
        variables: VARIABLES,
        log_categories: STANDARD_LOG_CATEGORIES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: 1e-6,
            step_size: 1e-3,
        },
        new_model: || Box::new(Pair::default()),
    };

    /// The model's inputs, read from the model itself (not through a Get).
    fn inputs_of(instance: &Instance) -> [f64; 2] {
        let model: &dyn Any = &*instance.model;
        model.downcast_ref::<Pair>().expect("a Pair").x
    }

    /// The model type the instance keeps is that of the model it runs, not of its box.
    fn assert_type_of_pair(instance: &Instance, after: &str) {
        assert_eq!(instance.model.type_id(), TypeId::of::<Pair>(), "{after}");
        assert_eq!(
            instance.model.type_id(),
            Any::type_id(&*instance.model),
            "{after}"
        );
        assert_ne!(
            instance.model.type_id(),
            TypeId::of::<Box<dyn Model>>(),
            "{after}"
        );
    }

    #[test]
    fn the_model_type_stays_that_of_the_model_through_reset_and_a_restored_state() {
        let logger = Logger::new(
            None,
            std::ptr::null_mut(),
            "pair",
            STANDARD_LOG_CATEGORIES,
            false,
        );
        let mut instance = Instance::new(&DEFINITION, Interface::CoSimulation, logger, None, false)
            .expect("an instance");
        assert_type_of_pair(&instance, "instantiation");
        let inputs = [vr::X_1, vr::X_2];
        let mut out = [0.0; 2];
        instance.setup_experiment(None, 0.0, None).expect("set up");
        instance
            .enter_initialization_mode()
            .expect("initialization mode");
        instance.exit_initialization_mode().expect("initialized");
        instance.set_real(&inputs, &[1.0, 2.0]).expect("a Set");
        assert_eq!(inputs_of(&instance), [1.0, 2.0]);
        let saved = instance.capture_state().expect("a state");
        instance.set_real(&inputs, &[3.0, 4.0]).expect("a Set");
        instance.restore_state(&saved).expect("restored");
        assert_type_of_pair(&instance, "fmi2SetFMUstate");
        instance.get_real(&inputs, &mut out).expect("a Get");
        assert_eq!(out, [1.0, 2.0], "read from the restored model");
        instance.set_real(&inputs, &[5.0, 6.0]).expect("a Set");
        assert_eq!(
            inputs_of(&instance),
            [5.0, 6.0],
            "written to the restored model"
        );
        instance.get_real(&inputs, &mut out).expect("a Get");
        assert_eq!(out, [5.0, 6.0]);
        instance.reset().expect("reset");
        assert_type_of_pair(&instance, "fmi2Reset");
        assert_eq!(inputs_of(&instance), [0.5, 0.25], "the start values");
        instance.set_real(&inputs, &[7.0, 8.0]).expect("a Set");
        assert_eq!(
            inputs_of(&instance),
            [7.0, 8.0],
            "written to the fresh model"
        );
    }
}
