//! Support for the FMU crates' tests: a safe harness over the exported C functions and a generic
//! conformance runner, for any `&'static` [`FmuDefinition`] built on this layer.
//!
//! Everything here goes through the `extern "C"` functions of [`crate::exports`] (and
//! [`crate::instantiate`], which is what each FMU's `fmi2Instantiate` forwards to), exactly as
//! an importer would call them, so a test that uses it tests the C ABI and not the Rust types
//! behind it. The module is public and not gated on `cfg(test)` so that other crates' tests
//! can use it; nothing in the layer itself calls it.
//!
//! - [`Capture`] and [`capturing_logger`]: a logger that records every message.
//! - [`TestInstance`]: one instance with its logger, freed on drop; helpers that set and get
//!   variables by name, drive the state machine, and save, restore and (de)serialize states
//!   ([`FmuState`], freed on drop).
//! - [`Conformance`] and [`run_conformance`]: the generic checks of the FMI 2.0 Co-Simulation
//!   rules (states, arguments, values, steps, FMU states) that need no knowledge of the model,
//!   returning the list of problems found (empty: conforming).

use std::ffi::{c_void, CStr, CString};
use std::ptr;
use std::sync::{Mutex, PoisonError};

use crate::definition::{Causality, FmuDefinition, ValueReference, Variable, VariableType};
use crate::exports::*;
use crate::sys::fmi2Status::{fmi2Error, fmi2OK};
use crate::sys::*;

/// One message the layer passed to the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub format: String,
    pub message: String,
}

/// Where [`capturing_logger`] records messages; its address is the component environment.
#[derive(Debug, Default)]
pub struct Capture {
    lines: Mutex<Vec<LogLine>>,
}

impl Capture {
    /// Every message recorded so far, emptying the record.
    pub fn take(&self) -> Vec<LogLine> {
        std::mem::take(&mut *self.lines.lock().unwrap_or_else(PoisonError::into_inner))
    }

    fn push(&self, line: LogLine) {
        self.lines
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(line);
    }
}

/// Non-variadic stand-in for the C-variadic logger (stable Rust cannot define a variadic
/// function). The layer always calls the logger with the format `"%s"` and exactly one variadic
/// argument, the message pointer (see [`crate::sys::fmi2CallbackLogger`]). On the SysV x86-64
/// and AArch64 Linux calling conventions a variadic call passes its first six integer/pointer
/// arguments in the same registers as a non-variadic one (x86-64 only adds the vector-register
/// count in `al`, which a non-variadic callee ignores), so this function reads the message
/// exactly where a variadic callee's `va_arg` would. It is only sound for callers that behave
/// like this layer; it is no logger for arbitrary C code.
unsafe extern "C" fn capture_logger(
    environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    message: fmi2String,
) {
    let text = |p: fmi2String| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            // SAFETY: the layer passes NUL-terminated strings.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: the environment is the address of a `Capture` that outlives the instance.
    let Some(capture) = (unsafe { environment.cast::<Capture>().as_ref() }) else {
        return;
    };
    capture.push(LogLine {
        instance: text(instance_name),
        status,
        category: text(category),
        format: text(format),
        message: text(message),
    });
}

/// The capturing logger as the variadic pointer type of `fmi2CallbackFunctions`; its
/// component environment must point to a [`Capture`].
pub fn capturing_logger() -> fmi2CallbackLogger {
    type Plain = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        fmi2String,
    );
    type Variadic = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    );
    // SAFETY: see `capture_logger`: the layer calls it with exactly the arguments it reads.
    Some(unsafe { std::mem::transmute::<Plain, Variadic>(capture_logger as Plain) })
}

/// Callbacks that log into `capture` (no memory callbacks, no step-finished callback).
pub fn callbacks_for(capture: &Capture) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: capturing_logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::from_ref(capture).cast_mut().cast::<c_void>(),
    }
}

/// The variable of `definition` called `name`.
pub fn variable(definition: &FmuDefinition, name: &str) -> Result<&'static Variable, String> {
    let variables: &'static [Variable] = definition.variables;
    variables.iter().find(|v| v.name == name).ok_or_else(|| {
        format!(
            "{} declares no variable named {name:?}",
            definition.model_identifier
        )
    })
}

/// The signature of `fmi2Instantiate`, the one function each FMU crate exports itself.
pub type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;

/// Checks an FMU crate's own exported `fmi2Instantiate` (`instantiate`) for `definition`: a
/// wrong GUID gives NULL and one log line naming `fmuGUID`, and the right one gives an instance
/// in the instantiated state (fmi2DoStep refused as not allowed). Returns what failed.
pub fn exported_instantiate_problems(
    definition: &FmuDefinition,
    instantiate: InstantiateFn,
) -> Vec<String> {
    let mut problems = Vec::new();
    let capture = Capture::default();
    let callbacks = callbacks_for(&capture);
    let Ok(guid) = CString::new(definition.guid) else {
        return vec![format!("GUID {:?} holds a NUL byte", definition.guid)];
    };
    // SAFETY: valid strings and callbacks that outlive every instance made here.
    let make = |guid: &CStr| unsafe {
        instantiate(
            c"exported".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            fmi2False,
            fmi2False,
        )
    };
    let wrong = make(c"{00000000-0000-0000-0000-000000000000}");
    if !wrong.is_null() {
        problems.push("a wrong GUID gave an instance".to_string());
        // SAFETY: an instance this function made, freed once.
        unsafe { fmi2FreeInstance(wrong) };
    }
    let lines = capture.take();
    if !(lines.len() == 1 && lines[0].message.starts_with("fmi2Instantiate: fmuGUID")) {
        problems.push(format!(
            "a wrong GUID logged {lines:?}, not one line naming fmuGUID"
        ));
    }
    let c = make(&guid);
    if c.is_null() {
        problems.push(format!("the right GUID gave NULL: {:?}", capture.take()));
        return problems;
    }
    // SAFETY: a live instance made above.
    let status = unsafe { fmi2DoStep(c, 0.0, definition.default_experiment.step_size, fmi2False) };
    let lines = capture.take();
    if status != fmi2Error
        || !lines
            .first()
            .is_some_and(|l| l.message.starts_with("fmi2DoStep: not allowed"))
    {
        problems.push(format!(
            "fmi2DoStep right after instantiation returned {status:?} and logged {lines:?}"
        ));
    }
    // SAFETY: freed once.
    unsafe { fmi2FreeInstance(c) };
    problems
}

/// One FMU instance created through `fmi2Instantiate` (logging on), with its logger; freed by
/// `fmi2FreeInstance` on drop. The helpers return the `fmi2Status` of the call (the `_vr`
/// forms and the state-machine calls) or, by name, a `Result` whose error names the call, its
/// status and the messages logged.
pub struct TestInstance {
    definition: &'static FmuDefinition,
    component: fmi2Component,
    capture: Box<Capture>,
}

impl TestInstance {
    /// Instantiates `definition` as Co-Simulation with its GUID and logging on.
    pub fn new(definition: &'static FmuDefinition, name: &str) -> Result<Self, String> {
        let capture = Box::<Capture>::default();
        let callbacks = callbacks_for(&capture);
        let name = CString::new(name).map_err(|e| format!("instance name {name:?}: {e}"))?;
        let guid = CString::new(definition.guid)
            .map_err(|e| format!("guid {:?}: {e}", definition.guid))?;
        // SAFETY: valid strings and callbacks; the capture outlives the instance (dropped after
        // `fmi2FreeInstance` in `Drop`), and the layer copies the callback struct.
        let component = unsafe {
            crate::instantiate(
                definition,
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &callbacks,
                fmi2False,
                fmi2True,
            )
        };
        if component.is_null() {
            return Err(format!(
                "fmi2Instantiate of {} returned NULL: {:?}",
                definition.model_identifier,
                capture.take()
            ));
        }
        Ok(TestInstance {
            definition,
            component,
            capture,
        })
    }

    pub fn definition(&self) -> &'static FmuDefinition {
        self.definition
    }

    /// The raw component, for calling the C functions directly.
    pub fn component(&self) -> fmi2Component {
        self.component
    }

    /// Every message so far, emptying the record.
    pub fn take_lines(&self) -> Vec<LogLine> {
        self.capture.take()
    }

    /// The messages of status Error or Fatal so far, emptying the record of all messages.
    pub fn take_errors(&self) -> Vec<LogLine> {
        self.take_lines()
            .into_iter()
            .filter(|l| matches!(l.status, fmi2Error | fmi2Status::fmi2Fatal))
            .collect()
    }

    /// `Ok` for `fmi2OK`; otherwise an error naming `what`, the status and the messages logged.
    pub fn expect_ok(&self, status: fmi2Status, what: &str) -> Result<(), String> {
        if status == fmi2OK {
            Ok(())
        } else {
            Err(format!(
                "{what} returned {status:?}: {:?}",
                self.take_lines()
            ))
        }
    }

    /// The value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Result<ValueReference, String> {
        variable(self.definition, name).map(|v| v.value_reference)
    }

    /// `fmi2SetupExperiment` without tolerance, with an optional stop time.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        let (defined, stop) = stop.map_or((fmi2False, 0.0), |s| (fmi2True, s));
        // SAFETY: a live component.
        unsafe { fmi2SetupExperiment(self.component, fmi2False, 0.0, start, defined, stop) }
    }

    pub fn enter(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2EnterInitializationMode(self.component) }
    }

    pub fn exit(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2ExitInitializationMode(self.component) }
    }

    /// Setup (no stop time), enter and exit initialization mode.
    pub fn initialize(&self, start: f64) -> Result<(), String> {
        self.expect_ok(
            self.setup(start, None),
            &format!("fmi2SetupExperiment(start = {start:?})"),
        )?;
        self.expect_ok(self.enter(), "fmi2EnterInitializationMode")?;
        self.expect_ok(self.exit(), "fmi2ExitInitializationMode")
    }

    pub fn do_step(&self, tc: f64, h: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2DoStep(self.component, tc, h, fmi2False) }
    }

    pub fn reset(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2Reset(self.component) }
    }

    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2Terminate(self.component) }
    }

    pub fn set_real_vr(&self, vr: ValueReference, value: f64) -> fmi2Status {
        // SAFETY: one element each.
        unsafe { fmi2SetReal(self.component, &vr, 1, &value) }
    }

    pub fn get_real_vr(&self, vr: ValueReference) -> (fmi2Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: one element each.
        let status = unsafe { fmi2GetReal(self.component, &vr, 1, &mut value) };
        (status, value)
    }

    pub fn set_integer_vr(&self, vr: ValueReference, value: i32) -> fmi2Status {
        // SAFETY: one element each.
        unsafe { fmi2SetInteger(self.component, &vr, 1, &value) }
    }

    pub fn get_integer_vr(&self, vr: ValueReference) -> (fmi2Status, i32) {
        let mut value = i32::MIN;
        // SAFETY: one element each.
        let status = unsafe { fmi2GetInteger(self.component, &vr, 1, &mut value) };
        (status, value)
    }

    pub fn set_boolean_vr(&self, vr: ValueReference, value: bool) -> fmi2Status {
        let value = if value { fmi2True } else { fmi2False };
        // SAFETY: one element each.
        unsafe { fmi2SetBoolean(self.component, &vr, 1, &value) }
    }

    pub fn get_boolean_vr(&self, vr: ValueReference) -> (fmi2Status, fmi2Boolean) {
        let mut value = -1;
        // SAFETY: one element each.
        let status = unsafe { fmi2GetBoolean(self.component, &vr, 1, &mut value) };
        (status, value)
    }

    /// `fmi2GetReal` of many value references at once.
    pub fn get_reals(&self, vrs: &[ValueReference]) -> Result<Vec<f64>, String> {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both slices hold `vrs.len()` elements.
        let status =
            unsafe { fmi2GetReal(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.expect_ok(status, &format!("fmi2GetReal({vrs:?})"))?;
        Ok(values)
    }

    pub fn set_real(&self, name: &str, value: f64) -> Result<(), String> {
        let status = self.set_real_vr(self.vr(name)?, value);
        self.expect_ok(status, &format!("fmi2SetReal({name} = {value:?})"))
    }

    pub fn get_real(&self, name: &str) -> Result<f64, String> {
        let (status, value) = self.get_real_vr(self.vr(name)?);
        self.expect_ok(status, &format!("fmi2GetReal({name})"))?;
        Ok(value)
    }

    pub fn set_integer(&self, name: &str, value: i32) -> Result<(), String> {
        let status = self.set_integer_vr(self.vr(name)?, value);
        self.expect_ok(status, &format!("fmi2SetInteger({name} = {value})"))
    }

    pub fn get_integer(&self, name: &str) -> Result<i32, String> {
        let (status, value) = self.get_integer_vr(self.vr(name)?);
        self.expect_ok(status, &format!("fmi2GetInteger({name})"))?;
        Ok(value)
    }

    pub fn set_boolean(&self, name: &str, value: bool) -> Result<(), String> {
        let status = self.set_boolean_vr(self.vr(name)?, value);
        self.expect_ok(status, &format!("fmi2SetBoolean({name} = {value})"))
    }

    pub fn get_boolean(&self, name: &str) -> Result<bool, String> {
        let (status, value) = self.get_boolean_vr(self.vr(name)?);
        self.expect_ok(status, &format!("fmi2GetBoolean({name})"))?;
        Ok(value != fmi2False)
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&self) -> Result<FmuState<'_>, String> {
        let mut raw: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live component and a slot holding NULL.
        let status = unsafe { fmi2GetFMUstate(self.component, &mut raw) };
        self.expect_ok(status, "fmi2GetFMUstate")?;
        Ok(FmuState { owner: self, raw })
    }

    /// `fmi2SetFMUstate` with a state of this FMU (from any of its instances).
    pub fn set_state(&self, state: &FmuState<'_>) -> fmi2Status {
        // SAFETY: a live state of this layer.
        unsafe { fmi2SetFMUstate(self.component, state.raw) }
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize(&self, state: &FmuState<'_>) -> Result<Vec<u8>, String> {
        let mut size = 0;
        // SAFETY: a live state and a writable size.
        let status = unsafe { fmi2SerializedFMUstateSize(self.component, state.raw, &mut size) };
        self.expect_ok(status, "fmi2SerializedFMUstateSize")?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes.
        let status = unsafe {
            fmi2SerializeFMUstate(self.component, state.raw, bytes.as_mut_ptr().cast(), size)
        };
        self.expect_ok(status, &format!("fmi2SerializeFMUstate(size = {size})"))?;
        Ok(bytes)
    }

    /// `fmi2SerializeFMUstate` with a buffer of `size` bytes, for size checks.
    pub fn serialize_with_size(&self, state: &FmuState<'_>, size: usize) -> fmi2Status {
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes.
        unsafe { fmi2SerializeFMUstate(self.component, state.raw, bytes.as_mut_ptr().cast(), size) }
    }

    /// `fmi2DeSerializeFMUstate` into a new state owned by this instance.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<FmuState<'_>, String> {
        let mut raw: fmi2FMUstate = ptr::null_mut();
        // SAFETY: `bytes` holds `bytes.len()` bytes; the slot holds NULL.
        let status = unsafe {
            fmi2DeSerializeFMUstate(self.component, bytes.as_ptr().cast(), bytes.len(), &mut raw)
        };
        self.expect_ok(
            status,
            &format!("fmi2DeSerializeFMUstate({} bytes)", bytes.len()),
        )?;
        Ok(FmuState { owner: self, raw })
    }
}

impl Drop for TestInstance {
    fn drop(&mut self) {
        // SAFETY: the component is live and freed exactly once.
        unsafe { fmi2FreeInstance(self.component) };
        self.component = ptr::null_mut();
    }
}

/// A saved FMU state, freed through its owner's `fmi2FreeFMUstate` on drop.
pub struct FmuState<'a> {
    owner: &'a TestInstance,
    raw: fmi2FMUstate,
}

impl FmuState<'_> {
    /// The raw state, for calling the C functions directly.
    pub fn raw(&self) -> fmi2FMUstate {
        self.raw
    }
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        // SAFETY: a live state of the owner's FMU, freed exactly once.
        unsafe { fmi2FreeFMUstate(self.owner.component, &mut self.raw) };
    }
}

/// Sets the inputs of an instance before `fmi2DoStep(tc, h)`; called with `tc`.
pub type Scenario<'a> = &'a (dyn Fn(&TestInstance, f64) -> Result<(), String> + Sync);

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
    pub definition: &'static FmuDefinition,
    /// Sets the inputs before each step ([`generic_inputs`] by default).
    pub scenario: Scenario<'a>,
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

/// Runs [`Conformance::run`] with the defaults of [`Conformance::new`] and `scenario`.
pub fn run_conformance(definition: &'static FmuDefinition, scenario: Scenario<'_>) -> Vec<String> {
    Conformance {
        scenario,
        ..Conformance::new(definition)
    }
    .run()
}

/// States the wrong-state matrix drives an instance into.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reach {
    Instantiated,
    Initialization,
    StepComplete,
    Terminated,
    Error,
}

/// One state-dependent call with valid arguments: the states where FMI 2.0 allows it, and the
/// states where the standard leaves room (debug reads after an error) and nothing is asserted.
struct Probe {
    name: &'static str,
    call: Box<dyn Fn(&TestInstance) -> fmi2Status>,
    allowed: &'static [Reach],
    unchecked: &'static [Reach],
}

/// Output bits after each step of a run.
type Trace = Vec<Vec<u64>>;

impl<'a> Conformance<'a> {
    /// Generic inputs, the default step size, 40 steps, the first nonzero Real parameter varied,
    /// no error state.
    pub fn new(definition: &'static FmuDefinition) -> Conformance<'static> {
        Conformance {
            definition,
            scenario: &generic_inputs,
            step_size: definition.default_experiment.step_size,
            steps: 40,
            varied_parameter: None,
            break_initialization: None,
        }
    }

    /// Every problem found, each naming the check, the function and the values; empty when the
    /// FMU passes: the wrong-state matrix, bad arguments (NULL, unknown value references,
    /// non-finite values, bad step sizes and communication points), exact step ends, two
    /// instances with different parameters interleaved and on two threads, save/restore and
    /// serialize/deserialize, and reset.
    pub fn run(&self) -> Vec<String> {
        let mut problems = Vec::new();
        problems.extend(self.wrong_states());
        for (check, result) in [
            ("bad arguments", self.bad_arguments()),
            ("step ends", self.step_ends()),
            ("independent instances", self.independent_instances()),
            ("save and restore", self.save_and_restore()),
            ("reset", self.reset_and_rerun()),
        ] {
            if let Err(problem) = result {
                problems.push(format!("{check}: {problem}"));
            }
        }
        problems
    }

    fn start(&self) -> f64 {
        self.definition.default_experiment.start_time
    }

    fn instance(&self, name: &str) -> Result<TestInstance, String> {
        TestInstance::new(self.definition, name)
    }

    /// The value references recorded after each step: Real and Integer outputs.
    fn outputs(&self) -> (Vec<ValueReference>, Vec<ValueReference>) {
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

    /// Steps `from..from + n` (time of step k is `t0 + k h`), the scenario setting the inputs
    /// before each; the output bits after each step. Non-finite outputs are a problem.
    fn run_steps(&self, instance: &TestInstance, from: u32, n: u32) -> Result<Trace, String> {
        let (reals, integers) = self.outputs();
        let h = self.step_size;
        let mut trace = Vec::with_capacity(n as usize);
        for k in from..from + n {
            let tc = self.start() + f64::from(k) * h;
            (self.scenario)(instance, tc)?;
            instance.expect_ok(
                instance.do_step(tc, h),
                &format!("fmi2DoStep(tc = {tc:?}, h = {h:?}) (step {k})"),
            )?;
            let values = instance.get_reals(&reals)?;
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(format!(
                    "output vr {} = {:?} after step {k}",
                    reals[i], values[i]
                ));
            }
            let mut bits: Vec<u64> = values.into_iter().map(f64::to_bits).collect();
            for &vr in &integers {
                let (status, value) = instance.get_integer_vr(vr);
                instance.expect_ok(status, &format!("fmi2GetInteger(vr {vr})"))?;
                bits.push(u64::from(value as u32));
            }
            trace.push(bits);
        }
        Ok(trace)
    }

    /// A new instance with `parameter` set (if any), initialized at the start time.
    fn configured(
        &self,
        name: &str,
        parameter: Option<(&str, f64)>,
    ) -> Result<TestInstance, String> {
        let instance = self.instance(name)?;
        if let Some((name, value)) = parameter {
            instance.set_real(name, value)?;
        }
        instance.initialize(self.start())?;
        Ok(instance)
    }

    /// An instance alone: configured, then run for all steps.
    fn alone(&self, name: &str, parameter: Option<(&str, f64)>) -> Result<Trace, String> {
        let instance = self.configured(name, parameter)?;
        self.run_steps(&instance, 0, self.steps)
    }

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
            Reach::Terminated | Reach::Error => (instance.reset(), "fmi2Reset"),
        };
        instance.expect_ok(status, what)
    }

    fn probes(&self) -> Vec<Probe> {
        use Reach::*;
        const LIVE: &[Reach] = &[
            Instantiated,
            Initialization,
            StepComplete,
            Terminated,
            Error,
        ];
        const READABLE: &[Reach] = &[Initialization, StepComplete, Terminated];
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
                unchecked: &[Error],
            },
            Probe {
                name: "fmi2GetBoolean",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2GetBoolean(i.component(), ptr::null(), 0, ptr::null_mut())
                }),
                allowed: READABLE,
                unchecked: &[Error],
            },
            Probe {
                name: "fmi2GetString",
                // SAFETY: no elements.
                call: Box::new(|i| unsafe {
                    fmi2GetString(i.component(), ptr::null(), 0, ptr::null_mut())
                }),
                allowed: READABLE,
                unchecked: &[Error],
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
                call: Box::new(|i| match i.get_state() {
                    Ok(_) => fmi2OK,
                    Err(_) => fmi2Error,
                }),
                allowed: &[Instantiated, Initialization, StepComplete, Terminated],
                unchecked: &[Error],
            },
            Probe {
                name: "fmi2GetRealStatus",
                // SAFETY: a writable value.
                call: Box::new(|i| unsafe {
                    fmi2GetRealStatus(i.component(), fmi2LastSuccessfulTime, &mut 0.0)
                }),
                allowed: &[StepComplete],
                unchecked: &[Terminated, Error],
            },
            Probe {
                name: "fmi2GetBooleanStatus",
                // SAFETY: a writable value.
                call: Box::new(|i| unsafe {
                    fmi2GetBooleanStatus(i.component(), fmi2Terminated, &mut 0)
                }),
                allowed: &[StepComplete],
                unchecked: &[Terminated, Error],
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
                unchecked: &[Error],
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
    /// refused calls return fmi2Error, log one error line that starts with the function's name,
    /// and leave the instance in its state.
    fn wrong_states(&self) -> Vec<String> {
        use Reach::*;
        let mut problems = Vec::new();
        for state in [
            Instantiated,
            Initialization,
            StepComplete,
            Terminated,
            Error,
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
                match errors.as_slice() {
                    [line] if line.message.starts_with(probe.name) => {}
                    _ => problems.push(format!(
                        "{at}: expected one error line starting with {}, got {errors:?}",
                        probe.name
                    )),
                }
                if let Err(problem) = self.still_usable(&instance, state) {
                    problems.push(format!("{at}: not usable afterwards: {problem}"));
                }
            }
        }
        problems
    }

    /// Checks that `status` is fmi2Error with exactly one error line containing every needle.
    fn refused(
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

    /// An unknown value reference: 9999, or one past the largest declared.
    fn unknown_vr(&self) -> ValueReference {
        let declared = |vr| {
            self.definition
                .variables
                .iter()
                .any(|v| v.value_reference == vr)
        };
        if declared(9999) {
            self.definition
                .variables
                .iter()
                .map(|v| v.value_reference)
                .max()
                .map_or(0, |m| m.saturating_add(1))
        } else {
            9999
        }
    }

    fn bad_arguments(&self) -> Result<(), String> {
        let instance = self.instance("bad-arguments")?;
        // Non-finite parameters are refused at Set, naming the parameter.
        for v in self.definition.variables {
            if v.causality == Causality::Parameter && matches!(v.kind, VariableType::Real { .. }) {
                for bad in [f64::NAN, f64::INFINITY] {
                    let status = instance.set_real_vr(v.value_reference, bad);
                    let what = format!("fmi2SetReal({} = {bad:?}) when instantiated", v.name);
                    Self::refused(&instance, status, &what, &["fmi2SetReal", v.name])?;
                }
            }
        }
        instance.initialize(self.start())?;
        let unknown = self.unknown_vr();
        let unknown_text = format!("unknown value reference {unknown}");
        let c = instance.component();
        let (mut real, mut int) = (0.0, 0);
        let u = &unknown_text;
        let check = |what: &str, status: fmi2Status, needles: &[&str]| {
            Self::refused(&instance, status, what, needles)
        };
        // SAFETY (all calls below): NULL only where the layer must check it; valid single
        // elements otherwise.
        let status = unsafe { fmi2GetReal(c, ptr::null(), 1, &mut real) };
        check("fmi2GetReal(vr NULL)", status, &["fmi2GetReal", "vr"])?;
        let status = unsafe { fmi2GetReal(c, &unknown, 1, ptr::null_mut()) };
        check("fmi2GetReal(value NULL)", status, &["fmi2GetReal", "value"])?;
        let status = unsafe { fmi2SetReal(c, &unknown, 1, ptr::null()) };
        check("fmi2SetReal(value NULL)", status, &["fmi2SetReal", "value"])?;
        let status = unsafe { fmi2GetReal(c, &unknown, 1, &mut real) };
        check("fmi2GetReal(unknown vr)", status, &["fmi2GetReal", u])?;
        let status = unsafe { fmi2SetReal(c, &unknown, 1, &0.0) };
        check("fmi2SetReal(unknown vr)", status, &["fmi2SetReal", u])?;
        let status = unsafe { fmi2GetInteger(c, &unknown, 1, &mut int) };
        check("fmi2GetInteger(unknown vr)", status, &["fmi2GetInteger", u])?;
        let status = unsafe { fmi2SetInteger(c, &unknown, 1, &0) };
        check("fmi2SetInteger(unknown vr)", status, &["fmi2SetInteger", u])?;
        let status = unsafe { fmi2GetBoolean(c, &unknown, 1, &mut int) };
        check("fmi2GetBoolean(unknown vr)", status, &["fmi2GetBoolean", u])?;
        let status = unsafe { fmi2SetBoolean(c, &unknown, 1, &0) };
        check("fmi2SetBoolean(unknown vr)", status, &["fmi2SetBoolean", u])?;
        // Non-finite inputs are refused naming the input, and leave its value unchanged.
        for v in self.definition.variables {
            if v.causality != Causality::Input || !matches!(v.kind, VariableType::Real { .. }) {
                continue;
            }
            let before = instance.get_real(v.name)?;
            let named = format!("({})", v.name);
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let status = instance.set_real_vr(v.value_reference, bad);
                let what = format!("fmi2SetReal({} = {bad:?})", v.name);
                Self::refused(&instance, status, &what, &["fmi2SetReal: ", &named])?;
            }
            let after = instance.get_real(v.name)?;
            if after.to_bits() != before.to_bits() {
                return Err(format!(
                    "{} changed from {before:?} to {after:?} by refused Sets",
                    v.name
                ));
            }
        }
        // Bad step sizes and communication points are refused, naming the value, and change
        // nothing.
        let (t0, h) = (self.start(), self.step_size);
        for (tc, step) in [
            (t0, 0.0),
            (t0, -h),
            (t0, f64::NAN),
            (t0, f64::INFINITY),
            (t0 + 10.0 * h, h),
            (t0 - h, h),
            (f64::NAN, h),
        ] {
            let status = instance.do_step(tc, step);
            let what = format!("fmi2DoStep(tc = {tc:?}, h = {step:?})");
            let named = if step.is_finite() && step > 0.0 {
                format!("currentCommunicationPoint = {tc:?}")
            } else {
                format!("communicationStepSize = {step:?}")
            };
            Self::refused(&instance, status, &what, &["fmi2DoStep: ", &named])?;
        }
        instance.expect_ok(
            instance.do_step(t0, h),
            "fmi2DoStep at the right point after refusals",
        )?;
        let status = instance.do_step(t0, h);
        let expected = format!("expected communication point is {:?}", t0 + h);
        let what = "fmi2DoStep repeated at the point just left";
        Self::refused(&instance, status, what, &["fmi2DoStep: ", &expected])?;
        // After the refused Sets and the step, every Real output is finite.
        for v in self.definition.variables {
            if v.causality == Causality::Output && matches!(v.kind, VariableType::Real { .. }) {
                let value = instance.get_real(v.name)?;
                if !value.is_finite() {
                    return Err(format!("output {} is {value:?} after the refusals", v.name));
                }
            }
        }
        // NULL components and states are harmless.
        // SAFETY: NULL is what is being tested.
        unsafe {
            fmi2FreeInstance(ptr::null_mut());
            if fmi2DoStep(ptr::null_mut(), t0, h, fmi2False) != fmi2Error {
                return Err("fmi2DoStep(NULL component) is not fmi2Error".into());
            }
            if fmi2FreeFMUstate(c, ptr::null_mut()) != fmi2OK {
                return Err("fmi2FreeFMUstate(NULL) is not fmi2OK".into());
            }
            if fmi2SetFMUstate(c, ptr::null_mut()) != fmi2Error {
                return Err("fmi2SetFMUstate(NULL) is not fmi2Error".into());
            }
        }
        instance.take_lines();
        Ok(())
    }

    /// Steps of 1/60 s (no multiple of any internal step) are accepted at `t0 + k h` and end
    /// exactly there.
    fn step_ends(&self) -> Result<(), String> {
        let instance = self.configured("step-ends", None)?;
        let h = 1.0 / 60.0;
        let t0 = self.start();
        for k in 0..6u32 {
            let tc = t0 + f64::from(k) * h;
            (self.scenario)(&instance, tc)?;
            instance.expect_ok(
                instance.do_step(tc, h),
                &format!("fmi2DoStep(tc = {tc:?}, h = 1/60)"),
            )?;
        }
        let mut last = f64::NAN;
        // SAFETY: a writable value.
        let status =
            unsafe { fmi2GetRealStatus(instance.component(), fmi2LastSuccessfulTime, &mut last) };
        instance.expect_ok(status, "fmi2GetRealStatus(fmi2LastSuccessfulTime)")?;
        let expected = t0 + 6.0 * h;
        if (last - expected).abs() > 1e-12 * expected.abs().max(1.0) {
            return Err(format!(
                "fmi2LastSuccessfulTime = {last:?} after six steps of 1/60 from {t0:?}, expected {expected:?}"
            ));
        }
        Ok(())
    }

    /// The parameter varied between the two independent instances, with its value there.
    fn variation(&self) -> Result<(&str, f64), String> {
        let chosen = match self.varied_parameter {
            Some(name) => variable(self.definition, name)?,
            None => self
                .definition
                .variables
                .iter()
                .find(|v| {
                    v.causality == Causality::Parameter
                        && matches!(v.kind, VariableType::Real { start: Some(s), .. } if s != 0.0)
                })
                .ok_or("no Real parameter with a nonzero start value to vary")?,
        };
        match chosen.kind {
            VariableType::Real { start: Some(s), .. } => Ok((chosen.name, s * 1.1)),
            _ => Err(format!(
                "{} is no Real parameter with a start value",
                chosen.name
            )),
        }
    }

    /// Two instances, one with the varied parameter: each alone, interleaved step by step, and
    /// each on its own thread give the same bits.
    fn independent_instances(&self) -> Result<(), String> {
        let varied = Some(self.variation()?);
        let alone_a = self.alone("a", None)?;
        let alone_b = self.alone("b", varied)?;
        if alone_a == alone_b {
            return Err(format!(
                "{varied:?} changes no output over {} steps: choose another varied_parameter",
                self.steps
            ));
        }
        let (a, b) = (self.configured("a", None)?, self.configured("b", varied)?);
        let (mut mixed_a, mut mixed_b) = (Vec::new(), Vec::new());
        for k in 0..self.steps {
            mixed_a.extend(self.run_steps(&a, k, 1)?);
            mixed_b.extend(self.run_steps(&b, k, 1)?);
        }
        if mixed_a != alone_a || mixed_b != alone_b {
            return Err("interleaved instances differ from each run alone".into());
        }
        let (thread_a, thread_b) = std::thread::scope(|scope| {
            let a = scope.spawn(|| self.alone("thread a", None));
            let b = scope.spawn(|| self.alone("thread b", varied));
            (a.join(), b.join())
        });
        let thread_a = thread_a.map_err(|_| "thread a panicked".to_string())??;
        let thread_b = thread_b.map_err(|_| "thread b panicked".to_string())??;
        if thread_a != alone_a || thread_b != alone_b {
            return Err("instances on two threads differ from each run alone".into());
        }
        Ok(())
    }

    /// Save at t1, run to t2, restore, rerun: bit-identical; the same through serialization
    /// into a fresh instance; a wrong size or truncated bytes are refused.
    fn save_and_restore(&self) -> Result<(), String> {
        let instance = self.configured("save", None)?;
        let t1 = self.steps / 2;
        let rest = self.steps - t1;
        self.run_steps(&instance, 0, t1)?;
        let state = instance.get_state()?;
        let first = self.run_steps(&instance, t1, rest)?;
        instance.expect_ok(instance.set_state(&state), "fmi2SetFMUstate")?;
        if self.run_steps(&instance, t1, rest)? != first {
            return Err(format!(
                "the rerun after fmi2SetFMUstate at step {t1} differs"
            ));
        }
        let bytes = instance.serialize(&state)?;
        let status = instance.serialize_with_size(&state, bytes.len() + 1);
        Self::refused(
            &instance,
            status,
            "fmi2SerializeFMUstate(size + 1)",
            &["fmi2SerializeFMUstate", "size"],
        )?;
        let fresh = self.instance("deserialized")?;
        let status = {
            let mut raw: fmi2FMUstate = ptr::null_mut();
            // SAFETY: `bytes` holds more than `bytes.len() - 1` bytes; the slot holds NULL.
            unsafe {
                fmi2DeSerializeFMUstate(
                    fresh.component(),
                    bytes.as_ptr().cast(),
                    bytes.len() - 1,
                    &mut raw,
                )
            }
        };
        Self::refused(
            &fresh,
            status,
            "fmi2DeSerializeFMUstate(truncated)",
            &["fmi2DeSerializeFMUstate"],
        )?;
        let restored = fresh.deserialize(&bytes)?;
        fresh.expect_ok(fresh.set_state(&restored), "fmi2SetFMUstate(deserialized)")?;
        if self.run_steps(&fresh, t1, rest)? != first {
            return Err(format!(
                "the run of a fresh instance from the deserialized state of step {t1} differs"
            ));
        }
        Ok(())
    }

    /// Run, terminate, reset, initialize again, rerun: identical; and equal to a fresh instance.
    fn reset_and_rerun(&self) -> Result<(), String> {
        let instance = self.configured("reset", None)?;
        let first = self.run_steps(&instance, 0, self.steps)?;
        instance.expect_ok(instance.terminate(), "fmi2Terminate")?;
        instance.expect_ok(instance.reset(), "fmi2Reset")?;
        let (status, _) = instance.get_real_vr(self.outputs().0.first().copied().unwrap_or(0));
        if status != fmi2Error {
            return Err(format!("fmi2GetReal right after fmi2Reset returned {status:?}: not back in the instantiated state"));
        }
        instance.take_lines();
        instance.initialize(self.start())?;
        if self.run_steps(&instance, 0, self.steps)? != first {
            return Err("the rerun after fmi2Reset differs".into());
        }
        if self.alone("fresh", None)? != first {
            return Err("a fresh instance's run differs from the first run".into());
        }
        Ok(())
    }
}
