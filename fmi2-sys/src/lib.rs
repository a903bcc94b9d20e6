//! The FMI 2.0 vocabulary of this workspace, defined once for the exporter (`fmi2-export`)
//! and the importer (`cosim-runner`): the C types, laid out as `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h` declare them (platform "default"). `tests/c/headers_agree.c` checks
//! them against the official headers.
//!
//! Enumerations that the importer passes *in* (`fmi2Type`, `fmi2StatusKind`) are plain `c_int`
//! aliases with constants, so that an out-of-range value from C is a value the layer can reject
//! rather than undefined behaviour. `fmi2Status`, which the layer only produces, is a `repr(C)`
//! enum.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]
#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::fmt;

/// Pointer to an FMU instance.
pub type fmi2Component = *mut c_void;
/// Pointer to the importer's environment, handed back to the callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// Identifies a variable of an FMU in the Get/Set functions.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`: `double`.
pub type fmi2Real = f64;
/// `fmi2Integer`: `int`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`: `int`, [`fmi2True`] or [`fmi2False`].
pub type fmi2Boolean = c_int;
/// `fmi2Char`: `char`.
pub type fmi2Char = c_char;
/// `fmi2String`: a NUL-terminated C string.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`: one byte of a serialized FMU state.
pub type fmi2Byte = c_char;

/// The `fmi2Boolean` true.
pub const fmi2True: fmi2Boolean = 1;
/// The `fmi2Boolean` false.
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2TypesPlatform`.
pub const fmi2TypesPlatform: &std::ffi::CStr = c"default";
/// `fmi2Version`.
pub const fmi2Version: &std::ffi::CStr = c"2.0";

/// Result of every FMI function.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum fmi2Status {
    /// All well: the call did what was asked.
    fmi2OK = 0,
    /// Things are not quite right, but the computation can continue; the FMU has called the
    /// logger with the reason.
    fmi2Warning = 1,
    /// The call could not be completed as asked but the instance is still usable: in
    /// Co-Simulation, `fmi2DoStep` stopped before the end of the communication step (the master
    /// may ask `fmi2GetRealStatus(fmi2LastSuccessfulTime)` and retry); in Model Exchange, the
    /// environment should reduce the step and evaluate again.
    fmi2Discard = 2,
    /// The FMU encountered an error: the simulation cannot continue with this instance, which
    /// may only be reset, restored from a saved FMU state or freed.
    fmi2Error = 3,
    /// The model computations are irreparably corrupted for all instances of this FMU: no
    /// function but `fmi2FreeInstance` may be called on any of them.
    fmi2Fatal = 4,
    /// Co-Simulation only: `fmi2DoStep` runs asynchronously; the master learns its end from
    /// `stepFinished` or `fmi2GetStatus(fmi2DoStepStatus)`.
    fmi2Pending = 5,
}

/// `fmi2Type` as passed to `fmi2Instantiate`.
pub type fmi2Type = c_int;
/// `fmi2Type` of a Model Exchange instance.
pub const fmi2ModelExchange: fmi2Type = 0;
/// `fmi2Type` of a Co-Simulation instance.
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind` as passed to the `fmi2Get*Status` functions.
pub type fmi2StatusKind = c_int;
/// Asks for the status of an asynchronous `fmi2DoStep`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// Asks for the text of a pending `fmi2DoStep`.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// Asks for the end time of the last successful step.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Asks whether the slave wants to end the simulation.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: C-variadic; the layer always calls it with the format `"%s"` and the
/// message as the single variadic argument.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
/// The non-variadic function [`formatting_logger`] calls with each message: the environment,
/// the instance name, the status as a C `int`, the category, the printf format the FMU passed
/// and the message formatted by `vsnprintf` (format and message are both NULL when the FMU
/// passed a NULL format).
pub type FormattedLogFn = unsafe extern "C" fn(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
);

/// What the component environment handed to the FMU with [`formatting_logger`] must start
/// with (put it first in a `repr(C)` struct): the function that receives the formatted
/// messages.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct LogTarget {
    /// Called once per message with the environment (the pointer to this struct), the
    /// instance name, the status, the category, the format and the formatted message.
    pub deliver: FormattedLogFn,
}

extern "C" {
    /// The variadic logger of `csrc/logger.c`.
    fn fmi2_sys_formatting_logger(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

/// The logger callback of `fmi2CallbackFunctions` for an importer or a test harness: a C shim
/// (built by `cc`) that formats the FMU's printf-style message and calls the [`LogTarget`] at
/// the start of the component environment with the result. The component environment must be
/// NULL (the message is dropped) or point to a live `repr(C)` struct whose first field is a
/// [`LogTarget`].
pub fn formatting_logger() -> fmi2CallbackLogger {
    Some(fmi2_sys_formatting_logger)
}

/// `fmi2CallbackAllocateMemory`: `calloc`-like.
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`: `free`-like.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
/// `fmi2StepFinished`: called when an asynchronous `fmi2DoStep` ends.
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// The callbacks an importer hands to `fmi2Instantiate`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// Receives the FMU's log messages.
    pub logger: fmi2CallbackLogger,
    /// Allocates memory for the FMU.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Frees memory from `allocateMemory`.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Called when an asynchronous step ends (NULL: steps are synchronous).
    pub stepFinished: fmi2StepFinished,
    /// Handed back as the first argument of `logger` and `stepFinished`.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2EventInfo`: what a Model Exchange FMU reports from each `fmi2NewDiscreteStates` call
/// of an event iteration about the event being handled and the next time event.
/// Co-Simulation never uses it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct fmi2EventInfo {
    /// [`fmi2True`]: the discrete states changed and the environment must call
    /// `fmi2NewDiscreteStates` again (event iteration) before leaving event mode.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// [`fmi2True`]: the FMU asks the environment to end the simulation.
    pub terminateSimulation: fmi2Boolean,
    /// [`fmi2True`]: the nominal values of the continuous states changed; the environment
    /// should read them again with `fmi2GetNominalsOfContinuousStates`.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// [`fmi2True`]: the continuous states jumped at this event; the environment must read
    /// them again with `fmi2GetContinuousStates` before integrating on.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// [`fmi2True`]: the FMU has a time event scheduled at [`Self::nextEventTime`].
    pub nextEventTimeDefined: fmi2Boolean,
    /// The time of the next time event, in the unit of the independent variable (s for
    /// time); meaningful only when [`Self::nextEventTimeDefined`] is [`fmi2True`].
    pub nextEventTime: fmi2Real,
}

impl fmi2Status {
    /// The status of a raw `fmi2Status` value received from C, or `None` for a value outside
    /// the enum (never transmuted into one).
    pub fn from_raw(raw: c_int) -> Option<Self> {
        match raw {
            0 => Some(Self::fmi2OK),
            1 => Some(Self::fmi2Warning),
            2 => Some(Self::fmi2Discard),
            3 => Some(Self::fmi2Error),
            4 => Some(Self::fmi2Fatal),
            5 => Some(Self::fmi2Pending),
            _ => None,
        }
    }
}

impl fmt::Display for fmi2Status {
    /// The C name of the status, for example `fmi2OK`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// `causality` of a ScalarVariable (FMI 2.0 section 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// `parameter`: an independent parameter, a value the environment may set before
    /// initialization (and, when tunable, between steps) that is constant during simulation.
    Parameter,
    /// `calculatedParameter`: a value computed from parameters during initialization (or when
    /// a tunable parameter changes), constant during simulation.
    CalculatedParameter,
    /// `input`: a value the environment provides with `fmi2Set*`, for example from another
    /// FMU's output.
    Input,
    /// `output`: a value the environment may read with `fmi2Get*` and connect to inputs.
    Output,
    /// `local`: a value computed inside the FMU that must not be connected, only observed.
    Local,
    /// `independent`: the independent variable (usually time); at most one per FMU, with
    /// neither `start` nor `initial`.
    Independent,
}

impl Causality {
    /// Every causality, in the order of the standard.
    pub const ALL: [Self; 6] = [
        Self::Parameter,
        Self::CalculatedParameter,
        Self::Input,
        Self::Output,
        Self::Local,
        Self::Independent,
    ];

    /// The attribute value in `modelDescription.xml`, for example `calculatedParameter`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
            Self::Independent => "independent",
        }
    }
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `variability` of a ScalarVariable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// `constant`: the value never changes.
    Constant,
    /// `fixed`: the value is fixed once initialization ends.
    Fixed,
    /// `tunable`: the value is constant between external events (Model Exchange) or
    /// communication points (Co-Simulation) and may change only there.
    Tunable,
    /// `discrete`: the value changes only at event instants (Model Exchange) or communication
    /// points (Co-Simulation).
    Discrete,
    /// `continuous`: no restriction on value changes; only a Real may be continuous.
    Continuous,
}

impl Variability {
    /// Every variability, in the order of the standard.
    pub const ALL: [Self; 5] = [
        Self::Constant,
        Self::Fixed,
        Self::Tunable,
        Self::Discrete,
        Self::Continuous,
    ];

    /// The attribute value in `modelDescription.xml`, for example `tunable`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

/// `initial` of a ScalarVariable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// `exact`: the variable is initialized with its `start` value.
    Exact,
    /// `approx`: the variable is an iteration variable of initialization that starts from its
    /// `start` value.
    Approx,
    /// `calculated`: the variable is computed from other variables during initialization and
    /// has no `start` value.
    Calculated,
}

impl Initial {
    /// Every initial, in the order of the standard.
    pub const ALL: [Self; 3] = [Self::Exact, Self::Approx, Self::Calculated];

    /// The attribute value in `modelDescription.xml`, for example `approx`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

/// The base type of a ScalarVariable: the name of its type element, and the family of
/// `fmi2Get*`/`fmi2Set*` functions that serve it (an Enumeration is served as Integer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// `<Real>`: an [`fmi2Real`], served by `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// `<Integer>`: an [`fmi2Integer`], served by `fmi2GetInteger`/`fmi2SetInteger`.
    Integer,
    /// `<Boolean>`: an [`fmi2Boolean`], served by `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// `<String>`: an [`fmi2String`], served by `fmi2GetString`/`fmi2SetString`.
    String,
    /// `<Enumeration>`: an item of a declared type, held and served as an [`fmi2Integer`] by
    /// `fmi2GetInteger`/`fmi2SetInteger`.
    Enumeration,
}

impl fmt::Display for BaseType {
    /// The element name, for example `Real`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}
