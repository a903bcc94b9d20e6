//! [`Instance`]: one `fmi2Component` of an opened [`Fmu`], made with
//! [`Instance::new`], and its saved [`FmuState`]s.
//!
//! Lifetimes are tied with `Arc`: an instance keeps its FMU alive, an
//! [`FmuState`] keeps its instance's component alive. The component is freed
//! when the last of them goes, then the library is closed, then the
//! temporary folder removed.
//!
//! The wrapper follows the FMI 2.0 rules for the master: after fmi2Error only
//! Reset, SetFMUstate and the freeing functions are called (never Terminate);
//! after fmi2Fatal nothing is called any more, not even FreeInstance.

use std::ffi::{c_int, CStr, CString};
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use fmi2_sys::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2FMUstate, fmi2False,
    fmi2LastSuccessfulTime, fmi2Status, fmi2String, fmi2Terminated, fmi2True,
};

use super::binding::{DoStepFn, GetRealFn, LogEnv, SetRealFn, Status};
use super::crash::{self, CallMark, CallSite};
use super::error::FmiError;
use super::fmu::{Fmu, Shared};
use super::logger::{LogEcho, LogLine, LogSink};
use super::model_description::ModelDescription;

/// Outcome of a successful or discarded `fmi2DoStep`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepResult {
    /// `fmi2OK`: the step is complete.
    Ok,
    /// `fmi2Warning`: the step is complete; the FMU logged why it warns.
    Warning,
    /// The FMU could not complete the step. `terminated` and
    /// `last_successful_time` come from fmi2GetBooleanStatus(fmi2Terminated)
    /// and fmi2GetRealStatus(fmi2LastSuccessfulTime); when the FMU does not
    /// answer them, `terminated` is `true` and the time is the step's start.
    Discard {
        /// Whether the FMU wants the simulation to end (`fmi2Terminated`).
        terminated: bool,
        /// The time up to which the step was computed (s).
        last_successful_time: f64,
    },
}

/// Options of `fmi2Instantiate` and the instance's log sink.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InstanceOptions {
    /// The `loggingOn` argument.
    pub logging_on: bool,
    /// How many log lines are kept.
    pub log_capacity: usize,
    /// Which log lines are also written to standard error as they arrive.
    pub echo: LogEcho,
}

impl Default for InstanceOptions {
    fn default() -> Self {
        Self {
            logging_on: false,
            log_capacity: 64,
            echo: LogEcho::Errors,
        }
    }
}

fn to_fmi_bool(value: bool) -> fmi2Boolean {
    if value {
        fmi2True
    } else {
        fmi2False
    }
}

/// Where the instance is in the FMI 2.0 state machine, as far as the master
/// needs to know. The two phases after a failure come last, so that the guard tells them
/// from the others with one comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    /// An fmi2Error (or an unanswered fmi2Pending) was returned.
    Errored,
    /// fmi2Fatal or an invalid status was returned.
    Fatal,
}

/// The component and what must outlive it. Dropped when the instance and
/// all of its saved states are gone.
struct Core {
    shared: Arc<Shared>,
    component: fmi2Component,
    /// States dropped without the instance (stored as addresses); freed by
    /// the instance at its next state call or when the component is freed.
    orphans: Mutex<Vec<usize>>,
    fatal: AtomicBool,
    _callbacks: Box<fmi2CallbackFunctions>,
    log: Box<LogEnv>,
    _name: CString,
    /// The instance and model as the crash guard names them.
    label: String,
}

/// What the calls made at every communication step (`fmi2GetReal`, `fmi2SetReal`,
/// `fmi2DoStep`) need, copied into the instance when it is made, so that such a call finds
/// them in the instance instead of through its core and the shared binding: the component,
/// the three functions, and the crash guard's sites of the three calls (made once, so that
/// marking such a call stores one pointer).
struct StepCalls {
    component: fmi2Component,
    get_real: GetRealFn,
    set_real: SetRealFn,
    do_step: DoStepFn,
    get_real_site: CallSite,
    set_real_site: CallSite,
    do_step_site: CallSite,
}

impl StepCalls {
    /// The calls of `core`'s component, with sites pointing into its label (the core
    /// outlives them: the instance holding them holds the core; the label's bytes do not move
    /// when the `Core` does).
    fn new(core: &Core) -> Self {
        let functions = core.shared.binding.functions();
        Self {
            component: core.component,
            get_real: functions.get_real,
            set_real: functions.set_real,
            do_step: functions.do_step,
            get_real_site: CallSite::new(&core.label, "fmi2GetReal"),
            set_real_site: CallSite::new(&core.label, "fmi2SetReal"),
            do_step_site: CallSite::new(&core.label, "fmi2DoStep"),
        }
    }
}

// SAFETY: the component is only called through `Instance` methods taking `&mut self`, as
// through the core; the functions stay loaded and the label alive while the instance holds
// its core; the sites are only read.
unsafe impl Send for StepCalls {}
// SAFETY: see `Send`: shared references never call the component.
unsafe impl Sync for StepCalls {}

// SAFETY: the component is only called through `Instance` methods taking
// `&mut self` (one caller at a time) and from `Core::drop` (sole owner).
// `FmuState` never calls the FMU; it hands its pointer over through the
// `orphans` mutex. The log environment is protected by its own mutex.
unsafe impl Send for Core {}
// SAFETY: see `Send`: shared references never reach the component.
unsafe impl Sync for Core {}

impl Core {
    /// Frees the states queued by dropped `FmuState`s.
    ///
    /// # Safety
    /// The caller has exclusive use of the component.
    unsafe fn free_orphans(&self) {
        let orphans: Vec<usize> = {
            let mut queue = self.orphans.lock().unwrap_or_else(|p| p.into_inner());
            queue.drain(..).collect()
        };
        for address in orphans {
            let mut state = address as fmi2FMUstate;
            // SAFETY: the state was created by this component and is freed once.
            unsafe { (self.shared.binding.functions().free_fmu_state)(self.component, &mut state) };
        }
    }
}

impl Drop for Core {
    fn drop(&mut self) {
        if self.fatal.load(Ordering::Acquire) {
            return;
        }
        let site = CallSite::new(&self.label, "fmi2FreeInstance");
        let _call = CallMark::enter(&site);
        // SAFETY: sole owner; the states belong to this component and
        // FreeInstance is the last call; the callbacks outlive it.
        unsafe {
            self.free_orphans();
            (self.shared.binding.functions().free_instance)(self.component);
        }
    }
}

/// A saved FMU state (`fmi2FMUstate`). Freed with fmi2FreeFMUstate by
/// [`Instance::free_fmu_state`] or, after being dropped, by its instance.
pub struct FmuState {
    core: Arc<Core>,
    state: fmi2FMUstate,
    phase: Phase,
}

// SAFETY: the pointer is only handed back to the FMU by the owning
// `Instance` (`&mut self`) or queued through a mutex on drop.
unsafe impl Send for FmuState {}
// SAFETY: `&FmuState` gives no access to the pointer's target.
unsafe impl Sync for FmuState {}

impl fmt::Debug for FmuState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FmuState")
            .field("phase", &self.phase)
            .finish_non_exhaustive()
    }
}

impl Drop for FmuState {
    fn drop(&mut self) {
        if !self.state.is_null() {
            let mut queue = self.core.orphans.lock().unwrap_or_else(|p| p.into_inner());
            queue.push(self.state as usize);
        }
    }
}

/// One FMU instance (an `fmi2Component` in Co-Simulation mode).
pub struct Instance {
    core: Arc<Core>,
    /// The component, functions and sites of the calls made at every step.
    step: StepCalls,
    name: String,
    phase: Phase,
}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("phase", &self.phase)
            .finish_non_exhaustive()
    }
}

/// Functions still allowed after fmi2Error.
const ALLOWED_AFTER_ERROR: &[&str] = &[
    "fmi2Reset",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2DeSerializeFMUstate",
];

impl Instance {
    /// `fmi2Instantiate` of `fmu` as a Co-Simulation slave, not visible, with
    /// the GUID of the description and the resource URI of the extracted folder.
    pub fn new(fmu: &Fmu, name: &str, options: &InstanceOptions) -> Result<Self, FmiError> {
        let shared = fmu.shared();
        let c_name = CString::new(name).map_err(|_| FmiError::Refused {
            function: "fmi2Instantiate",
            instance: name.to_owned(),
            reason: "the instance name contains a NUL byte".into(),
        })?;
        let guid =
            CString::new(shared.description.guid.as_str()).map_err(|_| FmiError::Refused {
                function: "fmi2Instantiate",
                instance: name.to_owned(),
                reason: "the GUID contains a NUL byte".into(),
            })?;
        let mut log = LogEnv::new(LogSink::new(options.log_capacity, options.echo));
        let callbacks = log.callbacks();
        let functions = shared.binding.functions();
        let label = crash::label(name, &shared.description.model_name);
        let site = CallSite::new(&label, "fmi2Instantiate");
        let call = CallMark::enter(&site);
        // SAFETY: all strings are NUL-terminated and, like `callbacks` and the
        // log environment it points to, outlive the component (they are
        // moved into `Core`, which frees the component before dropping them).
        let component = unsafe {
            (functions.instantiate)(
                c_name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                shared.resource_uri.as_ptr(),
                &*callbacks,
                fmi2False,
                to_fmi_bool(options.logging_on),
            )
        };
        drop(call);
        if component.is_null() {
            return Err(FmiError::InstantiateFailed {
                instance: name.to_owned(),
                log: log.sink().lines(),
            });
        }
        let core = Arc::new(Core {
            shared: Arc::clone(shared),
            component,
            orphans: Mutex::new(Vec::new()),
            fatal: AtomicBool::new(false),
            _callbacks: callbacks,
            log,
            _name: c_name,
            label,
        });
        Ok(Instance {
            step: StepCalls::new(&core),
            core,
            name: name.to_owned(),
            phase: Phase::Instantiated,
        })
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model description of the FMU this is an instance of.
    pub fn model_description(&self) -> &ModelDescription {
        &self.core.shared.description
    }

    /// A copy of the FMU's kept log lines, oldest first.
    pub fn log_lines(&self) -> Vec<LogLine> {
        self.core.log.sink().lines()
    }

    /// Removes and returns the kept log lines.
    pub fn take_log_lines(&self) -> Vec<LogLine> {
        self.core.log.sink().take()
    }

    /// Whether an fmi2Error was returned and not yet cleared by Reset or
    /// SetFMUstate.
    pub fn is_errored(&self) -> bool {
        self.phase == Phase::Errored
    }

    /// Whether fmi2Fatal was returned: the instance is unusable.
    pub fn is_fatal(&self) -> bool {
        self.phase == Phase::Fatal
    }

    fn refused(&self, function: &'static str, reason: impl Into<String>) -> FmiError {
        FmiError::Refused {
            function,
            instance: self.name.clone(),
            reason: reason.into(),
        }
    }

    /// Refuses calls after fmi2Fatal, and after fmi2Error all but those the standard allows.
    /// The mark it returns names the call of `site` for the crash guard while it is alive.
    #[inline(always)]
    fn guard<'site>(&self, site: &'site CallSite) -> Result<CallMark<'site>, FmiError> {
        // Errored or Fatal.
        if self.phase >= Phase::Errored {
            self.guard_after_failure(site.function())?;
        }
        Ok(CallMark::enter(site))
    }

    /// The crash guard's site of a call of `function` on this instance.
    fn site(&self, function: &'static str) -> CallSite {
        CallSite::new(&self.core.label, function)
    }

    #[cold]
    fn guard_after_failure(&self, function: &'static str) -> Result<(), FmiError> {
        match self.phase {
            Phase::Fatal => Err(self.refused(
                function,
                "an earlier call returned fmi2Fatal; the FMU must not be called any more",
            )),
            Phase::Errored if !ALLOWED_AFTER_ERROR.contains(&function) => Err(self.refused(
                function,
                "an earlier call returned fmi2Error; only reset or set_fmu_state may follow",
            )),
            _ => Ok(()),
        }
    }

    #[inline]
    fn same_len(&self, function: &'static str, vrs: usize, values: usize) -> Result<(), FmiError> {
        if vrs == values {
            Ok(())
        } else {
            Err(self.lengths_differ(function, vrs, values))
        }
    }

    #[cold]
    #[inline(never)]
    fn lengths_differ(&self, function: &'static str, vrs: usize, values: usize) -> FmiError {
        self.refused(
            function,
            format!("{vrs} value references but {values} values"),
        )
    }

    fn status_error(&self, function: &'static str, status: Status) -> FmiError {
        FmiError::Status {
            function,
            instance: self.name.clone(),
            status,
            log: self.log_lines(),
        }
    }

    /// Maps a returned status: Ok/Warning succeed; Error and Fatal change the
    /// phase; everything but Ok/Warning is an error.
    #[inline(always)]
    fn check(&mut self, function: &'static str, raw: c_int) -> Result<Status, FmiError> {
        let status = Status::from_raw(raw);
        match status {
            Status::Known(fmi2Status::fmi2OK) | Status::Known(fmi2Status::fmi2Warning) => {
                Ok(status)
            }
            _ => Err(self.failed(function, status)),
        }
    }

    /// The error for a status other than Ok and Warning, after recording the phase it leaves.
    #[cold]
    fn failed(&mut self, function: &'static str, status: Status) -> FmiError {
        match status {
            Status::Known(fmi2Status::fmi2OK)
            | Status::Known(fmi2Status::fmi2Warning)
            | Status::Known(fmi2Status::fmi2Discard) => {}
            Status::Known(fmi2Status::fmi2Error) | Status::Known(fmi2Status::fmi2Pending) => {
                self.phase = Phase::Errored
            }
            Status::Known(fmi2Status::fmi2Fatal) | Status::Invalid(_) => self.mark_fatal(),
        }
        self.status_error(function, status)
    }

    fn mark_fatal(&mut self) {
        self.phase = Phase::Fatal;
        self.core.fatal.store(true, Ordering::Release);
    }

    fn component(&self) -> fmi2Component {
        self.core.component
    }

    fn functions(&self) -> &super::binding::Functions {
        self.core.shared.binding.functions()
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2SetupExperiment";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: live component, exclusive access through `&mut self`.
        let raw = unsafe {
            (self.functions().setup_experiment)(
                self.component(),
                to_fmi_bool(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                to_fmi_bool(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        self.check(F, raw).map(drop)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2EnterInitializationMode";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: live component, exclusive access.
        let raw = unsafe { (self.functions().enter_initialization_mode)(self.component()) };
        self.check(F, raw)?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2ExitInitializationMode";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: live component, exclusive access.
        let raw = unsafe { (self.functions().exit_initialization_mode)(self.component()) };
        self.check(F, raw)?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2Terminate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: live component, exclusive access.
        let raw = unsafe { (self.functions().terminate)(self.component()) };
        self.check(F, raw)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the instantiated state with start values. Clears
    /// an earlier fmi2Error.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        const F: &str = "fmi2Reset";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: live component, exclusive access.
        let raw = unsafe { (self.functions().reset)(self.component()) };
        self.check(F, raw)?;
        self.phase = Phase::Instantiated;
        Ok(())
    }

    /// `fmi2GetReal`; `values` must be as long as `vrs`. Does not allocate.
    #[inline(always)]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetReal";
        let raw = {
            let _call = self.guard(&self.step.get_real_site)?;
            if vrs.len() != values.len() {
                return Err(self.lengths_differ(F, vrs.len(), values.len()));
            }
            // SAFETY: both buffers hold `vrs.len()` elements; exclusive access.
            unsafe {
                (self.step.get_real)(
                    self.step.component,
                    vrs.as_ptr(),
                    vrs.len(),
                    values.as_mut_ptr(),
                )
            }
        };
        self.check(F, raw).map(drop)
    }

    /// `fmi2SetReal`; `values` must be as long as `vrs`. Does not allocate.
    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetReal";
        let raw = {
            let _call = self.guard(&self.step.set_real_site)?;
            if vrs.len() != values.len() {
                return Err(self.lengths_differ(F, vrs.len(), values.len()));
            }
            // SAFETY: both buffers hold `vrs.len()` elements; exclusive access.
            unsafe {
                (self.step.set_real)(
                    self.step.component,
                    vrs.as_ptr(),
                    vrs.len(),
                    values.as_ptr(),
                )
            }
        };
        self.check(F, raw).map(drop)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetInteger";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.same_len(F, vrs.len(), values.len())?;
        // SAFETY: both buffers hold `vrs.len()` elements; exclusive access.
        let raw = unsafe {
            (self.functions().get_integer)(
                self.component(),
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check(F, raw).map(drop)
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetInteger";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.same_len(F, vrs.len(), values.len())?;
        // SAFETY: both buffers hold `vrs.len()` elements; exclusive access.
        let raw = unsafe {
            (self.functions().set_integer)(
                self.component(),
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
            )
        };
        self.check(F, raw).map(drop)
    }

    /// `fmi2GetBoolean`, converted through a stack buffer (no allocation).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetBoolean";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.same_len(F, vrs.len(), values.len())?;
        let mut buffer = [fmi2False; BOOL_CHUNK];
        for (vr_chunk, value_chunk) in vrs.chunks(BOOL_CHUNK).zip(values.chunks_mut(BOOL_CHUNK)) {
            let n = vr_chunk.len();
            // SAFETY: `buffer` holds at least `n` elements; exclusive access.
            let raw = unsafe {
                (self.functions().get_boolean)(
                    self.component(),
                    vr_chunk.as_ptr(),
                    n,
                    buffer.as_mut_ptr(),
                )
            };
            self.check(F, raw)?;
            for (out, &b) in value_chunk.iter_mut().zip(&buffer[..n]) {
                *out = b != fmi2False;
            }
        }
        Ok(())
    }

    /// `fmi2SetBoolean`, converted through a stack buffer (no allocation).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetBoolean";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.same_len(F, vrs.len(), values.len())?;
        let mut buffer = [fmi2False; BOOL_CHUNK];
        for (vr_chunk, value_chunk) in vrs.chunks(BOOL_CHUNK).zip(values.chunks(BOOL_CHUNK)) {
            let n = vr_chunk.len();
            for (slot, &b) in buffer.iter_mut().zip(value_chunk) {
                *slot = to_fmi_bool(b);
            }
            // SAFETY: `buffer` holds at least `n` initialised elements.
            let raw = unsafe {
                (self.functions().set_boolean)(
                    self.component(),
                    vr_chunk.as_ptr(),
                    n,
                    buffer.as_ptr(),
                )
            };
            self.check(F, raw)?;
        }
        Ok(())
    }

    /// `fmi2GetString`; the strings are copied before the next FMU call.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmiError> {
        const F: &str = "fmi2GetString";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        let mut pointers: Vec<fmi2String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: `pointers` holds `vrs.len()` elements; exclusive access.
        let raw = unsafe {
            (self.functions().get_string)(
                self.component(),
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
            )
        };
        self.check(F, raw)?;
        Ok(pointers
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: the FMU returns NUL-terminated strings valid
                    // until its next call; they are copied right away.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect())
    }

    /// `fmi2SetString` (the FMU copies the strings).
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetString";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.same_len(F, vrs.len(), values.len())?;
        let owned = values
            .iter()
            .map(|v| CString::new(*v))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.refused(F, "a value contains a NUL byte"))?;
        let pointers: Vec<fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: `pointers` holds `vrs.len()` strings alive for the call.
        let raw = unsafe {
            (self.functions().set_string)(
                self.component(),
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_ptr(),
            )
        };
        self.check(F, raw).map(drop)
    }

    /// `fmi2DoStep` from `current_time` over `step`. On fmi2Discard the
    /// terminated flag and last successful time are queried. fmi2Pending is
    /// not supported (no asynchronous steps): the step is cancelled and an
    /// error returned. Does not allocate unless it fails.
    #[inline(always)]
    pub fn do_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepResult, FmiError> {
        let raw = {
            let _call = self.guard(&self.step.do_step_site)?;
            // SAFETY: live component, exclusive access.
            unsafe {
                (self.step.do_step)(
                    self.step.component,
                    current_time,
                    step,
                    to_fmi_bool(no_set_fmu_state_prior),
                )
            }
        };
        if raw == fmi2Status::fmi2OK as c_int {
            Ok(StepResult::Ok)
        } else {
            self.step_not_ok(current_time, raw)
        }
    }

    /// The outcome of an `fmi2DoStep` from `current_time` that did not return fmi2OK: a
    /// warning, a discarded step (with the calls that ask why, still in the crash guard's mark
    /// of the step), or an error, after a pending step is cancelled.
    #[cold]
    #[inline(never)]
    fn step_not_ok(&mut self, current_time: f64, raw: c_int) -> Result<StepResult, FmiError> {
        const F: &str = "fmi2DoStep";
        let site = self.step.do_step_site;
        let _call = CallMark::enter(&site);
        match Status::from_raw(raw) {
            Status::Known(fmi2Status::fmi2OK) => Ok(StepResult::Ok),
            Status::Known(fmi2Status::fmi2Warning) => Ok(StepResult::Warning),
            Status::Known(fmi2Status::fmi2Discard) => Ok(self.discarded(current_time)),
            Status::Known(fmi2Status::fmi2Pending) => {
                // SAFETY: CancelStep is the call the standard allows after Pending.
                unsafe { (self.functions().cancel_step)(self.component()) };
                self.phase = Phase::Errored;
                Err(self.status_error(F, Status::Known(fmi2Status::fmi2Pending)))
            }
            _ => self.check(F, raw).map(|_| StepResult::Ok),
        }
    }

    #[cold]
    fn discarded(&mut self, current_time: f64) -> StepResult {
        let mut terminated = fmi2True;
        let mut last = current_time;
        let functions = *self.functions();
        // SAFETY: out-pointers to locals; exclusive access.
        let (terminated_raw, time_raw) = unsafe {
            (
                (functions.get_boolean_status)(self.component(), fmi2Terminated, &mut terminated),
                (functions.get_real_status)(self.component(), fmi2LastSuccessfulTime, &mut last),
            )
        };
        let answered = |raw| {
            matches!(
                Status::from_raw(raw),
                Status::Known(fmi2Status::fmi2OK) | Status::Known(fmi2Status::fmi2Warning)
            )
        };
        StepResult::Discard {
            terminated: !answered(terminated_raw) || terminated != fmi2False,
            last_successful_time: if answered(time_raw) {
                last
            } else {
                current_time
            },
        }
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetDebugLogging";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        let owned = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.refused(F, "a category contains a NUL byte"))?;
        let pointers: Vec<fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: `pointers` holds `categories.len()` strings alive for the call.
        let raw = unsafe {
            (self.functions().set_debug_logging)(
                self.component(),
                to_fmi_bool(on),
                pointers.len(),
                pointers.as_ptr(),
            )
        };
        self.check(F, raw).map(drop)
    }

    fn own_state(&self, function: &'static str, state: &FmuState) -> Result<(), FmiError> {
        if Arc::ptr_eq(&state.core, &self.core) && !state.state.is_null() {
            Ok(())
        } else {
            Err(self.refused(function, "the state belongs to another instance"))
        }
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, FmiError> {
        const F: &str = "fmi2GetFMUstate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: exclusive access to the component.
        unsafe { self.core.free_orphans() };
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a NULL state asks the FMU to allocate one.
        let raw = unsafe { (self.functions().get_fmu_state)(self.component(), &mut state) };
        let result = self.check(F, raw);
        let saved = FmuState {
            core: Arc::clone(&self.core),
            state,
            phase: self.phase,
        };
        result.map(|_| saved)
    }

    /// `fmi2GetFMUstate` into an existing state of this instance (the FMU
    /// reuses its memory).
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Result<(), FmiError> {
        const F: &str = "fmi2GetFMUstate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.own_state(F, state)?;
        // SAFETY: the state was created by this component; exclusive access.
        let raw = unsafe { (self.functions().get_fmu_state)(self.component(), &mut state.state) };
        self.check(F, raw)?;
        state.phase = self.phase;
        Ok(())
    }

    /// `fmi2SetFMUstate`. Clears an earlier fmi2Error.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), FmiError> {
        const F: &str = "fmi2SetFMUstate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.own_state(F, state)?;
        // SAFETY: the state was created by this component; exclusive access.
        let raw = unsafe { (self.functions().set_fmu_state)(self.component(), state.state) };
        self.check(F, raw)?;
        self.phase = state.phase;
        Ok(())
    }

    /// `fmi2FreeFMUstate`, now rather than later.
    pub fn free_fmu_state(&mut self, mut state: FmuState) -> Result<(), FmiError> {
        const F: &str = "fmi2FreeFMUstate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.own_state(F, &state)?;
        // SAFETY: the state was created by this component; after the call the
        // FMU has set it to NULL (or it is forgotten below either way).
        let raw = unsafe { (self.functions().free_fmu_state)(self.component(), &mut state.state) };
        state.state = std::ptr::null_mut();
        self.check(F, raw).map(drop)
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, FmiError> {
        const F: &str = "fmi2SerializeFMUstate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        self.own_state(F, state)?;
        let mut size = 0usize;
        // SAFETY: out-pointer to a local; the state is this component's.
        let raw = unsafe {
            (self.functions().serialized_fmu_state_size)(self.component(), state.state, &mut size)
        };
        self.check("fmi2SerializedFMUstateSize", raw)?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes as the FMU asked for.
        let raw = unsafe {
            (self.functions().serialize_fmu_state)(
                self.component(),
                state.state,
                bytes.as_mut_ptr().cast(),
                size,
            )
        };
        self.check(F, raw)?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state of this instance.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmiError> {
        const F: &str = "fmi2DeSerializeFMUstate";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        // SAFETY: exclusive access to the component.
        unsafe { self.core.free_orphans() };
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` is valid for its length; a NULL state asks the FMU
        // to allocate one.
        let raw = unsafe {
            (self.functions().de_serialize_fmu_state)(
                self.component(),
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut state,
            )
        };
        let result = self.check(F, raw);
        let restored = FmuState {
            core: Arc::clone(&self.core),
            state,
            phase: Phase::Stepping,
        };
        result.map(|_| restored)
    }

    /// `fmi2GetDirectionalDerivative` (FMI 2.0, section 2.1.9): `sensitivity = J seed` with
    /// `J = d unknowns / d knowns`, the partial derivatives of the Real variables `unknowns`
    /// (state derivatives or outputs) with respect to the Real variables `knowns` (states or
    /// inputs), in the units of unknown per unit of known. `seed` must be as long as `knowns`
    /// and `sensitivity` as long as `unknowns`; refused without calling the FMU when the model
    /// description does not declare `providesDirectionalDerivative="true"`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        let site = self.site(F);
        let _call = self.guard(&site)?;
        let provided = self
            .model_description()
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.provides_directional_derivative);
        if !provided {
            return Err(self.refused(
                F,
                "the model description does not declare providesDirectionalDerivative",
            ));
        }
        self.same_len(F, knowns.len(), seed.len())?;
        self.same_len(F, unknowns.len(), sensitivity.len())?;
        // SAFETY: `unknowns` and `sensitivity` hold `unknowns.len()` elements, `knowns` and
        // `seed` `knowns.len()`; exclusive access.
        let raw = unsafe {
            (self.functions().get_directional_derivative)(
                self.component(),
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        };
        self.check(F, raw).map(drop)
    }
}

/// Booleans converted per call without allocating.
const BOOL_CHUNK: usize = 64;

impl Drop for Instance {
    fn drop(&mut self) {
        if self.phase == Phase::Stepping {
            // A running slave is terminated before it is freed; its status
            // no longer matters. Never after fmi2Error or fmi2Fatal.
            // SAFETY: live component, exclusive access.
            unsafe { (self.functions().terminate)(self.component()) };
        }
        // FreeInstance follows in `Core::drop` once no saved state is left.
    }
}

impl Fmu {
    /// [`Instance::new`] of this FMU.
    pub fn instantiate(&self, name: &str, options: &InstanceOptions) -> Result<Instance, FmiError> {
        Instance::new(self, name, options)
    }
}
